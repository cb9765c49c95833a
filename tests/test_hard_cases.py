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
