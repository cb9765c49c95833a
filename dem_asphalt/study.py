"""The paper's study as independent scene runs on Dask: ``python -m dem_asphalt reproduce``.

Figures of Olsson, Jelagin & Partl (2019) and the runs each needs (150 °C unless stated):

* fig4: compaction flow test, SMA11 at 4 % and 6 % binder: pressure and uplift against the strip
  displacement;
* fig5: gyratory compaction, SMA11 and AC11 at 4 % and 6 % binder: the change of air voids per
  gyration, and the fractured stones of every configuration at 130 and 150 °C;
* fig6: air voids against gyrations for SMA11 4 %, 6 % and the Burgers law (bare stones, D16), and
  the cumulative distributions of F/R0s^2 at the last gyration (D15);
* fig7: constant-load creep, the binder-film law against Burgers.

A run is a ``Run`` (scene, mix, binder content, temperature, law, size options, seed); its key is
a hash of those, so a run that two figures need is run once, and a study that is started again
skips every run whose result is already in ``DIR/runs/<key>.json`` (resumable) and continues a
run it was stopped in from that run's checkpoint, ``DIR/checkpoints/<key>.npz`` (``execute``;
written every ``checkpoint_every`` s: a paper-size run takes hours). Runs are Dask
tasks: a ``LocalCluster`` of worker processes (one OpenMP thread each) by default, or any
scheduler address (``dask scheduler`` + ``dask worker`` on as many machines as there are). A run
that fails is reported with its parameters in ``DIR/failed.json``; the rest of the study goes on.
``DIR/report.md`` puts each of the paper's claims beside our number and says, from the numbers,
whether it is reproduced at this size.

One sample's verdict can be the sample's rather than the model's (a 300-stone sample's answer moves
with any perturbation, notebook 09). ``seeds=[...]`` (``--seeds``) makes the study an ensemble:
every figure's runs once per seed (each seed's runs are the runs of that seed's own study, with the
same keys), and the report judges each claim on the seeds' mean margin with its Student-t interval
(``ensemble_claims``) beside every seed's verdict.

The Burgers constants (the paper's source is not available, PHYSICS D16) are calibrated by default,
as users of empirical laws calibrate them to a macro response: one task of the study fits the four
constants (``calibration.calibrate_burgers``, Nelder-Mead in log10 from the PLACEHOLDER set of
notebook 08) so that the Burgers law's air-void change per gyration matches the mean of the
binder-film model's SMA11 4 % and 6 % curves at 150 °C over the quick gyratory test (the two
target runs are the quick study's own fig6 runs; each evaluation is a quick Burgers run of the same
seeded sample; in an ensemble, a Burgers run on every seed's sample, fitted as the seeds' mean to
the mean of all the seeds' targets, the runs of one evaluation as Dask sub-tasks). The fit is kept
in ``DIR/calibration/<key>.json`` (resumable like the runs) and the
Burgers runs of fig6 and fig7 use its constants; ``burgers=`` gives the user's own constants, or
"placeholder" the set of notebook 08.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import math
import time
import traceback
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from . import _validate as v

__all__ = ["BURGERS", "CALIBRATION", "CHECKPOINT_EVERY", "FIGURES", "SIZES", "STEPS_PER_CONTACT", "Run",
           "build_fingerprint", "calibrate", "calibration_runs", "claims", "ensemble_claims", "execute",
           "load_results", "load_study", "plan", "platform_label", "platform_record", "run_study",
           "seeds_of", "write_report"]

FIGURES = ("fig4", "fig5", "fig6", "fig7")

#: scene options per study size; quick: the scenes' quick sizes (minutes on 2 cores), medium:
#: larger samples that resolve more of the paper's trends, paper: the paper's sizes (hours each)
SIZES = {
    "quick": {"cft": {"size": "quick"}, "gyratory": {"size": "quick"}, "creep": {"size": "quick"}},
    "medium": {"cft": {"size": "quick", "length": 0.1, "width": 0.06, "strip_length": 0.03,
                       "n_stones": 1200, "travel": 0.012},
               "gyratory": {"size": "quick", "diameter": 0.07, "n_stones": 1000, "gyrations": 20},
               "creep": {"size": "quick", "diameter": 0.07, "n_stones": 1000, "hold_time": 20.0}},
    "paper": {"cft": {"size": "paper"}, "gyratory": {"size": "paper"}, "creep": {"size": "paper"}},
}

#: the comparison law's PLACEHOLDER values (notebook 08): E_m, eta_m, E_k, eta_k
BURGERS = {"maxwell_modulus": 5e7, "maxwell_viscosity": 5e8, "kelvin_modulus": 2e7,
           "kelvin_viscosity": 2e7}

#: the Burgers runs' step rule: at least this many steps in a contact of the limiting pair
#: (``BurgersContact.steps_per_contact``; studies made before it: None, the stable-step rule alone)
STEPS_PER_CONTACT = 13.0

#: how often a study's run writes its checkpoint [s of wall time] (``run_study(checkpoint_every=)``)
CHECKPOINT_EVERY = 600.0

#: the Burgers calibration's budget: DEM runs at most, and the simplex size (log10) at which it stops
CALIBRATION = {"max_evaluations": 40, "tolerance": 0.02}


@dataclass(frozen=True)
class Run:
    """One scene run of the study."""

    scene: str                   # "cft", "gyratory" or "creep"
    gradation: str               # "SMA11", "AC11"
    binder_content: float        # mass fraction of the mix
    temperature_c: float
    law: str                     # "binder_film" or "burgers"
    options: tuple = ()          # sorted (name, value) pairs of the scene's options
    seed: int = 2019
    cutoff_mm: float = 4.0
    constants: tuple = ()        # sorted (name, value) pairs of the law's constants (Burgers)
    steps_per_contact: float = 0.0   # Burgers: the step rule (BurgersContact); 0: the rule before it
    twist: object = True         # binder film: the twist rule of D18 (True, "pairs", False; §10.2)

    @property
    def key(self) -> str:
        d = asdict(self)
        if not d["constants"]:
            del d["constants"]           # a run without law constants keeps the key it had before
        if not d["steps_per_contact"]:
            del d["steps_per_contact"]   # so does a run made before the Burgers step rule
        if d["twist"] is True:
            del d["twist"]               # and a run with the twist of D18 (the default)
        text = json.dumps(d, sort_keys=True)
        return hashlib.sha1(text.encode()).hexdigest()[:16]

    @property
    def label(self) -> str:
        law = "Burgers" if self.law == "burgers" else f"{self.gradation} {100 * self.binder_content:g} %"
        return f"{self.scene} {law} {self.temperature_c:g} °C"


def _burgers_constants(burgers) -> dict:
    if not isinstance(burgers, dict) or set(burgers) != set(BURGERS):
        raise ValueError(f"burgers = {burgers!r} is not valid: a dict of the four constants {tuple(BURGERS)}")
    return {k: v.positive(f"burgers[{k!r}]", burgers[k]) for k in BURGERS}


def _seeds(seed, seeds) -> list[int]:
    """The study's seeds: ``seeds`` (distinct integers >= 0) if given, else [seed]."""
    values = [seed] if seeds is None else list(seeds)
    if not values or len(set(values)) != len(values) or any(
            isinstance(x, bool) or not isinstance(x, (int, np.integer)) or x < 0 for x in values):
        name = "seed" if seeds is None else "seeds"
        raise ValueError(f"{name} = {seed if seeds is None else seeds!r} is outside the valid range: "
                         "distinct integers >= 0, at least one")
    return [int(x) for x in values]


def _twist(twist):
    """The binder-film law's twist rule (``BinderFilmContact(twist=)``, D18 and docs/physics.md
    §10.2): True (D18 everywhere), "pairs" (at particle pairs only) or False (none)."""
    if twist is True or twist is False or twist == "pairs":
        return twist
    raise ValueError(f"twist = {twist!r} is not valid: True (D18), 'pairs' or False")


def plan(size: str = "quick", only=None, *, stones: int | None = None, seed: int = 2019,
         burgers: dict | None = None, seeds=None,
         steps_per_contact: float | None = STEPS_PER_CONTACT, converged: bool = False,
         twist=True) -> dict:
    """{figure: [Run, ...]} of the chosen figures. stones overrides every scene's stone count;
    burgers: the Burgers runs' four constants (default the PLACEHOLDER set BURGERS); seeds: an
    ensemble, every figure's runs once per seed (in this order; default [seed]);
    steps_per_contact: the Burgers runs' step rule (``BurgersContact.steps_per_contact``; None:
    the stable-step rule alone, as the studies made before the rule); converged: every gyratory
    run (binder film and Burgers) at the converged mass scaling (``GyratoryCompaction(converged=
    True)``, docs/physics.md §10.2: about 12 times the steps; part of those runs' keys, absent from
    the keys of the default's runs); twist: the binder-film runs' twist rule (``_twist``; part of
    their keys unless True, the default D18; the Burgers runs have none and keep theirs)."""
    v.flag("converged", converged)
    twist = _twist(twist)
    seeds = _seeds(seed, seeds)
    if len(seeds) > 1:
        per = [plan(size, only, stones=stones, seed=s, burgers=burgers, steps_per_contact=steps_per_contact,
                    converged=converged, twist=twist) for s in seeds]
        return {f: [r for p in per for r in p[f]] for f in per[0]}
    seed = seeds[0]
    size = v.choice("size", size, tuple(SIZES))
    spc = 0.0 if steps_per_contact is None else v.positive("steps_per_contact", steps_per_contact)
    constants = tuple(sorted(_burgers_constants(BURGERS if burgers is None else burgers).items()))
    only = list(FIGURES) if not only else list(only)
    for f in only:
        v.choice("only", f, FIGURES)
    cutoff = 2.0 if size == "paper" else 4.0

    def run(scene, grad="SMA11", binder=0.06, temp=150.0, law="binder_film"):
        opts = dict(SIZES[size][scene])
        if stones is not None:
            opts["n_stones"] = int(stones)
        if converged and scene == "gyratory":
            opts["converged"] = True
        burgers = law == "burgers"
        return Run(scene, grad, binder, temp, law, tuple(sorted(opts.items())), seed, cutoff,
                   constants if burgers else (), spc if burgers else 0.0, True if burgers else twist)

    out = {}
    if "fig4" in only:
        out["fig4"] = [run("cft", binder=b) for b in (0.04, 0.06)]
    if "fig5" in only:
        out["fig5"] = [run("gyratory", g, b, t) for t in (150.0, 130.0) for g in ("SMA11", "AC11")
                       for b in (0.04, 0.06)]
    if "fig6" in only:
        out["fig6"] = [run("gyratory", binder=b) for b in (0.04, 0.06)] + [
            run("gyratory", law="burgers")]
    if "fig7" in only:
        out["fig7"] = [run("creep"), run("creep", law="burgers")]
    return out


@functools.lru_cache(maxsize=1)
def build_fingerprint() -> str:
    """A short hash of the code that runs: the package's Python files and its compiled kernels,
    names and contents. A run continued from a checkpoint is the uninterrupted run bit for bit
    only if its pieces ran the same code (a rebuild elsewhere gives other kernels' bytes, so it
    counts as another build even if the sources are the same)."""
    import importlib.util
    import pkgutil

    from . import _core

    root = Path(__file__).resolve().parent
    files = sorted(root.rglob("*.py"))
    for m in sorted(pkgutil.iter_modules(_core.__path__), key=lambda m: m.name):
        origin = importlib.util.find_spec(f"{_core.__name__}.{m.name}").origin
        if origin and not origin.endswith(".py"):
            files.append(Path(origin))
    h = hashlib.sha1()
    for f in files:
        h.update((f.relative_to(root).as_posix() if f.is_relative_to(root) else f.name).encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:12]


def platform_record() -> dict:
    """The kind of machine a run was made on: its CPU model and the SIMD extensions numpy
    dispatches to. A run is the same bit for bit on one kind and at any thread count; on another
    kind numpy's vectorised functions and the BLAS kernels can differ in the last bit, and a
    chaotic run's answer moves as with any perturbation (the same seed is then another sample of
    the same ensemble, not the same sample)."""
    import platform

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next((ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")), cpu)
    except OSError:
        pass
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as feats
    except ImportError:                                      # numpy's private table moved
        feats = {}
    simd = [k for k in ("AVX2", "FMA3", "AVX512F", "AVX512_SKX") if feats.get(k)]
    return {"cpu": cpu, "machine": platform.machine(), "numpy_simd": simd, "numpy": np.__version__}


def platform_label(record: dict | None) -> str:
    """'AMD EPYC, numpy SIMD AVX2 FMA3' for a run's platform record; 'not recorded' for None."""
    if not record:
        return "not recorded"
    return f"{record['cpu']}, numpy SIMD {' '.join(record['numpy_simd']) or 'baseline'}"


def execute(run: Run, num_threads: int | None = 1, checkpoints=None,
            checkpoint_every: float = CHECKPOINT_EVERY, log=None) -> dict:
    """Run one scene and return its summary (plain JSON: lists, numbers, the parameters).

    checkpoints: a folder (None: none). The run then writes ``<folder>/<key>.npz`` every
    ``checkpoint_every`` s of wall time (scenes.checkpoints; a run shorter than that writes none)
    and, if that file is there when it starts, continues from it: the result is the uninterrupted
    run's bit for bit (on the same kind of CPU). ``wall_time_s`` then counts every piece, and the
    parameters say where each piece was made (``made_on``). The finished run deletes its file
    (a run that fails keeps it; delete it to start that run afresh).
    log: a file the run appends its progress lines to (``progress.LineProgress``: settling, then
    every tenth of the test; ``tail -f`` it); None: no progress shown."""
    from ._core import get_num_threads
    from .contacts import BurgersContact
    from .mix import Gradation, MixDesign
    from .scenes import CompactionFlowTest, CreepTest, GyratoryCompaction, binder_film_law
    from .scenes.checkpoints import SceneCheckpoint

    t0 = time.perf_counter()
    mix = MixDesign(Gradation.preset(run.gradation), run.binder_content, cutoff=run.cutoff_mm * 1e-3)
    kw = dict(run.options)
    kw.update(seed=run.seed, num_threads=num_threads)
    if run.law == "burgers":
        if not run.constants:
            raise ValueError("Run.constants = () is not valid for law 'burgers': give its four constants")
        kw["law"] = BurgersContact(**dict(run.constants), steps_per_contact=run.steps_per_contact or None)
    elif run.twist is not True:
        kw["law"] = functools.partial(binder_film_law, twist=run.twist)
    scene = {"cft": CompactionFlowTest, "gyratory": GyratoryCompaction, "creep": CreepTest}[run.scene]
    ck = {}
    if checkpoints is not None:
        path = Path(checkpoints) / f"{run.key}.npz"
        path.parent.mkdir(parents=True, exist_ok=True)
        ck = {"checkpoint": SceneCheckpoint(path, every=checkpoint_every,
                                            meta={"run": asdict(run), "key": run.key}),
              "resume": path.is_file()}
    if log is None:
        res = scene(mix, run.temperature_c, **kw).run(progress=False, **ck)
    else:
        Path(log).parent.mkdir(parents=True, exist_ok=True)
        with open(log, "a") as f, contextlib.redirect_stderr(f):
            print(f"{run.label}, seed {run.seed}, key {run.key}: "
                  f"{'continued from its checkpoint' if ck.get('resume') else 'started'} "
                  f"{time.strftime('%Y-%m-%d %H:%M:%S')}", file=f, flush=True)
            res = scene(mix, run.temperature_c, **kw).run(progress=True, **ck)
    before = res.parameters["made_on"][-1]["after_s"] if ck.get("resume") else 0.0
    out = {"run": asdict(run), "key": run.key, "wall_time_s": time.perf_counter() - t0 + before,
           "platform": platform_record(),
           # threads: a fixed count, or the adaptive choice's maximum (engine/threads.py)
           "threads": {"fixed": num_threads is not None,
                       "max": int(num_threads) if num_threads is not None else get_num_threads()},
           "parameters": json.loads(json.dumps(res.parameters, default=_plain))}
    if run.scene == "cft":
        out.update(displacement=res.displacement.tolist(), pressure=res.pressure.tolist(),
                   uplift=res.uplift.tolist())
    elif run.scene == "gyratory":
        last = max(res.force_distributions) if res.force_distributions else None
        out.update(gyration=res.gyration.tolist(), air_voids=res.air_voids.tolist(),
                   fractured=res.fractured.tolist(),
                   forces_last=[] if last is None else res.force_distributions[last].tolist(),
                   stone_forces_last=[] if last is None else res.stone_force_distributions[last].tolist(),
                   wall_forces_last=[] if last is None else res.wall_force_distributions[last].tolist(),
                   stone_wall_forces_last=[] if last is None
                   else res.stone_wall_force_distributions[last].tolist())
    else:
        out.update(time=res.time.tolist(), strain=res.strain.tolist())
    return out


def _last_forces(rec, prefix, walls):
    """A gyratory record's F/R0s^2 at its last gyration: the stone-stone contacts ("" every
    compressive one, "stone_" the stone-bearing ones), with the stone-wall ones if walls."""
    f = np.asarray(rec.get(prefix + "forces_last", []), dtype=float)
    if walls:
        f = np.concatenate([f, np.asarray(rec[prefix + "wall_forces_last"], dtype=float)])
    return f


def _plain(x):
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    return str(x)


def _safe_execute(run: Run, num_threads: int | None, checkpoints=None,
                  checkpoint_every: float = CHECKPOINT_EVERY, logs=None) -> dict:
    try:
        return execute(run, num_threads, checkpoints, checkpoint_every,
                       None if logs is None else Path(logs) / f"{run.key}.log")
    except Exception:                      # reported with its parameters; the study goes on
        return {"run": asdict(run), "key": run.key, "error": traceback.format_exc()}


def calibration_runs(seed: int = 2019, stones: int | None = None, seeds=None,
                     steps_per_contact: float | None = STEPS_PER_CONTACT,
                     converged: bool = False, twist=True) -> tuple[list, object]:
    """The Burgers calibration's runs: the binder-film target runs (quick gyratory, SMA11 4 % and
    6 %, 150 °C: the quick study's fig6 runs) and the Burgers run whose constants the fit moves
    (the same seeded sample, bare stones, the step rule ``steps_per_contact``). seeds (an
    ensemble): the target runs of every seed and a list of Burgers runs, one per seed (the fit
    then matches the seeds' mean curves). converged: these runs too at the converged mass
    scaling (``plan``), so that the constants fit the converged binder-film response; twist: the
    target runs' twist rule (``plan``), so that the constants fit the binder-film law studied."""
    spc = dict(steps_per_contact=steps_per_contact, converged=converged, twist=twist)
    if seeds is None:
        runs = plan("quick", ["fig6"], stones=stones, seed=seed, **spc)["fig6"]
        return [r for r in runs if r.law == "binder_film"], next(r for r in runs if r.law == "burgers")
    runs = plan("quick", ["fig6"], stones=stones, seeds=_seeds(seed, seeds), **spc)["fig6"]
    return [r for r in runs if r.law == "binder_film"], [r for r in runs if r.law == "burgers"]


def _templates(template) -> list:
    """The calibration's Burgers runs: one Run, or a list of them (one per seed)."""
    return list(template) if isinstance(template, (list, tuple)) else [template]


def _calibration_key(targets, template, start: dict, budget: dict) -> str:
    runs = [replace(t, constants=()).key for t in _templates(template)]
    text = json.dumps({"targets": [r.key for r in targets], "template": runs[0] if len(runs) == 1 else runs,
                       "start": start, "budget": budget}, sort_keys=True)
    return hashlib.sha1(text.encode()).hexdigest()[:16]


def _map_runs(runs: list, num_threads: int | None) -> list:
    """_safe_execute of every run: as sub-tasks of the cluster when called in a Dask task (the task
    leaves its worker's thread pool while it waits, so the runs fill every worker), else in turn."""
    try:
        from dask.distributed import get_worker, worker_client
        get_worker()
    except (ImportError, ValueError):
        return [_safe_execute(r, num_threads) for r in runs]
    with worker_client() as client:
        futures = [client.submit(_safe_execute, r, num_threads, key=f"evaluation-{r.key}", pure=False)
                   for r in runs]
        return client.gather(futures)


def calibrate(targets: list, template, start: dict, budget: dict, num_threads: int | None = 1,
              key: str = "") -> dict:
    """The calibration task: fit the four Burgers constants (calibrate_burgers, from ``start``) so
    that the Burgers air-void change per gyration matches the mean of the target runs'
    (summaries of ``execute``). template: the Burgers run (a Run), or one per seed of an ensemble
    (a list): each evaluation then runs every one of them with the same constants (as sub-tasks
    on Dask) and their mean curve is what is fitted, y(p) = mean_s y_s(p), to the mean of all the
    targets. An evaluation whose run fails (unstable constants) has no curve: misfit infinite.
    Plain JSON: the constants, the rms misfit [-] and the curves of the target, the start and the
    fit, every evaluation."""
    from .calibration import calibrate_burgers

    t0 = time.perf_counter()
    runs = _templates(template)
    curves = [np.asarray(t["air_voids"]) - t["air_voids"][0] for t in targets]
    target = np.mean(curves, axis=0)
    seen = []

    def response(constants):
        done = _map_runs([replace(r, constants=tuple(sorted(constants.items()))) for r in runs], num_threads)
        ys = [np.asarray(d["air_voids"]) - d["air_voids"][0] if "error" not in d
              else np.full(target.shape, np.nan) for d in done]
        seen.append(np.mean(ys, axis=0))
        return seen[-1]

    cal = calibrate_burgers(target, response, start, **budget)
    return {"kind": "calibration", "key": key, "targets": [t["key"] for t in targets],
            "template": asdict(runs[0]), "seeds": [r.seed for r in runs], "start": start,
            "budget": budget, "constants": cal.parameters, "rms": cal.rms, "start_rms": cal.history[0][1],
            "evaluations": cal.evaluations, "runs_per_evaluation": len(runs),
            "gyration": list(targets[0]["gyration"]),
            "target": target.tolist(), "start_curve": seen[0].tolist(), "fitted": cal.fitted.tolist(),
            "history": [{"constants": p, "rms": r} for p, r in cal.history],
            "failed_evaluations": int(sum(not np.all(np.isfinite(c)) for c in seen)),
            "wall_time_s": time.perf_counter() - t0}


def _safe_calibrate(targets, template, start, budget, num_threads, key) -> dict:
    try:
        return calibrate(targets, template, start, budget, num_threads, key)
    except Exception:                      # reported; the Burgers runs are then not run
        return {"kind": "calibration", "key": key, "error": traceback.format_exc()}


@dataclass
class StudyResult:
    out: Path
    results: dict                                  # key -> summary
    failed: list = field(default_factory=list)     # summaries with "error"
    skipped: int = 0                               # runs found done in DIR/runs
    calibration: dict | None = None                # the Burgers fit (None: constants given)


def _connect(scheduler, workers):
    """(client, cluster or None, OpenMP threads per run) for a scheduler address or a LocalCluster."""
    import os

    from dask.distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout="5s")
        except OSError as err:
            raise ValueError(f"scheduler = {scheduler!r} does not answer ({err}); valid: the "
                             "address of a running Dask scheduler") from None
        return client, None, None              # each worker's own setting
    n = int(workers or os.cpu_count() or 1)
    # one thread a run when the workers fill the cores; otherwise the engine's adaptive choice up
    # to the worker's share of the cores (a fixed thread count collapses when another run holds a
    # core: benchmarks/threads_under_load). Dask's nanny sets OMP_NUM_THREADS = 1 in every worker,
    # which the engine takes as its maximum: the share is given in its place.
    share = max(1, (os.cpu_count() or 1) // n)
    # no dashboard, and the scheduler's HTTP server (always started) on a free port, so that two
    # studies can run side by side on one machine
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=":0", scheduler_kwargs={"dashboard": False},
                           env={"OMP_NUM_THREADS": str(share)})
    return Client(cluster), cluster, 1 if share == 1 else None


def run_study(size: str = "quick", only=None, out="reproduction", *, scheduler: str | None = None,
              workers: int | None = None, stones: int | None = None, seed: int = 2019, seeds=None,
              burgers="calibrate", calibration: dict | None = None,
              steps_per_contact: float | None = STEPS_PER_CONTACT, converged: bool = False,
              checkpoint_every: float | None = CHECKPOINT_EVERY, progress: bool = True,
              twist=True) -> StudyResult:
    """Plan the study, run what is not done yet on Dask, write DIR/report.md and its figures.

    scheduler: a Dask scheduler address (default: a LocalCluster on this machine with ``workers``
    processes, default the number of cores, one thread each).
    burgers: "calibrate" (fit the constants first, a task of the study; see the module's text),
    "placeholder" (the set BURGERS of notebook 08) or a dict of the four constants.
    calibration: the fit's budget, default CALIBRATION (max_evaluations, tolerance).
    seeds: an ensemble (several seeds, every figure's runs once per seed; default [seed]). The
    report then judges each claim on the seeds' mean (``ensemble_claims``) beside every seed's
    own verdict. The Burgers constants are then calibrated once on the whole ensemble: each
    evaluation runs the Burgers law on every seed's sample and fits the seeds' mean curve to the
    mean of every seed's binder-film targets (``calibrate``), so that no one sample's rearrangement
    bursts set the constants.
    steps_per_contact: the Burgers runs' step rule (``BurgersContact.steps_per_contact``, default
    STEPS_PER_CONTACT; None: the stable-step rule alone, the rule of the studies made before it).
    It is part of every Burgers run's key and of the calibration's.
    converged: every gyratory run, the calibration's included, at the converged mass scaling
    (``plan``; about 12 times the default's steps).
    twist: the binder-film runs' twist rule, the calibration's targets included (``plan``:
    True, the default D18; "pairs", without the twist at wall contacts that spun a stone up in
    the converged paper-size run; False, none; docs/physics.md §10.2).
    checkpoint_every: every run writes its checkpoint to DIR/checkpoints/<key>.npz this often [s
    of wall time] (``execute``; None: never), so that a study stopped in the middle of an
    hours-long run (a paper-size one) continues that run where its checkpoint left it when it is
    started again, or when Dask reruns the task of a worker that died. The workers write there:
    on a cluster, DIR must be a folder they all see (else a run resumes only on the machine that
    wrote its checkpoint). Each run appends its progress lines to DIR/logs/<key>.log (where it
    stands inside an hours-long run; the bar of the study counts whole runs)."""
    from tqdm.auto import tqdm

    if workers is not None and (isinstance(workers, bool) or int(workers) != workers or workers < 1):
        raise ValueError(f"workers = {workers!r} is outside the valid range: integers >= 1")
    budget = dict(CALIBRATION)
    budget.update(calibration or {})
    if set(budget) != set(CALIBRATION):
        raise ValueError(f"calibration = {calibration!r} is not valid: keys of {tuple(CALIBRATION)}")
    m = budget["max_evaluations"]
    if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or m < 1:
        raise ValueError(f"calibration['max_evaluations'] = {m!r} is outside the valid range: integers >= 1")
    budget = {"max_evaluations": int(m),
              "tolerance": v.positive("calibration['tolerance']", budget["tolerance"])}
    fit = None
    if isinstance(burgers, str):
        mode = v.choice("burgers", burgers, ("calibrate", "placeholder"))
        constants = dict(BURGERS)
    else:
        mode, constants = "given", _burgers_constants(burgers)
    seeds = _seeds(seed, seeds)
    spc = {"steps_per_contact": None if steps_per_contact is None
           else v.positive("steps_per_contact", steps_per_contact), "converged": converged,
           "twist": _twist(twist)}
    figures = plan(size, only, stones=stones, seeds=seeds, burgers=constants, **spc)
    out = Path(out)
    if checkpoint_every is not None and (isinstance(checkpoint_every, bool) or not checkpoint_every >= 0):
        raise ValueError(f"checkpoint_every = {checkpoint_every!r} s is outside the valid range: a "
                         "number >= 0, or None (no checkpoints)")
    ck_dir = None if checkpoint_every is None else str((out / "checkpoints").resolve())
    ck_every = CHECKPOINT_EVERY if checkpoint_every is None else float(checkpoint_every)
    log_dir = str((out / "logs").resolve())
    runs_dir = out / "runs"
    runs_dir.mkdir(parents=True, exist_ok=True)
    calib_dir = out / "calibration"
    targets, template = calibration_runs(seeds[0], stones, seeds=seeds if len(seeds) > 1 else None, **spc)
    use_fit = mode == "calibrate" and any(r.law == "burgers" for rs in figures.values() for r in rs)
    ckey = _calibration_key(targets, template, dict(BURGERS), budget)
    waiting = use_fit                                      # Burgers runs wait for the fit
    if use_fit and (calib_dir / f"{ckey}.json").exists():
        fit = json.loads((calib_dir / f"{ckey}.json").read_text())
        figures = plan(size, only, stones=stones, seeds=seeds, burgers=fit["constants"], **spc)
        waiting = False

    def wanted(figs):
        rs = [r for rs in figs.values() for r in rs if not (waiting and r.law == "burgers")]
        return rs + (targets if use_fit else [])

    todo, results = {}, {}

    def classify(runs):
        for r in runs:
            f = runs_dir / f"{r.key}.json"
            if r.key in results or r.key in todo:
                continue
            if f.exists():
                results[r.key] = json.loads(f.read_text())
            else:
                todo[r.key] = r

    classify(wanted(figures))
    skipped = len(results)
    failed = []
    if todo or waiting:
        import os

        from dask.distributed import as_completed

        # the nanny of a local worker also sets OMP_NUM_THREADS = 1 in this process: put it back
        omp = os.environ.get("OMP_NUM_THREADS")
        client, cluster, threads = _connect(scheduler, workers)
        try:
            def submit(runs):
                return [client.submit(_safe_execute, r, threads, ck_dir, ck_every, log_dir,
                                      key=f"run-{r.key}", pure=False) for r in runs]

            def submit_fit():
                return client.submit(_safe_calibrate, [results[t.key] for t in targets], template,
                                     dict(BURGERS), budget, threads, ckey, key=f"calibration-{ckey}",
                                     pure=False)

            futures = submit(todo.values())
            fit_sent = False
            if waiting and all(t.key in results for t in targets):
                futures.append(submit_fit())
                fit_sent = True
            ac = as_completed(futures)
            bar = tqdm(total=len(futures) + (0 if fit_sent or not waiting else 1), desc="study", unit="task",
                       disable=None if progress else True)
            for fut in ac:
                res = fut.result()
                bar.update(1)
                if res.get("kind") == "calibration":
                    if "error" in res:
                        failed.append(res)
                        continue
                    calib_dir.mkdir(exist_ok=True)
                    text = json.dumps(res)
                    (calib_dir / f"{ckey}.json").write_text(text)
                    fit, waiting = json.loads(text), False          # as a later start reads it
                    figures = plan(size, only, stones=stones, seeds=seeds, burgers=fit["constants"], **spc)
                    before = set(todo)
                    classify(wanted(figures))
                    new = [todo[k] for k in todo if k not in before]
                    for f in submit(new):
                        ac.add(f)
                    bar.total += len(new)
                    bar.refresh()
                    continue
                if "error" in res:
                    failed.append(res)
                else:
                    (runs_dir / f"{res['key']}.json").write_text(json.dumps(res))
                    results[res["key"]] = res
                if waiting and not fit_sent and all(t.key in results for t in targets):
                    ac.add(submit_fit())
                    fit_sent = True
                elif waiting and not fit_sent and any(f["key"] == t.key for f in failed for t in targets):
                    waiting = False                # a target failed: no fit, no Burgers runs
                    failed.append({"kind": "calibration", "key": ckey,
                                   "error": "a target run of the Burgers calibration failed"})
                    bar.total -= 1
            bar.close()
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
            if omp is None:
                os.environ.pop("OMP_NUM_THREADS", None)
            else:
                os.environ["OMP_NUM_THREADS"] = omp
    if ck_dir is not None and Path(ck_dir).is_dir() and not any(Path(ck_dir).iterdir()):
        Path(ck_dir).rmdir()              # every run finished: no checkpoint left
    if failed:
        (out / "failed.json").write_text(json.dumps(failed, indent=2))
    elif (out / "failed.json").exists():       # an earlier start's failures, run again and done
        (out / "failed.json").unlink()
    burgers_runs = [r for rs in figures.values() for r in rs if r.law == "burgers"]
    (out / "study.json").write_text(json.dumps(
        {"size": size, "only": sorted(figures), "stones": stones, "seed": seeds[0], "burgers": mode,
         **({"seeds": seeds} if len(seeds) > 1 else {}),
         "constants": dict(burgers_runs[0].constants) if burgers_runs and not waiting else None,
         **({} if steps_per_contact is None else {"steps_per_contact": spc["steps_per_contact"]}),
         **({"converged": True} if converged else {}),
         **({} if spc["twist"] is True else {"twist": spc["twist"]}),
         "calibration": ckey if fit is not None else None}, indent=1))
    write_report(out, figures, results, size, burgers=fit if fit is not None else mode,
                 failed=tuple(f["key"] for f in failed))
    return StudyResult(out, results, failed, skipped, fit)


def load_study(out) -> tuple[dict, dict, dict | None]:
    """(figures, results, calibration) of a study folder written by run_study (DIR/study.json:
    its size, figures, seed, the Burgers constants and step rule it used), e.g. a committed one."""
    out = Path(out)
    spec = json.loads((out / "study.json").read_text())
    figures = plan(spec["size"], spec["only"], stones=spec["stones"], seed=spec["seed"],
                   seeds=spec.get("seeds"), burgers=spec["constants"],
                   steps_per_contact=spec.get("steps_per_contact"),    # absent: made before the rule
                   converged=spec.get("converged", False), twist=spec.get("twist", True))
    fit = None
    if spec["calibration"]:
        fit = json.loads((out / "calibration" / f"{spec['calibration']}.json").read_text())
    return figures, load_results(out), fit


def load_results(out) -> dict:
    """key -> summary of every finished run in DIR/runs (a study folder, e.g. a committed one)."""
    runs = Path(out) / "runs"
    return {p.stem: json.loads(p.read_text()) for p in sorted(runs.glob("*.json"))}


# --- the report ---------------------------------------------------------------------------------
def _get(results, run):
    return results.get(run.key)


def seeds_of(figures: dict) -> list[int]:
    """The seeds of a plan's runs, in the order they first appear."""
    return list(dict.fromkeys(r.seed for rs in figures.values() for r in rs))


def _of_seed(figures: dict, seed: int) -> dict:
    return {f: [r for r in rs if r.seed == seed] for f, rs in figures.items()}


def claims(figures: dict, results: dict) -> list[dict]:
    """The paper's claims beside our numbers, each with a verdict computed from the numbers:
    reproduced, not reproduced, or not resolved at this size (a run missing: not run).

    Each row also has its ``margin``: a number whose sign is the verdict (> 0 reproduced, < 0 not
    reproduced, 0 on the claim's boundary; None: not resolved), defined in its ``measure``;
    ``ensemble_claims`` averages it over seeds.
    A plan of several seeds gives each seed's rows in turn, each with its ``seed``."""
    seeds = seeds_of(figures)
    if len(seeds) > 1:
        return [dict(row, seed=s) for s in seeds for row in claims(_of_seed(figures, s), results)]
    rows = []

    def add(claim, paper, ours, verdict, margin=None, measure=""):
        rows.append({"claim": claim, "paper": paper, "ours": ours, "verdict": verdict,
                     "margin": None if margin is None else float(margin), "measure": measure})

    if "fig4" in figures:
        c4, c6 = (_get(results, r) for r in figures["fig4"])
        if c4 and c6:
            p4, p6 = np.mean(c4["pressure"]), np.mean(c6["pressure"])
            add("CFT: more binder, more compliant (mean strip pressure, 6 % below 4 %)",
                "yes", f"{p4 / 1e3:.3g} / {p6 / 1e3:.3g} kPa (4 % / 6 %)",
                "reproduced" if p6 < p4 else "not reproduced",
                (p4 - p6) / (0.5 * (p4 + p6)), "(p4 - p6) / mean(p4, p6)")
            u4, u6 = max(c4["uplift"]), max(c6["uplift"])
            ours = f"{1e3 * u4:.2f} / {1e3 * u6:.2f} mm"
            if u4 <= 0 and u6 <= 0:
                verdict, margin = "not resolved at this size (no uplift yet)", None
            else:
                verdict = "reproduced" if u4 > u6 > 0 else "not reproduced"
                margin = 1e3 * min(u4 - u6, u6)
            add("CFT: maximum uplift, 4 % above 6 %", "9 / 6 mm (experiment 7.5 / 6)", ours, verdict,
                margin, "min(u4 - u6, u6) [mm]")
    if "fig5" in figures:
        runs = figures["fig5"]
        fr = {(r.gradation, r.binder_content, r.temperature_c): _get(results, r) for r in runs}
        if all(fr.values()):
            n_stones = next(iter(fr.values()))["parameters"]["n_stones"]
            cold = sum(x["fractured"][-1] for k, x in fr.items() if k[2] == 130.0)
            warm = sum(x["fractured"][-1] for k, x in fr.items() if k[2] == 150.0)
            most = max(x["fractured"][-1] for x in fr.values())
            limit = max(4, math.ceil(4 * n_stones / 5000))
            add(f"fractured stones per run (of {n_stones})", "0-4 of 5000",
                f"at most {most}; {cold} at 130 °C, {warm} at 150 °C (all 4 mixes)",
                "reproduced" if most <= limit else "not reproduced",
                limit + 0.5 - most, f"{limit} + 1/2 - most fractured in a run")
            add("more fractures at the lower temperature", "yes", f"{cold} vs {warm}",
                "reproduced" if cold > warm else
                ("not resolved at this size (no fracture)" if cold == warm == 0 else "not reproduced"),
                None if cold == warm == 0 else cold - warm, "fractured at 130 °C - at 150 °C")
    if "fig6" in figures:
        g4, g6, gb = (_get(results, r) for r in figures["fig6"])
        if g6 and gb:
            # D15 counts the stone-wall contacts too; runs made before they were recorded have
            # none, and their rows say which contacts they count by their names
            walls = all("wall_forces_last" in g for g in (g6, gb))
            where = ", stone-stone and stone-wall" if walls else ""
            fn, fb = (_last_forces(g, "", walls) for g in (g6, gb))
            if fn.size and fb.size:
                add("F_max/R0s^2 at the last gyration, binder-film model vs Burgers" + where, "35 vs 6 MPa",
                    f"{fn.max() / 1e6:.3g} vs {fb.max() / 1e6:.3g} MPa",
                    "reproduced" if fn.max() > fb.max() else "not reproduced",
                    math.log(fn.max() / fb.max()), "ln(F_max film / F_max Burgers)")
                ratio = float(np.median(fb) / np.median(fn))
                add("median F/R0s^2, Burgers over binder-film model" + where, "about 0.5", f"{ratio:.2g}",
                    "reproduced" if 0.25 <= ratio <= 1.0 else "not reproduced", *_band(ratio))
            sn, sb = (_last_forces(g, "stone_", walls) for g in (g6, gb))
            if sn.size and sb.size:
                ratio = float(np.median(sb) / np.median(sn))
                add("median F/R0s^2, Burgers over binder-film model, stone-bearing contacts only (D15)"
                    + where, "about 0.5", f"{ratio:.2g}",
                    "reproduced" if 0.25 <= ratio <= 1.0 else "not reproduced", *_band(ratio))
            dn = g6["air_voids"][-1] - g6["air_voids"][0]
            db = gb["air_voids"][-1] - gb["air_voids"][0]
            n_g = len(g6["air_voids"]) - 1
            add(f"air-void change alike for binder-film model and Burgers (first 50 gyrations; here {n_g})",
                "alike", f"{100 * dn:.2f} vs {100 * db:.2f} %-points",
                "reproduced" if abs(db - dn) <= 0.5 * max(abs(dn), abs(db)) else "not reproduced",
                100 * (0.5 * max(abs(dn), abs(db)) - abs(db - dn)),
                "max(|dn|, |db|) / 2 - |db - dn| [%-points]")
    if "fig7" in figures:
        cn, cb = (_get(results, r) for r in figures["fig7"])
        if cn and cb:
            def late(c):
                t, e = np.asarray(c["time"]), np.asarray(c["strain"])
                e2 = float(np.interp(2.0, t, e))
                return (e[-1] - e2) / e2, t[-1]
            gn, tn = late(cn)
            gb_, _ = late(cb)
            add(f"creep: binder-film model levels off after ~2 s, Burgers keeps growing (growth after 2 s "
                f"relative to the strain at 2 s, to {tn:.3g} s)", "plateau vs linear growth",
                f"{100 * gn:.1f} % vs {100 * gb_:.1f} %",
                "reproduced" if gn < 0.05 and gb_ > 2 * gn else "not reproduced",
                100 * min(0.05 - gn, gb_ - 2 * gn),
                "min(5 % - growth film, growth Burgers - 2 growth film) [%]")
    return rows


def _band(ratio: float) -> tuple[float, str]:
    """The margin of a ratio that the paper puts at about 0.5, read as the band 0.25..1."""
    return min(math.log(ratio / 0.25), math.log(1.0 / ratio)), "min(ln(ratio / 0.25), ln(1 / ratio))"


def ensemble_claims(figures: dict, results: dict, confidence: float = 0.95) -> list[dict]:
    """Each claim over the seeds of the plan: the seeds' verdicts, and one verdict from the mean of
    their margins (``claims``) with its Student-t interval at ``confidence``:

        half = t_{(1 + confidence) / 2, n - 1} s / sqrt(n)   (s the margins' sample deviation)

    reproduced if mean - half > 0, not reproduced if mean + half < 0, otherwise not resolved by
    these n seeds. Seeds whose run did not resolve the claim (margin None) are left out of n."""
    from scipy import stats

    confidence = v.in_range("confidence", confidence, 0.0, 1.0, lo_open=True, hi_open=True)
    per_seed = claims(figures, results)
    seeds = seeds_of(figures)
    if len(seeds) == 1:
        per_seed = [dict(row, seed=seeds[0]) for row in per_seed]
    out = {}
    for row in per_seed:
        out.setdefault(row["claim"], []).append(row)
    rows = []
    for claim, rs in out.items():
        m = np.array([r["margin"] for r in rs if r["margin"] is not None], dtype=float)
        n = m.size
        row = {"claim": claim, "paper": rs[0]["paper"], "measure": rs[0]["measure"],
               "seeds": [r["seed"] for r in rs], "verdicts": [r["verdict"] for r in rs],
               "ours": [r["ours"] for r in rs], "margins": [r["margin"] for r in rs],
               "reproduced": sum(r["verdict"] == "reproduced" for r in rs), "n": n,
               "mean": float(m.mean()) if n else None, "half": None}
        if n >= 2:
            half = float(stats.t.ppf(0.5 * (1.0 + confidence), n - 1) * m.std(ddof=1) / math.sqrt(n))
            row["half"] = half
            if row["mean"] - half > 0:
                row["verdict"] = "reproduced"
            elif row["mean"] + half < 0:
                row["verdict"] = "not reproduced"
            else:
                row["verdict"] = f"not resolved by {n} seeds (the interval spans 0)"
        elif n == 1:
            row["verdict"] = "not resolved by 1 seed (an interval needs two)"
        else:
            row["verdict"] = "not resolved at this size (no seed resolved it)"
        rows.append(row)
    return rows


def _run_of(summary: dict) -> Run:
    """The Run of a run's summary (its "run" entry, JSON lists back to tuples)."""
    d = dict(summary["run"])
    d["options"] = tuple(tuple(o) for o in d["options"])
    d["constants"] = tuple(tuple(c) for c in d.get("constants", ()))
    return Run(**d)


def _burgers_step_text(figures) -> list[str]:
    """The Burgers runs' step rule, for the report."""
    rules = sorted({r.steps_per_contact for rs in figures.values() for r in rs if r.law == "burgers"})
    if not rules:
        return []
    if rules == [0.0]:
        return ["Burgers step: the stable-step rule alone (0.2 of 2 sqrt(m*/K_m), about 8 steps in a "
                "contact; these runs were made before the step rule of docs/physics.md 10.1)."]
    return [f"Burgers step: at most the undamped contact time pi sqrt(m*/K_m) of the limiting pair "
            f"over {', '.join(f'{x:g}' for x in rules)} (`BurgersContact.steps_per_contact`, "
            f"docs/physics.md 10.1)."]


def _burgers_text(burgers, figures) -> list[str]:
    names = {"maxwell_modulus": "E_m", "maxwell_viscosity": "eta_m", "kelvin_modulus": "E_k",
             "kelvin_viscosity": "eta_k"}
    units = {"maxwell_modulus": "Pa", "maxwell_viscosity": "Pa s", "kelvin_modulus": "Pa",
             "kelvin_viscosity": "Pa s"}

    def fmt(c):
        return ", ".join(f"{names[k]} = {float(c[k]):.3g} {units[k]}" for k in BURGERS)

    if isinstance(burgers, dict):
        n = len(burgers["gyration"]) - 1
        sd = burgers.get("seeds", [burgers["template"]["seed"]])
        per = len(sd)
        runs = f"{burgers['evaluations']} quick Burgers runs" if per == 1 else (
            f"{burgers['evaluations']} evaluations of {per} quick Burgers runs each, one per seed")
        on = f"seed {sd[0]}" if per == 1 else (
            f"seeds {', '.join(map(str, sd))}: the mean of every seed's curves, Burgers and binder film")
        return [f"Burgers constants: calibrated in this study (`calibrate_burgers`, {runs}, "
                f"Nelder-Mead in log10 from the PLACEHOLDER set of notebook 08) to the "
                f"binder-film model's mean air-void change of SMA11 4 % and 6 % at 150 °C over the quick "
                f"gyratory test ({n} gyrations, {on}): "
                f"{fmt(burgers['constants'])}; "
                f"rms misfit {100 * burgers['rms']:.3g} %-points (the PLACEHOLDER start: "
                f"{100 * burgers['start_rms']:.3g}); calibration wall time {burgers['wall_time_s']:.0f} s "
                f"(figure fig6c_burgers_calibration.png). The binder-film model it is fitted to uses the "
                f"PLACEHOLDER binder sets, so these constants are a consequence of them."]
    runs = [r for rs in figures.values() for r in rs if r.law == "burgers"]
    given = fmt(dict(runs[0].constants)) if runs else ""
    if burgers == "placeholder":
        return [f"Burgers constants: PLACEHOLDER (the set of notebook 08; the paper's source is not "
                f"available): {given}."]
    if burgers == "given":
        return [f"Burgers constants: given by the user: {given}."]
    if not runs:
        return []
    return ["Burgers constants: the calibration did not finish (see failed.json); the Burgers runs "
            "were not run."]


def _ensemble_text(figures: dict, results: dict, seeds: list) -> list[str]:
    """The report's tables for several seeds: each claim over the ensemble, then seed by seed."""
    def num(x):
        return "-" if x is None else f"{x:+.3g}"

    lines = [f"## Each claim over {len(seeds)} seeds ({', '.join(map(str, seeds))})", "",
             "The verdict is that of the seeds' mean margin with its 95 % Student-t interval "
             "(`ensemble_claims`): reproduced when the whole interval is above 0, not reproduced when "
             "it is below, otherwise not resolved by these seeds. A margin's sign is one seed's verdict.",
             "", "| claim | paper | seeds reproducing | margin: mean ± 95 % | margin | verdict |",
             "|---|---|---|---|---|---|"]
    rows = ensemble_claims(figures, results)
    for row in rows:
        spread = "-" if row["mean"] is None else (
            num(row["mean"]) + ("" if row["half"] is None else f" ± {row['half']:.2g}"))
        lines.append(f"| {row['claim']} | {row['paper']} | {row['reproduced']} of {len(row['seeds'])} "
                     f"| {spread} (n = {row['n']}) | {row['measure']} | {row['verdict']} |")
    lines += ["", "### Seed by seed", "", "| claim | seed | ours | margin | verdict |",
              "|---|---|---|---|---|"]
    for row in rows:
        for sd, ours, m, verdict in zip(row["seeds"], row["ours"], row["margins"], row["verdicts"],
                                        strict=True):
            lines.append(f"| {row['claim']} | {sd} | {ours} | {num(m)} | {verdict} |")
    return lines + [""]


def _scaling_cells(res: dict | None, run) -> str:
    """The runs table's "S | relaxation number" cells of one run: its recorded mass scaling and
    relaxation number (none for a law without a binder film; "not recorded" for a binder-film run
    made before runs recorded it); empty for a run that has no result."""
    if res is None:
        return " | "
    par = res["parameters"]
    rx = par.get("relaxation_number")
    if rx is not None:
        rx_text = f"{rx:.2g}"
    elif "relaxation_number" in par or run.law == "burgers":
        rx_text = "none (no film)"
    else:
        rx_text = "not recorded"
    return f"{par['mass_scaling']:.4g} | {rx_text}"


def _scaling_text(rows) -> list:
    """The report's paragraph on mass scaling: every run at the scene's S, or (a study run with
    converged=True) the gyratory runs at the converged mass scaling."""
    converged = any(dict(r.options).get("converged") for _, r in rows)
    if not converged:
        return ["Every run is mass-scaled: S multiplies every stone's inertia (the scene's choice, "
                "docs/physics.md §10.2). The relaxation number is the binder's τ1 over a stone's "
                "period on its glassy film at that S (`relaxation_number`; below 1 the film is a "
                "dashpot to the stones' swing). The gyratory test's air voids move with S down to S = 1 "
                "(benchmarks/README.md, the gyratory levers), so each verdict holds at these S."]
    return ["The gyratory runs, the calibration's included, are at the converged mass scaling "
            "(`reproduce --converged`: settled at the scene's S, tested at graded S = 1 and 0.4 of "
            "the critical step, docs/physics.md §10.2), whose air voids ensembles showed not to move "
            "with S; the CFT and creep runs are at the scene's S, which multiplies every stone's "
            "inertia. The relaxation number is the binder's τ1 over a stone's period on its glassy "
            "film at that S (`relaxation_number`; below 1 the film is a dashpot to the stones' swing)."]


def _twist_text(figures) -> list[str]:
    """The report's sentence on the binder-film runs' twist rule (none for D18, the default)."""
    rules = {r.twist for rs in figures.values() for r in rs if r.law == "binder_film"}
    if rules <= {True}:
        return []
    names = {"pairs": "the twist of D18 at particle pairs only (`--twist pairs`)",
             False: "no twist of the stored tangential vectors (`--twist off`: they follow the turn "
                    "of the normal alone)"}
    return ["The binder-film runs, the calibration's targets included, use "
            + "; ".join(names[t] for t in sorted(rules, key=str))
            + " instead of D18 (docs/physics.md §10.2). Their keys say so; the Burgers runs have no "
              "twist and are the default study's.", ""]


def write_report(out, figures: dict, results: dict, size: str, burgers="placeholder",
                 failed: tuple = ()) -> Path:
    """DIR/report.md (the claims table, every run with its key, mass scaling, relaxation number
    and wall time) and the figures. burgers: the calibration's summary (a dict), or
    "placeholder", "given", "calibrate" (the fit did not finish): how the Burgers constants were
    chosen, for the report's text. failed: the keys of runs that failed (their tracebacks in
    DIR/failed.json)."""
    import matplotlib

    matplotlib.use("Agg")
    from . import viz

    out = Path(out)
    lines = [f"# The paper's study, size `{size}`", "",
             "Made by `python -m dem_asphalt reproduce` (dem_asphalt.study). Each verdict is computed "
             "from the numbers. Binder sets: PLACEHOLDER (the paper's Table 1 is not available).", "",
             *_burgers_text(burgers, figures), *_burgers_step_text(figures), "",
             *_twist_text(figures)]
    seeds = seeds_of(figures)
    if len(seeds) == 1:
        lines += ["| claim | paper | ours | verdict |", "|---|---|---|---|"]
        for row in claims(figures, results):
            lines.append(f"| {row['claim']} | {row['paper']} | {row['ours']} | {row['verdict']} |")
    else:
        lines += _ensemble_text(figures, results, seeds)
    rows = [(fig, r) for fig, runs in figures.items() for r in runs]
    if isinstance(burgers, dict):          # the calibration's target runs (at quick size: fig6's own)
        rows += [("calibration", _run_of(results[k])) for k in burgers["targets"] if k in results]
    keys = {r.key for _, r in rows}
    wall = sum(results[k]["wall_time_s"] for k in keys if k in results)
    kinds = {}
    for k in sorted(keys & set(results)):
        label = platform_label(results[k].get("platform"))
        kinds[label] = kinds.get(label, 0) + 1
    lines += ["", f"Runs: {len(keys)} (a run two figures share counted once); their wall times sum "
              f"to {wall:.0f} s. Made on: "
              + "; ".join(f"{label} ({n} runs)" for label, n in kinds.items())
              + " (`platform_record`: the same seed is the same sample bit for bit only on one "
              "kind of CPU).", "",
              *_scaling_text(rows), "",
              "| figure | run | key | seed | S | relaxation number | wall time [s] |",
              "|---|---|---|---|---|---|---|"]
    for fig, r in rows:
        res = results.get(r.key)
        wall = f"{res['wall_time_s']:.0f}" if res else (
            "failed (failed.json)" if r.key in failed else "not run")
        lines.append(f"| {fig} | {r.label} | {r.key} | {r.seed} | {_scaling_cells(res, r)} | {wall} |")
    if isinstance(burgers, dict):
        sd = burgers.get("seeds", [burgers["template"]["seed"]])
        lines.append(f"| calibration | {burgers['evaluations'] * len(sd)} quick Burgers runs | "
                     f"{burgers['key']} | "
                     f"{', '.join(map(str, sd))} | | | {burgers['wall_time_s']:.0f} |")
    (out / "report.md").write_text("\n".join(lines) + "\n")

    def have(runs):
        return [r for r in runs if r.key in results]

    def grouped(runs, value):               # several seeds: each configuration's seeds together
        out = {}
        for r in have(runs):
            out.setdefault(r.label, []).append(value(results[r.key]))
        return {label: v[0] if len(seeds) == 1 else v for label, v in out.items()}

    if "fig4" in figures and have(figures["fig4"]):
        cft = {}                   # several seeds: each configuration's seeds in one colour
        for r in have(figures["fig4"]):
            res = results[r.key]
            cft.setdefault(r.label, []).append((res["displacement"], res["pressure"], res["uplift"]))
        viz.cft_figure({label: c[0] if len(seeds) == 1 else c for label, c in cft.items()}
                       ).savefig(out / "fig4_cft.png", dpi=120)
    for fig, name in (("fig5", "fig5_air_void_change.png"), ("fig6", "fig6a_air_voids.png")):
        if fig in figures and have(figures[fig]):
            rs = [r for r in have(figures[fig]) if fig == "fig6" or r.temperature_c == 150.0]
            curves = {}            # several seeds: each configuration's seeds together (mean, band)
            for r in rs:
                res = results[r.key]
                curves.setdefault(r.label, []).append((res["gyration"], res["air_voids"]))
            viz.air_voids_figure({label: c[0] if len(c) == 1 else (c[0][0], [va for _, va in c])
                                  for label, c in curves.items()},
                                 change=fig == "fig5").savefig(out / name, dpi=120)
    if "fig6" in figures and have(figures["fig6"]):
        viz.force_distribution_figure(grouped(figures["fig6"], lambda res: list(_last_forces(
            res, "", "wall_forces_last" in res)))).savefig(out / "fig6b_force_distribution.png", dpi=120)
    if isinstance(burgers, dict):
        g = burgers["gyration"]
        over = "" if len(burgers.get("seeds", [0])) == 1 else f", over {len(burgers['seeds'])} seeds"
        viz.air_voids_figure({f"binder-film model (target: mean of SMA11 4 %, 6 %{over})":
                              (g, burgers["target"]),
                              "Burgers, PLACEHOLDER start": (g, burgers["start_curve"]),
                              "Burgers, calibrated": (g, burgers["fitted"])},
                             title="the Burgers calibration (quick gyratory)"
                             ).savefig(out / "fig6c_burgers_calibration.png", dpi=120)
    if "fig7" in figures and have(figures["fig7"]):
        viz.creep_figure(grouped(figures["fig7"], lambda res: (res["time"], res["strain"]))
                         ).savefig(out / "fig7_creep.png", dpi=120)
    return out / "report.md"
