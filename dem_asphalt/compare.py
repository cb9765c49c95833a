"""Two results folders of one scene compared, with the chaos floor beside each difference.

``python -m dem_asphalt compare RUN REFERENCE [--perturbed P] [--out DIR]``: the quantities each
scene's summary reports, read back from the folders (parameters.json and the scene's CSVs):

- gyratory: air voids after the ramp and after the last gyration both runs have, their change,
  the fractured stones, and at the last gyration both have recorded, the median and maximum
  F/R0s² of every compressive stone-stone contact and the median of D15's stone-bearing ones
  (stone-stone F/R0s² and stone-wall F/r² together);
- creep: the strain at the end of the ramp and at the end of the hold both runs have;
- cft: the strip pressure at the end of the travel both runs have, its mean over that travel,
  the largest and the smallest uplift.

Each row gives RUN − REFERENCE (%-points for fractions, per cent of REFERENCE for forces and
pressures, mm for the uplift; counts as counts). With P, a run of RUN's options and seed with
``--perturb`` (every stone one unit in the last place when the test began), each row also gives
RUN − P, the chaos floor: how far the same sample's answer moves by rounding alone, and the
ratio of the two. One pair is one draw of the floor, not its spread: a ratio near 1 says the
difference is not resolved; only ensembles (several seeds) bound it.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from .io import read_csv

__all__ = ["compare_folders", "read_results", "table", "write_comparison"]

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


def compare_folders(run, reference, perturbed=None) -> dict:
    """RUN against REFERENCE (and RUN's perturbed copy, the chaos floor): {"scene", "rows": [
    {quantity, run, reference, difference, unit, floor, ratio}], "runs": the read folders}.
    Refused (ValueError): folders of different scenes, or a perturbed folder whose run is not
    RUN's seed and options with --perturb."""
    runs = {"run": read_results(run), "reference": read_results(reference)}
    if perturbed is not None:
        runs["perturbed"] = read_results(perturbed)
    scene = runs["run"]["scene"]
    for name, r in runs.items():
        if r["scene"] != scene:
            raise ValueError(f"{name} = {str(r['folder'])!r} is a {r['scene']} run, run = "
                             f"{str(runs['run']['folder'])!r} a {scene} run: valid, folders of one scene")
    if perturbed is not None:
        p, q = runs["perturbed"]["parameters"], runs["run"]["parameters"]
        if not p.get("perturbed"):
            raise ValueError(f"perturbed = {str(perturbed)!r} was not run with --perturb (valid: the run's "
                             "options and seed with --perturb)")
        if q.get("perturbed"):
            raise ValueError(f"run = {str(run)!r} was run with --perturb: valid, the unperturbed run")
        same = ("seed", "n_stones", "mass_scaling", "dt", "law")
        for key in same:
            if p.get(key) != q.get(key):
                raise ValueError(f"perturbed = {str(perturbed)!r} differs from run in {key} ({p.get(key)!r} "
                                 f"against {q.get(key)!r}): valid, the same options and seed with --perturb")
    others = [r for k, r in runs.items() if k != "run"]
    mine = _quantities(runs["run"], others)
    ref = {name: val for name, val, _ in _quantities(runs["reference"], [runs["run"], *others[1:]])}
    pert = ({name: val for name, val, _ in _quantities(runs["perturbed"], [runs["run"], runs["reference"]])}
            if perturbed is not None else {})
    rows = []
    for name, val, kind in mine:
        if name not in ref:
            continue
        diff = _difference(val, ref[name], kind)
        floor = _difference(val, pert[name], kind) if name in pert else math.nan
        if floor != floor:              # no perturbed run
            ratio = math.nan
        elif floor == 0.0:
            ratio = math.inf if diff != 0.0 else math.nan
        else:
            ratio = abs(diff / floor)
        rows.append({"quantity": name, "run": val, "reference": ref[name], "difference": diff,
                     "unit": UNIT[kind], "floor": floor, "ratio": ratio, "kind": kind})
    return {"scene": scene, "rows": rows, "runs": runs}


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
    """The comparison as a markdown table."""
    runs = cmp["runs"]
    head = (f"RUN {runs['run']['folder']} against REFERENCE {runs['reference']['folder']}"
            + (f", chaos floor from {runs['perturbed']['folder']}" if "perturbed" in runs else ""))
    lines = [head, "", "| quantity | RUN | REFERENCE | RUN − REFERENCE | RUN − PERTURBED (floor) | ratio |",
             "|---|---|---|---|---|---|"]
    for r in cmp["rows"]:
        floor = "" if r["floor"] != r["floor"] else f"{r['floor']:+.3g} {r['unit']}"
        ratio = "" if r["ratio"] != r["ratio"] else f"{r['ratio']:.2g}"
        a, b = _shown(r["run"], r["kind"]), _shown(r["reference"], r["kind"])
        lines.append(f"| {r['quantity']} | {a} | {b} | {r['difference']:+.3g} {r['unit']} | {floor} | "
                     f"{ratio} |")
    return "\n".join(lines)


def write_comparison(cmp: dict, out) -> list[Path]:
    """comparison.csv, comparison.md and comparison.png (the scene's curves of each run) in out."""
    import csv

    from . import viz

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    keys = ["quantity", "run", "reference", "difference", "unit", "floor", "ratio"]
    with open(out / "comparison.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(cmp["rows"])
    (out / "comparison.md").write_text(table(cmp) + "\n")
    labels = {"run": "RUN", "reference": "REFERENCE", "perturbed": "RUN, perturbed"}
    series = {labels[k]: r["data"] for k, r in cmp["runs"].items()}
    scene = cmp["scene"]
    if scene == "gyratory":
        fig = viz.air_voids_figure({k: (d["gyration"], d["air_voids"]) for k, d in series.items()},
                                   title="compared runs")
    elif scene == "creep":
        fig = viz.creep_figure({k: (d["time_s"], d["strain"]) for k, d in series.items()},
                               title="compared runs")
    else:
        fig = viz.cft_figure({k: (d["displacement_m"], d["pressure_pa"], d["uplift_m"])
                              for k, d in series.items()}, title="compared runs")
    fig.savefig(out / "comparison.png", dpi=120)
    return [out / "comparison.csv", out / "comparison.md", out / "comparison.png"]
