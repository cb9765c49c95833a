"""Compiled kernels (Cython). Only loops live here; the physics is documented in the Python twins.

Thread count: every kernel takes ``num_threads``; the package-wide default is
``get_num_threads()`` (OMP_NUM_THREADS if set, else the number of cores), changed with
``set_num_threads(n)``. Results do not depend on it (each loop writes per-item results only).
"""

import os

from . import _openmp

_NUM_THREADS = None


def openmp_enabled() -> bool:
    """True if the kernels were compiled with OpenMP (a 2-thread prange really used 2 threads)."""
    return _openmp.threads_that_ran(2) > 1


def get_num_threads() -> int:
    if _NUM_THREADS is not None:
        return _NUM_THREADS
    env = os.environ.get("OMP_NUM_THREADS", "")
    if env.strip().isdigit() and int(env) > 0:
        return int(env)
    return os.cpu_count() or 1


def set_num_threads(n: int) -> None:
    global _NUM_THREADS
    n = int(n)
    if n < 1:
        raise ValueError(f"num_threads = {n} is outside the valid range [1, inf)")
    _NUM_THREADS = n
