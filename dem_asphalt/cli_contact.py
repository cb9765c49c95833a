"""``python -m dem_asphalt contact``: the single-contact demonstration from the command line.

Drives pair and wall contacts through a load-hold-unload-pull history at several loading rates,
then writes a results folder: parameters.json, contact_history.csv, summary.csv and PNG plots.
"""

from __future__ import annotations

import csv
import dataclasses
import math

import numpy as np

from .contacts import BinderFilmContact, simulate_contact
from .materials import Binder, Stone

RATES_MM_PER_S = (1.0, 10.0, 100.0)


def add_arguments(p) -> None:
    p.add_argument("--temperature", type=float, default=150.0,
                   help="binder temperature [°C] (PLACEHOLDER sets at 130 and 150 °C; between them "
                        "interpolated)")
    p.add_argument("--binder-fraction", type=float, default=0.43,
                   help="binder volume fraction phi_b of the binder phase (scales the alphas)")
    p.add_argument("--film", type=float, default=0.5, help="film thickness t [mm]")
    p.add_argument("--radius", type=float, default=4.0, help="stone radius r [mm] (both stones)")
    p.add_argument("--surface-energy", type=float, default=5.0,
                   help="work of adhesion w [J/m^2] (paper 1e4, which no binder contact here "
                        "reaches; default 5 to show bond breaking)")
    p.add_argument("--steps", type=int, default=4000, help="time steps per history")


def history(rate_mm_per_s: float, film: float, gap: float, steps: int):
    """Load to 0.06 t past the stone-contact gap, hold 0.5 s, unload and pull to h = -0.1 t."""
    rate = rate_mm_per_s * 1e-3
    h_peak = gap + 0.06 * film
    t1 = h_peak / rate
    t2 = t1 + 0.5
    t3 = t2 + 1.1 * h_peak / rate
    times = np.linspace(0.0, t3, steps + 1)
    return times, np.interp(times, [0.0, t1, t2, t3], [0.0, h_peak, h_peak, -0.1 * h_peak])


def run(args, out_dir, progress) -> list[dict]:
    binder = Binder.at_temperature(args.temperature, interpolate=True).scaled(args.binder_fraction)
    film = args.film * 1e-3
    r = args.radius * 1e-3
    law = BinderFilmContact(Stone(), binder, film, surface_energy=args.surface_energy)
    cases = [(rate, wall) for wall in (False, True) for rate in RATES_MM_PER_S]
    results, summary, rows = {}, [], []
    for rate, wall in progress(cases, desc="contact histories"):
        times, h = history(rate, film, law.stone_gap(wall), args.steps)
        s = 0.02 * np.clip(h, 0.0, None)            # a small shear that follows the overlap
        res = simulate_contact(law, times, h, stone_radii=(r, None) if wall else (r, r),
                               tangential=s, wall=wall)
        label = f"{'wall' if wall else 'pair'} {rate:g} mm/s"
        results[label] = res
        summary.append({
            "contact": "wall" if wall else "pair", "rate_mm_per_s": rate,
            "peak_force_N": float(res.normal_force.max()),
            "peak_binder_force_N": float(res.binder_force.max()),
            "min_force_N": float(res.normal_force.min()),
            "bond_broke": bool((~res.bonded).any()),
            "peak_tangential_N": float(res.tangential_magnitude.max()),
            "dissipated_energy_mJ": res.dissipated_energy * 1e3,
        })
        for k in range(0, times.size, max(1, times.size // 400)):
            rows.append({"case": label, "time_s": times[k], "h_m": h[k],
                         "normal_force_N": res.normal_force[k], "binder_force_N": res.binder_force[k],
                         "stone_force_N": res.stone_force[k],
                         "tangential_force_N": res.tangential_magnitude[k],
                         "bonded": int(res.bonded[k]), "stones_touching": int(res.stones_touching[k])})
    _write_csv(out_dir / "contact_history.csv", rows)
    _write_csv(out_dir / "summary.csv", summary)
    _plots(results, film, out_dir)
    params = {"law": _jsonable(dataclasses.asdict(law)), "binder_placeholder": binder.placeholder,
              "rates_mm_per_s": RATES_MM_PER_S, "radius_m": r, "steps": args.steps,
              "history": "load to gap + 0.06 t, hold 0.5 s, unload and pull to -0.1 t"}
    return summary, params


def _write_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def _plots(results, film, out_dir):
    from .viz import contact_history_figure, regimes_figure, tangential_figure

    pair = {k: v for k, v in results.items() if k.startswith("pair")}
    wall = {k: v for k, v in results.items() if k.startswith("wall")}
    contact_history_figure(pair, film, component="binder").savefig(out_dir / "binder_force_pair.png",
                                                                   dpi=120)
    contact_history_figure(wall, film, component="binder").savefig(out_dir / "binder_force_wall.png",
                                                                   dpi=120)
    regimes_figure(next(iter(pair.values())), film).savefig(out_dir / "regimes_pair.png", dpi=120)
    tangential_figure(pair).savefig(out_dir / "tangential_pair.png", dpi=120)


def _jsonable(x):
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, float) and math.isinf(x):
        return "inf"
    return x


def print_table(summary) -> None:
    head = (f"{'contact':>7} {'rate':>9} {'peak F':>10} {'peak binder':>12} {'min F':>9} "
            f"{'bond':>6} {'dissipated':>11}")
    print(head)
    print("-" * len(head))
    for s in summary:
        print(f"{s['contact']:>7} {s['rate_mm_per_s']:>6g} mm/s {s['peak_force_N']:>8.2f} N "
              f"{s['peak_binder_force_N']:>10.3f} N {s['min_force_N']:>7.3f} N "
              f"{'broke' if s['bond_broke'] else 'held':>6} {s['dissipated_energy_mJ']:>8.3f} mJ")
