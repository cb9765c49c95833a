# A stored tangential vector carried into the contact's current tangent plane (included, not
# imported: _hertz_mindlin.pyx, _burgers_engine.pyx; the caller cimports sqrt).


cdef inline void turn_into_plane(double* q, double nx, double ny, double nz) noexcept nogil:
    """q minus its normal part, with its magnitude kept (zero stays zero)."""
    cdef double mag0 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2]
    cdef double qn, mag1, sc
    if mag0 > 0.0:
        qn = q[0] * nx + q[1] * ny + q[2] * nz
        q[0] -= qn * nx
        q[1] -= qn * ny
        q[2] -= qn * nz
        mag1 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2]
        if mag1 > 0.0:
            sc = sqrt(mag0 / mag1)
            q[0] *= sc
            q[1] *= sc
            q[2] *= sc
