# Velocity-Verlet pieces shared by the engine kernels (included, not imported).
# The array layout is documented in dem_asphalt/engine/simulation.py.

from libc.math cimport cos, isfinite, sin, sqrt


cdef struct Arrays:
    double* x
    double* v
    double* w
    double* x_ref
    const double* radius
    const double* inv_mass
    const double* inv_inertia
    const double* weight_mass
    const long* pairs
    double* pair_out
    double* pair_ratio
    const long* row_ptr      # particle p is the first body of pairs row_ptr[p]:row_ptr[p + 1]
    const long* col_ptr      # and the second of col_pair[col_ptr[p]:col_ptr[p + 1]]
    const long* col_pair
    double* wall_point
    double* wall_normal
    const double* wall_gyration
    double time
    double* wall_velocity
    const double* wall_shape
    double* wall_pp
    double* part_ratio
    double* force
    double* torque
    double* scratch
    const double* gravity
    Py_ssize_t nw
    double damping
    int* ncand               # per particle: how many candidate walls (near_wall) this call
    int* cand                # (n, nw): their indices, the first ncand[i] of row i
    double* wall_ndot        # (nw, 3): dn/dt of gyrating plates at A.time (wall_turn_rates)
    double* wall_power       # (n, nw) if a plate gyrates: (F_i . n)((x_i - p) . dn/dt) of a contact


cdef inline int kick_drift(const Arrays* A, Py_ssize_t i, double dt, double half_skin_sq) noexcept nogil:
    """First half kick and drift of particle i; returns 1 if it is now more than half the skin
    from its position of the last neighbour build (rebuild before this step's forces), 8 if
    this one drift was longer than half the skin (too fast for the list; see step_status)."""
    cdef double half = 0.5 * dt
    cdef Py_ssize_t d
    cdef double s = 0.0, q, step = 0.0, dx
    cdef int flag = 0
    for d in range(3):
        A.v[3 * i + d] += half * A.force[3 * i + d] * A.inv_mass[i]
        A.w[3 * i + d] += half * A.torque[3 * i + d] * A.inv_inertia[i]
        dx = dt * A.v[3 * i + d]
        step += dx * dx
        A.x[3 * i + d] += dx
        q = A.x[3 * i + d] - A.x_ref[3 * i + d]
        s += q * q
    if s > half_skin_sq:
        flag = 1
        if step > half_skin_sq:
            flag = 8
    return flag


cdef inline double pair_geometry(const Arrays* A, Py_ssize_t i, Py_ssize_t j, double* g) noexcept nogil:
    """Overlap R_i + R_j - |x_i - x_j| of a pair; g = (n, v_rel): the unit normal from j to i and
    the relative velocity of the contact points v_i - v_j - (R_i w_i + R_j w_j) x n.
    Coincident centres return -1 (treated as no contact)."""
    cdef double dx = A.x[3 * i] - A.x[3 * j], dy = A.x[3 * i + 1] - A.x[3 * j + 1]
    cdef double dz = A.x[3 * i + 2] - A.x[3 * j + 2]
    cdef double dist = sqrt(dx * dx + dy * dy + dz * dz)
    cdef double ri = A.radius[i], rj = A.radius[j], inv, tx, ty, tz
    cdef double* wi = &A.w[3 * i]
    cdef double* wj = &A.w[3 * j]
    if dist == 0.0:
        return -1.0
    inv = 1.0 / dist
    g[0] = dx * inv
    g[1] = dy * inv
    g[2] = dz * inv
    tx = ri * wi[0] + rj * wj[0]
    ty = ri * wi[1] + rj * wj[1]
    tz = ri * wi[2] + rj * wj[2]
    g[3] = A.v[3 * i] - A.v[3 * j] - (ty * g[2] - tz * g[1])
    g[4] = A.v[3 * i + 1] - A.v[3 * j + 1] - (tz * g[0] - tx * g[2])
    g[5] = A.v[3 * i + 2] - A.v[3 * j + 2] - (tx * g[1] - ty * g[0])
    return ri + rj - dist


cdef inline double wall_geometry(const Arrays* A, Py_ssize_t i, Py_ssize_t e, double* g) noexcept nogil:
    """Overlap of particle i with wall e and g = (n, v_i - v_wall - R_i w_i x n) (wall_overlap,
    then wall_contact_velocity)."""
    cdef double overlap = wall_overlap(A, i, e, g)
    wall_contact_velocity(A, i, e, g)
    return overlap


cdef inline void wall_contact_velocity(const Arrays* A, Py_ssize_t i, Py_ssize_t e, double* g) noexcept nogil:
    """g[3:6] = v_i - v_wall - R_i w_i x n for the normal n = g[0:3]."""
    cdef double ri = A.radius[i]
    cdef double* wv = &A.w[3 * i]
    g[3] = A.v[3 * i] - A.wall_velocity[3 * e] - ri * (wv[1] * g[2] - wv[2] * g[1])
    g[4] = A.v[3 * i + 1] - A.wall_velocity[3 * e + 1] - ri * (wv[2] * g[0] - wv[0] * g[2])
    g[5] = A.v[3 * i + 2] - A.wall_velocity[3 * e + 2] - ri * (wv[0] * g[1] - wv[1] * g[0])


cdef inline double wall_overlap(const Arrays* A, Py_ssize_t i, Py_ssize_t e, double* g) noexcept nogil:
    """Overlap of particle i with wall e and g[0:3] = n (wall_overlap_at at its position)."""
    return wall_overlap_at(A, &A.x[3 * i], A.radius[i], e, g)


cdef inline double wall_overlap_at(const Arrays* A, const double* xp, double ri, Py_ssize_t e,
                                   double* g) noexcept nogil:
    """Overlap of a sphere of radius ri at xp with wall e and g[0:3] = n, the unit normal from the
    wall to the sphere. wall_shape rows (9): (Rc, u1 (3), u2 (3), a1, a2).
    Plane (Rc = 0, a1 = 0): point p, normal n_e:   overlap R_i - (x_i - p).n_e, n = n_e.
    Cylinder, particles inside (Rc > 0): axis through p along the unit a = n_e;
    rho = |(x_i - p) - ((x_i - p).a) a|:  overlap R_i - (Rc - rho), n = -(radial unit vector).
    Rectangle (a1 > 0): centre p, in-plane unit axes u1, u2, half sides a1, a2; the closest point
    q = p + clamp((x_i - p).u1, +-a1) u1 + clamp((x_i - p).u2, +-a2) u2 (faces, edges and corners
    alike): overlap R_i - |x_i - q|, n = (x_i - q)/|x_i - q| (on the face: n_e)."""
    cdef const double* sh = &A.wall_shape[9 * e]
    cdef double rc = sh[0], overlap, ax, ay, az, dx, dy, dz, s, rho, s1, s2
    dx = xp[0] - A.wall_point[3 * e]
    dy = xp[1] - A.wall_point[3 * e + 1]
    dz = xp[2] - A.wall_point[3 * e + 2]
    ax = A.wall_normal[3 * e]
    ay = A.wall_normal[3 * e + 1]
    az = A.wall_normal[3 * e + 2]
    if rc > 0.0:
        s = dx * ax + dy * ay + dz * az
        dx -= s * ax
        dy -= s * ay
        dz -= s * az
        rho = sqrt(dx * dx + dy * dy + dz * dz)
        if rho == 0.0:
            g[0] = 1.0
            g[1] = 0.0
            g[2] = 0.0
            overlap = ri - rc
        else:
            g[0] = -dx / rho
            g[1] = -dy / rho
            g[2] = -dz / rho
            overlap = ri - (rc - rho)
    elif sh[7] > 0.0:
        s1 = dx * sh[1] + dy * sh[2] + dz * sh[3]
        s2 = dx * sh[4] + dy * sh[5] + dz * sh[6]
        s1 = sh[7] if s1 > sh[7] else (-sh[7] if s1 < -sh[7] else s1)
        s2 = sh[8] if s2 > sh[8] else (-sh[8] if s2 < -sh[8] else s2)
        dx -= s1 * sh[1] + s2 * sh[4]
        dy -= s1 * sh[2] + s2 * sh[5]
        dz -= s1 * sh[3] + s2 * sh[6]
        rho = sqrt(dx * dx + dy * dy + dz * dz)
        if rho == 0.0:            # centre on the rectangle itself: push along its normal
            g[0] = ax
            g[1] = ay
            g[2] = az
        else:
            g[0] = dx / rho
            g[1] = dy / rho
            g[2] = dz / rho
        overlap = ri - rho
    else:
        g[0] = ax
        g[1] = ay
        g[2] = az
        overlap = ri - (dx * ax + dy * ay + dz * az)
    return overlap


cdef inline void wall_moving(const Arrays* A, const double* inv_mass, unsigned char* moving) noexcept nogil:
    """moving[e] = 1 if wall e may move during a call: a velocity, a mass (force control) or a
    gyration."""
    cdef Py_ssize_t e
    for e in range(A.nw):
        moving[e] = (inv_mass[e] != 0.0 or A.wall_gyration[4 * e] >= 0.0 or A.wall_velocity[3 * e] != 0.0
                     or A.wall_velocity[3 * e + 1] != 0.0 or A.wall_velocity[3 * e + 2] != 0.0)


cdef inline int near_wall(const Arrays* A, Py_ssize_t i, Py_ssize_t e, double skin,
                          const unsigned char* moving) noexcept nogil:
    """1 if wall e is a candidate of particle i during this call (the Verlet idea for walls): it
    may move, or the gap between it and the particle at its position of the last neighbour build
    (x_ref) is below the skin. Forces are computed only while a particle is within half the skin
    of x_ref (a drift beyond it rebuilds first), so a wall that is no candidate is then at least
    skin/2 away: its contact cannot begin before the next build. The caller also keeps any row whose history is not
    at its fresh value (it must be updated to be reset)."""
    cdef double g[3]
    if moving[e]:
        return 1
    return wall_overlap_at(A, &A.x_ref[3 * i], A.radius[i], e, g) > -skin


cdef inline void add_wall_force(const Arrays* A, Py_ssize_t i, Py_ssize_t e, const double* f6, double ri,
                                double* acc) noexcept nogil:
    """acc (force 3, torque 3) += the contact f6 = (F, n x F_t) of particle i with wall e: torque
    -R (n x F_t); wall_pp keeps F, the force of this wall on the particle (for force-controlled
    walls), and a gyrating plate's contact its turning-power term (move_force_walls), computed
    here at the positions of this step's forces."""
    cdef double* pp = &A.wall_pp[3 * (A.nw * i + e)]
    cdef const double* nd
    cdef double fn
    pp[0] = f6[0]
    pp[1] = f6[1]
    pp[2] = f6[2]
    if A.wall_gyration[4 * e] >= 0.0:
        nd = &A.wall_ndot[3 * e]
        fn = (pp[0] * A.wall_normal[3 * e] + pp[1] * A.wall_normal[3 * e + 1]
              + pp[2] * A.wall_normal[3 * e + 2])
        A.wall_power[A.nw * i + e] = fn * ((A.x[3 * i] - A.wall_point[3 * e]) * nd[0]
                                          + (A.x[3 * i + 1] - A.wall_point[3 * e + 1]) * nd[1])
    acc[0] += f6[0]
    acc[1] += f6[1]
    acc[2] += f6[2]
    acc[3] -= ri * f6[3]
    acc[4] -= ri * f6[4]
    acc[5] -= ri * f6[5]


cdef inline double _sgn(double a) noexcept nogil:
    return 1.0 if a > 0.0 else (-1.0 if a < 0.0 else 0.0)


cdef inline int finish_particle(const Arrays* A, Py_ssize_t i, double dt, int drift, double half_skin_sq,
                                double fx, double fy, double fz, double tx, double ty, double tz,
                                double worst) noexcept nogil:
    """Add gravity and the pair forces of particle i (ascending pair order: fixed) to the wall
    forces (fx, fy, fz) and torques given, store them, kick (the second half kick), and return a
    status bit set: 2 a contact too stiff for dt, 4 a non-finite state. With drift, the next
    step's first half kick and drift follow at once (kick_drift: one pass over the particle's
    data instead of two; the two half kicks are still two additions, as in separate loops), and
    its bits 1 and 8 join the status."""
    cdef double half = 0.5 * dt
    cdef double m = A.weight_mass[i], ri = A.radius[i]
    cdef Py_ssize_t k, c, d
    cdef double* po
    cdef int status = 0
    fx += m * A.gravity[0]
    fy += m * A.gravity[1]
    fz += m * A.gravity[2]
    # ascending pair order: first the pairs (j, i), j < i (-F on the second body), then the
    # pairs (i, j), rows row_ptr[i]... of the list (+F on the first); the torque -r (n x F_t)
    # on both bodies, F_t the tangential force on the first body
    for k in range(A.col_ptr[i], A.col_ptr[i + 1]):
        c = A.col_pair[k]
        po = &A.pair_out[6 * c]
        worst = A.pair_ratio[c] if A.pair_ratio[c] > worst else worst
        fx -= po[0]
        fy -= po[1]
        fz -= po[2]
        tx -= ri * po[3]
        ty -= ri * po[4]
        tz -= ri * po[5]
    for c in range(A.row_ptr[i], A.row_ptr[i + 1]):
        po = &A.pair_out[6 * c]
        worst = A.pair_ratio[c] if A.pair_ratio[c] > worst else worst
        fx += po[0]
        fy += po[1]
        fz += po[2]
        tx -= ri * po[3]
        ty -= ri * po[4]
        tz -= ri * po[5]
    if A.damping > 0.0:
        # local (Cundall) damping for settling: each component loses a share of its magnitude
        # against the motion; off (0) in every physical test
        fx -= A.damping * _sgn(A.v[3 * i]) * (fx if fx > 0.0 else -fx)
        fy -= A.damping * _sgn(A.v[3 * i + 1]) * (fy if fy > 0.0 else -fy)
        fz -= A.damping * _sgn(A.v[3 * i + 2]) * (fz if fz > 0.0 else -fz)
        tx -= A.damping * _sgn(A.w[3 * i]) * (tx if tx > 0.0 else -tx)
        ty -= A.damping * _sgn(A.w[3 * i + 1]) * (ty if ty > 0.0 else -ty)
        tz -= A.damping * _sgn(A.w[3 * i + 2]) * (tz if tz > 0.0 else -tz)
    A.part_ratio[i] = worst
    A.force[3 * i] = fx
    A.force[3 * i + 1] = fy
    A.force[3 * i + 2] = fz
    A.torque[3 * i] = tx
    A.torque[3 * i + 1] = ty
    A.torque[3 * i + 2] = tz
    for d in range(3):
        A.v[3 * i + d] += half * A.force[3 * i + d] * A.inv_mass[i]
        A.w[3 * i + d] += half * A.torque[3 * i + d] * A.inv_inertia[i]
        if not (isfinite(A.x[3 * i + d]) and isfinite(A.v[3 * i + d])):
            status = 4
    if worst > 4.0:
        status = status | 2
    if drift:
        status = status | kick_drift(A, i, dt, half_skin_sq)
    return status


cdef inline void fill_arrays(Arrays* A, double[:, ::1] x, double[:, ::1] v, double[:, ::1] w,
                             double[:, ::1] x_ref, const double[::1] radius,
                             const double[::1] inv_mass, const double[::1] inv_inertia,
                             const double[::1] weight_mass, const long[:, ::1] pairs,
                             double[:, ::1] pair_out, double[::1] pair_ratio,
                             const long[::1] row_ptr, const long[::1] col_ptr,
                             const long[::1] col_pair, double[:, ::1] wall_point,
                             double[:, ::1] wall_normal, double[:, ::1] wall_velocity,
                             const double[:, ::1] wall_gyration, const double[:, ::1] wall_shape, double[:, ::1] wall_pp, double[::1] part_ratio, double[:, ::1] force, double[:, ::1] torque,
                             double[:, ::1] scratch, const double[::1] gravity,
                             double* dummy, long* ldummy, signed char* cdummy) noexcept:
    cdef Py_ssize_t m = pairs.shape[0], nw = wall_point.shape[0]
    A.x = &x[0, 0]
    A.v = &v[0, 0]
    A.w = &w[0, 0]
    A.x_ref = &x_ref[0, 0]
    A.radius = &radius[0]
    A.inv_mass = &inv_mass[0]
    A.inv_inertia = &inv_inertia[0]
    A.weight_mass = &weight_mass[0]
    A.pairs = &pairs[0, 0] if m > 0 else ldummy
    A.pair_out = &pair_out[0, 0] if m > 0 else dummy
    A.pair_ratio = &pair_ratio[0] if m > 0 else dummy
    A.row_ptr = &row_ptr[0]
    A.col_ptr = &col_ptr[0]
    A.col_pair = &col_pair[0] if m > 0 else ldummy
    A.wall_point = &wall_point[0, 0] if nw > 0 else dummy
    A.wall_normal = &wall_normal[0, 0] if nw > 0 else dummy
    A.wall_gyration = &wall_gyration[0, 0] if nw > 0 else dummy
    A.time = 0.0
    A.wall_velocity = &wall_velocity[0, 0] if nw > 0 else dummy
    A.wall_shape = &wall_shape[0, 0] if nw > 0 else dummy
    A.wall_pp = &wall_pp[0, 0] if nw > 0 else dummy
    A.part_ratio = &part_ratio[0]
    A.force = &force[0, 0]
    A.torque = &torque[0, 0]
    A.scratch = &scratch[0, 0]
    A.gravity = &gravity[0]
    A.nw = nw
    A.damping = 0.0
    A.ncand = NULL
    A.cand = NULL
    A.wall_ndot = NULL
    A.wall_power = NULL


cdef inline int step_status(const unsigned char* flags, Py_ssize_t n) noexcept nogil:
    """The most serious status among the particles' bits (finish_particle, kick_drift):
    3 non-finite, 4 a particle drifted more than half the skin in one step, 2 a contact too
    stiff for dt, 5 a stone contact exceeded the stone's strength (check fracture now; 6: and
    rebuild), 1 a particle is more than half the skin from its position of the last build
    (rebuild before the next forces), else 0. Every thread reads the same flags after the
    loop's barrier, so all take the same branch."""
    cdef Py_ssize_t i
    cdef int bits = 0
    for i in range(n):
        bits |= flags[i]
    if bits & 4:
        return 3
    if bits & 8:
        return 4
    if bits & 2:
        return 2
    if bits & 16:            # a stone reached its strength (the binder kernel): 5, or 6 with a rebuild
        return 5 + (bits & 1)
    return bits & 1


cdef inline void move_force_walls(const Arrays* A, Py_ssize_t n, double dt,
                                  const double* inv_mass, const double* applied,
                                  double* energy) noexcept nogil:
    """Walls with a mass: m a = (F_applied + F_particles) . n along their normal n, integrated by
    symplectic Euler (the position follows in the next drift). F_particles is summed over the
    particles in index order (a fixed order). A gyrating plate moves along the vertical (its
    gyration axis), not along its tilted normal.

    Work bookkeeping, every wall that moves: energy rows (F_prev (3), W, P_prev): the wall's force
    on the particles F = sum_i F_i (F_i = wall_pp_i) and W += (F_prev + F)/2 . (v dt), v the
    velocity it moved with in this step's drift (the trapezoidal rule, second order like the
    integrator). A gyrating plate also works by turning: its normal n(t) changes each contact's
    overlap delta_i = R_i - (x_i - p) . n at the rate -(x_i - p) . dn/dt, so the power of its
    normal forces is P = sum_i (F_i . n) (-(x_i - p) . dn/dt) (the terms kept by add_wall_force
    at the positions of the forces), and W += (P_prev + P)/2 dt. (The
    kernels' contact velocity does not include the turning plate's surface velocity, so its
    tangential forces do no turning work: none is counted.)"""
    cdef Py_ssize_t e, i, d
    cdef double fx, fy, fz, an, px, py, pz, vx, vy, vz, power, a
    cdef double mv[3]
    cdef const double* pp
    for e in range(A.nw):
        vx = A.wall_velocity[3 * e]
        vy = A.wall_velocity[3 * e + 1]
        vz = A.wall_velocity[3 * e + 2]
        a = A.wall_gyration[4 * e]
        if inv_mass[e] == 0.0 and vx == 0.0 and vy == 0.0 and vz == 0.0 and a < 0.0:
            continue
        px = 0.0
        py = 0.0
        pz = 0.0
        power = 0.0
        for i in range(n):
            pp = &A.wall_pp[3 * (A.nw * i + e)]
            px += pp[0]
            py += pp[1]
            pz += pp[2]
            if a >= 0.0 and (pp[0] != 0.0 or pp[1] != 0.0 or pp[2] != 0.0):
                power -= A.wall_power[A.nw * i + e]       # add_wall_force's term of this contact
        energy[5 * e + 3] += 0.5 * dt * ((energy[5 * e] + px) * vx + (energy[5 * e + 1] + py) * vy
                                    + (energy[5 * e + 2] + pz) * vz)
        if a >= 0.0:
            energy[5 * e + 3] += 0.5 * dt * (energy[5 * e + 4] + power)
            energy[5 * e + 4] = power
        energy[5 * e] = px
        energy[5 * e + 1] = py
        energy[5 * e + 2] = pz
        if inv_mass[e] == 0.0:
            continue
        fx = applied[3 * e] - px
        fy = applied[3 * e + 1] - py
        fz = applied[3 * e + 2] - pz
        if a >= 0.0:      # a gyrating plate moves along the vertical
            mv[0] = 0.0
            mv[1] = 0.0
            mv[2] = A.wall_gyration[4 * e + 3]
        else:
            mv[0] = A.wall_normal[3 * e]
            mv[1] = A.wall_normal[3 * e + 1]
            mv[2] = A.wall_normal[3 * e + 2]
        an = (fx * mv[0] + fy * mv[1] + fz * mv[2]) * inv_mass[e]
        an = an * dt + (vx * mv[0] + vy * mv[1] + vz * mv[2])
        for d in range(3):
            A.wall_velocity[3 * e + d] = an * mv[d]


cdef inline void move_prescribed_walls(const Arrays* A, double dt) noexcept nogil:
    """Walls with a velocity move with the particles, and gyrating plates turn their normal to
    n(t) = s (sin a cos(w t + p), sin a sin(w t + p), cos a) at the new time A.time
    (wall_gyration rows: tilt a, angular speed w, phase p, sign s; a < 0: no gyration)."""
    cdef Py_ssize_t e, d
    cdef double a, ph, sg
    for e in range(A.nw):
        for d in range(3):
            A.wall_point[3 * e + d] += dt * A.wall_velocity[3 * e + d]
        a = A.wall_gyration[4 * e]
        if a >= 0.0:
            ph = A.wall_gyration[4 * e + 1] * A.time + A.wall_gyration[4 * e + 2]
            sg = A.wall_gyration[4 * e + 3]
            A.wall_normal[3 * e] = sg * sin(a) * cos(ph)
            A.wall_normal[3 * e + 1] = sg * sin(a) * sin(ph)
            A.wall_normal[3 * e + 2] = sg * cos(a)
    wall_turn_rates(A)


cdef inline void wall_turn_rates(const Arrays* A) noexcept nogil:
    """wall_ndot = dn/dt = s w sin a (-sin(w t + p), cos(w t + p), 0) of gyrating plates at A.time."""
    cdef Py_ssize_t e
    cdef double a, om, ph, sg
    for e in range(A.nw):
        a = A.wall_gyration[4 * e]
        if a >= 0.0:
            om = A.wall_gyration[4 * e + 1]
            ph = om * A.time + A.wall_gyration[4 * e + 2]
            sg = A.wall_gyration[4 * e + 3]
            A.wall_ndot[3 * e] = -sg * sin(a) * om * sin(ph)
            A.wall_ndot[3 * e + 1] = sg * sin(a) * om * cos(ph)
            A.wall_ndot[3 * e + 2] = 0.0
