"""The time-stepping engine: particles, walls, the Verlet list and its contact table, and a
contact law that runs its compiled velocity-Verlet steps (contacts/protocol.py).

One ``Simulation.run`` calls ``advance`` once per recorder interval (never once per step);
the law's kernel returns early only when the Verlet list must be rebuilt (a drift took a particle
more than half the skin from its position of the last build: the list is rebuilt before that
step's forces, and the kernel resumes the step there) or when the run has gone unstable, which
stops it with a diagnostic naming the contact and the time step against its critical value, or
the particle that drifted more than half the skin in one step. Walls are checked only by the
particles within the skin of them at the last build (all particles check a wall that moves).

The engine holds no law-specific branch: the law declares its history rows, runs its kernel on
the engine's arrays (``StepContext``), gives its critical time step, its elastic energy and, if
its kernel applies fracture factors, its stone forces. Mass scaling (§10.2, D12): inertia (mass
and moment of inertia) is multiplied by S, gravity acts on the true mass.
"""

from __future__ import annotations

import math
from time import perf_counter

import numpy as np

from .. import _validate as v
from ..contacts.protocol import limiting_spring
from ..fracture import FractureState, StoneFracture
from .contact_table import ContactTable
from .context import StepContext
from .fracture_checks import check_fracture
from .state import ParticleState, validate_strengths
from .threads import ThreadChooser
from .walls import CylinderWall, PlaneWall, RectangleWall, WallSet, open_box

__all__ = ["ParticleState", "PlaneWall", "CylinderWall", "RectangleWall", "Simulation",
           "InstabilityError", "critical_time_step", "open_box"]

_LAW_METHODS = ("engine_check", "engine_rows", "engine_advance", "critical_time_step",
                "engine_elastic_energy")


class InstabilityError(FloatingPointError):
    """The explicit integration would diverge; the message names the contact and dt."""


def _fmt_estimates(est: dict) -> str:
    return ", ".join(f"{k} {val:.3g} s" for k, val in est.items() if k != "stiffness")


def critical_time_step(state: ParticleState, law, max_overlap_ratio: float = 0.01) -> dict:
    """Time-step estimates [s] of the law's stiffest expected contact (§10.1): ``stiffness``
    (the explicit scheme diverges beyond it) and ``rayleigh``; see each law's
    ``critical_time_step``."""
    return law.critical_time_step(state, max_overlap_ratio)


class Simulation:
    """Particles + a contact law (any law of contacts/protocol.py: HertzMindlin,
    BinderFilmContact, BurgersContact, ...) + walls, advanced by the law's compiled kernel.

    dt [s] > 0; gravity (3,) [m/s^2]; skin [m] of the Verlet list (default 0.1 of the smallest
    radius); num_threads: None (default) chooses 1 or the package setting per call from measured
    speed (engine/threads.py: robust when another process holds a core), an integer fixes it.
    Results do not depend on the thread count.
    fracture (a StoneFracture, with a law that supports it) with strength (n,) [Pa]: a stone
    fractures at the step its contact first exceeds sigma_F R0s^2 (the kernel stops there) and
    its plane opens and closes at every step; the engine's own check every fracture_every steps
    (default 1000) is a safety net that the tests show finds nothing new (a run ends bit for bit
    the same at 1, 50 or 1000); tangential=False runs a law's normal part alone (binder film).
    initial_contacts: how contacts that already overlap at the given positions start (a
    simulation built from positions alone knows no contact history): "relaxed" (default) as if
    each overlap had been held for a long time — the binder film's branches relaxed (its
    ``relax_rows``), so the first step loads from there with no impulse; "fresh" as a step
    load at t = 0 (the glassy response G0 to the whole overlap: a packed bed built this way
    flies apart). A run carried on with its history uses ``copy`` or ``save_checkpoint`` /
    ``load_checkpoint`` (scenes: ``copy_sample``), which never pass here.
    Model only what a scene needs: without fracture no checks run.
    """

    def __init__(self, state: ParticleState, law, *, dt: float, walls=(), gravity=(0.0, 0.0, -9.81),
                 skin: float | None = None, num_threads: int | None = None,
                 fracture: StoneFracture | None = None, strength=None, fracture_every: int = 1000,
                 tangential: bool = True, initial_contacts: str = "relaxed"):
        missing = [m for m in _LAW_METHODS if not callable(getattr(law, m, None))]
        if missing:
            raise ValueError(f"law must be a contact law (contacts/protocol.py), got {law!r}: it has "
                             f"no {', '.join(missing)}")
        self.tangential = bool(tangential)
        law.engine_check(state, tangential=self.tangential)
        self.state, self.law = state, law
        self.dt = v.positive("dt", dt)
        est = law.critical_time_step(state)
        limit = est["stiffness"]
        if self.dt > limit:
            raise ValueError(
                f"dt = {self.dt:.3g} s is outside the valid range (0, {limit:.3g}] s: the critical "
                f"time step of {limiting_spring(est)} (the smallest particles at an overlap of 1 % "
                f"of their radius; estimates {_fmt_estimates(est)})")
        self.gravity = v.finite_array("gravity", gravity, shape=(3,))
        self.skin = v.positive("skin", 0.1 * float(state.radius.min()) if skin is None else skin)
        self.set_threads(num_threads)
        n = state.n
        self.walls = WallSet(walls, n)
        self.wall_rows = {k: np.ascontiguousarray(a) for k, a in
                          law.engine_rows(n * len(self.walls), wall=True, tangential=self.tangential).items()}
        self.force, self.torque = np.zeros((n, 3)), np.zeros((n, 3))
        self.step_count, self.time, self.rebuilds = 0, 0.0, 0
        self._t_offset = 0.0        # time = t_offset + step_count dt (dt may change: set_mass_scaling)
        self._resume = False        # True: the next step has drifted, the kernel starts at its forces
        self.damping = 0.0          # local damping share in [0, 1): settling only (§9.1)
        self.contacts = ContactTable(n, self._new_contact_rows)
        self.fracture, self.fracture_every = fracture, int(fracture_every)
        self.fracture_events: list[tuple[int, int]] = []     # (step, stone)
        self.fracture_normals = np.zeros((n, 3))   # the open planes the kernel applies (0: none)
        # the load ratio F_stone / (sigma_F R0s^2) beyond which the kernel stops for a stone: 1,
        # or just above a peak at which the stone was over strength but had no fracture direction
        self.fracture_recheck = np.ones(n)
        if fracture is not None:
            if not getattr(law, "supports_fracture", False):
                raise ValueError(f"fracture needs a law whose kernel applies the fracture factors "
                                 f"(the binder-film law); {type(law).__name__} has none")
            if not isinstance(fracture, StoneFracture):
                raise ValueError(f"fracture must be a StoneFracture, got {fracture!r}")
            if strength is not None:
                state.strength = validate_strengths(strength, n)
            if state.strength is None:
                raise ValueError("fracture needs strength: one Weibull strength [Pa] per particle "
                                 "(ParticleState.strength or the strength argument)")
            if self.fracture_every < 1:
                raise ValueError(f"fracture_every = {fracture_every} is outside the valid range "
                                 "[1, inf)")
        relaxed = v.choice("initial_contacts", initial_contacts, ("relaxed", "fresh")) == "relaxed"
        self._alloc_scratch()
        self._rebuild()
        self._check_start()
        self._compute_initial_forces()
        if relaxed and callable(getattr(law, "relax_rows", None)):
            # the zero-length step has recorded each overlap; relax the histories at it and
            # compute the forces again from there
            law.relax_rows(self.contacts.arrays)
            law.relax_rows(self.wall_rows)
            self._compute_initial_forces()
        self._energy0 = None
        self._energy0 = self.energy()

    def _check_start(self) -> None:
        """Refuse a start no run can come back from, naming the particle(s): two stones whose
        centres are closer than half the sum of their stone radii (a 50 % interpenetration, or the
        same centre twice: the Hertz force there is not a physical state), or a particle centre
        outside a plane wall (behind it) or outside a cylinder wall."""
        s = self.state
        rs = s.stone_radius
        if self.pairs.shape[0]:
            i, j = self.pairs[:, 0], self.pairs[:, 1]
            d = np.linalg.norm(s.x[i] - s.x[j], axis=1)
            bad = np.flatnonzero(d < 0.5 * (rs[i] + rs[j]))
            if bad.size:
                c = int(bad[np.argmin(d[bad] / (rs[i[bad]] + rs[j[bad]]))])
                raise ValueError(
                    f"particles {int(i[c])} and {int(j[c])} start with their centres {d[c]:.3g} m apart, "
                    f"stone radii {rs[i[c]]:.3g} and {rs[j[c]]:.3g} m: outside the valid range d >= "
                    f"(r_i + r_j)/2 = {0.5 * (rs[i[c]] + rs[j[c]]):.3g} m ({bad.size} such pair(s); "
                    f"place the particles apart, e.g. scenes.packing.random_gas)")
        for k, w in enumerate(self.walls):
            if isinstance(w, PlaneWall):
                side = (s.x - w.point) @ (w.normal / np.linalg.norm(w.normal))
                out = np.flatnonzero(side < 0.0)
            elif isinstance(w, CylinderWall):
                a = w.axis / np.linalg.norm(w.axis)
                rel = s.x - w.point
                radial = np.linalg.norm(rel - np.outer(rel @ a, a), axis=1)
                out = np.flatnonzero(radial > w.radius)
            else:
                continue
            if out.size:
                raise ValueError(f"particle {int(out[0])} starts outside wall {k} ({type(w).__name__}; "
                                 f"{out.size} particle(s) outside): its centre {s.x[out[0]].tolist()} "
                                 "is behind the wall; place the particles inside the container")

    def set_threads(self, num_threads) -> None:
        """num_threads None: up to the package setting, chosen per call from measured speed
        (threads.py); an integer: that many (with a short one-thread check every 10 s that
        warns, SlowThreadsWarning, when the count runs slower than one thread)."""
        from .._core import get_num_threads

        if num_threads is not None and (int(num_threads) != num_threads or num_threads < 1):
            raise ValueError(f"num_threads = {num_threads!r} is outside the valid range: integers >= 1")
        self.num_threads = int(num_threads or get_num_threads())
        self.threads = ThreadChooser(self.num_threads, fixed=num_threads is not None)

    def _alloc_scratch(self):
        n = self.state.n
        self._scratch, self._part_ratio = np.zeros((n, 7)), np.zeros(n)

    # --- neighbour list and contact history ------------------------------------------------------
    def _new_contact_rows(self, k: int) -> dict:
        """Fresh rows of k contacts: the law's history, the engine's force record ``out`` (force
        on the first body (3), n x F_t (3)), the stability ratio dt^2 k / m* and ``live``."""
        rows = {"out": np.zeros((k, 6)), "ratio": np.zeros(k)}
        rows.update(self.law.engine_rows(k, wall=False, tangential=self.tangential))
        rows["live"] = np.zeros(k, dtype=np.uint8)       # 1: the rows may differ from these
        return rows

    def _rebuild(self, threads: int | None = None):
        s = self.state
        from .._core import _neighbours

        # the engine's positions are finite (the kernels stop on a non-finite state): no checks
        k = threads or self.threads.current
        new = _neighbours.build_pairs(s.x, s.radius, self.skin, k)
        self.contacts.rebuild(self.contacts.with_live_pairs(new), k)
        self._x_ref = s.x.copy()
        self.rebuilds += 1

    pairs = property(lambda self: self.contacts.pairs, doc="(m, 2) pairs i < j of the Verlet list")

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

    def _context(self, threads: int) -> StepContext:
        return StepContext(
            self.dt, self.gravity, (0.5 * self.skin) ** 2, self.state, self._x_ref, self.contacts,
            self.walls, self.wall_rows, self._part_ratio, self.force, self.torque, self._scratch,
            self.step_count, self._t_offset, self.damping, threads, self._resume,
            self.tangential, self.fracture, self.fracture_normals, self._fracture_limit(),
            *self._fracture_planes())

    def _fracture_planes(self) -> tuple[np.ndarray, np.ndarray]:
        """Every fractured stone's plane normal (n, 3; 0: intact) and the strengths (n,), for the
        kernel's per-step opening and closing of the planes; empty without fracture."""
        if self.fracture is None:
            return np.zeros((0, 3)), np.zeros(0)
        return (np.ascontiguousarray(self.fracture_state.normal, dtype=float),
                np.ascontiguousarray(self.state.strength, dtype=float))

    def _fracture_limit(self) -> np.ndarray:
        """sigma_F (x fracture_recheck) of every stone that may still fracture, inf for the
        others (StepContext)."""
        if self.fracture is None:
            return np.zeros(0)
        lim = self.state.strength * self.fracture_recheck
        lim[self.fracture_state.count >= self.fracture.max_fractures] = np.inf
        return lim

    def _compute_initial_forces(self):
        # forces at the initial positions: a zero-length step (dt = 0) of the same kernel
        dt, self.dt = self.dt, 0.0
        try:
            self.law.engine_advance(self._context(self.threads.current), 1)
        finally:
            self.dt = dt
        self.step_count = 0
        self.time = 0.0

    # --- running -----------------------------------------------------------------------------------
    def advance(self, n_steps: int) -> None:
        """Exactly n_steps steps, rebuilding the Verlet list when needed; with fracture, the
        stones are checked every ``fracture_every`` steps (at step counts that are multiples of it,
        so the result does not depend on how a run is chunked) and at every step in which a stone
        contact exceeds the stone's sigma_F R0s^2 (the kernel stops there: no peak is missed)."""
        left = int(n_steps)
        if left < 0:
            raise ValueError(f"n_steps = {n_steps} is outside the valid range [0, inf)")
        while left > 0:
            k = left
            if self.fracture is not None:
                k = min(left, self.fracture_every - self.step_count % self.fracture_every)
            threads, k = self.threads.plan(k)
            t0 = perf_counter()
            done, status = self.law.engine_advance(self._context(threads), k)
            self._resume = False
            left -= done
            self.step_count += done
            self.time = self._t_offset + self.step_count * self.dt
            if status in (5, 6):
                # a stone contact exceeded sigma_F R0s^2 in the last step: check now (a peak
                # between the periodic checks is not missed), then go on; the kernel had already
                # drifted into the next step unless the call ended there
                check_fracture(self)
                self._resume = done < k
                if status == 6:
                    self._rebuild(threads)
            elif status == 1:
                # the next step has drifted beyond half the skin: rebuild, then resume it at
                # its forces (so no force is ever computed with a list that may miss a contact)
                self._rebuild(threads)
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
            # the thread count is judged on the steps and the rebuild they needed
            self.threads.record(threads, done, perf_counter() - t0)
            if (self.fracture is not None and done > 0 and status not in (5, 6)
                    and self.step_count % self.fracture_every == 0):
                check_fracture(self)

    def _raise_too_fast(self):
        """A particle moved more than half the skin in one step: the Verlet list (built for
        displacements up to half the skin) may have missed its contacts, so the step is not
        trusted. The usual cause is a run that has gone unstable (a particle shot out at a speed
        no compaction produces); a genuinely fast scene needs a larger skin or a smaller dt."""
        s = self.state
        speed = np.linalg.norm(s.v, axis=1)
        i = int(np.argmax(speed))
        raise InstabilityError(
            f"particle {i} drifted {speed[i] * self.dt * 1e3:.3g} mm in one step, more than half the "
            f"skin ({0.5 * self.skin * 1e3:.3g} mm), at step {self.step_count + 1} (speed "
            f"{speed[i]:.3g} m/s, dt = {self.dt:.3g} s): the neighbour list cannot follow it. A run "
            f"that went unstable, or a scene that needs dt <= {0.5 * self.skin / speed[i]:.3g} s or a "
            f"larger skin. {self._spin_and_contacts(i, speed[i])}")

    def _spin_and_contacts(self, i: int, speed: float) -> str:
        """What particle i touches and how fast it spins (for the drift diagnostic): a spin whose
        surface outruns the particle points to its tangential forces (docs/physics.md §10.2)."""
        s = self.state
        spin = float(np.linalg.norm(s.omega[i]))
        surface = spin * float(s.radius[i])
        mine = (self.pairs[:, 0] == i) | (self.pairs[:, 1] == i)
        d = np.linalg.norm(s.x[self.pairs[mine, 0]] - s.x[self.pairs[mine, 1]], axis=1)
        touching = int(np.count_nonzero(s.radius[self.pairs[mine, 0]] + s.radius[self.pairs[mine, 1]] > d))
        walls = [k for k, h in enumerate(self.wall_overlaps()[i]) if h > 0.0] if len(self.walls) else []
        text = (f"It spins at {spin:.3g} rad/s (its surface at {surface:.3g} m/s) and touches "
                f"{touching} other particle(s) and "
                + (f"wall(s) {', '.join(map(str, walls))}" if walls else "no wall"))
        if surface > speed:
            text += ("; a spin faster than its motion points to its tangential forces (a stone "
                     "wedged between two walls spun up so under the binder-film law's twist at wall "
                     "contacts, D18, which twist=\"pairs\" leaves out; one wedged between two held "
                     "stones calms only with twist=False: docs/physics.md §10.2)")
        return text

    def _raise_unstable(self):
        ratio_p = self.contacts["ratio"]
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
        from ..progress import progress_bar

        bar = progress_bar(steps, "steps", enabled=progress)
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

    # --- walls (the arrays and their accessors live in WallSet) ---------------------------------
    def wall_force(self, k: int) -> np.ndarray:
        """Total force of the particles on wall k [N] (3,), from the last step."""
        return self.walls.force_on(k)

    def place_wall(self, k: int, point) -> None:
        """Move wall k to ``point`` (its contact histories are kept; a wall moved into particles
        would start overlapping them: place it clear of the sample)."""
        self.walls.point[k] = v.finite_array("point", point, shape=(3,))

    def set_wall_velocity(self, k: int, velocity) -> None:
        self.walls.velocity[k] = v.finite_array("velocity", velocity, shape=(3,))

    def set_wall_force(self, k: int, force) -> None:
        """The applied force [N] of force-controlled wall k (one with a mass)."""
        self.walls.set_force(k, force)

    def wall_mass(self, k: int) -> float | None:
        """The mass [kg] of force-controlled wall k (None: its motion is prescribed)."""
        return self.walls.mass(k)

    def set_wall_mass(self, k: int, mass: float) -> None:
        """Make wall k force-controlled with ``mass`` [kg] from now on."""
        self.walls.set_mass(k, mass)

    def set_wall_gyration(self, k: int, tilt: float, omega: float, phase: float) -> None:
        """Prescribe n(t) = s (sin a cos(w t + p), sin a sin(w t + p), cos a) from now on
        (t the simulation time; s the sign of the wall normal's z component)."""
        self.walls.set_gyration(k, tilt, omega, phase, self.time)

    def wall_position(self, k: int) -> np.ndarray:
        return self.walls.point[k].copy()

    def wall_velocity(self, k: int) -> np.ndarray:
        return self.walls.velocity[k].copy()

    def wall_normal(self, k: int) -> np.ndarray:
        return self.walls.normal[k].copy()

    # --- geometry and energy -----------------------------------------------------------------------
    def pair_overlaps(self) -> np.ndarray:
        """h = R_i + R_j - |x_i - x_j| [m] of every list pair (m,)."""
        s = self.state
        i, j = self.pairs[:, 0], self.pairs[:, 1]
        return s.radius[i] + s.radius[j] - np.linalg.norm(s.x[i] - s.x[j], axis=1)

    def wall_overlaps(self) -> np.ndarray:
        """Overlap [m] of every particle with every wall (n, n_walls), as the kernels compute it."""
        return self.walls.geometry(self.state.x, self.state.radius)[0]

    def pair_normal_forces(self) -> np.ndarray:
        """The normal force of every list pair [N] (m,), > 0 pushing the pair apart: the force on
        the first body projected on the unit vector from the second to the first (every law)."""
        s = self.state
        d = s.x[self.pairs[:, 0]] - s.x[self.pairs[:, 1]]
        n = d / np.maximum(np.linalg.norm(d, axis=1), 1e-300)[:, None]
        return np.sum(self.contacts["out"][:, :3] * n, axis=1)

    def stiffness_ratio(self) -> float:
        """max dt^2 k / m* over the contacts of the last step, pairs and walls (k the contact's
        normal stiffness as the kernel's stability check takes it, m* the pair's reduced mass,
        or the particle's at a wall): the explicit step is stable below 4, so 2 / sqrt(ratio) is
        the factor by which dt could grow before the stiffest of these contacts went unstable
        (0 with no contact)."""
        ratio_p = self.contacts["ratio"]
        return float(max(ratio_p.max(initial=0.0), self._part_ratio.max(initial=0.0)))

    def energy(self) -> dict:
        """Energies [J], the same keys for every law: kinetic (inertial masses), rotational,
        gravity (true masses, relative to z = 0 along -gravity), elastic (what the law's springs
        hold, ``law.engine_elastic_energy``: the binder-film law counts the stones' Hertz energy,
        its viscoelastic films' share is booked as dissipated), their sum ``total``, the work the
        moving walls did on the particles since the start (``work_walls``, trapezoidal rule per
        step; a gyrating plate's turning counted through its normal forces) and the balance
        dissipated = work_walls - (total - total at the start) (damping, friction, dashpots,
        films)."""
        s = self.state
        kin = 0.5 * float(np.sum(s.inertial_mass * np.sum(s.v**2, axis=1)))
        rot = 0.5 * float(np.sum(s.inertia * np.sum(s.omega**2, axis=1)))
        pot = -float(np.sum(s.mass * (s.x @ self.gravity)))
        el = float(self.law.engine_elastic_energy(self))
        total = kin + rot + pot + el
        work = float(np.sum(self.walls.energy[:, 3]))
        out = {"kinetic": kin, "rotational": rot, "gravity": pot, "elastic": el, "total": total,
               "work_walls": work}
        if self._energy0 is not None:
            out["dissipated"] = work - (total - self._energy0["total"])
        return out

    # --- checkpoints, copies, mass scaling ---------------------------------------------------------
    def save_checkpoint(self, path) -> None:
        """Everything a run needs to continue, bit for bit, to an .npz file (checkpoint.py)."""
        from .checkpoint import save

        save(self, path)

    @classmethod
    def load_checkpoint(cls, path, law, walls=(), num_threads: int | None = None,
                        fracture: StoneFracture | None = None) -> Simulation:
        """Resume exactly: the same end state, bit for bit, as a run that was never interrupted.
        Give the same law, walls (their kinds and shapes; positions, velocities and loads come
        from the file) and, if the run checked fractures, the same StoneFracture."""
        from .checkpoint import load

        return load(cls, path, law, walls, num_threads, fracture)

    def copy(self, law=None) -> Simulation:
        """An independent simulation in exactly this state (through a checkpoint in memory); with
        ``law``, one of the same name and row layout (e.g. another option of it) from now on."""
        import io

        buf = io.BytesIO()
        self.save_checkpoint(buf)
        buf.seek(0)
        threads = self.num_threads if self.threads.fixed else None
        return Simulation.load_checkpoint(buf, self.law if law is None else law, self.walls, threads,
                                          self.fracture)

    def set_mass_scaling(self, mass_scaling: float, dt: float | None = None, radius="keep") -> None:
        """Change S (and the graded reference radius r_ref of D21: a radius, None for uniform
        scaling, or "keep") from now on: inertial mass and inertia; the weight stays the true
        weight. dt: default the current dt times the ratio of the law's critical-step estimates
        after and before (sqrt(S_new / S_old) for uniform scaling); refused above the critical
        step estimate as in the constructor."""
        s = self.state
        rr = s.mass_scaling_radius if isinstance(radius, str) and radius == "keep" else radius
        key = "normal" if "normal" in self.law.critical_time_step(s) else "stiffness"
        old = (s.mass_scaling, s.mass_scaling_radius)
        before = self.law.critical_time_step(s)[key]
        s.set_mass_scaling(mass_scaling, rr)
        est = self.law.critical_time_step(s)
        dt = self.dt * est[key] / before if dt is None else v.positive("dt", dt)
        limit = est["stiffness"]
        if dt > limit:
            s.set_mass_scaling(*old)        # refused: the state keeps its S and radius
            graded = "uniform" if rr is None else f"graded below radius {rr:.3g} m"
            raise ValueError(f"dt = {dt:.3g} s is outside the valid range (0, {limit:.3g}] s for "
                             f"mass_scaling = {mass_scaling:g} ({graded}): the critical time step "
                             f"of {limiting_spring(est)} (estimates {_fmt_estimates(est)})")
        self.dt = dt
        # the time stays continuous: later steps count from the current time at the new dt
        self._t_offset = self.time - self.step_count * self.dt
