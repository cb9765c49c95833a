# cython: boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""Cell-list pair search: every pair (i < j) with |x_i - x_j| < r_i + r_j + skin.

``build_pairs`` (the engine's): particles are binned by a counting sort into cubic cells of edge
>= the largest cut-off 2 max(r) + skin; each particle i then looks at the 27 cells around its own
for partners j > i. Two passes over the particles, both parallel (prange): count each particle's
partners, prefix-sum the counts into row offsets, fill and sort each row. Every row is written by
one thread from data no thread changes, so the list is the same for any number of threads, sorted
by (i, j). The oracle it is tested against is
dem_asphalt.engine.neighbours.brute_force_pairs.
"""

from cython.parallel cimport prange
from libc.math cimport floor, sqrt

import numpy as np


cdef struct Grid:
    const double* xr        # (n, 4): x, y, z, r in cell order
    const long* order       # particle index of each cell-ordered slot
    const long* start       # (ncell + 1) first slot of each cell
    const long* cell        # (n, 3) cell coordinates of each particle
    long nx, ny, nz
    double skin


cdef inline long scan_row(const Grid* G, const double* x, const double* r, long i, long* out) noexcept nogil:
    """Partners j > i of particle i (in cell order); written to out unless out is NULL (out must
    have room for every candidate, not only the partners: each is written before it is tested)."""
    cdef long a, b, c, q, q1, cnt = 0
    cdef long ci = G.cell[3 * i], cj = G.cell[3 * i + 1], ck = G.cell[3 * i + 2], cell
    cdef double xi = x[3 * i], yi = x[3 * i + 1], zi = x[3 * i + 2], ri = r[i] + G.skin
    cdef double dx, dy, dz, cut
    # local copies: the compiler cannot keep struct fields in registers across the stores to out
    cdef const double* xr = G.xr
    cdef const long* order = G.order
    cdef const long* start = G.start
    cdef long nx = G.nx, ny = G.ny, nz = G.nz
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
                q = start[cell]
                q1 = start[cell + 1]
                while q < q1 and order[q] <= i:     # a cell lists its particles by ascending i
                    q += 1
                while q < q1:                        # branch-free test: write, count the hits
                    dx = xi - xr[4 * q]
                    dy = yi - xr[4 * q + 1]
                    dz = zi - xr[4 * q + 2]
                    cut = ri + xr[4 * q + 3]
                    if out != NULL:
                        out[cnt] = order[q]
                    cnt += (dx * dx + dy * dy + dz * dz < cut * cut)
                    q += 1
    return cnt


cdef inline void sort_row(long* row, long m) noexcept nogil:
    cdef long k, q, key
    for k in range(1, m):
        key = row[k]
        q = k - 1
        while q >= 0 and row[q] > key:
            row[q + 1] = row[q]
            q -= 1
        row[q + 1] = key


cdef void _scan_blocks(const Grid* G, const double* xp, const double* rp, long n, long T, long cap,
                       long[:, ::1] buf, long[::1] count, long[::1] filled) noexcept:
    """Thread t scans particles [t n / T, (t + 1) n / T) into buf[t]; filled[t] = the entries
    written, or -1 if the block did not fit in cap."""
    cdef long t, i, used, row
    with nogil:
        for t in prange(T, schedule="static", chunksize=1, num_threads=T):
            used = 0
            for i in range(t * n // T, (t + 1) * n // T):
                if used + n > cap:
                    # room check by a bound that is never exceeded: count first, then write
                    row = scan_row(G, xp, rp, i, NULL)
                    if used + row > cap:
                        used = -1
                        break
                row = scan_row(G, xp, rp, i, &buf[t, used])
                sort_row(&buf[t, used], row)
                count[i] = row
                used = used + row
            filled[t] = used


def build_pairs(const double[:, ::1] x, const double[::1] radius, double skin, int num_threads=1):
    """The sorted (m, 2) int64 pairs i < j with |x_i - x_j| < r_i + r_j + skin (see the module
    docstring). The cell grid is coarsened when the particles' bounding box would need more than
    8 n + 1000 cells (a particle far from the rest), which changes the work, not the pairs."""
    cdef Py_ssize_t n = x.shape[0], i, q
    cdef long ncell, c, k
    cdef double rmax = 0.0, edge, lo[3]
    cdef long dims[3]
    cdef Grid G
    if n < 2:
        return np.zeros((0, 2), dtype=np.int64)
    if num_threads < 1:
        num_threads = 1
    xa = np.asarray(x)
    lo_a = xa.min(axis=0)
    span = xa.max(axis=0) - lo_a
    rmax = float(np.max(radius))
    edge = 2.0 * rmax + skin
    # keep the grid at most ~8n cells: a coarser grid is still correct (edge >= every cut-off)
    while np.prod(np.floor(span / edge) + 1) > 8 * n + 1000:
        edge *= 1.5
    for k in range(3):
        lo[k] = lo_a[k]
        dims[k] = <long>floor(span[k] / edge) + 1
    ncell = dims[0] * dims[1] * dims[2]
    cdef long[:, ::1] cell = np.empty((n, 3), dtype=np.int64)
    cdef long[::1] lin = np.empty(n, dtype=np.int64)
    cdef long[::1] start = np.zeros(ncell + 1, dtype=np.int64)
    cdef long[::1] fill = np.empty(ncell, dtype=np.int64)
    cdef long[::1] order = np.empty(n, dtype=np.int64)
    cdef double[:, ::1] xr = np.empty((n, 4))
    with nogil:
        for i in range(n):
            for k in range(3):
                c = <long>floor((x[i, k] - lo[k]) / edge)
                if c >= dims[k]:
                    c = dims[k] - 1
                cell[i, k] = c
            lin[i] = (cell[i, 0] * dims[1] + cell[i, 1]) * dims[2] + cell[i, 2]
            start[lin[i] + 1] += 1
        for c in range(ncell):
            start[c + 1] += start[c]
            fill[c] = start[c]
        for i in range(n):                       # counting sort: ascending i within each cell
            q = fill[lin[i]]
            fill[lin[i]] = q + 1
            order[q] = i
            xr[q, 0] = x[i, 0]
            xr[q, 1] = x[i, 1]
            xr[q, 2] = x[i, 2]
            xr[q, 3] = radius[i]
    G.xr = &xr[0, 0]
    G.order = &order[0]
    G.start = &start[0]
    G.cell = &cell[0, 0]
    G.nx = dims[0]
    G.ny = dims[1]
    G.nz = dims[2]
    G.skin = skin
    cdef const double* xp = &x[0, 0]
    cdef const double* rp = &radius[0]
    # one pass: the particles are split into num_threads contiguous blocks, each scanned by one
    # thread into its own buffer (rows in ascending i); a block that overflows its buffer is
    # scanned again with a larger one. Concatenating the blocks in order gives the sorted list.
    cdef long T = num_threads, cap = 16 * (n // T + 1) + 64
    cdef long[::1] count = np.zeros(n, dtype=np.int64)
    cdef long[::1] filled = np.zeros(T, dtype=np.int64)
    while True:
        buf = np.empty((T, cap), dtype=np.int64)
        _scan_blocks(&G, xp, rp, n, T, cap, buf, count, filled)
        if np.all(np.asarray(filled) >= 0):
            break
        cap *= 2
    m = int(np.sum(filled))
    out = np.empty((m, 2), dtype=np.int64)
    out[:, 0] = np.repeat(np.arange(n, dtype=np.int64), np.asarray(count))
    out[:, 1] = np.concatenate([buf[k, :filled[k]] for k in range(T)])
    return out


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
