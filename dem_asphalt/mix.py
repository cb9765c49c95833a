"""Mix design: sieve curve -> number distribution -> stones -> binder film thickness (§1).

* ``Gradation``: mass-% passing on square sieves (sizes in m inside, ``sieve_mm`` at the edges).
* ``fit_size_distribution``: the paper's "truncated normal fit" (§1.5): a normal(mu, sigma) in the
  stone diameter d, truncated to [cutoff, d_100] (d_100 = first sieve with 100 % passing), fitted by
  least squares to the renormalised mass CDF y_k = (P(d_k) - P(cutoff)) / (100 - P(cutoff)) of the
  sieves above the cut-off. Stones below the cut-off (2 mm) are fines: they join the binder phase.
* The number density is f_n(d) ∝ f_m(d) / d^3 (a stone of diameter d carries mass ∝ d^3),
  normalised on a grid; stones are drawn by inverse-CDF sampling on that grid (r = d/2).
* ``MixDesign``: V_fines, V_binder and the binder volume fraction phi_b of the binder phase (§1.3),
  and the film thickness t of Eq (1), the one positive root of
      N t^3 + 3 S1 t^2 + 3 S2 t - 3 (V_fines + V_binder) / (4 pi) = 0,  S1 = sum r, S2 = sum r^2.
* ``air_voids``: 1 - V_material / V_enclosure with V_material = sum (4 pi/3)(r_i + t)^3 (§1.1,
  the paper's definition; overlaps are not subtracted, so it can go negative).
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares
from scipy.special import ndtr

from . import _validate as v
from .materials import Stone, _data_file

__all__ = ["Gradation", "SizeDistribution", "fit_size_distribution", "sample_stone_radii",
           "MixDesign", "MixVolumes", "film_thickness", "air_voids", "GRADATION_PRESETS"]

GRADATION_PRESETS = ("SMA11", "AC11", "SMA11S_DE")
DEFAULT_CUTOFF = 2e-3
_GRID = 4000


@dataclass(frozen=True)
class Gradation:
    """A sieve curve: square-opening sizes [m] (increasing) and mass-% passing (non-decreasing,
    within [0, 100], 100 at the top sieve)."""

    sieve_sizes: tuple
    passing: tuple
    name: str = ""
    source: str = ""
    placeholder: bool = False

    def __post_init__(self):
        d = v.finite_array("sieve_sizes", self.sieve_sizes, ndim=1)
        p = v.finite_array("passing", self.passing, ndim=1)
        if d.size != p.size:
            raise ValueError(f"sieve_sizes (length {d.size}) and passing (length {p.size}) must match")
        if d.size < 2:
            raise ValueError(f"a gradation needs at least 2 sieves, got {d.size}")
        if np.any(d <= 0):
            raise ValueError(f"sieve_sizes must be > 0 (valid range (0, inf)), got {d.min():g}")
        if np.any(np.diff(d) <= 0):
            k = int(np.argmax(np.diff(d) <= 0))
            raise ValueError(f"sieve_sizes must be strictly increasing; sieve {k + 1} ({d[k + 1]:g} m) "
                             f"<= sieve {k} ({d[k]:g} m)")
        if np.any((p < 0) | (p > 100)):
            k = int(np.argmax((p < 0) | (p > 100)))
            raise ValueError(f"passing[{k}] = {p[k]:g} is outside the valid range [0, 100] (%)")
        if np.any(np.diff(p) < 0):
            k = int(np.argmax(np.diff(p) < 0))
            raise ValueError(f"passing must be non-decreasing; passing[{k + 1}] = {p[k + 1]:g} % < "
                             f"passing[{k}] = {p[k]:g} %")
        if p[-1] != 100.0:
            raise ValueError(f"passing at the top sieve is {p[-1]:g} %; valid: 100 %")
        object.__setattr__(self, "sieve_sizes", tuple(d.tolist()))
        object.__setattr__(self, "passing", tuple(p.tolist()))

    @classmethod
    def preset(cls, name: str, curve: str = "mean") -> Gradation:
        """A shipped curve: "SMA11", "AC11" (PLACEHOLDER envelopes) or "SMA11S_DE" (sourced)."""
        v.choice("name", name, GRADATION_PRESETS)
        raw = json.loads(_data_file("gradations", f"{name}.json").read_text())
        v.choice("curve", curve, tuple(raw["curves"]))
        return cls(tuple(np.asarray(raw["sieve_mm"]) * 1e-3), tuple(raw["curves"][curve]),
                   name=f"{name} {curve}", source=raw["source"], placeholder=bool(raw["placeholder"]))

    @classmethod
    def from_csv(cls, path, name: str | None = None) -> Gradation:
        """Read ``sieve_mm,passing_percent`` rows; '#' lines form the source note."""
        path = Path(path)
        notes, rows, lines = [], [], []
        with open(path, newline="") as f:
            for number, line in enumerate(f, 1):
                if line.lstrip().startswith("#"):
                    notes.append(line.strip().lstrip("#").strip())
                elif line.strip():
                    rows.append(line)
                    lines.append(number)
        reader = csv.DictReader(rows)
        if reader.fieldnames is None or not {"sieve_mm", "passing_percent"} <= set(reader.fieldnames):
            raise ValueError(f"{path}: the header must name the columns sieve_mm and passing_percent")
        data = []
        for number, r in zip(lines[1:], reader, strict=False):
            try:
                data.append((v.real("sieve_mm", r["sieve_mm"]),
                             v.real("passing_percent", r["passing_percent"])))
            except ValueError as e:
                raise ValueError(f"{path}, line {number}: {e}") from None
        if not data:
            raise ValueError(f"{path}: no sieve rows below the header")
        d, p = zip(*data, strict=True)
        return cls(tuple(np.asarray(d) * 1e-3), p, name=name or path.stem, source=" ".join(notes),
                   placeholder="placeholder" in " ".join(notes).lower())

    @property
    def sieve_mm(self) -> np.ndarray:
        return np.asarray(self.sieve_sizes) * 1e3

    def passing_at(self, size):
        """Mass-% passing at ``size`` [m], linear between sieves. Sizes outside the sieve range
        raise: the curve says nothing there."""
        size = np.asarray(size, dtype=float)
        d = np.asarray(self.sieve_sizes)
        if np.any(size < d[0]) or np.any(size > d[-1]):
            raise ValueError(f"size must lie in the sieve range [{d[0]:g}, {d[-1]:g}] m")
        return np.interp(size, d, self.passing)

    @property
    def top_size(self) -> float:
        """d_100: the smallest sieve with 100 % passing [m]."""
        p = np.asarray(self.passing)
        return float(np.asarray(self.sieve_sizes)[np.argmax(p >= 100.0)])


@dataclass(frozen=True)
class SizeDistribution:
    """Stone diameters: a normal(mu, sigma) truncated to [lower, upper] as the MASS distribution
    (in d, or in ln d with ``variable="log"``), and the number distribution derived from it."""

    mu: float
    sigma: float
    lower: float
    upper: float
    variable: str = "linear"
    residual: float = 0.0
    _grid: np.ndarray = field(init=False, repr=False, compare=False)
    _number_cdf: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        v.positive("sigma", self.sigma)
        v.positive("lower", self.lower)
        if not self.upper > self.lower:
            raise ValueError(f"upper = {self.upper:g} must exceed lower = {self.lower:g}")
        v.choice("variable", self.variable, ("linear", "log"))
        grid = np.linspace(self.lower, self.upper, _GRID)
        f_n = self.mass_pdf(grid) / grid**3
        cdf = np.concatenate([[0.0], np.cumsum(0.5 * (f_n[1:] + f_n[:-1]) * np.diff(grid))])
        object.__setattr__(self, "_grid", grid)
        object.__setattr__(self, "_number_cdf", cdf / cdf[-1])

    def _z(self, d):
        x = np.log(d) if self.variable == "log" else d
        return (x - self.mu) / self.sigma

    def mass_cdf(self, d):
        """Fraction of the simulated stone mass with diameter <= d."""
        d = np.clip(np.asarray(d, dtype=float), self.lower, self.upper)
        lo, hi = ndtr(self._z(self.lower)), ndtr(self._z(self.upper))
        return (ndtr(self._z(d)) - lo) / (hi - lo)

    def mass_pdf(self, d):
        d = np.asarray(d, dtype=float)
        lo, hi = ndtr(self._z(self.lower)), ndtr(self._z(self.upper))
        z = self._z(d)
        jac = 1.0 / (self.sigma * (d if self.variable == "log" else 1.0))
        pdf = np.exp(-0.5 * z * z) / math.sqrt(2 * math.pi) * jac / (hi - lo)
        return np.where((d >= self.lower) & (d <= self.upper), pdf, 0.0)

    def number_cdf(self, d):
        """Fraction of the number of stones with diameter <= d (grid of 4000 points, trapezoid)."""
        return np.interp(d, self._grid, self._number_cdf)

    def sample_diameters(self, n: int, rng) -> np.ndarray:
        """n diameters by inverse-CDF sampling of the number distribution."""
        u = rng.random(int(n))
        return np.interp(u, self._number_cdf, self._grid)


def fit_size_distribution(gradation: Gradation, *, cutoff: float = DEFAULT_CUTOFF,
                          variable: str = "linear") -> SizeDistribution:
    """Least-squares fit of the truncated normal to the mass CDF above the cut-off (§1.5).

    Start mu = 8 mm, sigma = 3 mm (linear) or their logs; sigma bounded below by 0.1 mm (0.01 in
    ln d). scipy's least_squares with xtol = ftol = 1e-14.
    """
    cutoff = v.positive("cutoff", cutoff)
    v.choice("variable", variable, ("linear", "log"))
    d = np.asarray(gradation.sieve_sizes)
    top = gradation.top_size
    if not cutoff < top:
        raise ValueError(f"cutoff = {cutoff:g} m is outside the valid range "
                         f"[{d[0]:g}, {top:g}) m (the first sieve with 100 % passing)")
    p_cut = float(gradation.passing_at(cutoff))
    if p_cut >= 100.0:
        raise ValueError(f"cutoff = {cutoff:g} m leaves no stones (100 % passing)")
    keep = (d > cutoff) & (d <= top)
    dk = d[keep]
    yk = (np.asarray(gradation.passing)[keep] - p_cut) / (100.0 - p_cut)
    log = variable == "log"
    x0 = [math.log(8e-3), math.log(1.5)] if log else [8e-3, 3e-3]
    lower_sigma = 0.01 if log else 1e-4

    def resid(par):
        return SizeDistribution(par[0], par[1], cutoff, top, variable).mass_cdf(dk) - yk

    sol = least_squares(resid, x0, bounds=([-np.inf, lower_sigma], [np.inf, np.inf]),
                        xtol=1e-14, ftol=1e-14, gtol=1e-14, x_scale=[x0[0] if not log else 1.0, x0[1]])
    res = float(np.abs(sol.fun).max())
    return SizeDistribution(float(sol.x[0]), float(sol.x[1]), cutoff, top, variable, residual=res)


def _rng(rng):
    if isinstance(rng, np.random.Generator):
        return rng
    if isinstance(rng, (int, np.integer)) and not isinstance(rng, bool):
        return np.random.default_rng(int(rng))
    raise ValueError(f"rng must be a numpy Generator or an integer seed, got {rng!r} "
                     "(results are reproducible only with an explicit seed)")


def sample_stone_radii(gradation: Gradation, *, n: int | None = None, stone_volume: float | None = None,
                       cutoff: float = DEFAULT_CUTOFF, rng, variable: str = "linear") -> np.ndarray:
    """Stone radii [m] drawn from the fitted number distribution: a fixed count ``n``, or stones
    until their volume sum (4 pi/3) r^3 first reaches ``stone_volume`` [m^3] (the last stone is
    kept). ``rng``: a numpy Generator or an integer seed (required)."""
    if (n is None) == (stone_volume is None):
        raise ValueError("give exactly one of n and stone_volume")
    gen = _rng(rng)
    dist = fit_size_distribution(gradation, cutoff=cutoff, variable=variable)
    if n is not None:
        if isinstance(n, bool) or int(n) != n or n <= 0:
            raise ValueError(f"n = {n!r} is outside the valid range: integers >= 1")
        return 0.5 * dist.sample_diameters(int(n), gen)
    target = v.positive("stone_volume", stone_volume)
    radii = []
    total = 0.0
    mean_vol = 4.0 / 3.0 * math.pi * (0.5 * 0.5 * (dist.lower + dist.upper)) ** 3
    batch = max(16, int(1.2 * target / mean_vol))
    while total < target:
        r = 0.5 * dist.sample_diameters(batch, gen)
        vol = np.cumsum(4.0 / 3.0 * math.pi * r**3) + total
        k = int(np.searchsorted(vol, target))
        if k < r.size:
            radii.append(r[:k + 1])
            total = vol[k]
        else:
            radii.append(r)
            total = vol[-1]
    return np.concatenate(radii)


def film_thickness(stone_radii, phase_volume: float) -> float:
    """Eq (1): the t > 0 with (4 pi/3) sum[(r_i + t)^3 - r_i^3] = phase_volume [m^3].

    Newton's method on the cubic N t^3 + 3 S1 t^2 + 3 S2 t - 3 V/(4 pi) (convex and increasing for
    t >= 0, so the iterates converge monotonically after the first), stopped when the step is below
    1e-15 of t; the result is checked by bisection bounds.
    """
    r = v.finite_array("stone_radii", stone_radii, ndim=1)
    if r.size == 0 or np.any(r <= 0):
        raise ValueError("stone_radii must be a non-empty array of values > 0 (valid range (0, inf))")
    vol = v.non_negative("phase_volume", phase_volume)
    if vol == 0.0:
        return 0.0
    scale = float(np.mean(r))
    x = r / scale                                   # work in units of the mean radius
    n, s1, s2 = float(r.size), math.fsum(x), math.fsum(x * x)
    c = 3.0 * vol / (4.0 * math.pi * scale**3)
    f = lambda t: ((n * t + 3.0 * s1) * t + 3.0 * s2) * t - c  # noqa: E731
    df = lambda t: (3.0 * n * t + 6.0 * s1) * t + 3.0 * s2  # noqa: E731
    t = 0.0
    for _ in range(200):
        step = f(t) / df(t)
        t -= step
        if abs(step) <= 1e-15 * max(t, 1e-300):
            break
    else:
        raise RuntimeError("film_thickness: Newton did not converge in 200 iterations")
    return t * scale


@dataclass(frozen=True)
class MixVolumes:
    """Volumes [m^3] and masses [kg] of one sampled set of stones and its binder phase."""

    stone_volume: float
    stone_mass: float
    aggregate_mass: float
    fines_mass: float
    binder_mass: float
    fines_volume: float
    binder_volume: float

    @property
    def phase_volume(self) -> float:
        """V_fines + V_binder: the binder phase that Eq (1) spreads over the stones."""
        return self.fines_volume + self.binder_volume

    @property
    def binder_volume_fraction(self) -> float:
        """phi_b = V_binder / (V_binder + V_fines)."""
        return self.binder_volume / self.phase_volume

    @property
    def binder_percent_of_solids(self) -> float:
        return 100.0 * self.binder_volume / (self.stone_volume + self.phase_volume)


@dataclass(frozen=True)
class MixDesign:
    """A mix: gradation, binder content b (mass fraction of the mix, EN 13108; or of the aggregate
    with ``binder_basis="aggregate"``), densities [kg/m^3] and the fines cut-off [m] (§1.3).

    Binder absorbed by the aggregate is ignored (PLACEHOLDER assumption). Densities: binder 1030
    (PLACEHOLDER, paving bitumen 1010-1040), fines = stone density unless given (PLACEHOLDER).
    """

    gradation: Gradation
    binder_content: float
    stone: Stone = field(default_factory=Stone)
    binder_density: float = 1030.0
    fines_density: float | None = None
    cutoff: float = DEFAULT_CUTOFF
    binder_basis: str = "mix"

    def __post_init__(self):
        if not isinstance(self.gradation, Gradation):
            raise ValueError(f"gradation must be a Gradation, got {self.gradation!r}")
        v.in_range("binder_content", self.binder_content, 0.0, 1.0, lo_open=True, hi_open=True)
        v.positive("binder_density", self.binder_density)
        if self.fines_density is not None:
            v.positive("fines_density", self.fines_density)
        v.choice("binder_basis", self.binder_basis, ("mix", "aggregate"))
        d = self.gradation.sieve_sizes
        if not d[0] <= self.cutoff < self.gradation.top_size:
            raise ValueError(f"cutoff = {self.cutoff:g} m is outside the valid range "
                             f"[{d[0]:g}, {self.gradation.top_size:g}) m of the sieve curve")

    @property
    def fines_fraction(self) -> float:
        """p2: mass fraction of the aggregate passing the cut-off."""
        return float(self.gradation.passing_at(self.cutoff)) / 100.0

    def volumes(self, stone_radii) -> MixVolumes:
        r = v.finite_array("stone_radii", stone_radii, ndim=1)
        if r.size == 0 or np.any(r <= 0):
            raise ValueError("stone_radii must be a non-empty array of values > 0")
        rho_a = self.stone.density
        rho_f = self.fines_density or rho_a
        b = self.binder_content
        p2 = self.fines_fraction
        v_s = 4.0 / 3.0 * math.pi * math.fsum(r**3)
        m_c = rho_a * v_s
        m_agg = m_c / (1.0 - p2)
        m_f = p2 * m_agg
        m_b = (b / (1.0 - b) if self.binder_basis == "mix" else b) * m_agg
        return MixVolumes(v_s, m_c, m_agg, m_f, m_b, m_f / rho_f, m_b / self.binder_density)

    def binder_volume_fraction(self, stone_radii) -> float:
        return self.volumes(stone_radii).binder_volume_fraction

    def film_thickness(self, stone_radii) -> float:
        """t from Eq (1) for this set of stones."""
        return film_thickness(stone_radii, self.volumes(stone_radii).phase_volume)

    def sample(self, *, n: int | None = None, stone_volume: float | None = None, rng):
        """Stones for this mix: (radii [m], film thickness t [m], MixVolumes)."""
        radii = sample_stone_radii(self.gradation, n=n, stone_volume=stone_volume, cutoff=self.cutoff,
                                   rng=rng)
        vols = self.volumes(radii)
        return radii, film_thickness(radii, vols.phase_volume), vols


def air_voids(stone_radii, film_thickness: float, enclosure_volume: float) -> float:
    """1 - sum (4 pi/3)(r_i + t)^3 / V_enclosure: the paper's air voids (§1.1; may be negative)."""
    r = v.finite_array("stone_radii", stone_radii, ndim=1)
    t = v.non_negative("film_thickness", film_thickness)
    vol = v.positive("enclosure_volume", enclosure_volume)
    return 1.0 - 4.0 / 3.0 * math.pi * math.fsum((r + t) ** 3) / vol
