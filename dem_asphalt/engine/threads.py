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

The cost is the trials: when the other count is ten times slower, a trial of 0.02 s every 2 s
costs about 10 % (the budget of 1.25x the one-thread time that the default must meet).
"""

from __future__ import annotations

import math
import time

__all__ = ["ThreadChooser"]


class ThreadChooser:
    """Thread count per kernel call. fixed: always that count (an explicit num_threads); else
    adaptive between 1 and max_threads. probe_every, trial_seconds, memory [s]: as above."""

    def __init__(self, max_threads: int, fixed: bool, *, probe_every: float = 2.0,
                 trial_seconds: float = 0.02, memory: float = 1.0, clock=time.perf_counter):
        self.max_threads = int(max_threads)
        self.fixed = bool(fixed) or self.max_threads == 1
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
        """About trial_seconds at the best speed measured so far (nothing yet: 8 steps)."""
        if not self._rate:
            return min(steps, 8)
        return max(1, min(steps, int(self.trial_seconds / min(self._rate.values()))))

    def record(self, threads: int, steps: int, seconds: float) -> None:
        """A call of ``steps`` steps with ``threads`` took ``seconds``."""
        if self.fixed or steps <= 0:
            return
        now = self._clock()
        sec, n, then = self._sums.get(threads, (0.0, 0.0, now))
        w = math.exp(-(now - then) / self.memory)
        sec, n = w * sec + seconds, w * n + steps
        self._sums[threads] = (sec, n, now)
        self._rate[threads] = sec / n
        if threads != self.current:
            self.history.append((threads, steps, seconds))
        if len(self._rate) == 2:
            self.current = min(self._rate, key=self._rate.get)
