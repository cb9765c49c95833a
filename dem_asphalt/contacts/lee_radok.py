"""The Lee-Radok hereditary integral and three ways to evaluate it (for teaching and benchmarks).

For a viscoelastic half-space under a rigid sphere (or two films, see binder_film.py) the force is

    F(t) = C sqrt(R) * Phi(t),   Phi(t) = integral_0^t G(t - s) du(s),   u = h^{3/2}.

Everything here works with Phi [Pa m^{3/2}], the part that carries the material memory.

* ``prony_recursion``      exact for piecewise-linear u, O(n N), unconditionally stable (§2.4).
* ``hereditary_quadrature`` the convolution summed directly with the midpoint rule, O(n^2).
* ``maxwell_explicit_euler`` each branch q_i' = G_i u' - q_i/tau_i by forward Euler, O(n N);
  unstable for dt > 2 tau_i (§10.3: shown here, never used in the engine).
* ``constant_rate_response`` the closed form for h = v t (§11.2, Dawson integral).

The schemes take u of shape (n,) or (n, M): M contacts sharing the time grid are advanced
together, so that their cost per contact-step can be compared fairly.
"""

from __future__ import annotations

import numpy as np
from scipy.special import dawsn

from .. import _validate as v
from ..materials import Binder

__all__ = ["prony_recursion", "hereditary_quadrature", "maxwell_explicit_euler",
           "constant_rate_response"]


def _check(times, u):
    times = v.finite_array("times", times, ndim=1)
    u = v.finite_array("u", u)
    if u.shape[:1] != times.shape:
        raise ValueError(f"u has shape {u.shape}; its first axis must match times ({times.size})")
    if times.size < 2:
        raise ValueError(f"times must hold at least 2 samples, got {times.size}")
    if np.any(np.diff(times) <= 0):
        raise ValueError("times must be strictly increasing")
    return times, u


def prony_recursion(times, u, binder: Binder) -> np.ndarray:
    """Phi_n by the exact recursion q_i <- E_i q_i + G_i phi_i du (§2.4)."""
    times, u = _check(times, u)
    extra = (1,) * (u.ndim - 1)
    g_i = binder.branch_moduli.reshape(-1, *extra)
    taus = np.asarray(binder.taus).reshape(-1, *extra)
    out = np.empty_like(u)
    out[0] = binder.shear_modulus_0 * u[0]  # a jump at t = 0 meets the instantaneous modulus
    q = g_i * u[0]
    for n in range(1, times.size):
        x = (times[n] - times[n - 1]) / taus
        q = np.exp(-x) * q + g_i * (-np.expm1(-x) / x) * (u[n] - u[n - 1])
        out[n] = binder.long_time_modulus * u[n] + q.sum(axis=0)
    return out


def hereditary_quadrature(times, u, binder: Binder) -> np.ndarray:
    """Phi_n = G(t_n) u_0 + sum_k G(t_n - t_{k-1/2}) (u_k - u_{k-1}): midpoint rule, O(n^2)."""
    times, u = _check(times, u)
    du = np.diff(u, axis=0)
    mid = 0.5 * (times[1:] + times[:-1])
    out = np.empty_like(u)
    out[0] = binder.shear_modulus_0 * u[0]
    for n in range(1, times.size):
        out[n] = binder.relaxation_modulus(times[n]) * u[0] + np.tensordot(
            binder.relaxation_modulus(times[n] - mid[:n]), du[:n], axes=1)
    return out


def maxwell_explicit_euler(times, u, binder: Binder) -> np.ndarray:
    """Forward Euler on q_i' = G_i du/dt - q_i / tau_i. Returns inf where it has blown up."""
    times, u = _check(times, u)
    extra = (1,) * (u.ndim - 1)
    g_i = binder.branch_moduli.reshape(-1, *extra)
    taus = np.asarray(binder.taus).reshape(-1, *extra)
    q = g_i * u[0]
    out = np.empty_like(u)
    out[0] = binder.shear_modulus_0 * u[0]
    with np.errstate(over="ignore", invalid="ignore"):
        for n in range(1, times.size):
            dt = times[n] - times[n - 1]
            q = q + g_i * (u[n] - u[n - 1]) - dt * q / taus
            out[n] = binder.long_time_modulus * u[n] + q.sum(axis=0)
    out[~np.isfinite(out)] = np.inf
    return out


def constant_rate_response(times, rate: float, binder: Binder) -> np.ndarray:
    """Closed form of Phi for h = rate * t (§11.2):

    Phi(t) = v^{3/2} [G_inf t^{3/2} + sum_i G_i (3/2) tau_i^{3/2} (y_i - D(y_i))],
    y_i = sqrt(t / tau_i),  D = Dawson integral.
    """
    t = v.finite_array("times", times)
    if np.any(t < 0):
        raise ValueError("times must be >= 0 (valid range [0, inf))")
    rate = v.non_negative("rate", rate)
    out = binder.long_time_modulus * t**1.5
    for gi, ti in zip(binder.branch_moduli, binder.taus, strict=True):
        y = np.sqrt(t / ti)
        out = out + gi * 1.5 * ti**1.5 * (y - dawsn(y))
    return rate**1.5 * out
