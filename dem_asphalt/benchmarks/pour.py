"""The peers' Hertz-Mindlin pour scene (benchmarks/peers/README.md) run by this engine.

    python -m dem_asphalt.benchmarks.pour --scene scene.txt --steps 20000 [--threads 2] [--json out.json]

The scene file: a header "# N=.. W=.. H=.." and rows "x y z r" [m]. Box: floor z = 0 and four side
walls at x, y = 0 and W, no lid; gravity 9.81 m/s^2 along -z; material flags default to the
README's values (Y = 1e8 Pa, nu = 0.3, e = 0.5, mu = 0.5, rho = 2700 kg/m^3, dt = 1e-5 s). The
Verlet skin is the LIGGGHTS deck's neighbor distance, 0.8 mm. Prints (and writes) JSON with the
particle-steps per second of the stepping loop and the mean final height of the particle centres.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np


def read_scene(path):
    with open(path) as f:
        head = f.readline().split()
    w = float(head[2].split("=")[1])
    data = np.loadtxt(path, comments="#", ndmin=2)
    return data[:, :3], data[:, 3], w


def run(scene, steps, *, threads=None, youngs=1e8, poisson=0.3, restitution=0.5, friction=0.5,
        density=2700.0, dt=1e-5, skin=8e-4, progress=False, law="hertz_mindlin", film=2e-4):
    """law="binder_film" runs the same spheres with the binder-film law instead (stones of the
    same E and nu, a film of thickness ``film`` inside each sphere, the PLACEHOLDER 150 C binder
    scaled by phi_b = 0.43): the cost of the paper's law against plain DEM on one scene."""
    from ..contacts import BinderFilmContact
    from ..contacts.hertz_mindlin import HertzMindlin
    from ..engine import ParticleState, Simulation, open_box
    from ..materials import Binder, Stone

    x, r, w = read_scene(scene)
    walls = open_box(w)
    if law == "hertz_mindlin":
        contact = HertzMindlin(youngs, poisson, restitution, friction)
        state = ParticleState(x, r, density=density)
    elif law == "binder_film":
        contact = BinderFilmContact(Stone(youngs, poisson, density), Binder.at_temperature(150).scaled(0.43),
                                    film, friction=friction)
        state = ParticleState.from_stones(x, r - film, film, density=density)
    else:
        raise ValueError(f"law = {law!r} is not one of ('hertz_mindlin', 'binder_film')")
    sim = Simulation(state, contact, dt=dt, walls=walls, gravity=(0, 0, -9.81), skin=skin,
                     num_threads=threads)
    t0 = time.perf_counter()
    sim.run(steps=steps, record_every=max(1, steps // 20), progress=progress)
    wall_time = time.perf_counter() - t0
    n = x.shape[0]
    return {"code": "dem_asphalt", "law": law, "N": n, "steps": steps, "threads": sim.num_threads,
            "wall_time_s": wall_time, "particle_steps_per_s": n * steps / wall_time,
            "mean_height_m": float(sim.state.x[:, 2].mean()), "rebuilds": sim.rebuilds,
            "contacts": int(np.count_nonzero(sim.contacts["out"][:, :3].any(axis=1)))}



def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m dem_asphalt.benchmarks.pour",
                                description=__doc__.splitlines()[0])
    p.add_argument("--scene", required=True)
    p.add_argument("--steps", type=int, default=20000)
    p.add_argument("--threads", type=int, default=None)
    p.add_argument("--youngs", type=float, default=1e8)
    p.add_argument("--poisson", type=float, default=0.3)
    p.add_argument("--restitution", type=float, default=0.5)
    p.add_argument("--friction", type=float, default=0.5)
    p.add_argument("--density", type=float, default=2700.0)
    p.add_argument("--dt", type=float, default=1e-5)
    p.add_argument("--law", default="hertz_mindlin", choices=("hertz_mindlin", "binder_film"))
    p.add_argument("--json", default=None)
    a = p.parse_args(argv)
    out = run(a.scene, a.steps, threads=a.threads, youngs=a.youngs, poisson=a.poisson,
              restitution=a.restitution, friction=a.friction, density=a.density, dt=a.dt,
              progress=sys.stderr.isatty(), law=a.law)
    text = json.dumps(out)
    print(text)
    if a.json:
        with open(a.json, "w") as f:
            f.write(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
