"""The paper's size: what one step of the paper-size gyratory sample costs.

The gyratory scene at size "paper" (5000 SMA11 stones, 6 % binder, 150 °C, 100 mm mould, 2 mm
fines cut-off) is prepared and settled once, then the settled bed is advanced by a fraction of a
gyration's steps with 1 and 2 threads (no plate: the bed's own contacts, the part the gyrations
spend their time in). Reports particle-steps per second, list pairs per particle, the time of
preparing and settling, and the wall time one gyration would take at that rate (steps per
gyration = 1 / (0.5 rev/s x dt)); an extrapolation, not a measured gyration.

    python benchmarks/paper_size_step.py [--fraction 0.01] [--stones 5000]
"""

import argparse
import time

import _common

from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import GyratoryCompaction


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--fraction", type=float, default=0.01, help="of a gyration's steps, per timing")
    p.add_argument("--stones", type=int, default=5000)
    a = p.parse_args(argv)
    mix = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=2e-3)
    scene = GyratoryCompaction(mix, 150, size="paper", n_stones=a.stones)
    t0 = time.perf_counter()
    smp = scene.prepare(progress=False)
    t_prep = time.perf_counter() - t0
    sim = smp.sim
    per_gyr = int(round(1.0 / (scene.speed * sim.dt)))
    steps = max(1, int(a.fraction * per_gyr))
    rows = []
    for threads in (1, 2):
        sim.set_threads(threads)
        sim.advance(50)
        t1 = time.perf_counter()
        sim.advance(steps)
        wall = time.perf_counter() - t1
        rate = sim.state.n * steps / wall
        rows.append(dict(threads=threads, stones=sim.state.n, steps=steps, dt_s=sim.dt,
                         mass_scaling=sim.state.mass_scaling,
                         pairs_per_particle=sim.pairs.shape[0] / sim.state.n,
                         particle_steps_per_s=rate, gyration_s=per_gyr * sim.state.n / rate,
                         prepare_and_settle_s=t_prep))
    lines = ["# One step of the paper-size gyratory sample", "",
             f"{rows[0]['stones']} stones, S = {rows[0]['mass_scaling']:g}, dt = {rows[0]['dt_s']:.3g} s, "
             f"{per_gyr} steps a gyration, prepare + settle {t_prep:.0f} s; {steps} steps timed per row; "
             f"environment: {_common.environment()}.", "",
             "| threads | particle-steps / s | list pairs / particle | one gyration at this rate [s] |",
             "|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['threads']} | {r['particle_steps_per_s']:.3g} | {r['pairs_per_particle']:.2f} | "
                     f"{r['gyration_s']:.0f} |")
    _common.write("paper_size_step", rows, "\n".join(lines))


if __name__ == "__main__":
    main()
