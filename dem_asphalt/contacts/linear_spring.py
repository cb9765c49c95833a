"""A linear spring-dashpot law with Coulomb friction: the smallest complete contact law, the
worked example of docs/adding_a_contact_law.md (not a model of asphalt).

  Normal:      F_n = k_n delta - c v_n,  c = 2 zeta sqrt(k_n m*),
               zeta = -ln e / sqrt(pi^2 + ln^2 e)   (e the restitution of a head-on impact)
  Tangential:  xi += v_t dt (kept in the tangent plane with its magnitude), F_t = -k_t xi,
               |F_t| <= mu |F_n| with xi scaled onto the cap.

delta is the overlap of the two spheres (a wall: of the sphere and the wall), v_n = v_rel . n
with n from the second body to the first, m* the effective mass. A head-on impact is a damped
harmonic oscillator: it lasts pi / (omega_0 sqrt(1 - zeta^2)), omega_0 = sqrt(k_n / m*), and
rebounds with e (the force may pull slightly at the end of a damped contact; the law allows it).

``pair_force`` is the readable reference of one contact; _core/_linear_spring.pyx is the
compiled twin on the engine's shared step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validate as v
from .protocol import ContactStep, PointLaw

__all__ = ["LinearSpring"]


@dataclass
class _History:
    xi: np.ndarray
    overlap: np.ndarray

    def copy(self):
        return _History(self.xi.copy(), self.overlap.copy())

    bonded = property(lambda self: np.zeros(self.xi.shape[0], dtype=bool))
    touching = property(lambda self: self.overlap > 0.0)


@dataclass(frozen=True)
class LinearSpring(PointLaw):
    """Linear spring-dashpot. normal_stiffness k_n and tangential_stiffness k_t [N/m] > 0,
    restitution e in (0, 1], friction mu >= 0."""

    normal_stiffness: float = 1e4
    tangential_stiffness: float = 2e3
    restitution: float = 0.8
    friction: float = 0.5

    name = "linear_spring"
    kernel = "_linear_spring"
    history_width = 3

    def __post_init__(self):
        v.positive("normal_stiffness", self.normal_stiffness)
        v.positive("tangential_stiffness", self.tangential_stiffness)
        v.in_range("restitution", self.restitution, 0.0, 1.0, lo_open=True)
        v.non_negative("friction", self.friction)

    @property
    def damping_ratio(self) -> float:
        le = math.log(self.restitution)
        return -le / math.sqrt(math.pi**2 + le * le)

    def engine_parameters(self, dt: float) -> np.ndarray:
        return np.array([self.normal_stiffness, self.tangential_stiffness, self.damping_ratio,
                         self.friction])

    def critical_time_step(self, state, max_overlap_ratio: float = 0.01) -> dict:
        """2 sqrt(m*/k_n) of the lightest pair (two of the lightest particles); the stiffness does
        not depend on the overlap."""
        m_eff = 0.5 * float(np.min(state.inertial_mass))
        return {"stiffness": 2.0 * math.sqrt(m_eff / self.normal_stiffness)}

    def engine_elastic_energy(self, sim) -> float:
        """k_n delta^2 / 2 of every pair and wall contact, plus k_t |xi|^2 / 2 [J]."""
        d_p = np.maximum(sim.pair_overlaps(), 0.0)
        d_w = np.maximum(sim.wall_overlaps(), 0.0)
        springs = np.sum(sim.contacts["xi"] ** 2) + np.sum(sim.wall_rows["xi"] ** 2)
        return float(0.5 * self.normal_stiffness * (np.sum(d_p**2) + np.sum(d_w**2))
                     + 0.5 * self.tangential_stiffness * springs)

    def pair_force(self, delta, m_eff, normal, v_rel, xi, dt):
        """One step of one contact: (force on the first body (3), new xi). NumPy reference."""
        n = np.asarray(normal, dtype=float)
        vr = np.asarray(v_rel, dtype=float)
        if delta <= 0:
            return np.zeros(3), np.zeros(3)
        vn = float(vr @ n)
        f_n = self.normal_stiffness * delta - 2 * self.damping_ratio * math.sqrt(
            self.normal_stiffness * m_eff) * vn
        xi = np.array(xi, dtype=float)
        mag0 = np.linalg.norm(xi)
        xi = xi - (xi @ n) * n
        if np.linalg.norm(xi) > 0:
            xi *= mag0 / np.linalg.norm(xi)
        xi = xi + (vr - vn * n) * dt
        ft = -self.tangential_stiffness * xi
        cap = self.friction * abs(f_n)
        if np.linalg.norm(ft) > cap:
            q = cap / np.linalg.norm(ft)
            xi, ft = q * xi, q * ft
        return f_n * n + ft, xi

    # --- one contact, prescribed overlap (simulate_contact) ---------------------------------------
    def new_history(self, n_contacts: int, *, tangential: bool = True):
        return _History(np.zeros((int(n_contacts), 3)), np.zeros(int(n_contacts)))

    def contact_step(self, history, h, dt, radii, psi, ds, normal, wall, backend="numpy",
                     num_threads=None, effective_mass=None) -> ContactStep:
        """``pair_force`` on each contact: normal speed -(h - h_prev)/dt, tangential ds/dt; without
        an effective mass the dashpot is left out."""
        m_eff = 1.0 if effective_mass is None else v.positive("effective_mass", effective_mass)
        law = self if effective_mass is not None else LinearSpring(
            self.normal_stiffness, self.tangential_stiffness, 1.0, self.friction)
        n_c = np.asarray(h).size
        fn, ft, f = np.zeros(n_c), np.zeros((n_c, 3)), np.zeros((n_c, 3))
        for c in range(n_c):
            nrm = normal[c] if len(normal) else np.array([0.0, 0.0, 1.0])
            v_rel = -(h[c] - history.overlap[c]) / dt * nrm + (ds[c] / dt if len(ds) else 0.0)
            f[c], history.xi[c] = law.pair_force(h[c], m_eff, nrm, v_rel, history.xi[c], dt)
            history.overlap[c] = max(h[c], 0.0)
            fn[c] = f[c] @ nrm
            ft[c] = -(f[c] - fn[c] * nrm)
        return ContactStep(fn, np.zeros(n_c), fn, ft, f)

    def recoverable_energy(self, history, h, radii, psi, f_stone, wall) -> float:
        if h <= 0:
            return 0.0
        xi = history.xi[0]
        return 0.5 * self.normal_stiffness * h * h + 0.5 * self.tangential_stiffness * float(xi @ xi)
