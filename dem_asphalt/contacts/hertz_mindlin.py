"""Hertz-Mindlin with Coulomb friction and viscous damping: the plain DEM law of the peers'
benchmark (LIGGGHTS ``model hertz tangential history``; benchmarks/peers/README.md).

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
from .protocol import ContactStep, PointLaw, hertz_time_step

__all__ = ["HertzMindlin", "HertzHistory"]


@dataclass
class HertzHistory:
    """State of n single contacts in simulate_contact: the Mindlin spring xi (n, 3) [m] and the
    last overlap (n,) [m] (its change over a step gives the normal speed of the damping)."""

    xi: np.ndarray
    overlap: np.ndarray

    def copy(self) -> HertzHistory:
        return HertzHistory(self.xi.copy(), self.overlap.copy())

    bonded = property(lambda self: np.zeros(self.xi.shape[0], dtype=bool))
    touching = property(lambda self: self.overlap > 0.0)


@dataclass(frozen=True)
class HertzMindlin(PointLaw):
    """Hertz-Mindlin law. Defaults: the peers' benchmark material (Y = 1e8 Pa, nu = 0.3,
    e = 0.5, mu = 0.5). Engine kernel: _core/_hertz_mindlin.pyx (one row xi (3) per contact)."""

    name = "hertz_mindlin"
    placeholders = ("restitution",)        # the control case's restitution 0.5
    kernel = "_hertz_mindlin"
    history_width = 3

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

    def engine_parameters(self, dt: float) -> np.ndarray:
        return self.kernel_parameters()

    def critical_time_step(self, state, max_overlap_ratio: float = 0.01) -> dict:
        """Hertz (normal) and, with friction, Mindlin (tangential) between the smallest particles
        at an overlap of max_overlap_ratio r (§10.1)."""
        return hertz_time_step(state, self.youngs_modulus, self.poisson_ratio, self.y_star,
                               max_overlap_ratio, g_star=self.g_star if self.friction > 0 else None)

    def engine_elastic_energy(self, sim) -> float:
        """(8/15) Y* sqrt(R*) d^{5/2} of every pair and wall contact [J] (normal springs)."""
        s = sim.state
        el = 0.0
        if sim.pairs.shape[0]:
            i, j = sim.pairs[:, 0], sim.pairs[:, 1]
            d = np.maximum(sim.pair_overlaps(), 0.0)
            r_eff = s.radius[i] * s.radius[j] / (s.radius[i] + s.radius[j])
            el += float(np.sum(8 / 15 * self.y_star * np.sqrt(r_eff) * d**2.5))
        d = np.maximum(sim.wall_overlaps(), 0.0)
        return el + float(np.sum(8 / 15 * self.y_star * np.sqrt(s.radius)[:, None] * d**2.5))

    # --- one contact, prescribed overlap (simulate_contact) ---------------------------------------
    def new_history(self, n_contacts: int, *, tangential: bool = True) -> HertzHistory:
        return HertzHistory(np.zeros((int(n_contacts), 3)), np.zeros(int(n_contacts)))

    def contact_step(self, history: HertzHistory, h, dt, radii, psi, ds, normal, wall, backend="numpy",
                     num_threads=None, effective_mass=None) -> ContactStep:
        """One step of n contacts to overlaps h (n,) through ``pair_force``: R* from radii (n, 2)
        (a wall: the first), the normal speed -(h - h_prev)/dt, the tangential speed ds/dt.
        Damping needs the effective mass m*: without one (None) the contact is undamped.
        T = -(F_t) is the force the contact stores along ds (the binder law's convention)."""
        r = np.asarray(radii, dtype=float)
        n_c = np.asarray(h).size
        # undamped: restitution 1 (beta = 0), so the mass does not enter
        law, m_eff = (self, v.positive("effective_mass", effective_mass)) if effective_mass else (
            HertzMindlin(self.youngs_modulus, self.poisson_ratio, 1.0, self.friction), 1.0)
        fn, ft, f = np.zeros(n_c), np.zeros((n_c, 3)), np.zeros((n_c, 3))
        for c in range(n_c):
            r_eff = r[c, 0] if wall else r[c, 0] * r[c, 1] / (r[c, 0] + r[c, 1])
            nrm = normal[c] if len(normal) else np.array([0.0, 0.0, 1.0])
            vt = ds[c] / dt if len(ds) else np.zeros(3)
            v_rel = -(h[c] - max(history.overlap[c], 0.0)) / dt * nrm + vt
            fc, history.xi[c] = law.pair_force(h[c], r_eff, m_eff, nrm, v_rel, history.xi[c], dt)
            history.overlap[c] = h[c] if h[c] > 0 else 0.0
            fn[c] = fc @ nrm
            ft[c] = -(fc - fn[c] * nrm)
            f[c] = fc
        return ContactStep(fn, np.zeros(n_c), fn, ft, f)

    def recoverable_energy(self, history: HertzHistory, h, radii, psi, f_stone, wall) -> float:
        """(2/5) F delta of the normal spring + k_t |xi|^2 / 2 of the Mindlin spring [J]."""
        if h <= 0:
            return 0.0
        r_eff = radii[0] if wall else radii[0] * radii[1] / (radii[0] + radii[1])
        a = math.sqrt(r_eff * h)
        xi = history.xi[0]
        return 0.4 * 4 / 3 * self.y_star * a * h * h + 0.5 * 8 * self.g_star * a * float(xi @ xi)

    def contact_duration(self, m_eff: float, r_eff: float, speed: float) -> float:
        """Elastic Hertz impact duration 2.87 (m*^2 / (R* Y*^2 v))^{1/5} (§11.1)."""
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
