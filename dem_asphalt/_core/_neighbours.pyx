# cython: boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""Cell-list pair search: every pair (i < j) with |x_i - x_j| < r_i + r_j + skin.

``build_pairs`` (the engine's): particles are binned by a counting sort into cubic cells of edge
>= the largest cut-off 2 max(r) + skin; each particle i then looks at the 27 cells around its own
for partners j > i (the three cells along z are consecutive in the cell order, so each particle
scans 9 ranges of slots, branch-free). One pass, parallel: the particles are split into contiguous
blocks (8 per thread, handed out dynamically), each block's rows go to its own buffer, each row is sorted, and
the buffers concatenated in block order are the list sorted by (i, j). Every row is written by
one thread from data no thread changes, so the list is the same for any number of threads. The oracle it is tested against is
dem_asphalt.engine.neighbours.brute_force_pairs.
"""

from cython.parallel cimport prange
from libc.math cimport floor
from libc.string cimport memcpy

import numpy as np


cdef struct Grid:
    const double* xr        # (n, 4): x, y, z, r in cell order
    const long* order       # particle index of each cell-ordered slot
    const long* start       # (ncell + 1) first slot of each cell
    const long* cell        # (n, 3) cell coordinates of each particle
    long nx, ny, nz
    double skin


cdef inline long scan_row(const Grid* G, const double* x, const double* r, long i, long* out) noexcept nogil:
    """Partners j > i of particle i (in cell order) written to out, which must have room for every
    candidate (``candidates``), not only the partners: each is written before it is tested."""
    cdef long a, b, q, q1, cnt = 0
    cdef long ci = G.cell[3 * i], cj = G.cell[3 * i + 1], ck = G.cell[3 * i + 2], cell
    cdef double xi = x[3 * i], yi = x[3 * i + 1], zi = x[3 * i + 2], ri = r[i] + G.skin
    cdef double dx, dy, dz, cut
    # local copies: the compiler cannot keep struct fields in registers across the stores to out
    cdef const double* xr = G.xr
    cdef const long* order = G.order
    cdef const long* start = G.start
    cdef long nx = G.nx, ny = G.ny, nz = G.nz
    cdef long c0 = ck - 1 if ck > 0 else 0, c1 = ck + 1 if ck + 1 < nz else nz - 1
    cdef long j
    for a in range(ci - 1, ci + 2):
        if a < 0 or a >= nx:
            continue
        for b in range(cj - 1, cj + 2):
            if b < 0 or b >= ny:
                continue
            # cells (a, b, c0..c1) are consecutive in the cell order: one range of slots
            cell = (a * ny + b) * nz
            q = start[cell + c0]
            q1 = start[cell + c1 + 1]
            while q < q1:                        # branch-free test: write, count the hits
                dx = xi - xr[4 * q]
                dy = yi - xr[4 * q + 1]
                dz = zi - xr[4 * q + 2]
                cut = ri + xr[4 * q + 3]
                j = order[q]
                out[cnt] = j
                cnt += (j > i) & (dx * dx + dy * dy + dz * dz < cut * cut)
                q += 1
    return cnt


cdef inline long candidates(const Grid* G, long i) noexcept nogil:
    """How many slots scan_row looks at for particle i (the 9 ranges' lengths)."""
    cdef long a, b, cell, cnt = 0, ck = G.cell[3 * i + 2]
    cdef long c0 = ck - 1 if ck > 0 else 0, c1 = ck + 1 if ck + 1 < G.nz else G.nz - 1
    for a in range(G.cell[3 * i] - 1, G.cell[3 * i] + 2):
        if a < 0 or a >= G.nx:
            continue
        for b in range(G.cell[3 * i + 1] - 1, G.cell[3 * i + 1] + 2):
            if b < 0 or b >= G.ny:
                continue
            cell = (a * G.ny + b) * G.nz
            cnt += G.start[cell + c1 + 1] - G.start[cell + c0]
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
                       long[:, ::1] buf, long[::1] count, long[::1] filled, int num_threads) noexcept:
    """Block t (of T, handed out dynamically to the threads) scans particles
    [t n / T, (t + 1) n / T) into buf[t]; filled[t] = the entries written, or -1 if the block did
    not fit in cap."""
    cdef long t, i, used, row
    with nogil:
        for t in prange(T, schedule="dynamic", chunksize=1, num_threads=num_threads):
            used = 0
            for i in range(t * n // T, (t + 1) * n // T):
                if used + candidates(G, i) > cap:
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
    cdef double hi[3]
    for k in range(3):
        lo[k] = x[0, k]
        hi[k] = x[0, k]
    with nogil:
        for i in range(n):
            for k in range(3):
                if x[i, k] < lo[k]:
                    lo[k] = x[i, k]
                if x[i, k] > hi[k]:
                    hi[k] = x[i, k]
            if radius[i] > rmax:
                rmax = radius[i]
    edge = 2.0 * rmax + skin
    # keep the grid at most ~8n cells: a coarser grid is still correct (edge >= every cut-off)
    while ((floor((hi[0] - lo[0]) / edge) + 1) * (floor((hi[1] - lo[1]) / edge) + 1)
           * (floor((hi[2] - lo[2]) / edge) + 1)) > 8.0 * n + 1000.0:
        edge *= 1.5
    for k in range(3):
        dims[k] = <long>floor((hi[k] - lo[k]) / edge) + 1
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
                c = <long>((x[i, k] - lo[k]) / edge)      # >= 0: truncation is the floor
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
    # 8 blocks per thread, dealt out dynamically: a dense region does not hold up one thread
    cdef long T = min(8 * num_threads, n), cap = 16 * (n // T + 1) + 64
    cdef long[::1] count = np.zeros(n, dtype=np.int64)
    cdef long[::1] filled = np.zeros(T, dtype=np.int64)
    while True:
        buf = np.empty((T, cap), dtype=np.int64)
        _scan_blocks(&G, xp, rp, n, T, cap, buf, count, filled, num_threads)
        if np.all(np.asarray(filled) >= 0):
            break
        cap *= 2
    cdef long m = 0, t, row, e
    for t in range(T):
        m += filled[t]
    out = np.empty((m, 2), dtype=np.int64)
    cdef long[:, ::1] o = out
    cdef long[:, ::1] bv = buf
    with nogil:
        e = 0
        for t in range(T):
            row = 0
            for i in range(t * n // T, (t + 1) * n // T):
                for q in range(count[i]):
                    o[e, 0] = i
                    o[e, 1] = bv[t, row]
                    row += 1
                    e += 1
    return out


def build_lists(const long[:, ::1] pairs, long[::1] row_ptr, long[::1] col_ptr, long[::1] col_pair):
    """Per-particle pair lists of the sorted list (i < j), the fixed order of the force
    reduction: particle p is first in rows row_ptr[p]:row_ptr[p + 1], and second in the pairs
    col_pair[col_ptr[p]:col_ptr[p + 1]] (ascending; all before its own rows). ptrs: n + 1."""
    cdef Py_ssize_t m = pairs.shape[0], n = row_ptr.shape[0] - 1, c, p, k
    cdef long[::1] fill = np.empty(n + 1, dtype=np.int64)
    with nogil:
        for p in range(n + 1):
            row_ptr[p] = 0
            col_ptr[p] = 0
        for c in range(m):
            row_ptr[pairs[c, 0] + 1] += 1
            col_ptr[pairs[c, 1] + 1] += 1
        for p in range(n):
            row_ptr[p + 1] += row_ptr[p]
            col_ptr[p + 1] += col_ptr[p]
        for p in range(n + 1):
            fill[p] = col_ptr[p]
        for c in range(m):                   # ascending c: each list in ascending pair order
            p = pairs[c, 1]
            k = fill[p]
            col_pair[k] = c
            fill[p] = k + 1


def gather_rows(const unsigned char[:, ::1] src, const long[::1] index, unsigned char[:, ::1] dst,
                int num_threads=1):
    """dst[b] = src[index[b]] for index[b] >= 0 (rows of bytes: any dtype viewed as uint8);
    rows with index[b] < 0 are left as they are. Parallel over rows."""
    cdef Py_ssize_t b, k, nb = index.shape[0], w = dst.shape[1]
    if nb == 0 or w == 0:
        return
    with nogil:
        for b in prange(nb, schedule="static", num_threads=num_threads):
            if index[b] >= 0:
                memcpy(&dst[b, 0], &src[index[b], 0], w)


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
