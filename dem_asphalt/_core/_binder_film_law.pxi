# The binder-film contact law for one contact (included by the kernels that use it).
# Equations: dem_asphalt/contacts/binder_film.py.

from libc.math cimport M_PI, cbrt, sqrt


cdef struct Law:
    double t, cpref, gap, c_s, c_o, g_s, g_o, mu, fc_per_r, g_inf
    double area_factor, mindlin_factor
    int stone_radius_mode, mindlin, adhesive, wall, has_film, tangential, twist
    Py_ssize_t nb


cdef inline void rotate(double* vec, double c, double w0, double w1, double w2,
                        double inv) noexcept nogil:
    """Minimal rotation taking n0 to n1: R v = c v + w x v + (w.v) w / (1 + c),
    c = n0 . n1, w = n0 x n1, inv = 1 / (1 + c)."""
    cdef double x = vec[0], y = vec[1], z = vec[2]
    cdef double wv = (w0 * x + w1 * y + w2 * z) * inv
    vec[0] = c * x + (w1 * z - w2 * y) + wv * w0
    vec[1] = c * y + (w2 * x - w0 * z) + wv * w1
    vec[2] = c * z + (w0 * y - w1 * x) + wv * w2


cdef inline void spin(double* vec, const double* n, double ct, double st) noexcept nogil:
    """Rotation about the unit normal n by the angle theta (ct = cos, st = sin), Rodrigues:
    R v = ct v + st n x v + (1 - ct)(n . v) n (D18: the twist of the stored tangential vectors)."""
    cdef double x = vec[0], y = vec[1], z = vec[2]
    cdef double nv = (1.0 - ct) * (n[0] * x + n[1] * y + n[2] * z)
    vec[0] = ct * x + st * (n[1] * z - n[2] * y) + nv * n[0]
    vec[1] = ct * y + st * (n[2] * x - n[0] * z) + nv * n[1]
    vec[2] = ct * z + st * (n[0] * y - n[1] * x) + nv * n[2]


cdef inline int contact_step(const Law* L, const double* g_i, const double* e_i,
                              const double* phi_i, double hk, const double* rad, const double* ps,
                              const double* dsk, const double* nk, double* qk, double* uk,
                              unsigned char* bonded, unsigned char* touching, double* tinf,
                              double* tbr, double* ts, double* nprev, double* out,
                              double* ft, double twist_c, double twist_s) noexcept nogil:
    """One contact, one step. out = (F_normal, F_binder, F_stone); ft = T (3). (twist_c,
    twist_s): cos and sin of the frame's twist about the normal over the step (D18; the engine
    gives the mean spin of the two bodies about n times dt; a single contact: none).

    Returns 1 (and changes nothing) if the contact normal turned by 90 degrees or more since the
    previous step, else 0."""
    cdef Py_ssize_t i, nb = L.nb
    cdef double tb, ri, rj, rb, rs, u, du, s, f_lr, f_b, delta, a_s, f_s, e_star
    cdef double c, w0, w1, w2, inv, dn, d0, d1, d2, kb, g_star, kts, mag, cap, scale
    cdef double hm = hk, dm, hq
    cdef int touch, was_touching, has_prev = 0
    if L.tangential and hk > 0.0:
        has_prev = nprev[0] != 0.0 or nprev[1] != 0.0 or nprev[2] != 0.0
        if has_prev:
            c = nprev[0] * nk[0] + nprev[1] * nk[1] + nprev[2] * nk[2]
            if not c > 0.0:
                return 1
    if not hk > 0.0:
        # out of contact: every state variable resets (D4)
        for i in range(nb):
            qk[i] = 0.0
        uk[0] = 0.0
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
    if L.has_film:
        u = hk * sqrt(hk)
        du = u - uk[0]
        # the step's mid-point overlap (h_prev from u_prev = h_prev^{3/2}; a new contact: 0):
        # the tangential stiffnesses below are taken there, so that the incremental springs
        # T += k(h) ds are integrated to second order in dt like the motion
        if L.tangential:
            hq = cbrt(uk[0])
            hm = 0.5 * (hq * hq + hk)
        s = 0.0
        for i in range(nb):
            qk[i] = e_i[i] * qk[i] + g_i[i] * phi_i[i] * du
            s = s + qk[i]
        f_lr = L.cpref * sqrt(rb) * (L.g_inf * u + s)
        uk[0] = u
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
        e_star = ps[0] * ps[1] / (L.c_s * ps[1] + L.c_o * ps[0])
        a_s = sqrt(rs * delta)
        f_s = 4.0 / 3.0 * e_star * a_s * delta
    if L.tangential:
        if has_prev:            # binder_film.rotate_frame (§5.3)
            w0 = nprev[1] * nk[2] - nprev[2] * nk[1]
            w1 = nprev[2] * nk[0] - nprev[0] * nk[2]
            w2 = nprev[0] * nk[1] - nprev[1] * nk[0]
            inv = 1.0 / (1.0 + c)
            if L.has_film:
                rotate(tinf, c, w0, w1, w2, inv)
                for i in range(nb):
                    rotate(&tbr[3 * i], c, w0, w1, w2, inv)
            if was_touching:
                rotate(ts, c, w0, w1, w2, inv)
            if twist_s != 0.0:      # D18: the frame also turns about the normal with the spins
                if L.has_film:
                    spin(tinf, nk, twist_c, twist_s)
                    for i in range(nb):
                        spin(&tbr[3 * i], nk, twist_c, twist_s)
                if was_touching:
                    spin(ts, nk, twist_c, twist_s)
        # the tangential part of ds: first in the mid-step plane (normal m/|m|, m = n_prev + n,
        # |m|^2 = 2 (1 + c): the step's motion happened while the normal turned), then in the
        # plane of n; with n alone, the normal motion of a turning contact leaks into the shear
        # at first order in dt (binder_film.tangential_increment)
        d0 = dsk[0]
        d1 = dsk[1]
        d2 = dsk[2]
        if has_prev:
            w0 = nprev[0] + nk[0]
            w1 = nprev[1] + nk[1]
            w2 = nprev[2] + nk[2]
            dn = 0.5 * inv * (d0 * w0 + d1 * w1 + d2 * w2)
            d0 = d0 - dn * w0
            d1 = d1 - dn * w1
            d2 = d2 - dn * w2
        dn = d0 * nk[0] + d1 * nk[1] + d2 * nk[2]
        d0 = d0 - dn * nk[0]
        d1 = d1 - dn * nk[1]
        d2 = d2 - dn * nk[2]
        if L.has_film:          # binder_film.binder_shear_stiffness (D6), the recursion of §5.1
            if L.mindlin:
                kb = L.mindlin_factor * sqrt(rb * hm)
            else:
                kb = L.area_factor * rb * hm
            tinf[0] = tinf[0] + kb * L.g_inf * d0
            tinf[1] = tinf[1] + kb * L.g_inf * d1
            tinf[2] = tinf[2] + kb * L.g_inf * d2
            for i in range(nb):
                tbr[3 * i] = e_i[i] * tbr[3 * i] + kb * (g_i[i] * phi_i[i]) * d0
                tbr[3 * i + 1] = e_i[i] * tbr[3 * i + 1] + kb * (g_i[i] * phi_i[i]) * d1
                tbr[3 * i + 2] = e_i[i] * tbr[3 * i + 2] + kb * (g_i[i] * phi_i[i]) * d2
        if touch:
            g_star = ps[0] * ps[1] / (L.g_s * ps[1] + L.g_o * ps[0])
            dm = hm - L.gap          # the mid-point stone overlap (as the binder's, above)
            kts = 8.0 * g_star * sqrt(rs * dm) if dm > 0.0 else 0.0
            if not was_touching:   # the stone spring starts when the stones first touch
                ts[0] = 0.0
                ts[1] = 0.0
                ts[2] = 0.0
            ts[0] = ts[0] + kts * d0
            ts[1] = ts[1] + kts * d1
            ts[2] = ts[2] + kts * d2
            mag = sqrt(ts[0] * ts[0] + ts[1] * ts[1] + ts[2] * ts[2])
            cap = L.mu * f_s    # binder_film.coulomb_cap (§5.2)
            if mag > cap:
                scale = cap / mag
                ts[0] = ts[0] * scale
                ts[1] = ts[1] * scale
                ts[2] = ts[2] * scale
        else:
            ts[0] = 0.0
            ts[1] = 0.0
            ts[2] = 0.0
        ft[0] = tinf[0]
        ft[1] = tinf[1]
        ft[2] = tinf[2]
        for i in range(nb):
            ft[0] = ft[0] + tbr[3 * i]
            ft[1] = ft[1] + tbr[3 * i + 1]
            ft[2] = ft[2] + tbr[3 * i + 2]
        ft[0] = ft[0] + ts[0]
        ft[1] = ft[1] + ts[1]
        ft[2] = ft[2] + ts[2]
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
    L.has_film = params[0] > 0.0
    L.g_inf = g_inf
    L.nb = nb
    L.tangential = tangential


