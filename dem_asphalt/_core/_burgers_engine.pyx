# cython: boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""Compiled time stepping for the Burgers contact law (the comparison model; §8).

The step of _hertz_mindlin.pyx (shared: _verlet.pxi and _point_law.pxi): pair forces, one
independent record per pair of the Verlet list (prange over pairs), then per particle its
candidate walls, gravity and its pair forces summed in a fixed order, the kicks and the drift.
Only the contact law and its state differ: a row of NH = 9 numbers per contact (F_n, u_k, the
last overlap u, F_t (3), u_kt (3)). The law is written out, with its NumPy reference, in
dem_asphalt/contacts/burgers.py. The status codes are those of _hertz_mindlin.advance.
"""

from cpython cimport array
from cython.parallel cimport parallel, prange, threadid
from libc.math cimport sqrt

import array

cdef enum:
    NH = 9


cdef struct LawParams:
    # per unit length of Rbar (the update is linear in Rbar; BurgersContact.kernel_parameters):
    # a = K_k dt/(2 C_k), cc = Cc Rbar, d = D Rbar, hk = dt/(2 C_k) Rbar, normal (_n), shear (_t)
    double a_n, cc_n, d_n, hk_n, a_t, cc_t, d_t, hk_t
    double mu, e_m, e_ms, dt


include "_tangent_plane.pxi"


cdef inline void contact_force(const LawParams* p, double u, double rbar, double m_eff,
                               double nx, double ny, double nz, double vx, double vy, double vz,
                               double* s, double* f, double* ratio) noexcept nogil:
    """Force on the first body, f[0:3] = F_n n - F_t, and f[3:6] = n x (-F_t); state s (NH).

    F^{n+1} = [Rbar (du + (1 - B/A) u_k) - d F^n] / cc, u_k^{n+1} = [B u_k + hk/Rbar (F^{n+1} + F^n)]/A
    with A = 1 + a, B = 1 - a, du = u - u_prev; F^{n+1} >= 0 (no tension); the shear state is
    turned into the tangent plane, updated alike with ds = v_t dt and capped at mu F_n
    (burgers.py). Stability: dt^2 K_m / m* with K_m = E_m Rbar (the instantaneous stiffness)."""
    cdef double f0 = s[0], uk0 = s[1], f1, tx, ty, tz, vn, g, m2, cap, q, ft0, fx, fy, fz
    cdef double inv_a = 1.0 / (1.0 + p.a_n)
    cdef Py_ssize_t d
    f1 = (rbar * (u - s[2] + 2.0 * p.a_n * inv_a * uk0) - p.d_n * f0) / p.cc_n
    if f1 < 0.0:
        f1 = 0.0
    s[0] = f1
    s[1] = ((1.0 - p.a_n) * uk0 + p.hk_n / rbar * (f1 + f0)) * inv_a
    s[2] = u
    ratio[0] = p.dt * p.dt * p.e_m * rbar / m_eff
    if p.mu == 0.0:
        # frictionless: no shear state, no torque (model only what a scene needs)
        f[0] = f1 * nx
        f[1] = f1 * ny
        f[2] = f1 * nz
        f[3] = 0.0
        f[4] = 0.0
        f[5] = 0.0
        return
    turn_into_plane(&s[3], nx, ny, nz)
    turn_into_plane(&s[6], nx, ny, nz)
    vn = vx * nx + vy * ny + vz * nz
    tx = (vx - vn * nx) * p.dt
    ty = (vy - vn * ny) * p.dt
    tz = (vz - vn * nz) * p.dt
    inv_a = 1.0 / (1.0 + p.a_t)
    g = 2.0 * p.a_t * inv_a
    fx = (rbar * (tx + g * s[6]) - p.d_t * s[3]) / p.cc_t
    fy = (rbar * (ty + g * s[7]) - p.d_t * s[4]) / p.cc_t
    fz = (rbar * (tz + g * s[8]) - p.d_t * s[5]) / p.cc_t
    m2 = fx * fx + fy * fy + fz * fz
    cap = p.mu * f1
    if m2 > cap * cap:
        q = cap / sqrt(m2)
        fx *= q
        fy *= q
        fz *= q
    for d in range(3):
        ft0 = s[3 + d]
        s[3 + d] = fx if d == 0 else (fy if d == 1 else fz)
        s[6 + d] = ((1.0 - p.a_t) * s[6 + d] + p.hk_t / rbar * (s[3 + d] + ft0)) * inv_a
    f[0] = f1 * nx - fx
    f[1] = f1 * ny - fy
    f[2] = f1 * nz - fz
    f[3] = -(ny * fz - nz * fy)
    f[4] = -(nz * fx - nx * fz)
    f[5] = -(nx * fy - ny * fx)


cdef inline void fill_params(LawParams* p, double[::1] params, double dt) noexcept:
    p.a_n = params[0]
    p.cc_n = params[1]
    p.d_n = params[2]
    p.hk_n = params[3]
    p.a_t = params[4]
    p.cc_t = params[5]
    p.d_t = params[6]
    p.hk_t = params[7]
    p.mu = params[8]
    p.e_m = params[9]
    p.e_ms = params[10]
    p.dt = dt


cdef inline double pair_length(double ri, double rj) noexcept nogil:
    """Rbar = (r_i + r_j) / 2, the mean radius of the pair."""
    return 0.5 * (ri + rj)


include "_verlet.pxi"
include "_point_law.pxi"
