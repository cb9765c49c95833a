"""The contact table against a dictionary of pairs (the obvious, independent bookkeeping)."""

import numpy as np
import pytest

from dem_asphalt.engine import ContactTable


def _rows(k):
    # a law's declaration: a spring (3 per contact, fresh 0) and a bond flag (fresh 1)
    return {"xi": np.zeros((k, 3)), "bonded": np.ones(k, dtype=np.uint8)}


def _random_pairs(rng, n, m):
    i = rng.integers(0, n, 3 * m)
    j = rng.integers(0, n, 3 * m)
    keep = i < j
    p = np.unique(np.stack([i[keep], j[keep]], axis=1), axis=0)[:m]
    return p.astype(np.int64)                      # np.unique sorts by (i, j)


def test_rebuild_keeps_the_rows_of_persisting_pairs_and_gives_new_pairs_fresh_rows(rng):
    n = 60
    table = ContactTable(n, _rows)
    ref = {}                                       # (i, j) -> (xi row, bonded)
    for _ in range(6):
        new = _random_pairs(rng, n, 150)
        table.rebuild(new)
        ref = {k: ref[k] if k in ref else (np.zeros(3), 1) for k in map(tuple, new)}
        for c, key in enumerate(map(tuple, table.pairs)):
            np.testing.assert_array_equal(table["xi"][c], ref[key][0])
            assert table["bonded"][c] == ref[key][1]
        # the "law" changes every row's state; the reference follows
        table["xi"][:] = rng.normal(size=table["xi"].shape)
        table["bonded"][:] = rng.integers(0, 2, len(table))
        ref = {key: (table["xi"][c].copy(), int(table["bonded"][c]))
               for c, key in enumerate(map(tuple, table.pairs))}
    np.testing.assert_array_equal(table.pairs, new)


def test_rebuild_reports_how_many_pairs_kept_their_rows(rng):
    table = ContactTable(10, _rows)
    assert table.rebuild(np.array([[0, 1], [0, 2], [3, 4]])) == 0
    assert table.rebuild(np.array([[0, 2], [1, 2], [3, 4], [5, 9]])) == 2


def test_per_particle_lists_are_every_pair_of_the_particle_in_ascending_order(rng):
    n = 40
    table = ContactTable(n, _rows)
    table.rebuild(_random_pairs(rng, n, 120))
    for p in range(n):
        second = list(table.col_pair[table.col_ptr[p]:table.col_ptr[p + 1]])
        first = list(range(table.row_ptr[p], table.row_ptr[p + 1]))
        assert second == [c for c, (i, j) in enumerate(table.pairs) if j == p]
        assert first == [c for c, (i, j) in enumerate(table.pairs) if i == p]
        # together: every pair of p in ascending pair order, the order of the force sums
        assert second + first == [c for c, (i, j) in enumerate(table.pairs) if p in (i, j)]


def test_restore_checks_its_input():
    table = ContactTable(5, _rows)
    pairs = np.array([[0, 1], [2, 3]])
    with pytest.raises(ValueError, match="missing"):
        table.restore(pairs, {"xi": np.zeros((2, 3))})
    with pytest.raises(ValueError, match="rows"):
        table.restore(pairs, {"xi": np.zeros((3, 3)), "bonded": np.ones(2, dtype=np.uint8)})
    with pytest.raises(ValueError, match="not a row"):
        table.restore(pairs, {"xi": np.zeros((2, 3)), "bonded": np.ones(2), "extra": np.zeros(2)})
    table.restore(pairs, {"xi": np.ones((2, 3)), "bonded": np.zeros(2, dtype=np.uint8)})
    assert len(table) == 2 and table["xi"][1, 2] == 1.0
