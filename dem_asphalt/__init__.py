"""dem_asphalt: a Discrete Element Method toolkit for asphalt compaction.

Reimplements the framework of Olsson, Jelagin & Partl (2019): elastic stones in a viscoelastic
binder film (Lee-Radok + Hertz + JKR cohesion), Weibull stone fracture, compaction scenes.
SI units throughout (see dem_asphalt.units).
"""

from .contacts import BinderFilmContact, simulate_contact
from .materials import GRANITE, Binder, Stone

__version__ = "0.1.0"

__all__ = ["Binder", "BinderFilmContact", "GRANITE", "Stone", "simulate_contact", "__version__"]
