"""``StepContext``: what a contact law's kernel call needs from the engine, by name.

The engine builds one for each call of a law's ``engine_advance`` (once per chunk of steps, never
per step); the law passes the arrays on to its compiled kernel. Every array is the engine's own
(no copies): the kernel updates them in place.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .contact_table import ContactTable
from .state import ParticleState
from .walls import WallSet

__all__ = ["StepContext"]


@dataclass
class StepContext:
    """dt [s]; gravity (3,); half_skin_sq: (skin/2)^2, the drift that triggers a rebuild;
    state: the particles; x_ref (n, 3): positions at the last neighbour build; contacts: the pairs,
    their rows (the law's history and the engine's ``out``, ``ratio``, ``live``) and the
    per-particle lists; walls: the wall arrays; wall_rows: the law's (particle, wall) rows, each
    with n x n_walls rows (particle-major); part_ratio (n,): the stiffest wall contact of each
    particle (dt^2 k/m*); force, torque (n, 3); scratch (n, 7); step_count and t_offset (time =
    t_offset + step_count dt, for prescribed wall motion); damping: local damping share;
    num_threads; resume: the first step resumes at its forces (after a rebuild); tangential:
    False runs a law's normal part alone; fracture: the StoneFracture or None, and frac_normal
    (n, 3): each stone's open fracture plane (0: none or closed); frac_limit (n,): each stone's
    strength sigma_F while it may still fracture (inf once it may not; empty without fracture):
    a kernel stops the call at a step in which a stone contact exceeds sigma_F R0s^2 (Eq 8), so
    that no peak between the periodic checks is missed; frac_plane (n, 3): every fractured
    stone's plane, open or closed (0: intact), and frac_strength (n,) its sigma_F (both empty
    without fracture): the kernel opens and closes those planes at every step (§6.3) and leaves
    the state in frac_normal."""

    dt: float
    gravity: np.ndarray
    half_skin_sq: float
    state: ParticleState
    x_ref: np.ndarray
    contacts: ContactTable
    walls: WallSet
    wall_rows: dict
    part_ratio: np.ndarray
    force: np.ndarray
    torque: np.ndarray
    scratch: np.ndarray
    step_count: int
    t_offset: float
    damping: float
    num_threads: int
    resume: bool
    tangential: bool
    fracture: object
    frac_normal: np.ndarray
    frac_limit: np.ndarray
    frac_plane: np.ndarray
    frac_strength: np.ndarray
