"""Neighbour search: a cell list builds a Verlet list of pairs within r_i + r_j + skin.

The list stays valid while no particle has moved more than skin/2 since it was built (then no
pair can have closed a gap of skin unseen). With the binder-film law the skin must also reach
across the films (D13): use the DEM radii r + t in ``radius``.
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


def verlet_pairs(x, radius, skin: float, num_threads: int = 1) -> np.ndarray:
    """Sorted (m, 2) int64 pairs by a cell list (compiled, parallel over particles), equal to
    ``brute_force_pairs`` for any number of threads."""
    from .._core import _neighbours

    x = np.ascontiguousarray(v.finite_array("x", x, shape=(None, 3)))
    r = np.ascontiguousarray(v.finite_array("radius", radius, shape=(x.shape[0],)))
    skin = v.non_negative("skin", skin)
    return _neighbours.build_pairs(x, r, float(skin), int(num_threads))
