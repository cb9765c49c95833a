"""What the contact-end rule (D19) does to the quick gyratory test: the scene's default (a bonded
film that parts stretches into a neck, film_stretch = 1) against D4's reset (film_stretch = 0) on
the same seeded samples: air voids after the ramp, their change over the gyrations, the median and
largest F/R0^2 at the last gyration, fractures, and the wall-time ratio.

    python benchmarks/contact_end.py [--seeds 2019 7 11]      (about 1 minute a run)

Writes benchmarks/out/contact_end.csv and .md. A few seeds are not an ensemble: the table gives
the per-seed pairs and the mean of their differences with its standard error.
"""

import argparse
import math
import time

import numpy as np
from _common import environment, write

from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import GyratoryCompaction
from dem_asphalt.scenes.sample import binder_film_law

RULES = (("reset (D4)", 0.0), ("neck (D19, default)", 1.0))


def run(seed: int, stretch: float) -> dict:
    mix = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=4e-3)     # the main job's quick mix
    t0 = time.perf_counter()
    r = GyratoryCompaction(mix, 150.0, seed=seed,
                           law=lambda m: binder_film_law(m, film_stretch=stretch)).run(progress=False)
    f = r.force_distributions[max(r.force_distributions)]
    return {"seed": seed, "film_stretch": stretch, "voids_after_ramp_pct": 100 * float(r.air_voids[0]),
            "change_pct_points": 100 * float(r.air_voids[-1] - r.air_voids[0]),
            "median_F_R0s2_MPa": float(np.median(f)) / 1e6, "max_F_R0s2_MPa": float(np.max(f)) / 1e6,
            "fractured": int(r.fractured[-1]), "wall_s": time.perf_counter() - t0}


def _mean_se(x):
    x = np.asarray(x, dtype=float)
    se = float(np.std(x, ddof=1) / math.sqrt(x.size)) if x.size > 1 else float("nan")
    return float(np.mean(x)), se


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, nargs="+", default=[2019, 7, 11])
    a = p.parse_args(argv)
    rows = [run(seed, stretch) for seed in a.seeds for _, stretch in RULES]
    by = {(r["seed"], r["film_stretch"]): r for r in rows}
    lines = ["# The contact-end rule on the quick gyratory test (300 stones, 5 gyrations)", "",
             f"{environment()}; seeds {a.seeds}; each pair from the same seeded gas.", "",
             "| seed | rule | voids after ramp [%] | change [%-points] | median F/R0s² [MPa] | "
             "max F/R0s² [MPa] | fractured | wall ratio |", "|---|---|---|---|---|---|---|---|"]
    for seed in a.seeds:
        base = by[(seed, 0.0)]["wall_s"]
        for name, stretch in RULES:
            r = by[(seed, stretch)]
            lines.append(f"| {seed} | {name} | {r['voids_after_ramp_pct']:.2f} | "
                         f"{r['change_pct_points']:+.2f} | {r['median_F_R0s2_MPa']:.3f} | "
                         f"{r['max_F_R0s2_MPa']:.1f} | {r['fractured']} | {r['wall_s'] / base:.2f} |")
    lines += ["", "neck − reset, mean ± standard error over the seeds:", ""]
    for key, label in (("voids_after_ramp_pct", "voids after ramp [%-points]"),
                       ("change_pct_points", "change over the gyrations [%-points]")):
        m, se = _mean_se([by[(s, 1.0)][key] - by[(s, 0.0)][key] for s in a.seeds])
        lines.append(f"- {label}: {m:+.2f} ± {se:.2f}")
    for key, label in (("median_F_R0s2_MPa", "median F/R0s²"), ("max_F_R0s2_MPa", "max F/R0s²")):
        m, se = _mean_se([by[(s, 1.0)][key] / by[(s, 0.0)][key] - 1.0 for s in a.seeds])
        lines.append(f"- {label}: {100 * m:+.0f} ± {100 * se:.0f} %")
    write("contact_end", rows, "\n".join(lines))


if __name__ == "__main__":
    main()
