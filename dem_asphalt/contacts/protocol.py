"""The contact-law protocol: what the engine asks of a law (and nothing else).

The engine never asks which law it holds; it asks the law to act. A law (a frozen dataclass of
its parameters, in its own module beside its NumPy reference) offers:

particle_radius(stone_radius) -> radius
    The radius of the sphere the law acts on (the binder film: stone + film; otherwise the stone).
engine_check(state, *, tangential)
    Refuse (ValueError) particles or options the law cannot run (e.g. radius != stone + film).
engine_rows(k, *, wall, tangential) -> {name: array with k rows}
    The history of k fresh contacts: pair rows (wall=False) or (particle, wall) rows (wall=True).
    The engine carries pair rows across neighbour rebuilds bit for bit and saves every row in a
    checkpoint; a law's state is whatever it declares here.
engine_advance(ctx, n_steps) -> (steps done, status)
    Run its compiled kernel on the engine's arrays (``engine.context.StepContext``).
critical_time_step(state, max_overlap_ratio=0.01) -> {"stiffness": s, "normal": s, ...}
    2 sqrt(m*/k) for its stiffest expected contact, per spring ("normal", "tangential"); the
    engine refuses a dt above "stiffness" (the smaller).
engine_elastic_energy(sim) -> float
    Energy [J] its springs hold now; the engine reports it as ``energy()["elastic"]`` for every
    law and books the rest of the balance as ``dissipated``.
relax_rows(rows) (optional)
    Put the history of contacts that already overlap when a simulation is built from positions
    into the state of an overlap held for a long time (the engine's ``initial_contacts="relaxed"``,
    its default: no step load at t = 0); a law without it starts such contacts fresh.
supports_fracture, fracture_terms(sim)
    A law whose kernel applies the stones' fracture factors says so, and gives per contact the
    stone force that Eq (8) compares with sigma_F R0s^2 and its stones' compliances (§6.3).
name, placeholders
    Recorded in checkpoints (a checkpoint resumes only with a law of the same name) and in every
    run's parameters, with the names of the parameters whose values are PLACEHOLDERs.

For ``simulate_contact`` (one contact, prescribed overlap, no engine):
new_history(k, *, tangential) and contact_step(history, h, dt, radii, psi, ds, normal, wall,
backend, num_threads, effective_mass) -> ContactStep (normal, binder, stone, tangential forces).

``PointLaw`` implements the engine part for a law whose state is one row of ``history_width``
numbers per contact and whose kernel includes the shared step (_core/_point_law.pxi):
Hertz-Mindlin, Burgers and the linear spring of docs/adding_a_contact_law.md.
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

__all__ = ["ContactLaw", "ContactStep", "PointLaw", "hertz_time_step"]


class ContactLaw(Protocol):
    name: str
    supports_fracture: bool

    def particle_radius(self, stone_radius): ...

    def engine_check(self, state, *, tangential: bool) -> None: ...

    def engine_rows(self, k: int, *, wall: bool, tangential: bool) -> dict: ...

    def engine_advance(self, ctx, n_steps: int) -> tuple[int, int]: ...

    def critical_time_step(self, state, max_overlap_ratio: float = 0.01) -> dict: ...

    def engine_elastic_energy(self, sim) -> float: ...


@dataclass
class ContactStep:
    """One step of n contacts in simulate_contact's form: normal force (n,), its binder and stone
    parts (a law without those parts reports the whole force as ``binder`` or ``stone``),
    tangential force (n, 3) [N] and the force on the first body ``force`` (n, 3)."""

    normal: np.ndarray
    binder: np.ndarray
    stone: np.ndarray
    tangential: np.ndarray
    force: np.ndarray


def critical_particles(state) -> list[int]:
    """The particles whose equal pair can set the critical step: the smallest stone, and the one
    with the smallest inertial mass per stone radius (a Hertz spring at an overlap proportional to
    r grows as r, so 2 sqrt(m*/k) ~ sqrt(m_i S_i / r_i)); the same particle under uniform mass
    scaling, another one under graded scaling (D21)."""
    a = int(np.argmin(state.stone_radius))
    b = int(np.argmin(state.inertial_mass / state.stone_radius))
    return [a] if a == b else [a, b]


def hertz_time_step(state, youngs_modulus, poisson_ratio, y_star, max_overlap_ratio=0.01, *,
                    g_star=None, extra_normal=0.0, extra_tangential=0.0) -> dict:
    """Time-step estimates [s] of a contact between two equal stones (§10.1), the smallest of
    those of ``critical_particles``.

    rayleigh: min_i pi r_i sqrt(rho S_i / G) / (0.1631 nu + 0.8766);
    normal: 2 sqrt(m*/k_n), m* = m_i S_i / 2, k_n = 2 Y* sqrt(R* delta) + extra_normal at
    delta = max_overlap_ratio r_i (extra_normal: another spring in parallel, e.g. a film; a
    number, or a function of r_i); tangential (when g_star is given): 2 sqrt(m*/(3.5 k_t)),
    k_t = 8 G* sqrt(R* delta) + extra_tangential: a shear spring between two equal spheres moves
    their centres and turns them (R^2/I = 2.5/m each), omega^2 = k_t (1/m* + 2 R^2/I) =
    3.5 k_t/m*; stiffness: the smaller of normal and tangential, beyond which the explicit scheme
    diverges (normal alone without g_star)."""
    nu = poisson_ratio
    g = youngs_modulus / (2 * (1 + nu))
    factor = state.mass_scaling_factor
    rayleigh = float(np.min(math.pi * state.stone_radius * np.sqrt(state.density * factor / g))
                     / (0.1631 * nu + 0.8766))
    out = {"rayleigh": rayleigh, "normal": math.inf}
    if g_star is not None:
        out["tangential"] = math.inf
    for k in critical_particles(state):
        r = float(state.stone_radius[k])
        m_eff = 0.5 * state.inertial_mass[k]
        a = math.sqrt(0.5 * r * max_overlap_ratio * r)
        en = extra_normal(r) if callable(extra_normal) else extra_normal
        out["normal"] = min(out["normal"], 2 * math.sqrt(m_eff / (2 * y_star * a + en)))
        if g_star is not None:
            et = extra_tangential(r) if callable(extra_tangential) else extra_tangential
            kt = 8 * g_star * a + et
            out["tangential"] = min(out["tangential"], 2 * math.sqrt(m_eff / (3.5 * kt)) if kt > 0
                                    else math.inf)
    out["stiffness"] = min(out["normal"], out.get("tangential", math.inf))
    return out


def limiting_spring(estimates: dict) -> str:
    """Which estimate of critical_time_step sets its 'stiffness' (for messages)."""
    names = [k for k in ("normal", "tangential") if k in estimates]
    if not names:
        return "the stiffest expected contact"
    k = min(names, key=lambda n: estimates[n])
    return f"the {k} spring of the stiffest expected contact"


class PointLaw:
    """The engine part of a law with one state row of ``history_width`` numbers per contact,
    whose kernel ``dem_asphalt._core.<kernel>`` includes the shared step (_point_law.pxi). A
    subclass sets ``name``, ``kernel`` and ``history_width`` and defines
    ``engine_parameters(dt)`` (the array its kernel's fill_params reads)."""

    name: str = ""
    placeholders: tuple = ()
    kernel: str = ""
    history_width: int = 0
    supports_fracture = False

    def particle_radius(self, stone_radius):
        """The law acts on the bare stones."""
        return np.array(stone_radius, dtype=float)

    def engine_check(self, state, *, tangential: bool) -> None:
        if not tangential:
            raise ValueError(f"tangential=False is for the binder-film law; give {type(self).__name__} "
                             "friction=0 for a frictionless scene")

    def engine_rows(self, k: int, *, wall: bool, tangential: bool) -> dict:
        return {"xi": np.zeros((k, self.history_width))}

    def engine_parameters(self, dt: float) -> np.ndarray:
        raise NotImplementedError

    def engine_advance(self, ctx, n_steps: int):
        kernel = importlib.import_module(f"dem_asphalt._core.{self.kernel}")
        s, c, w = ctx.state, ctx.contacts, ctx.walls
        n, nw = s.n, len(w)
        return kernel.advance(
            int(n_steps), ctx.dt, self.engine_parameters(ctx.dt), ctx.gravity, ctx.half_skin_sq,
            s.x, s.v, s.omega, ctx.x_ref, s.radius, 1.0 / s.inertial_mass, 1.0 / s.inertia, s.mass,
            c.pairs, c["xi"], c["live"], c["out"], c["ratio"], c.row_ptr, c.col_ptr, c.col_pair,
            w.point, w.normal, w.gyration, ctx.step_count, ctx.t_offset, w.velocity, w.shape, w.pp,
            w.inv_mass, w.applied, w.energy, ctx.wall_rows["xi"].reshape(n, self.history_width * nw),
            w.touch, ctx.part_ratio, ctx.force, ctx.torque, ctx.scratch, ctx.damping, ctx.num_threads,
            ctx.resume)

    def fracture_terms(self, sim):
        raise ValueError(f"fracture needs a law whose kernel applies the fracture factors; "
                         f"{type(self).__name__} has none")
