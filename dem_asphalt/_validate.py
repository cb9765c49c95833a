"""Input checks shared by every public constructor.

Every check raises ``ValueError`` whose message names the parameter, the offending value and the
valid range. Nothing is clipped: a value outside its range is refused.
"""

from __future__ import annotations

import math

import numpy as np


def _fmt(value) -> str:
    return repr(value) if not isinstance(value, float) else f"{value:.6g}"


def real(name: str, value) -> float:
    """Return ``value`` as a finite float, or raise naming ``name`` (a bool is not a number)."""
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {_fmt(x)}")
    return x


def positive(name: str, value) -> float:
    """A finite number > 0."""
    x = real(name, value)
    if not x > 0.0:
        raise ValueError(f"{name} = {_fmt(x)} is outside the valid range (0, inf)")
    return x


def non_negative(name: str, value) -> float:
    """A finite number >= 0."""
    x = real(name, value)
    if not x >= 0.0:
        raise ValueError(f"{name} = {_fmt(x)} is outside the valid range [0, inf)")
    return x


def in_range(name: str, value, lo: float, hi: float, *, lo_open=False, hi_open=False) -> float:
    """A finite number in the interval lo..hi (open or closed at each end)."""
    x = real(name, value)
    ok_lo = x > lo if lo_open else x >= lo
    ok_hi = x < hi if hi_open else x <= hi
    if not (ok_lo and ok_hi):
        lb = "(" if lo_open else "["
        rb = ")" if hi_open else "]"
        raise ValueError(f"{name} = {_fmt(x)} is outside the valid range {lb}{lo:g}, {hi:g}{rb}")
    return x


def flag(name: str, value) -> bool:
    """A switch: True or False (numpy's bools too; 1, "yes" or None are refused, not read as one)."""
    if value is not True and value is not False and not isinstance(value, np.bool_):
        raise ValueError(f"{name} = {value!r} is outside the valid range: True or False")
    return bool(value)


def choice(name: str, value, options: tuple) -> str:
    if value not in options:
        raise ValueError(f"{name} = {value!r} is not one of the valid options {options}")
    return value


def finite_array(name: str, value, *, shape: tuple | None = None, ndim: int | None = None):
    """A float64 array with only finite entries (and the given shape or number of dimensions)."""
    a = np.asarray(value, dtype=np.float64)
    if ndim is not None and a.ndim != ndim:
        raise ValueError(f"{name} must have {ndim} dimension(s), got shape {a.shape}")
    if shape is not None:
        for k, (got, want) in enumerate(zip(a.shape, shape, strict=False)):
            if want is not None and got != want:
                raise ValueError(
                    f"{name} has shape {a.shape}; axis {k} must have length {want} "
                    f"(expected shape {tuple('any' if s is None else s for s in shape)})"
                )
        if len(a.shape) != len(shape):
            raise ValueError(f"{name} has shape {a.shape}, expected {len(shape)} dimension(s)")
    bad = ~np.isfinite(a)
    if bad.any():
        idx = np.argwhere(bad)[0]
        where = tuple(int(i) for i in idx)
        raise ValueError(
            f"{name} must be finite everywhere; entry {where} is {a[where]!r} "
            f"(valid range: finite real numbers)"
        )
    return a


def contact_law(name: str, law, methods=("new_history", "contact_step")):
    """A single-contact law (contacts/protocol.py): an object with ``methods``."""
    missing = [m for m in methods if not callable(getattr(law, m, None))]
    if missing:
        raise ValueError(f"{name} must be a contact law (contacts/protocol.py: BinderFilmContact, "
                         f"BurgersContact, HertzMindlin, ...), got {law!r}: it has no "
                         f"{', '.join(missing)}")
    return law
