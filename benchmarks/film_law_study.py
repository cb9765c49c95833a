"""The confined film (D20) against the paper's half-space film: gyratory compaction to many
gyrations and the compaction flow test, the same seeded samples with both film laws.

For each seed and film law: the absolute air voids against gyrations (does the confined film keep
them from falling where the half-space film lets them?), the median and largest F/R0s² of the
stone-bearing contacts at the last gyration (D15), the fractured stones and the wall time; and the
compaction flow test's pressure against strip travel with both laws.

    python benchmarks/film_law_study.py [--size medium] [--gyrations 100] [--seeds 2019]
                                        [--workers 2]

medium: 1000 stones in a 70 mm mould (the study's medium gyratory, study.SIZES); quick: the
scene's quick size (300 stones, 50 mm). Each run on one thread, ``--workers`` runs at a time.
Writes benchmarks/out/film_law_study.csv (one row a run), film_law_study_curves.csv (air voids per
gyration and CFT pressure per travel), film_law_study_forces.csv (the F/R0s² distributions at the
last gyration), film_law_study.md and film_law_study.png.
"""

import argparse
import csv
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from _common import OUT, environment, save_figure, write

from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import CompactionFlowTest, GyratoryCompaction
from dem_asphalt.scenes.sample import binder_film_law

LAWS = ("lee_radok", "confined")
LABELS = {"lee_radok": "half-space film (paper)", "confined": "confined film (D20)"}
GYRATORY = {"medium": {"diameter": 0.07, "n_stones": 1000}, "quick": {}}


def _mix():
    return MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=4e-3)    # the quick and medium mix


def gyratory(seed: int, film_law: str, size: str, gyrations: int) -> dict:
    t0 = time.perf_counter()
    r = GyratoryCompaction(_mix(), 150.0, size="quick", gyrations=gyrations, seed=seed, num_threads=1,
                           law=lambda m: binder_film_law(m, film_law=film_law),
                           **GYRATORY[size]).run(progress=False)
    last = max(r.stone_force_distributions)
    f = np.asarray(r.stone_force_distributions[last])
    f_all = np.asarray(r.force_distributions[last])
    return {"scene": "gyratory", "seed": seed, "film_law": film_law,
            "voids_after_ramp_pct": 100 * float(r.air_voids[0]),
            "voids_end_pct": 100 * float(r.air_voids[-1]),
            "change_pct_points": 100 * float(r.air_voids[-1] - r.air_voids[0]),
            "stone_contacts": int(f.size),
            "median_F_R0s2_MPa": float(np.median(f)) / 1e6 if f.size else float("nan"),
            "max_F_R0s2_MPa": float(np.max(f)) / 1e6 if f.size else float("nan"),
            "median_F_R0s2_all_MPa": float(np.median(f_all)) / 1e6,
            "fractured": int(r.fractured[-1]), "wall_s": time.perf_counter() - t0,
            "curve_x": [int(g) for g in r.gyration], "curve_y": [100 * float(a) for a in r.air_voids],
            "stone_forces": sorted(float(x) / 1e6 for x in f),
            "all_forces": sorted(float(x) / 1e6 for x in f_all)}


def cft(seed: int, film_law: str) -> dict:
    t0 = time.perf_counter()
    r = CompactionFlowTest(_mix(), 150.0, size="quick", seed=seed, num_threads=1,
                           law=lambda m: binder_film_law(m, film_law=film_law)).run(progress=False)
    return {"scene": "cft", "seed": seed, "film_law": film_law,
            "pressure_end_kPa": float(r.pressure[-1]) / 1e3,
            "pressure_max_kPa": float(np.max(r.pressure)) / 1e3,
            "uplift_max_mm": 1e3 * float(np.max(r.uplift)), "wall_s": time.perf_counter() - t0,
            "curve_x": [1e3 * float(d) for d in r.displacement],
            "curve_y": [float(p) / 1e3 for p in r.pressure]}


def _task(args):
    kind, *rest = args
    return gyratory(*rest) if kind == "gyratory" else cft(*rest)


def figure(rows, size, gyrations):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    styles = {"lee_radok": "-", "confined": "--"}
    for r in rows:
        a = ax[0] if r["scene"] == "gyratory" else ax[1]
        a.plot(r["curve_x"], r["curve_y"], styles[r["film_law"]],
               label=f"{LABELS[r['film_law']]}, seed {r['seed']}")
    ax[0].set(xlabel="gyration", ylabel="air voids [%]",
              title=f"gyratory, {size} size, {gyrations} gyrations, 150 °C")
    ax[1].set(xlabel="strip travel [mm]", ylabel="pressure under the strip [kPa]",
              title="compaction flow test, quick size, 150 °C")
    save_figure(fig, "film_law_study")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--size", default="medium", choices=tuple(GYRATORY))
    p.add_argument("--gyrations", type=int, default=100)
    p.add_argument("--seeds", type=int, nargs="+", default=[2019])
    p.add_argument("--workers", type=int, default=2)
    a = p.parse_args(argv)
    tasks = [("gyratory", s, law, a.size, a.gyrations) for s in a.seeds for law in LAWS]
    tasks += [("cft", s, law) for s in a.seeds for law in LAWS]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(a.workers) as pool:
        rows = list(pool.map(_task, tasks))
    total = time.perf_counter() - t0
    figure(rows, a.size, a.gyrations)
    # the curves in their own long table

    with open(OUT / "film_law_study_curves.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["scene", "seed", "film_law", "x", "y"])
        for r in rows:
            for x, y in zip(r["curve_x"], r["curve_y"], strict=True):
                w.writerow([r["scene"], r["seed"], r["film_law"], x, y])
    # the F/R0s² distributions at the last gyration (D15), ascending [MPa], with their rank
    with open(OUT / "film_law_study_forces.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["seed", "film_law", "contacts", "rank", "F_over_R0s2_MPa"])
        for r in rows:
            for kind in ("stone_forces", "all_forces"):
                for i, x in enumerate(r.get(kind, [])):
                    w.writerow([r["seed"], r["film_law"], kind.split("_")[0], i, x])
    flat = [{k: val for k, val in r.items() if not k.startswith("curve") and not k.endswith("forces")}
            for r in rows]
    g = {(r["seed"], r["film_law"]): r for r in flat if r["scene"] == "gyratory"}
    c = {(r["seed"], r["film_law"]): r for r in flat if r["scene"] == "cft"}
    lines = ["# The confined film (D20) against the half-space film", "",
             f"{environment()}; gyratory at the {a.size} size ({a.gyrations} gyrations), SMA11 6 %, "
             f"150 °C, cut-off 4 mm; CFT at the quick size; seeds {a.seeds}, each pair from the same "
             f"seeded gas; one thread a run, {a.workers} runs at a time ({total / 60:.1f} min in all). "
             "The binder sets are PLACEHOLDERs (§7.4).", "",
             "| seed | film | voids after ramp [%] | voids at the end [%] | change [%-points] | "
             "stone-bearing contacts | their median F/R0s² [MPa] | their max [MPa] | median F/R0s², "
             "all contacts [MPa] | fractured | wall-time ratio |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for s in a.seeds:
        base = g[(s, "lee_radok")]["wall_s"]
        for law in LAWS:
            r = g[(s, law)]
            lines.append(f"| {s} | {LABELS[law]} | {r['voids_after_ramp_pct']:.2f} | "
                         f"{r['voids_end_pct']:.2f} | {r['change_pct_points']:+.2f} | "
                         f"{r['stone_contacts']} | {r['median_F_R0s2_MPa']:.3f} | "
                         f"{r['max_F_R0s2_MPa']:.1f} | "
                         f"{r['median_F_R0s2_all_MPa']:.3f} | {r['fractured']} | {r['wall_s'] / base:.2f} |")
    lines += ["", "| seed | film | CFT pressure at the end [kPa] | max pressure [kPa] | "
              "max uplift [mm] | wall-time ratio |", "|---|---|---|---|---|---|"]
    for s in a.seeds:
        base = c[(s, "lee_radok")]["wall_s"]
        for law in LAWS:
            r = c[(s, law)]
            lines.append(f"| {s} | {LABELS[law]} | {r['pressure_end_kPa']:.1f} | {r['pressure_max_kPa']:.1f} "
                         f"| {r['uplift_max_mm']:.2f} | {r['wall_s'] / base:.2f} |")
    lines += ["", "Figure: benchmarks/out/film_law_study.png (air voids against gyrations, CFT pressure "
              "against travel)."]
    keys = list(dict.fromkeys(k for r in flat for k in r))        # one header for both scenes
    write("film_law_study", [{k: r.get(k, "") for k in keys} for r in flat], "\n".join(lines))


if __name__ == "__main__":
    main()
