"""The fines cut-off question: the same mix in the same mould at fines cut-offs of 4, 2 and 1 mm.

Stones below the cut-off are folded into the binder phase (§1.3); the paper uses 2 mm and leaves
"identification of the representative cut-off size for fine aggregates" open. Here the mix (SMA11
mean, 6 % binder, 150 °C) and the mould (the quick gyratory's 50 mm) stay the same and the number
of stones follows the cut-off, so that every sample holds the same volume of mix (stones + binder
phase) as 300 stones at 4 mm: at each cut-off the stones, the film thickness t and phi_b of Eq (1),
the time step, the wall time, the air voids after the ramp and their change over the gyrations,
and the F/R0s² of the stone-bearing contacts (D15) at the last gyration.

    python benchmarks/cutoff_study.py [--cutoffs 4 2 1] [--gyrations 10] [--seeds 2019 7]
                                      [--workers 2]

Each run on one thread, ``--workers`` at a time. Writes benchmarks/out/cutoff_study.csv (one row a
run), cutoff_study_curves.csv (air voids per gyration), cutoff_study.md and cutoff_study.png.
"""

import argparse
import csv
import math
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from _common import OUT, environment, save_figure, write

from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import GyratoryCompaction

REFERENCE = (4e-3, 300)           # the quick gyratory's cut-off and stones: the volume of mix kept


def mix(cutoff: float) -> MixDesign:
    return MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=cutoff)


def stones_for(cutoff: float) -> int:
    """Stones at ``cutoff`` holding the volume of mix (stones + binder phase) of REFERENCE: the
    mean volume of mix per stone from a large seeded draw of each cut-off's stones."""
    def per_stone(c):
        r, _, vol = mix(c).sample(n=50_000, rng=np.random.default_rng(12345))
        return (vol.stone_volume + vol.phase_volume) / r.size
    c0, n0 = REFERENCE
    return int(round(n0 * per_stone(c0) / per_stone(cutoff)))


def run(args) -> dict:
    cutoff, n_stones, seed, gyrations = args
    t0 = time.perf_counter()
    r = GyratoryCompaction(mix(cutoff), 150.0, size="quick", n_stones=n_stones, gyrations=gyrations,
                           seed=seed, num_threads=1).run(progress=False)
    last = max(r.stone_force_distributions)
    f = np.asarray(r.stone_force_distributions[last])
    p = r.parameters
    return {"cutoff_mm": 1e3 * cutoff, "seed": seed, "stones": n_stones,
            "film_mm": 1e3 * float(p["film_thickness_m"]),
            "phi_b": float(p.get("binder_volume_fraction", float("nan"))),
            "dt_s": float(p["dt"]), "wall_s": time.perf_counter() - t0,
            "voids_after_ramp_pct": 100 * float(r.air_voids[0]),
            "change_pct_points": 100 * float(r.air_voids[-1] - r.air_voids[0]),
            "stone_contacts": int(f.size),
            "median_F_R0s2_MPa": float(np.median(f)) / 1e6 if f.size else float("nan"),
            "max_F_R0s2_MPa": float(np.max(f)) / 1e6 if f.size else float("nan"),
            "fractured": int(r.fractured[-1]),
            "curve": [100 * float(a) for a in r.air_voids]}


def _mean_se(x):
    x = np.asarray(x, dtype=float)
    return float(np.mean(x)), (float(np.std(x, ddof=1) / math.sqrt(x.size)) if x.size > 1 else float("nan"))


def figure(rows, cutoffs):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    colours = dict(zip(cutoffs, ("C0", "C1", "C2", "C3", "C4"), strict=False))
    for r in rows:
        c = r["cutoff_mm"] / 1e3
        ax[0].plot(range(len(r["curve"])), r["curve"], color=colours[c], alpha=0.8,
                   label=f"{r['cutoff_mm']:g} mm, seed {r['seed']}")
    ax[0].set(xlabel="gyration", ylabel="air voids [%]", title="the same mix at three fines cut-offs")
    for c in cutoffs:
        sel = [r for r in rows if r["cutoff_mm"] == 1e3 * c]
        ax[1].errorbar([r["wall_s"] / 60 for r in sel], [r["change_pct_points"] for r in sel], fmt="o",
                       color=colours[c], label=f"{1e3 * c:g} mm ({sel[0]['stones']} stones)")
    ax[1].set(xlabel="wall time of a run [min]", ylabel="air-void change [%-points]",
              title="what each halving of the cut-off costs and changes")
    save_figure(fig, "cutoff_study")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cutoffs", type=float, nargs="+", default=[4.0, 2.0, 1.0], help="[mm]")
    p.add_argument("--gyrations", type=int, default=10)
    p.add_argument("--seeds", type=int, nargs="+", default=[2019, 7])
    p.add_argument("--workers", type=int, default=2)
    a = p.parse_args(argv)
    cutoffs = [c * 1e-3 for c in a.cutoffs]
    counts = {c: stones_for(c) for c in cutoffs}
    # the largest runs first, so that the pool is not left waiting for one long run at the end
    tasks = sorted(((c, counts[c], s, a.gyrations) for c in cutoffs for s in a.seeds), key=lambda t: -t[1])
    t0 = time.perf_counter()
    with ProcessPoolExecutor(a.workers) as pool:
        rows = sorted(pool.map(run, tasks), key=lambda r: (-r["cutoff_mm"], r["seed"]))
    total = time.perf_counter() - t0
    figure(rows, cutoffs)
    with open(OUT / "cutoff_study_curves.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["cutoff_mm", "seed", "gyration", "air_voids_pct"])
        for r in rows:
            for g, y in enumerate(r["curve"]):
                w.writerow([r["cutoff_mm"], r["seed"], g, y])
    flat = [{k: val for k, val in r.items() if k != "curve"} for r in rows]
    lines = ["# The fines cut-off: the same mix at several cut-offs", "",
             f"{environment()}; SMA11 mean (PLACEHOLDER envelope), 6 % binder, 150 °C (PLACEHOLDER binder "
             f"set), the quick gyratory's 50 mm mould, {a.gyrations} gyrations, the same volume of mix as "
             f"300 stones at 4 mm; seeds {a.seeds}; one thread a run, {a.workers} runs at a time "
             f"({total / 60:.1f} min in all).", "",
             "| cut-off [mm] | seed | stones | t [mm] | φ_b | dt [s] | voids after ramp [%] | "
             "change [%-points] | stone-bearing contacts | median F/R0s² [MPa] | max F/R0s² [MPa] | "
             "fractured | wall time vs the largest cut-off |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    base = {s: next(r["wall_s"] for r in flat if r["seed"] == s and r["cutoff_mm"] == max(a.cutoffs))
            for s in a.seeds}
    for r in flat:
        lines.append(f"| {r['cutoff_mm']:g} | {r['seed']} | {r['stones']} | {r['film_mm']:.3f} | "
                     f"{r['phi_b']:.3f} | {r['dt_s']:.3g} | {r['voids_after_ramp_pct']:.2f} | "
                     f"{r['change_pct_points']:+.2f} | {r['stone_contacts']} | "
                     f"{r['median_F_R0s2_MPa']:.2f} | "
                     f"{r['max_F_R0s2_MPa']:.1f} | {r['fractured']} | {r['wall_s'] / base[r['seed']]:.2f} |")
    lines += ["", "Mean ± standard error over the seeds:", "",
              "| cut-off [mm] | voids after ramp [%] | change [%-points] | median F/R0s² [MPa] | "
              "wall time vs the largest cut-off |", "|---|---|---|---|---|"]
    for c in a.cutoffs:
        sel = [r for r in flat if r["cutoff_mm"] == c]
        cells = [_mean_se([r[k] for r in sel]) for k in ("voids_after_ramp_pct", "change_pct_points",
                                                          "median_F_R0s2_MPa")]
        cost = _mean_se([r["wall_s"] / base[r["seed"]] for r in sel])
        lines.append(f"| {c:g} | " + " | ".join(f"{m:.2f} ± {se:.2f}" for m, se in cells)
                     + f" | {cost[0]:.2f} |")
    lines += ["", "Figure: benchmarks/out/cutoff_study.png."]
    write("cutoff_study", flat, "\n".join(lines))


if __name__ == "__main__":
    main()
