"""The time-stepping engine: particles, walls, the Verlet list and its contact table, compiled
velocity-Verlet steps.

One ``Simulation.run`` calls the compiled ``advance`` once per recorder interval (never once per
step); ``advance`` returns early only when the Verlet list must be rebuilt (a drift took a
particle more than half the skin from its position of the last build: the list is rebuilt
before that step's forces, and the kernel resumes the step there) or when the run has gone
unstable, which stops it with a diagnostic naming the contact and the time step against its
critical value, or the particle that drifted more than half the skin in one step. Walls are
checked only by the particles within the skin of them at the last build (all particles check a
wall that moves).

Mass scaling (PHYSICS D12): inertia (mass and moment of inertia) is multiplied by S, gravity acts
on the true mass. Laws: Hertz-Mindlin (the peers' benchmark) and the binder-film law (with the
fracture factors psi of fractured stones, PHYSICS §6.3). Per-pair state lives in a ContactTable
(contact_table.py); per (particle, wall) state in rows of n x n_walls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import _validate as v
from ..contacts.binder_film import BinderFilmContact
from ..contacts.burgers import STATE_WIDTH, BurgersContact, BurgersHistory
from ..contacts.hertz_mindlin import HertzMindlin
from ..fracture import FractureState, StoneFracture
from .contact_table import ContactTable

__all__ = ["ParticleState", "PlaneWall", "CylinderWall", "RectangleWall", "Simulation",
           "InstabilityError", "critical_time_step", "open_box"]


class InstabilityError(FloatingPointError):
    """The explicit integration would diverge; the message names the contact and dt."""


def _strengths(strength, n: int) -> np.ndarray:
    """Weibull strengths [Pa], one per particle, each > 0."""
    sf = np.ascontiguousarray(v.finite_array("strength", strength, shape=(n,)))
    if np.any(sf <= 0):
        k = int(np.argmin(sf))
        raise ValueError(f"strength[{k}] = {sf[k]:g} Pa is outside the valid range (0, inf) Pa")
    return sf


@dataclass
class ParticleState:
    """Solid spheres as a structure of float64 arrays (SI units).

    x, v, omega (n, 3); radius (n,) the contact (DEM) radius; stone_radius (n,) the stone inside it
    (default: the whole particle; with the binder-film law radius = stone_radius + t); density
    [kg/m^3] of the stones and film_density of the film shell (default: the stone density,
    PLACEHOLDER); mass_scaling S > 0 multiplies the inertial mass and moment of inertia
    (I = 2/5 m r^2), not the weight (PHYSICS D12). strength (n,) [Pa]: each stone's Weibull
    strength sigma_F (Eq 7; None: no fracture model), fracture_state: the fracture planes and
    counts (default: every stone intact).
    """

    x: np.ndarray
    radius: np.ndarray
    density: float = 2650.0
    mass_scaling: float = 1.0
    v: np.ndarray | None = None
    omega: np.ndarray | None = None
    stone_radius: np.ndarray | None = None
    film_density: float | None = None
    strength: np.ndarray | None = None
    fracture_state: FractureState | None = None
    mass: np.ndarray = field(init=False)
    inertial_mass: np.ndarray = field(init=False)
    inertia: np.ndarray = field(init=False)

    def __post_init__(self):
        self.x = np.ascontiguousarray(v.finite_array("x", self.x, shape=(None, 3)))
        n = self.x.shape[0]
        self.radius = np.ascontiguousarray(v.finite_array("radius", self.radius, shape=(n,)))
        if np.any(self.radius <= 0):
            k = int(np.argmin(self.radius))
            raise ValueError(f"radius[{k}] = {self.radius[k]:g} is outside the valid range (0, inf)")
        self.density = v.positive("density", self.density)
        self.mass_scaling = v.positive("mass_scaling", self.mass_scaling)
        self.v = np.zeros((n, 3)) if self.v is None else np.ascontiguousarray(
            v.finite_array("v", self.v, shape=(n, 3)))
        self.omega = np.zeros((n, 3)) if self.omega is None else np.ascontiguousarray(
            v.finite_array("omega", self.omega, shape=(n, 3)))
        if self.stone_radius is None:
            self.stone_radius = self.radius.copy()
        self.stone_radius = np.ascontiguousarray(
            v.finite_array("stone_radius", self.stone_radius, shape=(n,)))
        if np.any(self.stone_radius <= 0) or np.any(self.stone_radius > self.radius):
            raise ValueError("stone_radius must lie in the valid range (0, radius]")
        rho_f = self.density if self.film_density is None else v.positive("film_density", self.film_density)
        vol_s = 4.0 / 3.0 * math.pi * self.stone_radius**3
        self.mass = self.density * vol_s + rho_f * (4.0 / 3.0 * math.pi * self.radius**3 - vol_s)
        self.inertial_mass = self.mass_scaling * self.mass
        self.inertia = 0.4 * self.inertial_mass * self.radius**2
        if self.strength is not None:
            self.strength = _strengths(self.strength, n)
        if self.fracture_state is None:
            self.fracture_state = FractureState.intact(n)
        elif self.fracture_state.count.shape != (n,) or self.fracture_state.normal.shape != (n, 3):
            raise ValueError(f"fracture_state must hold {n} stones (normal (n, 3), count (n,))")

    @property
    def n(self) -> int:
        return self.x.shape[0]

    @classmethod
    def from_stones(cls, x, stone_radius, film_thickness: float, **kw) -> ParticleState:
        """Particles of the binder-film model: DEM radius = stone radius + film thickness t."""
        r = np.asarray(stone_radius, dtype=float)
        t = v.non_negative("film_thickness", film_thickness)
        return cls(x, r + t, stone_radius=r, **kw)


@dataclass
class PlaneWall:
    """An infinite plane through ``point`` with unit ``normal`` pointing into the domain.

    Prescribed motion: a constant ``velocity`` [m/s] (mass None). Force control: give it a
    ``mass`` [kg] and an applied ``force`` [N] (e.g. pressure x area x normal, pressing on the
    particles); it then moves along its normal under m a = (F_applied + F_particles) . n.
    Gyration (a plate whose normal is near +-z): ``gyration = (tilt [rad], angular speed [rad/s],
    phase [rad])`` prescribes n(t) = s (sin a cos(w t + p), sin a sin(w t + p), cos a), s the sign
    of the normal's z component (PHYSICS §9.3).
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


def _wall_arrays(walls):
    """Point, normal (cylinder: axis), velocity (nw, 3) and the shape rows (nw, 9):
    (cylinder radius, u1 (3), u2 (3), half side 1, half side 2) of the kernels."""
    nw = len(walls)
    point = np.ascontiguousarray([w.point for w in walls], dtype=float).reshape(nw, 3)
    normal = np.ascontiguousarray([w.normal for w in walls], dtype=float).reshape(nw, 3)
    velocity = np.ascontiguousarray([w.velocity for w in walls], dtype=float).reshape(nw, 3)
    shape = np.zeros((nw, 9))
    for k, w in enumerate(walls):
        if isinstance(w, CylinderWall):
            shape[k, 0] = w.radius
        elif isinstance(w, RectangleWall):
            shape[k, 1:4] = w.axis
            shape[k, 4:7] = np.cross(w.normal, w.axis)
            shape[k, 7:9] = 0.5 * w.size
    return point, normal, velocity, shape


def _wall_gyration(walls) -> np.ndarray:
    """Rows (tilt, angular speed, phase, sign of n_z); tilt -1 for walls that do not gyrate."""
    rows = []
    for w in walls:
        g = getattr(w, "gyration", None)
        if g is None:
            rows.append((-1.0, 0.0, 0.0, 1.0))
        else:
            rows.append((g[0], g[1], g[2], 1.0 if w.normal[2] >= 0 else -1.0))
    return np.ascontiguousarray(rows, dtype=float).reshape(len(walls), 4)


def _wall_controls(walls):
    """1/mass (0: prescribed motion) and the applied force of each wall."""
    nw = len(walls)
    inv = np.array([1.0 / w.mass if getattr(w, "mass", None) else 0.0 for w in walls], dtype=float)
    applied = np.ascontiguousarray([getattr(w, "force", np.zeros(3)) for w in walls],
                                   dtype=float).reshape(nw, 3)
    return inv.reshape(nw), applied


def open_box(width: float, depth: float | None = None) -> list[PlaneWall]:
    """Floor z = 0 and four side walls at x = 0, width and y = 0, depth (no lid)."""
    w = v.positive("width", width)
    d = w if depth is None else v.positive("depth", depth)
    return [PlaneWall((0, 0, 0), (0, 0, 1)), PlaneWall((0, 0, 0), (1, 0, 0)),
            PlaneWall((w, 0, 0), (-1, 0, 0)), PlaneWall((0, 0, 0), (0, 1, 0)),
            PlaneWall((0, d, 0), (0, -1, 0))]


def _stone_moduli(law):
    """(E, nu, pair E*) of the contact's elastic part, for either law."""
    if isinstance(law, HertzMindlin):
        return law.youngs_modulus, law.poisson_ratio, law.y_star
    st = law.stone
    return st.youngs_modulus, st.poisson_ratio, st.plane_strain_modulus / 2.0


def critical_time_step(state: ParticleState, law, max_overlap_ratio: float = 0.01):
    """Time-step estimates [s] for the stiffest expected contact (PHYSICS §10.1).

    rayleigh: pi r sqrt(rho_inertial / G) / (0.1631 nu + 0.8766) for the smallest particle;
    stiffness: 2 sqrt(m* / k) with k = 2 Y* sqrt(R* delta) at delta = max_overlap_ratio * r
    (the smallest pair of equal spheres). The explicit scheme diverges beyond ``stiffness``.
    """
    if isinstance(law, BurgersContact):
        return _burgers_time_step(state, law)
    e, nu, y_star = _stone_moduli(law)
    k = int(np.argmin(state.stone_radius))
    r = float(state.stone_radius[k])
    g = e / (2 * (1 + nu))
    rho = state.density * state.mass_scaling
    rayleigh = math.pi * r * math.sqrt(rho / g) / (0.1631 * nu + 0.8766)
    m_eff = 0.5 * state.inertial_mass[k]
    kn = 2 * y_star * math.sqrt(0.5 * r * max_overlap_ratio * r)
    return {"rayleigh": rayleigh, "stiffness": 2 * math.sqrt(m_eff / kn)}


def _burgers_time_step(state: ParticleState, law: BurgersContact):
    """Burgers law (PHYSICS §8): a fast load locks the Kelvin dashpot, so the instantaneous
    stiffness is K_m = E_m Rbar; stiffness: 2 sqrt(m*/K_m) for the pair of the smallest (DEM)
    radius, whose ratio m*/K_m is the smallest (m* ~ r^3, K_m ~ r); rayleigh from the Maxwell
    modulus and the law's Poisson ratio and density (scaled by the mass scaling)."""
    k = int(np.argmin(state.radius))
    r = float(state.radius[k])
    m_eff = 0.5 * state.inertial_mass[k]
    nu = law.poisson_ratio
    g = law.maxwell_modulus / (2 * (1 + nu))
    rayleigh = math.pi * r * math.sqrt(law.density * state.mass_scaling / g) / (0.1631 * nu + 0.8766)
    return {"rayleigh": rayleigh, "stiffness": law.critical_stiffness_step(m_eff, r)}


class Simulation:
    """Particles + a contact law (HertzMindlin, BinderFilmContact or BurgersContact) + walls,
    advanced by compiled velocity-Verlet steps (one kernel per law).

    dt [s] > 0; gravity (3,) [m/s^2]; skin [m] of the Verlet list (default 0.1 of the smallest
    radius); num_threads (default: the package setting). Results do not depend on num_threads.
    Binder-film law only: fracture (a StoneFracture) with strength (n,) [Pa], checked every
    fracture_every steps; tangential=False for the normal law alone. Model only what a scene
    needs: without fracture no checks run; HertzMindlin or BurgersContact with friction 0 skip
    tangential work.
    """

    def __init__(self, state: ParticleState, law: HertzMindlin, *, dt: float, walls=(),
                 gravity=(0.0, 0.0, -9.81), skin: float | None = None, num_threads: int | None = None,
                 fracture: StoneFracture | None = None, strength=None, fracture_every: int = 50,
                 tangential: bool = True):
        from .._core import get_num_threads

        if not isinstance(law, (HertzMindlin, BinderFilmContact, BurgersContact)):
            raise ValueError("law must be a HertzMindlin, a BinderFilmContact or a BurgersContact, "
                             f"got {law!r}")
        if isinstance(law, BinderFilmContact):
            film = state.radius - state.stone_radius
            if np.any(np.abs(film - law.film_thickness) > 1e-12 * state.radius):
                raise ValueError("with the binder-film law every particle's radius must be its stone "
                                 f"radius + film_thickness = {law.film_thickness:g} m "
                                 "(use ParticleState.from_stones)")
        self.state = state
        self.law = law
        self.dt = v.positive("dt", dt)
        limit = critical_time_step(state, law)["stiffness"]
        if self.dt > limit:
            raise ValueError(
                f"dt = {self.dt:.3g} s is outside the valid range (0, {limit:.3g}] s: the critical "
                "time step 2 sqrt(m*/k) of the stiffest expected contact (the smallest particles at "
                "an overlap of 1 % of their radius)")
        self.gravity = v.finite_array("gravity", gravity, shape=(3,))
        self.skin = v.positive("skin", 0.1 * float(state.radius.min()) if skin is None else skin)
        self.num_threads = int(num_threads or get_num_threads())
        if self.num_threads < 1:
            raise ValueError(f"num_threads = {num_threads} is outside the valid range [1, inf)")
        walls = list(walls)
        for k, w in enumerate(walls):
            if not isinstance(w, (PlaneWall, CylinderWall, RectangleWall)):
                raise ValueError(f"walls[{k}] must be a PlaneWall, CylinderWall or RectangleWall, "
                                 f"got {w!r}")
        self.walls = walls
        nw = len(walls)
        self._wall_point, self._wall_normal, self._wall_velocity, self._wall_shape = _wall_arrays(walls)
        self._wall_inv_mass, self._wall_applied = _wall_controls(walls)
        self._wall_gyration = _wall_gyration(walls)
        self._wall_pp = np.zeros((state.n, 3 * nw))
        self._wall_energy = np.zeros((nw, 5))   # per wall: last force on the particles, work, power
                                                 # of a gyrating plate's turning
        n = state.n
        self._burgers = isinstance(law, BurgersContact)
        self._hist_width = STATE_WIDTH if self._burgers else 3     # per contact: Burgers state, or xi
        self.wall_xi = np.zeros((n, self._hist_width * nw))
        self._wall_touch = np.zeros((n, nw), dtype=np.uint8)   # 1: the row may be nonzero
        self.force = np.zeros((n, 3))
        self.torque = np.zeros((n, 3))
        self._scratch = np.zeros((n, 7))
        self._part_ratio = np.zeros(n)
        self.step_count = 0
        self.time = 0.0
        self._t_offset = 0.0        # time = t_offset + step_count dt (dt may change: set_mass_scaling)
        self.rebuilds = 0
        self._resume = False    # True: the next step has drifted, the kernel starts at its forces
        self.damping = 0.0      # local damping share in [0, 1): settling only (PHYSICS §9.1)
        self._binder = isinstance(law, BinderFilmContact)
        # binder-film law: tangential=False runs the normal law only (no tangential state, no
        # torques: a scene that needs no tangential physics does not pay for it)
        self.tangential = bool(tangential)
        if not self.tangential and not self._binder:
            raise ValueError("tangential=False is for the binder-film law; give HertzMindlin or "
                             "BurgersContact friction=0 for a frictionless scene")
        self.contacts = ContactTable(n, self._new_contact_rows)
        if self._binder:
            self.wall_history = law.new_history(n * nw)
            self.wall_forces = np.zeros((n * nw, 3))
            self.wall_tangential = np.zeros((n * nw, 3))
        # fracture (binder-film law only; model only what a scene needs: None = no checks)
        self.fracture = fracture
        self.fracture_events: list[tuple[int, int]] = []     # (step, stone)
        self._frac_normal = np.zeros((n, 3))
        self.fracture_every = int(fracture_every)
        if fracture is not None:
            if not self._binder:
                raise ValueError("fracture needs the binder-film law (the Hertz-Mindlin and Burgers "
                                 "kernels have no fracture factors)")
            if not isinstance(fracture, StoneFracture):
                raise ValueError(f"fracture must be a StoneFracture, got {fracture!r}")
            if strength is not None:
                state.strength = _strengths(strength, n)
            if state.strength is None:
                raise ValueError("fracture needs strength: one Weibull strength [Pa] per particle "
                                 "(ParticleState.strength or the strength argument)")
            if self.fracture_every < 1:
                raise ValueError(f"fracture_every = {fracture_every} is outside the valid range "
                                 "[1, inf)")
        self._rebuild()
        self._compute_initial_forces()
        self._energy0 = None
        self._energy0 = self.energy()

    # --- neighbour list and contact history ------------------------------------------------------
    def _new_contact_rows(self, k: int) -> dict:
        """Fresh rows of k contacts: the law's history, and the engine's force record ``out``
        (force on the first body (3), n x F_t (3)) and stability ratio dt^2 k / m*."""
        rows = {"out": np.zeros((k, 6)), "ratio": np.zeros(k)}
        if self._binder:
            rows.update(vars(self.law.new_history(k)))
            rows["forces"] = np.zeros((k, 3))            # (F_binder, F_jkr, F_stone) as recorded
            rows["tangential_force"] = np.zeros((k, 3))
        else:   # Mindlin spring displacement (3), or the Burgers state (STATE_WIDTH)
            rows["xi"] = np.zeros((k, self._hist_width))
        rows["live"] = np.zeros(k, dtype=np.uint8)       # 1: the rows may differ from these
        return rows

    def _rebuild(self):
        s = self.state
        from .._core import _neighbours

        # the engine's positions are finite (the kernels stop on a non-finite state): no checks
        self.contacts.rebuild(_neighbours.build_pairs(s.x, s.radius, self.skin, self.num_threads),
                              self.num_threads)
        self._x_ref = s.x.copy()
        self.rebuilds += 1

    # the contact table's rows under the names the kernels and recorders use
    pairs = property(lambda self: self.contacts.pairs, doc="(m, 2) pairs i < j of the Verlet list")
    xi = property(lambda self: self.contacts["xi"],
                  doc="Hertz-Mindlin tangential springs (m, 3); Burgers: the contacts' state rows "
                      "(m, 9) of contacts.burgers.BurgersHistory")
    pair_forces = property(lambda self: self.contacts["forces"],
                           doc="binder film: (F_binder, F_jkr, F_stone) of each pair (m, 3) [N]")
    pair_tangential = property(lambda self: self.contacts["tangential_force"],
                               doc="binder film: tangential force of each pair (m, 3) [N]")
    _pair_out = property(lambda self: self.contacts["out"])
    _pair_ratio = property(lambda self: self.contacts["ratio"])

    @property
    def strength(self):
        """The stones' Weibull strengths [Pa] (n,), kept in the ParticleState."""
        return self.state.strength

    @strength.setter
    def strength(self, value):
        self.state.strength = value

    @property
    def fracture_state(self) -> FractureState:
        """Fracture planes and counts of the stones, kept in the ParticleState."""
        return self.state.fracture_state

    @fracture_state.setter
    def fracture_state(self, value: FractureState):
        self.state.fracture_state = value

    @property
    def pair_history(self):
        """binder film: the pairs' ContactHistory (views of the contact table's rows)."""
        from ..contacts.binder_film import ContactHistory

        return ContactHistory(**{k: self.contacts[k] for k in ContactHistory.__dataclass_fields__})

    def _compute_initial_forces(self):
        # forces at the initial positions: a zero-length step (dt = 0) of the same kernel
        dt, self.dt = self.dt, 0.0
        try:
            self._advance(1)
        finally:
            self.dt = dt
        self.step_count = 0
        self.time = 0.0

    def _advance(self, n_steps: int):
        if self._binder:
            return self._advance_binder(n_steps)
        from .._core import _burgers_engine, _hertz_mindlin

        s = self.state
        kernel, params = ((_burgers_engine, self.law.kernel_parameters(self.dt)) if self._burgers
                          else (_hertz_mindlin, self.law.kernel_parameters()))
        return kernel.advance(
            int(n_steps), self.dt, params, self.gravity, (0.5 * self.skin) ** 2,
            s.x, s.v, s.omega, self._x_ref, s.radius, 1.0 / s.inertial_mass, 1.0 / s.inertia, s.mass,
            self.pairs, self.xi, self.contacts["live"], self._pair_out, self._pair_ratio,
            self.contacts.row_ptr, self.contacts.col_ptr, self.contacts.col_pair, self._wall_point,
            self._wall_normal, self._wall_gyration, self.step_count, self._t_offset, self._wall_velocity,
            self._wall_shape, self._wall_pp, self._wall_inv_mass, self._wall_applied, self._wall_energy,
            self.wall_xi, self._wall_touch, self._part_ratio, self.force, self.torque,
            self._scratch, self.damping, self.num_threads, self._resume)

    def _advance_binder(self, n_steps: int):
        from .._core import _binder_engine
        from ..contacts.binder_film import _kernel_parameters

        s, law = self.state, self.law
        e_i, phi_i = law.branch_factors(self.dt) if self.dt > 0 else (
            np.ones(law.binder.n_branches), np.ones(law.binder.n_branches))
        hp, hw = self.pair_history, self.wall_history

        def flat(h):
            return (h.q, h.u_prev, h.bonded, h.touching, h.t_inf,
                    h.t_branch.reshape(h.t_branch.shape[0], 3 * h.t_branch.shape[1]), h.t_stone,
                    h.normal_prev)

        return _binder_engine.advance(
            int(n_steps), self.dt, _kernel_parameters(law, False), _kernel_parameters(law, True),
            law.binder.branch_moduli, law.binder.long_time_modulus, e_i, phi_i, self.gravity,
            (0.5 * self.skin) ** 2, s.x, s.v, s.omega, self._x_ref, s.radius, s.stone_radius,
            1.0 / s.inertial_mass, 1.0 / s.inertia, s.mass, self.pairs, self.contacts["live"],
            self._pair_out,
            self._pair_ratio, self.contacts.row_ptr, self.contacts.col_ptr, self.contacts.col_pair,
            self._wall_point,
            self._wall_normal, self._wall_gyration, self.step_count, self._t_offset, self._wall_velocity,
            self._wall_shape, self._wall_pp,
            self._wall_inv_mass, self._wall_applied, self._wall_energy, self._part_ratio, self.force,
            self.torque, self._scratch, *flat(hp), self.pair_forces, self.pair_tangential,
            *flat(hw), self.wall_forces, self.wall_tangential, self._frac_normal,
            float(self.fracture.p) if self.fracture else 2.0,
            float(self.fracture.psi_min) if self.fracture else 1e-6, self.damping, self.num_threads,
            int(self.tangential), self._resume)

    # --- running -----------------------------------------------------------------------------------
    def advance(self, n_steps: int) -> None:
        """Exactly n_steps steps, rebuilding the Verlet list when needed; with fracture, the
        stones are checked every ``fracture_every`` steps (at step counts that are multiples of it,
        so the result does not depend on how a run is chunked)."""
        left = int(n_steps)
        if left < 0:
            raise ValueError(f"n_steps = {n_steps} is outside the valid range [0, inf)")
        while left > 0:
            k = left
            if self.fracture is not None:
                k = min(left, self.fracture_every - self.step_count % self.fracture_every)
            done, status = self._advance(k)
            self._resume = False
            left -= done
            self.step_count += done
            self.time = self._t_offset + self.step_count * self.dt
            if status == 1:
                # the next step has drifted beyond half the skin: rebuild, then resume it at
                # its forces (so no force is ever computed with a list that may miss a contact)
                self._rebuild()
                self._resume = True
            elif status == 2:
                self._raise_unstable()
            elif status == 4:
                self._raise_too_fast()
            elif status == 3:
                s = self.state
                bad = np.flatnonzero(~(np.isfinite(s.x).all(axis=1) & np.isfinite(s.v).all(axis=1)))
                raise InstabilityError(f"particle {int(bad[0])} has a non-finite state at step "
                                       f"{self.step_count} (dt = {self.dt:g} s)")
            if self.fracture is not None and done > 0 and self.step_count % self.fracture_every == 0:
                self._check_fracture()

    # --- fracture ------------------------------------------------------------------------------------
    def _contacts_of(self):
        """Every contact as rows: stone, offset to its contact point (3), force on it (3), F_stone,
        R0s — pairs from both sides and walls (stone radii; the contact point at the stone surface
        along the contact normal)."""
        s = self.state
        rs = s.stone_radius
        i, j = self.pairs[:, 0], self.pairs[:, 1]
        f = self._pair_out[:, :3]
        d = s.x[i] - s.x[j]
        n = d / np.maximum(np.linalg.norm(d, axis=1), 1e-300)[:, None]
        r0 = rs[i] * rs[j] / (rs[i] + rs[j])
        fs = self.pair_forces[:, 2]
        nw = len(self.walls)
        pp = self._wall_pp.reshape(s.n * nw, 3)
        wf = self.wall_forces[:, 2]
        k = np.flatnonzero(np.any(pp != 0.0, axis=1))
        wi = k // max(nw, 1)
        nrm = self._wall_geometry()[1].reshape(s.n * nw, 3)[k]
        stone = np.concatenate([i, j, wi])
        other = np.concatenate([j, i, np.full(wi.size, -1)])
        offset = np.concatenate([-n * rs[i, None], n * rs[j, None], -nrm * rs[wi, None]])
        force = np.concatenate([f, -f, pp[k]])
        return (stone, other, offset, force, np.concatenate([fs, fs, wf[k]]),
                np.concatenate([r0, r0, rs[wi]]))

    def _closing_gain(self, q, other, offset):
        """E*_closed / E*_open of stone q's contacts (rows: the other body, offset to the contact)
        if its plane closed now: (c/psi + c_o/psi_o) / (c + c_o/psi_o) (StoneFracture.may_close)."""
        fr, law = self.fracture, self.law
        c_s, c_p = law.kernel_parameters(False)[3:5]
        c_w = law.kernel_parameters(True)[4]

        def psi(stone, d):
            nf = self._frac_normal[stone]
            c = np.abs(np.sum(d * nf, axis=1)) / np.linalg.norm(d, axis=1)
            return np.where(np.any(nf != 0.0, axis=1), np.maximum(c**fr.p, fr.psi_min), 1.0)

        wall = other < 0
        psi_q = psi(np.full(other.size, q), offset)
        psi_o = np.where(wall, 1.0, psi(np.where(wall, 0, other), offset))
        c_o = np.where(wall, c_w, c_p)
        return (c_s / psi_q + c_o / psi_o) / (c_s + c_o / psi_o)

    def _check_fracture(self):
        """Fracture stones whose stone contacts exceed sigma_F R0s^2 (Eq 8) and that have a
        fracture direction (PHYSICS §6.3), then open or close the planes of fractured stones
        (a plane under compression, n_f . sigma n_f < 0, is closed: psi = 1, if closing keeps its
        stone contacts within sigma_F R0s^2: StoneFracture.may_close)."""
        from ..fracture import particle_stress

        st = self.fracture_state
        stone, other, offset, force, fs, r0 = self._contacts_of()
        ratio = np.where(fs > 0.0, fs / (self.strength[stone] * r0**2), 0.0)
        over = np.unique(stone[ratio > 1.0])
        cand = over[st.count[over] < self.fracture.max_fractures]
        touched = set(int(q) for q in cand) | set(int(q) for q in np.flatnonzero(st.fractured))
        for q in sorted(touched):
            rows = stone == q
            sigma = particle_stress(offset[rows], force[rows], float(self.state.stone_radius[q]))
            if q in cand and self.fracture.check(st, q, sigma, fs[rows], r0[rows],
                                                 float(self.strength[q])):
                self.fracture_events.append((self.step_count, q))
            nf = st.normal[q]
            if st.count[q] == 0:
                continue
            if float(nf @ sigma @ nf) >= 0.0:
                self._frac_normal[q] = nf                 # open: psi = max(cos^p, psi_min)
            elif self.fracture.may_close(fs[rows], self._closing_gain(q, other[rows], offset[rows]),
                                         r0[rows], float(self.strength[q])):
                self._frac_normal[q] = 0.0                # closed: psi = 1

    def _raise_too_fast(self):
        """A particle moved more than half the skin in one step: the Verlet list (built for
        displacements up to half the skin) may have missed its contacts, so the step is not
        trusted. The usual cause is a run that has gone unstable (a particle shot out at a speed
        no compaction produces); a genuinely fast scene needs a larger skin or a smaller dt."""
        speed = np.linalg.norm(self.state.v, axis=1)
        i = int(np.argmax(speed))
        raise InstabilityError(
            f"particle {i} drifted {speed[i] * self.dt * 1e3:.3g} mm in one step, more than half the "
            f"skin ({0.5 * self.skin * 1e3:.3g} mm), at step {self.step_count + 1} (speed "
            f"{speed[i]:.3g} m/s, dt = {self.dt:.3g} s): the neighbour list cannot follow it. A run "
            f"that went unstable, or a scene that needs dt <= {0.5 * self.skin / speed[i]:.3g} s or a "
            f"larger skin")

    def _raise_unstable(self):
        ratio_p = self._pair_ratio
        ratio_w = self._part_ratio
        if ratio_p.size and ratio_p.max() >= ratio_w.max(initial=0.0):
            c = int(np.argmax(ratio_p))
            i, j = (int(q) for q in self.pairs[c])
            what, ratio = f"contact {c} between particles {i} and {j}", ratio_p[c]
        else:
            i = int(np.argmax(ratio_w))
            what, ratio = f"a wall contact of particle {i}", ratio_w[i]
        if ratio >= 1e299:
            raise InstabilityError(
                f"{what}: its normal turned by 90 degrees or more in one step at step "
                f"{self.step_count} (the particles passed through each other: dt = {self.dt:.3g} s "
                "is far too large for the approach speed, or the contact has lost its stiffness, "
                "e.g. fractured stones loaded along their planes)")
        crit = 2.0 * self.dt / math.sqrt(ratio)
        raise InstabilityError(
            f"{what} is too stiff for the time step at step {self.step_count}: dt = {self.dt:.3g} s "
            f"> its critical 2 sqrt(m*/k) = {crit:.3g} s; reduce dt (or raise mass scaling)")

    def run(self, steps: int | None = None, *, duration: float | None = None, record_every: int = 100,
            recorders: dict | None = None, progress: bool = True) -> dict:
        """Run ``steps`` steps (or ``duration`` seconds), calling each recorder (name -> function of
        the simulation) every ``record_every`` steps; returns the records as arrays (with "time")."""
        if (steps is None) == (duration is None):
            raise ValueError("give exactly one of steps and duration")
        if duration is not None:
            steps = int(round(v.positive("duration", duration) / self.dt))
        steps = int(steps)
        if steps < 0:
            raise ValueError(f"steps = {steps} is outside the valid range [0, inf)")
        record_every = int(record_every)
        if record_every < 1:
            raise ValueError(f"record_every = {record_every} is outside the valid range [1, inf)")
        recorders = dict(recorders or {})
        records = {"time": [self.time], **{k: [f(self)] for k, f in recorders.items()}}
        from tqdm.auto import tqdm

        bar = tqdm(total=steps, desc="steps", disable=None if progress else True, unit="step")
        left = steps
        while left > 0:
            k = min(record_every, left)
            self.advance(k)
            left -= k
            bar.update(k)
            records["time"].append(self.time)
            for name, f in recorders.items():
                records[name].append(f(self))
        bar.close()
        return {k: np.asarray(val) for k, val in records.items()}

    # --- walls -------------------------------------------------------------------------------------
    def wall_force(self, k: int) -> np.ndarray:
        """Total force of the particles on wall k [N] (3,), from the last step."""
        nw = len(self.walls)
        return -self._wall_pp.reshape(self.state.n, nw, 3)[:, k, :].sum(axis=0)

    def place_wall(self, k: int, point) -> None:
        """Move wall k to ``point`` (its contact histories are kept; a wall moved into particles
        would start overlapping them: place it clear of the sample)."""
        self._wall_point[k] = v.finite_array("point", point, shape=(3,))

    def set_wall_velocity(self, k: int, velocity) -> None:
        self._wall_velocity[k] = v.finite_array("velocity", velocity, shape=(3,))

    def set_wall_force(self, k: int, force) -> None:
        """The applied force [N] of force-controlled wall k (one with a mass)."""
        if self._wall_inv_mass[k] == 0.0:
            raise ValueError(f"wall {k} has no mass: it is not force-controlled")
        self._wall_applied[k] = v.finite_array("force", force, shape=(3,))

    def set_wall_gyration(self, k: int, tilt: float, omega: float, phase: float) -> None:
        """Prescribe n(t) = s (sin a cos(w t + p), sin a sin(w t + p), cos a) from now on
        (t the simulation time; s the sign of the wall normal's z component)."""
        v.in_range("tilt", tilt, 0.0, math.pi / 2, hi_open=True)
        sign = self._wall_gyration[k, 3] if self._wall_gyration[k, 0] >= 0 else (
            1.0 if self._wall_normal[k, 2] >= 0 else -1.0)
        self._wall_gyration[k] = (tilt, v.real("omega", omega), v.real("phase", phase), sign)
        ph = omega * self.time + phase
        self._wall_normal[k] = sign * np.array([math.sin(tilt) * math.cos(ph),
                                                math.sin(tilt) * math.sin(ph), math.cos(tilt)])

    def wall_position(self, k: int) -> np.ndarray:
        return self._wall_point[k].copy()

    def wall_velocity(self, k: int) -> np.ndarray:
        return self._wall_velocity[k].copy()

    def wall_normal(self, k: int) -> np.ndarray:
        return self._wall_normal[k].copy()

    # --- energy ----------------------------------------------------------------------------------------
    def energy(self) -> dict:
        """Kinetic (inertial masses), rotational, gravitational (true masses, relative to z = 0
        along -gravity) and elastic normal energy (8/15) Y* sqrt(R*) d^{5/2} of every contact [J]
        (binder-film law: the stones' Hertz energy (2/5) F delta), their sum ``total``, the work
        the moving walls did on the particles since the start (``work_walls``, trapezoidal rule
        per step; a gyrating plate's turning counted through its normal forces) and the balance
        dissipated = work_walls - (total - total at the start)."""
        s = self.state
        kin = 0.5 * float(np.sum(s.inertial_mass * np.sum(s.v**2, axis=1)))
        rot = 0.5 * float(np.sum(s.inertia * np.sum(s.omega**2, axis=1)))
        pot = -float(np.sum(s.mass * (s.x @ self.gravity)))
        el = 0.0
        if self._binder:     # the stones' Hertz energy (2/5) F delta; the films are viscoelastic
            for h_arr, f, wall in ((self._pair_overlaps(), self.pair_forces, False),
                                   (self._wall_overlaps(), self.wall_forces, True)):
                gap = self.law.stone_gap(wall)
                el += float(np.sum(0.4 * f[:, 2] * np.maximum(h_arr - gap, 0.0)))
            total = kin + rot + pot + el
            work = float(np.sum(self._wall_energy[:, 3]))
            out = {"kinetic": kin, "rotational": rot, "gravity": pot, "elastic_stones": el,
                   "total_mechanical": total, "total": total, "work_walls": work}
            if self._energy0 is not None:
                # what the walls put in and the particles do not hold as motion, height or stone
                # strain: dissipated in the films, or held in their Maxwell branches
                out["dissipated_or_in_films"] = work - (total - self._energy0["total"])
            return out
        if self._burgers:    # the springs' energy (BurgersContact.elastic_energy)
            i, j = self.pairs[:, 0], self.pairs[:, 1]
            law = self.law
            rbar = law.mean_radius(s.radius[i], s.radius[j])
            el = float(np.sum(law.elastic_energy(BurgersHistory(self.xi), rbar)))
            rows = BurgersHistory(self.wall_xi.reshape(-1, STATE_WIDTH))
            el += float(np.sum(law.elastic_energy(rows, np.repeat(s.radius, len(self.walls)))))
        elif self.pairs.shape[0]:
            i, j = self.pairs[:, 0], self.pairs[:, 1]
            d = s.radius[i] + s.radius[j] - np.linalg.norm(s.x[i] - s.x[j], axis=1)
            r_eff = s.radius[i] * s.radius[j] / (s.radius[i] + s.radius[j])
            d = np.maximum(d, 0.0)
            el += float(np.sum(8 / 15 * self.law.y_star * np.sqrt(r_eff) * d**2.5))
        if not self._burgers:
            d = np.maximum(self._wall_overlaps().reshape(s.n, -1), 0.0)
            el += float(np.sum(8 / 15 * self.law.y_star * np.sqrt(s.radius)[:, None] * d**2.5))
        total = kin + rot + pot + el
        work = float(np.sum(self._wall_energy[:, 3]))
        out = {"kinetic": kin, "rotational": rot, "gravity": pot, "elastic": el, "total": total,
               "work_walls": work}
        if self._energy0 is not None:
            out["dissipated"] = work - (total - self._energy0["total"])   # damping, friction, dashpots
        return out

    def _pair_overlaps(self):
        s = self.state
        i, j = self.pairs[:, 0], self.pairs[:, 1]
        return s.radius[i] + s.radius[j] - np.linalg.norm(s.x[i] - s.x[j], axis=1)

    def _wall_overlaps(self):
        return self._wall_geometry()[0].reshape(-1)

    def _wall_geometry(self):
        """Overlaps (n, nw) and unit normals from each wall to each particle (n, nw, 3), as the
        kernels compute them (plane, cylinder, rectangle)."""
        s = self.state
        nw = len(self.walls)
        out, nrm = np.empty((s.n, nw)), np.empty((s.n, nw, 3))
        for e in range(nw):
            d = s.x - self._wall_point[e]
            a = self._wall_normal[e]
            sh = self._wall_shape[e]
            if sh[0] > 0.0:      # cylinder: R - (R_c - rho)
                radial = d - np.outer(d @ a, a)
                rho = np.linalg.norm(radial, axis=1)
                out[:, e] = s.radius - (sh[0] - rho)
                nrm[:, e] = -radial / np.maximum(rho, 1e-300)[:, None]
            elif sh[7] > 0.0:    # rectangle: R - |x - closest point|
                s1 = np.clip(d @ sh[1:4], -sh[7], sh[7])
                s2 = np.clip(d @ sh[4:7], -sh[8], sh[8])
                gap = d - np.outer(s1, sh[1:4]) - np.outer(s2, sh[4:7])
                dist = np.linalg.norm(gap, axis=1)
                out[:, e] = s.radius - dist
                nrm[:, e] = np.where(dist[:, None] > 0, gap / np.maximum(dist, 1e-300)[:, None], a)
            else:
                out[:, e] = s.radius - d @ a
                nrm[:, e] = a
        return out, nrm

    # --- checkpoints --------------------------------------------------------------------------------------
    _SAVED = ("wall_xi", "_x_ref", "force", "torque", "_wall_point", "_wall_velocity",
              "_wall_pp", "_wall_normal", "_wall_energy", "_wall_applied", "_wall_inv_mass",
              "_wall_gyration", "_frac_normal", "gravity")
    _SAVED_BINDER = ("wall_forces", "wall_tangential")

    def save_checkpoint(self, path) -> None:
        """Everything a run needs to continue (particles, Verlet list, contact and wall histories,
        wall motion and loads, fracture state) to an .npz file; ``load_checkpoint`` resumes it."""
        s = self.state
        z = {"x": s.x, "v": s.v, "omega": s.omega, "radius": s.radius, "stone_radius": s.stone_radius,
             "density": s.density, "mass_scaling": s.mass_scaling,
             "film_density": np.nan if s.film_density is None else s.film_density,
             "step_count": self.step_count, "dt": self.dt, "skin": self.skin, "rebuilds": self.rebuilds,
             "t_offset": self._t_offset,
             "damping": self.damping, "tangential": self.tangential, "binder": self._binder,
             "burgers": self._burgers,
             "fracture_every": self.fracture_every, "energy0_total": self._energy0["total"],
             "fracture_normal": self.fracture_state.normal, "fracture_count": self.fracture_state.count,
             "fracture_events": np.array(self.fracture_events, dtype=np.int64).reshape(-1, 2)}
        z.update({"a" + k: getattr(self, k) for k in self._SAVED})
        if self._binder:
            z.update({"a" + k: getattr(self, k) for k in self._SAVED_BINDER})
            z.update({"wh_" + k: val for k, val in vars(self.wall_history).items()})
        z["pairs"] = self.contacts.pairs
        z.update({"c_" + k: a for k, a in self.contacts.arrays.items()})
        if self.state.strength is not None:
            z["strength"] = self.state.strength
        np.savez(path, **z)

    @classmethod
    def load_checkpoint(cls, path, law, walls=(), num_threads: int | None = None,
                        fracture: StoneFracture | None = None) -> Simulation:
        """Resume exactly: the same end state, bit for bit, as a run that was never interrupted.
        Give the same law, walls (their kinds and shapes; positions, velocities and loads come
        from the file) and, if the run checked fractures, the same StoneFracture."""
        from .._core import get_num_threads

        z = np.load(path)
        fd = float(z["film_density"])
        state = ParticleState(z["x"], z["radius"], float(z["density"]), float(z["mass_scaling"]),
                              v=z["v"], omega=z["omega"], stone_radius=z["stone_radius"],
                              film_density=None if np.isnan(fd) else fd)
        sim = cls.__new__(cls)
        sim.state, sim.law, sim.dt = state, law, float(z["dt"])
        sim._resume = False     # advance() never ends within a step
        sim._binder = bool(z["binder"])
        sim._burgers = bool(z["burgers"]) if "burgers" in z.files else False
        if (sim._binder != isinstance(law, BinderFilmContact)
                or sim._burgers != isinstance(law, BurgersContact)):
            raise ValueError("law does not match the checkpoint's law")
        sim._hist_width = STATE_WIDTH if sim._burgers else 3
        sim.skin, sim.rebuilds = float(z["skin"]), int(z["rebuilds"])
        sim.num_threads = int(num_threads or get_num_threads())
        sim.walls = list(walls)
        _, _, _, sim._wall_shape = _wall_arrays(sim.walls)
        for k in cls._SAVED + (cls._SAVED_BINDER if sim._binder else ()):
            setattr(sim, k, np.ascontiguousarray(z["a" + k]).copy())
        if sim._wall_point.shape[0] != len(sim.walls):
            raise ValueError(f"walls: the checkpoint has {sim._wall_point.shape[0]} walls, got "
                             f"{len(sim.walls)}")
        n = state.n
        sim._scratch, sim._part_ratio = np.zeros((n, 7)), np.zeros(n)
        nw = len(sim.walls)
        rows = sim.wall_xi.reshape(n, nw, sim._hist_width)
        sim._wall_touch = (np.any(sim._wall_pp.reshape(n, nw, 3) != 0.0, axis=2)
                           | np.any(rows != 0.0, axis=2)).astype(np.uint8)
        sim.damping, sim.tangential = float(z["damping"]), bool(z["tangential"])
        sim._energy0 = {"total": float(z["energy0_total"])}
        sim.fracture, sim.fracture_every = fracture, int(z["fracture_every"])
        sim.fracture_state = FractureState(z["fracture_normal"].copy(), z["fracture_count"].copy())
        sim.fracture_events = [tuple(int(q) for q in row) for row in z["fracture_events"]]
        if "strength" in z.files:
            sim.strength = z["strength"].copy()
        if sim._binder:
            h = law.new_history(n * len(sim.walls))
            for k in vars(h):
                setattr(h, k, z["wh_" + k].copy())
            sim.wall_history = h
        sim.contacts = ContactTable(n, sim._new_contact_rows)
        sim.contacts.restore(z["pairs"], {k[2:]: z[k] for k in z.files if k.startswith("c_")})
        sim.step_count, sim._t_offset = int(z["step_count"]), float(z["t_offset"])
        sim.time = sim._t_offset + sim.step_count * sim.dt
        return sim

    def copy(self) -> Simulation:
        """An independent simulation in exactly this state (through a checkpoint in memory)."""
        import io

        buf = io.BytesIO()
        self.save_checkpoint(buf)
        buf.seek(0)
        return Simulation.load_checkpoint(buf, self.law, self.walls, self.num_threads, self.fracture)

    def set_mass_scaling(self, mass_scaling: float, dt: float | None = None) -> None:
        """Change S from now on (inertial mass and inertia; the weight stays the true weight).
        dt: default the current dt x sqrt(S_new / S_old) (the stable step grows as sqrt(S));
        refused above the critical step estimate as in the constructor."""
        s = self.state
        new = v.positive("mass_scaling", mass_scaling)
        dt = self.dt * math.sqrt(new / s.mass_scaling) if dt is None else v.positive("dt", dt)
        old = (s.mass_scaling, s.inertial_mass, s.inertia)
        s.mass_scaling = new
        s.inertial_mass = new * s.mass
        s.inertia = 0.4 * s.inertial_mass * s.radius**2
        limit = critical_time_step(s, self.law)["stiffness"]
        if dt > limit:
            s.mass_scaling, s.inertial_mass, s.inertia = old
            raise ValueError(f"dt = {dt:.3g} s is outside the valid range (0, {limit:.3g}] s for "
                             f"mass_scaling = {new:g}")
        self.dt = dt
        # the time stays continuous: later steps count from the current time at the new dt
        self._t_offset = self.time - self.step_count * self.dt
