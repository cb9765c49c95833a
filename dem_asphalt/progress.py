"""Progress of long runs, wherever they run.

``progress_bar(total, desc, enabled)``: in a terminal or a notebook, a tqdm bar (tqdm.auto); with
output to a file, a pipe or a CI log (no terminal), one plain line to stderr every ``every``
(default 10 %) of the total, with the elapsed time and an estimate of the time left; disabled
when ``enabled`` is false or the environment sets TQDM_DISABLE. total None: a count without a
false total (settling waits for a criterion, not a number of steps); ``set_postfix_str`` says what
it waits for. The object has tqdm's ``update``, ``set_postfix_str`` and ``close``.
"""

from __future__ import annotations

import os
import sys
import time

__all__ = ["progress_bar", "LineProgress"]


class _Off:
    def update(self, n=1):
        pass

    def set_postfix_str(self, s="", refresh=True):
        pass

    def close(self):
        pass


class LineProgress:
    """Plain progress lines for logs: '<desc>: 30 % (3000/10000 step) 12 s, about 28 s left'
    each time another ``every`` of the total is done, and between them at least every
    ``heartbeat`` seconds (a paper-size run's tenth takes a quarter of an hour); with no total:
    every ``interval`` seconds.
    initial: what was done before (a resumed run): counted in the fraction, not in the rate that
    the time left is estimated from (time left = elapsed x (total - n) / (n - initial))."""

    def __init__(self, total, desc: str, unit: str = "step", every: float = 0.1, interval: float = 30.0,
                 stream=None, initial: int = 0, heartbeat: float = 300.0):
        self.total, self.desc, self.unit = total, desc, unit
        self.every, self.interval, self.heartbeat = every, interval, heartbeat
        self.stream = sys.stderr if stream is None else stream
        self.n, self.initial, self.postfix = int(initial), int(initial), ""
        self.t0 = self.last = time.perf_counter()
        self.k = 1          # the next line at k x every of the total
        if self.total:
            while self.k * self.every - 1e-12 <= self.n / self.total:
                self.k += 1

    def _line(self, text):
        print(f"{self.desc}: {text}" + (f", {self.postfix}" if self.postfix else ""), file=self.stream,
              flush=True)

    def update(self, n=1):
        self.n += n
        now = time.perf_counter()
        el = now - self.t0
        if self.total:
            frac = self.n / self.total
            tenth = frac >= self.k * self.every - 1e-12 or self.n >= self.total
            if tenth or now - self.last >= self.heartbeat:
                new = self.n - self.initial
                left = el * (self.total - self.n) / new if new > 0 else float("nan")
                pct = f"{100 * min(frac, 1.0):.0f}" if tenth else f"{100 * min(frac, 1.0):.1f}"
                self._line(f"{pct} % ({self.n}/{self.total} {self.unit}) {el:.0f} s, "
                           f"about {left:.0f} s left")
                self.last = now
                while self.k * self.every - 1e-12 <= frac:
                    self.k += 1
        elif now - self.last >= self.interval:
            self._line(f"{self.n} {self.unit} {el:.0f} s")
            self.last = now

    def set_postfix_str(self, s="", refresh=True):
        self.postfix = s

    def close(self):
        pass


def _interactive() -> bool:
    return "ipykernel" in sys.modules or sys.stderr.isatty()


def progress_bar(total, desc: str, unit: str = "step", enabled: bool = True, initial: int = 0):
    """A progress bar (see the module text): tqdm where someone watches, lines in a log.
    initial: the units done before it starts (a resumed run), not counted in its rate."""
    if not enabled or os.environ.get("TQDM_DISABLE"):
        return _Off()
    if _interactive():
        from tqdm.auto import tqdm

        return tqdm(total=total, desc=desc, unit=unit, initial=initial)
    return LineProgress(total, desc, unit, initial=initial)
