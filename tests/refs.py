"""Independent reference formulas for the tests, written from the equations and their sources
(docs/physics.md), not from the package."""

import numpy as np
from scipy.special import dawsn


def lee_radok_constant_rate(t, rate, g0, alphas, taus):
    """§11.2: Phi(t) = v^{3/2}[G_inf t^{3/2} + sum G_i 1.5 tau^{3/2} (y - D(y))]."""
    t = np.asarray(t, dtype=float)
    ginf = g0 * (1.0 - sum(alphas))
    out = ginf * t**1.5
    for a, tau in zip(alphas, taus, strict=True):
        y = np.sqrt(t / tau)
        out = out + a * g0 * 1.5 * tau**1.5 * (y - dawsn(y))
    return rate**1.5 * out


def hertz(e, nu, r_eff, delta, wall=False):
    """Hertz force (4/3) E* sqrt(R) delta^{3/2}: E* = E/(2(1-nu^2)) pair, E/(1-nu^2) rigid wall."""
    e_star = e / (1 - nu**2) if wall else e / (2 * (1 - nu**2))
    return 4.0 / 3.0 * e_star * np.sqrt(r_eff) * np.maximum(delta, 0.0) ** 1.5


def series(a, b):
    return 1.0 / (1.0 / a + 1.0 / b)


def thin_layer_constant_rate(t, rate, g0, alphas, taus):
    """D20 at h = v t: int_0^t G(t - s) d(h^3)/ds ds = v^3 [G_inf t^3 + sum G_i 3 I_i(t)],
    I_i = int_0^t s^2 exp(-(t - s)/tau_i) ds = tau t^2 - 2 tau^2 t + 2 tau^3 (1 - exp(-t/tau))
    (two integrations by parts)."""
    t = np.asarray(t, dtype=float)
    ginf = g0 * (1.0 - sum(alphas))
    out = ginf * t**3
    for a, tau in zip(alphas, taus, strict=True):
        out = out + a * g0 * 3.0 * (tau * t**2 - 2 * tau**2 * t - 2 * tau**3 * np.expm1(-t / tau))
    return rate**3 * out
