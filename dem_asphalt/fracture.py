"""Stone fracture: Weibull strengths, critical force, fracture plane, stiffness reduction (§6).

* Strength (paper Eq 7):  P_f(sigma_F) = 1 - exp[-(sigma_F/sigma0)^m V/V_ref],  V = r^3,
  sigma0 = 386.5 MPa, m = 3.87, V_ref = 244 mm^3 (paper, after Celma Cervera et al. 2017).
  One strength per stone, drawn once: sigma_F = sigma0 (-ln(1 - U) V_ref / V)^{1/m} (D8).
* Critical force (Eq 8):  F_max = sigma_F,i R0s^2 at each stone contact of stone i; binder-only
  contacts (stones not touching) never fracture a stone.
* Fracture plane (§6.3, DERIVED): particle stress (tension positive)
      sigma_i = (1/V_i) sum_c (x_c - x_i) (x) f_c,   V_i = (4/3) pi r_i^3;
  the plane normal n_f is the eigenvector of the largest (least compressive) principal stress,
  provided sigma_max >= -eps |sigma_min| (a direction without compression exists; eps = 0.02,
  PLACEHOLDER); a stone compressed on all sides does not fracture until a direction opens.
* Stiffness reduction:  psi_c = cos^p(theta_c) = |n_c . n_f|^p  for a contact with direction n_c
  (stone centre to contact): 1 for a load perpendicular to the plane, 0 for a load in the plane
  (p = 2, PLACEHOLDER); psi = 1 while the plane is closed (n_f . sigma . n_f < 0); floored at
  psi_min = 1e-6. A compressed plane closes only if the restored stiffness keeps every stone
  contact of the stone within sigma_F R0s^2 (StoneFracture.may_close: closing at the deep overlaps
  an open plane allows would release energy no work paid for). psi multiplies the fractured
  stone's share of the Hertz compliance and of its tangential stiffness: the binder-film law
  takes psi per contact and stone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.special import gamma

from . import _validate as v

__all__ = ["WeibullStrength", "critical_force", "particle_stress", "fracture_plane",
           "stiffness_factor", "StoneFracture", "FractureState", "diametral_compression",
           "CompressionResult"]


@dataclass(frozen=True)
class WeibullStrength:
    """Weibull strength of granite stones (paper Eq 7). SI units: Pa, m^3."""

    sigma0: float = 386.5e6
    modulus: float = 3.87
    reference_volume: float = 244e-9

    def __post_init__(self):
        object.__setattr__(self, "sigma0", v.positive("sigma0", self.sigma0))
        object.__setattr__(self, "modulus", v.positive("modulus", self.modulus))
        object.__setattr__(self, "reference_volume",
                           v.positive("reference_volume", self.reference_volume))

    @staticmethod
    def _radii(stone_radius):
        r = v.finite_array("stone_radius", stone_radius)
        if np.any(r <= 0):
            raise ValueError(f"stone_radius must be > 0 (valid range (0, inf)), got {r.min():g}")
        return r

    def sample(self, stone_radii, rng) -> np.ndarray:
        """One strength [Pa] per stone: sigma0 (-ln(1-U) V_ref / r^3)^{1/m}, U ~ uniform(0, 1)."""
        from .mix import _rng

        r = self._radii(stone_radii)
        u = _rng(rng).random(r.shape)
        return self.sigma0 * (-np.log1p(-u) * self.reference_volume / r**3) ** (1.0 / self.modulus)

    def failure_probability(self, stress, stone_radius):
        """P_f = 1 - exp[-(stress/sigma0)^m r^3 / V_ref] (stress >= 0)."""
        s = v.finite_array("stress", stress)
        if np.any(s < 0):
            raise ValueError("stress must be >= 0 (valid range [0, inf))")
        r = self._radii(stone_radius)
        return -np.expm1(-((s / self.sigma0) ** self.modulus) * r**3 / self.reference_volume)

    def mean(self, stone_radius):
        """sigma0 (V_ref/V)^{1/m} Gamma(1 + 1/m)."""
        r = self._radii(stone_radius)
        m = self.modulus
        return self.sigma0 * (self.reference_volume / r**3) ** (1 / m) * gamma(1 + 1 / m)

    def median(self, stone_radius):
        """sigma0 (ln 2 V_ref/V)^{1/m}."""
        r = self._radii(stone_radius)
        return self.sigma0 * (math.log(2.0) * self.reference_volume / r**3) ** (1 / self.modulus)


def critical_force(strength, r0_stone):
    """F_max = sigma_F R0s^2 [N] (paper Eq 8), R0s the effective stone radius of the contact."""
    s = v.finite_array("strength", strength)
    r = v.finite_array("r0_stone", r0_stone)
    if np.any(s <= 0) or np.any(r <= 0):
        raise ValueError("strength and r0_stone must be > 0 (valid range (0, inf))")
    return s * r**2


def particle_stress(offsets, forces, stone_radius: float) -> np.ndarray:
    """sigma = (1/V) sum_c (x_c - x_i) (x) f_c, tension positive [Pa] (3, 3), symmetrised.

    offsets (k, 3): contact points relative to the stone centre; forces (k, 3): forces on the
    stone; V = (4/3) pi r^3.
    """
    x = v.finite_array("offsets", offsets, shape=(None, 3))
    f = v.finite_array("forces", forces, shape=(x.shape[0], 3))
    r = v.positive("stone_radius", stone_radius)
    s = np.einsum("ki,kj->ij", x, f) / (4.0 / 3.0 * math.pi * r**3)
    return 0.5 * (s + s.T)


def fracture_plane(stress, eps: float = 0.02):
    """Unit normal of the fracture plane, or None if the stone is confined on all sides.

    n_f = eigenvector of the largest principal stress when sigma_max >= -eps |sigma_min|.
    """
    s = v.finite_array("stress", stress, shape=(3, 3))
    eps = v.non_negative("eps", eps)
    w, vec = np.linalg.eigh(0.5 * (s + s.T))
    if not np.any(w != 0.0):
        return None          # an unloaded stone has no preferred plane
    if w[-1] >= -eps * abs(w[0]):
        n = vec[:, -1]
        k = int(np.argmax(np.abs(n)))
        return n if n[k] > 0 else -n          # a sign convention, for reproducible output
    return None


def stiffness_factor(fracture_normal, contact_directions, *, p: float = 2.0, closed: bool = False,
                     psi_min: float = 1e-6):
    """psi_c = max(|n_c . n_f|^p, psi_min) per contact direction (k, 3); 1 if the plane is closed."""
    p = v.non_negative("p", p)
    d = v.finite_array("contact_directions", contact_directions)
    if closed:
        return np.ones(d.shape[:-1])
    n = v.finite_array("fracture_normal", fracture_normal, shape=(3,))
    c = np.abs(d @ n) / np.linalg.norm(d, axis=-1)
    return np.maximum(c**p, psi_min)


@dataclass
class FractureState:
    """Per-stone fracture state: plane normals (n, 3) (zero: intact) and fracture counts (n,)."""

    normal: np.ndarray
    count: np.ndarray

    @classmethod
    def intact(cls, n: int) -> FractureState:
        return cls(np.zeros((n, 3)), np.zeros(n, dtype=np.int64))

    @property
    def fractured(self) -> np.ndarray:
        return self.count > 0


@dataclass(frozen=True)
class StoneFracture:
    """The fracture rule: exponent p of psi = cos^p(theta), at most ``max_fractures`` per stone,
    the confinement tolerance eps and the floor psi_min (all PLACEHOLDER values, D9)."""

    p: float = 2.0
    max_fractures: int = 1
    eps: float = 0.02
    psi_min: float = 1e-6

    def __post_init__(self):
        v.non_negative("p", self.p)
        if int(self.max_fractures) != self.max_fractures or self.max_fractures < 0:
            raise ValueError(f"max_fractures = {self.max_fractures!r} is outside the valid range: "
                             "integers >= 0")
        v.non_negative("eps", self.eps)
        v.in_range("psi_min", self.psi_min, 0.0, 1.0, lo_open=True)

    def check(self, state: FractureState, stone: int, stress, stone_forces, r0_stone,
              strength: float) -> bool:
        """Fracture stone ``stone`` if any of its stone contacts carries F_stone > sigma_F R0s^2
        and a fracture direction exists; updates ``state`` and returns True if it fractured.

        stone_forces, r0_stone: the stone parts of the normal forces at its contacts (0 for
        binder-only contacts, which therefore never fracture it) and their R0s.
        """
        f = np.asarray(stone_forces, dtype=float)
        if state.count[stone] >= self.max_fractures or f.size == 0:
            return False
        f_max = critical_force(strength, np.asarray(r0_stone, dtype=float))
        if not np.any((f > 0.0) & (f > f_max)):
            return False
        n = fracture_plane(stress, self.eps)
        if n is None:
            return False
        state.normal[stone] = n
        state.count[stone] += 1
        return True

    def may_close(self, stone_forces, closing_gain, r0_stone, strength: float) -> bool:
        """Whether a fractured stone's plane may close (psi back to 1) now that it is compressed.

        Closing raises each stone contact's Hertz force at its present overlap by the gain
        E*_closed / E*_open = (c/psi + c_o/psi_o) / (c + c_o/psi_o) (c, c_o the two bodies'
        compliances, psi_o the other body's factor). While the plane was open, contacts in its
        plane sank in at almost no force; restoring their stiffness at once would release elastic
        energy that no work paid for (the run explodes). So the plane closes only if every
        contact's force after closing, F_stone gain, stays within the force the stone bears,
        sigma_F R0s^2 (Eq 8); otherwise it stays open and is tested again at the next check
        (DERIVED rule: §6.3 says only that a compressed plane is closed)."""
        f = np.asarray(stone_forces, dtype=float) * np.asarray(closing_gain, dtype=float)
        return bool(np.all(f <= critical_force(strength, np.asarray(r0_stone, dtype=float))))

    def factors(self, state: FractureState, stone: int, contact_directions, stress) -> np.ndarray:
        """psi for each contact direction of ``stone`` (1 for an intact stone)."""
        d = np.atleast_2d(np.asarray(contact_directions, dtype=float))
        if not state.fractured[stone]:
            return np.ones(d.shape[0])
        n = state.normal[stone]
        closed = float(n @ np.asarray(stress) @ n) < 0.0
        return stiffness_factor(n, d, p=self.p, closed=closed, psi_min=self.psi_min)


@dataclass
class CompressionResult:
    """Records of ``diametral_compression`` (length n): overlap h [m] of each of the two contacts,
    normal and stone force [N] at one contact, psi of the middle stone at its contacts, and the
    fracture plane normal (zeros until it fractures)."""

    times: np.ndarray
    penetration: np.ndarray
    normal_force: np.ndarray
    stone_force: np.ndarray
    psi: np.ndarray
    fractured: np.ndarray
    fracture_normal: np.ndarray
    critical_force: float


def diametral_compression(law, times, penetration, *, radius: float, neighbour_radius: float,
                          strength: float, fracture: StoneFracture | None = None,
                          axis=(1.0, 0.0, 0.0), backend: str = "cython") -> CompressionResult:
    """One stone squeezed between two others along ``axis`` (no engine): both contacts follow the
    film overlap history h(t); the middle stone's stress, fracture check and psi are evaluated
    every step, and a fracture changes its stiffness from the next step on.

    The neighbours are intact and unbreakable; the middle stone has strength ``strength`` [Pa].
    """
    fracture = fracture or StoneFracture()
    times = v.finite_array("times", times, ndim=1)
    h = v.finite_array("penetration", penetration, shape=times.shape)
    r = v.positive("radius", radius)
    rn = v.positive("neighbour_radius", neighbour_radius)
    sigma_f = v.positive("strength", strength)
    e = v.finite_array("axis", axis, shape=(3,))
    e = e / np.linalg.norm(e)
    dirs = np.stack([-e, e])                       # contact directions from the middle stone
    radii = np.array([[r, rn], [r, rn]])
    r0s = r * rn / (r + rn)
    state = FractureState.intact(1)
    hist = law.new_history(2, tangential=False)
    n = times.size
    rec_fn, rec_fs, rec_psi = np.zeros(n), np.zeros(n), np.ones(n)
    rec_frac = np.zeros(n, dtype=bool)
    empty = np.zeros((0, 3))
    stress = np.zeros((3, 3))
    for k in range(1, n):
        psi_mid = fracture.factors(state, 0, dirs, stress)
        psi = np.stack([psi_mid, np.ones(2)], axis=1)
        hk = np.full(2, h[k])
        out = law.contact_step(hist, hk, times[k] - times[k - 1], radii, psi, empty, empty, False, backend, 1)
        # forces on the middle stone: each contact pushes it away from the neighbour
        f_on = -out.normal[:, None] * dirs
        offsets = dirs * (r + law.film_thickness - 0.5 * hk[:, None])
        stress = particle_stress(offsets, f_on, r)
        fracture.check(state, 0, stress, out.stone, np.full(2, r0s), sigma_f)
        rec_fn[k], rec_fs[k], rec_psi[k] = out.normal[0], out.stone[0], psi_mid[0]
        rec_frac[k] = state.fractured[0]
    return CompressionResult(times, h, rec_fn, rec_fs, rec_psi, rec_frac, state.normal[0].copy(),
                             float(critical_force(sigma_f, r0s)))
