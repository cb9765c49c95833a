"""``python -m dem_asphalt contact``: mix design -> film -> contact law -> fracture, one contact.

1. Mix design: sample the stones of a mix (default SMA11 mean curve, PLACEHOLDER; 6 % binder),
   solve Eq (1) for the film thickness t and get the binder volume fraction phi_b.
2. The binder-film law with the (PLACEHOLDER) binder at the chosen temperature, scaled by phi_b.
3. Pair and wall contacts through a load-hold-unload-pull history at three loading rates.
4. A stone of the mix with a Weibull strength drawn from Eq (7), squeezed between two others
   until it fractures.

Writes a results folder: parameters.json, contact_history.csv, summary.csv, crush.csv, PNG plots.
"""

from __future__ import annotations

import csv
import dataclasses
import math

import numpy as np

from .contacts import BinderFilmContact, simulate_contact
from .materials import Binder, Stone
from .mix import Gradation, MixDesign

RATES_MM_PER_S = (1.0, 10.0, 100.0)


def add_arguments(p) -> None:
    p.add_argument("--temperature", type=float, default=150.0,
                   help="binder temperature [°C], 110-170 (PLACEHOLDER sets at 130 and 150 °C; between "
                        "them interpolated, beyond them shifted by an Arrhenius fit)")
    p.add_argument("--mix", default="SMA11", choices=("SMA11", "AC11", "SMA11S_DE"),
                   help="gradation (SMA11 and AC11 are PLACEHOLDER envelopes)")
    p.add_argument("--binder-content", type=float, default=0.06,
                   help="binder content, mass fraction of the mix")
    p.add_argument("--stones", type=int, default=5000, help="stones sampled for Eq (1)")
    p.add_argument("--seed", type=int, default=2019, help="seed of the stone and strength draws")
    p.add_argument("--film", type=float, default=None,
                   help="film thickness t [mm]; default: from the mix design (Eq 1)")
    p.add_argument("--radius", type=float, default=4.0, help="stone radius r [mm] (both stones)")
    p.add_argument("--surface-energy", type=float, default=5.0,
                   help="work of adhesion w [J/m^2] (paper 1e4, which no binder contact here "
                        "reaches; default 5 to show bond breaking)")
    p.add_argument("--steps", type=int, default=4000, help="time steps per history")


def check(args) -> None:
    """The options a run of ``contact`` needs, checked before any folder is made."""
    if args.steps < 100:
        raise ValueError(f"--steps = {args.steps} is outside the valid range: integers >= 100 (each "
                         "history is a load, a hold, an unload and a pull; fewer steps cannot resolve it)")
    if not args.radius > 0:
        raise ValueError(f"--radius = {args.radius:g} mm is outside the valid range (0, inf)")
    if args.film is not None and not args.film > 0:
        raise ValueError(f"--film = {args.film:g} mm is outside the valid range (0, inf)")
    if args.seed < 0:
        raise ValueError(f"--seed = {args.seed} is outside the valid range: integers >= 0")
    if args.stones < 2:
        raise ValueError(f"--stones = {args.stones} is outside the valid range: integers >= 2")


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
    mix = MixDesign(Gradation.preset(args.mix), args.binder_content)
    stones, film_mix, volumes = mix.sample(n=args.stones, rng=args.seed)
    film = film_mix if args.film is None else args.film * 1e-3
    phi_b = volumes.binder_volume_fraction
    binder = Binder.at_temperature(args.temperature, interpolate=True).scaled(phi_b)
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
    title = (f"binder-film contact: stones r = {1e3 * r:g} mm, film t = {1e3 * film:.3g} mm,\n"
             f"{args.temperature:g} °C, {args.mix} {100 * args.binder_content:g} % binder")
    _plots(results, film, out_dir, title)
    crush, strength = _crush(law, r, args.seed, args.steps)
    _write_csv(out_dir / "crush.csv", [
        {"h_m": crush.penetration[k], "normal_force_N": crush.normal_force[k],
         "stone_force_N": crush.stone_force[k], "fractured": int(crush.fractured[k])}
        for k in range(0, crush.times.size, max(1, crush.times.size // 400))])
    from .viz import compression_figure

    compression_figure(crush, r, r, film).savefig(out_dir / "crush.png", dpi=120)
    k = int(np.argmax(crush.fractured)) if crush.fractured.any() else None
    summary_mix = {
        "mix": args.mix, "binder_content": args.binder_content, "stones": int(stones.size),
        "film_thickness_mm": film * 1e3, "film_from_mix_mm": film_mix * 1e3, "phi_b": phi_b,
        "binder_vol_percent_of_solids": volumes.binder_percent_of_solids,
        "crush_strength_MPa": strength / 1e6, "crush_critical_force_N": crush.critical_force,
        "crush_fractured": k is not None,
        "crush_stone_overlap_at_fracture_um": None if k is None else (crush.penetration[k] - 2 * film) * 1e6,
    }
    params = {"law": _jsonable(dataclasses.asdict(law)), "binder_placeholder": binder.placeholder,
              "gradation_placeholder": mix.gradation.placeholder, "mix": summary_mix,
              "rates_mm_per_s": RATES_MM_PER_S, "radius_m": r, "steps": args.steps, "seed": args.seed,
              "history": "load to gap + 0.06 t, hold 0.5 s, unload and pull to -0.1 t"}
    return summary, summary_mix, params


def _crush(law, r, seed, steps):
    """Squeeze a stone of radius r between two others until it fractures (strength from Eq 7)."""
    from .fracture import WeibullStrength, diametral_compression

    strength = float(WeibullStrength().sample(np.array([r]), rng=seed)[0])
    f_max = strength * (r / 2) ** 2
    e_star = law.stone.plane_strain_modulus / 2
    delta_max = 1.5 * (3 * f_max / (4 * e_star * math.sqrt(r / 2))) ** (2 / 3)   # Hertz at 1.5 F_max
    gap = law.stone_gap(False)
    h = np.concatenate([np.linspace(0, gap, steps // 10, endpoint=False),
                        gap + np.linspace(0, delta_max, steps)])
    times = np.linspace(0, 1.0, h.size)
    return diametral_compression(law, times, h, radius=r, neighbour_radius=r, strength=strength), strength


def _write_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def _plots(results, film, out_dir, title=""):
    from .viz import contact_history_figure, regimes_figure, tangential_figure

    def save(fig, name, what):
        fig.suptitle(f"{what}\n{title}", fontsize=9)
        fig.savefig(out_dir / name, dpi=120)

    pair = {k: v for k, v in results.items() if k.startswith("pair")}
    wall = {k: v for k, v in results.items() if k.startswith("wall")}
    save(contact_history_figure(pair, film, component="binder"), "binder_force_pair.png",
         "two stones: load, hold, unload, pull at three rates")
    save(contact_history_figure(wall, film, component="binder", wall=True), "binder_force_wall.png",
         "a stone and a wall: load, hold, unload, pull at three rates")
    save(regimes_figure(next(iter(pair.values())), film), "regimes_pair.png",
         f"two stones at {next(iter(pair))[5:]}: film, then stones")
    save(tangential_figure(pair), "tangential_pair.png", "two stones: the shear that follows the overlap")


def _jsonable(x):
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, float) and math.isinf(x):
        return "inf"
    return x


def print_table(summary, summary_mix) -> None:
    m = summary_mix
    print(f"mix {m['mix']}, {100 * m['binder_content']:g} % binder, {m['stones']} stones: "
          f"film t = {m['film_thickness_mm']:.3f} mm, phi_b = {m['phi_b']:.3f}")
    head = (f"{'contact':>7} {'rate':>9} {'peak F':>10} {'peak binder':>12} {'min F':>9} "
            f"{'bond':>6} {'dissipated':>11}")
    print(head)
    print("-" * len(head))
    for s in summary:
        print(f"{s['contact']:>7} {s['rate_mm_per_s']:>6g} mm/s {s['peak_force_N']:>8.2f} N "
              f"{s['peak_binder_force_N']:>10.3f} N {s['min_force_N']:>7.3f} N "
              f"{'broke' if s['bond_broke'] else 'held':>6} {s['dissipated_energy_mJ']:>8.3f} mJ")
    if m["crush_fractured"]:
        print(f"crushed stone: strength {m['crush_strength_MPa']:.0f} MPa, F_max = "
              f"{m['crush_critical_force_N']:.0f} N, fractured at a stone overlap of "
              f"{m['crush_stone_overlap_at_fracture_um']:.1f} um")
