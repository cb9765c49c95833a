"""Graded mass scaling (D21): stones below a reference radius r_ref scaled by S (r_ref / r)^2.

References are hand formulas: the inertial mass S_i m_i, the critical step of an equal Hertz pair
2 sqrt(m*/k), k = 2 Y* sqrt(R* delta) at delta = 1 % of r, and the inertial number
gamma_dot d sqrt(S_i rho / P); none is read from the code under test.
"""

import math

import numpy as np
import pytest

from dem_asphalt.contacts.hertz_mindlin import HertzMindlin
from dem_asphalt.engine import ParticleState, Simulation, open_box
from dem_asphalt.scenes import inertial_number
from dem_asphalt.scenes.sample import resolve_scaling_radius

RHO, E, NU = 2650.0, 50e9, 0.2


def _hand_normal_step(r, s):
    """2 sqrt(m*/k) of two equal bare stones of radius r at mass scaling s, delta = 0.01 r."""
    m = RHO * 4.0 / 3.0 * math.pi * r**3 * s
    y_star = E / (2.0 * (1.0 - NU**2))
    k = 2.0 * y_star * math.sqrt(0.5 * r * 0.01 * r)
    return 2.0 * math.sqrt(0.5 * m / k)


def _state(radii, s=100.0, r_ref=None):
    x = np.column_stack([np.arange(len(radii)) * 0.03, np.zeros(len(radii)), np.zeros(len(radii))])
    return ParticleState(x, np.asarray(radii, float), density=RHO, mass_scaling=s, mass_scaling_radius=r_ref)


LAW = HertzMindlin(youngs_modulus=E, poisson_ratio=NU, restitution=0.5, friction=0.0)


def test_each_stone_below_the_reference_radius_gets_the_inertial_mass_of_the_formula():
    radii = np.array([1e-3, 2e-3, 3e-3, 5e-3])
    st = _state(radii, s=100.0, r_ref=3e-3)
    m = RHO * 4.0 / 3.0 * math.pi * radii**3
    want = 100.0 * m * np.array([9.0, 2.25, 1.0, 1.0])      # (3/1)^2, (3/2)^2, 1, 1 (not below)
    np.testing.assert_allclose(st.inertial_mass, want, rtol=1e-14)      # rounding only
    np.testing.assert_allclose(st.inertia, 0.4 * want * radii**2, rtol=1e-14)
    np.testing.assert_allclose(st.mass, m, rtol=1e-14)      # the weight stays the true weight


def test_graded_scaling_gives_every_small_stone_the_reference_stones_inertial_number():
    # I = gamma_dot d sqrt(S_i rho / P): d sqrt(S_i) = 2 r sqrt(S) r_ref / r = 2 r_ref sqrt(S)
    radii = np.array([1e-3, 1.7e-3, 2.5e-3])
    st = _state(radii, s=300.0, r_ref=2.5e-3)
    s_i = st.inertial_mass / st.mass
    i_each = [inertial_number(0.11, 2 * r, si * RHO, 600e3) for r, si in zip(radii, s_i, strict=True)]
    np.testing.assert_allclose(i_each, inertial_number(0.11, 5e-3, 300.0 * RHO, 600e3), rtol=1e-13)


def test_the_critical_step_is_set_by_the_reference_radius_not_the_smallest_stone():
    radii = [1e-3, 3e-3]
    uniform = LAW.critical_time_step(_state(radii))["normal"]
    graded = LAW.critical_time_step(_state(radii, r_ref=3e-3))["normal"]
    # uniform: the pair of the smallest stones; graded: every stone at or below r_ref has
    # m_i S_i / r_i of the r_ref stone, so the step is that of a pair of r_ref stones at S
    assert uniform == pytest.approx(_hand_normal_step(1e-3, 100.0), rel=1e-12)
    assert graded == pytest.approx(_hand_normal_step(3e-3, 100.0), rel=1e-12)
    assert graded / uniform == pytest.approx(3.0, rel=1e-12)    # r_ref / r_min


def test_a_reference_radius_between_the_stones_takes_the_worse_of_the_two_candidates():
    # r_ref = 2 mm: the 1 mm stone is scaled to the 2 mm stone's step, the 3 mm stone is not
    # scaled up but has a larger step of its own; the estimate must be the 2 mm-equivalent one
    step = LAW.critical_time_step(_state([1e-3, 3e-3], r_ref=2e-3))["normal"]
    assert step == pytest.approx(_hand_normal_step(2e-3, 100.0), rel=1e-12)


def test_set_mass_scaling_moves_dt_with_the_estimate_and_back_bit_for_bit():
    st = _state([1e-3, 3e-3])
    sim = Simulation(st, LAW, dt=0.2 * LAW.critical_time_step(st)["normal"], walls=open_box(0.1))
    dt0, m0 = sim.dt, st.inertial_mass.copy()
    sim.set_mass_scaling(100.0, radius=3e-3)
    assert sim.dt == pytest.approx(3.0 * dt0, rel=1e-12)
    sim.set_mass_scaling(100.0)                 # "keep": the graded radius stays
    assert sim.state.mass_scaling_radius == 3e-3
    sim.set_mass_scaling(100.0, radius=None)
    assert sim.dt == pytest.approx(dt0, rel=1e-12)
    np.testing.assert_array_equal(sim.state.inertial_mass, m0)
    # a step above the stiffest spring's critical step is refused, naming the S and radius asked
    # for; the state keeps its own
    dt1 = sim.dt
    with pytest.raises(ValueError, match=r"mass_scaling = 1 \(graded below radius 0.003 m\)"):
        sim.set_mass_scaling(1.0, dt=100 * dt0, radius=3e-3)
    assert (sim.state.mass_scaling, sim.state.mass_scaling_radius, sim.dt) == (100.0, None, dt1)
    np.testing.assert_array_equal(sim.state.inertial_mass, m0)


def test_a_checkpoint_keeps_the_graded_radius():
    st = _state([1e-3, 3e-3], r_ref=2e-3)
    sim = Simulation(st, LAW, dt=1e-6, walls=open_box(0.1))
    twin = sim.copy()
    assert twin.state.mass_scaling_radius == 2e-3
    np.testing.assert_array_equal(twin.state.inertial_mass, st.inertial_mass)


@pytest.mark.parametrize("bad", [0.0, -1e-3, math.nan, "median"])
def test_a_bad_reference_radius_is_refused_naming_it(bad):
    with pytest.raises(ValueError, match="mass_scaling_radius"):
        if isinstance(bad, str):
            resolve_scaling_radius(bad, np.ones(3))
        else:
            _state([1e-3, 2e-3], r_ref=bad)


def test_a_graded_pour_at_the_larger_step_keeps_its_energy_bounded():
    # a 4:1 size ratio poured into a box under gravity at 0.2 of the graded normal estimate (2.5x
    # the uniform step): the kinetic energy never exceeds the potential energy released plus the
    # start (the scaled inertia only slows the motion; gravity acts on the true mass); nobody
    # leaves the box, no NaN
    rng = np.random.default_rng(7)
    big, small, width = 2.0e-3, 0.5e-3, 10e-3
    xb = np.array([[2.5e-3 + 5e-3 * (k % 2), 2.5e-3 + 5e-3 * ((k // 2) % 2), 2.5e-3 + 4.5e-3 * (k // 4)]
                   for k in range(8)])
    g = (np.arange(8) + 0.5) * (width / 8)
    xs = np.array([[a, b, 12e-3 + 1.2e-3 * c] for a in g for b in g for c in range(2)])
    x = np.concatenate([xb, xs]) + rng.uniform(-1e-4, 1e-4, (len(xb) + len(xs), 3))
    r = np.concatenate([np.full(len(xb), big), np.full(len(xs), small)])
    st = ParticleState(x, r, density=RHO, mass_scaling=100.0, mass_scaling_radius=big)
    law = HertzMindlin(youngs_modulus=E, poisson_ratio=NU, restitution=0.5, friction=0.7)
    est = law.critical_time_step(st)
    dt = min(0.2 * est["normal"], est["stiffness"])
    uniform = law.critical_time_step(ParticleState(x, r, density=RHO, mass_scaling=100.0))["normal"]
    assert est["normal"] / uniform == pytest.approx(big / small, rel=1e-12)
    sim = Simulation(st, law, dt=dt, walls=open_box(width), gravity=(0, 0, -9.81), skin=0.4 * small)
    e0 = sim.energy()
    for _ in range(20):
        sim.advance(1000)
        e = sim.energy()
        released = e0["gravity"] - e["gravity"]
        assert e["kinetic"] + e["rotational"] <= e0["kinetic"] + released * (1 + 1e-9) + 1e-15
    s = sim.state
    assert np.all(np.isfinite(s.x)) and released > 0
    inside = (s.x[:, :2] > -1e-6) & (s.x[:, :2] < width + 1e-6)
    assert inside.all() and np.all(s.x[:, 2] > 0)
