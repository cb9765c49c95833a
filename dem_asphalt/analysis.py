"""Measures of a compacted sample: air voids, uplift, normal contact force distributions.

* air voids (§9.3): Va = 1 - V_material / V_enclosure, V_material = sum (4 pi/3)(r + t)^3
  (stones + binder + fines, Eq 1), V_enclosure = pi D^2/4 H for a cylinder of height H.
* uplift (§9.2): the mean of the k = 10 highest material points z_i + R_i (R = r + t).
* normal contact forces normalised as F / R0s^2 [Pa], R0s = r_i r_j / (r_i + r_j) the stone
  radius of the contact (the quantity Eq 8 compares with the strength sigma_F).
"""

from __future__ import annotations

import math

import numpy as np

from . import _validate as v

__all__ = ["cylinder_air_voids", "top_surface", "pair_stone_r0", "normalised_contact_forces", "empirical_cdf"]


def cylinder_air_voids(material_volume: float, diameter: float, height: float) -> float:
    """1 - V_material / (pi D^2/4 H) (may be negative once films overlap strongly)."""
    vm = v.positive("material_volume", material_volume)
    d = v.positive("diameter", diameter)
    h = v.positive("height", height)
    return 1.0 - vm / (math.pi / 4.0 * d * d * h)


def top_surface(z, radius, k: int = 10) -> float:
    """Mean of the k largest z_i + R_i [m]."""
    top = np.asarray(z, dtype=float) + np.asarray(radius, dtype=float)
    if int(k) != k or not 1 <= k <= top.size:
        raise ValueError(f"k = {k!r} is outside the valid range [1, {top.size}]")
    return float(np.mean(np.sort(top)[-int(k):]))


def pair_stone_r0(sim) -> np.ndarray:
    """R0s = r_i r_j / (r_i + r_j) [m] of every list pair, from the stone radii."""
    rs = sim.state.stone_radius
    i, j = sim.pairs[:, 0], sim.pairs[:, 1]
    return rs[i] * rs[j] / (rs[i] + rs[j])


def normalised_contact_forces(sim, contacts: str = "all") -> np.ndarray:
    """F / R0s^2 [Pa] of the compressive particle-particle contacts, ascending (the total normal
    force of the law: binder and stone parts for the binder film; R0s from the stone radii; D15).

    contacts: "all" — every compressive contact of the list, binder-only ones included (this
    build's default reading); "stone" — only the stone-bearing ones, whose stones touch:
    centre distance d < r_i + r_j of the stone radii (for the binder film: film overlap h > 2t;
    bare-stone laws: every overlapping pair). Stone-wall contacts are counted by neither: the
    engine keeps no per-contact wall force for every law."""
    v.choice("contacts", contacts, ("all", "stone"))
    f = sim.pair_normal_forces()
    r0 = pair_stone_r0(sim)
    keep = f > 0.0
    if contacts == "stone" and keep.any():
        s = sim.state
        i, j = sim.pairs[:, 0], sim.pairs[:, 1]
        d = np.linalg.norm(s.x[i] - s.x[j], axis=1)
        keep &= d < s.stone_radius[i] + s.stone_radius[j]
    return np.sort(f[keep] / r0[keep] ** 2)


def empirical_cdf(values):
    """(sorted values, fraction <= value) for a cumulative distribution plot."""
    x = np.sort(np.asarray(values, dtype=float))
    return x, np.arange(1, x.size + 1) / max(x.size, 1)
