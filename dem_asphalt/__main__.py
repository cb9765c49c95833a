"""Command line: ``python -m dem_asphalt <scene> [options]``.

Scenes: ``gyratory`` (the main job: a gyratory compaction from the mix design to air voids per
gyration), ``cft`` (compaction flow test), ``creep`` (constant load), each ``--size quick`` or
``paper``; ``contact`` (one binder-film contact through load-hold-unload-pull histories). Every
run writes a results folder (default ./results/<scene>-<timestamp>/) with parameters.json, CSV
time series and PNG plots (the scenes also VTK snapshots and frames.npz), and prints a summary
table. ``animate DIR`` turns a gyratory or cft results folder into animation.gif (and .mp4 with
ffmpeg); ``compare --run A.. --reference B..`` sets results folders of one scene side by side
in pairs of one seed (with ``--perturbed``, the chaos floor beside each difference); ``explore``
serves the explorers as a Voilà app on 127.0.0.1; ``reproduce`` runs the paper's study.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from datetime import datetime
from pathlib import Path

from . import __version__


def _progress(iterable, desc):
    from tqdm.auto import tqdm

    return tqdm(iterable, desc=desc, disable=None)


class _Help(argparse.HelpFormatter):
    """Every option's help ends with its default, unless the text already gives it."""

    def _get_help_string(self, action):
        text = action.help or ""
        if ("default" not in text and action.default not in (None, False, argparse.SUPPRESS)
                and action.option_strings):
            text += " (default: %(default)s)"
        return text


def build_parser() -> argparse.ArgumentParser:
    """The command line's parser, every sub-command with its options."""
    p = argparse.ArgumentParser(prog="python -m dem_asphalt", description=__doc__.splitlines()[0],
                                formatter_class=_Help)
    p.add_argument("--version", action="version", version=f"dem_asphalt {__version__}")
    sub = p.add_subparsers(dest="scene", required=True)

    def command(name: str, help: str) -> argparse.ArgumentParser:
        """A sub-command whose --help shows every default (_Help)."""
        return sub.add_parser(name, help=help, formatter_class=_Help)

    from . import cli_contact, cli_scenes

    helps = {"gyratory": "gyratory compaction (the main job)", "cft": "compaction flow test",
             "creep": "constant-load creep"}
    for scene in cli_scenes.SCENES:
        ps = command(scene, helps[scene])
        ps.add_argument("--out", type=Path, default=None,
                        help="results folder (default: results/<scene>-<time>; an existing one is refused "
                             "unless --overwrite)")
        ps.add_argument("--overwrite", action="store_true",
                        help="empty an existing results folder given by --out before the run")
        cli_scenes.add_arguments(ps, scene)
        ps.add_argument("--checkpoint-every", type=float, default=10.0, metavar="MIN",
                        help="write checkpoint.npz into the results folder every MIN minutes of wall "
                             "time (0: never), deleted when the run ends (default: 10)")
        ps.add_argument("--resume", type=Path, default=None, metavar="DIR",
                        help="continue the stopped run of results folder DIR from its checkpoint, with "
                             "the options it was started with (only --threads and --checkpoint-every "
                             "may be given), to the final state of an uninterrupted run"
                             + ("; with --gyrations N --out NEW: end it after N gyrations (at least "
                                "those it has begun) in NEW, its results so far, DIR's checkpoint "
                                "kept" if scene == "gyratory" else ""))
    pc = command("contact", "single binder-film contact histories (notebooks 01-02)")
    pc.add_argument("--out", type=Path, default=None, help="results folder")
    cli_contact.add_arguments(pc)
    pr = command("reproduce", "the paper's study (figures 4-7) on Dask, with a report")
    pr.add_argument("--size", default="quick", choices=("quick", "medium", "paper"),
                    help="quick: minutes; medium: larger samples; paper: the paper's sizes (hours a run)")
    pr.add_argument("--only", default=None,
                    help="comma-separated figures to run (fig4,fig5,fig6,fig7; default all)")
    pr.add_argument("--out", type=Path, default=Path("reproduction"),
                    help="study folder (runs/, report.md, figures); a run done there is not run again")
    pr.add_argument("--scheduler", default=None,
                    help="a Dask scheduler address (default: a local cluster of worker processes)")
    pr.add_argument("--workers", type=int, default=None,
                    help="worker processes of the local cluster (default: the number of cores)")
    pr.add_argument("--stones", type=int, default=None, help="stones of every run (default: by size)")
    pr.add_argument("--seed", type=int, default=2019, help="seed of every run")
    pr.add_argument("--seeds", default=None,
                    help="an ensemble: comma-separated seeds, every run once per seed, each claim "
                         "judged on the seeds' mean (replaces --seed)")
    pr.add_argument("--burgers", nargs="+", default=["calibrate"], metavar="VALUE",
                    help="the Burgers constants: 'calibrate' (fitted to the binder-film model's quick "
                         "gyratory air-void curve, a task of the study), 'placeholder' (the set of "
                         "notebook 08) or four numbers E_M ETA_M E_K ETA_K [Pa, Pa s, Pa, Pa s] as "
                         "the scene commands take them")
    pr.add_argument("--calibration-evaluations", type=int, default=None,
                    help="DEM runs of the Burgers calibration at most (default: 40)")
    pr.add_argument("--burgers-steps-per-contact", default=None, metavar="N",
                    help="the Burgers runs' step: at least N steps in the limiting pair's contact "
                         "(default: 13, docs/physics.md 10.1), or 'none' for the stable-step rule "
                         "alone (the rule of the studies made before it)")
    pr.add_argument("--converged", action="store_true",
                    help="every gyratory run, the Burgers calibration's included, at the converged "
                         "mass scaling (gyratory --converged: about 12 times the steps; §10.2)")
    pr.add_argument("--twist", default="mean", choices=("mean", "pairs", "off"),
                    help="the binder-film runs' twist of stored tangential vectors (D18), the "
                         "calibration's targets included: mean, with the pair's mean spin (D18); "
                         "pairs, at particle pairs only (no spin-up of a stone in a wall corner, "
                         "§10.2); off, the turn of the normal alone (other keys than the default's)")
    pr.add_argument("--checkpoint-every", type=float, default=10.0, metavar="MIN",
                    help="every run writes OUT/checkpoints/<key>.npz every MIN minutes of wall time "
                         "(0: never) and a study started again continues a stopped run from it "
                         "(default: 10)")
    pe = command("explore", "the explorers (contact laws, Weibull, mix design) as a Voilà app")
    pe.add_argument("--port", type=int, default=None, help="port on 127.0.0.1 (default: a free one)")
    pe.add_argument("--no-browser", action="store_true", help="do not open a browser")
    pm = command("compare", "results folders of one scene in pairs, with the chaos floor beside each "
                            "difference")
    pm.add_argument("--run", type=Path, nargs="+", required=True, metavar="DIR",
                    help="the results folders judged (one per seed)")
    pm.add_argument("--reference", type=Path, nargs="+", required=True, metavar="DIR",
                    help="the folders they are judged against, one per --run folder, of its seed")
    pm.add_argument("--perturbed", type=Path, nargs="+", default=None, metavar="DIR",
                    help="each --run folder's options and seed made with --perturb: the chaos floor")
    pm.add_argument("--out", type=Path, default=None,
                    help="also write comparison.csv, .md and .png into this folder")
    pa = command("animate", "a GIF (and an MP4 with ffmpeg) of a gyratory or cft results folder")
    pa.add_argument("folder", type=Path, help="a results folder with frames.npz")
    pa.add_argument("--fps", type=float, default=10.0, help="frames per second (default: 10)")
    pa.add_argument("--no-mp4", action="store_true", help="only the GIF, even when ffmpeg is present")
    return p


_NEGATIVE_EXPONENT_FORM = re.compile(r"^-(\d+\.?\d*|\.\d+)[eE][+-]?\d+$")


def _plain_negative_numbers(argv) -> list[str]:
    """argparse knows negative numbers only as -2 or -2.5 and takes -2e7 for an option (its
    multi-line usage error, not ours): such a token is written as the same float without the
    exponent (-20000000.0, which reads back bit for bit), so that it reaches the value checks."""
    import numpy as np

    return [np.format_float_positional(float(a), trim="0") if _NEGATIVE_EXPONENT_FORM.match(a) else a
            for a in argv]


def main(argv=None) -> int:
    """Run a command; a user error (ValueError: a bad option or value) is printed as one line,
    ``python -m dem_asphalt <command>: error: ...``, with exit status 2 and no traceback."""
    parser = build_parser()
    args = parser.parse_args(_plain_negative_numbers(sys.argv[1:] if argv is None else argv))
    try:
        if args.scene == "reproduce":
            return _reproduce(args)
        if args.scene == "explore":
            from .app import serve

            return serve(args.port, open_browser=not args.no_browser)
        if args.scene == "compare":
            from .compare import compare, table, write_comparison

            cmp = compare(args.run, args.reference, args.perturbed)
            print(table(cmp))
            if args.out is not None:
                files = write_comparison(cmp, args.out)
                print(f"\nwrote {', '.join(str(f) for f in files)}")
            return 0
        if args.scene == "animate":
            from .frames import write_animation

            t0 = time.perf_counter()
            files = write_animation(args.folder, fps=args.fps, mp4=False if args.no_mp4 else None)
            print(f"wrote {', '.join(str(f) for f in files)} in {time.perf_counter() - t0:.1f} s")
            return 0
        return _run(args, argv)
    except ValueError as err:
        print(f"{parser.prog} {args.scene}: error: {err}", file=sys.stderr)
        return 2


def _results_folder(args) -> Path:
    """--out (new, or an empty folder: results are never written over unless --overwrite, which
    empties a results folder), or a new results/<command>-<time>[-k] (two runs started in the
    same second get folders of their own)."""
    if args.out is not None:
        if args.out.exists() and (not args.out.is_dir() or any(args.out.iterdir())):
            results = args.out.is_dir() and any((args.out / f).is_file()
                                                for f in ("parameters.json", "checkpoint.npz"))
            if not getattr(args, "overwrite", False):
                raise ValueError(f"--out = {str(args.out)!r} exists and is not empty (valid: a new or an "
                                 "empty folder; give --overwrite to replace a results folder, or --resume "
                                 "to continue a stopped run)")
            if not results:
                raise ValueError(f"--overwrite: --out = {str(args.out)!r} is not a results folder (no "
                                 "parameters.json or checkpoint.npz): refused, nothing deleted")
            import shutil

            shutil.rmtree(args.out)
        args.out.mkdir(parents=True, exist_ok=True)
        return args.out
    stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
    for k in range(1, 1000):
        out = Path("results") / (f"{args.scene}-{stamp}" + (f"-{k}" if k > 1 else ""))
        try:
            out.mkdir(parents=True)
            return out
        except FileExistsError:
            continue
    raise ValueError("results/: no free folder name for this second")


def _resumed(args, argv):
    """--resume DIR: the arguments the stopped run was started with (from its checkpoint), with
    this call's --threads and --checkpoint-every; every other option given is refused."""
    from .scenes.checkpoints import read_meta

    folder = args.resume
    parser = build_parser()
    defaults = vars(parser.parse_args([args.scene]))
    early = getattr(args, "gyrations", None) is not None
    free = ("scene", "resume", "threads", "checkpoint_every") + (("gyrations", "out") if early else ())
    given = [k for k, val in vars(args).items() if k not in free and val != defaults[k]]
    if given:
        raise ValueError(f"--resume continues the run with the options it was started with: give only "
                         f"--threads and --checkpoint-every beside it, or --gyrations N --out NEW to end "
                         f"it earlier (got --{given[0].replace('_', '-')})")
    meta = read_meta(folder / "checkpoint.npz")
    old = parser.parse_args(meta["command_line"])
    if old.scene != args.scene:
        raise ValueError(f"--resume = {str(folder)!r} is a stopped {old.scene} run, not {args.scene}")
    if args.threads is not None:
        old.threads = args.threads
    old.checkpoint_every = args.checkpoint_every
    command = list(meta["command_line"])
    if early:
        # the run ended after N gyrations in a folder of its own: the stopped run's checkpoint
        # stays where it is, to go on to the end later
        if args.out is None:
            raise ValueError("--resume with --gyrations ends the stopped run after that many gyrations "
                             "in a new results folder: give --out NEW (the checkpoint in "
                             f"{str(folder)!r} stays, to go on later)")
        if args.out.resolve() == folder.resolve():
            raise ValueError(f"--out = {str(args.out)!r} is the stopped run's folder: give a new one "
                             "(its checkpoint stays there, to go on later)")
        import shutil

        begun = _gyrations_begun(folder / "checkpoint.npz")
        if args.gyrations < begun:
            raise ValueError(f"--gyrations = {args.gyrations} is below the {begun} gyration(s) the "
                             f"stopped run has begun: valid range [{begun}, inf)")
        new = _results_folder(args)
        shutil.copy2(folder / "checkpoint.npz", new / "checkpoint.npz")
        old.gyrations, folder = args.gyrations, new
        command += ["--gyrations", str(args.gyrations)]
    old.out, old.overwrite, old.resume = folder, False, folder
    return old, command


def _gyrations_begun(path) -> int:
    """The gyrations a gyratory checkpoint has finished, plus the one it is in."""
    import numpy as np

    with np.load(path) as z:
        st = json.loads(str(z["state"]))
    from .scenes.gyratory import gyrations_begun

    return gyrations_begun(st["run"]) if st["phase"] == "test" else 0


def _run(args, argv) -> int:
    from . import cli_contact, cli_scenes

    if getattr(args, "resume", None) is not None:
        args, argv = _resumed(args, argv)
        return _write(args, argv, args.resume, cli_contact, cli_scenes)
    (cli_scenes if args.scene in cli_scenes.SCENES else cli_contact).check(args)
    out = _results_folder(args)
    try:
        return _write(args, argv, out, cli_contact, cli_scenes)
    except BaseException:
        if out.is_dir() and not any(out.iterdir()):      # a failed run leaves no empty folder
            out.rmdir()
        raise


def _write(args, argv, out, cli_contact, cli_scenes) -> int:
    t0 = time.perf_counter()
    if args.scene in cli_scenes.SCENES:
        command = sys.argv[1:] if argv is None else list(argv)
        extra = {"version": __version__, "command_line": command,
                 "arguments": {k: str(v) for k, v in vars(args).items()}}
        rows, params = cli_scenes.run(args, out, extra, command)
        print(f"\n{args.scene} ({args.size})")
        cli_scenes.print_table(rows)
        files = ", ".join(sorted(f.name for f in out.iterdir()))
        print(f"\nwrote {out}/ ({files}) in {time.perf_counter() - t0:.1f} s")
        return 0
    summary, summary_mix, params = cli_contact.run(args, out, _progress)
    params.update({"scene": args.scene, "version": __version__,
                   "command_line": sys.argv[1:] if argv is None else list(argv),
                   "arguments": {k: str(v) for k, v in vars(args).items()}})
    (out / "parameters.json").write_text(json.dumps(params, indent=2))
    cli_contact.print_table(summary, summary_mix)
    print(f"\nwrote {out}/ (parameters.json, contact_history.csv, summary.csv, crush.csv, *.png) "
          f"in {time.perf_counter() - t0:.1f} s")
    return 0


def _reproduce(args) -> int:
    from .cli_scenes import TWIST
    from .study import BURGERS, run_study

    only = None if args.only is None else [f.strip() for f in args.only.split(",") if f.strip()]
    if len(args.burgers) == 1 and args.burgers[0] in ("calibrate", "placeholder"):
        burgers = args.burgers[0]
    else:
        try:
            values = [float(x) for x in args.burgers]
        except ValueError:
            values = []
        if len(values) != 4:
            raise ValueError(f"--burgers = {' '.join(args.burgers)!r} is not valid: 'calibrate', "
                             "'placeholder' or four numbers E_M ETA_M E_K ETA_K")
        burgers = dict(zip(BURGERS, values, strict=True))
    calibration = (None if args.calibration_evaluations is None
                   else {"max_evaluations": args.calibration_evaluations})
    seeds = None
    if args.seeds is not None:
        try:
            seeds = [int(x) for x in args.seeds.split(",") if x.strip()]
        except ValueError:
            raise ValueError(f"--seeds = {args.seeds!r} is not valid: comma-separated integers >= 0, "
                             "e.g. 2019,1,2,3") from None
    spc = {}
    if args.burgers_steps_per_contact is not None:
        text = args.burgers_steps_per_contact
        try:
            spc["steps_per_contact"] = None if text.strip().lower() == "none" else float(text)
        except ValueError:
            raise ValueError(f"--burgers-steps-per-contact = {text!r} is not valid: a number > 0 "
                             "or 'none'") from None
    every = args.checkpoint_every
    if not every >= 0:
        raise ValueError(f"--checkpoint-every = {every!r} is outside the valid range [0, inf) minutes")
    t0 = time.perf_counter()
    res = run_study(args.size, only, args.out, scheduler=args.scheduler, workers=args.workers,
                    stones=args.stones, seed=args.seed, seeds=seeds, burgers=burgers,
                    calibration=calibration, checkpoint_every=60.0 * every if every > 0 else None,
                    converged=args.converged,
                    twist=TWIST[args.twist], **spc)
    print((res.out / "report.md").read_text())
    print(f"{len(res.results) - res.skipped} runs done, {res.skipped} found done, {len(res.failed)} failed; "
          f"wrote {res.out}/ in {time.perf_counter() - t0:.1f} s")
    return 1 if res.failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
