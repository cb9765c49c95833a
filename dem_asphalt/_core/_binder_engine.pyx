# cython: boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""Compiled time stepping with the binder-film law (the paper's model) for pairs and plane walls.

The same velocity-Verlet structure as _hertz_mindlin.pyx (shared in _verlet.pxi); the contact law
is contact_step of _binder_film_law.pxi, fed per pair with
  h = R_i + R_j - |x_i - x_j| (R = stone radius + film thickness: the DEM radii),
  n = (x_i - x_j)/|x_i - x_j|,  ds = [v_i - v_j - (R_i w_i + R_j w_j) x n] dt,
and per particle-wall contact with h = R_i - (x_i - p).n_w. The force on i is F n - T (T is the
stored tangential force along ds). Fracture factors (§6.3): a stone whose row of
frac_normal is the unit plane normal n_f (zero: intact, or its plane is closed) has
psi = max(|n . n_f|^p, psi_min) at each contact of normal n, else psi = 1.
"""

from cpython cimport array
from cython.parallel cimport parallel, prange, threadid

include "_binder_film_law.pxi"
include "_verlet.pxi"

from libc.math cimport INFINITY, acos, cos, fabs, pow, sin

import array

import numpy as np


cdef struct Hist:
    double* q
    double* h
    unsigned char* bonded
    unsigned char* touching
    double* t_inf
    double* t_branch
    double* t_stone
    double* n_prev
    double* out3
    double* ft


cdef struct Frac:
    const double* nf        # the open planes this step's forces use (n, 3)
    double* nf_next         # where the particle loop writes the fractured stones' next state
    const double* plane     # every fractured stone's plane normal, open or closed (NULL: off)
    const double* strength  # sigma_F of each stone
    double p
    double psi_min
    double c_s, c_p, c_w    # normal compliances: one stone, the other stone, the wall
    double eps              # StoneFracture.eps: the confinement tolerance of a fracture direction
    int tangential          # the pairs' n_prev rows hold this step's normals


cdef inline double psi_of(const Frac* F, Py_ssize_t i, double nx, double ny, double nz) noexcept nogil:
    cdef const double* q = &F.nf[3 * i]
    cdef double c
    if q[0] == 0.0 and q[1] == 0.0 and q[2] == 0.0:
        return 1.0
    c = nx * q[0] + ny * q[1] + nz * q[2]
    c = pow(c if c > 0.0 else -c, F.p)
    return c if c > F.psi_min else F.psi_min


cdef inline int binder_contact(const Law* L, const double* g_i, const double* e_i,
                               const Hist* H, Py_ssize_t c, double h, double r_i, double r_j,
                               double psi_i, double psi_j,
                               double nx, double ny, double nz, double vx, double vy, double vz,
                               double dt, double inv_m, double* f6, double* ratio,
                               double spin_n) noexcept nogil:
    """One binder-film contact: f6 = (force on the first body, n x its tangential part).
    spin_n: the mean spin of the two bodies about n [rad/s] (D18: the stored tangential vectors
    turn with it by dt spin_n). g_i: the branch weights G_i phi_i."""
    cdef double rad[2]
    cdef double ps[2]
    cdef double ds[3]
    cdef double nk[3]
    cdef Py_ssize_t nb = L.nb
    cdef int bad
    cdef double fn, tx, ty, tz, kn = 0.0
    cdef Py_ssize_t d
    if not h > 0.0 and H.h[c] == 0.0 and H.n_prev[3 * c] == 0.0 and H.n_prev[3 * c + 1] == 0.0 \
            and H.n_prev[3 * c + 2] == 0.0 and H.bonded[c] == 1:
        # out of contact and already reset: nothing to update (the common case near walls)
        for d in range(6):
            f6[d] = 0.0
        ratio[0] = 0.0
        return 0
    # the twist angle theta = dt spin_n, cos and sin by their series for small angles (the usual
    # case: error below theta^5/120 < 1e-12 for |theta| < 1e-2, no libm call per contact)
    cdef double th = dt * spin_n, th2, ct = 1.0, st = 0.0
    if L.twist and th != 0.0:
        th2 = th * th
        if th2 < 1e-4:
            ct = 1.0 - 0.5 * th2 * (1.0 - th2 / 12.0)
            st = th * (1.0 - th2 / 6.0 * (1.0 - th2 / 20.0))
        else:
            ct = cos(th)
            st = sin(th)
    rad[0] = r_i
    rad[1] = r_j
    ps[0] = psi_i
    ps[1] = psi_j
    ds[0] = vx * dt
    ds[1] = vy * dt
    ds[2] = vz * dt
    nk[0] = nx
    nk[1] = ny
    nk[2] = nz
    bad = contact_step(L, g_i, e_i, h, rad, ps, ds, nk, &H.q[L.nq * c], &H.h[c], &H.bonded[c],
                       &H.touching[c], &H.t_inf[3 * c], &H.t_branch[3 * nb * c], &H.t_stone[3 * c],
                       &H.n_prev[3 * c], &H.out3[3 * c], &H.ft[3 * c], ct, st, &kn)
    fn = H.out3[3 * c]
    tx = -H.ft[3 * c]
    ty = -H.ft[3 * c + 1]
    tz = -H.ft[3 * c + 2]
    f6[0] = fn * nx + tx
    f6[1] = fn * ny + ty
    f6[2] = fn * nz + tz
    f6[3] = ny * tz - nz * ty
    f6[4] = nz * tx - nx * tz
    f6[5] = nx * ty - ny * tx
    # the stable step of the springs in parallel (dt^2 k / m* < 4), k from contact_step
    ratio[0] = dt * dt * kn * inv_m
    if bad:
        ratio[0] = 1e300     # a contact normal that flipped in one step: far too large a step
    return bad


cdef inline void pair_contact(const Law* L, const double* gp, const double* ep,
                              const Hist* H, const Arrays* A, const double* stone_radius,
                              const Frac* F, unsigned char* live, Py_ssize_t c, double dt) noexcept nogil:
    """Pair c's contact step. live[c] = 1 while its rows may differ from their fresh values
    (h > 0 at the last step, or a neck of D19; a separated contact is reset, D4): a pair whose film surfaces are
    apart and whose rows are fresh has nothing to update and is not read beyond its positions."""
    cdef Py_ssize_t i = A.pairs[2 * c], j = A.pairs[2 * c + 1]
    cdef double g[6]
    cdef double rr = A.radius[i] + A.radius[j]
    cdef double dx = A.x[3 * i] - A.x[3 * j], dy = A.x[3 * i + 1] - A.x[3 * j + 1]
    cdef double dz = A.x[3 * i + 2] - A.x[3 * j + 2]
    if not live[c] and dx * dx + dy * dy + dz * dz >= rr * rr:
        return
    cdef double h = pair_geometry(A, i, j, g)
    cdef double spin_n = 0.0
    if h == -1.0:
        g[0] = 1.0
        g[1] = 0.0
        g[2] = 0.0
    elif L.twist:            # the pair's mean spin about n (D18)
        spin_n = 0.5 * (g[0] * (A.w[3 * i] + A.w[3 * j]) + g[1] * (A.w[3 * i + 1] + A.w[3 * j + 1])
                        + g[2] * (A.w[3 * i + 2] + A.w[3 * j + 2]))
    binder_contact(L, gp, ep, H, c, h, stone_radius[i], stone_radius[j],
                   psi_of(F, i, g[0], g[1], g[2]), psi_of(F, j, g[0], g[1], g[2]), g[0], g[1], g[2], g[3],
                   g[4], g[5], dt, A.inv_mass[i] + A.inv_mass[j], &A.pair_out[6 * c],
                   &A.pair_ratio[c], spin_n)
    # h <= 0: the step reset the contact to its fresh rows, or it is a neck (D19, h_prev < 0)
    live[c] = h > 0.0 or H.h[c] < 0.0


cdef inline void add_contact_stress(double* sig, double nx, double ny, double nz,
                                    const double* f) noexcept nogil:
    """sig += -n (x) f, symmetrised (xx, yy, zz, xy, xz, yz): a contact's share of the stone's
    stress up to the factor r_i / V (fracture.particle_stress with the contact point at -r_i n
    and f the force on the stone; n from the other body to the stone, or as in plane_update)."""
    sig[0] -= nx * f[0]
    sig[1] -= ny * f[1]
    sig[2] -= nz * f[2]
    sig[3] -= 0.5 * (nx * f[1] + ny * f[0])
    sig[4] -= 0.5 * (nx * f[2] + nz * f[0])
    sig[5] -= 0.5 * (ny * f[2] + nz * f[1])


cdef inline int has_fracture_direction(const double* sig, double eps) noexcept nogil:
    """1 if the largest principal value of the symmetric sig is >= -eps |smallest| (a direction
    without compression exists: fracture.fracture_plane), by the closed-form eigenvalues of a
    symmetric 3 x 3 matrix; loosened by 1e-12 of their size, so that where numpy's eigh decides
    the other way the kernel stops rather than misses (check_fracture then holds the stone)."""
    cdef double p1 = sig[3] * sig[3] + sig[4] * sig[4] + sig[5] * sig[5]
    cdef double q, p2, p, b00, b11, b22, r, phi, e_max, e_min
    if sig[0] == 0.0 and sig[1] == 0.0 and sig[2] == 0.0 and p1 == 0.0:
        return 0            # an unloaded stone has no preferred plane
    q = (sig[0] + sig[1] + sig[2]) / 3.0
    b00 = sig[0] - q
    b11 = sig[1] - q
    b22 = sig[2] - q
    p2 = b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * p1
    if p2 == 0.0:
        e_max = q
        e_min = q
    else:
        p = sqrt(p2 / 6.0)
        r = (b00 * (b11 * b22 - sig[5] * sig[5]) - sig[3] * (sig[3] * b22 - sig[5] * sig[4])
             + sig[4] * (sig[3] * sig[5] - b11 * sig[4])) / (2.0 * p * p * p)
        r = 1.0 if r > 1.0 else (-1.0 if r < -1.0 else r)
        phi = acos(r) / 3.0
        e_max = q + 2.0 * p * cos(phi)
        e_min = q + 2.0 * p * cos(phi + 2.0 * M_PI / 3.0)
    return e_max >= -eps * fabs(e_min) - 1e-12 * (fabs(e_max) + fabs(e_min))


cdef inline int pair_normal(const Hist* HP, const Arrays* A, const Frac* F, Py_ssize_t c,
                            Py_ssize_t i, double* n) noexcept nogil:
    """n = the unit normal of pair c as this step's forces used it, pointing from the other body
    to stone i; 0 if the pair carries no force. Taken from the contact's rows (the kernel's
    particle loop must not read the other body's position: its thread may have drifted it):
    the stored normal of a tangential run, else the direction of the force (normal only)."""
    cdef const double* f = &A.pair_out[6 * c]
    cdef const double* q = &HP.n_prev[3 * c]
    cdef double fn = HP.out3[3 * c], sg = 1.0 if A.pairs[2 * c] == i else -1.0
    if F.tangential:
        if q[0] == 0.0 and q[1] == 0.0 and q[2] == 0.0:
            return 0
        n[0] = sg * q[0]
        n[1] = sg * q[1]
        n[2] = sg * q[2]
        return 1
    if fn == 0.0:
        return 0
    n[0] = sg * f[0] / fn
    n[1] = sg * f[1] / fn
    n[2] = sg * f[2] / fn
    return 1


cdef inline void stone_stress(const Hist* HP, const Arrays* A, const Frac* F, Py_ssize_t i,
                              double* sig) noexcept nogil:
    """sig (6) = -sum_c n_c (x) f_c over stone i's pair and wall contacts (add_contact_stress;
    n_c from pair_normal, f_c the force on i)."""
    cdef Py_ssize_t k, c, e, a, b, r
    cdef int side
    cdef double n[3]
    cdef double g[6]
    cdef const double* f
    cdef double mf[3]
    for k in range(6):
        sig[k] = 0.0
    for side in range(2):
        if side == 0:
            a, b = A.col_ptr[i], A.col_ptr[i + 1]
        else:
            a, b = A.row_ptr[i], A.row_ptr[i + 1]
        for k in range(a, b):
            c = A.col_pair[k] if side == 0 else k
            f = &A.pair_out[6 * c]
            if (f[0] == 0.0 and f[1] == 0.0 and f[2] == 0.0) or not pair_normal(HP, A, F, c, i, n):
                continue
            if side == 0:        # i is the second body: the force on it is -f
                mf[0] = -f[0]
                mf[1] = -f[1]
                mf[2] = -f[2]
                add_contact_stress(sig, n[0], n[1], n[2], mf)
            else:
                add_contact_stress(sig, n[0], n[1], n[2], f)
    for e in range(A.nw):
        r = A.nw * i + e
        f = &A.wall_pp[3 * r]
        if f[0] == 0.0 and f[1] == 0.0 and f[2] == 0.0:
            continue
        wall_overlap(A, i, e, g)     # (i's own position and the walls: not moved during the loop)
        add_contact_stress(sig, g[0], g[1], g[2], f)


cdef inline int over_strength(const Hist* HP, const Hist* HW, const Arrays* A,
                              const double* stone_radius, const double* lim, const Frac* F,
                              Py_ssize_t i) noexcept nogil:
    """16 if a stone contact of stone i carries F_stone > lim_i R0s^2 (Eq 8, in the rounding of
    fracture.critical_force, so that check_fracture agrees to the last bit; R0s = r_i r_j /
    (r_i + r_j) for a pair, r_i at a wall; lim: sigma_F,i x its recheck factor) after this step's
    forces and the stone has a fracture direction (has_fracture_direction of its stress), else 0:
    the kernel stops exactly where check_fracture will fracture the stone."""
    cdef double ri = stone_radius[i], rj, r0, f
    cdef Py_ssize_t k, c, j, e
    cdef int over = 0
    for c in range(A.row_ptr[i], A.row_ptr[i + 1]):
        f = HP.out3[3 * c + 2]
        if f > 0.0:
            j = A.pairs[2 * c + 1]
            rj = stone_radius[j]
            r0 = ri * rj / (ri + rj)
            if f > lim[i] * (r0 * r0):
                over = 1
                break
    if not over:
        for k in range(A.col_ptr[i], A.col_ptr[i + 1]):
            c = A.col_pair[k]
            f = HP.out3[3 * c + 2]
            if f > 0.0:
                j = A.pairs[2 * c]
                rj = stone_radius[j]
                r0 = ri * rj / (ri + rj)
                if f > lim[i] * (r0 * r0):
                    over = 1
                    break
    if not over:
        for e in range(A.nw):
            if HW.out3[3 * (A.nw * i + e) + 2] > lim[i] * (ri * ri):
                over = 1
                break
    if not over:
        return 0
    cdef double sig[6]
    stone_stress(HP, A, F, i, sig)
    return 16 if has_fracture_direction(sig, F.eps) else 0


cdef inline void plane_update(const Hist* HP, const Hist* HW, const Arrays* A,
                              const double* stone_radius, const Frac* F, Py_ssize_t i) noexcept nogil:
    """§6.3 at every step for a fractured stone i (its plane n_f = F.plane[i]): the plane is open
    if n_f . sigma . n_f >= 0 (sigma: stone_stress of this step's contacts, as
    fracture.particle_stress); an open plane under compression closes only if every stone
    contact's force times the closing gain (c/psi_i + c_o/psi_o) / (c + c_o/psi_o) stays within
    sigma_F R0s^2 (StoneFracture.may_close); a closed one under compression stays closed. Writes
    F.nf_next[i] (the state the next step's forces use): the rule of the periodic check_fracture,
    at every step, so that how often that check runs does not decide how soft a fractured stone
    is."""
    cdef const double* pl = &F.plane[3 * i]
    cdef double* out = &F.nf_next[3 * i]
    cdef const double* cur = &F.nf[3 * i]
    cdef double g[6]
    cdef double sig[6]
    cdef double s, ri = stone_radius[i], rj, r0, fs, psi_i, psi_o, gain
    cdef double n[3]
    cdef double lim = F.strength[i]
    cdef int is_open = cur[0] != 0.0 or cur[1] != 0.0 or cur[2] != 0.0, ok = 1
    cdef Py_ssize_t k, c, j, e, r, a, b
    cdef int side
    stone_stress(HP, A, F, i, sig)
    s = (pl[0] * pl[0] * sig[0] + pl[1] * pl[1] * sig[1] + pl[2] * pl[2] * sig[2]
         + 2.0 * (pl[0] * pl[1] * sig[3] + pl[0] * pl[2] * sig[4] + pl[1] * pl[2] * sig[5]))
    if s < 0.0 and is_open:          # may it close? (StoneFracture.may_close)
        for side in range(2):
            if side == 0:
                a, b = A.col_ptr[i], A.col_ptr[i + 1]
            else:
                a, b = A.row_ptr[i], A.row_ptr[i + 1]
            for k in range(a, b):
                c = A.col_pair[k] if side == 0 else k
                fs = HP.out3[3 * c + 2]
                if not fs > 0.0:
                    continue
                j = A.pairs[2 * c] if side == 0 else A.pairs[2 * c + 1]
                if not pair_normal(HP, A, F, c, i, n):
                    continue
                psi_i = psi_of(F, i, n[0], n[1], n[2])
                psi_o = psi_of(F, j, n[0], n[1], n[2])
                gain = (F.c_s / psi_i + F.c_p / psi_o) / (F.c_s + F.c_p / psi_o)
                rj = stone_radius[j]
                r0 = ri * rj / (ri + rj)
                if fs * gain > lim * (r0 * r0):
                    ok = 0
        for e in range(A.nw):
            r = A.nw * i + e
            fs = HW.out3[3 * r + 2]
            if not fs > 0.0:
                continue
            wall_overlap(A, i, e, g)
            psi_i = psi_of(F, i, g[0], g[1], g[2])
            gain = (F.c_s / psi_i + F.c_w) / (F.c_s + F.c_w)
            if fs * gain > lim * (ri * ri):
                ok = 0
    if s >= 0.0 or (is_open and not ok):        # open (or it may not close yet)
        out[0] = pl[0]
        out[1] = pl[1]
        out[2] = pl[2]
    else:                                         # closed: psi = 1
        out[0] = 0.0
        out[1] = 0.0
        out[2] = 0.0


cdef inline int binder_particle(const Law* L, const double* gp, const double* ep,
                                const Hist* H, const Arrays* A, const double* stone_radius,
                                const Frac* F, Py_ssize_t i, double dt, int drift,
                                double half_skin_sq, const Hist* HP, const double* lim) noexcept nogil:
    cdef double acc[6]
    cdef double g[6]
    cdef double worst = 0.0, h, ri = A.radius[i]
    cdef Py_ssize_t e, d, k
    cdef int over = 0
    cdef double* sc = &A.scratch[7 * i]
    for d in range(6):
        acc[d] = 0.0
    for k in range(A.ncand[i]):
        e = A.cand[A.nw * i + k]
        h = wall_geometry(A, i, e, g)
        binder_contact(L, gp, ep, H, A.nw * i + e, h, stone_radius[i], 0.0,
                       psi_of(F, i, g[0], g[1], g[2]), 1.0, g[0], g[1], g[2],
                       g[3], g[4], g[5], dt, A.inv_mass[i], sc, &sc[6],
                       0.5 * (g[0] * A.w[3 * i] + g[1] * A.w[3 * i + 1] + g[2] * A.w[3 * i + 2])
                       if L.twist else 0.0)
        add_wall_force(A, i, e, sc, ri, acc)
        if sc[6] > worst:
            worst = sc[6]
    if lim != NULL and lim[i] < INFINITY:
        over = over_strength(HP, H, A, stone_radius, lim, F, i)
    if F.plane != NULL and (F.plane[3 * i] != 0.0 or F.plane[3 * i + 1] != 0.0
                            or F.plane[3 * i + 2] != 0.0):
        plane_update(HP, H, A, stone_radius, F, i)
    return over | finish_particle(A, i, dt, drift, half_skin_sq, acc[0], acc[1], acc[2], acc[3], acc[4],
                                  acc[5], worst)


cdef inline int row_fresh(const Hist* H, Py_ssize_t c) noexcept nogil:
    """1 if contact row c is at its fresh value (binder_contact's test for a reset contact)."""
    return (H.h[c] == 0.0 and H.n_prev[3 * c] == 0.0 and H.n_prev[3 * c + 1] == 0.0
            and H.n_prev[3 * c + 2] == 0.0 and H.bonded[c] == 1)


cdef inline void wall_candidates(const Arrays* A, const Hist* H, Py_ssize_t i, double skin,
                                 const unsigned char* moving) noexcept nogil:
    """The walls particle i checks during this call: near_wall, or a row that is not fresh or
    holds a force (it must be updated to be reset)."""
    cdef Py_ssize_t e, r
    cdef int k = 0
    cdef const double* pp
    for e in range(A.nw):
        r = A.nw * i + e
        pp = &A.wall_pp[3 * r]
        if not row_fresh(H, r) or pp[0] != 0.0 or pp[1] != 0.0 or pp[2] != 0.0 \
                or near_wall(A, i, e, skin, moving):
            A.cand[A.nw * i + k] = <int> e
            k += 1
    A.ncand[i] = k


cdef inline void fill_hist(Hist* H, Py_ssize_t rows, Py_ssize_t nb, double[:, ::1] q, double[::1] h,
                           unsigned char[::1] bonded, unsigned char[::1] touching,
                           double[:, ::1] t_inf, double[:, ::1] t_branch, double[:, ::1] t_stone,
                           double[:, ::1] n_prev, double[:, ::1] out3, double[:, ::1] ft,
                           double* dummy, unsigned char* bdummy) noexcept:
    H.q = &q[0, 0] if rows > 0 and nb > 0 else dummy
    H.h = &h[0] if rows > 0 else dummy
    H.bonded = &bonded[0] if rows > 0 else bdummy
    H.touching = &touching[0] if rows > 0 else bdummy
    H.t_inf = &t_inf[0, 0] if rows > 0 else dummy
    H.t_branch = &t_branch[0, 0] if rows > 0 and nb > 0 else dummy
    H.t_stone = &t_stone[0, 0] if rows > 0 else dummy
    H.n_prev = &n_prev[0, 0] if rows > 0 else dummy
    H.out3 = &out3[0, 0] if rows > 0 else dummy
    H.ft = &ft[0, 0] if rows > 0 else dummy


def advance(int n_steps, double dt, const double[::1] pair_params, const double[::1] wall_params,
            const double[::1] g_i, double g_inf, const double[::1] e_i, const double[::1] phi_i,
            double[::1] gravity, double half_skin_sq,
            double[:, ::1] x, double[:, ::1] v, double[:, ::1] w, double[:, ::1] x_ref,
            const double[::1] radius, const double[::1] stone_radius, const double[::1] inv_mass,
            const double[::1] inv_inertia, const double[::1] weight_mass,
            const long[:, ::1] pairs, unsigned char[::1] pair_live, double[:, ::1] pair_out,
            double[::1] pair_ratio,
            const long[::1] row_ptr, const long[::1] col_ptr, const long[::1] col_pair,
            double[:, ::1] wall_point, double[:, ::1] wall_normal,
            const double[:, ::1] wall_gyration, long step0, double t_off,
            double[:, ::1] wall_velocity, const double[:, ::1] wall_shape,
            double[:, ::1] wall_pp, const double[::1] wall_inv_mass, const double[:, ::1] wall_applied,
            double[:, ::1] wall_energy, double[::1] part_ratio,
            double[:, ::1] force, double[:, ::1] torque, double[:, ::1] scratch,
            double[:, ::1] pq, double[::1] ph, unsigned char[::1] pbond, unsigned char[::1] ptouch,
            double[:, ::1] pt_inf, double[:, ::1] pt_branch, double[:, ::1] pt_stone,
            double[:, ::1] pn_prev, double[:, ::1] pout3, double[:, ::1] pft,
            double[:, ::1] wq, double[::1] wh, unsigned char[::1] wbond, unsigned char[::1] wtouch,
            double[:, ::1] wt_inf, double[:, ::1] wt_branch, double[:, ::1] wt_stone,
            double[:, ::1] wn_prev, double[:, ::1] wout3, double[:, ::1] wft,
            double[:, ::1] frac_normal, double frac_p, double psi_min, double frac_eps,
            const double[::1] frac_limit, const double[:, ::1] frac_plane,
            const double[::1] frac_strength, double damping=0.0, int num_threads=1, int tangential=1,
            bint resume=False):
    """Run up to n_steps steps; returns (steps_done, status) as _hertz_mindlin.advance.

    Wall-contact histories are stored per (particle, wall) row k = n_walls * i + e."""
    cdef Py_ssize_t n = x.shape[0], m = pairs.shape[0], nw = wall_point.shape[0]
    cdef Py_ssize_t nb = g_i.shape[0]
    cdef Py_ssize_t i, c, e, d
    cdef Law LP, LW
    cdef Hist HP, HW
    cdef Arrays A
    cdef double dummy[8]
    cdef long ldummy[2]
    cdef signed char cdummy[1]
    cdef unsigned char bdummy[1]
    fill_law(&LP, pair_params, g_inf, nb, tangential)
    fill_law(&LW, wall_params, g_inf, nb, tangential)
    fill_arrays(&A, x, v, w, x_ref, radius, inv_mass, inv_inertia, weight_mass, pairs, pair_out,
                pair_ratio, row_ptr, col_ptr, col_pair, wall_point, wall_normal, wall_velocity,
                wall_gyration, wall_shape, wall_pp, part_ratio, force, torque, scratch, gravity, dummy, ldummy, cdummy)
    A.damping = damping
    fill_hist(&HP, m, nb, pq, ph, pbond, ptouch, pt_inf, pt_branch, pt_stone, pn_prev, pout3, pft,
              dummy, bdummy)
    fill_hist(&HW, n * nw, nb, wq, wh, wbond, wtouch, wt_inf, wt_branch, wt_stone, wn_prev, wout3, wft,
              dummy, bdummy)
    cdef double[::1] weights = array.clone(array.array("d"), nb + 1, False)
    for d in range(nb):      # the branch weights G_i phi_i, once per call
        weights[d] = g_i[d] * phi_i[d]
        LP.g_sum += weights[d]
    LW.g_sum = LP.g_sum
    cdef const double* gp = &weights[0]
    cdef const double* ep = &e_i[0] if nb > 0 else dummy
    cdef const double* srad = &stone_radius[0]
    cdef unsigned char* live_p = &pair_live[0] if m > 0 else bdummy
    cdef const double* lim = &frac_limit[0] if frac_limit.shape[0] > 0 else NULL
    cdef Hist* HPp = &HP
    # the open planes: the pair loop of step s reads buffer s % 2, the particle loop writes the
    # fractured stones' rows of the other (plane_update); both start as frac_normal, which gets
    # the last state back at the end
    cdef double[:, ::1] nf_other = np.array(frac_normal, copy=True)
    cdef Frac F0, F1
    F0.nf = &frac_normal[0, 0]
    F0.nf_next = &nf_other[0, 0]
    F0.plane = &frac_plane[0, 0] if frac_plane.shape[0] > 0 else NULL
    F0.strength = &frac_strength[0] if frac_strength.shape[0] > 0 else NULL
    F0.p = frac_p
    F0.psi_min = psi_min
    F0.eps = frac_eps
    F0.tangential = tangential
    F0.c_s = LP.c_s
    F0.c_p = LP.c_o
    F0.c_w = LW.c_o
    F1 = F0
    F1.nf = &nf_other[0, 0]
    F1.nf_next = &frac_normal[0, 0]
    cdef Frac* Fr
    cdef unsigned char[::1] flags = bytearray(n)
    cdef unsigned char* fl = &flags[0]
    cdef const double* wim = &wall_inv_mass[0] if nw > 0 else dummy
    cdef const double* wap = &wall_applied[0, 0] if nw > 0 else dummy
    cdef double* wen = &wall_energy[0, 0] if nw > 0 else dummy
    cdef Arrays* Ap = &A
    cdef long shared[2]              # steps done, status (as in _hertz_mindlin.advance)
    shared[0] = n_steps
    shared[1] = 0
    cdef long* sh = &shared[0]
    cdef int step, status
    if num_threads < 1:
        num_threads = 1
    cdef double skin = 2.0 * sqrt(half_skin_sq)
    cdef int[::1] cand_rows = array.clone(array.array("i"), n * (nw + 1), False)
    A.ncand = &cand_rows[0]
    A.cand = &cand_rows[n]
    cdef unsigned char[::1] moving_flags = bytearray(nw + 1)
    cdef unsigned char* mv = &moving_flags[0]
    wall_moving(Ap, wim, mv)
    cdef Hist* HWp = &HW
    # one parallel region for all the steps, two barriers a step (the ends of the pair loop and
    # of the particle loop, shared out statically: each thread keeps its pairs and particles from
    # step to step). Thread 0 moves the walls after the particle loop: the force-controlled motion,
    # then the next step's prescribed motion (the pair loop does not read walls; the particle
    # loop reads them after the pair loop's barrier). Every thread reads the same flags after the
    # particle loop's barrier, so all leave at the same step.
    cdef int last = n_steps - 1
    cdef double[::1] turn_rates = array.clone(array.array("d"), 3 * (nw + 1), False)
    A.wall_ndot = &turn_rates[0]
    cdef bint gyrating = False
    for e in range(nw):
        gyrating = gyrating or wall_gyration[e, 0] >= 0.0
    cdef double[::1] turn_power = array.clone(array.array("d"), n * nw if gyrating else 1, False)
    A.wall_power = &turn_power[0]
    A.time = t_off + (step0 + 1) * dt         # the first step's time (the same however a run is chunked)
    with nogil, parallel(num_threads=num_threads):
        for i in prange(n, schedule="static"):
            wall_candidates(Ap, HWp, i, skin, mv)
        if resume:           # the first step has drifted already (the caller rebuilt the list)
            status = 0
            if threadid() == 0:
                wall_turn_rates(Ap)
        else:
            if threadid() == 0:
                move_prescribed_walls(Ap, dt)
            for i in prange(n, schedule="static"):
                fl[i] = kick_drift(Ap, i, dt, half_skin_sq)
            status = step_status(fl, n)
            if status and threadid() == 0:
                sh[0] = 0
                sh[1] = status
        if not status:
            for step in range(n_steps):
                Fr = &F0 if step % 2 == 0 else &F1
                # pair forces
                for c in prange(m, schedule="static"):
                    pair_contact(&LP, gp, ep, &HP, Ap, srad, Fr, live_p, c, dt)
                # walls, gravity, reduction in pair order, the second half kick, and (but in
                # the call's last step) the next step's first half kick and drift
                for i in prange(n, schedule="static"):
                    fl[i] = binder_particle(&LW, gp, ep, &HW, Ap, srad, Fr, i, dt, step < last,
                                            half_skin_sq, HPp, lim)
                status = step_status(fl, n)
                if threadid() == 0:
                    move_force_walls(Ap, n, dt, wim, wap, wen)
                    if step < last:
                        Ap.time = t_off + (step0 + step + 2) * dt   # the same however a run is chunked
                        move_prescribed_walls(Ap, dt)
                    if status:
                        sh[0] = step + 1
                        sh[1] = status
                if status:           # rare: a rebuild (the next step has drifted) or a stop
                    break
    if shared[0] % 2 == 1:
        frac_normal[:, :] = nf_other
    return shared[0], shared[1]
