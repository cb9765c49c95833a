"""Speed against error of the mass scaling in the gyratory test, and the cost of the paper size.

1. The quick gyratory scene: one settled sample (seeded, settled at the scene's own S, chosen
   from the inertial number, §10.2), copied, and the test run on each copy at S/2, S and
   2S: air voids per gyration, the largest difference to the S/2 run (the better converged one),
   and the wall time of the test. Also the same three S with the sample settled at that S too
   (what a user gets from --mass-scaling alone).
The paper size's cost per step: ``benchmarks/paper_size_step.py``.

    python benchmarks/gyratory_mass_scaling.py [--gyrations 5]
"""

import argparse
import copy

import _common
import numpy as np

from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import GyratoryCompaction, quasi_static_mass_scaling


def mass_scaling_rows(gyrations, n_stones):
    mix = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=4e-3)
    base = GyratoryCompaction(mix, 150.0, n_stones=n_stones, gyrations=gyrations)
    d_mean = 2.0 * float(np.mean(mix.sample(n=2000, rng=base.seed)[0]))
    s_scene = quasi_static_mass_scaling(base.strain_rate(), d_mean, mix.stone.density, base.pressure)
    settled = base.prepare(progress=False)
    rows = []
    for same_sample in (True, False):
        ref = None
        for factor in (0.5, 1.0, 2.0):
            s = s_scene * factor
            g = GyratoryCompaction(mix, 150.0, n_stones=n_stones, gyrations=gyrations, mass_scaling=s)
            if same_sample:
                smp = copy.copy(settled)
                smp.sim, smp.parameters = settled.sim.copy(), dict(settled.parameters)
                r = g.run(progress=False, sample=smp)
            else:
                r = g.run(progress=False)
            ref = ref or r
            dv = np.abs(r.air_void_change - ref.air_void_change)
            rows.append(dict(sample="one settled sample" if same_sample else "settled at each S",
                             mass_scaling=s, factor=factor, dt=r.parameters["dt"],
                             inertial_number=r.checks["inertial_number"],
                             voids_start=r.air_voids[0], voids_end=r.air_voids[-1],
                             change_end=r.air_void_change[-1],
                             max_change_diff_vs_half=float(dv.max()), wall_time=r.wall_time))
    return rows, s_scene


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--gyrations", type=int, default=5)
    p.add_argument("--stones", type=int, default=300)
    a = p.parse_args(argv)
    rows, s_scene = mass_scaling_rows(a.gyrations, a.stones)
    lines = ["# Gyratory compaction: mass scaling against the air-void curve", "",
             f"Quick scene, {a.stones} stones, {a.gyrations} gyrations, SMA11 6 %, 150 °C, seed 2019; "
             f"the scene's own S = {s_scene:g} (inertial number <= 1e-3); environment: "
             f"{_common.environment()}.", "",
             "| sample | S | x scene S | dt [s] | inertial number | voids start | voids end | change "
             "[%-pt] | max |change - change(S/2)| [%-pt] | wall time vs S/2 |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    t_ref = rows[0]["wall_time"]
    for r in rows:
        lines.append(f"| {r['sample']} | {r['mass_scaling']:g} | {r['factor']:g} | {r['dt']:.3g} | "
                     f"{r['inertial_number']:.2g} | {100 * r['voids_start']:.2f} | "
                     f"{100 * r['voids_end']:.2f} | {100 * r['change_end']:.3f} | "
                     f"{100 * r['max_change_diff_vs_half']:.3f} | {r['wall_time'] / t_ref:.2f} |")
    _common.write("gyratory_mass_scaling", rows, "\n".join(lines))


if __name__ == "__main__":
    main()
