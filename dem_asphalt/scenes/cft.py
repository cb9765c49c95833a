"""Compaction flow test (§9.2).

A box L x W (paper: 150 x 100 mm, filled to about 100 mm) holds the settled sample; a loading
strip (a finite rectangle, 50 x 100 mm, the full width) at the end x in [0, 50 mm] moves down at
15 mm/min. Records the strip pressure (strip force / strip area) against the strip displacement and the
uplift: the increase of the mean of the 10 highest material points z_i + R_i of the whole sample.
The sample counts as settled when, besides the kinetic-energy criterion, its mean particle speed
is below 10 % of the strip speed (a binder sample creeps under its own weight). The strip is
placed 0.1 mm above the highest material point under it and approaches at 10x the
test speed until it first touches the sample (a settled sample with a viscoelastic binder still
creeps under its own weight); displacement and uplift count from that instant.

Sizes: ``quick`` (300 stones in a 60 x 40 mm box, 20 mm strip, 5 mm travel: the start of the
test only, where the paper sees compression before uplift) and ``paper`` (5000 stones, the
paper's box and strip, 40 mm travel: a PLACEHOLDER, the paper's axis range is not known).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .. import _validate as v
from ..analysis import top_surface
from ..engine import RectangleWall
from ..mix import MixDesign
from .checkpoints import StageClock, settled_sample, start_run
from .sample import (
    DT_SAFETY,
    Sample,
    build_sample,
    check_law,
    check_relaxation_target,
    check_seed,
    check_size,
    check_stones,
    check_temperature,
    inertial_number,
    law_label,
    perturb_positions,
    quasi_static_mass_scaling,
    resolve_scaling_radius,
    run_title,
    save_common,
)

__all__ = ["CompactionFlowTest", "CFTResult"]

SIZES = {"quick": {"length": 0.06, "width": 0.04, "strip_length": 0.02, "n_stones": 300,
                   "travel": 0.005},
         "paper": {"length": 0.15, "width": 0.10, "strip_length": 0.05, "n_stones": 5000,
                   "travel": 0.04}}


@dataclass
class CFTResult:
    """``displacement`` [m] of the strip, ``pressure`` [Pa] under it, ``uplift`` [m];
    ``time`` [s] from the start of loading; ``parameters``, ``checks``."""

    time: np.ndarray
    displacement: np.ndarray
    pressure: np.ndarray
    uplift: np.ndarray
    parameters: dict
    checks: dict
    sample: Sample = field(repr=False)
    wall_time: float = 0.0
    frames: object = field(default=None, repr=False)     # frames.FrameRecorder of the run

    def save(self, out_dir, extra: dict | None = None):
        """parameters.json, cft.csv, pressure_uplift.png, settled.vtk, final.vtk, sample.png,
        frames.npz (for ``animate``) and its ParaView series vtk/series.pvd; returns the folder."""
        from .. import io, viz

        par = self.parameters
        strip = {"x0": 0.0, "x1": par["strip_length_m"], "y0": 0.0, "y1": par["width_m"],
                 "z": par["strip_start_height_m"] - float(self.displacement[-1])}
        out = save_common(self, out_dir, "cft", extra, strips=[strip])
        if self.frames is not None:
            from ..frames import write_vtk_series

            self.frames.save(out / "frames.npz")
            write_vtk_series(out)
        io.write_csv(out / "cft.csv", {"time_s": self.time, "displacement_m": self.displacement,
                                       "pressure_pa": self.pressure, "uplift_m": self.uplift})
        label = law_label(self.parameters)
        viz.cft_figure({label: (self.displacement, self.pressure, self.uplift)},
                       title=run_title(self.parameters)).savefig(out / "pressure_uplift.png", dpi=120)
        return out


class CompactionFlowTest:
    """``CompactionFlowTest(mix, 150).run()``. speed [m/s] of the strip (15 mm/min); travel [m];
    mass_scaling None: from the inertial number at the strip's strain rate v / H and a pressure
    of 10 kPa (the early test, §10.2), and with relaxation_target at most the S of that
    relaxation number (as GyratoryCompaction). mass_scaling_radius: graded mass scaling (D21), as
    GyratoryCompaction. law, fracture: as GyratoryCompaction (e.g.
    law=BurgersContact(...) runs the comparison model on the same stones). settle_mass_scaling:
    the settling at this multiple of S (``build_sample``; 1: at S, the default). dt,
    dt_safety: as GyratoryCompaction. perturb=True moves the stones one unit in the last place
    when the strip is placed (as GyratoryCompaction: the same seed's run without it gives the
    chaos floor)."""

    def __init__(self, mix: MixDesign, temperature_c: float = 150.0, *, size: str = "quick",
                 length: float | None = None, width: float | None = None,
                 strip_length: float | None = None, n_stones: int | None = None,
                 speed: float = 0.25e-3, travel: float | None = None,
                 mass_scaling: float | None = None, mass_scaling_radius=None,
                 dt: float | None = None, dt_safety: float = DT_SAFETY, seed: int = 2019,
                 law=None, fracture: bool | None = None, inertial_target: float = 1e-3,
                 relaxation_target: float | None = None,
                 settle_mass_scaling: float = 1.0, num_threads: int | None = None,
                 perturb: bool = False):
        if not isinstance(mix, MixDesign):
            raise ValueError(f"mix must be a MixDesign, got {mix!r}")
        d = SIZES[check_size(size)]
        self.mix, self.temperature_c, self.size = mix, v.real("temperature_c", temperature_c), size
        self.length = v.positive("length", d["length"] if length is None else length)
        self.width = v.positive("width", d["width"] if width is None else width)
        self.strip_length = v.positive("strip_length",
                                       d["strip_length"] if strip_length is None else strip_length)
        if self.strip_length >= self.length:
            raise ValueError(f"strip_length = {self.strip_length:g} m is outside the valid range "
                             f"(0, {self.length:g}) m (the box length)")
        self.n_stones = check_stones(d["n_stones"] if n_stones is None else n_stones)
        self.speed = v.positive("speed", speed)
        self.travel = v.positive("travel", d["travel"] if travel is None else travel)
        self.mass_scaling = None if mass_scaling is None else v.positive("mass_scaling", mass_scaling)
        resolve_scaling_radius(mass_scaling_radius, np.ones(1))     # validates the choice
        self.mass_scaling_radius = mass_scaling_radius
        self.dt = None if dt is None else v.positive("dt", dt)
        self.dt_safety = v.in_range("dt_safety", dt_safety, 0.0, 1.0, lo_open=True)
        self.seed, self.law, self.fracture = check_seed(seed), check_law(law), fracture
        check_temperature(self.temperature_c, self.law)
        self.inertial_target = v.positive("inertial_target", inertial_target)
        self.relaxation_target = check_relaxation_target(relaxation_target, self.mass_scaling)
        self.settle_mass_scaling = v.positive("settle_mass_scaling", settle_mass_scaling)
        self.num_threads = num_threads
        self.perturb = v.flag("perturb", perturb)

    @property
    def strip_area(self) -> float:
        return self.strip_length * self.width

    def run(self, progress: bool = True, checkpoint=None, resume: bool = False) -> CFTResult:
        """Prepare and run the test. checkpoint / resume: as ``GyratoryCompaction.run`` (a
        checkpoint during settling, the strip's approach or its travel; bit for bit)."""
        from ..progress import progress_bar

        ck, saved, st_saved, t_start, resumed = start_run(checkpoint, resume)
        # the strain rate v/H with H about the box length's worth of sample (§10.2)
        rate = self.speed / (0.5 * self.length)
        s = self.mass_scaling or (lambda d: quasi_static_mass_scaling(
            rate, d, self.mix.stone.density, 1e4, self.inertial_target))
        strip = RectangleWall((0.5 * self.strip_length, 0.5 * self.width, 10.0), (0, 0, -1),
                              (1, 0, 0), size=(self.strip_length, self.width))
        smp = build_sample(self.mix, temperature_c=self.temperature_c, n_stones=self.n_stones,
                           container=("box", self.length, self.width), mass_scaling=s,
                           mass_scaling_radius=self.mass_scaling_radius,
                           seed=self.seed, extra_walls=[strip], law=self.law,
                           fracture=self.fracture, dt=self.dt, dt_safety=self.dt_safety,
                           num_threads=self.num_threads,
                           settle_speed=0.1 * self.speed,
                           settle_mass_scaling=self.settle_mass_scaling,
                           relaxation_target=self.relaxation_target, progress=progress)
        settled_sample(smp, progress=progress, checkpoint=ck, saved=saved, t_start=t_start)
        sim, k = smp.sim, smp.extra_walls[0]
        st = sim.state
        probe = max(1, int(round(1e-5 / (10.0 * self.speed * sim.dt))))     # every 0.01 mm
        steps = int(round(self.travel / (self.speed * sim.dt)))
        chunk = max(1, int(round(1e-4 / (self.speed * sim.dt))))     # a record every 0.1 mm
        if st_saved is not None and st_saved["phase"] == "test":
            run = st_saved["run"]
        else:
            if self.perturb:            # (a resumed test: its checkpoint holds the moved stones)
                perturb_positions(smp)
            under = st.x[:, 0] - st.radius < self.strip_length
            z_place = float(np.max(st.x[under, 2] + st.radius[under])) + 1e-4
            sim.place_wall(k, (0.5 * self.strip_length, 0.5 * self.width, z_place))
            # approach at 10x the test speed until the strip first touches the sample
            sim.set_wall_velocity(k, (0.0, 0.0, -10.0 * self.speed))
            run = {"stage": "approach", "done": 0, "z_place": z_place, "t_placed": sim.time,
                   "stage_elapsed": 0.0, "timings": dict(smp.parameters.get("timings", {})),
                   "rec": {"time": [0.0], "displacement": [0.0], "pressure": [0.0], "uplift": [0.0]}}
        rec, timings = run["rec"], run["timings"]
        clock = StageClock(ck, smp, run, t_start, resumed)
        from ..frames import FrameRecorder

        while run["stage"] == "approach":
            if float(sim.wall_force(k)[2]) != 0.0:
                run.update({"stage": "travel", "z_strip": float(sim.wall_position(k)[2]),
                            "approach": sim.time - run["t_placed"], "t0": sim.time,
                            "top0": top_surface(st.x[:, 2], st.radius)})
                timings["approach_s"] = clock.elapsed()
                sim.set_wall_velocity(k, (0.0, 0.0, -self.speed))
                clock.next_stage()
                break
            if run["z_place"] - float(sim.wall_position(k)[2]) > run["z_place"]:
                raise RuntimeError("the strip reached the floor without touching the sample")
            sim.advance(probe)
            clock.maybe()
        z_strip, top0, t0 = run["z_strip"], run["top0"], run["t0"]
        z_top = z_strip + 0.2 * self.length
        frames = clock.frames = FrameRecorder(
            sim, ticks=-(-steps // chunk),
            walls=lambda: [{"kind": "strip", "x0": 0.0, "x1": self.strip_length,
                            "z": float(sim.wall_position(k)[2])}],
            geometry={"scene": "cft", "x_range": [0.0, self.length], "z_range": [0.0, z_top],
                      "y_centre": 0.5 * self.width, "slab_half_width": 0.25 * self.width})
        if st_saved is not None and "frame_count" in st_saved and saved["frames"] is not None:
            frames.restore(saved["frames"], st_saved["frame_count"])
        else:
            frames.take("start")
        bar = progress_bar(steps, "cft", enabled=progress, initial=run["done"])
        left = steps - run["done"]
        while left > 0:
            n = min(chunk, left)
            sim.advance(n)
            left -= n
            bar.update(n)
            down = z_strip - float(sim.wall_position(k)[2])
            frames.tick(f"strip down {1e3 * down:.1f} mm")
            rec["time"].append(sim.time - t0)
            rec["displacement"].append(down)
            f = float(sim.wall_force(k)[2])
            rec["pressure"].append(f / self.strip_area)
            rec["uplift"].append(top_surface(st.x[:, 2], st.radius) - top0)
            clock.after(steps - left)
        bar.close()
        frames.finish(f"strip down {1e3 * rec['displacement'][-1]:.1f} mm")
        timings["travel_s"] = clock.elapsed()
        if ck is not None:
            ck.remove()
        approach = run["approach"]
        out = {key: np.asarray(val) for key, val in rec.items()}
        lo = np.array([0.0, 0.0, 0.0])
        hi = np.array([self.length, self.width, z_strip + 1.0])
        outside = int(np.count_nonzero(np.any((st.x < lo) | (st.x > hi), axis=1)))
        par = smp.parameters
        checks = {"inertial_number_early": inertial_number(
                      rate, par["mean_stone_diameter_m"], par["mass_scaling"] * self.mix.stone.density, 1e4),
                  "particles_outside_box": outside}
        params = {"scene": "cft", "size": self.size, "perturbed": self.perturb,
                  "length_m": self.length, "width_m": self.width,
                  "strip_length_m": self.strip_length, "strip_area_m2": self.strip_area,
                  "speed_m_s": self.speed, "travel_m": self.travel,
                  "approach_speed_m_s": 10.0 * self.speed, "approach_time_s": approach,
                  "travel_placeholder": self.size == "paper", "strip_start_height_m": z_strip,
                  "inertial_target": self.inertial_target, **smp.parameters, "timings": timings,
                  "resumed_from_checkpoint": resumed}
        return CFTResult(out["time"], out["displacement"], out["pressure"], out["uplift"], params,
                         checks, smp, time.perf_counter() - t_start, frames)
