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

__all__ = ["cylinder_air_voids", "top_surface", "pair_stone_r0", "normalised_contact_forces",
           "normalised_wall_forces", "empirical_cdf"]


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
    bare-stone laws: every overlapping pair). Stone-wall contacts: ``normalised_wall_forces``."""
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


def normalised_wall_forces(sim, contacts: str = "all") -> np.ndarray:
    """F / r^2 [Pa] of the compressive particle-wall contacts, ascending (D15's stone-wall part):
    F the normal force of wall k on particle i, the particle's row of the wall forces
    (``sim.walls.pp``, every law writes it) projected on the unit normal from the wall to the
    particle; r the stone radius (R0s of Eq 5 with the wall's radius infinite).

    contacts: "all" — every particle that touches a wall (overlap of its contact radius > 0,
    binder-only ones included); "stone" — only those whose stone touches it (overlap of the
    stone radius > 0, the geometric reading that "stone" of normalised_contact_forces uses)."""
    v.choice("contacts", contacts, ("all", "stone"))
    s = sim.state
    n, nw = s.x.shape[0], len(sim.walls)
    if nw == 0 or n == 0:
        return np.empty(0)
    h, normal = sim.walls.geometry(s.x, s.radius)
    f = np.einsum("ikj,ikj->ik", sim.walls.pp.reshape(n, nw, 3), normal)
    keep = (h > 0.0) & (f > 0.0)
    if contacts == "stone":
        keep &= sim.walls.geometry(s.x, s.stone_radius)[0] > 0.0
    r = np.broadcast_to(s.stone_radius[:, None], h.shape)
    return np.sort(f[keep] / r[keep] ** 2)


def empirical_cdf(values):
    """(sorted values, fraction <= value) for a cumulative distribution plot."""
    x = np.sort(np.asarray(values, dtype=float))
    return x, np.arange(1, x.size + 1) / max(x.size, 1)
