"""Threads when the machine is shared: the quick creep test from the command line with 1 thread,
2 threads and the default (chosen per call from measured speed, dem_asphalt/engine/threads.py),
on a quiet machine, with one core held busy by another process (a spinning Python loop, as a
browser or a notebook server would hold it), and beside a second run of the same command (two
notebooks, or a test suite's two workers, each running a scene).

    python benchmarks/threads_under_load.py [--scene creep] [--timeout 300] [--repeat 1]

Each run is a fresh process (`python -m dem_asphalt <scene> --size quick [--threads N]`); the
wall time includes preparing and settling the sample. A run that exceeds --timeout is reported
as such. The goal (issue "paper size in minutes"): with one core busy, the default is no slower
than 1.25x one thread; on a quiet machine it is faster than one thread.
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time

import _common

ENV = dict(os.environ, TQDM_DISABLE="1")


def command(scene, threads, out):
    """The scene's quick run from the command line, with --threads unless threads is None."""
    cmd = [sys.executable, "-m", "dem_asphalt", scene, "--size", "quick", "--out", out]
    return cmd if threads is None else cmd + ["--threads", str(threads)]


def run(scene, threads, timeout):
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        try:
            subprocess.run(command(scene, threads, out + "/r"), check=True, capture_output=True,
                           timeout=timeout, env=ENV)
        except subprocess.TimeoutExpired:
            return float("inf")
        return time.perf_counter() - t0


def beside(scene, threads, timeout):
    """The wall time of a run with a second copy of it (the same thread setting) started beside
    it: two notebooks, or a test suite's two workers, each running a scene. The copy is stopped
    when the timed run ends (the two take about as long, so the timed run has it beside it
    throughout)."""
    with tempfile.TemporaryDirectory() as out:
        twin = subprocess.Popen(command(scene, threads, out + "/twin"), stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, env=ENV)
        try:
            return run(scene, threads, timeout)
        finally:
            twin.kill()
            twin.wait()


def spinner():
    """A process that keeps one core busy until killed."""
    return subprocess.Popen([sys.executable, "-c", "while True: pass"])


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scene", default="creep", choices=("creep", "gyratory", "cft"))
    p.add_argument("--timeout", type=float, default=300.0)
    p.add_argument("--repeat", type=int, default=1, help="best of this many runs per case")
    a = p.parse_args(argv)
    cases = [("1 thread", 1), ("2 threads", 2), ("default", None)]
    rows = []
    for load in ("quiet", "one core busy"):
        busy = spinner() if load != "quiet" else None
        try:
            times = {name: min(run(a.scene, k, a.timeout) for _ in range(a.repeat)) for name, k in cases}
        finally:
            if busy is not None:
                busy.kill()
                busy.wait()
        for name, _ in cases:
            rows.append(dict(load=load, threads=name, wall_s=times[name],
                             vs_one_thread=times[name] / times["1 thread"]))
    # a second run of the same scene beside it (two fixed threads each: left out, as they
    # collapse with one core busy already)
    load = "a second run beside it"
    times = {name: min(beside(a.scene, k, a.timeout) for _ in range(a.repeat))
             for name, k in cases if k != 2}
    for name in times:
        rows.append(dict(load=load, threads=name, wall_s=times[name],
                         vs_one_thread=times[name] / times["1 thread"]))
    lines = ["# Threads under load", "",
             f"`python -m dem_asphalt {a.scene} --size quick`, a fresh process per run (prepare, settle, "
             f"run), best of {a.repeat}; 'one core busy': a spinning Python process beside it; 'a second "
             f"run beside it': the same command with the same thread setting started with it; "
             f"timeout {a.timeout:g} s (inf: not finished); environment: {_common.environment()}.", "",
             "| machine | threads | wall time [s] | vs 1 thread |", "|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['load']} | {r['threads']} | {r['wall_s']:.1f} | {r['vs_one_thread']:.2f} |")
    _common.write("threads_under_load", rows, "\n".join(lines))


if __name__ == "__main__":
    main()
