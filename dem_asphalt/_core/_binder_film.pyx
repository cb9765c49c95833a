# cython: boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""Compiled twin of dem_asphalt.contacts.binder_film._step_numpy: one step over many contacts.

Every contact is independent (its own history row, its own outputs), so the loop is an OpenMP
prange with no shared writes: results are bitwise identical for any number of threads.
The equations are in dem_asphalt/contacts/binder_film.py; this file follows them line by line.

params layout (BinderFilmContact.kernel_parameters):
 0 t   1 C   2 gap   3 c_stone   4 c_other   5 g_stone   6 g_other   7 mu   8 F_c/R0b
 9 binder radius mode (0 film, 1 stone)   10 binder tangential (0 area, 1 mindlin)   11 c_t
 12 sheared thickness   13 mindlin binder factor   14 adhesive   15 wall
"""

from cython.parallel cimport prange
from libc.math cimport sqrt, M_PI


cdef inline void rotate(double* vec, const double* n0, const double* n1) noexcept nogil:
    """Minimal rotation taking n0 to n1: R v = c v + w x v + (w.v) w / (1 + c)."""
    cdef double c = n0[0] * n1[0] + n0[1] * n1[1] + n0[2] * n1[2]
    cdef double w0 = n0[1] * n1[2] - n0[2] * n1[1]
    cdef double w1 = n0[2] * n1[0] - n0[0] * n1[2]
    cdef double w2 = n0[0] * n1[1] - n0[1] * n1[0]
    cdef double x = vec[0], y = vec[1], z = vec[2]
    cdef double wv = (w0 * x + w1 * y + w2 * z) / (1.0 + c)
    vec[0] = c * x + (w1 * z - w2 * y) + wv * w0
    vec[1] = c * y + (w2 * x - w0 * z) + wv * w1
    vec[2] = c * z + (w0 * y - w1 * x) + wv * w2


def step(const double[::1] params, const double[::1] g_i, double g_inf,
         const double[::1] e_i, const double[::1] phi_i,
         const double[::1] h, const double[:, ::1] radii, const double[:, ::1] psi,
         const double[:, ::1] ds, const double[:, ::1] normal,
         double[:, ::1] q, double[::1] u_prev, unsigned char[::1] bonded,
         unsigned char[::1] touching, double[:, ::1] t_inf, double[:, ::1] t_branch,
         double[:, ::1] t_stone, double[:, ::1] normal_prev,
         double[::1] f_normal, double[::1] f_binder, double[::1] f_stone, double[:, ::1] f_tang,
         int tangential, int num_threads=0):
    """Advance m contacts one step; returns -1, or the lowest index whose normal turned >= 90 deg."""
    cdef Py_ssize_t m = h.shape[0]
    cdef Py_ssize_t nb = g_i.shape[0]
    cdef Py_ssize_t k, i, d
    cdef double t = params[0], cpref = params[1], gap = params[2]
    cdef double c_s = params[3], c_o = params[4], gs = params[5], go = params[6]
    cdef double mu = params[7], fc_per_r = params[8]
    cdef int stone_radius_mode = <int> params[9], mindlin = <int> params[10]
    cdef double c_t = params[11], sheared = params[12], mindlin_factor = params[13]
    cdef int adhesive = <int> params[14], wall = <int> params[15]
    cdef int has_film = t > 0.0
    cdef double hk, rb, rs, u, du, s, f_lr, f_b, delta, e_star, a_s, f_s, tb
    cdef double a2, kb, g_star, kts, mag, cap, scale, dn, c
    cdef double dst0, dst1, dst2
    cdef int touch, has_prev
    cdef Py_ssize_t first_bad = m
    if num_threads <= 0:
        num_threads = 1
    if tangential:
        for k in range(m):  # check the frames before touching any state (cheap, serial)
            if h[k] > 0.0:
                has_prev = (normal_prev[k, 0] * normal_prev[k, 0] + normal_prev[k, 1] * normal_prev[k, 1]
                            + normal_prev[k, 2] * normal_prev[k, 2]) > 0.0
                if has_prev:
                    c = (normal_prev[k, 0] * normal[k, 0] + normal_prev[k, 1] * normal[k, 1]
                         + normal_prev[k, 2] * normal[k, 2])
                    if not c > 0.0:
                        return k
    with nogil:
        for k in prange(m, schedule="static", num_threads=num_threads):
            hk = h[k]
            if not hk > 0.0:
                for i in range(nb):
                    q[k, i] = 0.0
                u_prev[k] = 0.0
                bonded[k] = 1
                touching[k] = 0
                f_normal[k] = 0.0
                f_binder[k] = 0.0
                f_stone[k] = 0.0
                for d in range(3):
                    f_tang[k, d] = 0.0
                if tangential:
                    for d in range(3):
                        t_inf[k, d] = 0.0
                        t_stone[k, d] = 0.0
                        normal_prev[k, d] = 0.0
                    for i in range(nb * 3):
                        t_branch[k, i] = 0.0
                continue
            # geometry
            tb = 0.0 if stone_radius_mode else t
            if wall:
                rb = radii[k, 0] + tb
                rs = radii[k, 0]
            else:
                rb = 1.0 / (1.0 / (radii[k, 0] + tb) + 1.0 / (radii[k, 1] + tb))
                rs = 1.0 / (1.0 / radii[k, 0] + 1.0 / radii[k, 1])
            # binder
            f_b = 0.0
            if has_film:
                u = hk * sqrt(hk)
                du = u - u_prev[k]
                s = 0.0
                for i in range(nb):
                    q[k, i] = e_i[i] * q[k, i] + g_i[i] * phi_i[i] * du
                    s = s + q[k, i]
                f_lr = cpref * sqrt(rb) * (g_inf * u + s)
                u_prev[k] = u
                if adhesive:
                    if bonded[k] == 1 and f_lr < -fc_per_r * rb:
                        bonded[k] = 0
                    if bonded[k] == 1:
                        f_b = f_lr
                    else:
                        f_b = f_lr if f_lr > 0.0 else 0.0
                else:
                    f_b = f_lr if f_lr > 0.0 else 0.0
            # stones
            delta = hk - gap
            touch = delta > 0.0
            f_s = 0.0
            a_s = 0.0
            if touch:
                e_star = 1.0 / (c_s / psi[k, 0] + c_o / psi[k, 1])
                a_s = sqrt(rs * delta)
                f_s = 4.0 / 3.0 * e_star * a_s * delta
            # tangential
            if tangential:
                has_prev = (normal_prev[k, 0] * normal_prev[k, 0] + normal_prev[k, 1] * normal_prev[k, 1]
                            + normal_prev[k, 2] * normal_prev[k, 2]) > 0.0
                if has_prev:
                    rotate(&t_inf[k, 0], &normal_prev[k, 0], &normal[k, 0])
                    for i in range(nb):
                        rotate(&t_branch[k, 3 * i], &normal_prev[k, 0], &normal[k, 0])
                    rotate(&t_stone[k, 0], &normal_prev[k, 0], &normal[k, 0])
                dn = ds[k, 0] * normal[k, 0] + ds[k, 1] * normal[k, 1] + ds[k, 2] * normal[k, 2]
                dst0 = ds[k, 0] - dn * normal[k, 0]
                dst1 = ds[k, 1] - dn * normal[k, 1]
                dst2 = ds[k, 2] - dn * normal[k, 2]
                if has_film:
                    a2 = rb * hk
                    if mindlin:
                        kb = mindlin_factor * sqrt(a2)
                    else:
                        kb = c_t * M_PI * a2 / sheared
                    t_inf[k, 0] = t_inf[k, 0] + kb * g_inf * dst0
                    t_inf[k, 1] = t_inf[k, 1] + kb * g_inf * dst1
                    t_inf[k, 2] = t_inf[k, 2] + kb * g_inf * dst2
                    for i in range(nb):
                        t_branch[k, 3 * i] = e_i[i] * t_branch[k, 3 * i] + kb * (g_i[i] * phi_i[i]) * dst0
                        t_branch[k, 3 * i + 1] = (e_i[i] * t_branch[k, 3 * i + 1]
                                                  + kb * (g_i[i] * phi_i[i]) * dst1)
                        t_branch[k, 3 * i + 2] = (e_i[i] * t_branch[k, 3 * i + 2]
                                                  + kb * (g_i[i] * phi_i[i]) * dst2)
                if touch and touching[k] == 1:
                    g_star = 1.0 / (gs / psi[k, 0] + go / psi[k, 1])
                    kts = 8.0 * g_star * a_s
                    t_stone[k, 0] = t_stone[k, 0] + kts * dst0
                    t_stone[k, 1] = t_stone[k, 1] + kts * dst1
                    t_stone[k, 2] = t_stone[k, 2] + kts * dst2
                elif touch:
                    g_star = 1.0 / (gs / psi[k, 0] + go / psi[k, 1])
                    kts = 8.0 * g_star * a_s
                    t_stone[k, 0] = kts * dst0
                    t_stone[k, 1] = kts * dst1
                    t_stone[k, 2] = kts * dst2
                else:
                    for d in range(3):
                        t_stone[k, d] = 0.0
                mag = sqrt(t_stone[k, 0] * t_stone[k, 0] + t_stone[k, 1] * t_stone[k, 1]
                           + t_stone[k, 2] * t_stone[k, 2])
                cap = mu * f_s
                if mag > cap:
                    scale = cap / mag
                    for d in range(3):
                        t_stone[k, d] = t_stone[k, d] * scale
                for d in range(3):
                    f_tang[k, d] = t_inf[k, d]
                for i in range(nb):
                    for d in range(3):
                        f_tang[k, d] = f_tang[k, d] + t_branch[k, 3 * i + d]
                for d in range(3):
                    f_tang[k, d] = f_tang[k, d] + t_stone[k, d]
                    normal_prev[k, d] = normal[k, d]
            touching[k] = touch
            f_binder[k] = f_b
            f_stone[k] = f_s
            f_normal[k] = f_b + f_s
    return -1
