"""Speed against error for the Lee-Radok hereditary integral (issue: the binder-film law).

Three schemes (exact Prony recursion, O(n^2) direct quadrature, explicit-Euler Maxwell update) on
a constant-rate and a load-hold-unload history, against an adaptive-quadrature reference.
Cost per contact-step is measured with M contacts advanced together (NumPy, same style for all
three) and quoted relative to the recursion.

    python benchmarks/lee_radok_speed_error.py [--contacts M] [--quick]
"""

import argparse

import _common  # noqa: F401  (sets the BLAS thread count before numpy loads)

from dem_asphalt.benchmarking import format_table, lee_radok_speed_vs_error
from dem_asphalt.materials import Binder


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--contacts", type=int, default=1000)
    p.add_argument("--quick", action="store_true", help="fewer step sizes (a smoke run)")
    a = p.parse_args(argv)
    binder = Binder.at_temperature(150).scaled(0.43)   # PLACEHOLDER binder set, phi_b = 0.43
    steps = (25, 100, 400) if a.quick else (25, 50, 100, 200, 400, 800, 1600, 3200)
    rows = []
    for history in ("constant_rate", "load_hold_unload"):
        rows += lee_radok_speed_vs_error(binder, history, steps=steps, n_contacts=a.contacts,
                                         max_quadrature_steps=1600, repeats=3)
    md = ("# Lee-Radok: speed against error\n\n"
          f"Binder: 150 C PLACEHOLDER set scaled by phi_b = 0.43 (tau_1 = {binder.taus[0]} s); "
          f"{a.contacts} contacts per call; environment: {_common.environment()}.\n"
          "Error: max over 25 check times of |Phi - Phi_ref| / max |Phi_ref|; "
          "'unstable': explicit Euler with dt > 2 tau_1.\n\n" + format_table(rows))
    _common.write("lee_radok_speed_error", rows, md)


if __name__ == "__main__":
    main()
