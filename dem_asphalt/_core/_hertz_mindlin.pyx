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
dem_asphalt/contacts/hertz_mindlin.py (the NumPy reference of one pair). This file holds the
law (contact_force); the step is in _point_law.pxi, which the Burgers kernel shares.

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

include "_tangent_plane.pxi"


cdef enum:
    NH = 3                   # the Mindlin spring displacement xi


cdef struct LawParams:
    double y_star, g_star, beta, mu, dt
    double c_n, c_t          # -2 sqrt(5/6) beta sqrt(2 Y*) and -2 sqrt(5/6) beta sqrt(8 G*)


cdef inline void contact_force(const LawParams* p, double delta, double r_eff, double m_eff,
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
    turn_into_plane(xi, nx, ny, nz)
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


cdef inline void fill_params(LawParams* p, double[::1] params, double dt) noexcept:
    p.y_star = params[0]
    p.g_star = params[1]
    p.beta = params[2]
    p.mu = params[3]
    p.dt = dt
    p.c_n = -1.8257418583505538 * p.beta * sqrt(2.0 * p.y_star)      # 2 sqrt(5/6)
    p.c_t = -1.8257418583505538 * p.beta * sqrt(8.0 * p.g_star)


cdef inline double pair_length(double ri, double rj) noexcept nogil:
    """R* = r_i r_j / (r_i + r_j)."""
    return ri * rj / (ri + rj)


include "_verlet.pxi"
include "_point_law.pxi"
