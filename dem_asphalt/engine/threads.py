"""How many threads each kernel call gets: fixed, or chosen from measured throughput.

Results never depend on the thread count (every loop writes per-item results and every sum has a
fixed order) nor on how a run is cut into calls, so the count may change from one call to the next.
That makes a robust default possible. On a quiet machine two threads beat one; when another
process holds a core, a thread that shares it is descheduled for milliseconds at a time and every
one of the step's barriers waits for it, so two threads can run ten times slower than one
(measured: benchmarks/threads_under_load.py). ``ThreadChooser`` therefore times the calls:

* it runs each candidate count (1 and the maximum) for a short trial, then uses the faster;
* it re-tries the other count every ``probe_every`` seconds of run time, in a short trial of about
  ``trial_seconds`` (so a machine that becomes busy, or quiet again, is followed);
* a count's speed is its seconds over its steps in its recent calls, each call's seconds and
  steps weighted by exp(-age / ``memory``) (age: clock time since the call): a ratio of sums, so
  that a call of a few steps that also paid a neighbour rebuild weighs by its steps, not as a
  call. (An average of each call's seconds per step did not: one call of one step and a rebuild
  looked five times slower than the count was, and the ramp and first gyration of a paper-size
  run on a quiet machine ran 15–21 % of their steps on the slower single thread.)

The cost is the trials. A trial runs as many steps as take about ``trial_seconds`` at that
count's own last measured speed, so it lasts about 0.02 s however slow the count has become, and
the trials cost about trial_seconds / probe_every (1 %) of a run. (A trial sized by the faster
count's speed lasts 0.02 s times the slowdown: two processes side by side, each on the default,
measured two threads 115x slower than one, so every trial took 2.3 s, each process spent about
half its time in them and held both cores while it did, and a 60-stone run that takes 27 s alone
took 109 and 141 s.)

An explicit count (``num_threads=2``) is kept: every call runs on it, except a short check on one
thread (about ``trial_seconds``) once the count has run and then every ``watch_every`` seconds. The
results do not change (they never depend on the count); the check only tells the user. When the
explicit count's seconds per step exceed ``warn_ratio`` times one thread's at two checks in a row,
a ``SlowThreadsWarning`` says by how much and that the default would follow the machine. (Two in a
row: the first call of a run pays its start-up, and one check of 0.02 s can fall on a rebuild.)
"""

from __future__ import annotations

import math
import time
import warnings

__all__ = ["ThreadChooser", "SlowThreadsWarning"]


class SlowThreadsWarning(RuntimeWarning):
    """An explicit thread count runs slower per step than one thread, measured in this run."""


class ThreadChooser:
    """Thread count per kernel call. fixed: that count (an explicit num_threads; with more than
    one thread, checked against one thread every ``watch_every`` seconds, None: never); else
    adaptive between 1 and max_threads. probe_every, trial_seconds, memory [s], warn_ratio: as
    above."""

    def __init__(self, max_threads: int, fixed: bool, *, probe_every: float = 2.0,
                 trial_seconds: float = 0.02, memory: float = 1.0, watch_every: float | None = 10.0,
                 warn_ratio: float = 1.5, clock=time.perf_counter):
        self.max_threads = int(max_threads)
        self.fixed = bool(fixed) or self.max_threads == 1
        self.watch_every = watch_every if self.fixed and self.max_threads > 1 else None
        self.warn_ratio = warn_ratio
        self.slow_checks = 0         # checks in a row at which the explicit count was the slower
        self.slow_ratio = None       # its seconds per step over one thread's, once warned
        self.probe_every, self.trial_seconds, self._clock = probe_every, trial_seconds, clock
        self.memory = memory
        self.current = self.max_threads
        self._rate: dict[int, float] = {}        # threads -> seconds per step (decayed sums' ratio)
        self._sums: dict[int, tuple[float, float, float]] = {}   # threads -> seconds, steps, when
        self._last_probe = None
        self.history: list[tuple[int, int, float]] = []     # (threads, steps, seconds) of trials

    def _other(self) -> int:
        return 1 if self.current == self.max_threads else self.max_threads

    def plan(self, steps: int) -> tuple[int, int]:
        """(threads, steps) for the next call of at most ``steps`` steps."""
        if self.fixed:
            if self.watch_every is not None and self.max_threads in self._rate:
                now = self._clock()
                if self._last_probe is None or now - self._last_probe > self.watch_every:
                    self._last_probe = now
                    return 1, self._trial_steps(steps, 1)
            return self.max_threads, steps
        now = self._clock()
        for k in (self.max_threads, 1):          # first, a trial of each
            if k not in self._rate:
                return k, self._trial_steps(steps, k)
        if self._last_probe is None:
            self._last_probe = now
        if now - self._last_probe > self.probe_every:
            self._last_probe = now
            k = self._other()
            return k, self._trial_steps(steps, k)
        return self.current, steps

    def _trial_steps(self, steps: int, k: int) -> int:
        """About trial_seconds at count k's own last measured speed (not measured yet: 8 steps),
        so that a trial of a count that has collapsed costs trial_seconds of wall time, not
        trial_seconds times its slowdown."""
        rate = self._rate.get(k)
        if rate is None:
            return min(steps, 8)
        return max(1, min(steps, int(self.trial_seconds / rate)))

    def record(self, threads: int, steps: int, seconds: float) -> None:
        """A call of ``steps`` steps with ``threads`` took ``seconds``."""
        if steps <= 0 or (self.fixed and self.watch_every is None):
            return
        now = self._clock()
        sec, n, then = self._sums.get(threads, (0.0, 0.0, now))
        w = math.exp(-(now - then) / self.memory)
        sec, n = w * sec + seconds, w * n + steps
        self._sums[threads] = (sec, n, now)
        self._rate[threads] = sec / n
        if threads != self.current:
            self.history.append((threads, steps, seconds))
        if self.fixed:
            if threads == 1:
                self._judge_explicit()
        elif len(self._rate) == 2:
            self.current = min(self._rate, key=self._rate.get)

    def _judge_explicit(self) -> None:
        """After a one-thread check of an explicit count: warn (once) at the second check in a
        row at which the count was more than warn_ratio times slower per step."""
        ratio = self._rate[self.max_threads] / self._rate[1]
        self.slow_checks = self.slow_checks + 1 if ratio > self.warn_ratio else 0
        if self.slow_checks >= 2 and self.slow_ratio is None:
            self.slow_ratio = ratio
            warnings.warn(
                f"num_threads = {self.max_threads} runs {ratio:.1f}x slower per step than one "
                "thread in this run (measured every "
                f"{self.watch_every:g} s): another process probably holds a core, and every "
                "barrier of a step waits for the thread that shares it. The count is kept as "
                "given; num_threads=None (the default; --threads omitted) chooses the faster "
                "count as the machine changes.", SlowThreadsWarning, stacklevel=3)
