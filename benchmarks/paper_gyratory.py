"""The paper-size gyratory test, run (not extrapolated): uniform against graded mass scaling.

The paper's sample (5000 SMA11 stones, 6 %, 150 °C, 100 mm mould, 2 mm fines cut-off; the scene's
S from the inertial number) is prepared and settled once with uniform S, copied, and the test
(pressure ramp, then gyrations) run on the copies: with uniform S for --baseline-gyrations, and
with graded mass scaling (D21, reference radius --mass-scaling-radius) for --gyrations, and, with
--dt-factor F, graded at F times the scene's dt for --gyrations (what the time step does at this
size: the stiffest contact met, as dt^2 k / m* against the stability limit 4, is in each row).
Each run writes its results folder (parameters.json with the wall time of every phase, gyratory.csv,
figures) under benchmarks/out/paper_gyratory/; the summary table gives the measured wall time
of the ramp and of each gyration, and the air voids.

    python benchmarks/paper_gyratory.py [--gyrations 10] [--baseline-gyrations 1]
                                        [--mass-scaling-radius mean] [--stones 5000]
                                        [--dt-factor F]
"""

import argparse
import json
import time

import _common
import numpy as np

from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import GyratoryCompaction
from dem_asphalt.scenes.sample import copy_sample


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--gyrations", type=int, default=10)
    p.add_argument("--baseline-gyrations", type=int, default=1)
    p.add_argument("--mass-scaling-radius", default="mean")
    p.add_argument("--stones", type=int, default=5000)
    p.add_argument("--dt-factor", type=float, default=None,
                   help="also run graded mass scaling at this multiple of the scene's dt")
    a = p.parse_args(argv)
    mix = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=2e-3)
    t0 = time.perf_counter()
    settled = GyratoryCompaction(mix, 150, size="paper", n_stones=a.stones,
                                 mass_scaling_radius=None).prepare(progress=False)
    t_prep = time.perf_counter() - t0
    root = _common.OUT / "paper_gyratory"
    rows = []
    graded = f'graded "{a.mass_scaling_radius}"'
    runs = [("uniform S", None, a.baseline_gyrations, None, "uniform"),
            (graded, a.mass_scaling_radius, a.gyrations, None, "graded")]
    if a.dt_factor is not None:
        runs.append((f"{graded}, dt x {a.dt_factor:g}", a.mass_scaling_radius, a.gyrations, a.dt_factor,
                     f"graded_dt{a.dt_factor:g}"))
    dt_graded = None          # the graded run's dt (it runs before the dt x F one)
    for name, radius, gyrations, factor, folder in runs:
        if gyrations < 1:
            continue
        scene = GyratoryCompaction(mix, 150, size="paper", n_stones=a.stones, gyrations=gyrations,
                                   mass_scaling_radius=radius, force_gyrations=(0, gyrations),
                                   dt=None if factor is None else factor * dt_graded)
        res = scene.run(progress=False, sample=copy_sample(settled))
        if radius is not None and factor is None:
            dt_graded = res.parameters["dt"]
        out = res.save(root / folder,
                       extra={"command": "python benchmarks/paper_gyratory.py " + " ".join(argv or [])})
        t = res.parameters["timings"]
        f = res.force_distributions[gyrations]
        rows.append(dict(run=name, stones=settled.sim.state.n, dt_s=res.parameters["dt"],
                         mass_scaling=res.parameters["mass_scaling"],
                         max_factor=res.parameters["mass_scaling_max_factor"],
                         steps_per_gyration=res.parameters["steps_per_gyration"], gyrations=gyrations,
                         ramp_s=t["ramp_s"], gyration_s_mean=float(np.mean(t["gyrations_s"])),
                         gyration_s_max=float(np.max(t["gyrations_s"])),
                         voids_after_ramp=float(res.air_voids[0]), voids_end=float(res.air_voids[-1]),
                         change=float(res.air_void_change[-1]), fractured=int(res.fractured[-1]),
                         median_f_mpa=1e-6 * float(np.median(f)), max_f_mpa=1e-6 * float(np.max(f)),
                         kinetic_to_elastic_max=res.checks["kinetic_to_elastic_max"],
                         stiffness_ratio_max=res.checks["stiffness_ratio_max"],
                         dt_headroom=res.checks["dt_headroom"],
                         prepare_and_settle_s=t_prep, folder=str(out.relative_to(_common.OUT.parent))))
        print(json.dumps(rows[-1]), flush=True)
    base = rows[0]["gyration_s_mean"]
    lines = ["# The paper-size gyratory test, run", "",
             f"{rows[0]['stones']} stones, SMA11 6 %, 150 °C, 100 mm mould, 2 mm cut-off; one sample "
             f"prepared and settled with uniform S ({t_prep:.0f} s), copied for each run; environment: "
             f"{_common.environment()}.", "",
             "| run | dt [s] | S (largest S_i) | steps / gyration | gyrations | ramp [s] | one gyration "
             "[s], mean | vs the first row | voids after ramp [%] | voids at end [%] | change [%-pt] | "
             "fractured | median / max F/R0² [MPa] | KE/elastic max | stiffest dt²k/m* (limit 4) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['run']} | {r['dt_s']:.3g} | {r['mass_scaling']:g} ({r['max_factor']:.0f}) | "
                     f"{r['steps_per_gyration']} | {r['gyrations']} | {r['ramp_s']:.0f} | "
                     f"{r['gyration_s_mean']:.1f} | {r['gyration_s_mean'] / base:.2f} | "
                     f"{100 * r['voids_after_ramp']:.2f} | {100 * r['voids_end']:.2f} | "
                     f"{100 * r['change']:.2f} | {r['fractured']} | {r['median_f_mpa']:.3f} / "
                     f"{r['max_f_mpa']:.1f} | {r['kinetic_to_elastic_max']:.3g} | "
                     f"{r['stiffness_ratio_max']:.3g} |")
    _common.write("paper_gyratory", rows, "\n".join(lines))


if __name__ == "__main__":
    main()
