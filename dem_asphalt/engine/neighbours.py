"""Neighbour search: a cell list builds a Verlet list of pairs within r_i + r_j + skin.

The list stays valid while no particle has moved more than skin/2 since it was built (then no
pair can have closed a gap of skin unseen). With the binder-film law the skin must also reach
across the films (PHYSICS D13): use the DEM radii r + t in ``radius``.
"""

from __future__ import annotations

import numpy as np

from .. import _validate as v

__all__ = ["brute_force_pairs", "verlet_pairs"]


def brute_force_pairs(x, radius, skin: float) -> np.ndarray:
    """The O(n^2) oracle: sorted (m, 2) int64 pairs i < j with |x_i - x_j| < r_i + r_j + skin."""
    x = np.asarray(x, dtype=float)
    r = np.asarray(radius, dtype=float)
    d = np.linalg.norm(x[:, None, :] - x[None, :, :], axis=-1)
    i, j = np.nonzero(np.triu(d < (r[:, None] + r[None, :] + skin), k=1))
    return np.stack([i, j], axis=1).astype(np.int64)


def verlet_pairs(x, radius, skin: float) -> np.ndarray:
    """Sorted (m, 2) int64 pairs by a cell list (compiled), equal to ``brute_force_pairs``."""
    from .._core import _neighbours

    x = np.ascontiguousarray(v.finite_array("x", x, shape=(None, 3)))
    r = np.ascontiguousarray(v.finite_array("radius", radius, shape=(x.shape[0],)))
    skin = v.non_negative("skin", skin)
    n = x.shape[0]
    if n < 2:
        return np.zeros((0, 2), dtype=np.int64)
    edge = 2.0 * r.max() + skin
    lo = x.min(axis=0)
    cell_of = np.floor((x - lo) / edge).astype(np.int64)
    dims = cell_of.max(axis=0) + 1
    lin = (cell_of[:, 0] * dims[1] + cell_of[:, 1]) * dims[2] + cell_of[:, 2]
    order = np.argsort(lin, kind="stable").astype(np.int64)
    cell_start = np.zeros(int(np.prod(dims)) + 1, dtype=np.int64)
    np.cumsum(np.bincount(lin, minlength=cell_start.size - 1), out=cell_start[1:])
    cap = 16 * n
    while True:
        out = np.empty((cap, 2), dtype=np.int64)
        count = _neighbours.cell_pairs(x, r, skin, cell_of, dims.astype(np.int64), order, cell_start, out)
        if count >= 0:
            break
        cap *= 2
    _neighbours.sort_pairs_by_row(out, count)
    return out[:count].copy()
