"""Speed against error of settling the compaction flow test's sample at a larger mass scaling.

The quick CFT spends most of its wall time settling: a binder sample creeps under its own
weight long after its kinetic energy is tiny, and the scene waits until the mean particle speed
is below 10 % of the strip's. That creep is quasi-static, so its simulated time hardly depends
on S while its steps fall as 1/sqrt(S): ``settle_mass_scaling=f`` settles at f S (dt x sqrt f),
then runs the test at the scene's S and dt.

Per seed, three runs of the scene (quick size unless told, SMA11 6 %, 150 °C):

- the reference: settled and tested at the scene's S (``settle_mass_scaling=1``, the default);
- the chaos floor: the same run with dt one unit in the last place larger, so that the two
  differ only by rounding from the first step;
- each factor f: settled at f S, tested at S.

Per run: the settled height (mean of the 10 highest material points), the strip pressure at
each millimetre of travel and its mean over the travel, the uplift at the end, the settling's
steps and wall time and the run's wall time. The table gives the paired differences to the
reference (mean over the seeds +- its standard error) beside the chaos floor's, and the wall
time relative to the reference.

    python benchmarks/cft_settle_scaling.py [--seeds 3] [--factors 16] [--travel 3] [--stones 300]
"""

import argparse
import math

import _common
import numpy as np

from dem_asphalt.analysis import top_surface
from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import CompactionFlowTest


def measure(res, travel_mm):
    st, par = res.sample.sim.state, res.parameters
    marks = np.arange(1, int(math.floor(travel_mm + 1e-9)) + 1) * 1e-3
    return {"settled_top_mm": 1e3 * top_surface(res.sample.settled_x[:, 2], st.radius),
            "mean_pressure_kpa": float(np.mean(res.pressure[1:])) / 1e3,
            **{f"pressure_{round(1e3 * m)}mm_kpa": float(np.interp(m, res.displacement, res.pressure)) / 1e3
               for m in marks},
            "uplift_end_mm": 1e3 * float(res.uplift[-1]),
            "settle_steps": par["settle"]["steps"], "settle_wall_s": par["timings"]["settle_s"],
            "wall_s": res.wall_time}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--factors", type=float, nargs="+", default=[16.0])
    p.add_argument("--travel", type=float, default=3.0, help="strip travel [mm]")
    p.add_argument("--stones", type=int, default=300)
    a = p.parse_args(argv)
    mix = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=4e-3)
    kw = dict(n_stones=a.stones, travel=a.travel * 1e-3)
    runs = {"reference (settled at S)": [], "chaos floor (dt + 1 ulp)": [],
            **{f"settled at {f:g} S": [] for f in a.factors}}
    for seed in range(1, a.seeds + 1):
        ref = CompactionFlowTest(mix, seed=seed, **kw).run(progress=False)
        runs["reference (settled at S)"].append(measure(ref, a.travel))
        dt = float(np.nextafter(ref.parameters["dt"], np.inf))
        runs["chaos floor (dt + 1 ulp)"].append(
            measure(CompactionFlowTest(mix, seed=seed, dt=dt, **kw).run(progress=False), a.travel))
        for f in a.factors:
            runs[f"settled at {f:g} S"].append(
                measure(CompactionFlowTest(mix, seed=seed, settle_mass_scaling=f, **kw).run(progress=False),
                        a.travel))
        print(f"seed {seed} done", flush=True)
    ref = runs["reference (settled at S)"]
    quantities = [q for q in ref[0] if q not in ("settle_steps", "settle_wall_s", "wall_s")]
    rows, lines = [], []
    head = "| run | " + " | ".join(quantities) + " | settling steps | settling wall | run wall |"
    lines += [f"# CFT: settling at a larger mass scaling ({a.seeds} seeds, {a.stones} stones, "
              f"{a.travel:g} mm of travel)", "", _common.environment(), "",
              "Each cell of a lever: the ensemble mean of the run, then the paired difference to the "
              "reference (mean +- standard error over the seeds). Wall times: the sum over the seeds "
              "relative to the reference's.", "", head, "|" + " --- |" * (len(quantities) + 4)]
    for name, rs in runs.items():
        cells, row = [], {"run": name}
        for q in quantities:
            val = np.array([r[q] for r in rs])
            d = val - np.array([r[q] for r in ref])
            se = d.std(ddof=1) / math.sqrt(d.size) if d.size > 1 else float("nan")
            row[q], row[f"{q}_diff"], row[f"{q}_diff_se"] = val.mean(), d.mean(), se
            diff = "" if rs is ref else f" ({d.mean():+.3g} ± {se:.2g})"
            cells.append(f"{val.mean():.4g}{diff}")
        steps = sum(r["settle_steps"] for r in rs) / sum(r["settle_steps"] for r in ref)
        sw = sum(r["settle_wall_s"] for r in rs) / sum(r["settle_wall_s"] for r in ref)
        w = sum(r["wall_s"] for r in rs) / sum(r["wall_s"] for r in ref)
        row.update(settle_steps_ratio=steps, settle_wall_ratio=sw, wall_ratio=w)
        rows.append(row)
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {steps:.2f} | {sw:.2f} | {w:.2f} |")
    lines += ["", "Reference wall time per run (this machine, for scale only): "
              f"{np.mean([r['wall_s'] for r in ref]):.0f} s, of which settling "
              f"{np.mean([r['settle_wall_s'] for r in ref]):.0f} s."]
    _common.write("cft_settle_scaling", rows, "\n".join(lines))


if __name__ == "__main__":
    main()
