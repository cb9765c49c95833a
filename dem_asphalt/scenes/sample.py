"""A settled sample of a mix in a container: what every laboratory scene starts from (§9.1).

``prepare_sample`` draws the stones of a ``MixDesign`` (seeded), gets the film thickness t from
Eq (1) and the binder volume fraction phi_b, builds the contact law (the binder-film law with the
binder at the chosen temperature scaled by phi_b; or, for the binder-free control case, plain
Hertz-Mindlin on the stones), places a random gas at 30 % (PHYSICS §9.1) in the container and
settles it under gravity. Extra walls of the scene (a plate, a strip) are created with the
simulation, parked out of reach, and moved into place by the scene.

Mass scaling (PHYSICS §10.2, D12): ``quasi_static_mass_scaling`` returns the largest S (one
significant digit, rounded down) with inertial number I = gamma_dot d sqrt(S rho / P) at or below
the target (default 1e-3, the quasi-static limit); the scene reports I with its results.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validate as v
from ..contacts.binder_film import BinderFilmContact
from ..contacts.burgers import BurgersContact
from ..contacts.hertz_mindlin import HertzMindlin
from ..engine import CylinderWall, ParticleState, PlaneWall, Simulation, critical_time_step, open_box
from ..fracture import StoneFracture, WeibullStrength
from ..materials import Binder
from ..mix import MixDesign
from .packing import SettleResult, random_gas, settle

__all__ = ["Sample", "prepare_sample", "quasi_static_mass_scaling", "inertial_number"]

SIZES = ("quick", "paper")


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
    s_max = (target / (strain_rate * diameter)) ** 2 * pressure / density
    if s_max < 1.0:
        return 1.0
    mag = 10.0 ** math.floor(math.log10(s_max))
    return math.floor(s_max / mag) * mag


@dataclass
class Sample:
    """A settled sample: the simulation, its stones and every choice made to build it."""

    sim: Simulation
    stone_radii: np.ndarray
    film_thickness: float
    law: object
    parameters: dict
    settle: SettleResult
    extra_walls: list        # indices of the scene's walls in sim.walls
    settled_x: np.ndarray | None = None     # positions at the end of settling

    @property
    def material_volume(self) -> float:
        """sum (4 pi/3)(r + t)^3: stones + binder + fines (Eq 1)."""
        return 4.0 / 3.0 * math.pi * math.fsum((self.stone_radii + self.film_thickness) ** 3)

    def top(self) -> float:
        """The highest material point max(z_i + R_i) [m]."""
        s = self.sim.state
        return float(np.max(s.x[:, 2] + s.radius))


def prepare_sample(mix: MixDesign, *, temperature_c: float, n_stones: int, container: tuple,
                   mass_scaling: float, seed: int, extra_walls=(), binder: bool = True,
                   friction: float | None = None, fracture: bool = True, dt: float | None = None,
                   dt_safety: float = 0.2, settle_threshold: float = 1e-6,
                   settle_damping: float = 0.2, settle_speed: float | None = None,
                   surface_energy: float | None = None, burgers: BurgersContact | None = None,
                   num_threads: int | None = None, progress: bool = True) -> Sample:
    """Stones of ``mix`` -> gas at 30 % in ``container`` -> settled under gravity.

    container: ("cylinder", diameter) with a floor at z = 0 and the axis on z, or
    ("box", length, width) with the open box of ``engine.open_box``. extra_walls: walls the scene
    moves later (created now, so each has its contact history from the start). binder=False: the
    control case, Hertz-Mindlin on the bare stones (restitution 0.5, PLACEHOLDER) with
    ``friction`` (default 0.7 as between stones). dt: default dt_safety x the stiffness estimate
    of ``critical_time_step`` (PHYSICS §10.1 suggests 0.1-0.2). settle_speed: also require the
    mean particle speed below this [m/s] before the sample counts as settled. burgers: the
    comparison model instead of the binder-film law, a BurgersContact acting on the same particles
    (stone + film radius; no fracture: its kernel has no fracture factors).
    """
    if not isinstance(mix, MixDesign):
        raise ValueError(f"mix must be a MixDesign, got {mix!r}")
    if int(n_stones) != n_stones or n_stones < 2:
        raise ValueError(f"n_stones = {n_stones!r} is outside the valid range: integers >= 2")
    v.positive("mass_scaling", mass_scaling)
    v.in_range("dt_safety", dt_safety, 0.0, 1.0, lo_open=True)
    if burgers is not None and not isinstance(burgers, BurgersContact):
        raise ValueError(f"burgers must be a BurgersContact or None, got {burgers!r}")
    if burgers is not None:
        fracture = False
    rng = np.random.default_rng(seed)
    radii, film, vols = mix.sample(n=int(n_stones), rng=rng)
    params = {"seed": seed, "n_stones": int(n_stones), "temperature_c": temperature_c,
              "mix": {"gradation": mix.gradation.name, "binder_content": mix.binder_content,
                      "cutoff_m": mix.cutoff, "binder_density": mix.binder_density},
              "film_thickness_m": film, "binder_volume_fraction": vols.binder_volume_fraction,
              "mass_scaling": mass_scaling, "binder": binder, "fracture": fracture and binder,
              "gas_packing_fraction": 0.3, "settle_threshold": settle_threshold,
              "settle_damping": settle_damping, "settle_max_mean_speed": settle_speed}
    if burgers is not None:
        law = burgers
        dem_radius = radii + film
        film_density = (vols.fines_mass + vols.binder_mass) / vols.phase_volume
        params.update({"law": "burgers", "burgers": dict(vars(burgers)), "burgers_placeholder": True,
                       "film_density": film_density, "binder": False})
    elif binder:
        mat = Binder.at_temperature(temperature_c, interpolate=True).scaled(vols.binder_volume_fraction)
        kw = {} if surface_energy is None else {"surface_energy": surface_energy}
        law = BinderFilmContact(mix.stone, mat, film, **kw)
        dem_radius = radii + film
        film_density = (vols.fines_mass + vols.binder_mass) / vols.phase_volume
        params.update({"law": "binder_film", "surface_energy": law.surface_energy,
                       "binder_placeholder": True, "film_density": film_density})
    else:
        mu = 0.7 if friction is None else friction
        law = HertzMindlin(youngs_modulus=mix.stone.youngs_modulus,
                           poisson_ratio=mix.stone.poisson_ratio, restitution=0.5, friction=mu)
        dem_radius, film, film_density = radii, 0.0, None
        params.update({"law": "hertz_mindlin", "friction": mu, "restitution": 0.5,
                       "film_thickness_m": 0.0})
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
    params["container"] = list(container)
    params["gas_height_m"] = gas_height
    strength = None
    if binder and fracture and burgers is None:
        strength = WeibullStrength().sample(radii, rng)
    state = ParticleState.from_stones(x, radii, film, density=mix.stone.density,
                                      film_density=film_density, mass_scaling=mass_scaling,
                                      strength=strength)
    limit = critical_time_step(state, law)
    dt = dt_safety * limit["stiffness"] if dt is None else v.positive("dt", dt)
    params.update({"dt": dt, "dt_stiffness_limit": limit["stiffness"], "dt_rayleigh": limit["rayleigh"]})
    all_walls = walls + list(extra_walls)
    sim = Simulation(state, law, dt=dt, walls=all_walls, gravity=(0, 0, -9.81),
                     num_threads=num_threads,
                     fracture=StoneFracture() if strength is not None else None)
    res = settle(sim, threshold=settle_threshold, damping=settle_damping,
                 max_mean_speed=settle_speed, max_steps=20_000_000, progress=progress)
    params["settle"] = {"steps": res.steps, "time_s": res.time, "settled": res.settled}
    if not res.settled:
        raise RuntimeError(f"the sample did not settle in {res.steps} steps (E_kin = "
                           f"{res.kinetic_energy:.3g} J > {res.threshold:.3g} J)")
    return Sample(sim, radii, film, law, params, res, list(range(len(walls), len(all_walls))),
                  sim.state.x.copy())


def copy_sample(sample: Sample) -> Sample:
    """An independent copy of a prepared sample (its simulation through an in-memory checkpoint,
    bit for bit): one settled sample can then be run several ways."""
    import copy
    import dataclasses

    return dataclasses.replace(sample, sim=sample.sim.copy(), parameters=copy.deepcopy(sample.parameters))


def save_common(result, out_dir, scene: str, extra: dict | None = None):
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
    viz.sample_figure(st.x, st.radius, color=st.x[:, 2] * 1e3, clabel="z [mm]",
                      title=f"{scene}: final state").savefig(out / "sample.png", dpi=120)
    return out


def check_size(size: str) -> str:
    return v.choice("size", size, SIZES)
