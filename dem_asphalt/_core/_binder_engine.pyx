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

from libc.math cimport INFINITY, cos, pow, sin

import array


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
    const double* nf
    double p
    double psi_min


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
    cdef double fn, tx, ty, tz, delta, rs, e_star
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
    bad = contact_step(L, g_i, e_i, h, rad, ps, ds, nk, &H.q[nb * c], &H.h[c], &H.bonded[c],
                       &H.touching[c], &H.t_inf[3 * c], &H.t_branch[3 * nb * c], &H.t_stone[3 * c],
                       &H.n_prev[3 * c], &H.out3[3 * c], &H.ft[3 * c], ct, st)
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
    ratio[0] = 0.0
    delta = h - L.gap
    if delta > 0.0:          # the stone contact sets the stable step: k = 2 E* sqrt(R0s delta)
        rs = r_i if L.wall else r_i * r_j / (r_i + r_j)
        e_star = 1.0 / (L.c_s + L.c_o)
        ratio[0] = dt * dt * 2.0 * e_star * sqrt(rs * delta) * inv_m
    if bad:
        ratio[0] = 1e300     # a contact normal that flipped in one step: far too large a step
    return bad


cdef inline void pair_contact(const Law* L, const double* gp, const double* ep,
                              const Hist* H, const Arrays* A, const double* stone_radius,
                              const Frac* F, unsigned char* live, Py_ssize_t c, double dt) noexcept nogil:
    """Pair c's contact step. live[c] = 1 while its rows may differ from their fresh values
    (h > 0 at the last step; a separated contact is reset, D4): a pair whose film surfaces are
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
    live[c] = h > 0.0          # h <= 0: the step reset the contact to its fresh rows


cdef inline int over_strength(const Hist* HP, const Hist* HW, const Arrays* A,
                              const double* stone_radius, const double* lim, Py_ssize_t i) noexcept nogil:
    """16 if a stone contact of stone i carries F_stone > sigma_F,i R0s^2 (Eq 8; R0s = r_i r_j /
    (r_i + r_j) for a pair, r_i at a wall) after this step's forces, else 0 (lim: sigma_F,i)."""
    cdef double ri = stone_radius[i], rj, r0, f
    cdef Py_ssize_t k, c, j, e
    for c in range(A.row_ptr[i], A.row_ptr[i + 1]):
        f = HP.out3[3 * c + 2]
        if f > 0.0:
            j = A.pairs[2 * c + 1]
            rj = stone_radius[j]
            r0 = ri * rj / (ri + rj)
            if f > lim[i] * r0 * r0:
                return 16
    for k in range(A.col_ptr[i], A.col_ptr[i + 1]):
        c = A.col_pair[k]
        f = HP.out3[3 * c + 2]
        if f > 0.0:
            j = A.pairs[2 * c]
            rj = stone_radius[j]
            r0 = ri * rj / (ri + rj)
            if f > lim[i] * r0 * r0:
                return 16
    for e in range(A.nw):
        if HW.out3[3 * (A.nw * i + e) + 2] > lim[i] * ri * ri:
            return 16
    return 0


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
        over = over_strength(HP, H, A, stone_radius, lim, i)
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
            const double[:, ::1] frac_normal, double frac_p, double psi_min,
            const double[::1] frac_limit, double damping=0.0, int num_threads=1, int tangential=1,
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
    cdef const double* gp = &weights[0]
    cdef const double* ep = &e_i[0] if nb > 0 else dummy
    cdef const double* srad = &stone_radius[0]
    cdef unsigned char* live_p = &pair_live[0] if m > 0 else bdummy
    cdef const double* lim = &frac_limit[0] if frac_limit.shape[0] > 0 else NULL
    cdef Hist* HPp = &HP
    cdef Frac F
    F.nf = &frac_normal[0, 0]
    F.p = frac_p
    F.psi_min = psi_min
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
                # pair forces
                for c in prange(m, schedule="static"):
                    pair_contact(&LP, gp, ep, &HP, Ap, srad, &F, live_p, c, dt)
                # walls, gravity, reduction in pair order, the second half kick, and (but in
                # the call's last step) the next step's first half kick and drift
                for i in prange(n, schedule="static"):
                    fl[i] = binder_particle(&LW, gp, ep, &HW, Ap, srad, &F, i, dt, step < last,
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
    return shared[0], shared[1]
