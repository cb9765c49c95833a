"""The time step of the paper-size gyratory test on the default run's own settled sample.

The sample is prepared and settled exactly as `python -m dem_asphalt gyratory --size paper
--gyrations G --seed S --threads 1` settles it (the same command-line defaults, the same seed),
and its test (pressure ramp, then the gyrations) is then run at --factor times the scene's
dt_safety (docs/physics.md §10.1: 0.2 of the normal estimate of the critical step): the step's
error at the paper's size, where one sample's chaos floor is small. The results folder goes to
--out (default benchmarks/out/paper_time_step/dt_xF); compare it with the default run and that
run's --perturb copy:

    python benchmarks/paper_time_step.py --factor 2 --out results/dt_x2
    python -m dem_asphalt compare --run results/default --reference results/dt_x2 \\
        --perturbed results/perturbed --out dt_x2_vs_default

Each factor is its own process and settles the sample again (a settled 5000-stone sample is
not kept between processes); the settling is the default run's to the last bit, which the script
checks against --settled (the default run's settled.vtk) when it is given.

With --twist pairs|off (and --factor 1) the test runs at the scene's step under another twist rule
of the stored shear (docs/physics.md §10.2) on the sample settled under D18
(``scenes.with_twist``): the rule judged on one settled sample, where runs of the command line
with --twist settle a sample of their own.

    python benchmarks/paper_time_step.py [--factor 2] [--seed 2019] [--gyrations 3] [--stones N]
                                         [--twist mean|pairs|off] [--out DIR]
                                         [--settled results/default/settled.vtk]
"""

import argparse
import sys
import time
from pathlib import Path

import _common
import numpy as np

from dem_asphalt import cli_scenes
from dem_asphalt.__main__ import build_parser
from dem_asphalt.io import read_vtk
from dem_asphalt.scenes import GyratoryCompaction, with_twist


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--factor", type=float, default=2.0, help="the test's dt_safety over the scene's")
    p.add_argument("--seed", type=int, default=2019)
    p.add_argument("--gyrations", type=int, default=3)
    p.add_argument("--stones", type=int, default=None, help="stones (default: the paper's 5000)")
    p.add_argument("--out", type=Path, default=None)
    p.add_argument("--twist", default="mean", choices=("mean", "pairs", "off"),
                   help="the test's twist rule (D18: mean), the settling's is D18's")
    p.add_argument("--settled", type=Path, default=None,
                   help="the default run's settled.vtk: the settled positions must match it")
    a = p.parse_args(argv)
    if not a.factor > 0:
        raise ValueError(f"--factor = {a.factor!r} is outside the valid range (0, inf)")
    cmd = ["gyratory", "--size", "paper", "--gyrations", str(a.gyrations), "--seed", str(a.seed),
           "--threads", "1"] + ([] if a.stones is None else ["--stones", str(a.stones)])
    args = build_parser().parse_args(cmd)
    # the scene as the command line builds it (cli_scenes.run), for the settling
    mix, common = cli_scenes.scene_options(args)
    kw = dict(gyrations=args.gyrations, diameter=None, converged=False)
    t0 = time.perf_counter()
    smp = GyratoryCompaction(mix, args.temperature, **kw, **common).prepare(progress=True)
    print(f"settled in {time.perf_counter() - t0:.0f} s", flush=True)
    if a.settled is not None:
        # settled.vtk keeps 10 significant digits: 5e-10 m at these coordinates
        dev = float(np.abs(smp.sim.state.x - read_vtk(a.settled)["x"]).max())
        if dev > 1e-9:
            sys.exit(f"the settled sample is not {a.settled}'s: positions differ by up to {dev:.3g} m")
        print(f"settled positions match {a.settled} within {dev:.2g} m", flush=True)
    common["dt_safety"] = a.factor * args.dt_safety
    if a.twist != "mean":
        smp = with_twist(smp, cli_scenes.TWIST[a.twist])
    res = GyratoryCompaction(mix, args.temperature, **kw, **common).run(progress=True, sample=smp)
    out = a.out or _common.OUT / "paper_time_step" / (f"dt_x{a.factor:g}"
                                                      + ("" if a.twist == "mean" else f"_twist_{a.twist}"))
    res.save(out, {"command": "python benchmarks/paper_time_step.py " + " ".join(argv or sys.argv[1:])})
    print(f"dt = {res.parameters['dt']:.3g} s, air voids after the ramp {100 * res.air_voids[0]:.2f} %, "
          f"after {a.gyrations} gyrations {100 * res.air_voids[-1]:.2f} %; wrote {out}")


if __name__ == "__main__":
    main()
