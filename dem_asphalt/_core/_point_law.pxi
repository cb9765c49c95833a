# The engine step for a law of one kind: a state row of NH numbers per contact (pairs and
# (particle, wall) rows), one force record per pair, no per-stone factors (included, not imported:
# _hertz_mindlin.pyx, _burgers_engine.pyx). The including kernel defines, before it includes
# _verlet.pxi and this file:
#   struct LawParams, cdef enum NH, fill_params(LawParams*, params, dt),
#   pair_length(r_i, r_j): the length the law takes for a pair (a wall contact: r_i), and
#   contact_force(p, overlap, length, m_eff, n (3), v_rel (3), state, f6, ratio): f6 = (force on
#   the first body, n x its tangential part), ratio = dt^2 k / m* of the contact.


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


cdef inline void pair_step(const LawParams* p, const Arrays* A, double* xi, unsigned char* live,
                           Py_ssize_t c) noexcept nogil:
    """The force record of pair c (pair_out, pair_ratio) and its state row xi (NH); live[c] = 1 while
    those rows may be nonzero (a pair that has not touched since they were zeroed is not read)."""
    cdef Py_ssize_t i = A.pairs[2 * c], j = A.pairs[2 * c + 1], d
    cdef double g[6]
    cdef double ri = A.radius[i], rj = A.radius[j], delta = -1.0
    cdef double dx = A.x[3 * i] - A.x[3 * j], dy = A.x[3 * i + 1] - A.x[3 * j + 1]
    cdef double dz = A.x[3 * i + 2] - A.x[3 * j + 2]
    cdef double* po = &A.pair_out[6 * c]
    cdef double* h = &xi[NH * c]
    if dx * dx + dy * dy + dz * dz < (ri + rj) * (ri + rj):    # most list pairs do not touch
        delta = pair_geometry(A, i, j, g)
    if delta <= 0.0:
        # no contact: zero the record and the state, unless they are zero already (a pair
        # that has not touched since: most of the list; one byte read, no other traffic)
        if live[c]:
            A.pair_ratio[c] = 0.0
            for d in range(6):
                po[d] = 0.0
            for d in range(NH):
                h[d] = 0.0
            live[c] = 0
        return
    if not live[c]:
        live[c] = 1
    contact_force(p, delta, pair_length(ri, rj), 1.0 / (A.inv_mass[i] + A.inv_mass[j]), g[0], g[1],
                  g[2], g[3], g[4], g[5], h, po, &A.pair_ratio[c])


cdef inline int law_particle(const LawParams* p, const Arrays* A, double* wall_xi, unsigned char* touch,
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
        hx = &wall_xi[NH * (A.nw * i + e)]
        if delta <= 0.0:
            if touch[A.nw * i + e]:          # a contact that just ended: zero its rows
                pw = &A.wall_pp[3 * (A.nw * i + e)]
                for d in range(NH):
                    hx[d] = 0.0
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
    cdef LawParams p
    cdef Arrays A
    cdef double dummy[8]
    cdef long ldummy[2]
    cdef signed char cdummy[1]
    fill_params(&p, params, dt)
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
                    fl[i] = law_particle(&p, Ap, wxi_p, touch_p, i, dt, step < last, half_skin_sq)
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
