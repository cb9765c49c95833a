# The binder-film contact law for one contact (included by the kernels that use it).
# Equations: dem_asphalt/contacts/binder_film.py.

from libc.math cimport M_PI, cbrt, sqrt


cdef struct Law:
    double t, cpref, gap, c_s, c_o, g_s, g_o, mu, fc_per_r, g_inf
    double area_factor, mindlin_factor, mindlin8, stretch
    double e_intact   # E* = 1/(c_s + c_o) of intact bodies (psi = 1), once per call
    double c_thin     # C_t = 8 pi / t_L^3 of the confined film (D20); 0: the half-space film alone
    double g_sum      # G_inf + sum G_i phi_i: the film's modulus over one step (the engine sets it)
    int stone_radius_mode, mindlin, adhesive, wall, has_film, tangential, twist, series
    Py_ssize_t nb
    Py_ssize_t nq     # Prony states per contact: nb, or 2 nb with the confined film (u3 = h^3 too)


cdef extern from "_frame.h":
    # how the stored tangential vectors turn over the step (§5.3, D18): one 3 x 3 matrix per
    # contact (the minimal rotation, then the twist), in C so that it is always inlined
    ctypedef struct Frame "dem_frame":
        int turn
    void frame_set "dem_frame_set"(Frame* R, double c, double w0, double w1, double w2,
                                   double inv, const double* n, int twist, double ct,
                                   double st) noexcept nogil
    void turned "dem_turned"(const Frame* R, const double* vec, double* v) noexcept nogil


cdef inline double binder_radius(const Law* L, const double* rad) noexcept nogil:
    """R0b: 1/R0b = 1/(r_i + t) + 1/(r_j + t) (pair), r_i + t (wall); t = 0 with D2 "stone"."""
    cdef double tb = 0.0 if L.stone_radius_mode else L.t
    if L.wall:
        return rad[0] + tb
    return (rad[0] + tb) * (rad[1] + tb) / (rad[0] + rad[1] + 2.0 * tb)


cdef inline int neck_step(const Law* L, const double* g_i, const double* e_i, double hk,
                          const double* rad, double* qk, double* hprev, double* out) noexcept nogil:
    """D19, a bonded film whose surfaces have parted (-h_s < h <= 0, h_s = L.stretch): the
    recursion goes on with u = 0 (its tension relaxes) and the force fades linearly with the
    stretch, F = (1 + h/h_s) F_LR (binder_film.neck_force). Returns 1 and sets out while that
    tension holds (hprev = min(h, -tiny) marks the neck: u_prev = 0); 0 if the contact ends here
    (no tension left, or F < -F_c: the JKR break) -- the caller resets it."""
    cdef Py_ssize_t i
    cdef double hq = hprev[0] if hprev[0] > 0.0 else 0.0
    cdef double du = -hq * sqrt(hq), s = 0.0, f_lr, f_b, rb, s3 = 0.0, du3
    for i in range(L.nb):      # (a contact that ends here is reset by the caller)
        qk[i] = e_i[i] * qk[i] + g_i[i] * du
        s = s + qk[i]
    rb = binder_radius(L, rad)
    f_lr = L.cpref * sqrt(rb) * s
    if L.c_thin > 0.0:         # the confined film's share relaxes the same way (u3 = 0, D20)
        du3 = -hq * hq * hq
        for i in range(L.nb):
            qk[L.nb + i] = e_i[i] * qk[L.nb + i] + g_i[i] * du3
            s3 = s3 + qk[L.nb + i]
        f_lr = f_lr + L.c_thin * rb * rb * s3
    f_b = (1.0 + hk / L.stretch) * f_lr
    if not f_lr < 0.0 or f_b < -L.fc_per_r * rb:
        return 0
    hprev[0] = hk if hk < 0.0 else -1e-300
    out[0] = f_b
    out[1] = f_b
    out[2] = 0.0
    return 1


cdef inline int contact_step(const Law* L, const double* g_i, const double* e_i,
                              double hk, const double* rad, const double* ps,
                              const double* dsk, const double* nk, double* qk, double* hprev,
                              unsigned char* bonded, unsigned char* touching, double* tinf,
                              double* tbr, double* ts, double* nprev, double* out,
                              double* ft, double twist_c, double twist_s, double* kn) noexcept nogil:
    """One contact, one step. out = (F_normal, F_binder, F_stone); ft = T (3); kn = the normal
    stiffness of the springs in parallel for the stable-step check (the film's dF/dh = (3/2) C
    sqrt(R0b h) (G_inf + sum G_i phi_i) over the step -- a glassy binder can be the stiffer --, with
    the confined film + 3 C_t R0b^2 h^2 (G_inf + sum G_i phi_i), plus the stones' Hertz
    2 E* sqrt(R0s delta) with E* of intact stones: the larger). (twist_c,
    twist_s): cos and sin of the frame's twist about the normal over the step (D18; the engine
    gives the mean spin of the two bodies about n times dt; a single contact: none).
    g_i: the branch weights G_i phi_i (BinderFilmContact.branch_factors); hprev: the overlap of
    the previous step (0: a new contact).

    Returns 1 (and changes nothing) if the contact normal turned by 90 degrees or more since the
    previous step, else 0."""
    cdef Py_ssize_t i, nb = L.nb
    cdef double tb, ri, rj, rb, rs, u, du, s, f_lr, f_b, delta, a_s, f_s, e_star
    cdef double c = 1.0, inv, dn, d0, d1, d2, kb, kg, kw, g_star, kts, mag, cap, scale
    cdef double m0, m1, m2, f0, f1, f2, d0f, d1f, d2f
    cdef double shrink, wsum, km, inv_k, sq_h, sq_rb, srh, u3, du3, s3
    cdef double v[3]
    cdef double hm = hk, dm, hq
    cdef int touch, was_touching, has_prev = 0
    cdef Frame R
    if L.tangential and hk > 0.0:
        has_prev = nprev[0] != 0.0 or nprev[1] != 0.0 or nprev[2] != 0.0
        if has_prev:
            c = nprev[0] * nk[0] + nprev[1] * nk[1] + nprev[2] * nk[2]
            if not c > 0.0:
                return 1
    if not hk > 0.0:
        if L.has_film and L.adhesive and L.stretch > 0.0 and bonded[0] == 1 and hprev[0] != 0.0 \
                and hk > -L.stretch:
            if neck_step(L, g_i, e_i, hk, rad, qk, hprev, out):
                kn[0] = 0.0
                touching[0] = 0
                ft[0] = 0.0
                ft[1] = 0.0
                ft[2] = 0.0
                if L.tangential:         # no shear in a neck; its normal is kept (fracture reads it)
                    for i in range(3):
                        tinf[i] = 0.0
                        ts[i] = 0.0
                        nprev[i] = nk[i]
                    for i in range(3 * nb):
                        tbr[i] = 0.0
                return 0
        # out of contact: every state variable resets (D4)
        kn[0] = 0.0
        for i in range(L.nq):
            qk[i] = 0.0
        hprev[0] = 0.0
        bonded[0] = 1
        touching[0] = 0
        out[0] = 0.0
        out[1] = 0.0
        out[2] = 0.0
        ft[0] = 0.0
        ft[1] = 0.0
        ft[2] = 0.0
        if L.tangential:
            for i in range(3):
                tinf[i] = 0.0
                ts[i] = 0.0
                nprev[i] = 0.0
            for i in range(3 * nb):
                tbr[i] = 0.0
        return 0
    # geometry
    tb = 0.0 if L.stone_radius_mode else L.t
    ri = rad[0]
    if L.wall:
        rb = ri + tb
        rs = ri
    else:
        rj = rad[1]
        rb = (ri + tb) * (rj + tb) / (ri + rj + 2.0 * tb)   # 1/rb = 1/(ri+t) + 1/(rj+t)
        rs = ri * rj / (ri + rj)
    # binder: exact Prony recursion on u = h^{3/2} (binder_film.prony_step, lee_radok_force; §2.4)
    f_b = 0.0
    kn[0] = 0.0
    if L.has_film:
        sq_h = sqrt(hk)
        sq_rb = sqrt(rb)
        u = hk * sq_h
        hq = hprev[0] if hprev[0] > 0.0 else 0.0     # < 0: out of the neck (D19), u_prev = 0
        du = u - hq * sqrt(hq)
        # the step's mid-point overlap: the tangential stiffnesses below are taken there, so that
        # the incremental springs T += k(h) ds are integrated to second order in dt like the motion
        hm = 0.5 * (hq + hk)
        s = 0.0
        for i in range(nb):
            qk[i] = e_i[i] * qk[i] + g_i[i] * du
            s = s + qk[i]
        f_lr = L.cpref * sq_rb * (L.g_inf * u + s)
        kn[0] = 1.5 * L.cpref * sqrt(rb * hk) * L.g_sum
        if L.c_thin > 0.0:      # D20: + C_t R0b^2 (G_inf u3 + sum q3_i), the recursion on u3 = h^3
            u3 = hk * hk * hk
            du3 = u3 - hq * hq * hq
            s3 = 0.0
            for i in range(nb):
                qk[nb + i] = e_i[i] * qk[nb + i] + g_i[i] * du3
                s3 = s3 + qk[nb + i]
            f_lr = f_lr + L.c_thin * rb * rb * (L.g_inf * u3 + s3)
            kn[0] = kn[0] + 3.0 * L.c_thin * rb * rb * hk * hk * L.g_sum
        hprev[0] = hk
        if L.adhesive:          # binder_film.jkr_limit (§3, D4)
            if bonded[0] == 1 and f_lr < -L.fc_per_r * rb:
                bonded[0] = 0
            if bonded[0] == 1:
                f_b = f_lr
            else:
                f_b = f_lr if f_lr > 0.0 else 0.0
        else:
            f_b = f_lr if f_lr > 0.0 else 0.0
    # stones: Hertz once h exceeds the gap (binder_film.hertz_stone_force, Eq 4)
    delta = hk - L.gap
    touch = delta > 0.0
    was_touching = touching[0]
    f_s = 0.0
    a_s = 0.0
    if touch:
        a_s = sqrt(rs * delta)
        if ps[0] == 1.0 and ps[1] == 1.0:
            e_star = L.e_intact         # (the same value: 1 * 1 / (c_s * 1 + c_o * 1))
        else:
            e_star = ps[0] * ps[1] / (L.c_s * ps[1] + L.c_o * ps[0])
        f_s = 4.0 / 3.0 * e_star * a_s * delta
        kn[0] = kn[0] + 2.0 * L.e_intact * a_s
    if L.tangential:
        # how the stored vectors turn (binder_film.rotate_frame, §5.3; the twist of D18)
        R.turn = 0
        d0 = dsk[0]
        d1 = dsk[1]
        d2 = dsk[2]
        if has_prev:
            inv = 1.0 / (1.0 + c)
            frame_set(&R, c, nprev[1] * nk[2] - nprev[2] * nk[1],
                      nprev[2] * nk[0] - nprev[0] * nk[2], nprev[0] * nk[1] - nprev[1] * nk[0],
                      inv, nk, twist_s != 0.0, twist_c, twist_s)
            # the tangential part of ds: first in the mid-step plane (normal m/|m|,
            # m = n_prev + n, |m|^2 = 2 (1 + c): the step's motion happened while the normal
            # turned), then in the plane of n; with n alone, the normal motion of a turning
            # contact leaks into the shear at first order in dt (binder_film.tangential_increment)
            m0 = nprev[0] + nk[0]
            m1 = nprev[1] + nk[1]
            m2 = nprev[2] + nk[2]
            dn = 0.5 * inv * (d0 * m0 + d1 * m1 + d2 * m2)
            d0 = d0 - dn * m0
            d1 = d1 - dn * m1
            d2 = d2 - dn * m2
        dn = d0 * nk[0] + d1 * nk[1] + d2 * nk[2]
        d0 = d0 - dn * nk[0]
        d1 = d1 - dn * nk[1]
        d2 = d2 - dn * nk[2]
        if L.has_film and L.series:     # D6 in series with the stones' Mindlin spring (D17)
            srh = sqrt(rb * hm)
            if L.mindlin:
                kb = L.mindlin_factor * srh
            else:
                kb = L.area_factor * rb * hm
            # the stored film shear falls with the film's stiffness as the contact shrinks
            shrink = 1.0
            if hk < hq:
                shrink = sqrt(hk / hq) if L.mindlin else hk / hq
            # what relaxes over the step, T_old - T_rel = sum (1 - E_i) T_i (the branches as
            # stored; turned and scaled once below, as every vector is)
            v[0] = 0.0
            v[1] = 0.0
            v[2] = 0.0
            wsum = L.g_inf
            for i in range(nb):
                kw = 1.0 - e_i[i]
                v[0] = v[0] + kw * tbr[3 * i]
                v[1] = v[1] + kw * tbr[3 * i + 1]
                v[2] = v[2] + kw * tbr[3 * i + 2]
                wsum = wsum + g_i[i]
            turned(&R, v, v)
            # the film's share of ds: T_rel + K ds_f = T_old + k_M (ds - ds_f), K = kb
            # (G_inf + sum G_i phi_i), k_M = 8 G* sqrt(R0b h) the stones' Mindlin spring at the
            # film's contact radius (binder_film.series_film_increment)
            if ps[0] == 1.0 and ps[1] == 1.0:
                km = L.mindlin8 * srh      # 8 G* of intact bodies, once per call
            else:
                km = 8.0 * (ps[0] * ps[1] / (L.g_s * ps[1] + L.g_o * ps[0])) * srh
            inv_k = 1.0 / (kb * wsum + km)
            d0f = (km * d0 + shrink * v[0]) * inv_k
            d1f = (km * d1 + shrink * v[1]) * inv_k
            d2f = (km * d2 + shrink * v[2]) * inv_k
            kg = kb * L.g_inf
            turned(&R, tinf, v)
            f0 = shrink * v[0] + kg * d0f
            f1 = shrink * v[1] + kg * d1f
            f2 = shrink * v[2] + kg * d2f
            tinf[0] = f0
            tinf[1] = f1
            tinf[2] = f2
            for i in range(nb):
                kw = kb * g_i[i]
                turned(&R, &tbr[3 * i], v)
                v[0] = e_i[i] * (shrink * v[0]) + kw * d0f
                v[1] = e_i[i] * (shrink * v[1]) + kw * d1f
                v[2] = e_i[i] * (shrink * v[2]) + kw * d2f
                tbr[3 * i] = v[0]
                tbr[3 * i + 1] = v[1]
                tbr[3 * i + 2] = v[2]
                f0 = f0 + v[0]
                f1 = f1 + v[1]
                f2 = f2 + v[2]
        elif L.has_film:          # binder_film.binder_shear_stiffness (D6), the recursion of §5.1
            if L.mindlin:
                kb = L.mindlin_factor * sqrt(rb * hm)
            else:
                kb = L.area_factor * rb * hm
            kg = kb * L.g_inf
            turned(&R, tinf, v)
            f0 = v[0] + kg * d0
            f1 = v[1] + kg * d1
            f2 = v[2] + kg * d2
            tinf[0] = f0
            tinf[1] = f1
            tinf[2] = f2
            for i in range(nb):
                kw = kb * g_i[i]
                turned(&R, &tbr[3 * i], v)
                v[0] = e_i[i] * v[0] + kw * d0
                v[1] = e_i[i] * v[1] + kw * d1
                v[2] = e_i[i] * v[2] + kw * d2
                tbr[3 * i] = v[0]
                tbr[3 * i + 1] = v[1]
                tbr[3 * i + 2] = v[2]
                f0 = f0 + v[0]
                f1 = f1 + v[1]
                f2 = f2 + v[2]
        else:                   # no film: its vectors stay as they are (zero)
            f0 = tinf[0]
            f1 = tinf[1]
            f2 = tinf[2]
            for i in range(nb):
                f0 = f0 + tbr[3 * i]
                f1 = f1 + tbr[3 * i + 1]
                f2 = f2 + tbr[3 * i + 2]
        if touch:
            if ps[0] == 1.0 and ps[1] == 1.0:
                g_star = 0.125 * L.mindlin8
            else:
                g_star = ps[0] * ps[1] / (L.g_s * ps[1] + L.g_o * ps[0])
            dm = hm - L.gap          # the mid-point stone overlap (as the binder's, above)
            kts = 8.0 * g_star * sqrt(rs * dm) if dm > 0.0 else 0.0
            if was_touching:
                turned(&R, ts, v)
            else:               # the stone spring starts when the stones first touch
                v[0] = 0.0
                v[1] = 0.0
                v[2] = 0.0
            v[0] = v[0] + kts * d0
            v[1] = v[1] + kts * d1
            v[2] = v[2] + kts * d2
            mag = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
            cap = L.mu * f_s    # binder_film.coulomb_cap (§5.2)
            if mag > cap:
                scale = cap / mag
                v[0] = v[0] * scale
                v[1] = v[1] * scale
                v[2] = v[2] * scale
        else:
            v[0] = 0.0
            v[1] = 0.0
            v[2] = 0.0
        ts[0] = v[0]
        ts[1] = v[1]
        ts[2] = v[2]
        ft[0] = f0 + v[0]
        ft[1] = f1 + v[1]
        ft[2] = f2 + v[2]
        nprev[0] = nk[0]
        nprev[1] = nk[1]
        nprev[2] = nk[2]
    else:
        ft[0] = 0.0
        ft[1] = 0.0
        ft[2] = 0.0
    touching[0] = touch
    out[0] = f_b + f_s
    out[1] = f_b
    out[2] = f_s
    return 0


cdef inline void fill_law(Law* L, const double[::1] params, double g_inf, Py_ssize_t nb,
                          int tangential) noexcept:
    """The law's scalars from BinderFilmContact.kernel_parameters (layout in _binder_film.pyx)."""
    L.t = params[0]
    L.cpref = params[1]
    L.gap = params[2]
    L.c_s = params[3]
    L.c_o = params[4]
    L.g_s = params[5]
    L.g_o = params[6]
    L.mu = params[7]
    L.fc_per_r = params[8]
    L.stone_radius_mode = <int> params[9]
    L.mindlin = <int> params[10]
    L.area_factor = params[11] * M_PI / params[12] if params[12] > 0.0 else 0.0
    L.mindlin_factor = params[13]
    L.adhesive = <int> params[14]
    L.wall = <int> params[15]
    L.twist = <int> params[16] and tangential
    L.series = <int> params[17]
    L.stretch = params[18]
    L.g_sum = g_inf
    L.mindlin8 = 8.0 * (1.0 / (L.g_s + L.g_o))
    L.e_intact = 1.0 / (L.c_s + L.c_o)
    L.has_film = params[0] > 0.0
    L.g_inf = g_inf
    L.nb = nb
    L.c_thin = params[19] if L.has_film else 0.0
    L.nq = 2 * nb if L.c_thin > 0.0 else nb
    L.tangential = tangential


