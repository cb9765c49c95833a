"""Walls: infinite planes (fixed, moving, force-controlled or gyrating), cylinders (inside) and
finite rectangles (a loading strip), and ``WallSet``, the arrays the kernels read and write for
them together with the accessors scenes use (position, velocity, applied force, mass, gyration)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validate as v

__all__ = ["PlaneWall", "CylinderWall", "RectangleWall", "WallSet", "open_box"]


@dataclass
class PlaneWall:
    """An infinite plane through ``point`` with unit ``normal`` pointing into the domain.

    Prescribed motion: a constant ``velocity`` [m/s] (mass None). Force control: give it a
    ``mass`` [kg] and an applied ``force`` [N] (e.g. pressure x area x normal, pressing on the
    particles); it then moves along its normal under m a = (F_applied + F_particles) . n.
    Gyration (a plate whose normal is near +-z): ``gyration = (tilt [rad], angular speed [rad/s],
    phase [rad])`` prescribes n(t) = s (sin a cos(w t + p), sin a sin(w t + p), cos a), s the sign
    of the normal's z component (§9.3).
    """

    point: tuple = (0.0, 0.0, 0.0)
    normal: tuple = (0.0, 0.0, 1.0)
    velocity: tuple = (0.0, 0.0, 0.0)
    mass: float | None = None
    force: tuple = (0.0, 0.0, 0.0)
    gyration: tuple | None = None

    def __post_init__(self):
        p = v.finite_array("point", self.point, shape=(3,))
        n = v.finite_array("normal", self.normal, shape=(3,))
        length = float(np.linalg.norm(n))
        if length == 0.0:
            raise ValueError("normal = (0, 0, 0) is not a direction (valid: any non-zero vector)")
        self.point = p
        self.normal = n / length
        self.velocity = v.finite_array("velocity", self.velocity, shape=(3,))
        if self.mass is not None:
            self.mass = v.positive("mass", self.mass)
        self.force = v.finite_array("force", self.force, shape=(3,))
        if self.gyration is not None:
            g = v.finite_array("gyration", self.gyration, shape=(3,))
            v.in_range("gyration tilt", g[0], 0.0, math.pi / 2, hi_open=True)
            sign = 1.0 if self.normal[2] >= 0 else -1.0
            a, ph = g[0], g[2]
            self.normal = sign * np.array([math.sin(a) * math.cos(ph), math.sin(a) * math.sin(ph),
                                           math.cos(a)])
            self.gyration = g


@dataclass
class CylinderWall:
    """The inside of a circular cylinder: axis through ``point`` along ``axis``, radius [m];
    particles live inside. Contacts use the flat-wall law (the mould's curvature, R_c >> r, is
    neglected: a PLACEHOLDER approximation, about r/R_c on the contact radius)."""

    point: tuple = (0.0, 0.0, 0.0)
    axis: tuple = (0.0, 0.0, 1.0)
    radius: float = 0.05
    velocity: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        self.point = v.finite_array("point", self.point, shape=(3,))
        a = v.finite_array("axis", self.axis, shape=(3,))
        length = float(np.linalg.norm(a))
        if length == 0.0:
            raise ValueError("axis = (0, 0, 0) is not a direction (valid: any non-zero vector)")
        self.axis = a / length
        self.radius = v.positive("radius", self.radius)
        self.velocity = v.finite_array("velocity", self.velocity, shape=(3,))

    @property
    def normal(self):        # the kernels read the axis where a plane keeps its normal
        return self.axis


@dataclass
class RectangleWall:
    """A finite rectangle (a loading strip): centre ``point``, unit ``normal`` towards the
    particles, in-plane ``axis`` (made orthogonal to the normal), side lengths ``size`` = (along
    axis, along normal x axis) [m]; moved with a constant ``velocity``. Particles touch its face,
    edges and corners (closest point on the rectangle); it has no thickness, so it pushes from
    the side its normal points to."""

    point: tuple = (0.0, 0.0, 0.0)
    normal: tuple = (0.0, 0.0, -1.0)
    axis: tuple = (1.0, 0.0, 0.0)
    size: tuple = (0.05, 0.1)
    velocity: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        self.point = v.finite_array("point", self.point, shape=(3,))
        n = v.finite_array("normal", self.normal, shape=(3,))
        if float(np.linalg.norm(n)) == 0.0:
            raise ValueError("normal = (0, 0, 0) is not a direction (valid: any non-zero vector)")
        n = n / np.linalg.norm(n)
        a = v.finite_array("axis", self.axis, shape=(3,))
        a = a - (a @ n) * n
        if float(np.linalg.norm(a)) < 1e-12:
            raise ValueError(f"axis = {tuple(self.axis)} is parallel to the normal (valid: any "
                             "direction not parallel to it)")
        self.normal, self.axis = n, a / np.linalg.norm(a)
        size = v.finite_array("size", self.size, shape=(2,))
        if np.any(size <= 0):
            raise ValueError(f"size = {tuple(size)} is outside the valid range (0, inf) x (0, inf) m")
        self.size = size
        self.velocity = v.finite_array("velocity", self.velocity, shape=(3,))

    @property
    def area(self) -> float:
        return float(self.size[0] * self.size[1])


def open_box(width: float, depth: float | None = None) -> list[PlaneWall]:
    """Floor z = 0 and four side walls at x = 0, width and y = 0, depth (no lid)."""
    w = v.positive("width", width)
    d = w if depth is None else v.positive("depth", depth)
    return [PlaneWall((0, 0, 0), (0, 0, 1)), PlaneWall((0, 0, 0), (1, 0, 0)),
            PlaneWall((w, 0, 0), (-1, 0, 0)), PlaneWall((0, 0, 0), (0, 1, 0)),
            PlaneWall((0, d, 0), (0, -1, 0))]


class WallSet:
    """The walls of a simulation as the arrays its kernels read and write.

    point, normal (a cylinder: its axis), velocity (nw, 3); shape (nw, 9): cylinder radius, u1 (3),
    u2 (3) and the half sides of a rectangle; gyration (nw, 4): tilt (-1: none), angular speed,
    phase, sign of n_z; inv_mass (nw,) (0: prescribed motion) and applied (nw, 3) of
    force-controlled walls; energy (nw, 5): per wall the last force on the particles, its work
    and a gyrating plate's turning power; pp (n, 3 nw): force of each wall on each particle;
    touch (n, nw): 1 where a (particle, wall) row may be nonzero.
    """

    ARRAYS = ("point", "normal", "velocity", "shape", "gyration", "inv_mass", "applied", "energy",
              "pp", "touch")

    def __init__(self, walls, n_particles: int):
        walls = list(walls)
        for k, w in enumerate(walls):
            if not isinstance(w, (PlaneWall, CylinderWall, RectangleWall)):
                raise ValueError(f"walls[{k}] must be a PlaneWall, CylinderWall or RectangleWall, "
                                 f"got {w!r}")
        self.walls = walls
        nw, n = len(walls), int(n_particles)
        self.point = np.ascontiguousarray([w.point for w in walls], dtype=float).reshape(nw, 3)
        self.normal = np.ascontiguousarray([w.normal for w in walls], dtype=float).reshape(nw, 3)
        self.velocity = np.ascontiguousarray([w.velocity for w in walls], dtype=float).reshape(nw, 3)
        self.shape = np.zeros((nw, 9))
        for k, w in enumerate(walls):
            if isinstance(w, CylinderWall):
                self.shape[k, 0] = w.radius
            elif isinstance(w, RectangleWall):
                self.shape[k, 1:4] = w.axis
                self.shape[k, 4:7] = np.cross(w.normal, w.axis)
                self.shape[k, 7:9] = 0.5 * w.size
        rows = []
        for w in walls:
            g = getattr(w, "gyration", None)
            rows.append((-1.0, 0.0, 0.0, 1.0) if g is None else
                        (g[0], g[1], g[2], 1.0 if w.normal[2] >= 0 else -1.0))
        self.gyration = np.ascontiguousarray(rows, dtype=float).reshape(nw, 4)
        self.inv_mass = np.array([1.0 / w.mass if getattr(w, "mass", None) else 0.0 for w in walls],
                                 dtype=float).reshape(nw)
        self.applied = np.ascontiguousarray([getattr(w, "force", np.zeros(3)) for w in walls],
                                            dtype=float).reshape(nw, 3)
        self.energy = np.zeros((nw, 5))
        self.pp = np.zeros((n, 3 * nw))
        self.touch = np.zeros((n, nw), dtype=np.uint8)

    def __len__(self) -> int:
        return len(self.walls)

    def __iter__(self):
        return iter(self.walls)

    def __getitem__(self, k: int):
        return self.walls[k]

    def state(self) -> dict:
        """The arrays by name (a checkpoint's part)."""
        return {k: getattr(self, k) for k in self.ARRAYS}

    def restore(self, arrays: dict) -> None:
        for k in self.ARRAYS:
            a = np.ascontiguousarray(arrays[k]).copy()
            if a.shape != getattr(self, k).shape:
                raise ValueError(f"walls: the checkpoint's {k} has shape {a.shape}, these walls "
                                 f"{getattr(self, k).shape} (give the walls of the saved run)")
            setattr(self, k, a)

    # --- what scenes read and set --------------------------------------------------------------
    def force_on(self, k: int) -> np.ndarray:
        """Total force of the particles on wall k [N] (3,), from the last step."""
        return -self.pp.reshape(self.pp.shape[0], len(self), 3)[:, k, :].sum(axis=0)

    def mass(self, k: int) -> float | None:
        """Mass of force-controlled wall k [kg] (None: prescribed motion)."""
        return 1.0 / self.inv_mass[k] if self.inv_mass[k] > 0.0 else None

    def set_mass(self, k: int, mass: float) -> None:
        """Make wall k force-controlled with this mass [kg] (its applied force stays)."""
        self.inv_mass[k] = 1.0 / v.positive("mass", mass)

    def set_force(self, k: int, force) -> None:
        if self.inv_mass[k] == 0.0:
            raise ValueError(f"wall {k} has no mass: it is not force-controlled")
        self.applied[k] = v.finite_array("force", force, shape=(3,))

    def set_gyration(self, k: int, tilt: float, omega: float, phase: float, time: float) -> None:
        v.in_range("tilt", tilt, 0.0, math.pi / 2, hi_open=True)
        sign = self.gyration[k, 3] if self.gyration[k, 0] >= 0 else (
            1.0 if self.normal[k, 2] >= 0 else -1.0)
        self.gyration[k] = (tilt, v.real("omega", omega), v.real("phase", phase), sign)
        ph = omega * time + phase
        self.normal[k] = sign * np.array([math.sin(tilt) * math.cos(ph),
                                          math.sin(tilt) * math.sin(ph), math.cos(tilt)])

    def geometry(self, x, radius):
        """Overlaps (n, nw) and unit normals from each wall to each particle (n, nw, 3), as the
        kernels compute them (plane, cylinder, rectangle)."""
        n, nw = x.shape[0], len(self)
        out, nrm = np.empty((n, nw)), np.empty((n, nw, 3))
        for e in range(nw):
            d = x - self.point[e]
            a = self.normal[e]
            sh = self.shape[e]
            if sh[0] > 0.0:      # cylinder: R - (R_c - rho)
                radial = d - np.outer(d @ a, a)
                rho = np.linalg.norm(radial, axis=1)
                out[:, e] = radius - (sh[0] - rho)
                nrm[:, e] = -radial / np.maximum(rho, 1e-300)[:, None]
            elif sh[7] > 0.0:    # rectangle: R - |x - closest point|
                s1 = np.clip(d @ sh[1:4], -sh[7], sh[7])
                s2 = np.clip(d @ sh[4:7], -sh[8], sh[8])
                gap = d - np.outer(s1, sh[1:4]) - np.outer(s2, sh[4:7])
                dist = np.linalg.norm(gap, axis=1)
                out[:, e] = radius - dist
                nrm[:, e] = np.where(dist[:, None] > 0, gap / np.maximum(dist, 1e-300)[:, None], a)
            else:
                out[:, e] = radius - d @ a
                nrm[:, e] = a
        return out, nrm
