"""``python -m dem_asphalt gyratory | cft | creep``: the laboratory tests end to end.

mix design -> stones and film (Eq 1) -> gas at 30 % -> gravity settling -> the test -> a results
folder: parameters.json, a time-series CSV, PNG plots and VTK particle snapshots (settled and
final) for ParaView. The quick size uses a fines cut-off of 4 mm instead of 2 mm (fewer, larger
stones: a larger stable time step) so that it runs in a couple of minutes; ``--cutoff 2`` gives
the paper's.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .mix import Gradation, MixDesign

SCENES = ("gyratory", "cft", "creep")


#: --twist's values as the binder-film law's ``twist`` (D18: "mean"; docs/physics.md §10.2)
TWIST = {"mean": True, "pairs": "pairs", "off": False}


def add_arguments(p, scene: str) -> None:
    p.add_argument("--size", default="quick", choices=("quick", "paper"),
                   help="quick: a few hundred stones, short; paper: about 5000 stones, full length")
    p.add_argument("--temperature", type=float, default=150.0,
                   help="binder temperature [°C], 110-170 (PLACEHOLDER binder sets at 130 and 150 °C, "
                        "interpolated between them and shifted beyond them by an Arrhenius fit)")
    p.add_argument("--mix", default="SMA11", choices=("SMA11", "AC11", "SMA11S_DE"),
                   help="gradation (SMA11 and AC11 are PLACEHOLDER envelopes)")
    p.add_argument("--gradation", default=None, metavar="FILE.csv",
                   help="a gradation of your own instead of --mix: rows of sieve_mm,passing_percent "
                        "('#' lines: its source note)")
    p.add_argument("--binder-content", type=float, default=0.06, help="binder, mass fraction of the mix")
    p.add_argument("--cutoff", type=float, default=None,
                   help="fines cut-off sieve [mm] (default: 4 for quick, 2 for paper)")
    p.add_argument("--stones", type=int, default=None, help="number of stones (default: by size)")
    p.add_argument("--mass-scaling", type=float, default=None,
                   help="mass scaling S (default: from the inertial number, §10.2)")
    p.add_argument("--relaxation-target", type=float, default=None,
                   help="with the default S: also at most the S whose relaxation number (tau_1 over a "
                        "mean stone's period on its glassy film, §10.2) is at least this (e.g. 3; "
                        "default: the inertial number alone)")
    p.add_argument("--mass-scaling-radius", default=None,
                   help="graded mass scaling (D21): stones below this radius scaled up to its inertial "
                        "number, so they no longer set the time step: 'mean', 'max', a radius [mm], or "
                        "'none' for uniform S (default: 'mean' for gyratory, 'none' for cft and creep)")
    p.add_argument("--dt", type=float, default=None,
                   help="time step [s] (default: 0.2 of the normal critical-step estimate, with "
                        "--law burgers at most its shortest contact over 13 steps, §10.1; refused "
                        "above the critical step)")
    p.add_argument("--dt-safety", type=float, default=0.2, metavar="FACTOR",
                   help="without --dt: the step as this share of the normal critical-step estimate "
                        "(default 0.2, a PLACEHOLDER, §10.1; refused above the stiffest spring's "
                        "estimate, about 0.56 for the binder film)")
    p.add_argument("--seed", type=int, default=2019, help="seed of the stones, gas and strengths")
    p.add_argument("--perturb", action="store_true",
                   help="move every stone by one unit in the last place when the test begins: "
                        "beside the same seed's run without it, the difference is the chaos "
                        "floor of this sample (an error smaller than it is not resolved)")
    p.add_argument("--threads", type=int, default=None,
                   help="OpenMP threads (default: chosen while running, 1 or all cores by measured speed)")
    p.add_argument("--law", default=None, choices=("binder_film", "burgers", "hertz_control"),
                   help="contact law: binder_film (the paper's, default), burgers (the comparison "
                        "model on the bare stones, D16; values from --burgers, default the PLACEHOLDER "
                        "set 5e7 5e8 2e7 2e7 of notebook 08) or hertz_control (bare stones, no binder)")
    p.add_argument("--film-law", default="lee_radok", choices=("lee_radok", "confined"),
                   help="the binder-film law's film (D20): lee_radok, a viscoelastic half-space (the "
                        "paper's), or confined, with the thin-layer pressure of a confined incompressible "
                        "film added (beyond the paper)")
    p.add_argument("--twist", default="mean", choices=("mean", "pairs", "off"),
                   help="the binder-film law's twist of stored tangential vectors (D18): mean, with "
                        "the mean spin of the two bodies at every contact (the specification's), "
                        "pairs, at particle pairs only (a wall contact keeps the wall's frame; beyond "
                        "the specification: it cures a stone wedged in a wall corner, not one wedged "
                        "between two held stones, docs/physics.md 10.2), or off (the turn of the "
                        "normal alone: calm in both wedges)")
    p.add_argument("--burgers", type=float, nargs=4, default=None,
                   metavar=("E_M", "ETA_M", "E_K", "ETA_K"),
                   help="run the Burgers comparison model instead of the binder-film law, with these "
                        "Maxwell and Kelvin moduli [Pa] and viscosities [Pa s] (PLACEHOLDER values: "
                        "the paper's are not available; notebook 08 uses 5e7 5e8 2e7 2e7)")
    if scene == "gyratory":
        p.add_argument("--gyrations", type=int, default=None, help="gyrations (quick 5, paper 100)")
        p.add_argument("--converged", action="store_true",
                       help="settle as by default, then run the test at the mass scaling whose "
                            "answer ensembles showed not to move with S: graded S = 1 at 0.4 of "
                            "the critical step (about 12 times the default's steps; §10.2); not "
                            "with --mass-scaling, --mass-scaling-radius, --dt, --dt-safety or "
                            "--relaxation-target. Known defect: at the paper's size (5000 stones) "
                            "it went unstable in its first gyration and stopped, by the twist of D18 at "
                            "wall contacts (§10.2; --twist pairs leaves that out, --twist off also the "
                            "twist at pairs)")
        p.add_argument("--diameter", type=float, default=None,
                       help="mould diameter [mm] (quick 50, paper 100: PLACEHOLDER)")
    elif scene == "creep":
        p.add_argument("--hold", type=float, default=None, help="hold time [s] (quick 4, paper 200)")
        p.add_argument("--diameter", type=float, default=None, help="mould diameter [mm]")
    else:
        p.add_argument("--travel", type=float, default=None,
                       help="strip travel [mm] (quick 5, paper 40: PLACEHOLDER)")
        p.add_argument("--settle-scaling", type=float, default=1.0, metavar="FACTOR",
                       help="settle at FACTOR x S, then test at S (see benchmarks/cft_settle_scaling.py)")


def check(args) -> None:
    """What the scene's constructor cannot see, checked before any folder is made (the rest is
    checked by the scene's constructor, also before any folder)."""
    if args.seed < 0:
        raise ValueError(f"--seed = {args.seed} is outside the valid range: integers >= 0")
    if args.threads is not None and args.threads < 1:
        raise ValueError(f"--threads = {args.threads} is outside the valid range: integers >= 1")
    every = getattr(args, "checkpoint_every", 0.0)
    if not every >= 0:
        raise ValueError(f"--checkpoint-every = {every!r} is outside the valid range [0, inf) minutes")


def _scaling_radius(text, scene):
    """--mass-scaling-radius: absent (the scene's default), 'none', 'mean', 'max' or mm (-> m)."""
    if text is None:
        return "mean" if scene == "gyratory" else None
    if text == "none":
        return None
    if text in ("mean", "max"):
        return text
    try:
        return float(text) * 1e-3
    except ValueError:
        raise ValueError(f"--mass-scaling-radius = {text!r} is not one of 'none', 'mean', 'max' or a "
                         f"radius in mm (> 0)") from None


def _mix(args) -> MixDesign:
    cutoff = args.cutoff if args.cutoff is not None else (4.0 if args.size == "quick" else 2.0)
    if args.gradation is not None and not Path(args.gradation).is_file():
        raise ValueError(f"--gradation = {args.gradation!r}: no such file (valid: a CSV of "
                         "sieve_mm,passing_percent rows)")
    grad = Gradation.preset(args.mix) if args.gradation is None else Gradation.from_csv(args.gradation)
    return MixDesign(grad, args.binder_content, cutoff=cutoff * 1e-3)


def _law(args):
    """The scene's law= from --law and --burgers (None: the binder-film law)."""
    law = args.law or ("burgers" if args.burgers is not None else "binder_film")
    if args.burgers is not None and law != "burgers":
        raise ValueError(f"--burgers gives the Burgers law's values; it does not go with --law {law}")
    film_law = getattr(args, "film_law", "lee_radok")
    if film_law != "lee_radok" and law != "binder_film":
        raise ValueError(f"--film-law {film_law} is an option of the binder-film law; it does not go "
                         f"with --law {law} (valid: --film-law lee_radok)")
    twist = TWIST[getattr(args, "twist", "mean")]
    if twist is not True and law != "binder_film":
        raise ValueError(f"--twist {args.twist} is an option of the binder-film law; it does not go "
                         f"with --law {law} (valid: --twist mean)")
    if law == "burgers":
        from .contacts import BurgersContact

        e_m, eta_m, e_k, eta_k = args.burgers if args.burgers is not None else (5e7, 5e8, 2e7, 2e7)
        return BurgersContact(maxwell_modulus=e_m, maxwell_viscosity=eta_m, kelvin_modulus=e_k,
                              kelvin_viscosity=eta_k)
    if law == "hertz_control":
        from .scenes import hertz_control_law

        return hertz_control_law
    options = {**({"film_law": film_law} if film_law != "lee_radok" else {}),
               **({"twist": twist} if twist is not True else {})}
    if options:
        from functools import partial

        from .scenes import binder_film_law

        return partial(binder_film_law, **options)
    return None


def scene_options(args) -> tuple[MixDesign, dict]:
    """The mix and the keyword arguments every scene takes, as the command line ``args`` give them
    (size, stones, mass scaling, step, seed, threads, perturb, law)."""
    common = {"size": args.size, "n_stones": args.stones, "mass_scaling": args.mass_scaling,
              "mass_scaling_radius": _scaling_radius(args.mass_scaling_radius, args.scene),
              "dt": args.dt, "dt_safety": args.dt_safety, "relaxation_target": args.relaxation_target,
              "seed": args.seed, "num_threads": args.threads, "perturb": args.perturb,
              "law": _law(args)}
    return _mix(args), common


def run(args, out: Path, extra: dict, command=()):
    """Run the scene of ``args``, write the results folder (the result's ``save``, with ``extra``
    in parameters.json); return (summary rows, parameters). Every scene writes
    out/checkpoint.npz every --checkpoint-every minutes (``command``, the command line, kept in
    it for --resume) and continue from it with --resume."""
    from .scenes import CompactionFlowTest, CreepTest, GyratoryCompaction
    from .scenes.checkpoints import SceneCheckpoint

    every = getattr(args, "checkpoint_every", 0.0)
    if every < 0 or every != every:
        raise ValueError(f"--checkpoint-every = {every!r} is outside the valid range [0, inf) minutes")
    ck = {}
    if every > 0 or getattr(args, "resume", None) is not None:
        ck = {"checkpoint": SceneCheckpoint(out / "checkpoint.npz", every=60.0 * every if every > 0 else
                                            float("inf"), meta={"command_line": list(command)}),
              "resume": getattr(args, "resume", None) is not None}

    mix, common = scene_options(args)
    if args.scene == "gyratory":
        res = GyratoryCompaction(mix, args.temperature, gyrations=args.gyrations,
                                 diameter=None if args.diameter is None else args.diameter * 1e-3,
                                 converged=args.converged, **common).run(**ck)
        rows = [("air voids after the pressure ramp [%]", 100 * res.air_voids[0]),
                (f"air voids after {res.gyration[-1]} gyrations [%]", 100 * res.air_voids[-1]),
                ("change [%-points]", 100 * res.air_void_change[-1]),
                ("fractured stones", res.fractured[-1])]
        if res.force_distributions:
            g_last = max(res.force_distributions)
            f = res.force_distributions[g_last]
            if f.size:
                rows += [(f"max F/R0s^2 at gyration {g_last} [MPa]", f[-1] / 1e6),
                         (f"median F/R0s^2 at gyration {g_last} [MPa]", float(np.median(f)) / 1e6)]
    elif args.scene == "creep":
        res = CreepTest(mix, args.temperature, hold_time=args.hold,
                        diameter=None if args.diameter is None else args.diameter * 1e-3,
                        **common).run(**ck)
        rows = [("strain at the end of the ramp [%]", 100 * float(np.interp(1.0, res.time, res.strain))),
                ("strain at the end [%]", 100 * res.strain[-1])]
    else:
        res = CompactionFlowTest(mix, args.temperature,
                                 travel=None if args.travel is None else args.travel * 1e-3,
                                 settle_mass_scaling=args.settle_scaling, **common).run(**ck)
        rows = [("strip travel [mm]", 1e3 * res.displacement[-1]),
                ("final strip pressure [kPa]", res.pressure[-1] / 1e3),
                ("max uplift [mm]", 1e3 * res.uplift.max()), ("min uplift [mm]", 1e3 * res.uplift.min())]
    res.save(out, extra)
    smp = res.sample
    rows += [("stones", smp.sim.state.n), ("film thickness t [mm]", smp.film_thickness * 1e3),
             ("mass scaling S", res.parameters["mass_scaling"]),
             *((("mass scaling converged (§10.2)", "yes (--converged)" if res.parameters["converged"]
                 else "no: the scene's S; --converged removes its error at ~12x the steps"),)
               if "converged" in res.parameters else ()),
             *((("stones moved one unit in the last place (--perturb)", "yes"),)
               if res.parameters.get("perturbed") else ()),
             *((("relaxation number tau_1/period (§10.2)", res.parameters["relaxation_number"]),)
               if res.parameters.get("relaxation_number") is not None else ()),
             ("time step dt [s]", smp.sim.dt),
             *((f"check: {k}", val) for k, val in res.checks.items()),
             *_timing_rows(res.parameters.get("timings", {})),
             ("wall time [s]", res.wall_time), *_made_on_rows(res.parameters.get("made_on", []))]
    return rows, res.parameters


def _made_on_rows(pieces: list):
    """Where the run was made: one row per piece (a run resumed from a checkpoint has several)."""
    from .study import platform_label

    for i, p in enumerate(pieces):
        name = "made on" if len(pieces) == 1 else f"made on, piece {i + 1} (from {p['began'] or '?'})"
        yield (name, platform_label(p["platform"]))


def _timing_rows(timings: dict):
    """Wall time of each phase: settle, ramp, ...; the gyrations as their mean and total."""
    for key, val in timings.items():
        name = key.removesuffix("_s")
        if isinstance(val, list):
            if val:
                yield (f"time: {name} (mean of {len(val)}) [s]", sum(val) / len(val))
                yield (f"time: {name} (total) [s]", sum(val))
        else:
            yield (f"time: {name} [s]", val)


def print_table(rows) -> None:
    width = max(len(k) for k, _ in rows)
    for k, val in rows:
        text = f"{val:.4g}" if isinstance(val, float) else str(val)
        print(f"  {k:<{width}}  {text}")
