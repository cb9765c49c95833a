"""The binder-film contact law of Olsson, Jelagin & Partl (2019), §0, §2-§5.

Each particle is an elastic stone of radius r wrapped in a viscoelastic film of thickness t;
h is the overlap of the film surfaces (spheres of radius r + t).

Normal force (paper Eq 6):  F = F_binder(h, t) + F_stone(h) H(h - gap)

* Binder (Lee-Radok, D1/D3):  F_binder = C sqrt(R0b) [G_inf u + sum_i q_i],  u = h^{3/2},
  C = 8/3 (pair, two incompressible films, E* = 2G) or 16/3 (wall, one film, E* = 4G),
  1/R0b = 1/(r_i + t) + 1/(r_j + t) (D2, "film"; "stone" uses the stone radii).
  Exact recursion for piecewise-linear u over a step (§2.4):
      x_i = dt/tau_i,  E_i = exp(-x_i),  phi_i = -expm1(-x_i)/x_i,
      q_i <- E_i q_i + G_i phi_i (u_{n+1} - u_n)
* Confined film (D20, optional ``film_law="confined"``; beyond the paper):
      F_binder = F_LR + F_thin,  F_thin = C_t R0b^2 [G_inf u3 + sum_i q3_i],  u3 = h^3,
  C_t = 8 pi / t_L^3, t_L = 2t (pair: the two films merged into one layer) or t (wall): the
  leading-order force of a thin, bonded, incompressible layer squeezed by a sphere (docs/physics.md
  §2.7), by the same exact recursion on u3: q3_i <- E_i q3_i + G_i phi_i (u3_{n+1} - u3_n).
* Cohesion (D4): a bonded contact carries tension down to -F_c, F_c = 1.5 pi w R0b (JKR); below
  that the bond breaks and the binder force is max(F_LR, 0) (memory kept) until h <= 0, where all
  state resets and a later contact starts bonded with zero memory.
* Contact end (D19): a bonded film still in tension at h <= 0 is a neck for -h_s < h <= 0,
  h_s = film_stretch t: the recursion goes on at u = 0 and F = (1 + h/h_s) F_LR, so the force
  fades to zero without a jump; it ends (resets) at h <= -h_s, when F_LR >= 0, or at F < -F_c.
* Stone (Hertz, Eq 4, D14):  F_stone = (4/3) E* sqrt(R0s) delta^{3/2},  delta = h - gap,
  gap = 2t (pair) or t (wall, D5), 1/R0s = 1/r_i + 1/r_j (pair) or r (wall),
  1/E* = (1 - nu^2)/(psi_i E) + (1 - nu^2)/(psi_j E)  (psi: fracture stiffness factor, 1 = intact;
  wall: the second term is the wall's compliance, 0 for a rigid wall).

Tangential force (D6, D7):  T = T_inf + sum_i T_i + H(h - gap) T_s

* Binder stick (no slip), viscoelastic through the same recursion on the displacement increment:
      T_inf <- rot(T_inf) + k G_inf ds,   T_i <- E_i rot(T_i) + k G_i phi_i ds,
  k = c_t pi a^2 / t_s (D6 "area", a^2 = R0b h, t_s = 2t pair / t wall, c_t = 4) or
  k = (8/3) a (pair) / (16/3) a (wall) (D6 "mindlin").
* Stone: Mindlin spring k_ts = 8 G* a_s, a_s = sqrt(R0s delta),
  1/G* = (2 - nu)/(psi_i G) + (2 - nu)/(psi_j G); Coulomb cap |T_s| <= mu F_stone (not F_total).
* rot(): the stored vectors follow the contact frame by the minimal rotation that takes the old
  normal into the new one (exact for a twist-free frame rotation; keeps |T|). The twist about the
  normal is the engine's to add from the spins.

Sign convention: ds is the increment of the tangential displacement of the contact (i relative to j
in the engine; the prescribed s in ``simulate_contact``) and T is the elastic force that the
contact stores along it: the force on i is -T, on j +T. h > 0 is compression, F > 0 repulsion.

This module holds the readable NumPy reference; ``dem_asphalt._core._binder_film`` is its compiled
twin, evaluated over the same arrays and tested against it to rtol 1e-12.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from .. import _validate as v
from ..materials import Binder, Stone

__all__ = ["BinderFilmContact", "ContactHistory", "ContactForces"]

_BINDER_RADIUS = ("film", "stone")
_WALL_GAP = ("film", "two_films")
_TANGENTIAL = ("area", "mindlin")
_BACKENDS = ("cython", "numpy")
_FILM_LAWS = ("lee_radok", "confined")


@dataclass
class ContactHistory:
    """Per-contact state of the binder-film law, one row per contact (structure of arrays).

    q (m, N) or (m, 2N) Prony branch states q_i [m^{3/2} Pa]; with the confined film (D20) the
                      last N columns are the thin-layer states q3_i [m^3 Pa]
    h_prev (m,)       the overlap h at the previous step [m] (0: a new contact)
    bonded (m,)       1 while the cohesive bond holds
    touching (m,)     1 while the stones touch (h > gap)
    t_inf (m, 3)      equilibrium-branch binder tangential force [N]
    t_branch (m, N, 3) Maxwell-branch binder tangential forces [N]
    t_stone (m, 3)    Mindlin/Coulomb stone tangential force [N]
    normal_prev (m, 3) contact normal at the previous step (zero: none yet)

    Without tangential physics the tangential arrays have zero rows: a scene that does not need
    them does not pay for them.
    """

    q: np.ndarray
    h_prev: np.ndarray
    bonded: np.ndarray
    touching: np.ndarray
    t_inf: np.ndarray
    t_branch: np.ndarray
    t_stone: np.ndarray
    normal_prev: np.ndarray

    @classmethod
    def empty(cls, n_contacts: int, n_branches: int, *, tangential: bool = True,
              confined: bool = False) -> ContactHistory:
        m = int(n_contacts)
        mt = m if tangential else 0
        return cls(
            q=np.zeros((m, n_branches * (2 if confined else 1))),
            h_prev=np.zeros(m),
            bonded=np.ones(m, dtype=np.uint8),
            touching=np.zeros(m, dtype=np.uint8),
            t_inf=np.zeros((mt, 3)),
            t_branch=np.zeros((mt, n_branches, 3)),
            t_stone=np.zeros((mt, 3)),
            normal_prev=np.zeros((mt, 3)),
        )

    @property
    def n_contacts(self) -> int:
        return self.h_prev.shape[0]

    @property
    def has_tangential(self) -> bool:
        return self.t_inf.shape[0] == self.n_contacts and self.n_contacts > 0

    def copy(self) -> ContactHistory:
        return ContactHistory(**{k: val.copy() for k, val in self.__dict__.items()})


@dataclass
class ContactForces:
    """Forces of one step: normal = binder + stone [N] (m,), tangential (m, 3) [N].

    ``ContactForces.empty(m)`` allocates one (m, 3) block whose columns are normal, binder and
    stone; passing it back as ``out=`` to every step reuses the memory (what an engine does).
    """

    normal: np.ndarray
    binder: np.ndarray
    stone: np.ndarray
    tangential: np.ndarray
    block: np.ndarray | None = None

    @classmethod
    def empty(cls, n_contacts: int) -> ContactForces:
        block = np.zeros((int(n_contacts), 3))
        return cls(block[:, 0], block[:, 1], block[:, 2], np.zeros((int(n_contacts), 3)), block)


@dataclass(frozen=True)
class BinderFilmContact:
    """Binder-film contact law (paper Eq 2-6; decisions D1-D7, D14).

    Parameters
    ----------
    stone : Stone
        Stone material (E, nu).
    binder : Binder
        Binder phase (generalised Maxwell, already scaled by phi_b if desired).
    film_thickness : float
        t [m], >= 0. t = 0 means no film: pure Hertz-Mindlin stones, no cohesion.
    surface_energy : float
        w [J/m^2] in F_c = 1.5 pi w R0b. Default 1e4 (paper's 0.01 J/mm^2; flagged in §3
        as about 5 orders above a physical bitumen surface energy: an effective bond strength).
    friction : float
        Coulomb coefficient mu between stones and against walls (paper 0.7).
    binder_radius : {"film", "stone"}
        D2: radius in the binder law, film surfaces (default, PLACEHOLDER choice) or stones.
    wall_stone_gap : {"film", "two_films"}
        D5: the stone touches a wall when h > t ("film", default, PLACEHOLDER choice) or h > 2t.
    adhesive_walls : bool
        D4 option: False clips the wall binder force at 0 (no cohesion to walls).
    binder_tangential : {"area", "mindlin"}
        D6: binder tangential stiffness proportional to the contact area (default) or to a.
    tangential_coefficient : float
        c_t of the "area" law, k_t = c_t G pi a^2 / (2t). Default 4 (PLACEHOLDER).
    wall_youngs_modulus, wall_poisson_ratio : float
        Wall material for the stone-wall Hertz and Mindlin terms; inf (default) = rigid wall.
    twist : {True, "pairs", False}
        D18: in the engine, the stored tangential vectors also turn about the normal with the
        pair's mean spin (default True: at every contact, a wall's with half the particle's spin
        about the wall normal, the mean with the wall's zero spin). "pairs" (beyond the
        specification): at particle pairs only; a wall contact's stored vectors keep the wall's
        frame (they turn with its normal, never with the particle's spin). Half a spin at a wall
        turns a stored force that the particle's spin does not strain, which does work: a stone
        wedged in the corner of the mould wall and the plate, held there by its stored shear, was
        seen to spin up without bound with True and not with "pairs" (docs/physics.md 10.2).
        False leaves the twist out everywhere (cheaper; feature_cost.py measures it).
    shear_in_series : bool
        D17: the film's shear spring (D6) in series with the stones' Mindlin spring at the film's
        contact radius, 1/k = 1/k_film + 1/(8 G* a), a = sqrt(R0b h), so that it stays finite as
        t -> 0, and the stored film shear scaled by k_film(h)/k_film(h_prev) as the contact
        shrinks (default True). False: D6 alone (the paper's wording).
    film_stretch : float
        D19, h_s / t >= 0: a bonded film in tension whose surfaces part (h <= 0) stretches into a
        neck whose force fades linearly to zero over the separation h_s = film_stretch t while its
        tension relaxes, F = (1 + h/h_s) F_LR(u = 0), so the contact ends without a force jump
        (default 1, PLACEHOLDER: a bridge of binder parts when pulled by about its own
        thickness). 0: the tension drops to zero at h = 0 (the reset of D4).
    film_law : {"lee_radok", "confined"}
        D20: "lee_radok" (default, the paper's): the film is a viscoelastic half-space. "confined"
        (beyond the paper): the thin-layer force of a bonded, incompressible film squeezed between
        the bodies is added, F_thin = 8 pi R0b^2 / t_L^3 int G(t - s) d(h^3)/ds ds (t_L = 2t pair,
        t wall), negligible while the contact radius is small against the film and dominant once
        it is large: the hydrostatic pressure of a confined binder that the paper leaves out.
    """

    stone: Stone = field(default_factory=Stone)
    binder: Binder = None
    film_thickness: float = 0.0
    surface_energy: float = 1e4
    friction: float = 0.7
    binder_radius: str = "film"
    wall_stone_gap: str = "film"
    adhesive_walls: bool = True
    binder_tangential: str = "area"
    tangential_coefficient: float = 4.0
    wall_youngs_modulus: float = math.inf
    wall_poisson_ratio: float = 0.3
    twist: bool | str = True
    shear_in_series: bool = True
    film_stretch: float = 1.0
    film_law: str = "lee_radok"

    def __post_init__(self):
        if not isinstance(self.stone, Stone):
            raise ValueError(f"stone must be a Stone, got {self.stone!r}")
        if not isinstance(self.binder, Binder):
            raise ValueError(f"binder must be a Binder, got {self.binder!r}")
        set_ = lambda k, x: object.__setattr__(self, k, x)  # noqa: E731
        set_("film_thickness", v.non_negative("film_thickness", self.film_thickness))
        set_("surface_energy", v.non_negative("surface_energy", self.surface_energy))
        set_("friction", v.non_negative("friction", self.friction))
        v.choice("binder_radius", self.binder_radius, _BINDER_RADIUS)
        v.choice("wall_stone_gap", self.wall_stone_gap, _WALL_GAP)
        v.choice("binder_tangential", self.binder_tangential, _TANGENTIAL)
        v.choice("film_law", self.film_law, _FILM_LAWS)
        set_("tangential_coefficient", v.positive("tangential_coefficient", self.tangential_coefficient))
        ew = float(self.wall_youngs_modulus)
        if not ew > 0.0 or math.isnan(ew):
            raise ValueError(f"wall_youngs_modulus = {ew!r} is outside the valid range (0, inf]")
        set_("wall_youngs_modulus", ew)
        set_("wall_poisson_ratio",
             v.in_range("wall_poisson_ratio", self.wall_poisson_ratio, 0.0, 0.5, hi_open=True))
        set_("adhesive_walls", bool(self.adhesive_walls))
        if self.twist is not True and self.twist is not False and self.twist != "pairs":
            raise ValueError(f"twist = {self.twist!r} is not one of the valid options "
                             "(True, 'pairs', False)")
        set_("shear_in_series", bool(self.shear_in_series))
        set_("film_stretch", v.non_negative("film_stretch", self.film_stretch))

    # --- derived constants ----------------------------------------------------------------------
    @property
    def has_film(self) -> bool:
        return self.film_thickness > 0.0

    def prefactor(self, wall: bool) -> float:
        """C in F_binder = C sqrt(R0b) integral G d(h^{3/2}): 8/3 pair, 16/3 wall (D1)."""
        return 16.0 / 3.0 if wall else 8.0 / 3.0

    @property
    def confined(self) -> bool:
        """True with the confined film of D20 (and a film to confine)."""
        return self.film_law == "confined" and self.has_film

    def layer_thickness(self, wall: bool) -> float:
        """t_L, the binder layer between the bodies at first contact: 2t (pair), t (wall)."""
        return self.film_thickness if wall else 2.0 * self.film_thickness

    def thin_prefactor(self, wall: bool) -> float:
        """C_t in F_thin = C_t R0b^2 int G d(h^3): 8 pi / t_L^3 with the confined film (D20),
        else 0 (docs/physics.md §2.7)."""
        if not self.confined:
            return 0.0
        return 8.0 * math.pi / self.layer_thickness(wall) ** 3

    def stone_gap(self, wall: bool) -> float:
        """Film overlap h at which the stones touch: 2t (pair), t or 2t (wall, D5)."""
        t = self.film_thickness
        if wall and self.wall_stone_gap == "film":
            return t
        return 2.0 * t

    def binder_contact_radius(self, stone_radii, wall: bool = False):
        """R0b: 1/R0b = 1/(r_i+t) + 1/(r_j+t) (pair) or r + t (wall) for D2 = "film"."""
        r = np.asarray(stone_radii, dtype=float)
        t = self.film_thickness if self.binder_radius == "film" else 0.0
        if wall:
            return (r[..., 0] if r.ndim and r.shape[-1:] == (2,) else r) + t
        return 1.0 / (1.0 / (r[..., 0] + t) + 1.0 / (r[..., 1] + t))

    def pull_off_force(self, stone_radii, wall: bool = False):
        """JKR critical tensile force F_c = 1.5 pi w R0b [N] (§3)."""
        return 1.5 * math.pi * self.surface_energy * self.binder_contact_radius(stone_radii, wall)

    def _wall_compliance(self) -> tuple[float, float]:
        """Normal (1-nu^2)/E and shear (2-nu)/G compliances of the wall (0, 0 if rigid)."""
        if math.isinf(self.wall_youngs_modulus):
            return 0.0, 0.0
        ew, nw = self.wall_youngs_modulus, self.wall_poisson_ratio
        gw = ew / (2.0 * (1.0 + nw))
        return (1.0 - nw**2) / ew, (2.0 - nw) / gw

    def kernel_parameters(self, wall: bool) -> np.ndarray:
        """The law's scalars in the layout the compiled kernel reads (see _binder_film.pyx)."""
        s = self.stone
        cw, gw = self._wall_compliance()
        c_stone = (1.0 - s.poisson_ratio**2) / s.youngs_modulus
        g_stone = (2.0 - s.poisson_ratio) / s.shear_modulus
        t = self.film_thickness
        return np.array([
            t,                                              # 0 film thickness
            self.prefactor(wall),                           # 1 C
            self.stone_gap(wall),                           # 2 gap
            c_stone,                                        # 3 normal compliance of one stone
            cw if wall else c_stone,                        # 4 normal compliance of the other body
            g_stone,                                        # 5 shear compliance of one stone
            gw if wall else g_stone,                        # 6 shear compliance of the other body
            self.friction,                                  # 7 mu
            1.5 * math.pi * self.surface_energy,            # 8 F_c / R0b
            1.0 if self.binder_radius == "stone" else 0.0,  # 9 binder radius mode
            1.0 if self.binder_tangential == "mindlin" else 0.0,  # 10 binder tangential mode
            self.tangential_coefficient,                    # 11 c_t
            t if wall else 2.0 * t,                         # 12 sheared film thickness
            16.0 / 3.0 if wall else 8.0 / 3.0,              # 13 Mindlin binder factor
            0.0 if (wall and not self.adhesive_walls) else 1.0,  # 14 adhesive
            1.0 if wall else 0.0,                           # 15 wall
            1.0 if self.twist is True or (self.twist == "pairs" and not wall) else 0.0,  # 16 twist (D18)
            1.0 if self.shear_in_series else 0.0,           # 17 film shear in series (D17)
            self.film_stretch * t,                          # 18 h_s, the neck's length (D19)
            self.thin_prefactor(wall),                      # 19 C_t of the confined film (D20)
        ])

    def branch_factors(self, dt: float):
        """E_i = exp(-dt/tau_i) and phi_i = -expm1(-x_i)/x_i for one step (§2.4)."""
        x = dt / np.asarray(self.binder.taus, dtype=float)
        return np.exp(-x), -np.expm1(-x) / x

    def new_history(self, n_contacts: int, *, tangential: bool = True) -> ContactHistory:
        return ContactHistory.empty(n_contacts, self.binder.n_branches, tangential=tangential,
                                    confined=self.confined)

    # --- the engine's protocol (contacts/protocol.py) ---------------------------------------------
    name = "binder_film"
    placeholders = ("binder", "binder_radius", "wall_stone_gap", "binder_tangential",
                    "tangential_coefficient", "film_stretch")   # D2, D5, D6, D19, the sets of §7.4
    supports_fracture = True

    def particle_radius(self, stone_radius):
        """The DEM sphere: stone radius + film thickness t (the one place t is added)."""
        return np.asarray(stone_radius, dtype=float) + self.film_thickness

    def engine_check(self, state, *, tangential: bool) -> None:
        """Every particle's radius must be its stone radius + the film thickness."""
        film = state.radius - state.stone_radius
        if np.any(np.abs(film - self.film_thickness) > 1e-12 * state.radius):
            raise ValueError("with the binder-film law every particle's radius must be its stone "
                             f"radius + film_thickness = {self.film_thickness:g} m "
                             "(use ParticleState.from_stones)")

    def engine_rows(self, k: int, *, wall: bool, tangential: bool) -> dict:
        """The ContactHistory of k contacts (its tangential rows always: the kernel skips them
        with tangential=False), the recorded (F_binder + F_stone, F_jkr, F_stone) ``forces`` and
        the ``tangential_force`` (k, 3)."""
        rows = dict(vars(self.new_history(k)))
        rows["forces"] = np.zeros((k, 3))
        rows["tangential_force"] = np.zeros((k, 3))
        return rows

    def relax_rows(self, rows: dict) -> None:
        """The film of a contact held at its present overlap for a long time (t -> inf in Eq 2):
        every Prony branch has relaxed, q_i = 0, so F_LR = C sqrt(R0b) G_inf h^(3/2) (and no
        binder tangential force: no shear has been applied). ``h_prev`` (the overlap) stays: the
        next step loads from it, with no jump. Used for contacts that overlap when a simulation
        is built from positions (protocol.py)."""
        rows["q"][...] = 0.0
        for name in ("t_inf", "t_branch"):
            rows[name][...] = 0.0

    def critical_time_step(self, state, max_overlap_ratio: float = 0.01) -> dict:
        """Every spring of the law between two equal stones of ``protocol.critical_particles``
        (§10.1), the binder at its
        instantaneous modulus G0 = G(0) (a glassy binder can be stiffer than the stones' Hertz
        contact), all at the film overlap h = gap + delta, delta = max_overlap_ratio r:
        normal: the stones' Hertz 2 E* sqrt(R*s delta) in parallel with the film's
        dF/dh = (3/2) C sqrt(R0b) G0 sqrt(h) (+ 3 C_t R0b^2 G0 h^2 with the confined film, D20);
        tangential: Mindlin 8 G* sqrt(R*s delta) in parallel
        with the film's G0 k_t(h) (D6); the estimates of protocol.hertz_time_step."""
        from .protocol import hertz_time_step

        st = self.stone
        g0 = self.binder.shear_modulus_0 if self.has_film else 0.0

        def film(r):
            h = self.stone_gap(False) + max_overlap_ratio * r
            r_b = float(self.binder_contact_radius(np.array([r, r])))
            k_film = 1.5 * self.prefactor(False) * math.sqrt(r_b) * g0 * math.sqrt(h)
            k_film += 3.0 * self.thin_prefactor(False) * r_b**2 * g0 * h**2    # D20 (0 if off)
            k_shear = g0 * float(binder_shear_stiffness(self, r_b, h, False)) if self.has_film else 0.0
            return k_film, k_shear

        g_s, g_o = _kernel_parameters(self, False)[[5, 6]]
        return hertz_time_step(state, st.youngs_modulus, st.poisson_ratio,
                               st.plane_strain_modulus / 2.0, max_overlap_ratio,
                               g_star=1.0 / (g_s + g_o), extra_normal=lambda r: film(r)[0],
                               extra_tangential=lambda r: film(r)[1])

    def engine_advance(self, ctx, n_steps: int):
        from .._core import _binder_engine

        s, c, w, wr = ctx.state, ctx.contacts, ctx.walls, ctx.wall_rows
        nb = self.binder.n_branches
        e_i, phi_i = self.branch_factors(ctx.dt) if ctx.dt > 0 else (np.ones(nb), np.ones(nb))

        def flat(h):
            tb = h["t_branch"]
            return (h["q"], h["h_prev"], h["bonded"], h["touching"], h["t_inf"],
                    tb.reshape(tb.shape[0], 3 * tb.shape[1]), h["t_stone"], h["normal_prev"])

        fr = ctx.fracture
        return _binder_engine.advance(
            int(n_steps), ctx.dt, _kernel_parameters(self, False), _kernel_parameters(self, True),
            self.binder.branch_moduli, self.binder.long_time_modulus, e_i, phi_i, ctx.gravity,
            ctx.half_skin_sq, s.x, s.v, s.omega, ctx.x_ref, s.radius, s.stone_radius,
            1.0 / s.inertial_mass, 1.0 / s.inertia, s.mass, c.pairs, c["live"], c["out"], c["ratio"],
            c.row_ptr, c.col_ptr, c.col_pair, w.point, w.normal, w.gyration, ctx.step_count,
            ctx.t_offset, w.velocity, w.shape, w.pp, w.inv_mass, w.applied, w.energy, ctx.part_ratio,
            ctx.force, ctx.torque, ctx.scratch, *flat(c.arrays), c["forces"], c["tangential_force"],
            *flat(wr), wr["forces"], wr["tangential_force"], ctx.frac_normal,
            float(fr.p) if fr else 2.0, float(fr.psi_min) if fr else 1e-6,
            float(fr.eps) if fr else 0.02, ctx.frac_limit,
            ctx.frac_plane, ctx.frac_strength, ctx.damping,
            ctx.num_threads, int(ctx.tangential), ctx.resume)

    def engine_elastic_energy(self, sim) -> float:
        """The stones' Hertz energy (2/5) F_stone delta [J] of every contact; the films are
        viscoelastic, so what they hold is booked with the dissipation."""
        el = 0.0
        for h_arr, f, wall in ((sim.pair_overlaps(), sim.contacts["forces"], False),
                               (sim.wall_overlaps().reshape(-1), sim.wall_rows["forces"], True)):
            el += float(np.sum(0.4 * f[:, 2] * np.maximum(h_arr - self.stone_gap(wall), 0.0)))
        return el

    def fracture_terms(self, sim):
        """Per pair and per (particle, wall) row the stone force F_stone [N] that Eq (8) compares
        with sigma_F R0s^2, and the normal compliances (one stone, the other stone, the wall)
        that StoneFracture.may_close weighs (§6.3)."""
        p, pw = self.kernel_parameters(False), self.kernel_parameters(True)
        return sim.contacts["forces"][:, 2], sim.wall_rows["forces"][:, 2], (p[3], p[4], pw[4])

    def recoverable_energy(self, hist, h, radii, psi, f_stone, wall) -> float:
        """What the elastic parts of one contact would give back [J]: the stones' Hertz spring
        (2/5) F_stone delta, their tangential spring |T_s|^2/(2 k_ts) and the binder's equilibrium
        branch (2/5) C sqrt(R0b) G_inf h^{5/2}, and with the confined film (D20) its thin-layer
        share C_t R0b^2 G_inf h^4 / 4 (simulate_contact's dissipated energy)."""
        if h <= 0:
            return 0.0
        e = 0.0
        delta = h - self.stone_gap(wall)
        if delta > 0:
            e += 0.4 * f_stone * delta
            if hist.has_tangential:
                p = self.kernel_parameters(wall)
                g_star = 1.0 / (p[5] / psi[0] + p[6] / psi[1])
                r_s = radii[0] if wall else 1.0 / (1.0 / radii[0] + 1.0 / radii[1])
                k_ts = 8.0 * g_star * np.sqrt(r_s * delta)
                e += float(np.dot(hist.t_stone[0], hist.t_stone[0])) / (2.0 * k_ts)
        if self.has_film:
            r_b = float(self.binder_contact_radius(radii, wall))
            e += 0.4 * self.prefactor(wall) * np.sqrt(r_b) * self.binder.long_time_modulus * h**2.5
            # D20: integral of C_t R0b^2 G_inf h^3 dh (0 without the confined film)
            e += 0.25 * self.thin_prefactor(wall) * r_b**2 * self.binder.long_time_modulus * h**4
        return float(e)

    # --- one step over many contacts ----------------------------------------------------------
    def step(self, history: ContactHistory, h, dt: float, *, stone_radii, ds=None, normal=None,
             psi=None, wall: bool = False, backend: str = "cython",
             num_threads: int | None = None, out: ContactForces | None = None) -> ContactForces:
        """Advance every contact by one step of length dt to film overlaps h (m,).

        stone_radii (m, 2) pair, (m,) wall; ds (m, 3) tangential displacement increments and
        normal (m, 3) unit contact normals (needed when the history is tangential); psi (m, 2)
        fracture stiffness factors in (0, 1] (default 1). The history is updated in place.
        """
        v.choice("backend", backend, _BACKENDS)
        dt = v.positive("dt", dt)
        m = history.n_contacts
        h = v.finite_array("h", h, shape=(m,))
        r = np.asarray(stone_radii, dtype=float)
        if wall and r.ndim == 1:
            r = np.stack([r, np.zeros_like(r)], axis=1)
        r = v.finite_array("stone_radii", r, shape=(m, 2))
        if np.any(r[:, 0] <= 0) or (not wall and np.any(r[:, 1] <= 0)):
            raise ValueError("stone_radii must be > 0 (valid range (0, inf))")
        if psi is None:
            psi = np.ones((m, 2))
        psi = v.finite_array("psi", psi, shape=(m, 2))
        if np.any(psi <= 0) or np.any(psi > 1):
            raise ValueError("psi (fracture stiffness factors) must lie in the valid range (0, 1]")
        tang = history.has_tangential
        if tang:
            if ds is None or normal is None:
                raise ValueError("a tangential history needs ds and normal, shape (m, 3)")
            ds = v.finite_array("ds", ds, shape=(m, 3))
            normal = v.finite_array("normal", normal, shape=(m, 3))
            norms = np.linalg.norm(normal, axis=1)
            if np.any(np.abs(norms - 1.0) > 1e-9):
                k = int(np.argmax(np.abs(norms - 1.0)))
                raise ValueError(f"normal[{k}] has length {norms[k]:.12g}; valid: unit vectors")
        else:
            ds = np.zeros((0, 3))
            normal = np.zeros((0, 3))
        if out is not None and (out.block is None or out.block.shape != (m, 3)):
            raise ValueError(f"out must come from ContactForces.empty({m})")
        return self.contact_step(history, h, dt, r, psi, ds, normal, wall, backend, num_threads, out)

    def contact_step(self, history, h, dt, r, psi, ds, normal, wall, backend="cython", num_threads=None,
                     out=None, effective_mass=None):
        """``step`` without the input checks (callers that validated once, e.g. simulate_contact;
        the law has no damping, so ``effective_mass`` does not enter)."""
        m = history.n_contacts
        tang = history.has_tangential
        e_i, phi_i = self.branch_factors(dt)
        if out is None:
            out = ContactForces.empty(m)
        if backend == "cython":
            from .._core import _binder_film, get_num_threads

            if num_threads is None:
                num_threads = 1 if m < 2048 else get_num_threads()
            status = np.empty(m, dtype=np.uint8)
            n_bad = _binder_film.step(
                _kernel_parameters(self, wall), self.binder.branch_moduli,
                self.binder.long_time_modulus, e_i, phi_i, h, r, psi, ds, normal,
                history.q, history.h_prev, history.bonded, history.touching,
                history.t_inf, history.t_branch.reshape(m if tang else 0, 3 * history.t_branch.shape[1]),
                history.t_stone, history.normal_prev, out.block, out.tangential, status, int(tang),
                int(num_threads),
            )
            bad = int(np.argmax(status)) if n_bad else -1
        else:
            bad = _step_numpy(self, wall, e_i, phi_i, h, r, psi, ds, normal, history, out, tang)
        if bad >= 0:
            c = float(np.dot(history.normal_prev[bad], normal[bad]))
            raise ValueError(
                f"contact {bad}: the contact normal turned by more than 90 degrees in one step "
                f"(n_prev . n = {c:.3g}; valid range (0, 1]); the step dt = {dt:g} s is too large"
            )
        return out


@lru_cache(maxsize=64)
def _kernel_parameters(law: BinderFilmContact, wall: bool) -> np.ndarray:
    p = law.kernel_parameters(wall)
    p.setflags(write=False)
    return p


# --- the law's equations, one small pure function each (the NumPy reference is composed of them;
# the compiled kernel _binder_film_law.pxi fuses the same steps in one loop) ------------------------
def prony_step(q, u_prev, u, e_i, phi_i, g_i):
    """§2.4, the exact recursion of Eq (2) for u = h^{3/2} linear over the step:
    q_i <- E_i q_i + G_i phi_i (u - u_prev), E_i = exp(-dt/tau_i), phi_i = (1 - E_i) tau_i / dt.
    q (m, N), u_prev and u (m,); returns the new q."""
    return e_i * q + g_i * phi_i * (u - u_prev)[:, None]


def lee_radok_force(prefactor, r_b, g_inf, u, q):
    """Eq (2) by the recursion: F_LR = C sqrt(R0b) (G_inf u + sum_i q_i), C = 8/3 pair, 16/3 wall (D1)."""
    return prefactor * np.sqrt(r_b) * (g_inf * u + q.sum(axis=1))


def thin_layer_force(thin_prefactor, r_b, g_inf, u3, q3):
    """D20, the confined film's share (docs/physics.md §2.7): F_thin = C_t R0b^2 (G_inf u3 +
    sum_i q3_i), u3 = h^3, C_t = 8 pi / t_L^3, q3 by prony_step on u3."""
    return thin_prefactor * r_b**2 * (g_inf * u3 + q3.sum(axis=1))


def jkr_limit(f_lr, bonded, f_c):
    """§3 and D4: a bonded contact carries tension down to -F_c (F_c = 1.5 pi w R0b); below it the
    bond breaks, and an unbonded film pushes only: F_binder = max(F_LR, 0). Returns (F_binder, the
    new bonded flags)."""
    bonded = np.where((bonded == 1) & (f_lr < -f_c), 0, bonded).astype(np.uint8)
    return np.where(bonded == 1, f_lr, np.maximum(f_lr, 0.0)), bonded


def neck_force(f_lr, h, h_s):
    """D19: the force of a bonded film stretched beyond the parting of its surfaces, -h_s < h <= 0:
    F = (1 + h/h_s) F_LR, F_LR the Lee-Radok force at u = 0 (the recursion relaxing its tension),
    so that F is continuous at h = 0 and falls to zero at h = -h_s. While it holds (F_LR < 0 and
    F > -F_c) the separating bodies do the work -integral F dh > 0 on the film (taken from their
    motion); the memory left when it ends at h = -h_s gives no force."""
    return (1.0 + h / h_s) * f_lr


def hertz_stone_force(delta, r_s, e_star):
    """Eq (4): F_stone = (4/3) E* sqrt(R0s) delta^{3/2} for delta = h - gap > 0, else 0."""
    d = np.maximum(delta, 0.0)
    return np.where(delta > 0.0, 4.0 / 3.0 * e_star * np.sqrt(r_s * d) * d, 0.0)


def binder_shear_stiffness(law, r_b, h, wall):
    """D6: the binder's tangential stiffness per unit modulus at overlap h: c_t pi a^2 / t_s
    ("area", a^2 = R0b h, t_s = 2t pair / t wall) or (8/3) a pair, (16/3) a wall ("mindlin")."""
    a2 = r_b * h
    if law.binder_tangential == "area":
        sheared = law.film_thickness if wall else 2.0 * law.film_thickness
        return law.tangential_coefficient * math.pi * a2 / sheared
    return law.prefactor(wall) * np.sqrt(a2)


def series_film_increment(ds, t_inf, t_branch, e_i, k_film, k_m):
    """D17: the film's share ds_f of the shear increment ds when the film (incremental stiffness
    k_film = k_b (G_inf + sum G_i phi_i) over the step, stored forces t_inf (m, 3) and t_branch
    (m, N, 3)) is in series with the stones' spring k_m: T_rel + k_film ds_f = T_old + k_m (ds -
    ds_f), T_old = t_inf + sum t_i, T_rel = t_inf + sum E_i t_i (relaxed over the step), so
    ds_f = (k_m ds + T_old - T_rel) / (k_film + k_m) (0 where both springs are 0: no contact)."""
    t_old = t_inf + t_branch.sum(axis=1)
    t_rel = t_inf + (e_i[None, :, None] * t_branch).sum(axis=1)
    k = k_film + k_m
    num = np.where((k > 0)[:, None], k_m[:, None] * ds + (t_old - t_rel), 0.0)
    return num / np.where(k > 0, k, 1.0)[:, None]


def tangential_increment(ds, n_old, n_new):
    """§5.1: the shear part of the increment ds, first in the mid-step plane (normal n_old + n_new:
    the step's motion happened while the normal turned), then in the plane of n_new."""
    m = n_old + n_new
    dst = ds - (np.sum(ds * m, axis=1) / np.sum(m * m, axis=1))[:, None] * m
    return dst - np.sum(dst * n_new, axis=1)[:, None] * n_new


def coulomb_cap(t_stone, cap):
    """§5.2: |T_s| <= mu F_stone, a spring force beyond the cap scaled onto it (slip)."""
    mag = np.linalg.norm(t_stone, axis=1)
    slip = mag > cap
    return t_stone * np.where(slip, cap / np.where(slip, mag, 1.0), 1.0)[:, None]


def rotate_frame(vec, n_old, n_new):
    """§5.3: the minimal rotation taking unit n_old to unit n_new, applied to vec (..., 3).

    R v = c v + w x v + (w . v) w / (1 + c),  c = n_old . n_new,  w = n_old x n_new (Rodrigues).
    """
    c = np.sum(n_old * n_new, axis=-1)
    w = np.cross(n_old, n_new)
    if vec.ndim == 3:  # (m, N, 3): one frame per row
        c, w = c[:, None], w[:, None, :]
    wv = np.sum(w * vec, axis=-1)
    return c[..., None] * vec + np.cross(w, vec) + (wv / (1.0 + c))[..., None] * w


def _step_numpy(law: BinderFilmContact, wall, e_i, phi_i, h, r, psi, ds, normal, hist, out, tang):
    """Readable vectorised reference of one step, composed of the functions above; returns -1, or
    the first contact whose normal turned by 90 degrees or more."""
    binder = law.binder
    active = h > 0.0
    r_b = law.binder_contact_radius(r, wall)
    nb = binder.n_branches
    c_t = law.thin_prefactor(wall)

    def film_force(q, u, u3, r_b_rows):
        """Lee-Radok on the first N columns of q, the confined film's share (D20) on the rest."""
        f = lee_radok_force(law.prefactor(wall), r_b_rows, binder.long_time_modulus, u, q[:, :nb])
        if c_t > 0.0:
            f = f + thin_layer_force(c_t, r_b_rows, binder.long_time_modulus, u3, q[:, nb:])
        return f

    def film_recursion(q, h_from, h_to):
        """prony_step on u = h^{3/2} (and on u3 = h^3 for the confined film)."""
        out = q.copy()
        out[:, :nb] = prony_step(q[:, :nb], h_from * np.sqrt(h_from), h_to * np.sqrt(h_to), e_i,
                                 phi_i, binder.branch_moduli)
        if c_t > 0.0:
            out[:, nb:] = prony_step(q[:, nb:], h_from**3, h_to**3, e_i, phi_i, binder.branch_moduli)
        return out
    # D19: bonded films whose surfaces have parted, with tension left, stay as a neck
    h_s = law.film_stretch * law.film_thickness
    neck = np.zeros(h.shape, dtype=bool)
    if law.has_film and h_s > 0.0 and not (wall and not law.adhesive_walls):
        cand = np.flatnonzero(~active & (hist.bonded == 1) & (hist.h_prev != 0.0) & (h > -h_s))
        if cand.size:
            hq = np.maximum(hist.h_prev[cand], 0.0)
            q_neck = film_recursion(hist.q[cand], hq, np.zeros(cand.size))
            f_lr = film_force(q_neck, 0.0, 0.0, r_b[cand])
            f_neck = neck_force(f_lr, h[cand], h_s)
            keep = (f_lr < 0.0) & ~(f_neck < -law.pull_off_force(r[cand], wall))
            cand, q_neck, f_neck = cand[keep], q_neck[keep], f_neck[keep]
            neck[cand] = True
    # contacts that have separated (and the necks' other rows): every state variable resets (D4)
    gone = ~active
    hist.q[gone] = 0.0
    hist.h_prev[gone] = 0.0
    hist.bonded[gone] = 1
    if tang:
        for arr in (hist.t_inf, hist.t_branch, hist.t_stone, hist.normal_prev):
            arr[gone] = 0.0
    r_s = r[:, 0] if wall else 1.0 / (1.0 / r[:, 0] + 1.0 / r[:, 1])
    hp = np.where(active, h, 0.0)
    h_before = np.maximum(hist.h_prev, 0.0)      # < 0: out of a neck (D19), u_prev = 0

    # binder (Eq 2, §2.4, §3)
    if law.has_film:
        u = hp * np.sqrt(hp)
        # the step's mid-point overlap (a new contact: h_prev = 0): the tangential stiffnesses
        # are taken there (second order in dt for T += k(h) ds)
        h_mid = 0.5 * (h_before + hp)
        hist.q[:] = np.where(active[:, None], film_recursion(hist.q, h_before, hp), 0.0)
        f_lr = film_force(hist.q, u, hp**3, r_b)
        hist.h_prev[:] = hp
        if not (wall and not law.adhesive_walls):
            f_b, bonded = jkr_limit(f_lr, hist.bonded, law.pull_off_force(r, wall))
            hist.bonded[:] = np.where(active, bonded, hist.bonded)
        else:
            f_b = np.maximum(f_lr, 0.0)
        f_b = np.where(active, f_b, 0.0)
    else:
        f_b = np.zeros_like(h)
        h_mid = hp            # no film: the previous overlap is not kept

    # stones (Eq 4, §4): Hertz once h exceeds the gap, the fracture factors on the compliances
    delta = hp - law.stone_gap(wall)
    touch = delta > 0.0
    c_s, c_o = _kernel_parameters(law, wall)[[3, 4]]
    f_s = hertz_stone_force(delta, r_s, 1.0 / (c_s / psi[:, 0] + c_o / psi[:, 1]))

    if tang:
        n_new = normal
        has_prev = np.sum(hist.normal_prev**2, axis=1) > 0.0
        cosang = np.sum(hist.normal_prev * n_new, axis=1)
        wrong = active & has_prev & ~(cosang > 0.0)
        if wrong.any():
            return int(np.flatnonzero(wrong)[0])
        n_old = np.where(has_prev[:, None], hist.normal_prev, n_new)
        rot = active & has_prev
        if rot.any():       # §5.3
            for arr in (hist.t_inf, hist.t_branch, hist.t_stone):
                arr[rot] = rotate_frame(arr[rot], n_old[rot], n_new[rot])
        dst = np.where(active[:, None], tangential_increment(ds, n_old, n_new), 0.0)
        if law.has_film:    # §5.1: viscoelastic stick through the same recursion
            k = binder_shear_stiffness(law, r_b, h_mid, wall)
            dsf = dst
            if law.shear_in_series:     # D17
                k_prev = binder_shear_stiffness(law, r_b, h_before, wall)
                shrink = active & (hp < h_before)
                scale = np.where(shrink, binder_shear_stiffness(law, r_b, hp, wall)
                                 / np.where(shrink, k_prev, 1.0), 1.0)
                hist.t_inf *= scale[:, None]
                hist.t_branch *= scale[:, None, None]
                g_s, g_o = _kernel_parameters(law, wall)[[5, 6]]
                k_m = 8.0 / (g_s / psi[:, 0] + g_o / psi[:, 1]) * np.sqrt(r_b * h_mid)
                dsf = series_film_increment(dst, hist.t_inf, hist.t_branch, e_i,
                                            k * (binder.long_time_modulus
                                                 + np.sum(binder.branch_moduli * phi_i)), k_m)
            hist.t_inf += (k * binder.long_time_modulus)[:, None] * dsf
            hist.t_branch[:] = (e_i[None, :, None] * hist.t_branch + k[:, None, None]
                                * (binder.branch_moduli * phi_i)[None, :, None] * dsf[:, None, :])
        # §5.2: Mindlin spring at the mid-point overlap, Coulomb cap mu F_stone
        g_s, g_o = _kernel_parameters(law, wall)[[5, 6]]
        g_star = 1.0 / (g_s / psi[:, 0] + g_o / psi[:, 1])
        hist.t_stone[(touch & (hist.touching == 0)) | ~touch] = 0.0
        a_mid = np.sqrt(r_s * np.maximum(h_mid - law.stone_gap(wall), 0.0))
        hist.t_stone += (8.0 * g_star * a_mid)[:, None] * np.where(touch[:, None], dst, 0.0)
        hist.t_stone[:] = coulomb_cap(hist.t_stone, law.friction * f_s)
        out.tangential[:] = hist.t_inf + hist.t_branch.sum(axis=1) + hist.t_stone
        out.tangential[~active] = 0.0
        hist.normal_prev[:] = np.where(active[:, None], n_new, 0.0)

    hist.touching[:] = touch.astype(np.uint8)
    if neck.any():
        hist.q[neck] = q_neck
        hist.h_prev[neck] = np.minimum(h[neck], -1e-300)
        if tang:            # no shear in a neck; its normal is kept
            hist.normal_prev[neck] = normal[neck]
        f_b = np.where(neck, 0.0, f_b)
        f_b[neck] = f_neck
    out.binder[:] = f_b
    out.stone[:] = f_s
    out.normal[:] = f_b + f_s
    return -1
