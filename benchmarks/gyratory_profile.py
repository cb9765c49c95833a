"""Where a gyratory run's time goes: the kernel, neighbour rebuilds, fracture checks, Python.

One sample in the paper's 100 mm mould (SMA11, 6 %, 150 °C, 2 mm cut-off; --stones, default
2000, so that the profile takes minutes) is prepared and settled; the settled bed's own step rate
is timed on a copy (no plate); then the test (the 1 s ramp and --gyrations gyrations) runs with
the engine's parts wrapped by timers: the kernel calls (and the steps they did, and why they
stopped), Verlet rebuilds, the periodic fracture checks, the rest (Python between chunks,
recorders). The table gives each part's wall time and share and the kernel's particle-step rate
in the test against the settled bed's: the per-step cost of the compressed, gyrating bed.

    python benchmarks/gyratory_profile.py [--stones 2000] [--gyrations 1] [--threads N]
"""

import argparse
import collections
import time

import _common

from dem_asphalt.engine import simulation as simmod
from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import GyratoryCompaction
from dem_asphalt.scenes.sample import copy_sample


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--stones", type=int, default=2000)
    p.add_argument("--gyrations", type=int, default=1)
    p.add_argument("--threads", type=int, default=None, help="fixed thread count (default: adaptive)")
    a = p.parse_args(argv)
    mix = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=2e-3)
    scene = GyratoryCompaction(mix, 150, size="paper", n_stones=a.stones, gyrations=a.gyrations,
                               num_threads=a.threads)
    t0 = time.perf_counter()
    smp = scene.prepare(progress=False)
    t_prep = time.perf_counter() - t0
    bed = copy_sample(smp).sim
    bed.advance(50)
    t0 = time.perf_counter()
    bed.advance(2000)
    bed_rate = bed.state.n * 2000 / (time.perf_counter() - t0)

    sim, law = smp.sim, smp.sim.law
    wall, count = collections.defaultdict(float), collections.Counter()
    advance = law.engine_advance

    def timed_advance(ctx, k):
        t = time.perf_counter()
        done, status = advance(ctx, k)
        wall["kernel"] += time.perf_counter() - t
        count["kernel calls"] += 1
        count["kernel steps"] += done
        count[f"stops with status {status}"] += 1
        return done, status

    object.__setattr__(law, "engine_advance", timed_advance)       # the law is a frozen dataclass
    rebuild = sim._rebuild

    def timed_rebuild(*args):
        t = time.perf_counter()
        rebuild(*args)
        wall["neighbour rebuilds"] += time.perf_counter() - t
        count["rebuilds"] += 1

    sim._rebuild = timed_rebuild
    plan = sim.threads.plan

    def counted_plan(steps):
        threads, k = plan(steps)
        count[f"steps planned on {threads} thread(s)"] += k
        return threads, k

    sim.threads.plan = counted_plan
    check = simmod.check_fracture

    def timed_check(s):
        t = time.perf_counter()
        check(s)
        wall["fracture checks"] += time.perf_counter() - t
        count["fracture checks"] += 1

    simmod.check_fracture = timed_check
    try:
        t0 = time.perf_counter()
        res = scene.run(progress=False, sample=smp)
        total = time.perf_counter() - t0
    finally:
        simmod.check_fracture = check
    wall["the rest (Python between chunks, recorders, frames)"] = total - sum(wall.values())
    test_rate = sim.state.n * count["kernel steps"] / wall["kernel"]
    rows = [dict(part=k, wall_s=v, share=v / total) for k, v in wall.items()]
    lines = ["# Where a gyratory run's time goes", "",
             f"{sim.state.n} stones in the 100 mm mould, the 1 s ramp and {a.gyrations} gyration(s): "
             f"{count['kernel steps']} steps (dt = {sim.dt:.3g} s) in {total:.1f} s; prepare + settle "
             f"{t_prep:.0f} s; environment: {_common.environment()}.", "",
             "| part | wall [s] | share |", "|---|---|---|"]
    lines += [f"| {r['part']} | {r['wall_s']:.1f} | {100 * r['share']:.1f} % |" for r in rows]
    per_call = count["kernel steps"] / count["kernel calls"]
    lines += ["", f"Kernel calls {count['kernel calls']} ({per_call:.0f} steps a call), rebuilds "
              f"{count['rebuilds']} (one every "
              f"{count['kernel steps'] / max(1, count['rebuilds']):.0f} steps), fracture checks "
              f"{count['fracture checks']}; stops: "
              + ", ".join(f"{k} x{v}" for k, v in sorted(count.items()) if k.startswith("stops")) + "; "
              + ", ".join(f"{k}: {v}" for k, v in sorted(count.items()) if k.startswith("steps planned"))
              + f" (thread choice: {'fixed' if sim.threads.fixed else 'adaptive'}).",
              f"List pairs a particle: settled bed {bed.pairs.shape[0] / bed.state.n:.2f}, end of the test "
              f"{sim.pairs.shape[0] / sim.state.n:.2f}. Kernel rate: settled bed {bed_rate:.3g}, test "
              f"{test_rate:.3g} particle-steps/s ({bed_rate / test_rate:.2f}x the cost a step).",
              f"Air voids {100 * res.air_voids[0]:.2f} % after the ramp, {100 * res.air_voids[-1]:.2f} % "
              "at the end."]
    rows.append(dict(part="kernel rate ratio bed/test", wall_s=bed_rate / test_rate, share=float("nan")))
    _common.write("gyratory_profile" + ("" if a.threads is None else f"_threads{a.threads}"), rows,
                  "\n".join(lines))


if __name__ == "__main__":
    main()
