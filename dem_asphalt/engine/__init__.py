"""The DEM engine, one idea per module: the particles (state.py), walls (walls.py), the
neighbour list and its contact table (neighbours.py, contact_table.py), what a law's kernel is
handed (context.py), fracture checks (fracture_checks.py), checkpoints (checkpoint.py), the
thread count of each call (threads.py) and the time-stepping loop (simulation.py)."""

from .contact_table import ContactTable
from .context import StepContext
from .neighbours import brute_force_pairs, verlet_pairs
from .simulation import InstabilityError, Simulation, critical_time_step
from .state import ParticleState
from .threads import SlowThreadsWarning
from .walls import CylinderWall, PlaneWall, RectangleWall, WallSet, open_box

__all__ = ["ContactTable", "CylinderWall", "InstabilityError", "ParticleState", "PlaneWall", "RectangleWall",
           "Simulation", "SlowThreadsWarning", "StepContext", "WallSet",
           "brute_force_pairs", "critical_time_step", "open_box", "verlet_pairs"]
