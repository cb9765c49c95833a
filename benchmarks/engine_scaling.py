"""Cost per particle-step against the number of particles, in one phase of motion.

The peers' pour (peers_pour.py) cannot show whether the cost per particle-step is flat in N: its
columns are of different heights, so after a fixed number of steps the small one has settled
(many contacts) and the large one is still falling (few). Here every N runs the same state: the
dense lattice of feature_cost.py (equal spheres, six contacts each, small random velocities, no
gravity, a closed box), Hertz-Mindlin with friction, N = side^3 for the sides given. Reported:
particle-steps per second, the cost per particle-step relative to the smallest N, the neighbour
rebuilds, and the pairs in contact per particle before and after the timed runs (the check that
every N was timed in the same state: in an open box the lattice springs apart and the small
ones lose their contacts first, which once made the large N look 1.8x as costly).

    python benchmarks/engine_scaling.py [--sides 10 20 40] [--steps 2000] [--threads 1 2]
"""

import argparse
import time

import _common
from feature_cost import build, touching_pairs


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sides", type=int, nargs="+", default=[10, 20, 40])
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    p.add_argument("--repeat", type=int, default=3, help="best of this many timed runs")
    a = p.parse_args(argv)
    rows = []
    for threads in a.threads:
        base = None
        for side in a.sides:
            sim = build("hertz + friction", side**3, threads)
            sim.advance(200)                          # warm-up: first contacts, first rebuilds
            touching0 = touching_pairs(sim) / sim.state.n
            best = None
            for _ in range(a.repeat):
                r0 = sim.rebuilds
                t0 = time.perf_counter()
                sim.advance(a.steps)
                wall = time.perf_counter() - t0
                if best is None or wall < best[0]:
                    best = (wall, sim.rebuilds - r0)
            wall, rebuilds = best
            cost = wall / (sim.state.n * a.steps)
            base = base or cost
            rows.append(dict(N=sim.state.n, threads=threads, particle_steps_per_s=1.0 / cost,
                             cost_per_particle_step_s=cost, cost_vs_smallest=cost / base,
                             rebuilds=rebuilds, pairs_per_particle=sim.pairs.shape[0] / sim.state.n,
                             touching_before=touching0, touching_after=touching_pairs(sim) / sim.state.n))
    lines = ["# Cost per particle-step against N (one phase of motion)", "",
             "dense lattice in a closed box, six contacts per particle, Hertz-Mindlin with friction, "
             f"{a.steps} steps "
             f"after a 200-step warm-up, best of {a.repeat}; environment: {_common.environment()}.",
             "", "| N | threads | particle-steps / s | cost vs smallest N | rebuilds | list pairs / "
             "particle | touching pairs / particle (before, after) |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['N']} | {r['threads']} | {r['particle_steps_per_s']:.3g} | "
                     f"{r['cost_vs_smallest']:.2f} | {r['rebuilds']} | {r['pairs_per_particle']:.2f} | "
                     f"{r['touching_before']:.2f}, {r['touching_after']:.2f} |")
    _common.write("engine_scaling", rows, "\n".join(lines))


if __name__ == "__main__":
    main()
