"""The default mass scaling's error at the paper's size, from one seed's three gyratory runs.

The runs are the command line's own (each writes its results folder), of one seed, so that they
start from the same settled sample (the converged choice settles as the default does, and
--perturb moves the stones only when the test begins):

    python -m dem_asphalt gyratory --size paper --gyrations 3 --seed 2019 --out DEFAULT
    python -m dem_asphalt gyratory --size paper --gyrations 3 --seed 2019 --perturb --out PERTURBED
    python -m dem_asphalt gyratory --size paper --gyrations 3 --seed 2019 --converged --out CONVERGED

This script reads the three folders and writes, to --out (default data/paper_gyratory/error_5000):
summary.csv (one row per run: air voids after the ramp and after each gyration, the change, the
fractured count, the median and maximum F/R0^2 at the last gyration over every compressive
stone-stone contact and over D15's stone-bearing contacts, dt, steps per gyration, the test's
wall time), summary.md (the same as a table, with the default's error, default minus converged,
beside the chaos floor, default minus perturbed) and error.png (air voids against gyrations; the
distributions of F/R0^2 at the last gyration). One seed at 5000 stones: its chaos floor is the one
pair, not an rms over seeds.

    python benchmarks/paper_size_error.py --default DEFAULT --perturbed PERTURBED
                                          --converged CONVERGED [--out DIR]
"""

import argparse
import csv
import json
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def _column(path: Path, name: str) -> np.ndarray:
    with open(path, newline="") as f:
        return np.array([float(r[name]) for r in csv.DictReader(f)])


def read_run(folder: Path) -> dict:
    """One results folder -> the row of the summary (fractions as fractions, forces in Pa)."""
    par = json.loads((folder / "parameters.json").read_text())
    voids = _column(folder / "gyratory.csv", "air_voids")
    fractured = _column(folder / "gyratory.csv", "fractured_stones")
    g = len(voids) - 1
    every = np.sort(_column(folder / f"contact_forces_gyration{g:03d}.csv", "F_over_R0s2_pa"))
    d15 = np.sort(np.concatenate([
        _column(folder / f"stone_contact_forces_gyration{g:03d}.csv", "F_over_R0s2_pa"),
        _column(folder / f"stone_wall_contact_forces_gyration{g:03d}.csv", "F_over_r2_pa")]))
    t = par["timings"]
    return {"voids": voids, "every": every, "d15": d15, "gyrations": g,
            "fractured": int(fractured[-1]), "dt": par["dt"], "mass_scaling": par["mass_scaling"],
            "steps_per_gyration": par["steps_per_gyration"], "converged": par.get("converged", False),
            "perturbed": par.get("perturbed", False), "test_s": t["ramp_s"] + sum(t["gyrations_s"]),
            "seed": par["seed"], "stones": par["n_stones"], "folder": folder}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--default", type=Path, required=True)
    p.add_argument("--perturbed", type=Path, required=True)
    p.add_argument("--converged", type=Path, required=True)
    p.add_argument("--out", type=Path, default=ROOT / "data" / "paper_gyratory" / "error_5000")
    a = p.parse_args(argv)
    runs = {"default": read_run(a.default), "default, perturbed": read_run(a.perturbed),
            "converged": read_run(a.converged)}
    base = runs["default"]
    for name, r in runs.items():        # the pairing this comparison rests on
        if (r["seed"], r["stones"], r["gyrations"]) != (base["seed"], base["stones"], base["gyrations"]):
            raise ValueError(f"--{name.split(',')[0]} is not the default run's seed, size and gyrations")
        if r["voids"][0] != r["voids"][0]:
            raise ValueError(f"the {name} run has no air voids after the ramp")
    if not runs["converged"]["converged"] or runs["default"]["converged"]:
        raise ValueError("--converged must be a --converged run and --default one without")
    if not runs["default, perturbed"]["perturbed"] or runs["default"]["perturbed"]:
        raise ValueError("--perturbed must be a --perturb run and --default one without")
    a.out.mkdir(parents=True, exist_ok=True)
    g = base["gyrations"]
    rows = []
    for name, r in runs.items():
        row = {"run": name, "dt_s": r["dt"], "mass_scaling": r["mass_scaling"],
               "steps_per_gyration": r["steps_per_gyration"],
               **{f"voids_g{k}": float(v) for k, v in enumerate(r["voids"])},
               "change": float(r["voids"][-1] - r["voids"][0]), "fractured": r["fractured"],
               "median_every_pa": float(np.median(r["every"])), "max_every_pa": float(r["every"][-1]),
               "median_d15_pa": float(np.median(r["d15"])), "max_d15_pa": float(r["d15"][-1]),
               "test_wall_s": r["test_s"], "wall_vs_default": r["test_s"] / base["test_s"]}
        rows.append(row)
    with open(a.out / "summary.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    d, pt, cv = rows

    def pts(key):
        return 100 * (d[key] - cv[key]), 100 * (d[key] - pt[key])

    def rel(key):
        return 100 * (d[key] / cv[key] - 1), 100 * (d[key] / pt[key] - 1)

    lines = [f"# The default mass scaling's error at {base['stones']} stones (seed {base['seed']}, "
             f"{g} gyrations)", "",
             "| run | dt [s] | S | steps / gyration | voids after ramp [%] | "
             + " | ".join(f"after {k} [%]" for k in range(1, g + 1))
             + " | change [%-pt] | fractured | median / max F/R0² every [MPa] | median / max D15 [MPa] "
               "| test wall time vs default |",
             "|---|---|---|---|---|" + "---|" * g + "---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['run']} | {r['dt_s']:.3g} | {r['mass_scaling']:g} | {r['steps_per_gyration']} | "
                     + " | ".join(f"{100 * r[f'voids_g{k}']:.2f}" for k in range(g + 1))
                     + f" | {100 * r['change']:.2f} | {r['fractured']} | {1e-6 * r['median_every_pa']:.3f} / "
                       f"{1e-6 * r['max_every_pa']:.1f} | {1e-6 * r['median_d15_pa']:.2f} / "
                       f"{1e-6 * r['max_d15_pa']:.1f} | {r['wall_vs_default']:.1f} |")
    err_end, floor_end = pts(f"voids_g{g}")
    err_ch, floor_ch = pts("change")
    err_f, floor_f = rel("median_every_pa")
    err_d, floor_d = rel("median_d15_pa")
    lines += ["", "| quantity | default − converged (its error) | default − perturbed (chaos floor) |",
              "|---|---|---|",
              f"| air voids after {g} gyrations [%-pt] | {err_end:+.2f} | {floor_end:+.2f} |",
              f"| change over {g} gyrations [%-pt] | {err_ch:+.2f} | {floor_ch:+.2f} |",
              f"| median F/R0², every stone-stone contact | {err_f:+.1f} % | {floor_f:+.1f} % |",
              f"| median F/R0², D15 stone-bearing | {err_d:+.1f} % | {floor_d:+.1f} % |", "",
              "Made by `python benchmarks/paper_size_error.py` from the three runs named in its "
              "docstring. Wall times of runs that shared the machine are not comparable; the steps are."]
    (a.out / "summary.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    for (name, r), style in zip(runs.items(), ("-o", "--s", "-^"), strict=True):
        ax1.plot(np.arange(g + 1), 100 * r["voids"], style, label=name)
        ax2.plot(1e-6 * r["every"], np.linspace(0, 1, r["every"].size), style[:-1], label=name)
    ax1.set(xlabel="gyration (0: after the ramp)", ylabel="air voids [%]",
            title=f"{base['stones']} stones, seed {base['seed']}")
    ax2.set(xscale="log", xlabel=f"F/R0s² at gyration {g} [MPa], every compressive stone-stone contact",
            ylabel="cumulative fraction")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out / "error.png", dpi=110)
    print(f"\nwritten: {a.out}/summary.csv, summary.md, error.png")


if __name__ == "__main__":
    main()
