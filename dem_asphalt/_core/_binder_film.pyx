# cython: boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""Compiled twin of dem_asphalt.contacts.binder_film._step_numpy: one step over many contacts.

Every contact is independent (its own history row, its own outputs), so the loop is an OpenMP
prange with no shared writes: results are bitwise identical for any number of threads.
The equations are in dem_asphalt/contacts/binder_film.py; contact_step follows them line by line.

params layout (BinderFilmContact.kernel_parameters):
 0 t   1 C   2 gap   3 c_stone   4 c_other   5 g_stone   6 g_other   7 mu   8 F_c/R0b
 9 binder radius mode (0 film, 1 stone)   10 binder tangential (0 area, 1 mindlin)   11 c_t
 12 sheared thickness   13 mindlin binder factor   14 adhesive   15 wall
 16 twist (D18: the engine turns the stored vectors with the spins; a single contact has none)
 17 film shear in series with the stones' Mindlin spring, scaled as the contact shrinks (D17)
 18 h_s = film_stretch t, the length over which a parted bonded film's tension fades (D19)
 19 C_t = 8 pi / t_L^3, the confined film's thin-layer prefactor (D20; 0: the half-space film)
q holds nb Prony states per contact, or 2 nb with the confined film (the last nb on u3 = h^3)
"""

from cpython cimport array
from cython.parallel cimport prange

import array


include "_binder_film_law.pxi"


def step(const double[::1] params, const double[::1] g_i, double g_inf,
         const double[::1] e_i, const double[::1] phi_i,
         const double[::1] h, const double[:, ::1] radii, const double[:, ::1] psi,
         const double[:, ::1] ds, const double[:, ::1] normal,
         double[:, ::1] q, double[::1] h_prev, unsigned char[::1] bonded,
         unsigned char[::1] touching, double[:, ::1] t_inf, double[:, ::1] t_branch,
         double[:, ::1] t_stone, double[:, ::1] normal_prev,
         double[:, ::1] forces, double[:, ::1] f_tang, unsigned char[::1] status,
         int tangential, int num_threads=1):
    """Advance m contacts one step; returns the number of refused contacts.

    forces (m, 3) receives (F_normal, F_binder, F_stone) per contact, f_tang (m, 3) the force T,
    status (m,) 1 where the contact normal turned by >= 90 degrees in one step (that contact is
    left unchanged; the caller stops the run), else 0.
    """
    cdef Py_ssize_t m = h.shape[0]
    cdef Py_ssize_t k
    cdef Law L
    cdef Py_ssize_t n_bad = 0
    cdef double zero3[3]
    zero3[0] = 0.0
    zero3[1] = 0.0
    zero3[2] = 0.0
    fill_law(&L, params, g_inf, g_i.shape[0], tangential)
    if num_threads < 1:
        num_threads = 1
    cdef double[::1] weights = array.clone(array.array("d"), L.nb + 1, False)
    for k in range(L.nb):    # the branch weights G_i phi_i
        weights[k] = g_i[k] * phi_i[k]
    cdef const double* gp = &weights[0]
    cdef const double* ep = &e_i[0] if L.nb > 0 else zero3
    cdef double[::1] kn = array.clone(array.array("d"), m + 1, False)   # (not returned)
    with nogil:
        if tangential:
            for k in prange(m, schedule="static", num_threads=num_threads):
                status[k] = contact_step(&L, gp, ep, h[k], &radii[k, 0], &psi[k, 0], &ds[k, 0],
                                         &normal[k, 0], &q[k, 0], &h_prev[k],
                                         &bonded[k], &touching[k], &t_inf[k, 0],
                                         &t_branch[k, 0], &t_stone[k, 0],
                                         &normal_prev[k, 0], &forces[k, 0], &f_tang[k, 0], 1.0,
                                         0.0, &kn[k])
                n_bad += status[k]
        else:
            for k in prange(m, schedule="static", num_threads=num_threads):
                status[k] = contact_step(&L, gp, ep, h[k], &radii[k, 0], &psi[k, 0], zero3,
                                         zero3, &q[k, 0], &h_prev[k], &bonded[k],
                                         &touching[k], zero3, zero3, zero3, zero3, &forces[k, 0],
                                         &f_tang[k, 0], 1.0, 0.0, &kn[k])
    return n_bad
