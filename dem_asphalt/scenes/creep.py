"""Constant-load creep (§9.4): the gyratory sample under a flat plate, P = 600 kPa ramped
over 1 s (PLACEHOLDER ramp, as in the gyratory test) and held for 200 s, no gyration.

Records the vertical strain (H0 - H(t)) / H0, H0 the plate height when it is placed on the
sample (0.1 mm above its highest point) and H(t) the plate height. The paper: with the new model
a rapid deformation in the first ~2 s, then essentially constant; with Burgers nearly linear
growth after the rapid part.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .. import _validate as v
from .checkpoints import StageClock, start_run
from .gyratory import GyratoryCompaction, _outside, advance_in_chunks, place_plate, ramp_plate
from .sample import Sample, law_label, perturb_positions, relaxation_number, run_title, save_common

__all__ = ["CreepTest", "CreepResult"]

HOLD = {"quick": 4.0, "paper": 200.0}


@dataclass
class CreepResult:
    """``time`` [s] from the start of loading, ``strain`` (H0 - H)/H0, ``height`` [m],
    ``pressure`` [Pa] on the plate; ``parameters``, ``checks``."""

    time: np.ndarray
    strain: np.ndarray
    height: np.ndarray
    pressure: np.ndarray
    parameters: dict
    checks: dict
    sample: Sample = field(repr=False)
    wall_time: float = 0.0

    def save(self, out_dir, extra: dict | None = None):
        """parameters.json, creep.csv, strain.png, settled.vtk, final.vtk, sample.png; returns it."""
        from .. import io, viz

        out = save_common(self, out_dir, "creep", extra)
        io.write_csv(out / "creep.csv", {"time_s": self.time, "strain": self.strain,
                                         "height_m": self.height, "pressure_pa": self.pressure})
        label = law_label(self.parameters)
        viz.creep_figure({label: (self.time, self.strain)}, title=run_title(self.parameters)).savefig(
            out / "strain.png", dpi=120)
        return out


class CreepTest:
    """``CreepTest(mix, 150).run()``: the options of GyratoryCompaction (the same sample; but
    uniform mass scaling by default, mass_scaling_radius=None) plus ``hold_time`` [s] (quick 4 s,
    paper 200 s). perturb=True moves the stones one unit in the last place when the plate is
    placed (as GyratoryCompaction: the same seed's run without it gives the chaos floor)."""

    def __init__(self, mix, temperature_c: float = 150.0, *, size: str = "quick",
                 hold_time: float | None = None, **kw):
        for bad in ("gyrations", "tilt_deg", "speed_rev_s", "force_gyrations"):
            if bad in kw:
                raise ValueError(f"{bad} is not an option of the creep test")
        # uniform mass scaling unless asked: graded scaling (D21) was judged on the gyratory test
        # only (benchmarks/gyratory_levers.py), not yet on creep
        kw.setdefault("mass_scaling_radius", None)
        self._g = GyratoryCompaction(mix, temperature_c, size=size, **kw)
        self.size = size
        self.hold_time = v.positive("hold_time", HOLD[size] if hold_time is None else hold_time)

    def prepare(self, progress: bool = True) -> Sample:
        """The settled sample (what ``run`` starts from); ``copy_sample`` gives independent copies,
        so that one sample can be run with several time steps or mass scalings."""
        return self._g._prepare(progress, tilt=0.0)

    def run(self, progress: bool = True, sample: Sample | None = None, checkpoint=None,
            resume: bool = False) -> CreepResult:
        """Prepare (or take ``sample`` from ``prepare``; it is used up) and run the test, at the
        sample's time step and mass scaling (change them with ``sample.sim.set_mass_scaling``).
        checkpoint / resume: as ``GyratoryCompaction.run`` (bit for bit)."""
        from ..progress import progress_bar

        g = self._g
        ck, saved, st, t_start, resumed = start_run(checkpoint, resume, sample)
        smp = g._prepare(progress, tilt=0.0, checkpoint=ck, saved=saved, t_start=t_start) \
            if sample is None else sample
        sim, k = smp.sim, smp.extra_walls[0]
        area = math.pi / 4.0 * g.diameter**2
        if st is not None and st["phase"] == "test":
            run = st["run"]
        else:
            if g.perturb:               # (a resumed test: its checkpoint holds the moved stones)
                perturb_positions(smp)
            place_plate(smp, g.diameter, 0.0)
            h0 = float(sim.wall_position(k)[2])
            run = {"stage": "ramp", "done": 0, "t0": sim.time, "h0": h0, "stage_elapsed": 0.0,
                   "rec": {"time": [0.0], "height": [h0], "pressure": [0.0]},
                   "timings": dict(smp.parameters.get("timings", {}))}
        h0, rec, timings, t0 = run["h0"], run["rec"], run["timings"], run["t0"]
        chunk = max(1, int(round(0.01 / sim.dt)))              # a record every 10 ms
        hold = int(round(self.hold_time / sim.dt))
        ramp = int(round(g.ramp_time / sim.dt))

        def record(_applied=None):
            rec["time"].append(sim.time - t0)
            rec["height"].append(float(sim.wall_position(k)[2]))
            rec["pressure"].append(float(sim.wall_force(k)[2]) / area)

        clock = StageClock(ck, smp, run, t_start, resumed)
        bar = progress_bar(ramp + hold, "creep", enabled=progress,
                           initial=(ramp if run["stage"] == "hold" else 0) + run["done"])
        if run["stage"] == "ramp":
            ramp_plate(sim, k, g.pressure, area, g.ramp_time, chunk, bar, record, t0=t0,
                       done=run["done"], after=clock.after)
            timings["ramp_s"] = clock.elapsed()
            run.update({"stage": "hold", "done": 0})
            clock.next_stage()
        advance_in_chunks(sim, hold, chunk, bar, record, done=run["done"], after=clock.after)
        timings["hold_s"] = clock.elapsed()
        bar.close()
        if ck is not None:
            ck.remove()
        out = {key: np.asarray(val) for key, val in rec.items()}
        held = out["time"] > g.ramp_time + 0.5
        p_dev = out["pressure"][held] / g.pressure - 1.0
        checks = {"inertial_number": smp.parameters["inertial_number"],
                  "pressure_mean_deviation": float(np.mean(p_dev)) if p_dev.size else 0.0,
                  "particles_outside_mould": _outside(sim, g.diameter, out["height"][-1])}
        params = {"scene": "creep", "size": self.size, "diameter_m": g.diameter,
                  "diameter_placeholder": True, "pressure_pa": g.pressure, "ramp_time_s": g.ramp_time,
                  "ramp_placeholder": True, "hold_time_s": self.hold_time,
                  "plate_mass_kg": sim.wall_mass(k), "plate_mass_placeholder": True,
                  "initial_height_m": h0, "perturbed": g.perturb, **smp.parameters,
                  # as run (a sample may be re-timed)
                  "dt": sim.dt, "mass_scaling": sim.state.mass_scaling,
                  "relaxation_number": relaxation_number(
                      smp.law, 0.5 * smp.parameters["mean_stone_diameter_m"],
                      float(sim.state.density), sim.state.mass_scaling),
                  "timings": timings, "resumed_from_checkpoint": resumed}
        return CreepResult(out["time"], (h0 - out["height"]) / h0, out["height"], out["pressure"],
                           params, checks, smp, time.perf_counter() - t_start)
