"""A settled sample of a mix in a container: what every laboratory scene starts from (§9.1).

``prepare_sample`` draws the stones of a ``MixDesign`` (seeded), gets the film thickness t from
Eq (1) and the binder volume fraction phi_b, builds the contact law (the binder-film law with the
binder at the chosen temperature scaled by phi_b; or, for the binder-free control case, plain
Hertz-Mindlin on the stones), places a random gas at 30 % (§9.1) in the container and
settles it under gravity. Extra walls of the scene (a plate, a strip) are created with the
simulation, parked out of reach, and moved into place by the scene.

Mass scaling (§10.2, D12): ``quasi_static_mass_scaling`` returns the largest S (one
significant digit, rounded down) with inertial number I = gamma_dot d sqrt(S rho / P) at or below
the target (default 1e-3, the quasi-static limit); the scene reports I with its results, and
beside it ``relaxation_number``: the binder's shortest relaxation time over the period of a stone
on its film at that S, which the inertial number does not see (§10.2).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .. import _validate as v
from ..contacts.binder_film import BinderFilmContact
from ..contacts.hertz_mindlin import HertzMindlin
from ..contacts.protocol import limiting_spring
from ..engine import CylinderWall, ParticleState, PlaneWall, Simulation, open_box
from ..fracture import StoneFracture, WeibullStrength
from ..materials import Binder
from ..mix import MixDesign
from .packing import SettleResult, random_gas, settle

__all__ = ["MixMaterials", "Sample", "binder_film_law", "hertz_control_law", "law_label", "prepare_sample",
           "build_sample", "settle_sample", "quasi_static_mass_scaling", "inertial_number",
           "resolve_scaling_radius", "relaxation_number", "relaxation_mass_scaling"]

SIZES = ("quick", "paper")
#: how figures name each law's curve
LAW_LABELS = {"binder_film": "binder-film model", "burgers": "Burgers model",
              "hertz_mindlin": "Hertz-Mindlin (no binder)"}


def law_label(parameters: dict) -> str:
    """A run's law for legends and titles (LAW_LABELS), with the confined film of D20 and a twist
    other than D18's at every contact named."""
    p = parameters
    label = LAW_LABELS.get(p.get("law"), p.get("law"))
    lp = p.get("law_parameters", {})
    if lp.get("film_law") == "confined":
        label += ", confined film"
    if lp.get("twist", True) is not True:
        label += ", twist at pairs only" if lp["twist"] == "pairs" else ", no twist"
    return label


def run_title(parameters: dict) -> str:
    """A figure title with a run's key parameters: scene, stones, mix, binder content,
    temperature, mass scaling and law on two lines (a one-panel figure is narrow), e.g.
    'gyratory: 300 stones, SMA11 6 % binder,' / '150 °C, S = 300, binder-film model'."""
    p = parameters
    mix = p.get("mix", {})
    law = law_label(p)
    return (f"{p.get('scene', '')}: {p.get('n_stones')} stones, {mix.get('gradation')} "
            f"{100 * mix.get('binder_content', float('nan')):g} % binder,\n{p.get('temperature_c'):g} °C, "
            f"S = {p.get('mass_scaling'):g}, {law}")


def inertial_number(strain_rate: float, diameter: float, density: float, pressure: float) -> float:
    """I = gamma_dot d sqrt(rho / P) (GDR MiDi 2004); rho the inertial (scaled) density."""
    return strain_rate * diameter * math.sqrt(density / pressure)


def quasi_static_mass_scaling(strain_rate: float, diameter: float, density: float, pressure: float,
                              target: float = 1e-3) -> float:
    """The largest S, rounded down to one significant digit (and at least 1), with
    I(S) = gamma_dot d sqrt(S rho / P) <= target."""
    for name, val in (("strain_rate", strain_rate), ("diameter", diameter), ("density", density),
                      ("pressure", pressure), ("target", target)):
        v.positive(name, val)
    return _one_digit_down((target / (strain_rate * diameter)) ** 2 * pressure / density)


def _one_digit_down(s_max: float) -> float:
    """s_max rounded down to one significant digit, and at least 1 (the real mass)."""
    if s_max < 1.0:
        return 1.0
    mag = 10.0 ** math.floor(math.log10(s_max))
    return math.floor(s_max / mag) * mag


def relaxation_number(law, stone_radius: float, density: float, mass_scaling: float) -> float | None:
    """Rx = tau_1 / T (§10.2, DERIVED): the binder's shortest relaxation time against the period
    T = 2 pi sqrt(m* S / k0) of two equal stones of radius r, m* = (1/2)(4 pi/3) rho r^3, on the
    glassy stiffness of their film at h = t/2,

        k0 = dF/dh = (3/2) C sqrt(R0b) G0 sqrt(h),   1/R0b = 2/(r + t),  C = 8/3

    (the film's Lee-Radok force at G(0), a loading faster than every relaxation). Rx well below 1:
    at this S the film is a dashpot to the stones' motion; Rx above a few: a glassy spring, as at
    the real mass. Mass scaling moves Rx as 1/sqrt(S). None for a law without a binder film."""
    if not getattr(law, "has_film", False):
        return None
    r = v.positive("stone_radius", stone_radius)
    rho = v.positive("density", density)
    s = v.positive("mass_scaling", mass_scaling)
    h = 0.5 * law.film_thickness
    r_b = float(law.binder_contact_radius(np.array([r, r])))
    k0 = 1.5 * law.prefactor(False) * math.sqrt(r_b) * law.binder.shear_modulus_0 * math.sqrt(h)
    m_star = 0.5 * rho * 4.0 / 3.0 * math.pi * r ** 3
    period = 2.0 * math.pi * math.sqrt(m_star * s / k0)
    return float(min(law.binder.taus)) / period


def relaxation_mass_scaling(law, stone_radius: float, density: float, target: float) -> float:
    """The largest S, rounded down to one significant digit (and at least 1), with
    relaxation_number(S) = Rx(1) / sqrt(S) >= target: S <= (Rx(1) / target)^2. At S = 1 (the
    real mass) Rx can be below the target: the record's relaxation_number says so."""
    target = v.positive("target", target)
    rx1 = relaxation_number(law, stone_radius, density, 1.0)
    if rx1 is None:
        raise ValueError(f"relaxation_target = {target!r} needs a law with a binder film; "
                         f"{type(law).__name__} has none (valid: None)")
    return _one_digit_down((rx1 / target) ** 2)


def check_relaxation_target(relaxation_target, mass_scaling) -> float | None:
    """relaxation_target None or > 0; it chooses S, so not beside an explicit mass_scaling."""
    if relaxation_target is None:
        return None
    relaxation_target = v.positive("relaxation_target", relaxation_target)
    if mass_scaling is not None and not callable(mass_scaling):
        raise ValueError(f"relaxation_target = {relaxation_target!r} chooses S; with an explicit "
                         f"mass_scaling = {mass_scaling!r} give None")
    return relaxation_target


@dataclass
class Sample:
    """A settled sample: the simulation, its stones and every choice made to build it."""

    sim: Simulation
    stone_radii: np.ndarray
    film_thickness: float
    law: object
    parameters: dict
    settle: SettleResult | None         # None: built, not yet settled (build_sample)
    extra_walls: list        # indices of the scene's walls in sim.walls
    settled_x: np.ndarray | None = None     # positions at the end of settling
    materials: MixMaterials | None = None   # what the law was built from

    @property
    def material_volume(self) -> float:
        """sum (4 pi/3) R_i^3 of the simulated particles (§1.1): with the binder film R = r + t,
        stones + binder + fines (Eq 1); with a law on the bare stones (Burgers, D16; the Hertz
        control) the stones alone, so that the binder content does not enter."""
        return 4.0 / 3.0 * math.pi * math.fsum(self.sim.state.radius ** 3)

    def top(self) -> float:
        """The highest material point max(z_i + R_i) [m]."""
        s = self.sim.state
        return float(np.max(s.x[:, 2] + s.radius))


@dataclass(frozen=True)
class MixMaterials:
    """What a law factory gets to build a scene's law from (``law=`` of the scenes): the mix, the
    binder temperature, the stone material, the binder at that temperature scaled by the binder
    volume fraction phi_b (§7), the film thickness t of Eq (1) and phi_b, all from the sample's
    own stones."""

    mix: MixDesign
    temperature_c: float
    stone: object
    binder: Binder
    film_thickness: float
    binder_volume_fraction: float


def binder_film_law(materials: MixMaterials, **options) -> BinderFilmContact:
    """The paper's law for a sample: BinderFilmContact(stone, binder, t, **options) (the default
    ``law`` of every scene; e.g. ``law=lambda m: binder_film_law(m, surface_energy=20.0)``)."""
    return BinderFilmContact(materials.stone, materials.binder, materials.film_thickness, **options)


def hertz_control_law(materials: MixMaterials, friction: float = 0.7) -> HertzMindlin:
    """The binder-free control case: Hertz-Mindlin on the bare stones (restitution 0.5,
    PLACEHOLDER) with ``friction`` (default 0.7 as between stones)."""
    return HertzMindlin(youngs_modulus=materials.stone.youngs_modulus,
                        poisson_ratio=materials.stone.poisson_ratio, restitution=0.5,
                        friction=v.non_negative("friction", friction))


def _law_record(law) -> dict:
    """The law's scalar parameters (nested materials by their class name)."""
    import dataclasses

    out = {}
    for f in dataclasses.fields(law):
        val = getattr(law, f.name)
        out[f.name] = val if isinstance(val, (int, float, str, bool)) else type(val).__name__
    return out


def prepare_sample(mix: MixDesign, **options) -> Sample:
    """Stones of ``mix`` -> gas at 30 % in ``container`` -> settled under gravity:
    ``settle_sample(build_sample(mix, **options))`` (the options: ``build_sample``'s)."""
    progress = options.get("progress", True)
    return settle_sample(build_sample(mix, **options), progress=progress)


DT_SAFETY = 0.2     # PLACEHOLDER (§10.1: 0.1-0.2 of the normal estimate)


def safe_step(dt_safety: float, estimates: dict) -> float:
    """dt = dt_safety x the normal estimate of a law's critical time step (``estimates``: the
    law's ``critical_time_step``; without a "normal" entry, its overall "stiffness" one), at most
    its "contact" step (Burgers: its shortest contact over the steps it needs). A step above the
    overall estimate (the stiffest spring: for the binder film's Mindlin spring about 0.56 of the
    normal one) is refused, naming dt_safety and its valid range for these estimates."""
    v.in_range("dt_safety", dt_safety, 0.0, 1.0, lo_open=True)
    normal = estimates.get("normal", estimates["stiffness"])
    step = dt_safety * normal
    if step > estimates["stiffness"]:
        raise ValueError(f"dt_safety = {dt_safety:g} is outside the valid range (0, "
                         f"{estimates['stiffness'] / normal:.3g}] for this sample: {dt_safety:g} x the "
                         f"normal estimate {normal:.3g} s is above the critical time step of "
                         f"{limiting_spring(estimates)} ({estimates['stiffness']:.3g} s)")
    return min(step, estimates.get("contact", math.inf))


def build_sample(mix: MixDesign, *, temperature_c: float, n_stones: int, container: tuple,
                 mass_scaling, seed: int, mass_scaling_radius=None, law=None,
                 fracture: bool | None = None, extra_walls=(),
                 dt: float | None = None, dt_safety: float = DT_SAFETY, settle_threshold: float = 1e-6,
                 settle_damping: float = 0.2, settle_speed: float | None = None,
                 settle_mass_scaling: float = 1.0, num_threads: int | None = None,
                 relaxation_target: float | None = None, progress: bool = True) -> Sample:
    """Stones of ``mix`` -> gas at 30 % in ``container``, not yet settled (``settle`` None).

    law: None (the paper's binder-film law, ``binder_film_law``), a contact law object, or a
    factory ``f(MixMaterials) -> law``. The particles are what the law acts on
    (``law.particle_radius``: stone + film for the binder film; the bare stones otherwise, as the
    paper's Burgers runs, D16). mass_scaling: S, or a function of the stones' mean diameter
    giving S (the scenes: the inertial number, §10.2); relaxation_target: with such a function, S
    is also at most ``relaxation_mass_scaling`` of the mean stone radius (the relaxation number
    at or above the target, §10.2). mass_scaling_radius: the reference radius
    r_ref of graded mass scaling (D21; ``resolve_scaling_radius``): None (uniform), "mean" or
    "max" of the stone radii, or a radius [m]. fracture: None checks fracture if the law
    supports it; True demands it. container: ("cylinder", diameter) with a floor at z = 0 and the
    axis on z, or ("box", length, width) with the open box of ``engine.open_box``. extra_walls:
    walls the scene moves later (created now, so each has its contact history from the start).
    dt: default dt_safety x the normal estimate of the law's critical time step (``safe_step``;
    §10.1 suggests 0.1-0.2, a PLACEHOLDER; the tangential limit, about 0.56 of the normal one
    for the binder film's Mindlin spring, is then almost 3x away): a dt_safety that puts the step
    above the law's overall estimate is refused, and the step is never above the law's "contact"
    step (a law that says how many steps a contact needs: Burgers' steps_per_contact).
    settle_speed: also require the mean particle speed below this [m/s] before the sample counts
    as settled (the settling options are kept in the record for ``settle_sample``).
    settle_mass_scaling: the settling runs at this multiple of S, its dt grown by the law's
    critical-step estimate (sqrt of the factor for uniform scaling); then S and dt are the
    scene's again. A binder sample's settling ends in a
    slow creep under its own weight, which is quasi-static: its simulated time hardly depends on
    S, its steps fall as 1/sqrt(S) (benchmarks/cft_settle_scaling.py measures what this buys
    and what it changes). The parameter record is written once, from the objects.
    """
    if not isinstance(mix, MixDesign):
        raise ValueError(f"mix must be a MixDesign, got {mix!r}")
    if int(n_stones) != n_stones or n_stones < 2:
        raise ValueError(f"n_stones = {n_stones!r} is outside the valid range: integers >= 2")
    v.in_range("dt_safety", dt_safety, 0.0, 1.0, lo_open=True)
    dt_given = dt
    v.positive("settle_mass_scaling", settle_mass_scaling)
    t_prepare = time.perf_counter()
    rng = np.random.default_rng(seed)
    radii, film, vols = mix.sample(n=int(n_stones), rng=rng)
    materials = MixMaterials(mix, temperature_c, mix.stone,
                             Binder.at_temperature(temperature_c, interpolate=True).scaled(
                                 vols.binder_volume_fraction), film, vols.binder_volume_fraction)
    if law is None:
        law = binder_film_law(materials)
    elif callable(law) and not callable(getattr(law, "engine_advance", None)):
        law = law(materials)
    if not callable(getattr(law, "engine_advance", None)):
        raise ValueError(f"law must be a contact law or a factory of one (contacts/protocol.py), "
                         f"got {law!r}")
    supports = bool(getattr(law, "supports_fracture", False))
    if fracture and not supports:
        raise ValueError(f"fracture = True needs a law whose kernel applies the fracture factors; "
                         f"{type(law).__name__} has none (give fracture=None or False)")
    fracture = supports if fracture is None else bool(fracture)
    d_mean = 2.0 * float(np.mean(radii))
    s = float(mass_scaling(d_mean)) if callable(mass_scaling) else float(mass_scaling)
    v.positive("mass_scaling", s)
    if check_relaxation_target(relaxation_target, mass_scaling) is not None:
        s = min(s, relaxation_mass_scaling(law, 0.5 * d_mean, mix.stone.density, relaxation_target))
    r_ref = resolve_scaling_radius(mass_scaling_radius, radii)
    dem_radius = law.particle_radius(radii)
    film_law = bool(np.any(dem_radius != radii))
    film_density = (vols.fines_mass + vols.binder_mass) / vols.phase_volume if film_law else None
    kind = container[0]
    if kind == "cylinder":
        diameter = v.positive("diameter", container[1])
        x, gas_height = random_gas(dem_radius, diameter, packing_fraction=0.3, rng=rng, cylinder=True)
        walls = [PlaneWall((0, 0, 0), (0, 0, 1)), CylinderWall((0, 0, 0), (0, 0, 1), 0.5 * diameter)]
    elif kind == "box":
        length, width = v.positive("length", container[1]), v.positive("width", container[2])
        x, gas_height = random_gas(dem_radius, length, width, packing_fraction=0.3, rng=rng)
        walls = open_box(length, width)
    else:
        raise ValueError(f"container = {container!r}: valid kinds are 'cylinder' and 'box'")
    strength = WeibullStrength().sample(radii, rng) if fracture else None
    state = ParticleState(x, dem_radius, stone_radius=radii, density=mix.stone.density,
                          film_density=film_density, mass_scaling=s, strength=strength,
                          mass_scaling_radius=r_ref)
    limit = law.critical_time_step(state)
    dt = safe_step(dt_safety, limit) if dt is None else v.positive("dt", dt)
    all_walls = walls + list(extra_walls)
    sim = Simulation(state, law, dt=dt, walls=all_walls, gravity=(0, 0, -9.81),
                     num_threads=num_threads, fracture=StoneFracture() if fracture else None)
    if progress:
        import sys

        print(f"sample: {int(n_stones)} stones ({mix.gradation.name}, {100 * mix.binder_content:g} % binder, "
              f"cut-off {1e3 * mix.cutoff:g} mm), film t = {1e3 * film:.3f} mm, phi_b = "
              f"{vols.binder_volume_fraction:.3f}, law {law.name}, dt = {dt:.3g} s, S = {s:g}"
              + ("" if r_ref is None else f" graded below r = {1e3 * r_ref:.2f} mm") + ", threads "
              + ("auto" if num_threads is None else str(num_threads)), file=sys.stderr, flush=True)
    params = {"seed": seed, "n_stones": int(n_stones), "temperature_c": temperature_c,
              "mix": {"gradation": mix.gradation.name, "binder_content": mix.binder_content,
                      "cutoff_m": mix.cutoff, "binder_density": mix.binder_density},
              "film_thickness_m": film, "binder_volume_fraction": vols.binder_volume_fraction,
              "mean_stone_diameter_m": d_mean, "mass_scaling": s,
              "relaxation_number": relaxation_number(law, 0.5 * d_mean, mix.stone.density, s),
              "relaxation_target": relaxation_target,
              "mass_scaling_radius_m": r_ref,
              "mass_scaling_max_factor": float(np.max(state.mass_scaling_factor)),
              "law": law.name, "law_parameters": _law_record(law),
              "law_placeholders": list(getattr(law, "placeholders", ())), "fracture": fracture,
              "particles": "stone + film" if film_law else "bare stones", "film_density": film_density,
              "binder_placeholder": True, "gas_packing_fraction": 0.3, "container": list(container),
              "gas_height_m": gas_height, "settle_threshold": settle_threshold,
              "settle_damping": settle_damping, "settle_max_mean_speed": settle_speed,
              "settle_mass_scaling_factor": float(settle_mass_scaling),
              "dt": dt, "dt_safety": dt_safety if dt_given is None else None,
              "dt_stiffness_limit": limit["stiffness"], "dt_rayleigh": limit.get("rayleigh"),
              "dt_contact_limit": limit.get("contact"),
              "timings": {"prepare_s": time.perf_counter() - t_prepare}}
    return Sample(sim, radii, film, law, params, None, list(range(len(walls), len(all_walls))),
                  None, materials)


def settle_sample(smp: Sample, *, progress: bool = True, start: tuple | None = None,
                  on_check=None) -> Sample:
    """Settle a built sample (``build_sample``) under gravity with the settling options of its
    record (threshold, damping, speed); fills ``smp.settle``, ``smp.settled_x`` and the record's
    ``settle`` and ``timings``. start / on_check: see ``packing.settle`` (a resumed settling:
    its simulation is already at the settling's S). Returns the sample."""
    par = smp.parameters
    factor = par.get("settle_mass_scaling_factor", 1.0)
    t_settle = time.perf_counter()
    if factor != 1.0 and start is None:
        smp.sim.set_mass_scaling(par["mass_scaling"] * factor)
    res = settle(smp.sim, threshold=par["settle_threshold"], damping=par["settle_damping"],
                 max_mean_speed=par["settle_max_mean_speed"], max_steps=20_000_000, progress=progress,
                 start=start, on_check=on_check)
    t_settle = time.perf_counter() - t_settle
    if not res.settled:
        raise RuntimeError(f"the sample did not settle in {res.steps} steps (E_kin = "
                           f"{res.kinetic_energy:.3g} J > {res.threshold:.3g} J, or {res.floating} "
                           "particles touching nothing)")
    if factor != 1.0:
        smp.sim.set_mass_scaling(par["mass_scaling"], dt=par["dt"])
    par["settle"] = {"steps": res.steps, "time_s": res.time, "settled": res.settled,
                     "floating": res.floating}
    par["timings"]["settle_s"] = par["timings"].get("settle_s", 0.0) + t_settle
    smp.settle, smp.settled_x = res, smp.sim.state.x.copy()
    return smp


def resolve_scaling_radius(choice, stone_radii) -> float | None:
    """r_ref of graded mass scaling (D21): None -> None (uniform S), "mean" / "max" -> the mean /
    largest stone radius, a number -> that radius [m] (> 0)."""
    if choice is None:
        return None
    if isinstance(choice, str):
        c = v.choice("mass_scaling_radius", choice, ("mean", "max"))
        return float(np.mean(stone_radii) if c == "mean" else np.max(stone_radii))
    return v.positive("mass_scaling_radius", choice)


def copy_sample(sample: Sample) -> Sample:
    """An independent copy of a prepared sample (its simulation through an in-memory checkpoint,
    bit for bit): one settled sample can then be run several ways."""
    import copy
    import dataclasses

    return dataclasses.replace(sample, sim=sample.sim.copy(), parameters=copy.deepcopy(sample.parameters))


def with_twist(sample: Sample, twist) -> Sample:
    """A copy of a prepared binder-film sample whose test runs under another twist rule of the
    stored tangential vectors (``BinderFilmContact(twist=)``: True, D18; "pairs"; False;
    docs/physics.md §10.2), bit for bit the same settled state: the rule judged on one settled
    sample, without the difference of two samples each settled under its own rule."""
    import copy
    import dataclasses

    if not isinstance(sample.law, BinderFilmContact):
        raise ValueError(f"sample.law = {type(sample.law).__name__}: the twist is an option of the "
                         "binder-film law (valid: a sample of BinderFilmContact)")
    law = dataclasses.replace(sample.law, twist=twist)     # (validates twist)
    par = copy.deepcopy(sample.parameters)
    par["law_parameters"] = _law_record(law)
    return dataclasses.replace(sample, sim=sample.sim.copy(law), law=law, parameters=par)


def perturb_positions(sample: Sample) -> None:
    """Move every particle's position up by one unit in the last place, x -> nextafter(x, +inf),
    in place: the smallest change a double can make. Two runs of one settled sample that differ
    only by this differ by the chaos of the packing, not by any physics; the spread of such
    pairs is the chaos floor an error must exceed to be resolved (benchmarks/gyratory_levers.py)."""
    x = sample.sim.state.x
    x[:] = np.nextafter(x, np.inf)


def save_common(result, out_dir, scene: str, extra: dict | None = None, strips=()):
    """What every scene writes: parameters.json (every parameter, the checks, the wall time and
    ``extra``), settled.vtk and final.vtk (particles for ParaView) and sample.png; returns the
    folder."""
    from pathlib import Path

    from .. import io, viz

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    io.write_parameters(out / "parameters.json", {**result.parameters, "checks": result.checks,
                                                  "wall_time_s": result.wall_time, **(extra or {})})
    sim = result.sample.sim
    st = sim.state
    if result.sample.settled_x is not None:
        io.write_vtk(out / "settled.vtk", result.sample.settled_x, st.radius, stone_radius=st.stone_radius)
    io.write_vtk(out / "final.vtk", st.x, st.radius, stone_radius=st.stone_radius, velocity=st.v,
                 fields={"fractured": sim.fracture_state.count})
    title = "final state of " + run_title(result.parameters).replace("\n", " ")
    viz.sample_figure(st.x, st.radius, color=st.x[:, 2] * 1e3, clabel="z [mm]", strips=strips,
                      title=title).savefig(out / "sample.png", dpi=120)
    return out


def check_size(size: str) -> str:
    return v.choice("size", size, SIZES)


def check_law(law):
    """A scene's ``law``: None, a contact law (contacts/protocol.py) or a factory of one."""
    if law is None or callable(law) or callable(getattr(law, "engine_advance", None)):
        return law
    raise ValueError(f"law = {law!r} is not valid: give None (the binder-film law), a contact law "
                     "(e.g. BurgersContact(...)) or a factory f(MixMaterials) -> law")


def check_stones(n_stones) -> int:
    """A scene's stone count: an integer >= 2."""
    if isinstance(n_stones, bool) or int(n_stones) != n_stones or n_stones < 2:
        raise ValueError(f"n_stones = {n_stones!r} is outside the valid range: integers >= 2")
    return int(n_stones)


def check_seed(seed) -> int:
    """A scene's seed: an integer >= 0 (numpy's generators take no other)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed = {seed!r} is outside the valid range: integers >= 0")
    return int(seed)


def check_temperature(temperature_c: float, law) -> None:
    """With the default law the binder comes from the PLACEHOLDER table at temperature_c, which
    is interpolated and never extrapolated: refuse a temperature outside it at construction."""
    if law is None:
        Binder.at_temperature(temperature_c, interpolate=True)
