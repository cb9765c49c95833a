# cython: boundscheck=False, wraparound=False
"""Whether the kernels were built with OpenMP, found without needing omp.h."""

from cython.parallel cimport prange, threadid


def threads_that_ran(int num_threads):
    """How many distinct threads executed a prange asked to run on ``num_threads``."""
    cdef int i
    cdef int seen[256]
    cdef int total = 0
    for i in range(256):
        seen[i] = 0
    with nogil:
        for i in prange(4096, schedule="static", num_threads=num_threads):
            seen[threadid() % 256] = 1
    for i in range(256):
        total += seen[i]
    return total
