"""Results folders of one scene compared in pairs, with the chaos floor beside each difference.

``python -m dem_asphalt compare --run A [A ...] --reference B [B ...] [--perturbed P [P ...]]
[--out DIR]``: the i-th RUN against the i-th REFERENCE, a pair of one seed (the same settled
sample: a lever against its reference). The quantities each scene's summary reports, read back
from the folders (parameters.json and the scene's CSVs):

- gyratory: air voids after the ramp and after the last gyration both runs have, their change,
  the fractured stones, and at the last gyration both have recorded, the median and maximum
  F/R0s² of every compressive stone-stone contact and the median of D15's stone-bearing ones
  (stone-stone F/R0s² and stone-wall F/r² together);
- creep: the strain at the end of the ramp and at the end of the hold both runs have;
- cft: the strip pressure at the end of the travel both runs have, its mean over that travel,
  the largest and the smallest uplift.

Each row gives the paired difference RUN − REFERENCE (%-points for fractions, per cent of
REFERENCE for forces and pressures, mm for the uplift; counts as counts): with several pairs
(seeds) its mean and the standard error of that mean, std/sqrt(n). With P, the i-th RUN's
options and seed made with ``--perturb`` (every stone one unit in the last place when the test
began), each row also gives the chaos floor, RUN − P: how far the same sample's answer moves by
rounding alone (with several pairs, the rms over them), and |mean difference| / floor. A ratio
near 1 or below says the difference is not resolved; one pair is one draw of the floor, not its
spread. The cost beside the error: the steps RUN takes per REFERENCE's (the ratio of the steps,
REFERENCE's dt over RUN's, mean over pairs) and the wall time (the sums' ratio; comparable only
for runs made on one quiet machine).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from .io import read_csv

__all__ = ["compare", "read_results", "table", "write_comparison"]

SCENE_FILE = {"gyratory": "gyratory.csv", "creep": "creep.csv", "cft": "cft.csv"}


def read_results(folder) -> dict:
    """One results folder: {"scene", "parameters", "folder", and the scene's CSV columns}."""
    folder = Path(folder)
    path = folder / "parameters.json"
    if not path.is_file():
        raise ValueError(f"folder = {str(folder)!r} is not a results folder: no parameters.json")
    par = json.loads(path.read_text())
    scene = par.get("scene")
    if scene not in SCENE_FILE:
        raise ValueError(f"folder = {str(folder)!r} is a {scene!r} run: valid scenes "
                         f"{', '.join(SCENE_FILE)}")
    return {"scene": scene, "parameters": par, "folder": folder,
            "data": read_csv(folder / SCENE_FILE[scene])}


def _forces(res: dict, g: int) -> dict:
    """A gyratory folder's force records at gyration g (ascending; None where not recorded)."""
    def col(name, key):
        p = res["folder"] / f"{name}_gyration{g:03d}.csv"
        return np.sort(read_csv(p)[key]) if p.is_file() else None

    every = col("contact_forces", "F_over_R0s2_pa")
    stone = col("stone_contact_forces", "F_over_R0s2_pa")
    wall = col("stone_wall_contact_forces", "F_over_r2_pa")
    d15 = None if stone is None else np.sort(np.concatenate([stone, wall if wall is not None else []]))
    return {"every": every, "d15": d15}


def _recorded(res: dict) -> set:
    return {int(p.stem[-3:]) for p in res["folder"].glob("contact_forces_gyration*.csv")}


def _quantities(res: dict, other: list[dict]) -> list[tuple]:
    """(name, value, kind) of a run, at the common end of it and ``other``: kind "fraction"
    (differences in %-points), "force" and "pressure" [Pa] (differences in per cent), "length"
    [m] (in mm) or "count"."""
    d = res["data"]
    if res["scene"] == "gyratory":
        g = int(min(r["data"]["gyration"][-1] for r in [res, *other]))
        i = int(np.nonzero(d["gyration"] == g)[0][0])
        rows = [("air voids after the ramp", d["air_voids"][0], "fraction"),
                (f"air voids after {g} gyrations", d["air_voids"][i], "fraction"),
                (f"change over {g} gyrations", d["air_voids"][i] - d["air_voids"][0], "fraction"),
                (f"fractured stones after {g} gyrations", d["fractured_stones"][i], "count")]
        common = set.intersection(*(_recorded(r) for r in [res, *other]))
        common = {k for k in common if k <= g}
        if common:
            gf = max(common)
            f = _forces(res, gf)
            if f["every"] is not None and f["every"].size:
                rows += [(f"median F/R0s² at gyration {gf}", float(np.median(f["every"])), "force"),
                         (f"max F/R0s² at gyration {gf}", float(f["every"][-1]), "force")]
            if f["d15"] is not None and f["d15"].size:
                rows.append((f"median D15 F/R0² (stone-bearing) at gyration {gf}",
                             float(np.median(f["d15"])), "force"))
        return rows
    if res["scene"] == "creep":
        t_end = min(float(r["data"]["time_s"][-1]) for r in [res, *other])
        ramp = float(res["parameters"]["ramp_time_s"])
        t, e = d["time_s"], d["strain"]
        return [(f"strain at the end of the ramp ({ramp:g} s)", float(np.interp(ramp, t, e)), "fraction"),
                (f"strain at {t_end:g} s", float(np.interp(t_end, t, e)), "fraction")]
    s_end = min(float(r["data"]["displacement_m"][-1]) for r in [res, *other])
    upto = d["displacement_m"] <= s_end
    mm = f"{1e3 * s_end:.3g} mm"
    return [(f"strip pressure at {mm}", float(np.interp(s_end, d["displacement_m"], d["pressure_pa"])),
             "pressure"),
            (f"mean strip pressure over {mm}", float(np.mean(d["pressure_pa"][upto])), "pressure"),
            (f"max uplift up to {mm}", float(np.max(d["uplift_m"][upto])), "length"),
            (f"min uplift up to {mm}", float(np.min(d["uplift_m"][upto])), "length")]


def _difference(a: float, b: float, kind: str) -> float:
    """a - b in the row's unit: %-points, per cent of b, mm, or a count."""
    if kind == "fraction":
        return 100.0 * (a - b)
    if kind in ("force", "pressure"):
        return 100.0 * (a / b - 1.0) if b != 0.0 else math.nan
    if kind == "length":
        return 1e3 * (a - b)
    return a - b


UNIT = {"fraction": "%-pt", "force": "%", "pressure": "%", "length": "mm", "count": ""}


def _check_pair(i: int, run: dict, ref: dict, pert: dict | None, scene: str) -> None:
    """Refuse a pair that is not one: another scene, another seed, or a perturbed copy that is
    not RUN's options and seed with --perturb."""
    for name, r in (("run", run), ("reference", ref), ("perturbed", pert)):
        if r is not None and r["scene"] != scene:
            raise ValueError(f"{name} {i + 1} = {str(r['folder'])!r} is a {r['scene']} run, the first run a "
                             f"{scene} run: valid, folders of one scene")
    q = run["parameters"]
    if q.get("perturbed"):
        raise ValueError(f"run {i + 1} = {str(run['folder'])!r} was run with --perturb: valid, the "
                         "unperturbed run")
    if ref["parameters"].get("seed") != q.get("seed"):
        raise ValueError(f"reference {i + 1} = {str(ref['folder'])!r} has seed "
                         f"{ref['parameters'].get('seed')!r}, run {i + 1} seed {q.get('seed')!r}: valid, "
                         "pairs of one seed (the same sample)")
    if pert is None:
        return
    p = pert["parameters"]
    if not p.get("perturbed"):
        raise ValueError(f"perturbed {i + 1} = {str(pert['folder'])!r} was not run with --perturb (valid: "
                         "the run's options and seed with --perturb)")
    for key in ("seed", "n_stones", "mass_scaling", "dt", "law"):
        if p.get(key) != q.get(key):
            raise ValueError(f"perturbed {i + 1} = {str(pert['folder'])!r} differs from run {i + 1} in {key} "
                             f"({p.get(key)!r} against {q.get(key)!r}): valid, the same options and seed "
                             "with --perturb")


def _pair_rows(run: dict, ref: dict, pert: dict | None) -> dict:
    """{quantity: (kind, run value, reference value, difference, floor)} of one pair, every
    quantity at the end the pair (and its perturbed copy) have in common."""
    both = [ref] + ([pert] if pert is not None else [])
    mine = _quantities(run, both)
    theirs = {name: val for name, val, _ in _quantities(ref, [run, *both[1:]])}
    moved = {name: val for name, val, _ in _quantities(pert, [run, ref])} if pert is not None else {}
    return {name: (kind, val, theirs[name], _difference(val, theirs[name], kind),
                   _difference(val, moved[name], kind) if name in moved else math.nan)
            for name, val, kind in mine if name in theirs}


def compare(runs, references, perturbed=None) -> dict:
    """The i-th of ``runs`` against the i-th of ``references`` (results folders; and the i-th
    of ``perturbed``, RUN's perturbed copy): {"scene", "rows": [{quantity, unit, kind, n, run,
    reference (the means over pairs), difference (the mean paired difference), se (its standard
    error; nan for one pair), floor (RUN - P, rms over pairs; nan without P), ratio (|difference|
    / floor)}], "cost": {steps, wall}, "runs": [(run, reference, perturbed) read]}. Only the
    quantities every pair has are rows (a gyratory quantity is named by its gyration: pairs that
    end at other gyrations share none). Refused (ValueError): lists of other lengths, an empty
    list, folders of another scene or seed, a perturbed copy of other options."""
    runs, references = list(runs), list(references)
    perturbed = None if perturbed is None else list(perturbed)
    if not runs:
        raise ValueError("runs is empty: valid, one results folder or more")
    if len(references) != len(runs) or (perturbed is not None and len(perturbed) != len(runs)):
        raise ValueError(f"references ({len(references)}) and perturbed "
                         f"({'none' if perturbed is None else len(perturbed)}) must pair with the "
                         f"{len(runs)} runs one for one: valid, as many of each as runs")
    read = []
    for i, (a, b) in enumerate(zip(runs, references, strict=True)):
        trio = (read_results(a), read_results(b),
                None if perturbed is None else read_results(perturbed[i]))
        _check_pair(i, *trio, scene=read[0][0]["scene"] if read else trio[0]["scene"])
        read.append(trio)
    pairs = [_pair_rows(*trio) for trio in read]
    names = [q for q in pairs[0] if all(q in p for p in pairs[1:])]
    rows = []
    for name in names:
        kind = pairs[0][name][0]
        cols = np.array([p[name][1:] for p in pairs], dtype=float)     # run, ref, diff, floor
        n = len(pairs)
        diff = float(np.mean(cols[:, 2]))
        se = float(np.std(cols[:, 2], ddof=1) / math.sqrt(n)) if n > 1 else math.nan
        floor = float(np.sqrt(np.mean(cols[:, 3] ** 2))) if perturbed is not None else math.nan
        if floor != floor:
            ratio = math.nan
        elif floor == 0.0:
            ratio = math.inf if diff != 0.0 else math.nan
        else:
            ratio = abs(diff) / floor
        rows.append({"quantity": name, "unit": UNIT[kind], "kind": kind, "n": n,
                     "run": float(np.mean(cols[:, 0])), "reference": float(np.mean(cols[:, 1])),
                     "difference": diff, "se": se, "floor": floor, "ratio": ratio})
    steps = float(np.mean([b["parameters"].get("dt", math.nan) / a["parameters"].get("dt", math.nan)
                           for a, b, _ in read]))
    wall = (sum(a["parameters"].get("wall_time_s", math.nan) for a, _, _ in read)
            / sum(b["parameters"].get("wall_time_s", math.nan) for _, b, _ in read))
    return {"scene": read[0][0]["scene"], "rows": rows, "cost": {"steps": steps, "wall": wall}, "runs": read}


def _shown(val: float, kind: str) -> str:
    if kind == "fraction":
        return f"{100 * val:.2f} %"
    if kind == "force":
        return f"{1e-6 * val:.4g} MPa"
    if kind == "pressure":
        return f"{1e-3 * val:.4g} kPa"
    if kind == "length":
        return f"{1e3 * val:.3f} mm"
    return f"{val:g}"


def table(cmp: dict) -> str:
    """The comparison as a markdown table, its cost below it."""
    n = len(cmp["runs"])
    seeds = ", ".join(str(a["parameters"].get("seed")) for a, _, _ in cmp["runs"])
    floor = cmp["runs"][0][2] is not None
    lines = [f"{cmp['scene']}: RUN against REFERENCE, {n} pair(s) of one seed each (seeds {seeds})"
             + ("; chaos floor from RUN's perturbed copies" if floor else "; no perturbed copies: no floor"),
             "", f"| quantity | RUN{' (mean)' if n > 1 else ''} | REFERENCE{' (mean)' if n > 1 else ''} | "
             f"RUN − REFERENCE{' (mean ± se)' if n > 1 else ''} | chaos floor{' (rms)' if n > 1 else ''} | "
             "ratio |", "|---|---|---|---|---|---|"]
    for r in cmp["rows"]:
        unit = f" {r['unit']}" if r["unit"] else ""
        diff = f"{r['difference']:+.3g}" + (f" ± {r['se']:.2g}" if r["se"] == r["se"] else "") + unit
        fl = "" if r["floor"] != r["floor"] else f"{r['floor']:.3g}{unit}"
        ratio = "" if r["ratio"] != r["ratio"] else f"{r['ratio']:.2g}"
        a, b = _shown(r["run"], r["kind"]), _shown(r["reference"], r["kind"])
        lines.append(f"| {r['quantity']} | {a} | {b} | {diff} | {fl} | {ratio} |")
    c = cmp["cost"]
    lines += ["", f"cost: RUN takes {c['steps']:.3g} times REFERENCE's steps; wall time {c['wall']:.3g} "
              "times (comparable only for runs made on one quiet machine)"]
    return "\n".join(lines)


def write_comparison(cmp: dict, out) -> list[Path]:
    """comparison.csv, comparison.md and comparison.png (the scene's curves of every run) in out."""
    import csv

    from . import viz

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    keys = ["quantity", "unit", "n", "run", "reference", "difference", "se", "floor", "ratio"]
    with open(out / "comparison.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(cmp["rows"])
        w.writerow({"quantity": "cost: steps RUN / REFERENCE", "n": len(cmp["runs"]),
                    "run": cmp["cost"]["steps"]})
        w.writerow({"quantity": "cost: wall time RUN / REFERENCE", "n": len(cmp["runs"]),
                    "run": cmp["cost"]["wall"]})
    (out / "comparison.md").write_text(table(cmp) + "\n")
    first = cmp["runs"][0]             # each curve named by its role and its (first) folder
    more = ", ..." if len(cmp["runs"]) > 1 else ""
    names = [f"{role}: {r['folder'].name}{more}" if r is not None else role
             for role, r in zip(("RUN", "REFERENCE", "RUN, perturbed"), first, strict=True)]
    series = {name: [] for name in names}
    for trio in cmp["runs"]:
        for label, r in zip(names, trio, strict=True):
            if r is not None:
                series[label].append(r["data"])
    series = {k: v for k, v in series.items() if v}
    scene = cmp["scene"]
    seeds = ", ".join(str(a["parameters"].get("seed")) for a, _, _ in cmp["runs"])
    title = f"{scene}: RUN against REFERENCE, seed(s) {seeds}"
    if scene == "gyratory":         # (an ensemble as its mean and band, over the gyrations all have)
        curves = {}
        for k, v in series.items():
            m = min(len(d["gyration"]) for d in v)
            curves[k] = (v[0]["gyration"][:m], np.array([d["air_voids"][:m] for d in v]).squeeze(axis=0)
                         if len(v) == 1 else np.array([d["air_voids"][:m] for d in v]))
        fig = viz.air_voids_figure(curves, change=False, title=title)
    elif scene == "creep":
        fig = viz.creep_figure({k: [(d["time_s"], d["strain"]) for d in v] for k, v in series.items()},
                               title=title)
    else:
        fig = viz.cft_figure({k: [(d["displacement_m"], d["pressure_pa"], d["uplift_m"]) for d in v]
                              for k, v in series.items()}, title=title)
    fig.savefig(out / "comparison.png", dpi=120)
    return [out / "comparison.csv", out / "comparison.md", out / "comparison.png"]
