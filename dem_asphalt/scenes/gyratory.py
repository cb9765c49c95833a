"""Gyratory compaction (§9.3).

After settling (§9.1) a plate tilted 1 degree is placed on the sample; the vertical pressure P
(600 kPa) is ramped linearly over 1 s with the tilt fixed, then the tilt turns at 0.5 rev/s:

    n(t) = -(sin a cos w(t - t1), sin a sin w(t - t1), cos a),   w = 2 pi x 0.5 rev/s,

while the plate is force-controlled vertically (m z'' = -P A + F_particles,z). The mould (floor
and cylinder) is fixed. After every gyration (2 s) the air voids
Va = 1 - V_material / (pi D^2/4 H) are recorded, H the plate height at the axis; also the number of
fractured stones and, at chosen gyrations, the distribution of F/R0s^2 over the contacts.

Sizes: ``quick`` (300 stones in a 50 mm mould, 5 gyrations: a couple of minutes on 2 cores)
and ``paper`` (5000 stones in the 100 mm mould, 100 gyrations). The mould diameter of the paper
is not stated: 100 mm is a PLACEHOLDER (§9.3). The plate's mass is a PLACEHOLDER: the
sample's inertial (scaled) mass, so that the plate is as slow as the sample.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .. import _validate as v
from ..analysis import cylinder_air_voids, normalised_contact_forces, normalised_wall_forces
from ..engine import PlaneWall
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
    relaxation_number,
    resolve_scaling_radius,
    run_title,
    safe_step,
    save_common,
)

__all__ = ["CONVERGED_SCALING", "GyratoryCompaction", "GyratoryResult"]

# The test's mass scaling and step of ``converged=True`` (docs/physics.md §10.2): graded scaling
# (D21, "mean") at S = 1, at 0.4 of the normal estimate of the critical step (twice the default
# share). On an ensemble of settled samples (benchmarks/gyratory_levers.py: 300 stones, nine
# seeds) it ends within the chaos floor of the unscaled run (S = 1, uniform, the default step);
# the scene's default S ends about 4 %-points less dense than it on 300 and on 1000 stones. It
# takes about 12 times the default's steps. Measured on SMA11 6 % at 150 °C over three gyrations.
# At the paper's 5000 stones it went unstable in its first gyration (a small stone wedged between
# the mould and the plate spun up, driven by the twist of D18 at its wall contacts; docs/physics.md
# §10.2): a known defect of D18, with the option twist="pairs" of the binder-film law as its cure.
CONVERGED_SCALING = {"mass_scaling": 1.0, "mass_scaling_radius": "mean", "dt_safety": 0.4}

SIZES = {"quick": {"diameter": 0.05, "n_stones": 300, "gyrations": 5},
         "paper": {"diameter": 0.10, "n_stones": 5000, "gyrations": 100}}


@dataclass
class GyratoryResult:
    """Per gyration (index 0 = after the ramp, before gyrating): ``gyration``, ``air_voids``,
    ``height`` [m], ``fractured``; the time series ``series`` (time, height, pressure);
    ``force_distributions`` {gyration: ascending F/R0s^2 [Pa] of every compressive stone-stone
    contact} and ``stone_force_distributions`` (the stone-bearing ones only); the same of the
    stone-wall contacts (F/r^2: mould, base and plate) in ``wall_force_distributions`` and
    ``stone_wall_force_distributions``; ``d15_forces(g)`` joins the two, D15's distribution;
    ``parameters`` (every value used) and ``checks`` (inertial number, kinetic/elastic energy
    ratio, pressure hold)."""

    gyration: np.ndarray
    air_voids: np.ndarray
    height: np.ndarray
    fractured: np.ndarray
    series: dict
    force_distributions: dict
    parameters: dict
    checks: dict
    sample: Sample = field(repr=False)
    wall_time: float = 0.0
    frames: object = field(default=None, repr=False)     # frames.FrameRecorder of the run
    stone_force_distributions: dict = field(default_factory=dict)
    wall_force_distributions: dict = field(default_factory=dict)
    stone_wall_force_distributions: dict = field(default_factory=dict)

    def d15_forces(self, gyration: int, contacts: str = "stone") -> np.ndarray:
        """D15's normalised contact forces at a recorded gyration, ascending [Pa]: the
        stone-stone contacts' F/R0s^2 and the stone-wall contacts' F/r^2 together. contacts:
        "stone" (D15: the stone-bearing ones) or "all" (every touching one, binder-only
        included)."""
        v.choice("contacts", contacts, ("all", "stone"))
        if gyration not in self.force_distributions:
            raise ValueError(f"gyration = {gyration!r} was not recorded: valid values "
                             f"{sorted(self.force_distributions)} (the scene's force_gyrations)")
        pairs, walls = ((self.force_distributions, self.wall_force_distributions) if contacts == "all"
                        else (self.stone_force_distributions, self.stone_wall_force_distributions))
        return np.sort(np.concatenate([pairs[gyration], walls.get(gyration, np.empty(0))]))

    @property
    def air_void_change(self) -> np.ndarray:
        """Va - Va(gyration 0), as the paper plots it."""
        return self.air_voids - self.air_voids[0]

    def save(self, out_dir, extra: dict | None = None):
        """Write the results folder: parameters.json, gyratory.csv (gyration, air_voids, ...),
        timeseries.csv, contact_forces_gyrationNNN.csv (and stone_, wall_, stone_wall_ of the
        same: the stone-bearing contacts, the stone-wall ones, both), air_voids.png, contact_forces.png,
        settled.vtk, final.vtk, sample.png, frames.npz (for ``animate``) and its ParaView series
        vtk/series.pvd. Returns the folder (a Path)."""
        from .. import io, viz

        out = save_common(self, out_dir, "gyratory", extra)
        if self.frames is not None:
            from ..frames import write_vtk_series

            self.frames.save(out / "frames.npz")
            write_vtk_series(out)
        io.write_csv(out / "gyratory.csv", {"gyration": self.gyration, "air_voids": self.air_voids,
                                            "air_void_change": self.air_void_change,
                                            "height_m": self.height, "fractured_stones": self.fractured})
        io.write_csv(out / "timeseries.csv", self.series)
        for g, f in self.force_distributions.items():
            io.write_csv(out / f"contact_forces_gyration{g:03d}.csv", {"F_over_R0s2_pa": f})
        for g, f in self.stone_force_distributions.items():
            io.write_csv(out / f"stone_contact_forces_gyration{g:03d}.csv", {"F_over_R0s2_pa": f})
        for g, f in self.wall_force_distributions.items():
            io.write_csv(out / f"wall_contact_forces_gyration{g:03d}.csv", {"F_over_r2_pa": f})
        for g, f in self.stone_wall_force_distributions.items():
            io.write_csv(out / f"stone_wall_contact_forces_gyration{g:03d}.csv", {"F_over_r2_pa": f})
        title = run_title(self.parameters)
        label = law_label(self.parameters)
        viz.air_voids_figure({label: (self.gyration, self.air_voids)}, title=title).savefig(
            out / "air_voids.png", dpi=120)
        viz.force_distribution_figure({f"gyration {g}": f for g, f in self.force_distributions.items()},
                                      title=title).savefig(out / "contact_forces.png", dpi=120)
        return out


class GyratoryCompaction:
    """The gyratory compactor as a scene: ``GyratoryCompaction(mix, 150).run()``.

    mix: a MixDesign; temperature_c: binder temperature [°C] (PLACEHOLDER binder sets). Every
    option has the paper's value or a labelled PLACEHOLDER; size picks the defaults of diameter,
    n_stones and gyrations. mass_scaling None: chosen from the inertial number (§10.2) for the
    gyration's shear rate 2 w a, the sample's mean stone diameter and P; with relaxation_target
    also at most the S whose relaxation number (tau_1 over a mean stone's period on its glassy
    film, §10.2) is at least the target (default None: the inertial number alone).
    mass_scaling_radius: graded mass scaling (D21): "mean" (default: stones below the mean stone
    radius scaled up to its inertial number; chosen on an ensemble,
    benchmarks/gyratory_levers.py), "max", a radius [m], or None (every stone scaled by S).
    law: None (the paper's binder-film law), a contact law, or a factory ``f(MixMaterials)``
    (scenes.sample); e.g. ``law=BurgersContact(...)`` runs the comparison model on the same
    stones (bare stones, D16), ``law=hertz_control_law`` the binder-free control.
    fracture: None = if the law supports it. dt: an explicit step; default dt_safety x the
    normal estimate of the law's critical step (0.2, PLACEHOLDER, §10.1; refused where it is
    above the stiffest spring's estimate: ``sample.safe_step``).
    converged: True settles the sample as the default does (the same settled sample for a seed)
    and runs the test at ``CONVERGED_SCALING`` (graded S = 1 at 0.4 of the critical step), the
    choice whose answer ensembles showed not to move with S (§10.2), at about 12 times the
    default's steps; it sets S and the step itself, so it goes with none of mass_scaling,
    mass_scaling_radius, dt, dt_safety or relaxation_target.
    perturb: True moves every stone by one unit in the last place when the test begins (after
    settling; ``perturb_positions``): the same seed's run with and without it differ only by the
    chaos of the packing, so their difference is this run's chaos floor, the least an error
    must exceed to be resolved from one sample (§10.2).
    """

    def __init__(self, mix: MixDesign, temperature_c: float = 150.0, *, size: str = "quick",
                 diameter: float | None = None, n_stones: int | None = None,
                 gyrations: int | None = None, pressure: float = 600e3, ramp_time: float = 1.0,
                 tilt_deg: float = 1.0, speed_rev_s: float = 0.5, mass_scaling: float | None = None,
                 mass_scaling_radius="mean", dt: float | None = None, dt_safety: float = DT_SAFETY,
                 seed: int = 2019, law=None, fracture: bool | None = None,
                 force_gyrations=None, inertial_target: float = 1e-3,
                 relaxation_target: float | None = None, num_threads: int | None = None,
                 converged: bool = False, perturb: bool = False):
        if not isinstance(mix, MixDesign):
            raise ValueError(f"mix must be a MixDesign, got {mix!r}")
        d = SIZES[check_size(size)]
        self.mix, self.temperature_c, self.size = mix, v.real("temperature_c", temperature_c), size
        self.diameter = v.positive("diameter", d["diameter"] if diameter is None else diameter)
        self.n_stones = check_stones(d["n_stones"] if n_stones is None else n_stones)
        self.gyrations = d["gyrations"] if gyrations is None else gyrations
        if int(self.gyrations) != self.gyrations or self.gyrations < 1:
            raise ValueError(f"gyrations = {gyrations!r} is outside the valid range: integers >= 1")
        self.gyrations = int(self.gyrations)
        self.pressure = v.positive("pressure", pressure)
        self.ramp_time = v.positive("ramp_time", ramp_time)
        self.tilt = math.radians(v.in_range("tilt_deg", tilt_deg, 0.0, 10.0, lo_open=True))
        self.speed = v.positive("speed_rev_s", speed_rev_s)
        self.mass_scaling = None if mass_scaling is None else v.positive("mass_scaling", mass_scaling)
        resolve_scaling_radius(mass_scaling_radius, np.ones(1))     # validates the choice
        self.mass_scaling_radius = mass_scaling_radius
        self.dt = None if dt is None else v.positive("dt", dt)
        self.dt_safety = v.in_range("dt_safety", dt_safety, 0.0, 1.0, lo_open=True)
        self.seed, self.law, self.fracture = check_seed(seed), check_law(law), fracture
        check_temperature(self.temperature_c, self.law)
        self.inertial_target = v.positive("inertial_target", inertial_target)
        self.relaxation_target = check_relaxation_target(relaxation_target, self.mass_scaling)
        self.num_threads = num_threads
        self.converged = v.flag("converged", converged)
        self.perturb = v.flag("perturb", perturb)
        if self.converged:
            given = {"mass_scaling": (mass_scaling, None),
                     "mass_scaling_radius": (mass_scaling_radius, "mean"),
                     "dt": (dt, None), "dt_safety": (dt_safety, DT_SAFETY),
                     "relaxation_target": (relaxation_target, None)}
            for name, (val, default) in given.items():
                if val != default:
                    raise ValueError(f"{name} = {val!r} does not go with converged=True, which sets "
                                     f"the test's S and step itself ({CONVERGED_SCALING}); valid: "
                                     f"{name} = {default!r}")
        fg = (1, self.gyrations) if force_gyrations is None else tuple(force_gyrations)
        for g in fg:
            if int(g) != g or not 0 <= g <= self.gyrations:
                raise ValueError(f"force_gyrations contains {g!r}: valid range integers "
                                 f"[0, {self.gyrations}]")
        self.force_gyrations = tuple(sorted({int(g) for g in fg}))

    @property
    def omega(self) -> float:
        return 2.0 * math.pi * self.speed

    def strain_rate(self) -> float:
        """Shear rate of the gyration, 2 w a (§10.2: about 0.11 /s)."""
        return 2.0 * self.omega * self.tilt

    def _prepare(self, progress, tilt=None, checkpoint=None, saved=None, t_start=None):
        """The settled sample with the plate parked above it; with a checkpoint, settling writes
        to it when due; with ``saved`` (a checkpoint's content) the sample is rebuilt from this
        scene's options and the saved simulation and record put in (its settling continued if
        the checkpoint was taken during it)."""
        tilt = self.tilt if tilt is None else tilt
        s = self.mass_scaling or (lambda d: quasi_static_mass_scaling(
            self.strain_rate(), d, self.mix.stone.density, self.pressure, self.inertial_target))
        plate = PlaneWall((0, 0, 10.0), (0, 0, -1), mass=1.0,
                          gyration=(tilt, 0.0, 0.0) if tilt > 0 else None)
        smp = build_sample(self.mix, temperature_c=self.temperature_c, n_stones=self.n_stones,
                           container=("cylinder", self.diameter), mass_scaling=s, seed=self.seed,
                           mass_scaling_radius=self.mass_scaling_radius, extra_walls=[plate],
                           law=self.law, fracture=self.fracture, dt=self.dt, dt_safety=self.dt_safety,
                           num_threads=self.num_threads, relaxation_target=self.relaxation_target,
                           progress=progress)
        if 2 * float(smp.sim.state.radius.max()) >= self.diameter:
            raise ValueError("the largest particle does not fit the mould")
        settled_sample(smp, progress=progress, checkpoint=checkpoint, saved=saved, t_start=t_start)
        par = smp.parameters
        par["inertial_number"] = inertial_number(self.strain_rate(), par["mean_stone_diameter_m"],
                                                 par["mass_scaling"] * self.mix.stone.density,
                                                 self.pressure)
        return smp

    def _rescale(self, smp: Sample) -> None:
        """Run a given sample (or, with converged=True, the settled sample) at this scene's
        explicit mass_scaling and graded radius (D21; converged: ``CONVERGED_SCALING``), when
        they differ from the sample's (dt scaled with the critical step,
        Simulation.set_mass_scaling), and at this scene's explicit dt, when given (refused above
        the critical step estimate), or else at this scene's dt_safety, when it is not the
        sample's (dt_safety x the normal estimate at the new S, ``safe_step``)."""
        st = smp.sim.state
        par = smp.parameters
        test = CONVERGED_SCALING if self.converged else {
            "mass_scaling": self.mass_scaling, "mass_scaling_radius": self.mass_scaling_radius,
            "dt_safety": self.dt_safety}
        s_new = test["mass_scaling"] or st.mass_scaling
        r_new = resolve_scaling_radius(test["mass_scaling_radius"], smp.stone_radii)
        safety = test["dt_safety"]
        # the sample's dt_safety: a sample made before the record had it was made at the
        # default; None: made with an explicit dt (kept, scaled with the estimate, unless this
        # scene asks for a dt_safety of its own)
        sample_safety = par.get("dt_safety", DT_SAFETY)
        new_safety = (self.dt is None and safety != sample_safety
                      and (sample_safety is not None or safety != DT_SAFETY))
        same_dt = (self.dt is None or self.dt == smp.sim.dt) and not new_safety
        if s_new == st.mass_scaling and r_new == st.mass_scaling_radius and same_dt:
            return
        if s_new != st.mass_scaling or r_new != st.mass_scaling_radius:
            par["settle_mass_scaling"] = par["mass_scaling"]
            par["settle_mass_scaling_radius_m"] = par.get("mass_scaling_radius_m")
        if not same_dt:
            par["settle_dt"] = par["dt"]
        dt = self.dt
        if new_safety:
            # the estimates at the new S and radius (a refused step leaves the sample as it was)
            old = (st.mass_scaling, st.mass_scaling_radius)
            st.set_mass_scaling(s_new, r_new)
            est = smp.law.critical_time_step(st)
            st.set_mass_scaling(*old)
            dt = safe_step(safety, est)
        smp.sim.set_mass_scaling(s_new, dt=dt, radius=r_new)
        if self.dt is not None:
            par["dt_safety"] = None
        elif new_safety:
            par["dt_safety"] = safety
        par.update({"mass_scaling": s_new, "mass_scaling_radius_m": r_new, "dt": smp.sim.dt,
                    "mass_scaling_max_factor": float(np.max(st.mass_scaling_factor)),
                    "inertial_number": inertial_number(self.strain_rate(), par["mean_stone_diameter_m"],
                                                       s_new * self.mix.stone.density, self.pressure),
                    "relaxation_number": relaxation_number(smp.law, 0.5 * par["mean_stone_diameter_m"],
                                                           self.mix.stone.density, s_new)})

    def prepare(self, progress: bool = True) -> Sample:
        """The settled sample with the plate parked above it (what ``run`` starts from)."""
        return self._prepare(progress)

    def run(self, progress: bool = True, sample: Sample | None = None, checkpoint=None,
            resume: bool = False) -> GyratoryResult:
        """Prepare (or take ``sample`` from ``prepare``; it is used up) and run the test. With a
        sample and an explicit mass_scaling (or mass_scaling_radius), the test runs at that S
        (dt x sqrt(S / S_sample) for uniform scaling): the same settled sample at several S
        isolates what S does to the test itself; with a sample and an explicit dt, the test runs
        at that dt (the same sample at several dt: what dt does).

        checkpoint: a ``SceneCheckpoint`` (or a path: one every 10 min of wall time) written
        during settling and the test, deleted when the run ends; resume=True continues the run
        of that checkpoint (this scene built with the same options; the threads may differ) to
        the final state an uninterrupted run reaches, bit for bit. Built with fewer gyrations
        than the stopped run (at least those its checkpoint has begun), the resumed run ends
        after them: the results so far, the same as a run started with that many."""
        from ..progress import progress_bar

        ck, saved, st, t_start, resumed = start_run(checkpoint, resume, sample)
        if sample is None:
            smp = self._prepare(progress, checkpoint=ck, saved=saved, t_start=t_start)
            if self.converged:          # (a resumed test: its record is at the test's S already)
                self._rescale(smp)
        else:
            smp = sample
            self._rescale(smp)
        sim = smp.sim
        k = smp.extra_walls[0]
        area = math.pi / 4.0 * self.diameter**2
        dt = sim.dt
        per_gyr = int(round(1.0 / (self.speed * dt)))
        chunk = max(1, per_gyr // 100)
        ramp_steps = int(round(self.ramp_time / dt))
        total = ramp_steps + self.gyrations * per_gyr
        vm = smp.material_volume
        from ..frames import FrameRecorder

        ticks = -(-ramp_steps // chunk) + self.gyrations * -(-per_gyr // chunk)
        if st is not None and st["phase"] == "test":
            run = st["run"]            # where the test stood, and its records so far
            for key in ("wall_forces", "stone_wall_forces"):    # (older checkpoints: none)
                run.setdefault(key, {})
            run.setdefault("stiffness_ratio_max", 0.0)
            # a resumed run may end earlier than it was started to (its results so far), but
            # not before the end of the gyration its checkpoint is in
            begun = gyrations_begun(run)
            if self.gyrations < begun:
                raise ValueError(f"gyrations = {self.gyrations} is below the {begun} gyration(s) the "
                                 f"checkpoint has begun: valid range [{begun}, inf) for this resumed run")
        else:
            if self.perturb:            # (a resumed test: its checkpoint holds the moved stones)
                perturb_positions(smp)
            place_plate(smp, self.diameter, self.tilt)
            z_top = float(sim.wall_position(k)[2]) + 0.5 * self.diameter * math.tan(self.tilt) + 2e-3
            run = {"stage": "ramp", "done": 0, "g": 0, "t0": sim.time, "z_top": z_top,
                   "series": {"time": [], "height": [], "pressure": [], "applied_pressure": []},
                   "gyration": [], "air_voids": [], "height": [], "fractured": [], "forces": {},
                   "stone_forces": {}, "wall_forces": {}, "stone_wall_forces": {},
                   "ke_ratio": [], "timings": {**smp.parameters.get("timings", {}), "gyrations_s": []},
                   "stage_elapsed": 0.0, "stiffness_ratio_max": 0.0}
        series, timings = run["series"], run["timings"]
        frames = FrameRecorder(
            sim, ticks=ticks, walls=lambda: [{"kind": "plane", "point": sim.wall_position(k).tolist(),
                                              "normal": sim.wall_normal(k).tolist()}],
            geometry={"scene": "gyratory", "x_range": [-0.5 * self.diameter, 0.5 * self.diameter],
                      "z_range": [0.0, run["z_top"]], "y_centre": 0.0,
                      "slab_half_width": 0.25 * self.diameter})
        if st is not None and st["phase"] == "test":
            if saved["frames"] is not None:
                frames.restore(saved["frames"], st["frame_count"])
        else:
            frames.take("start")
        phase = {"label": "ramp" if run["g"] == 0 and run["stage"] == "ramp" else f"gyration {run['g'] + 1}"}

        def record(applied):
            series["time"].append(sim.time)
            series["height"].append(float(sim.wall_position(k)[2]))
            series["pressure"].append(float(sim.wall_force(k)[2]) / area)
            series["applied_pressure"].append(applied)
            run["stiffness_ratio_max"] = max(run["stiffness_ratio_max"], sim.stiffness_ratio())
            frames.tick(phase["label"])

        def voids():
            return cylinder_air_voids(vm, self.diameter, float(sim.wall_position(k)[2]))

        clock = StageClock(ck, smp, run, t_start, resumed, frames)
        bar = progress_bar(total, "gyratory", enabled=progress,
                           initial=(ramp_steps if run["stage"] == "test" else 0) + run["g"] * per_gyr
                           + run["done"])
        if run["stage"] == "ramp":
            ramp_plate(sim, k, self.pressure, area, self.ramp_time, chunk, bar, record,
                       t0=run["t0"], done=run["done"], after=clock.after)
            sim.set_wall_force(k, (0.0, 0.0, -self.pressure * area))
            timings["ramp_s"] = clock.elapsed()
            # 2. gyration: the tilt turns from phase 0 at this instant
            sim.set_wall_gyration(k, self.tilt, self.omega, -self.omega * sim.time)
            run.update({"stage": "test", "done": 0, "gyration": [0], "air_voids": [voids()],
                        "height": [float(sim.wall_position(k)[2])],
                        "fractured": [int(np.count_nonzero(sim.fracture_state.fractured))]})
            if 0 in self.force_gyrations:
                run["forces"]["0"] = normalised_contact_forces(sim).tolist()
                run["stone_forces"]["0"] = normalised_contact_forces(sim, "stone").tolist()
                run["wall_forces"]["0"] = normalised_wall_forces(sim).tolist()
                run["stone_wall_forces"]["0"] = normalised_wall_forces(sim, "stone").tolist()
            clock.next_stage()
        while run["g"] < self.gyrations:
            g = run["g"] + 1
            phase["label"] = f"gyration {g}"
            advance_in_chunks(sim, per_gyr, chunk, bar, lambda: record(self.pressure), done=run["done"],
                              after=clock.after)
            timings["gyrations_s"].append(clock.elapsed())
            e = sim.energy()
            stored = e["elastic"]
            run["ke_ratio"].append((e["kinetic"] + e["rotational"]) / stored if stored > 0 else math.inf)
            run["gyration"].append(g)
            run["air_voids"].append(voids())
            run["height"].append(float(sim.wall_position(k)[2]))
            run["fractured"].append(int(np.count_nonzero(sim.fracture_state.fractured)))
            if g in self.force_gyrations:
                run["forces"][str(g)] = normalised_contact_forces(sim).tolist()
                run["stone_forces"][str(g)] = normalised_contact_forces(sim, "stone").tolist()
                run["wall_forces"][str(g)] = normalised_wall_forces(sim).tolist()
                run["stone_wall_forces"][str(g)] = normalised_wall_forces(sim, "stone").tolist()
            run["g"], run["done"] = g, 0
            clock.next_stage()
        bar.close()
        frames.finish(phase["label"])
        if ck is not None:
            ck.remove()
        ser = {key: np.asarray(val) for key, val in series.items()}
        height = run["height"]
        gyrating = ser["time"] > run["t0"] + self.ramp_time + 0.1 / self.speed
        p_dev = ser["pressure"][gyrating] / self.pressure - 1.0
        checks = {"inertial_number": smp.parameters["inertial_number"],
                  "kinetic_to_elastic_max": float(np.max(run["ke_ratio"])),
                  "pressure_mean_deviation": float(np.mean(p_dev)) if p_dev.size else 0.0,
                  "pressure_rms_deviation": float(np.sqrt(np.mean(p_dev**2))) if p_dev.size else 0.0,
                  "particles_outside_mould": _outside(sim, self.diameter, height[-1]),
                  # the stiffest contact met at the records (every 1/100 gyration), as dt^2 k / m*
                  # (stable below 4), and the factor dt could grow by before it went unstable
                  "stiffness_ratio_max": run["stiffness_ratio_max"],
                  "dt_headroom": (2.0 / math.sqrt(run["stiffness_ratio_max"])
                                  if run["stiffness_ratio_max"] > 0.0 else math.inf)}
        params = {"scene": "gyratory", "size": self.size, "diameter_m": self.diameter,
                  "diameter_placeholder": True, "gyrations": self.gyrations, "pressure_pa": self.pressure,
                  "ramp_time_s": self.ramp_time, "tilt_deg": math.degrees(self.tilt),
                  "speed_rev_s": self.speed, "plate_mass_kg": sim.wall_mass(k),
                  "plate_mass_placeholder": True, "steps_per_gyration": per_gyr,
                  "inertial_target": self.inertial_target, "converged": self.converged,
                  "perturbed": self.perturb,
                  **smp.parameters, "timings": timings,
                  "resumed_from_checkpoint": resumed}
        forces = {int(g): np.asarray(f, dtype=float) for g, f in run["forces"].items()}
        stone_forces = {int(g): np.asarray(f, dtype=float) for g, f in run["stone_forces"].items()}
        # (a checkpoint written before the wall records existed has none)
        walls = {key: {int(g): np.asarray(f, dtype=float) for g, f in run.get(key, {}).items()}
                 for key in ("wall_forces", "stone_wall_forces")}
        return GyratoryResult(np.asarray(run["gyration"]), np.asarray(run["air_voids"]), np.asarray(height),
                              np.asarray(run["fractured"]), ser, forces, params, checks, smp,
                              time.perf_counter() - t_start, frames, stone_forces,
                              walls["wall_forces"], walls["stone_wall_forces"])


def gyrations_begun(run: dict) -> int:
    """The gyrations a checkpointed test record (``run``) has finished, plus the one it is in."""
    return run["g"] + (1 if run["stage"] == "test" and run["done"] > 0 else 0)


def place_plate(smp: Sample, diameter: float, tilt: float) -> None:
    """Give the scene's plate its mass (PLACEHOLDER: the sample's inertial mass) and place it
    clear of the sample: its lowest rim point 0.1 mm above the highest material point."""
    sim, k = smp.sim, smp.extra_walls[0]
    sim.set_wall_mass(k, float(np.sum(sim.state.inertial_mass)))
    sim.place_wall(k, (0.0, 0.0, smp.top() + 0.5 * diameter * math.tan(tilt) + 1e-4))
    sim.set_wall_velocity(k, (0.0, 0.0, 0.0))


def ramp_plate(sim, k: int, pressure: float, area: float, ramp_time: float, chunk: int, bar,
               record, t0: float | None = None, done: int = 0, after=None) -> None:
    """Ramp the plate's applied pressure linearly from 0 to ``pressure`` over ``ramp_time``
    (piecewise constant over chunks of ``chunk`` steps, each at its mid-time value), calling
    record(applied pressure) after every chunk; ends with the full pressure applied. A ramp
    resumed from a checkpoint: its start time ``t0`` and the steps ``done`` (see
    ``advance_in_chunks``)."""
    dt, t0 = sim.dt, sim.time if t0 is None else t0
    applied = [0.0]

    def set_force(n):
        applied[0] = pressure * min(1.0, (sim.time + 0.5 * n * dt - t0) / ramp_time)
        sim.set_wall_force(k, (0.0, 0.0, -applied[0] * area))

    advance_in_chunks(sim, int(round(ramp_time / dt)), chunk, bar, lambda: record(applied[0]),
                      before=set_force, done=done, after=after)
    sim.set_wall_force(k, (0.0, 0.0, -pressure * area))


def advance_in_chunks(sim, steps: int, chunk: int, bar, record, before=None, done: int = 0,
                      after=None) -> None:
    """Advance ``steps`` steps in chunks of at most ``chunk``: before(n) ahead of each chunk,
    then the progress bar, record() and after(steps done so far) after it. ``done``: steps of
    these already done (a multiple of ``chunk``: a run resumed from a checkpoint written by
    ``after``) — the chunks left are the ones an uninterrupted run makes."""
    if done % chunk and done != steps:
        raise ValueError(f"done = {done} is not a multiple of chunk = {chunk}")
    left = int(steps) - int(done)
    while left > 0:
        n = min(chunk, left)
        if before is not None:
            before(n)
        sim.advance(n)
        left -= n
        bar.update(n)
        record()
        if after is not None:
            after(int(steps) - left)


def _outside(sim, diameter, plate_height) -> int:
    """Particles whose centre has left the mould (radially, below the floor or above the plate)."""
    x = sim.state.x
    rho = np.hypot(x[:, 0], x[:, 1])
    bad = (rho > 0.5 * diameter) | (x[:, 2] < 0.0) | (x[:, 2] > plate_height + 1e-3)
    return int(np.count_nonzero(bad))
