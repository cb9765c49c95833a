"""Units policy: SI inside (m, kg, s, N, Pa, J); conversions only at the edges.

A name carries a unit only when it is not SI: ``temperature_c``, ``sieve_mm``, ``rate_mm_per_min``.
These helpers make the edges explicit in notebooks and on the command line.
"""

GRAVITY = 9.81  # m/s^2, standard gravity as used by the peers' benchmark scene

MM = 1e-3  # m
MPA = 1e6  # Pa
GPA = 1e9  # Pa
KPA = 1e3  # Pa
MM_PER_MIN = 1e-3 / 60.0  # m/s


def mm(x):
    """Millimetres to metres."""
    return x * MM


def to_mm(x):
    """Metres to millimetres."""
    return x / MM


def mpa(x):
    """Megapascals to pascals."""
    return x * MPA


def to_mpa(x):
    """Pascals to megapascals."""
    return x / MPA


def mm_per_min(x):
    """Millimetres per minute to metres per second."""
    return x * MM_PER_MIN


def celsius_to_kelvin(temperature_c):
    return temperature_c + 273.15
