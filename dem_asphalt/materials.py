"""Materials: elastic stones and the viscoelastic binder phase.

Stone
    Linear elastic granite: E = 74 GPa, nu = 0.15 (paper, after Celma Cervera et al. 2017),
    density 2650 kg/m^3 (PLACEHOLDER within the granite range 2650-2700 kg/m^3).

Binder (generalised Maxwell model, paper Eq 3)
    G(t) = G0 [1 - sum_i alpha_i (1 - exp(-t/tau_i))] = G_inf + sum_i G_i exp(-t/tau_i),
    G_i = alpha_i G0, G_inf = G0 (1 - sum_i alpha_i).

    The paper multiplies the alpha_i by the binder volume fraction phi_b of the binder phase
    (``Binder.scaled``), so that G_inf = G0 (1 - phi_b) > 0 when sum alpha_i = 1.

The binder presets are PLACEHOLDER test values (the paper's Table 1 is not available); see
``data/binders/placeholder_binders.json``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from . import _validate as v

__all__ = ["Stone", "Binder", "GRANITE", "binder_presets"]


@dataclass(frozen=True)
class Stone:
    """An elastic stone material.

    Parameters
    ----------
    youngs_modulus : float
        E [Pa], > 0. Default 74 GPa (granite, paper).
    poisson_ratio : float
        nu, in [0, 0.5). Default 0.15 (paper).
    density : float
        rho [kg/m^3], > 0. Default 2650 (PLACEHOLDER, granite 2650-2700).
    """

    youngs_modulus: float = 74e9
    poisson_ratio: float = 0.15
    density: float = 2650.0

    def __post_init__(self):
        object.__setattr__(self, "youngs_modulus", v.positive("youngs_modulus", self.youngs_modulus))
        object.__setattr__(
            self, "poisson_ratio", v.in_range("poisson_ratio", self.poisson_ratio, 0.0, 0.5, hi_open=True)
        )
        object.__setattr__(self, "density", v.positive("density", self.density))

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + nu)) [Pa]."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def plane_strain_modulus(self) -> float:
        """E / (1 - nu^2) [Pa]: the compliance of one body in Hertz theory is its inverse."""
        return self.youngs_modulus / (1.0 - self.poisson_ratio**2)


GRANITE = Stone()


def _times(name, t):
    """Finite times >= 0 [s] as an array (G and J are defined from the load's start on)."""
    a = v.finite_array(name, t)
    if a.size and not a.min() >= 0.0:
        raise ValueError(f"{name} = {a.min():.6g} s is outside the valid range [0, inf) s")
    return a


@dataclass(frozen=True)
class Binder:
    """Generalised Maxwell (Prony series) binder phase, in shear.

    G(t) = G0 [1 - sum_i alpha_i (1 - exp(-t/tau_i))]

    Parameters
    ----------
    shear_modulus_0 : float
        Instantaneous shear modulus G0 [Pa], > 0.
    alphas : sequence of float
        Relaxation strengths alpha_i >= 0 with sum <= 1 (sum = 1: no long-time modulus).
    taus : sequence of float
        Relaxation times tau_i [s], > 0, one per alpha.
    temperature_c, source, placeholder :
        Provenance carried with presets (not used in any formula).
    """

    shear_modulus_0: float
    alphas: tuple = ()
    taus: tuple = ()
    temperature_c: float | None = None
    source: str = ""
    placeholder: bool = False

    def __post_init__(self):
        g0 = v.positive("shear_modulus_0", self.shear_modulus_0)
        try:
            alphas = tuple(float(a) for a in np.atleast_1d(self.alphas))
            taus = tuple(float(t) for t in np.atleast_1d(self.taus))
        except (TypeError, ValueError):
            raise ValueError(f"alphas and taus must be sequences of numbers, "
                             f"got {self.alphas!r}, {self.taus!r}") from None
        if len(alphas) != len(taus):
            raise ValueError(
                f"alphas (length {len(alphas)}) and taus (length {len(taus)}) must have the same length"
            )
        for i, a in enumerate(alphas):
            v.in_range(f"alphas[{i}]", a, 0.0, 1.0)
        for i, t in enumerate(taus):
            v.positive(f"taus[{i}]", t)
        total = math.fsum(alphas)
        if total > 1.0 + 1e-12:
            raise ValueError(f"sum(alphas) = {total:.6g} is outside the valid range [0, 1]")
        object.__setattr__(self, "shear_modulus_0", g0)
        object.__setattr__(self, "alphas", alphas)
        object.__setattr__(self, "taus", taus)

    # --- moduli -------------------------------------------------------------------------------
    @property
    def n_branches(self) -> int:
        return len(self.alphas)

    @property
    def branch_moduli(self) -> np.ndarray:
        """G_i = alpha_i G0 [Pa]."""
        return self.shear_modulus_0 * np.asarray(self.alphas, dtype=float)

    @property
    def long_time_modulus(self) -> float:
        """G_inf = G0 (1 - sum alpha_i) [Pa] (0 when the alphas sum to one)."""
        return max(self.shear_modulus_0 * (1.0 - math.fsum(self.alphas)), 0.0)

    @property
    def viscosity(self) -> float:
        """Long-time viscosity sum_i G_i tau_i [Pa s] of the Maxwell branches."""
        return float(np.dot(self.branch_moduli, self.taus))

    def relaxation_modulus(self, t):
        """G(t) [Pa] for t >= 0 (array-valued)."""
        t = _times("t", t)
        g = np.full(t.shape, self.long_time_modulus)
        for gi, ti in zip(self.branch_moduli, self.taus, strict=True):
            g = g + gi * np.exp(-t / ti)
        return g

    def creep_compliance(self, t):
        """Shear creep compliance J(t) [1/Pa], the inverse of G in the convolution sense.

        J is defined by  integral_0^t G(t - s) dJ(s) = 1  (§11.3). With
        H(s) = G_inf + sum_i G_i s tau_i / (1 + s tau_i):

        * G_inf > 0:  J(t) = 1/G_inf - sum_k exp(-lambda_k t) / (lambda_k H'(-lambda_k)),
          lambda_k the N roots of H(-lambda) = 0, one in each gap of 0 < 1/tau_(1) < 1/tau_(2) ...
        * G_inf = 0:  J grows without bound, J(t) = t/eta + sum_i G_i tau_i^2 / eta^2 - sum_k ...
          (double pole at s = 0, eta = sum G_i tau_i; the remaining N - 1 roots as above).
        """
        t = _times("t", t)
        lam, res = self._creep_poles()
        j = np.zeros(t.shape)
        ginf = self.long_time_modulus
        if ginf > 0.0:
            j += 1.0 / ginf
        else:
            eta = self.viscosity
            gi, ti = self.branch_moduli, np.asarray(self.taus)
            j += t / eta + float(np.dot(gi, ti**2)) / eta**2
        for lk, rk in zip(lam, res, strict=True):
            j = j + rk * np.exp(-lk * t)
        return j

    def _creep_poles(self):
        """Roots lambda_k > 0 of H(-lambda) = 0 and the residues of J at s = -lambda_k."""
        gi = self.branch_moduli
        ti = np.asarray(self.taus)
        keep = gi > 0.0
        gi, ti = gi[keep], ti[keep]
        ginf = self.long_time_modulus
        if gi.size == 0:
            return (), ()

        def h_of(s):
            return ginf + np.sum(gi * s * ti / (1.0 + s * ti))

        def dh_of(s):
            return np.sum(gi * ti / (1.0 + s * ti) ** 2)

        rates = np.unique(1.0 / ti)  # sorted ascending poles of H(-lambda)
        edges = np.concatenate(([0.0], rates))
        lams, res = [], []
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            # H(-lambda) runs from H(-a) to -inf on (a, b); one root if it starts positive.
            f = lambda lam: h_of(-lam)  # noqa: E731
            lo = a + 1e-12 * (b - a) if a > 0 else 0.0
            hi = b - 1e-12 * (b - a)
            if ginf == 0.0 and a == 0.0:
                continue  # the root at lambda = 0 is the double pole handled in closed form
            if f(lo) <= 0.0 or f(hi) >= 0.0:
                continue
            lam = brentq(f, lo, hi, xtol=1e-14 * b, rtol=4 * np.finfo(float).eps, maxiter=500)
            lams.append(lam)
            s = -lam
            if ginf > 0.0:
                res.append(-1.0 / (lam * dh_of(s)))
            else:
                # J(s) = 1 / (s^2 K(s)), K(s) = H(s)/s; residue at a simple root of K
                k_prime = np.sum(-gi * ti**2 / (1.0 + s * ti) ** 2)
                res.append(1.0 / (s**2 * k_prime))
        return tuple(lams), tuple(res)

    # --- derived binders --------------------------------------------------------------------
    def scaled(self, binder_volume_fraction: float) -> Binder:
        """The binder with every alpha_i multiplied by phi_b (paper): G_inf = G0 (1 - phi_b sum alpha)."""
        phi = v.in_range("binder_volume_fraction", binder_volume_fraction, 0.0, 1.0)
        return Binder(
            self.shear_modulus_0,
            tuple(phi * a for a in self.alphas),
            self.taus,
            temperature_c=self.temperature_c,
            source=f"{self.source} [alphas scaled by phi_b = {phi:g}]".strip(),
            placeholder=self.placeholder,
        )

    @classmethod
    def from_burgers(cls, maxwell_modulus, maxwell_viscosity, kelvin_modulus, kelvin_viscosity,
                     *, kind: str = "young", **provenance) -> Binder:
        """Exact conversion of a Burgers model to a 2-term Prony series (§7.3).

        The Burgers relaxation modulus is E(t) = c1 exp(-r1 t) + c2 exp(-r2 t) with
        p1 = eta_m/E_m + eta_m/E_k + eta_k/E_k, p2 = eta_m eta_k/(E_m E_k),
        q1 = eta_m, q2 = eta_m eta_k / E_k, A = sqrt(p1^2 - 4 p2),
        r1,2 = (p1 -+ A)/(2 p2), c1 = (q1 - q2 r1)/A, c2 = -(q1 - q2 r2)/A, c1 + c2 = E_m.

        ``kind="young"``: the parameters are uniaxial (Young-type), G = E/3 (incompressible);
        ``kind="shear"``: they are already shear quantities. The result has sum alpha = 1
        (no long-time modulus); scale it with ``scaled(phi_b)``.
        """
        em = v.positive("maxwell_modulus", maxwell_modulus)
        eta_m = v.positive("maxwell_viscosity", maxwell_viscosity)
        ek = v.positive("kelvin_modulus", kelvin_modulus)
        eta_k = v.positive("kelvin_viscosity", kelvin_viscosity)
        v.choice("kind", kind, ("young", "shear"))
        p1 = eta_m / em + eta_m / ek + eta_k / ek
        p2 = eta_m * eta_k / (em * ek)
        q1 = eta_m
        q2 = eta_m * eta_k / ek
        a = math.sqrt(p1 * p1 - 4.0 * p2)
        r1 = 2.0 / (p1 + a)  # = (p1 - A)/(2 p2), written without cancellation
        r2 = (p1 + a) / (2.0 * p2)
        c1 = (q1 - q2 * r1) / a
        c2 = -(q1 - q2 * r2) / a
        factor = 1.0 / 3.0 if kind == "young" else 1.0
        g0 = factor * (c1 + c2)
        total = c1 + c2
        # fast branch first (ascending tau), as in the presets
        return cls(g0, (c2 / total, c1 / total), (1.0 / r2, 1.0 / r1), **provenance)

    # --- presets ------------------------------------------------------------------------------
    @classmethod
    def at_temperature(cls, temperature_c: float, *, interpolate: bool = False) -> Binder:
        """The PLACEHOLDER preset at ``temperature_c`` [°C].

        Tabulated temperatures are returned as stored. Any other temperature raises unless
        ``interpolate=True``: between two tabulated temperatures log G0, the alphas and log tau_i
        are then interpolated linearly in temperature; up to ``SHIFT_MARGIN_C`` beyond either end
        of the table the end set is shifted by time-temperature superposition
        (``shifted_to``, Arrhenius factors fitted through the table's two end sets:
        ``arrhenius_shift``). Beyond that it always raises.
        """
        temp = v.real("temperature_c", temperature_c)
        table = binder_presets()
        temps = sorted(table)
        if temp in table:
            return table[temp]
        lo, hi = temps[0], temps[-1]
        if not lo - SHIFT_MARGIN_C <= temp <= hi + SHIFT_MARGIN_C:
            raise ValueError(
                f"temperature_c = {temp:g} is outside the valid range [{lo - SHIFT_MARGIN_C:g}, "
                f"{hi + SHIFT_MARGIN_C:g}] °C (the binder table {temps} and {SHIFT_MARGIN_C:g} °C beyond "
                "it by the Arrhenius shift, PLACEHOLDER)"
            )
        if not interpolate:
            raise ValueError(
                f"temperature_c = {temp:g} is not tabulated (tabulated: {temps}); "
                "pass interpolate=True to interpolate between the neighbouring sets (or shift the "
                "nearest end set beyond the table)"
            )
        if temp < lo or temp > hi:
            return table[lo if temp < lo else hi].shifted_to(temp)
        k = int(np.searchsorted(temps, temp))
        a, b = table[temps[k - 1]], table[temps[k]]
        if a.n_branches != b.n_branches:
            raise ValueError("cannot interpolate between sets with different numbers of branches")
        w = (temp - temps[k - 1]) / (temps[k] - temps[k - 1])
        g0 = math.exp((1 - w) * math.log(a.shear_modulus_0) + w * math.log(b.shear_modulus_0))
        alphas = tuple((1 - w) * x + w * y for x, y in zip(a.alphas, b.alphas, strict=True))
        taus = tuple(math.exp((1 - w) * math.log(x) + w * math.log(y))
                     for x, y in zip(a.taus, b.taus, strict=True))
        return cls(g0, alphas, taus, temperature_c=temp,
                   source=f"interpolated between {temps[k-1]:g} and {temps[k]:g} C; {a.source}",
                   placeholder=a.placeholder or b.placeholder)

    def shifted_to(self, temperature_c: float) -> Binder:
        """This set (at its ``temperature_c``) moved to another temperature by time-temperature
        superposition with a vertical shift (a thermorheologically simple binder):

            tau_i(T) = a_T tau_i(T_s),  G0(T) = b_T G0(T_s),  alphas unchanged,
            ln a_T = A_a (1/T - 1/T_s),  ln b_T = A_b (1/T - 1/T_s)   (T in K, Arrhenius),

        with A_a and A_b of ``arrhenius_shift`` (PLACEHOLDER: fitted through the two PLACEHOLDER
        sets). Any temperature is computed; ``at_temperature`` limits the range."""
        if self.temperature_c is None:
            raise ValueError("shifted_to needs a set with its temperature_c (a preset)")
        temp = v.real("temperature_c", temperature_c)
        a_a, a_b = arrhenius_shift()
        dx = 1.0 / (temp + 273.15) - 1.0 / (self.temperature_c + 273.15)
        a_t, b_t = math.exp(a_a * dx), math.exp(a_b * dx)
        return Binder(self.shear_modulus_0 * b_t, self.alphas, tuple(t * a_t for t in self.taus),
                      temperature_c=temp,
                      source=f"shifted from {self.temperature_c:g} C (Arrhenius a_T = {a_t:.4g}, b_T = "
                             f"{b_t:.4g}, PLACEHOLDER fit through the two sets); {self.source}",
                      placeholder=True)


#: how far beyond the binder table ``Binder.at_temperature(..., interpolate=True)`` shifts its end
#: sets (PLACEHOLDER: an Arrhenius fit through two PLACEHOLDER sets, not validated beyond them)
SHIFT_MARGIN_C = 20.0


@cache
def arrhenius_shift() -> tuple[float, float]:
    """(A_a, A_b) [K] of ``Binder.shifted_to``, fitted through the table's lowest and highest
    sets: A_a = ln(a) / (1/T_lo - 1/T_hi) with ln a the mean over the branches of
    ln(tau_i,lo / tau_i,hi) (one time shift for all branches: the sets are not exact shifts of
    each other, their branches' ratios differ by 4 %), A_b the same with G0,lo / G0,hi.
    With the PLACEHOLDER sets: a = 3.07 and b = 2.99 from 150 to 130 °C, A_a R = 79.5 kJ/mol
    (an apparent activation energy of the order reported for bitumen flow at mixing
    temperatures)."""
    table = binder_presets()
    temps = sorted(table)
    lo, hi = table[temps[0]], table[temps[-1]]
    dx = 1.0 / (temps[0] + 273.15) - 1.0 / (temps[-1] + 273.15)
    ln_a = float(np.mean([math.log(x / y) for x, y in zip(lo.taus, hi.taus, strict=True)]))
    ln_b = math.log(lo.shear_modulus_0 / hi.shear_modulus_0)
    return ln_a / dx, ln_b / dx


def _data_file(*parts: str) -> Path:
    """A data table: inside the installed package, or in the source tree's top-level data/."""
    here = Path(__file__).resolve().parent
    for base in (here / "data", here.parent / "data"):
        p = base.joinpath(*parts)
        if p.is_file():
            return p
    raise FileNotFoundError(f"data file {'/'.join(parts)} not found next to the package")


@cache
def binder_presets() -> dict[float, Binder]:
    """Binder sets per temperature [°C] from ``data/binders/placeholder_binders.json``."""
    raw = json.loads(_data_file("binders", "placeholder_binders.json").read_text())
    out = {}
    for s in raw["sets"]:
        out[float(s["temperature_c"])] = Binder(
            s["shear_modulus_0"], tuple(s["alphas"]), tuple(s["taus"]),
            temperature_c=float(s["temperature_c"]), source=raw["source"],
            placeholder=bool(raw.get("placeholder", False)),
        )
    return out
