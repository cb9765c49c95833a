"""Scene checkpoints: a long run that was stopped continues where it stopped, bit for bit.

A scene given a ``SceneCheckpoint`` writes one file (``checkpoint.npz`` in the CLI's results
folder) every ``every`` seconds of wall time, always between two of its record chunks (or two
settling checks), so that nothing is half done:

* ``sim``: the simulation's own checkpoint (engine/checkpoint.py: particles, contact table with
  every history row, walls, fracture state), as the bytes of its .npz;
* ``state``: a JSON record of where the scene stands (its phase, the steps done in it) and of
  everything it has recorded so far (time series, per-gyration values, the sample's parameter
  record); floats are written by ``repr`` and read back exactly;
* ``frames``: the frames recorded so far (frames.FrameRecorder), as the bytes of their .npz;
* ``meta``: what the caller wants kept with it (the CLI: the command line that started the run).

The file is written beside the old one and renamed over it, so a run killed while it writes
leaves the previous checkpoint whole. A scene run with ``resume=True`` rebuilds its stones, law
and walls from its own options (the same seed draws the same stones), loads the simulation and
the record from the file and goes on; the final state equals that of a run that was never
stopped, bit for bit (tests/test_checkpoints.py). The finished run deletes the file.
"""

from __future__ import annotations

import io
import json
import os
import time
from pathlib import Path

import numpy as np

__all__ = ["SceneCheckpoint", "made_on", "read_meta", "settled_sample", "start_run"]


def _bytes(write) -> np.ndarray:
    buf = io.BytesIO()
    write(buf)
    return np.frombuffer(buf.getvalue(), dtype=np.uint8)


class SceneCheckpoint:
    """Where a scene writes its checkpoints and how often: ``SceneCheckpoint(path, every=600)``
    (every ``every`` s of wall time; ``every=0`` writes at every chance — for tests — and
    ``every=inf`` never: a resumed run that writes no more checkpoints). ``meta``:
    a JSON-able record kept in the file (``read_meta``)."""

    def __init__(self, path, every: float = 600.0, meta: dict | None = None):
        self.path = Path(path)
        if isinstance(every, bool) or not every >= 0:
            raise ValueError(f"every = {every!r} s is outside the valid range [0, inf]")
        self.every = float(every)
        self.meta = dict(meta or {})
        self.written = 0
        self._last = time.perf_counter()

    def due(self) -> bool:
        """True when ``every`` seconds have passed since the last write (or the start)."""
        return time.perf_counter() - self._last >= self.every

    def write(self, sim, state: dict, frames=None) -> None:
        """Write the checkpoint now (atomically: a temporary file renamed over the old one)."""
        z = {"sim": _bytes(sim.save_checkpoint), "state": np.array(json.dumps(state)),
             "meta": np.array(json.dumps(self.meta))}
        if frames is not None and frames.frames:
            z["frames"] = _bytes(frames.save)
        tmp = self.path.with_name(self.path.name + ".tmp")
        with open(tmp, "wb") as f:
            np.savez(f, **z)
        os.replace(tmp, self.path)
        self.written += 1
        self._last = time.perf_counter()

    def maybe(self, sim, state_fn, frames=None) -> None:
        """Write if due; ``state_fn()`` gives the state (called only then)."""
        if self.due():
            self.write(sim, state_fn(), frames)

    def read(self) -> dict:
        """The checkpoint: {"state": dict, "meta": dict, "sim": a file object of the simulation's
        checkpoint, "frames": a file object of the frames' npz or None}."""
        if not self.path.is_file():
            raise ValueError(f"resume: {str(self.path)!r} does not exist (valid: the checkpoint of a "
                             "run that was stopped before it finished)")
        with np.load(self.path) as z:
            return {"state": json.loads(str(z["state"])), "meta": json.loads(str(z["meta"])),
                    "sim": io.BytesIO(z["sim"].tobytes()),
                    "frames": io.BytesIO(z["frames"].tobytes()) if "frames" in z.files else None}

    def remove(self) -> None:
        """Delete the checkpoint (the run has finished), and the half-written file of a process
        that was killed while it wrote one."""
        for path in (self.path, self.path.with_name(self.path.name + ".tmp")):
            if path.is_file():
                path.unlink()


def read_meta(path) -> dict:
    """The ``meta`` record of a checkpoint file (cheap: the simulation is not read)."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{str(path)!r} holds no checkpoint (valid: a results folder of a run that "
                         "was stopped before it finished)")
    with np.load(path) as z:
        return json.loads(str(z["meta"]))


def load_simulation(saved: dict, like):
    """The simulation of a checkpoint, built like ``like`` (a fresh simulation of the same scene:
    its law, walls, threads and fracture)."""
    from ..engine import Simulation

    threads = like.num_threads if like.threads.fixed else None
    saved["sim"].seek(0)
    return Simulation.load_checkpoint(saved["sim"], like.law, like.walls, threads, like.fracture)


def start_run(checkpoint, resume: bool, sample=None):
    """What a scene's ``run(checkpoint=, resume=)`` starts from: (the SceneCheckpoint or None —
    a path becomes one that writes every 10 minutes —, the checkpoint's content when resuming
    else None, its state record or None, the run's start on the ``perf_counter`` clock — earlier
    by the wall time already spent before the stop —, how often it has now been resumed)."""
    ck = checkpoint if checkpoint is None or isinstance(checkpoint, SceneCheckpoint) \
        else SceneCheckpoint(checkpoint)
    if resume and (ck is None or sample is not None):
        raise ValueError("resume = True needs checkpoint= (the stopped run's) and no sample")
    saved = ck.read() if resume else None
    st = None if saved is None else saved["state"]
    t_start = time.perf_counter() - (0.0 if st is None else st["elapsed_s"])
    return ck, saved, st, t_start, 0 if st is None else st["resumed"] + 1


def made_on(parameters: dict, st: dict | None, after_s: float) -> list:
    """Append this piece of a run to ``parameters["made_on"]``: where it ran (``platform_record``)
    and where it began ("start", or the phase or stage of the checkpoint it resumed from, after
    ``after_s`` s of the run's wall time). A run resumed on another kind of CPU than a piece before
    it goes on (with a warning): it is then another sample of the same ensemble, not the
    uninterrupted run bit for bit. So does a run resumed by another build of the code than a piece
    before it (``build``: study.build_fingerprint; the code may have changed). A checkpoint
    written before these records existed counts its pieces as not recorded (None)."""
    import warnings

    from ..study import build_fingerprint, platform_label, platform_record

    pieces = parameters.get("made_on")
    if pieces is None:
        pieces = [] if st is None else [{"platform": None, "began": None}] * (st["resumed"] + 1)
    if st is None:
        began = "start"
    elif st["phase"] == "test":
        run = st["run"]
        began = f"gyration {run['g'] + 1}" if run["stage"] == "test" and "g" in run else run["stage"]
    else:
        began = st["phase"]
    here = platform_record()
    other = [p["platform"] for p in pieces if p["platform"] is not None and p["platform"] != here]
    if other:
        warnings.warn(f"resume: this run was made so far on {platform_label(other[-1])} and continues on "
                      f"{platform_label(here)}; its result is not the uninterrupted run's bit for bit "
                      "(the same seed on another kind of CPU is another sample of the same ensemble)",
                      RuntimeWarning, stacklevel=3)
    build = build_fingerprint()
    builds = [p["build"] for p in pieces if p.get("build") is not None and p["build"] != build]
    if builds:
        warnings.warn(f"resume: this run was made so far by another build of dem_asphalt ({builds[-1]}) "
                      f"and continues with build {build}; if the code changed, its result is not the "
                      "uninterrupted run's bit for bit", RuntimeWarning, stacklevel=3)
    parameters["made_on"] = pieces + [{"platform": here, "build": build, "began": began,
                                       "after_s": after_s}]
    return parameters["made_on"]


def settled_sample(smp, *, progress: bool, checkpoint=None, saved=None, t_start: float | None = None):
    """A built sample (``sample.build_sample``) settled, or brought to where a checkpoint left it:
    without ``saved`` it is settled, writing to ``checkpoint`` when due (phase "settle"); with
    ``saved`` (``SceneCheckpoint.read``) its simulation and record are the checkpoint's, and the
    settling goes on if the checkpoint was taken during it (else the settled positions and the
    settling's result come back from the record). Returns the sample."""
    from .packing import SettleResult
    from .sample import settle_sample

    st = None if saved is None else saved["state"]
    t_start = time.perf_counter() if t_start is None else t_start
    if st is not None:
        smp.sim = load_simulation(saved, smp.sim)
        smp.parameters = st["parameters"]
    made_on(smp.parameters, st, time.perf_counter() - t_start)
    if st is None or st["phase"] == "settle":
        def on_check(steps, min_steps):
            checkpoint.maybe(smp.sim, lambda: {"phase": "settle", "settle": [steps, min_steps],
                                               "parameters": smp.parameters,
                                               "elapsed_s": time.perf_counter() - t_start,
                                               "resumed": 0 if st is None else st["resumed"] + 1})

        settle_sample(smp, progress=progress, start=None if st is None else st["settle"],
                      on_check=None if checkpoint is None else on_check)
    else:
        smp.settle = SettleResult(**st["settle_result"])
        smp.settled_x = np.array(st["settled_x"], dtype=float).reshape(-1, 3)
    return smp


def run_state(smp, run: dict, t_start: float, resumed: int, frames=None) -> dict:
    """The record of a checkpoint written during a scene's test (after settling)."""
    out = {"phase": "test", "run": run, "parameters": smp.parameters,
           "settled_x": smp.settled_x.ravel().tolist(), "settle_result": vars(smp.settle),
           "elapsed_s": time.perf_counter() - t_start, "resumed": resumed}
    if frames is not None:
        out["frame_count"] = frames.count
    return out


class StageClock:
    """A scene test's wall clock and checkpoint hook: the time spent in the current stage (kept
    across a checkpoint and --resume in ``run["stage_elapsed"]``), ``state()`` for the checkpoint
    and ``after(done)``, the hook of ``advance_in_chunks`` / ``ramp_plate`` (the steps done in the
    stage, then a checkpoint if one is due). ``frames``: the scene's FrameRecorder, once it has one."""

    def __init__(self, ck, smp, run: dict, t_start: float, resumed: int, frames=None):
        self.ck, self.smp, self.run, self.t_start, self.resumed = ck, smp, run, t_start, resumed
        self.frames = frames
        self.start = time.perf_counter() - run["stage_elapsed"]

    def elapsed(self) -> float:
        """Wall time of the current stage [s]."""
        return time.perf_counter() - self.start

    def next_stage(self) -> None:
        self.start = time.perf_counter()

    def state(self) -> dict:
        self.run["stage_elapsed"] = self.elapsed()
        return run_state(self.smp, self.run, self.t_start, self.resumed, self.frames)

    def maybe(self) -> None:
        """Write the checkpoint if one is due."""
        if self.ck is not None:
            self.ck.maybe(self.smp.sim, self.state, self.frames)

    def after(self, done: int) -> None:
        self.run["done"] = done
        self.maybe()
