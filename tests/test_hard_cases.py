"""Hard cases of the engine: where an explicit DEM step breaks (PHYSICS D17-D19, issue list).

First: the critical time step from every spring of a law, each against a reference that does not
use the estimate's code (the law's own forces differentiated numerically, or the eigenvalues of
the linearised two-sphere system).
"""

import dataclasses
import math

import numpy as np
import pytest

from dem_asphalt.contacts import BinderFilmContact
from dem_asphalt.contacts.binder_film import ContactHistory
from dem_asphalt.contacts.hertz_mindlin import HertzMindlin
from dem_asphalt.engine import ParticleState, Simulation, critical_time_step
from dem_asphalt.materials import Binder, Stone

R, T = 0.5e-3, 0.05e-3


def _stones():
    # two stones of the smallest radius (the estimate's pair), far apart: only the masses matter
    x = np.array([[0.0, 0.0, 0.0], [0.01, 0.0, 0.0]])
    return ParticleState.from_stones(x, np.full(2, R), T, density=2650, mass_scaling=1)


def _instantaneous_normal_force(law, h):
    """F(h) of a fresh pair contact loaded to h in one step of 1e-12 s: the binder at G(0)."""
    hist = ContactHistory.empty(1, law.binder.n_branches, tangential=False)
    out = law.step(hist, np.array([h]), 1e-12, stone_radii=np.array([[R, R]]))
    return float(out.normal[0])


def test_a_glassy_binder_shortens_the_normal_time_step_as_its_instantaneous_stiffness_says():
    # G0 = 1 GPa (a cold binder): the film's stiffness at the stones' contact is comparable with
    # the stones' Hertz stiffness. Reference: k = dF/dh of the law's own force at h = 2t + delta
    # (central difference, relative error ~(eps/delta)^2 = 1e-6), in 2 sqrt(m*/k).
    glassy = dataclasses.replace(Binder.at_temperature(150), shear_modulus_0=1e9)
    law = BinderFilmContact(Stone(), glassy, T)
    st = _stones()
    delta = 0.01 * R
    h, eps = 2 * T + delta, 1e-3 * delta
    k = (_instantaneous_normal_force(law, h + eps) - _instantaneous_normal_force(law, h - eps)) / (2 * eps)
    m_eff = 0.5 * st.inertial_mass[0]
    est = critical_time_step(st, law)
    assert est["normal"] == pytest.approx(2 * math.sqrt(m_eff / k), rel=1e-4)
    # and it is the film that made it shorter: the same stones with a soft binder
    soft = critical_time_step(st, BinderFilmContact(Stone(), Binder.at_temperature(150), T))
    assert est["normal"] < 0.95 * soft["normal"]


def _two_sphere_tangential_omega_max(k_t, m, radius):
    """Largest angular frequency of two equal spheres (mass m, inertia 0.4 m r^2) joined at their
    contact point by a tangential spring k_t: DOFs (x1, theta1, x2, theta2) along one tangential
    direction, the spring stretched by s = x1 + r theta1 - x2 + r theta2."""
    b = np.array([1.0, radius, -1.0, radius])
    stiff = k_t * np.outer(b, b)
    mass = np.diag([m, 0.4 * m * radius**2, m, 0.4 * m * radius**2])
    return math.sqrt(np.max(np.linalg.eigvals(np.linalg.solve(mass, stiff)).real))


def test_the_tangential_time_step_is_the_stuck_pairs_fastest_mode():
    law = HertzMindlin(friction=0.5)
    st = ParticleState(np.array([[0.0, 0, 0], [0.01, 0, 0]]), np.full(2, 1e-3), density=2650)
    est = critical_time_step(st, law)
    a = math.sqrt(0.5 * 1e-3 * 0.01 * 1e-3)          # contact radius at delta = 1 % of r
    k_t = 8 * law.g_star * a
    omega = _two_sphere_tangential_omega_max(k_t, st.inertial_mass[0], 1e-3)
    assert est["tangential"] == pytest.approx(2 / omega, rel=1e-12)
    assert est["stiffness"] == min(est["normal"], est["tangential"])
    # frictionless: no tangential spring, the normal estimate alone
    assert "tangential" not in critical_time_step(st, HertzMindlin(friction=0.0))


def test_a_time_step_between_the_tangential_and_normal_limits_is_refused_naming_the_spring():
    st = ParticleState(np.array([[0.0, 0, 0], [0.01, 0, 0]]), np.full(2, 1e-3), density=2650)
    est = critical_time_step(st, HertzMindlin(friction=0.5))
    dt = 0.5 * (est["tangential"] + est["normal"])
    with pytest.raises(ValueError, match="tangential spring"):
        Simulation(st, HertzMindlin(friction=0.5), dt=dt, gravity=(0, 0, 0))
    Simulation(st, HertzMindlin(friction=0.0), dt=dt, gravity=(0, 0, 0))   # no shear spring: fine


def _weak_stone_compression(fracture_every):
    """64 binder-coated stones under a force-controlled lid; four weak stones fracture (the
    regression tier's binder run, at a chosen check interval)."""
    import regression_runs

    orig = Simulation.__init__

    def init(self, *a, **kw):
        kw["fracture_every"] = fracture_every
        orig(self, *a, **kw)

    Simulation.__init__ = init
    try:
        return regression_runs.binder_compression()
    finally:
        Simulation.__init__ = orig


def test_fracture_is_caught_at_the_step_the_strength_is_exceeded_whatever_the_check_interval():
    # the kernel stops a call at the step in which a stone contact exceeds sigma_F R0s^2, so the
    # periodic check (planes opening and closing) no longer decides when a stone breaks: every
    # stone breaks at the same step with checks every step, every 50 (the default) or every 1000
    # (with checks only every 50 steps, the events used to land on multiples of 50, up to 49
    # steps after the peak that caused them)
    every_step = _weak_stone_compression(1).fracture_events
    assert len(every_step) == 4 and any(step % 50 for step, _ in every_step)
    for every in (50, 1000):
        assert _weak_stone_compression(every).fracture_events == every_step


# --- D17: the film's shear spring in series with the stones' Mindlin spring --------------------
GLASSY = dataclasses.replace(Binder.at_temperature(150), shear_modulus_0=1e9)


def _shear_step(law, hist, h, ds, dt=1e-12):
    """One step of a single pair contact along x (normal z) with shear increment ds along x."""
    out = law.step(hist, np.array([h]), dt, stone_radii=np.array([[R, R]]),
                   ds=np.array([[ds, 0.0, 0.0]]), normal=np.array([[0.0, 0.0, 1.0]]))
    return float(out.tangential[0, 0])


def test_as_the_film_vanishes_the_shear_stiffness_becomes_the_stones_mindlin_spring():
    # t = 1 pm of a glassy binder: the film alone (D6) would be ~2500x stiffer than the stones'
    # Mindlin spring 8 G* a at the film's contact radius a = sqrt(R0b h); in series the contact is
    # as stiff as the stones (reference: Mindlin's 8 G* a, 1/G* = 2 (2 - nu)/G for equal stones;
    # the series error k_M/k_film ~ 4e-4 sets the tolerance)
    t = 1e-12
    h = 1.5 * t
    stone = Stone()
    g = stone.youngs_modulus / (2 * (1 + stone.poisson_ratio))
    k_mindlin = 8 * g / (2 * (2 - stone.poisson_ratio)) * math.sqrt(0.5 * (R + t) * h)
    ds = 1e-15
    series = BinderFilmContact(stone, GLASSY, t)
    alone = BinderFilmContact(stone, GLASSY, t, shear_in_series=False)
    k = {}
    for name, law in (("series", series), ("alone", alone)):
        hist = ContactHistory.empty(1, law.binder.n_branches)
        _shear_step(law, hist, h, 0.0)        # reach h first: the next step's mid-point is h
        k[name] = _shear_step(law, hist, h, ds) / ds
    assert k["series"] == pytest.approx(k_mindlin, rel=1e-3)
    assert k["alone"] > 1000 * k_mindlin          # D6 alone grows without bound as t -> 0


def test_the_stored_film_shear_falls_with_the_film_stiffness_as_the_contact_shrinks():
    # shear a film contact, then halve its overlap with no further shear, in steps of 1e-12 s
    # (no relaxation): the stored shear follows k_film(h)/k_film(h_prev) = h/h_prev (the "area"
    # law, D6) and so goes to 0 as h -> 0, where D6 alone keeps it until the contact resets
    t = 0.05e-3
    for in_series, expect in ((True, 0.5), (False, 1.0)):
        law = BinderFilmContact(Stone(), Binder.at_temperature(150), t, shear_in_series=in_series)
        hist = ContactHistory.empty(1, law.binder.n_branches)
        h1 = 0.5 * t
        _shear_step(law, hist, h1, 0.0)
        before = _shear_step(law, hist, h1, 1e-7)
        after = _shear_step(law, hist, 0.5 * h1, 0.0)
        assert after / before == pytest.approx(expect, rel=1e-6)
