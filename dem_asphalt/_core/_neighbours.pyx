# cython: boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""Cell-list pair search: every pair (i < j) with |x_i - x_j| < r_i + r_j + skin.

Particles are binned (in Python) into cubic cells of edge >= the largest cut-off, sorted by cell;
each particle then looks at the 27 cells around its own. Serial and deterministic; the caller
sorts the pairs. The oracle it is tested against is dem_asphalt.engine.neighbours.brute_force_pairs.
"""

from libc.math cimport sqrt


def cell_pairs(const double[:, ::1] x, const double[::1] radius, double skin,
               const long[:, ::1] cell_of, const long[::1] dims, const long[::1] order,
               const long[::1] cell_start, long[:, ::1] out):
    """Fill out (capacity, 2) with the pairs; returns their number, or -1 if out is too small."""
    cdef Py_ssize_t n = x.shape[0], cap = out.shape[0]
    cdef Py_ssize_t i, j, a, b, c, cell, q, count = 0
    cdef long ci, cj, ck, nx = dims[0], ny = dims[1], nz = dims[2]
    cdef double dx, dy, dz, cut
    for i in range(n):
        ci = cell_of[i, 0]
        cj = cell_of[i, 1]
        ck = cell_of[i, 2]
        for a in range(ci - 1, ci + 2):
            if a < 0 or a >= nx:
                continue
            for b in range(cj - 1, cj + 2):
                if b < 0 or b >= ny:
                    continue
                for c in range(ck - 1, ck + 2):
                    if c < 0 or c >= nz:
                        continue
                    cell = (a * ny + b) * nz + c
                    for q in range(cell_start[cell], cell_start[cell + 1]):
                        j = order[q]
                        if j <= i:
                            continue
                        dx = x[i, 0] - x[j, 0]
                        dy = x[i, 1] - x[j, 1]
                        dz = x[i, 2] - x[j, 2]
                        cut = radius[i] + radius[j] + skin
                        if dx * dx + dy * dy + dz * dz < cut * cut:
                            if count >= cap:
                                return -1
                            out[count, 0] = i
                            out[count, 1] = j
                            count += 1
    return count


def sort_pairs_by_row(long[:, ::1] pairs, Py_ssize_t count):
    """Sort the first ``count`` pairs by (i, j) in place; cell_pairs emits them grouped by i in
    ascending order, so only each row's j's need sorting (insertion sort, rows are short)."""
    cdef Py_ssize_t a = 0, b, k, q
    cdef long key
    while a < count:
        b = a
        while b < count and pairs[b, 0] == pairs[a, 0]:
            b += 1
        for k in range(a + 1, b):
            key = pairs[k, 1]
            q = k - 1
            while q >= a and pairs[q, 1] > key:
                pairs[q + 1, 1] = pairs[q, 1]
                q -= 1
            pairs[q + 1, 1] = key
        a = b


def build_csr(const long[:, ::1] pairs, long[::1] ptr, long[::1] csr_pair, signed char[::1] csr_side):
    """Per-particle lists of (pair index, side) in ascending pair order: the fixed order of the
    force reduction. ptr has n + 1 entries."""
    cdef Py_ssize_t m = pairs.shape[0], n = ptr.shape[0] - 1, c, p, k
    cdef long[::1] fill = ptr.copy()
    for p in range(n + 1):
        ptr[p] = 0
    for c in range(m):
        ptr[pairs[c, 0] + 1] += 1
        ptr[pairs[c, 1] + 1] += 1
    for p in range(n):
        ptr[p + 1] += ptr[p]
    for p in range(n + 1):
        fill[p] = ptr[p]
    for c in range(m):
        p = pairs[c, 0]
        k = fill[p]
        csr_pair[k] = c
        csr_side[k] = 0
        fill[p] = k + 1
        p = pairs[c, 1]
        k = fill[p]
        csr_pair[k] = c
        csr_side[k] = 1
        fill[p] = k + 1


def match_pairs(const long[:, ::1] old_pairs, const long[:, ::1] new_pairs, long[::1] index):
    """index[b] = the row of new_pairs[b] in old_pairs, or -1 (both lists sorted by (i, j))."""
    cdef Py_ssize_t a = 0, b = 0, na = old_pairs.shape[0], nb = new_pairs.shape[0]
    for b in range(nb):
        index[b] = -1
    b = 0
    while a < na and b < nb:
        if old_pairs[a, 0] < new_pairs[b, 0] or (old_pairs[a, 0] == new_pairs[b, 0]
                                                 and old_pairs[a, 1] < new_pairs[b, 1]):
            a += 1
        elif old_pairs[a, 0] == new_pairs[b, 0] and old_pairs[a, 1] == new_pairs[b, 1]:
            index[b] = a
            a += 1
            b += 1
        else:
            b += 1
