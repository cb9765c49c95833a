# cython: boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""Compiled time stepping for the linear spring-dashpot law (dem_asphalt/contacts/linear_spring.py,
the example of docs/adding_a_contact_law.md).

The law alone lives here (contact_force and its parameters); the step -- pair forces in
parallel, the fixed-order reduction per particle, walls, kicks and drift, the status codes -- is
the shared one of _verlet.pxi and _point_law.pxi (as for _hertz_mindlin.pyx).
"""

from cpython cimport array
from cython.parallel cimport parallel, prange, threadid
from libc.math cimport sqrt

import array

include "_tangent_plane.pxi"


cdef enum:
    NH = 3                   # the tangential spring displacement xi


cdef struct LawParams:
    double k_n, k_t, zeta, mu, dt


cdef inline void contact_force(const LawParams* p, double delta, double r_eff, double m_eff,
                               double nx, double ny, double nz, double vx, double vy, double vz,
                               double* xi, double* f, double* ratio) noexcept nogil:
    """f[0:3] = F_n n + F_t on the first body, f[3:6] = n x F_t (LinearSpring.pair_force).

    F_n = k_n delta - 2 zeta sqrt(k_n m*) v_n; xi += v_t dt (turned into the tangent plane with
    its magnitude kept), F_t = -k_t xi, |F_t| <= mu |F_n| with xi truncated to the cap."""
    cdef double vn = vx * nx + vy * ny + vz * nz
    cdef double f_n = p.k_n * delta - 2.0 * p.zeta * sqrt(p.k_n * m_eff) * vn
    ratio[0] = p.dt * p.dt * p.k_n / m_eff
    cdef double fx = 0.0, fy = 0.0, fz = 0.0, fs2, cap, q
    if p.mu > 0.0:
        turn_into_plane(xi, nx, ny, nz)
        xi[0] += (vx - vn * nx) * p.dt
        xi[1] += (vy - vn * ny) * p.dt
        xi[2] += (vz - vn * nz) * p.dt
        fx = -p.k_t * xi[0]
        fy = -p.k_t * xi[1]
        fz = -p.k_t * xi[2]
        fs2 = fx * fx + fy * fy + fz * fz
        cap = p.mu * (f_n if f_n > 0.0 else -f_n)
        if fs2 > cap * cap:
            q = cap / sqrt(fs2)
            xi[0] *= q
            xi[1] *= q
            xi[2] *= q
            fx *= q
            fy *= q
            fz *= q
    f[0] = f_n * nx + fx
    f[1] = f_n * ny + fy
    f[2] = f_n * nz + fz
    f[3] = ny * fz - nz * fy
    f[4] = nz * fx - nx * fz
    f[5] = nx * fy - ny * fx


cdef inline void fill_params(LawParams* p, double[::1] params, double dt) noexcept:
    p.k_n = params[0]
    p.k_t = params[1]
    p.zeta = params[2]
    p.mu = params[3]
    p.dt = dt


cdef inline double pair_length(double ri, double rj) noexcept nogil:
    return ri * rj / (ri + rj)


include "_verlet.pxi"
include "_point_law.pxi"
