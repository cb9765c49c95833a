"""Worker processes against threads per run for the paper's study on Dask: the same runs of
``python -m dem_asphalt reproduce`` on a local cluster of as many single-thread worker processes
as cores (the default), and on one worker process whose runs use the engine's threads (adaptive,
up to the cores), each into a fresh folder; the wall time of each and whether the two give the
same numbers (they must: results do not depend on the thread count).

    python benchmarks/study_workers.py [--only fig5] [--stones 150] [--size quick]

Both configurations run the same runs in one invocation of this script, one after the other, on
a machine with nothing else running; the ratio is the number to read.
"""

import argparse
import os
import tempfile
import time

import _common
import numpy as np

from dem_asphalt.study import run_study


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", default="fig5", help="figures of the study to run (default fig5: 8 runs)")
    ap.add_argument("--stones", type=int, default=None,
                    help="stones of every run (default: the quick size)")
    ap.add_argument("--size", default="quick", help="study size (default quick)")
    args = ap.parse_args()
    cores = os.cpu_count() or 1
    only = args.only.split(",")
    rows, results = [], {}
    for label, workers in ((f"{cores} worker processes x 1 thread", cores),
                           ("1 worker process, the engine's threads", 1)):
        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            res = run_study(args.size, only, out, workers=workers, stones=args.stones,
                            burgers="placeholder", progress=False)
            wall = time.perf_counter() - t0
        if res.failed:
            raise SystemExit(f"{label}: {len(res.failed)} runs failed")
        results[label] = res.results
        # the threads each run was given, as the runs recorded them (a fixed count, or the adaptive
        # choice's maximum): what the configuration really ran
        given = sorted({(r["threads"]["max"], r["threads"]["fixed"]) for r in res.results.values()})
        rows.append({"configuration": label, "runs": len(res.results), "wall_s": round(wall, 1),
                     "run_time_sum_s": round(sum(r["wall_time_s"] for r in res.results.values()), 1),
                     "threads": ", ".join(f"{m} ({'fixed' if f else 'adaptive'})" for m, f in given)})
    a, b = results.values()
    curve = {"gyratory": "air_voids", "creep": "strain", "cft": "pressure"}
    same = all(np.array_equal(a[k][curve[a[k]["run"]["scene"]]], b[k][curve[a[k]["run"]["scene"]]])
               for k in a)
    base = rows[0]["wall_s"]
    lines = [f"# The study on Dask: worker processes against threads per run ({_common.environment()})",
             "",
             f"`reproduce --size {args.size} --only {args.only}`"
             + (f" with {args.stones} stones" if args.stones else "") + ", the same runs in each row.", "",
             "| configuration | threads a run (as recorded) | runs | wall time vs the first row | "
             "run times summed [s] |",
             "|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['configuration']} | {r['threads']} | {r['runs']} | {r['wall_s'] / base:.2f} | "
                     f"{r['run_time_sum_s']} |")
    lines += ["", f"The same numbers in both configurations: {'yes' if same else 'NO'}."]
    _common.write("study_workers", rows, "\n".join(lines))


if __name__ == "__main__":
    main()
