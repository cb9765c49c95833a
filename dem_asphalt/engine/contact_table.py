"""The contact table: the Verlet list's pairs and one row of contact state per pair.

Pairs are (i, j) with i < j, sorted by (i, j). Each law declares the per-pair rows it needs as a
function ``new_rows(k) -> {name: array with k rows}`` giving the state of k contacts that have
never touched (Hertz-Mindlin: the tangential spring xi; binder film: Prony states, bond flags,
tangential branch forces, ...), plus the rows the engine writes every step (the force record).

When the neighbour list is rebuilt, a pair that is in both lists keeps its rows bit for bit
(matched by a linear merge of the two sorted lists); a new pair gets fresh rows. A pair that
leaves the list was farther apart than the skin, so it was not in contact, and the laws reset a
contact's state to its fresh values when it separates (the binder film: D4; Hertz-Mindlin:
the spring): dropping its rows loses nothing. The one exception is a contact that holds state
beyond the skin -- a bonded film stretched into a neck (D19): ``with_live_pairs`` adds every
pair whose ``live`` row is set to the new list, so it keeps its rows until its law ends it.

The table also keeps, for each particle p, its pairs in ascending pair order -- the fixed order
in which the engine sums pair forces, so that the sums do not depend on the number of threads --
in two parts: the pairs (i, p), i < p, where p is second (col_pair[col_ptr[p]:col_ptr[p + 1]],
ascending), then the pairs (p, j) where it is first, the rows row_ptr[p] to row_ptr[p + 1] of the
sorted list itself (every (i, p) with i < p comes before them).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["ContactTable"]


class ContactTable:
    """Sorted pairs (m, 2) int64 and named per-pair arrays (m, ...), carried across rebuilds.

    n_particles: the number of particles (for the per-particle lists); new_rows(k): fresh rows
    for k contacts, one array per name, each with k rows.
    """

    def __init__(self, n_particles: int, new_rows: Callable[[int], dict]):
        self.n_particles = int(n_particles)
        self._new_rows = new_rows
        self.pairs = np.zeros((0, 2), dtype=np.int64)
        self.arrays = {k: np.ascontiguousarray(a) for k, a in new_rows(0).items()}
        self._build_lists()

    def __len__(self) -> int:
        return self.pairs.shape[0]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.arrays[name]

    def __contains__(self, name: str) -> bool:
        return name in self.arrays

    def with_live_pairs(self, new_pairs) -> np.ndarray:
        """``new_pairs`` (sorted) and every pair of this table whose ``live`` row is set that it
        lacks, sorted; new_pairs itself when there are none (the usual case: a live contact is
        within the skin)."""
        if not len(self) or "live" not in self.arrays or not self.arrays["live"].any():
            return new_pairs
        from .._core import _neighbours

        held = np.ascontiguousarray(self.pairs[self.arrays["live"] != 0])
        idx = np.empty(held.shape[0], dtype=np.int64)
        _neighbours.match_pairs(new_pairs, held, idx)
        extra = held[idx < 0]
        if not extra.size:
            return new_pairs
        both = np.concatenate([new_pairs, extra])
        return np.ascontiguousarray(both[np.lexsort((both[:, 1], both[:, 0]))])

    def rebuild(self, new_pairs, num_threads: int = 1) -> int:
        """Replace the pairs by ``new_pairs`` (sorted (i, j), i < j); returns how many pairs
        kept their rows. The rows are copied in parallel (num_threads), bytes as they are."""
        from .._core import _neighbours

        new = np.ascontiguousarray(new_pairs, dtype=np.int64).reshape(-1, 2)
        m = new.shape[0]
        idx = np.empty(m, dtype=np.int64)
        _neighbours.match_pairs(self.pairs, new, idx)
        miss = np.flatnonzero(idx < 0)
        fresh = self._new_rows(miss.size)
        arrays = {}
        for name, a in self.arrays.items():
            out = np.empty((m,) + a.shape[1:], dtype=a.dtype)
            if len(self) and out.size:
                _neighbours.gather_rows(a.reshape(a.shape[0], -1).view(np.uint8), idx,
                                        out.reshape(m, -1).view(np.uint8), int(num_threads))
            out[miss] = fresh[name]
            arrays[name] = out
        self.pairs = new
        self.arrays = arrays
        self._build_lists()
        return m - miss.size

    def restore(self, pairs, arrays: dict) -> None:
        """Set pairs and rows as saved (a checkpoint); every declared array must be given."""
        pairs = np.ascontiguousarray(pairs, dtype=np.int64).reshape(-1, 2)
        missing = set(self.arrays) - set(arrays)
        if missing:
            raise ValueError(f"arrays: missing {sorted(missing)}")
        for name, a in arrays.items():
            if name not in self.arrays:
                raise ValueError(f"arrays: {name!r} is not a row of this table "
                                 f"(valid: {sorted(self.arrays)})")
            if a.shape[0] != pairs.shape[0]:
                raise ValueError(f"arrays[{name!r}] has {a.shape[0]} rows, pairs has {pairs.shape[0]}")
        self.pairs = pairs
        self.arrays = {k: np.ascontiguousarray(a).copy() for k, a in arrays.items()}
        self._build_lists()

    def _build_lists(self):
        from .._core import _neighbours

        m = len(self)
        self.row_ptr = np.zeros(self.n_particles + 1, dtype=np.int64)
        self.col_ptr = np.zeros(self.n_particles + 1, dtype=np.int64)
        self.col_pair = np.zeros(m, dtype=np.int64)
        if m:
            _neighbours.build_lists(self.pairs, self.row_ptr, self.col_ptr, self.col_pair)
