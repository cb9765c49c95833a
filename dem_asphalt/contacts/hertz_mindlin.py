"""Hertz-Mindlin with Coulomb friction and viscous damping: the plain DEM law of the peers'
benchmark (LIGGGHTS ``model hertz tangential history``; ../shared/peers/README.md).

Both bodies of one material (walls too: the LIGGGHTS convention, a wall is a second body of the
same material with infinite mass and radius):
  1/R* = 1/R1 + 1/R2, 1/m* = 1/m1 + 1/m2, Y* = Y / (2 (1 - nu^2)), G* = Y / (4 (2 - nu)(1 + nu)),
  beta = ln e / sqrt(ln^2 e + pi^2).
  Normal:     F_n = (4/3) Y* sqrt(R* d) d - g_n v_n,  g_n = -2 sqrt(5/6) beta sqrt(S_n m*),
              S_n = 2 Y* sqrt(R* d).
  Tangential: xi += v_t dt (xi kept in the tangent plane with its magnitude),
              F_t = -k_t xi - g_t v_t, k_t = 8 G* sqrt(R* d), g_t = -2 sqrt(5/6) beta sqrt(k_t m*),
              |F_t| <= mu |F_n| with xi truncated so that the spring force equals the limit.
The engine's compiled kernel is dem_asphalt/_core/_hertz_mindlin.pyx; ``pair_force`` below is
its readable reference for one contact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validate as v

__all__ = ["HertzMindlin"]


@dataclass(frozen=True)
class HertzMindlin:
    """Hertz-Mindlin law. Defaults: the peers' benchmark material (Y = 1e8 Pa, nu = 0.3,
    e = 0.5, mu = 0.5)."""

    youngs_modulus: float = 1e8
    poisson_ratio: float = 0.3
    restitution: float = 0.5
    friction: float = 0.5

    def __post_init__(self):
        v.positive("youngs_modulus", self.youngs_modulus)
        v.in_range("poisson_ratio", self.poisson_ratio, 0.0, 0.5, hi_open=True)
        v.in_range("restitution", self.restitution, 0.0, 1.0, lo_open=True)
        v.non_negative("friction", self.friction)

    @property
    def y_star(self) -> float:
        return self.youngs_modulus / (2.0 * (1.0 - self.poisson_ratio**2))

    @property
    def g_star(self) -> float:
        nu = self.poisson_ratio
        return self.youngs_modulus / (4.0 * (2.0 - nu) * (1.0 + nu))

    @property
    def beta(self) -> float:
        le = math.log(self.restitution)
        return le / math.sqrt(le * le + math.pi**2)

    def kernel_parameters(self) -> np.ndarray:
        return np.array([self.y_star, self.g_star, self.beta, self.friction])

    def contact_duration(self, m_eff: float, r_eff: float, speed: float) -> float:
        """Elastic Hertz impact duration 2.87 (m*^2 / (R* Y*^2 v))^{1/5} (PHYSICS §11.1)."""
        return 2.87 * (m_eff**2 / (r_eff * self.y_star**2 * speed)) ** 0.2

    def pair_force(self, delta, r_eff, m_eff, normal, v_rel, xi, dt):
        """One step of one contact: returns (force on body 1, new xi). NumPy reference."""
        n = np.asarray(normal, dtype=float)
        vr = np.asarray(v_rel, dtype=float)
        xi = np.array(xi, dtype=float)
        if delta <= 0:
            return np.zeros(3), np.zeros(3)
        a = math.sqrt(r_eff * delta)
        s_n = 2 * self.y_star * a
        g_n = -2 * math.sqrt(5 / 6) * self.beta * math.sqrt(s_n * m_eff)
        k_t = 8 * self.g_star * a
        g_t = -2 * math.sqrt(5 / 6) * self.beta * math.sqrt(k_t * m_eff)
        vn = vr @ n
        f_n = 4 / 3 * self.y_star * a * delta - g_n * vn
        vt = vr - vn * n
        mag0 = np.linalg.norm(xi)
        xi = xi - (xi @ n) * n
        if np.linalg.norm(xi) > 0:
            xi *= mag0 / np.linalg.norm(xi)
        xi = xi + vt * dt
        ft = -k_t * xi - g_t * vt
        fs = np.linalg.norm(ft)
        cap = self.friction * abs(f_n)
        if fs > cap:
            if np.linalg.norm(xi) > 0:
                q = cap / fs
                xi = q * (xi + g_t * vt / k_t) - g_t * vt / k_t
                ft = ft * q
            else:
                ft = np.zeros(3)
        return f_n * n + ft, xi
