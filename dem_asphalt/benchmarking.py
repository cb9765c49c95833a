"""Speed against error: the studies behind benchmarks/ and notebook 01.

``lee_radok_speed_vs_error`` evaluates the Lee-Radok hereditary integral Phi(t) = int G(t-s) du(s)
(u = h^{3/2}) on a history with three schemes (lee_radok.py) at a ladder of step sizes, and reports
for each the error against an independent reference and the measured cost per contact-step
(M contacts advanced together, median of repeats). Costs are meant to be read as ratios.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy.integrate import quad

from . import _validate as v
from .contacts import lee_radok as lr
from .materials import Binder

__all__ = ["History", "HISTORIES", "format_table", "hereditary_reference", "lee_radok_speed_vs_error",
           "median_time"]


@dataclass(frozen=True)
class History:
    """A piecewise-linear film overlap h(t) through the knots (times [s], h [m])."""

    name: str
    knot_times: tuple
    knot_h: tuple

    @property
    def duration(self) -> float:
        return self.knot_times[-1]

    def h(self, t):
        return np.interp(t, self.knot_times, self.knot_h)


HISTORIES = {
    "constant_rate": History("constant_rate", (0.0, 1.0), (0.0, 0.8e-3)),
    "load_hold_unload": History("load_hold_unload", (0.0, 0.1, 0.6, 0.7, 1.0),
                                (0.0, 0.8e-3, 0.8e-3, 0.08e-3, 0.08e-3)),
}


def hereditary_reference(history: History, times, binder: Binder) -> np.ndarray:
    """Phi(t) = sum over linear pieces of int G(t - s) (3/2) sqrt(h(s)) h'(s) ds, by adaptive
    quadrature (scipy.integrate.quad, relative tolerance 1e-12): independent of every scheme."""
    kt, kh = np.asarray(history.knot_times), np.asarray(history.knot_h)
    out = np.zeros(np.size(times))
    for n, t in enumerate(np.atleast_1d(times)):
        total = 0.0
        for a, b, ha, hb in zip(kt[:-1], kt[1:], kh[:-1], kh[1:], strict=True):
            if a >= t or hb == ha:
                continue
            hi = min(b, t)
            slope = (hb - ha) / (b - a)
            f = lambda s, a=a, ha=ha, slope=slope, t=t: (  # noqa: E731
                binder.relaxation_modulus(t - s) * 1.5 * np.sqrt(ha + slope * (s - a)) * slope)
            val, _ = quad(f, a, hi, epsabs=0.0, epsrel=1e-12, limit=400)
            total += val
        out[n] = total
    return out


def median_time(fn, repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


SCHEMES = {
    "exact recursion": lr.prony_recursion,
    "direct quadrature O(n^2)": lr.hereditary_quadrature,
    "explicit Euler": lr.maxwell_explicit_euler,
}


def lee_radok_speed_vs_error(binder: Binder, history: str | History = "constant_rate", *,
                             steps=(25, 50, 100, 200, 400, 800, 1600), n_contacts: int = 100,
                             max_quadrature_steps: int = 1600, repeats: int = 3,
                             n_check: int = 25) -> list[dict]:
    """Rows of (scheme, steps, dt, max relative error, seconds per contact-step).

    The error is max |Phi_scheme - Phi_ref| / max |Phi_ref| over ``n_check`` check times shared
    by every grid; "unstable" schemes (error > 1 or non-finite) are reported with error = inf.
    """
    hist = HISTORIES[history] if isinstance(history, str) else history
    n_contacts = int(v.positive("n_contacts", n_contacts))
    steps = sorted(int(s) for s in steps)
    base = steps[0]
    if base % n_check and n_check % base:
        n_check = base
    t_check = np.linspace(0.0, hist.duration, n_check + 1)
    ref = hereditary_reference(hist, t_check, binder)
    scale = np.abs(ref).max()
    rows = []
    for n in steps:
        if n % n_check:
            raise ValueError(f"steps = {n} is not a multiple of n_check = {n_check}")
        t = np.linspace(0.0, hist.duration, n + 1)
        u = hist.h(t) ** 1.5
        u_batch = np.repeat(u[:, None], n_contacts, axis=1)
        idx = np.arange(0, n + 1, n // n_check)
        for name, scheme in SCHEMES.items():
            if scheme is lr.hereditary_quadrature and n > max_quadrature_steps:
                continue
            phi = scheme(t, u_batch, binder)
            cost = median_time(lambda s=scheme, t=t, u=u_batch: s(t, u, binder), repeats)
            err = np.abs(phi[idx, 0] - ref).max() / scale
            if not np.isfinite(err) or err > 1.0:
                err = np.inf
            rows.append(dict(history=hist.name, scheme=name, steps=n, dt=hist.duration / n,
                             max_rel_error=float(err),
                             seconds_per_contact_step=cost / (n * n_contacts)))
    return rows


def format_table(rows: list[dict], *, relative_to: str = "exact recursion") -> str:
    """A Markdown table; the cost column is relative to ``relative_to`` at the same step count."""
    base = {r["steps"]: r["seconds_per_contact_step"] for r in rows if r["scheme"] == relative_to}
    lines = ["| history | scheme | steps | dt [s] | max rel. error | cost / contact-step "
             f"(x {relative_to}) |", "|---|---|---|---|---|---|"]
    for r in rows:
        err = "unstable" if not np.isfinite(r["max_rel_error"]) else f"{r['max_rel_error']:.2e}"
        ratio = r["seconds_per_contact_step"] / base[r["steps"]] if r["steps"] in base else np.nan
        lines.append(f"| {r['history']} | {r['scheme']} | {r['steps']} | {r['dt']:.3g} | {err} | "
                     f"{ratio:.2f} |")
    return "\n".join(lines)
