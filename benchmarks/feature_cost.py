"""What each physical feature costs the engine (model only what a scene needs).

One scene, a dense bed of N equal particles (stone radius 3.9 mm + film 0.5 mm: R = 4.4 mm) on a
cubic lattice in a closed box (a lid on open_box: an open top lets the compressed Hertz lattice
spring apart, and its contacts open one after another, the sooner the smaller the bed), every
particle touching its six neighbours (binder-film law: films
overlapping by h = 0.06 R < 2t; Hertz on the same spheres: overlap 0.2 % of R), no gravity, the
particles given small random velocities so that every contact changes in every step; run for a
fixed number of steps with each feature set; particle-steps per second and the cost relative to
the plainest (frictionless Hertz) run.
Features: friction and rotation (Hertz-Mindlin, mu = 0.5 vs 0), the Burgers comparison law (with
its Coulomb slider, on the Hertz lattice), the binder film (Prony state,
2 branches; normal only vs with tangential stick, without and with the twist of D18), and Weibull
fracture checks (the kernel's test of every stone contact at every step and the engine's check
at its default interval; strengths so high that no stone breaks: the cost of checking alone).

    python benchmarks/feature_cost.py [--particles 8000] [--steps 2000] [--repeat 3] [--threads 1 2]
        [--features SET ...]

Instruction counts, which a shared machine does not move (one feature set a run, the engine's
``advance`` calls only: the warm-up and the timed steps):

    valgrind --tool=callgrind --toggle-collect='*advance*' python benchmarks/feature_cost.py \
        --particles 1000 --steps 200 --repeat 1 --threads 1 --features "hertz + friction"
"""

import argparse
import time

import _common
import numpy as np

from dem_asphalt.contacts import BinderFilmContact, BurgersContact
from dem_asphalt.contacts.hertz_mindlin import HertzMindlin
from dem_asphalt.engine import ParticleState, PlaneWall, Simulation, open_box
from dem_asphalt.fracture import StoneFracture
from dem_asphalt.materials import Binder, Stone

T = 0.5e-3


def bed(n, overlap, seed=0):
    """Cubic lattice of ~n spheres of radius R = 3.9 mm + T, spacing 2 R (1 - overlap / 2)."""
    rng = np.random.default_rng(seed)
    side = int(round(n ** (1 / 3)))
    big = 3.9e-3 + T
    spacing = 2 * big * (1 - 0.5 * overlap)
    grid = np.stack(np.meshgrid(*[np.arange(side)] * 3, indexing="ij"), -1).reshape(-1, 3)
    x = (grid + 0.5) * spacing
    v = rng.normal(scale=1e-3, size=x.shape)
    return x, np.full(side**3, 3.9e-3), v, side * spacing


def closed_box(width):
    """open_box with a lid at z = width: the lattice is held, so it stays in one state."""
    return open_box(width) + [PlaneWall((0, 0, width), (0, 0, -1))]


def touching_pairs(sim):
    """List pairs in contact at the last step (their rows are live)."""
    return int(np.count_nonzero(sim.contacts["live"]))


def build(feature, n, threads):
    stone = Stone()
    if feature.startswith("hertz"):
        x, r, vel, width = bed(n, 0.002)
        mu = 0.0 if "frictionless" in feature else 0.5
        law = HertzMindlin(youngs_modulus=stone.youngs_modulus, poisson_ratio=stone.poisson_ratio,
                           friction=mu)
        st = ParticleState(x, r + T, density=2650, mass_scaling=100, v=vel)
        return Simulation(st, law, dt=5e-6, walls=closed_box(width), num_threads=threads,
                          gravity=(0, 0, 0))
    if feature.startswith("burgers"):
        # the comparison law on the Hertz lattice's spheres (overlap 0.2 % of R); PLACEHOLDER
        # values, stiff enough that the lattice holds (K_m = E_m Rbar = 4.4e5 N/m)
        x, r, vel, width = bed(n, 0.002)
        law = BurgersContact(maxwell_modulus=1e8, maxwell_viscosity=1e6, kelvin_modulus=5e7,
                             kelvin_viscosity=1e6, friction=0.5)
        st = ParticleState(x, r + T, density=2650, mass_scaling=100, v=vel)
        return Simulation(st, law, dt=5e-6, walls=closed_box(width), num_threads=threads,
                          gravity=(0, 0, 0))
    x, r, vel, width = bed(n, 0.06)
    law = BinderFilmContact(stone, Binder.at_temperature(150).scaled(0.43), T,
                            twist="no twist" not in feature)
    st = ParticleState.from_stones(x, r, T, density=2650, mass_scaling=100, v=vel)
    kw = {}
    if "fracture" in feature:
        kw = {"fracture": StoneFracture(), "strength": np.full(st.n, 1e15)}
    return Simulation(st, law, dt=5e-6, walls=closed_box(width), num_threads=threads,
                      gravity=(0, 0, 0), tangential="normal only" not in feature, **kw)


FEATURES = ("hertz, frictionless", "hertz + friction", "burgers + friction", "binder film, normal only",
            "binder film + tangential, no twist", "binder film + tangential",
            "binder film + tangential + fracture checks")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--particles", type=int, default=8000)
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    p.add_argument("--repeat", type=int, default=3, help="best of this many timed runs")
    p.add_argument("--features", nargs="+", choices=FEATURES, default=list(FEATURES), metavar="SET",
                   help="the feature sets to run (default all; the first is the cost's reference)")
    a = p.parse_args(argv)
    rows = []
    for threads in a.threads:
        base = None
        for feature in a.features:
            sim = build(feature, a.particles, threads)
            sim.advance(200)                          # warm-up: first contacts, first rebuilds
            wall = float("inf")
            for _ in range(a.repeat):
                t0 = time.perf_counter()
                sim.advance(a.steps)
                wall = min(wall, time.perf_counter() - t0)
            rate = sim.state.n * a.steps / wall
            base = base or rate
            rows.append(dict(feature=feature, threads=threads, particle_steps_per_s=rate,
                             cost_vs_plain=base / rate,
                             touching_pairs_per_particle=touching_pairs(sim) / sim.state.n))
    lines = ["# Cost of each feature on one scene", "",
             f"about {a.particles} particles in a dense lattice in a closed box (6 contacts each), best of "
             f"{a.repeat} runs of {a.steps} steps after a 200-step warm-up; "
             f"environment: {_common.environment()}.", "",
             "| feature set | threads | particle-steps / s | cost vs frictionless Hertz | touching pairs "
             "/ particle at the end |",
             "|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['feature']} | {r['threads']} | {r['particle_steps_per_s']:.3g} | "
                     f"{r['cost_vs_plain']:.2f} | {r['touching_pairs_per_particle']:.2f} |")
    _common.write("feature_cost", rows, "\n".join(lines))


if __name__ == "__main__":
    main()
