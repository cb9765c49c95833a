"""Burgers contact law: the comparison model most asphalt DEM uses (§8; paper Eq. 9).

A Maxwell unit (spring K_m, dashpot C_m) in series with a Kelvin unit (spring K_k parallel to
dashpot C_k), acting on the overlap u of the two DEM spheres (R = stone radius + film):

    F + [C_k/K_k + C_m (1/K_k + 1/K_m)] F' + (C_k C_m/(K_k K_m)) F'' = C_m u' + (C_k C_m/K_k) u''

with contact parameters from material ones, K = E Rbar and C = eta Rbar, Rbar the mean radius
of the pair (R_i + R_j)/2, or R for a wall (DERIVED). The length factor is open (Q6:
Aspherix uses 2 r): ``length_factor`` scales Rbar (PLACEHOLDER, default 1).

Time stepping (trapezoidal, second order, the standard PFC scheme; §8), with
a = K_k dt / (2 C_k), A = 1 + a, B = 1 - a:

    F^{n+1} = [du + (1 - B/A) u_k^n - D F^n] / Cc,
    Cc = dt/(2 C_k A) + 1/K_m + dt/(2 C_m),   D = dt/(2 C_k A) - 1/K_m + dt/(2 C_m),
    u_k^{n+1} = [B u_k^n + dt/(2 C_k) (F^{n+1} + F^n)] / A,

du = u^{n+1} - u^n the overlap increment (a contact begins at u = 0 with F = 0 and u_k = 0).
No tension (PLACEHOLDER, the PFC option without bonds): F^{n+1} < 0 is set to 0 before u_k is
updated, so the Kelvin unit relaxes under zero force while the spheres still overlap.

Shear (PLACEHOLDER, the PFC convention): the same update on vectors with the moduli of shear,
G = E / (2 (1 + nu)) (viscosities alike, nu PLACEHOLDER 0.35), acting on the tangential
displacement increment ds = v_t dt of the contact points; the spring-dashpot state (F_t, u_kt)
is turned into each step's tangent plane with its magnitudes kept (as the Mindlin spring of
hertz_mindlin.py); a Coulomb slider caps |F_t| <= mu F_n (F_t scaled onto the cap, u_kt then
updated with the capped force). The force on the first body is F n - F_t.

Material values: the paper takes them from Chen, Jelagin & Partl (2019), NOT FOUND. The defaults
are the test set of §7.3 in Young form (E_m = 2 MPa, eta_m = 4e4 Pa s, E_k = 0.5 MPa,
eta_k = 2e5 Pa s): PLACEHOLDER values that exercise the code, no physical claim.

The engine's compiled kernel is dem_asphalt/_core/_burgers_engine.pyx; ``step`` below is its
readable NumPy reference (vectorised over contacts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validate as v
from .protocol import ContactStep, PointLaw

__all__ = ["BurgersContact", "BurgersHistory"]

#: length of a contact's state row: F_n, u_k, u_prev, F_t (3), u_kt (3)
STATE_WIDTH = 9


@dataclass
class BurgersHistory:
    """State of n contacts (rows of STATE_WIDTH): normal force F_n [N], Kelvin displacement u_k [m],
    last overlap u [m], tangential force F_t (3) [N] and tangential Kelvin displacement u_kt (3) [m]."""

    rows: np.ndarray

    @classmethod
    def empty(cls, n_contacts: int) -> BurgersHistory:
        return cls(np.zeros((int(n_contacts), STATE_WIDTH)))

    def copy(self) -> BurgersHistory:
        return BurgersHistory(self.rows.copy())

    @property
    def n_contacts(self) -> int:
        return self.rows.shape[0]

    # what simulate_contact records of every law: a Burgers contact has no bond and no stones
    bonded = property(lambda self: np.zeros(self.n_contacts, dtype=bool))
    touching = property(lambda self: np.zeros(self.n_contacts, dtype=bool))
    normal_force = property(lambda self: self.rows[:, 0])
    kelvin_displacement = property(lambda self: self.rows[:, 1])
    overlap = property(lambda self: self.rows[:, 2])
    tangential_force = property(lambda self: self.rows[:, 3:6])
    tangential_kelvin_displacement = property(lambda self: self.rows[:, 6:9])


@dataclass(frozen=True)
class BurgersContact(PointLaw):
    """Burgers law (material Young-type parameters, SI). Defaults: PLACEHOLDER test values
    (§7.3); friction mu = 0.7 between the bodies (§5.2). Engine kernel:
    _core/_burgers_engine.pyx (one state row of STATE_WIDTH per contact)."""

    name = "burgers"
    placeholders = ("maxwell_modulus", "maxwell_viscosity", "kelvin_modulus", "kelvin_viscosity",
                    "poisson_ratio", "length_factor")      # the paper's source was not available
    kernel = "_burgers_engine"
    history_width = STATE_WIDTH

    maxwell_modulus: float = 2.0e6          # E_m [Pa]      PLACEHOLDER
    maxwell_viscosity: float = 4.0e4        # eta_m [Pa s]  PLACEHOLDER
    kelvin_modulus: float = 0.5e6           # E_k [Pa]      PLACEHOLDER
    kelvin_viscosity: float = 2.0e5         # eta_k [Pa s]  PLACEHOLDER
    poisson_ratio: float = 0.35             # shear moduli G = E / (2 (1 + nu))  PLACEHOLDER
    friction: float = 0.7                   # Coulomb slider on the shear force
    length_factor: float = 1.0              # K = E (length_factor Rbar)  PLACEHOLDER (Q6: 2 for 2r)
    density: float = 2650.0                 # only for the Rayleigh time-step estimate [kg/m^3]
    #: the scenes' default step resolves a contact of the limiting pair in at least this many
    #: steps (DERIVED: from 13 on a nearly elastic rebound loses energy at every onset phase,
    #: benchmarks/burgers_time_step.py); None: the stable-step rule alone (the rule before)
    steps_per_contact: float | None = 13.0

    def __post_init__(self):
        for name in ("maxwell_modulus", "maxwell_viscosity", "kelvin_modulus", "kelvin_viscosity",
                     "length_factor", "density"):
            v.positive(name, getattr(self, name))
        v.in_range("poisson_ratio", self.poisson_ratio, -1.0, 0.5, lo_open=True)
        v.non_negative("friction", self.friction)
        if self.steps_per_contact is not None:
            v.positive("steps_per_contact", self.steps_per_contact)

    def contact_parameters(self, rbar, shear: bool = False):
        """(K_m, C_m, K_k, C_k) of contacts of mean radius rbar [m] (N/m, N s/m)."""
        s = (1.0 / (2.0 * (1.0 + self.poisson_ratio))) if shear else 1.0
        L = self.length_factor * np.asarray(rbar, dtype=float)
        return (s * self.maxwell_modulus * L, s * self.maxwell_viscosity * L,
                s * self.kelvin_modulus * L, s * self.kelvin_viscosity * L)

    @staticmethod
    def mean_radius(radius_i, radius_j=None):
        """Rbar of a pair, (R_i + R_j)/2, or R of a wall contact (radius_j None)."""
        r_i = np.asarray(radius_i, dtype=float)
        return r_i if radius_j is None else 0.5 * (r_i + np.asarray(radius_j, dtype=float))

    def kernel_parameters(self, dt: float) -> np.ndarray:
        """Per unit length of Rbar (the update is linear in Rbar): for normal and shear,
        (a = K_k dt/(2 C_k), cc = Cc Rbar, d = D Rbar, h = dt/(2 eta_k')), then (mu, E_m', E_m'_shear)
        with E' = length_factor E."""
        out = []
        for shear in (False, True):
            km, cm, kk, ck = self.contact_parameters(1.0, shear)
            out += list(_step_constants(km, cm, kk, ck, dt))
        out += [self.friction, self.contact_parameters(1.0)[0], self.contact_parameters(1.0, True)[0]]
        return np.array(out, dtype=float)

    def new_history(self, n_contacts: int, *, tangential: bool = True) -> BurgersHistory:
        """Fresh state rows (``tangential`` is accepted for simulate_contact; the shear rows stay
        zero without tangential increments)."""
        return BurgersHistory.empty(n_contacts)

    def engine_parameters(self, dt: float) -> np.ndarray:
        return self.kernel_parameters(dt)

    def critical_time_step(self, state, max_overlap_ratio: float = 0.01) -> dict:
        """A fast load locks the Kelvin dashpot, so the instantaneous stiffness is K_m = E_m Rbar
        (§8); stiffness: 2 sqrt(m*/K_m) for the equal pair whose ratio m*/K_m is the smallest
        (m* ~ S_i r^3, K_m ~ r: the smallest particle under uniform mass scaling); rayleigh from
        the Maxwell modulus and the law's Poisson ratio and density (scaled by the mass
        scaling); contact (with ``steps_per_contact``): the undamped contact time of that pair,
        pi sqrt(m*/K_m), over steps_per_contact -- the step at which a nearly elastic contact is
        resolved well enough not to gain energy (docs/physics.md 10.1). The overlap does not
        enter (a linear law)."""
        k = int(np.argmin(state.inertial_mass / state.radius))
        r = float(state.radius[k])
        m_eff = 0.5 * state.inertial_mass[k]
        nu = self.poisson_ratio
        g = self.maxwell_modulus / (2 * (1 + nu))
        rho = self.density * state.mass_scaling_factor
        rayleigh = float(np.min(math.pi * state.radius * np.sqrt(rho / g)) / (0.1631 * nu + 0.8766))
        out = {"rayleigh": rayleigh, "stiffness": self.critical_stiffness_step(m_eff, r)}
        if self.steps_per_contact is not None:
            out["contact"] = self.contact_time(m_eff, r) / self.steps_per_contact
        return out

    def engine_elastic_energy(self, sim) -> float:
        """The springs' energy (``elastic_energy``) of every pair and wall contact [J]."""
        r = sim.state.radius
        i, j = sim.pairs[:, 0], sim.pairs[:, 1]
        el = float(np.sum(self.elastic_energy(BurgersHistory(sim.contacts["xi"]),
                                              self.mean_radius(r[i], r[j]))))
        rows = BurgersHistory(sim.wall_rows["xi"])
        return el + float(np.sum(self.elastic_energy(rows, np.repeat(r, len(sim.walls)))))

    def recoverable_energy(self, history, h, radii, psi, f_stone, wall) -> float:
        if h <= 0:
            return 0.0
        return float(self.elastic_energy(history, self.mean_radius(radii[0], None if wall else radii[1]))[0])

    def contact_step(self, history, h, dt, radii, psi, ds, normal, wall, backend="numpy",
                     num_threads=None, effective_mass=None):
        """One step in simulate_contact's form: radii (n, 2) are the particle (DEM) radii, Rbar
        their mean (a wall: the first); psi and backend are not used (no fracture factors; the
        NumPy reference runs). Returns normal = binder = F_n (the whole contact is the
        viscoelastic unit), stone = 0, tangential = F_t (the force along the slip)."""
        r = np.asarray(radii, dtype=float)
        rbar = self.mean_radius(r[:, 0], None if wall else r[:, 1])
        f = self.step(history, h, dt, rbar=rbar, ds=ds if len(ds) else None,
                      normal=normal if len(normal) else None)
        fn = history.normal_force.copy()
        return ContactStep(fn, fn, np.zeros_like(fn), history.tangential_force.copy(), f)

    def instantaneous_stiffness(self, rbar):
        """K_m: the stiffness of a fast load (the Kelvin dashpot locks), which sets the stable step
        dt < 2 sqrt(m*/K_m) (§8)."""
        return self.contact_parameters(rbar)[0]

    def elastic_energy(self, history: BurgersHistory, rbar):
        """Energy held in the springs [J]: F^2/(2 K_m) + K_k u_k^2 / 2, normal and shear."""
        km, _, kk, _ = self.contact_parameters(rbar)
        kms, _, kks, _ = self.contact_parameters(rbar, True)
        h = history.rows
        return (h[:, 0] ** 2 / (2 * km) + 0.5 * kk * h[:, 1] ** 2
                + np.sum(h[:, 3:6] ** 2, axis=1) / (2 * kms) + 0.5 * kks * np.sum(h[:, 6:9] ** 2, axis=1))

    def step(self, history: BurgersHistory, overlap, dt: float, *, rbar, ds=None, normal=None):
        """Advance n contacts by one step to the overlaps ``overlap`` (n,) [m]; returns the
        force on the first body (n, 3) [N] along ``normal`` (n, 3) (default e_z), with the
        tangential displacement increments ``ds`` (n, 3) [m] (default none). A contact with
        overlap <= 0 is reset to the fresh state (zero force). The NumPy reference."""
        dt = v.positive("dt", dt)
        u = np.asarray(overlap, dtype=float)
        rb = np.broadcast_to(np.asarray(rbar, dtype=float), u.shape)
        n_c = u.size
        nrm = np.tile([0.0, 0.0, 1.0], (n_c, 1)) if normal is None else np.asarray(normal, float)
        dsv = np.zeros((n_c, 3)) if ds is None else np.asarray(ds, float)
        h = history.rows
        a, cc, d, hk = _step_constants(*self.contact_parameters(1.0), dt)
        touch = u > 0.0
        f0, uk0 = h[:, 0], h[:, 1]
        f1 = np.where(touch, (rb * (u - h[:, 2] + (1 - (1 - a) / (1 + a)) * uk0) - d * f0) / cc, 0.0)
        f1 = np.maximum(f1, 0.0)                                     # no tension
        uk1 = ((1 - a) * uk0 + hk / rb * (f1 + f0)) / (1 + a)
        # shear: turn the state into the tangent plane (magnitudes kept), then the same update
        ft0 = _into_plane(h[:, 3:6], nrm)
        ukt0 = _into_plane(h[:, 6:9], nrm)
        dst = dsv - np.sum(dsv * nrm, axis=1)[:, None] * nrm
        a_s, cc_s, d_s, hk_s = _step_constants(*self.contact_parameters(1.0, True), dt)
        if self.friction > 0.0:
            ft1 = (rb[:, None] * (dst + (1 - (1 - a_s) / (1 + a_s)) * ukt0) - d_s * ft0) / cc_s
            mag = np.linalg.norm(ft1, axis=1)
            cap = self.friction * f1
            scale = np.where(mag > cap, cap / np.maximum(mag, 1e-300), 1.0)
            ft1 *= scale[:, None]
            ukt1 = ((1 - a_s) * ukt0 + hk_s / rb[:, None] * (ft1 + ft0)) / (1 + a_s)
        else:
            ft1 = np.zeros((n_c, 3))
            ukt1 = np.zeros((n_c, 3))
        new = np.column_stack([f1, uk1, u, ft1, ukt1])
        new[~touch] = 0.0
        h[:] = new
        return f1[:, None] * nrm - h[:, 3:6]

    def contact_time(self, m_eff, rbar) -> float:
        """pi sqrt(m*/K_m) [s]: the duration of an undamped contact of stiffness K_m (a fast
        impact locks the Kelvin dashpot; its spring in series makes the real contact a little
        longer, so steps counted on this time are a lower bound)."""
        return math.pi * math.sqrt(float(m_eff) / float(self.instantaneous_stiffness(rbar)))

    def critical_stiffness_step(self, m_eff, rbar) -> float:
        """2 sqrt(m*/K_m) [s] for a contact of effective mass m* and mean radius rbar."""
        return 2.0 * math.sqrt(float(m_eff) / float(self.instantaneous_stiffness(rbar)))


def _step_constants(km, cm, kk, ck, dt):
    """(a, Cc, D, dt/(2 C_k)) of the trapezoidal update (module docstring)."""
    a = kk * dt / (2.0 * ck)
    g = dt / (2.0 * ck * (1.0 + a))
    return a, g + 1.0 / km + dt / (2.0 * cm), g - 1.0 / km + dt / (2.0 * cm), dt / (2.0 * ck)


def _into_plane(vec, normal):
    """vec with its normal part removed and its magnitude restored (zero stays zero)."""
    mag0 = np.linalg.norm(vec, axis=1)
    out = vec - np.sum(vec * normal, axis=1)[:, None] * normal
    mag1 = np.linalg.norm(out, axis=1)
    scale = np.where(mag1 > 0, mag0 / np.maximum(mag1, 1e-300), 0.0)
    return out * scale[:, None]
