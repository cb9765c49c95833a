# cython: boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""Compiled time stepping for the Hertz-Mindlin law (LIGGGHTS "hertz tangential history").

advance() runs up to n_steps velocity-Verlet steps. A call starts with the first half kick and
drift of every particle (unless it resumes a step that has drifted); then each step
  1. pair forces, one independent result per pair of the Verlet list (prange over pairs),
  2. per particle (prange over particles): its candidate walls, gravity and its pair forces
     summed in a fixed (ascending pair) order, the second half kick, and, but in the call's last
     step, the next step's first half kick and drift (one pass over the particle's data).
One OpenMP parallel region runs all the steps of a call: the loops are shared out statically
(each thread keeps its particles and pairs from step to step, and no thread pool is woken per
loop), thread 0 does the few serial wall updates between barriers. No thread writes another's
data and every sum has a fixed order, so the results are bitwise identical for any number of
threads. The physics is written out in
dem_asphalt/contacts/hertz_mindlin.py (the NumPy reference of one pair).

It returns early (status) when, after a drift, a particle is more than half the skin from its
position of the last neighbour build: before that step's forces, so every force is computed with
a list that holds all contacts (the caller rebuilds and calls again with resume=True, which
starts at the forces of the interrupted step); when a particle drifted more than half the skin
in one step (no list can be trusted then); or when a contact is too stiff for dt
(dt^2 k / m* > 4: explicit integration would diverge) or a state became non-finite.
"""

from cpython cimport array
from cython.parallel cimport parallel, prange, threadid
from libc.math cimport sqrt

import array

cdef struct HM:
    double y_star, g_star, beta, mu, dt
    double c_n, c_t          # -2 sqrt(5/6) beta sqrt(2 Y*) and -2 sqrt(5/6) beta sqrt(8 G*)


cdef inline void contact_force(const HM* p, double delta, double r_eff, double m_eff,
                               double nx, double ny, double nz, double vx, double vy, double vz,
                               double* xi, double* f, double* ratio) noexcept nogil:
    """Force on the first body, f[0:3] = F_n n + F_t, and f[3:6] = n x F_t.

    F_n = k_n delta - g_n v_n, k_n = (4/3) Y* sqrt(R* delta), g_n = -2 sqrt(5/6) beta sqrt(S_n m*),
    S_n = 2 Y* sqrt(R* delta); xi += v_t dt (after rotation into the tangent plane with its
    magnitude kept), F_t = -k_t xi - g_t v_t, k_t = 8 G* sqrt(R* delta), S_t = k_t;
    |F_t| <= mu |F_n| with xi truncated to match (LAMMPS/LIGGGHTS convention).
    Written for few square roots: sqrt(S_n m*) = sqrt(2 Y*) sqrt(a m*) with a = sqrt(R* delta)
    (likewise for k_t); the rotation uses one root of a ratio; the Coulomb test compares squares.
    """
    cdef double a = sqrt(r_eff * delta)
    cdef double s_n = 2.0 * p.y_star * a
    cdef double k_n = 4.0 / 3.0 * p.y_star * a
    cdef double sm = sqrt(a * m_eff)
    cdef double g_n = p.c_n * sm
    cdef double vn = vx * nx + vy * ny + vz * nz
    cdef double f_n = k_n * delta - g_n * vn
    # stability: tangent stiffness dF/d delta = 2 Y* a = s_n
    ratio[0] = p.dt * p.dt * s_n / m_eff
    if p.mu == 0.0:
        # frictionless: no tangential history, no torque (model only what a scene needs)
        f[0] = f_n * nx
        f[1] = f_n * ny
        f[2] = f_n * nz
        f[3] = 0.0
        f[4] = 0.0
        f[5] = 0.0
        return
    cdef double k_t = 8.0 * p.g_star * a
    cdef double g_t = p.c_t * sm
    cdef double tx = vx - vn * nx, ty = vy - vn * ny, tz = vz - vn * nz
    # rotate the history into the current tangent plane, keeping its magnitude
    cdef double mag0 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]
    cdef double xn, mag1, sc
    if mag0 > 0.0:
        xn = xi[0] * nx + xi[1] * ny + xi[2] * nz
        xi[0] -= xn * nx
        xi[1] -= xn * ny
        xi[2] -= xn * nz
        mag1 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]
        if mag1 > 0.0:
            sc = sqrt(mag0 / mag1)
            xi[0] *= sc
            xi[1] *= sc
            xi[2] *= sc
    xi[0] += tx * p.dt
    xi[1] += ty * p.dt
    xi[2] += tz * p.dt
    cdef double fx = -k_t * xi[0] - g_t * tx
    cdef double fy = -k_t * xi[1] - g_t * ty
    cdef double fz = -k_t * xi[2] - g_t * tz
    cdef double fs2 = fx * fx + fy * fy + fz * fz
    cdef double cap = p.mu * (f_n if f_n > 0.0 else -f_n)
    cdef double q, gk
    if fs2 > cap * cap:
        if xi[0] != 0.0 or xi[1] != 0.0 or xi[2] != 0.0:
            q = cap / sqrt(fs2)
            gk = g_t / k_t
            xi[0] = q * (xi[0] + gk * tx) - gk * tx
            xi[1] = q * (xi[1] + gk * ty) - gk * ty
            xi[2] = q * (xi[2] + gk * tz) - gk * tz
            fx *= q
            fy *= q
            fz *= q
        else:
            fx = 0.0
            fy = 0.0
            fz = 0.0
    f[0] = f_n * nx + fx
    f[1] = f_n * ny + fy
    f[2] = f_n * nz + fz
    f[3] = ny * fz - nz * fy
    f[4] = nz * fx - nx * fz
    f[5] = nx * fy - ny * fx


include "_verlet.pxi"


cdef inline void wall_candidates(const Arrays* A, const unsigned char* touch, Py_ssize_t i, double skin,
                                 const unsigned char* moving) noexcept nogil:
    """The walls particle i checks during this call: near_wall, or a row that may be nonzero."""
    cdef Py_ssize_t e
    cdef int k = 0
    for e in range(A.nw):
        if touch[A.nw * i + e] or near_wall(A, i, e, skin, moving):
            A.cand[A.nw * i + k] = <int> e
            k += 1
    A.ncand[i] = k


cdef inline void pair_step(const HM* p, const Arrays* A, double* xi, unsigned char* live,
                           Py_ssize_t c) noexcept nogil:
    """The force record of pair c (pair_out, pair_ratio) and its spring xi; live[c] = 1 while
    those rows may be nonzero (a pair that has not touched since they were zeroed is not read)."""
    cdef Py_ssize_t i = A.pairs[2 * c], j = A.pairs[2 * c + 1], d
    cdef double g[6]
    cdef double ri = A.radius[i], rj = A.radius[j], delta = -1.0
    cdef double dx = A.x[3 * i] - A.x[3 * j], dy = A.x[3 * i + 1] - A.x[3 * j + 1]
    cdef double dz = A.x[3 * i + 2] - A.x[3 * j + 2]
    cdef double* po = &A.pair_out[6 * c]
    cdef double* h = &xi[3 * c]
    if dx * dx + dy * dy + dz * dz < (ri + rj) * (ri + rj):    # most list pairs do not touch
        delta = pair_geometry(A, i, j, g)
    if delta <= 0.0:
        # no contact: zero the record and the spring, unless they are zero already (a pair
        # that has not touched since: most of the list; one byte read, no other traffic)
        if live[c]:
            A.pair_ratio[c] = 0.0
            for d in range(6):
                po[d] = 0.0
            h[0] = 0.0
            h[1] = 0.0
            h[2] = 0.0
            live[c] = 0
        return
    if not live[c]:
        live[c] = 1
    contact_force(p, delta, ri * rj / (ri + rj), 1.0 / (A.inv_mass[i] + A.inv_mass[j]), g[0], g[1],
                  g[2], g[3], g[4], g[5], h, po, &A.pair_ratio[c])


cdef inline int hm_particle(const HM* p, const Arrays* A, double* wall_xi, unsigned char* touch,
                            Py_ssize_t i, double dt, int drift, double half_skin_sq) noexcept nogil:
    """Wall forces of particle i from its candidate walls (wall_candidates), then gravity, pairs
    and the kick (finish_particle).

    touch (n, n_walls) flags the (particle, wall) rows that may be nonzero: a row whose flag is
    clear is zero and is not read (most particles touch no wall: no memory traffic for them)."""
    cdef double acc[6]
    cdef double g[6]
    cdef double worst = 0.0, delta, ri = A.radius[i]
    cdef Py_ssize_t e, d, k
    cdef double* sc = &A.scratch[7 * i]
    cdef double* hx
    cdef double* pw
    for d in range(6):
        acc[d] = 0.0
    for k in range(A.ncand[i]):
        e = A.cand[A.nw * i + k]
        delta = wall_overlap(A, i, e, g)
        hx = &wall_xi[3 * (A.nw * i + e)]
        if delta <= 0.0:
            if touch[A.nw * i + e]:          # a contact that just ended: zero its rows
                pw = &A.wall_pp[3 * (A.nw * i + e)]
                hx[0] = 0.0
                hx[1] = 0.0
                hx[2] = 0.0
                pw[0] = 0.0
                pw[1] = 0.0
                pw[2] = 0.0
                touch[A.nw * i + e] = 0
            continue
        touch[A.nw * i + e] = 1
        wall_contact_velocity(A, i, e, g)
        contact_force(p, delta, ri, 1.0 / A.inv_mass[i], g[0], g[1], g[2], g[3], g[4], g[5], hx, sc,
                      &sc[6])
        add_wall_force(A, i, e, sc, ri, acc)
        if sc[6] > worst:
            worst = sc[6]
    return finish_particle(A, i, dt, drift, half_skin_sq, acc[0], acc[1], acc[2], acc[3], acc[4], acc[5], worst)


def advance(int n_steps, double dt, double[::1] params, double[::1] gravity, double half_skin_sq,
            double[:, ::1] x, double[:, ::1] v, double[:, ::1] w, double[:, ::1] x_ref,
            const double[::1] radius, const double[::1] inv_mass, const double[::1] inv_inertia,
            const double[::1] weight_mass,
            const long[:, ::1] pairs, double[:, ::1] xi, unsigned char[::1] pair_live,
            double[:, ::1] pair_out, double[::1] pair_ratio,
            const long[::1] row_ptr, const long[::1] col_ptr, const long[::1] col_pair,
            double[:, ::1] wall_point, double[:, ::1] wall_normal,
            const double[:, ::1] wall_gyration, long step0, double t_off,
            double[:, ::1] wall_velocity, const double[:, ::1] wall_shape,
            double[:, ::1] wall_pp, const double[::1] wall_inv_mass, const double[:, ::1] wall_applied,
            double[:, ::1] wall_energy, double[:, ::1] wall_xi, unsigned char[:, ::1] wall_touch,
            double[::1] part_ratio,
            double[:, ::1] force, double[:, ::1] torque, double[:, ::1] scratch,
            double damping=0.0, int num_threads=1, bint resume=False):
    """Run up to n_steps steps. Returns (steps_done, status): status 0 = done, 1 = rebuild needed
    (step steps_done has drifted: rebuild, then call with resume=True to run its forces),
    2 = a contact is too stiff for dt (see pair_ratio / part_ratio > 4), 3 = a non-finite state,
    4 = a particle drifted more than half the skin in one step (its contacts can be missed)."""
    cdef Py_ssize_t n = x.shape[0], m = pairs.shape[0], nw = wall_point.shape[0]
    cdef Py_ssize_t i, c, e, d
    cdef HM p
    cdef Arrays A
    cdef double dummy[8]
    cdef long ldummy[2]
    cdef signed char cdummy[1]
    p.y_star = params[0]
    p.g_star = params[1]
    p.beta = params[2]
    p.mu = params[3]
    p.dt = dt
    p.c_n = -1.8257418583505538 * p.beta * sqrt(2.0 * p.y_star)      # 2 sqrt(5/6)
    p.c_t = -1.8257418583505538 * p.beta * sqrt(8.0 * p.g_star)
    fill_arrays(&A, x, v, w, x_ref, radius, inv_mass, inv_inertia, weight_mass, pairs, pair_out,
                pair_ratio, row_ptr, col_ptr, col_pair, wall_point, wall_normal, wall_velocity,
                wall_gyration, wall_shape, wall_pp, part_ratio, force, torque, scratch, gravity, dummy, ldummy, cdummy)
    A.damping = damping
    cdef double* xi_p = &xi[0, 0] if m > 0 else dummy
    cdef unsigned char* live_p = &pair_live[0] if m > 0 else <unsigned char*> cdummy
    cdef double* wxi_p = &wall_xi[0, 0] if nw > 0 else dummy
    cdef unsigned char* touch_p = &wall_touch[0, 0] if nw > 0 else <unsigned char*> cdummy
    cdef unsigned char[::1] flags = bytearray(n)
    cdef unsigned char* fl = &flags[0]
    cdef const double* wim = &wall_inv_mass[0] if nw > 0 else dummy
    cdef const double* wap = &wall_applied[0, 0] if nw > 0 else dummy
    cdef double* wen = &wall_energy[0, 0] if nw > 0 else dummy
    cdef Arrays* Ap = &A
    cdef long shared[2]              # steps done, status (written by thread 0 between barriers)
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
            wall_candidates(Ap, touch_p, i, skin, mv)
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
                    pair_step(&p, Ap, xi_p, live_p, c)
                # walls, gravity, reduction in pair order, the second half kick, and (but in
                # the call's last step) the next step's first half kick and drift
                for i in prange(n, schedule="static"):
                    fl[i] = hm_particle(&p, Ap, wxi_p, touch_p, i, dt, step < last, half_skin_sq)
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
