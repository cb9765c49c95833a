"""The DEM engine: particle state, neighbour search, walls, compiled time stepping."""

from .contact_table import ContactTable
from .neighbours import brute_force_pairs, verlet_pairs
from .simulation import (
    CylinderWall,
    InstabilityError,
    ParticleState,
    PlaneWall,
    RectangleWall,
    Simulation,
    critical_time_step,
    open_box,
)

__all__ = ["ContactTable", "CylinderWall", "InstabilityError", "ParticleState", "PlaneWall", "RectangleWall",
           "Simulation",
           "brute_force_pairs", "critical_time_step", "open_box", "verlet_pairs"]
