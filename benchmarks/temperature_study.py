"""Fractures against compaction temperature: the paper's "colder -> more fractures" on the quick
gyratory test, at any temperature of Binder.at_temperature's range (§7.5).

The same seeded samples (SMA11 mean, 6 % binder, 4 mm cut-off, 300 stones, 50 mm mould) compacted
at each temperature: the fractured stones at the end, the largest and the median F/R0s² of the
stone-bearing contacts (D15) at the last gyration -- how close the stones come to their Weibull
strength (Eq 8 breaks a stone at F/R0s² = sigma_F, median sigma_F of a 4-8 mm stone ~ 100-200 MPa)
-- and the air-void change. The binder sets, and with them the shift between temperatures, are
PLACEHOLDERs (§7.4, §7.5).

    python benchmarks/temperature_study.py [--temperatures 110 130 150 170] [--seeds 2019 7 11]
                                           [--gyrations 5] [--workers 2]

Writes benchmarks/out/temperature_study.csv, .md and .png.
"""

import argparse
import math
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from _common import environment, save_figure, write

from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import GyratoryCompaction


def run(args) -> dict:
    temperature, seed, gyrations = args
    t0 = time.perf_counter()
    mix = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=4e-3)
    r = GyratoryCompaction(mix, temperature, size="quick", gyrations=gyrations, seed=seed,
                           num_threads=1).run(progress=False)
    f = np.asarray(r.stone_force_distributions[max(r.stone_force_distributions)])
    return {"temperature_c": temperature, "seed": seed, "fractured": int(r.fractured[-1]),
            "stone_contacts": int(f.size),
            "max_F_R0s2_MPa": float(np.max(f)) / 1e6 if f.size else float("nan"),
            "median_F_R0s2_MPa": float(np.median(f)) / 1e6 if f.size else float("nan"),
            "change_pct_points": 100 * float(r.air_voids[-1] - r.air_voids[0]),
            "wall_s": time.perf_counter() - t0}


def _mean_se(x):
    x = np.asarray(x, dtype=float)
    return float(np.mean(x)), (float(np.std(x, ddof=1) / math.sqrt(x.size)) if x.size > 1 else float("nan"))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--temperatures", type=float, nargs="+", default=[110.0, 130.0, 150.0, 170.0])
    p.add_argument("--seeds", type=int, nargs="+", default=[2019, 7, 11])
    p.add_argument("--gyrations", type=int, default=5)
    p.add_argument("--workers", type=int, default=2)
    a = p.parse_args(argv)
    tasks = [(t, s, a.gyrations) for t in a.temperatures for s in a.seeds]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(a.workers) as pool:
        rows = list(pool.map(run, tasks))
    total = time.perf_counter() - t0
    lines = ["# Fractures against compaction temperature (quick gyratory)", "",
             f"{environment()}; SMA11 mean, 6 % binder, 300 stones, 50 mm mould, {a.gyrations} gyrations; "
             f"seeds {a.seeds}; PLACEHOLDER binder sets shifted by the Arrhenius fit of §7.5; one thread a "
             f"run, {a.workers} at a time ({total / 60:.1f} min in all).", "",
             "| temperature [°C] | fractured (per seed) | stone-bearing contacts | max F/R0s² [MPa] | "
             "median F/R0s² [MPa] | change [%-points] |", "|---|---|---|---|---|---|"]
    summary = []
    for t in a.temperatures:
        sel = [r for r in rows if r["temperature_c"] == t]
        cells = {k: _mean_se([r[k] for r in sel]) for k in ("stone_contacts", "max_F_R0s2_MPa",
                                                            "median_F_R0s2_MPa", "change_pct_points")}
        summary.append((t, [r["fractured"] for r in sel], cells))
        lines.append(f"| {t:g} | {', '.join(str(r['fractured']) for r in sel)} | "
                     + " | ".join(f"{m:.2f} ± {se:.2f}" for m, se in cells.values()) + " |")
    lines += ["", "mean ± standard error over the seeds. Figure: benchmarks/out/temperature_study.png."]
    write("temperature_study", rows, "\n".join(lines))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ts = [s[0] for s in summary]
    ax[0].bar(ts, [sum(s[1]) for s in summary], width=8)
    ax[0].set(xlabel="compaction temperature [°C]", ylabel=f"fractured stones, sum of {len(a.seeds)} seeds",
              title=f"fractures after {a.gyrations} gyrations (300 stones a run)")
    m = [s[2]["max_F_R0s2_MPa"] for s in summary]
    ax[1].errorbar(ts, [x[0] for x in m], yerr=[x[1] for x in m], fmt="o-", label="largest")
    md = [s[2]["median_F_R0s2_MPa"] for s in summary]
    ax[1].errorbar(ts, [x[0] for x in md], yerr=[x[1] for x in md], fmt="s--", label="median")
    ax[1].set(xlabel="compaction temperature [°C]", ylabel="F/R0s² of stone-bearing contacts [MPa]",
              yscale="log", title="how hard the stones are pressed (last gyration)")
    save_figure(fig, "temperature_study")


if __name__ == "__main__":
    main()
