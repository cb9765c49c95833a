"""The linear spring-dashpot law, added through docs/adding_a_contact_law.md alone: its closed
forms (a damped oscillator) in the engine and in simulate_contact, a pour, threads, checkpoints."""

import math

import numpy as np
import pytest

from dem_asphalt._core import openmp_enabled
from dem_asphalt.contacts import simulate_contact
from dem_asphalt.contacts.linear_spring import LinearSpring
from dem_asphalt.engine import ParticleState, Simulation, open_box

R, RHO = 1e-3, 2500.0


def _pair(law, v0, dt):
    st = ParticleState(np.array([[0, 0, 0], [2 * R + 1e-6, 0, 0.0]]), np.array([R, R]), density=RHO,
                       v=np.array([[v0 / 2, 0, 0], [-v0 / 2, 0, 0]]))
    return Simulation(st, law, dt=dt, gravity=(0, 0, 0), skin=2e-4)


@pytest.mark.parametrize("e", [1.0, 0.8, 0.4])
def test_head_on_impact_lasts_and_rebounds_as_the_damped_oscillator(e):
    law = LinearSpring(normal_stiffness=1e4, restitution=e, friction=0.0)
    sim = _pair(law, 0.2, 1e-7)
    m_eff = 0.5 * sim.state.mass[0]
    zeta = -math.log(e) / math.sqrt(math.pi**2 + math.log(e) ** 2)
    tc = math.pi / (math.sqrt(law.normal_stiffness / m_eff) * math.sqrt(1 - zeta**2))
    rec = sim.run(steps=int(1.5 * tc / 1e-7), record_every=1, progress=False,
                  recorders={"d": lambda s: 2 * R - np.linalg.norm(s.state.x[0] - s.state.x[1])})
    touching = np.flatnonzero(rec["d"] > 0)
    # the closed forms of x'' + 2 zeta w0 x' + w0^2 x = 0; tolerance: 1e-7 s steps on a ~1e-4 s
    # contact resolve its start and end to 1e-3 of its length
    assert (touching[-1] - touching[0] + 1) * 1e-7 == pytest.approx(tc, rel=2e-3)
    v_out = sim.state.v[1, 0] - sim.state.v[0, 0]
    assert v_out / 0.2 == pytest.approx(e, rel=2e-3)


def test_simulate_contact_drives_it_with_the_closed_form_force():
    law = LinearSpring(normal_stiffness=3e4, restitution=0.5, friction=0.0)
    t = np.linspace(0, 1e-3, 101)
    h = 2e-5 * np.sin(np.pi * t / 1e-3)
    undamped = simulate_contact(law, t, h, stone_radii=(R, R))
    np.testing.assert_allclose(undamped.normal_force, 3e4 * np.maximum(h, 0), rtol=1e-12, atol=1e-18)
    m = 1e-5
    damped = simulate_contact(law, t, h, stone_radii=(R, R), effective_mass=m)
    c = 2 * law.damping_ratio * math.sqrt(3e4 * m)
    rate = np.diff(h) / np.diff(t)           # the backward difference the driver takes
    np.testing.assert_allclose(damped.normal_force[1:-1], 3e4 * h[1:-1] + c * rate[:-1], rtol=1e-10)


def test_coulomb_cap_in_simulate_contact():
    law = LinearSpring(normal_stiffness=1e4, tangential_stiffness=5e3, friction=0.3)
    t = np.linspace(0, 1, 201)
    h = np.full(t.size, 1e-5)
    s = np.linspace(0, 1e-5, t.size)
    res = simulate_contact(law, t, h, stone_radii=(R, R), tangential=s)
    ft = res.tangential_magnitude
    # stick: k_t s until the cap mu k_n h = 0.03 N, then slip at the cap
    np.testing.assert_allclose(ft[1:], np.minimum(5e3 * s[1:], 0.3 * 1e4 * 1e-5), rtol=1e-9)


def _pour(threads, steps=20_000, law=None):
    rng = np.random.default_rng(3)
    side, pitch = 5, 2.4e-3
    grid = np.stack(np.meshgrid(*[np.arange(side)] * 3, indexing="ij"), -1).reshape(-1, 3)
    x = (grid + 0.5) * pitch + rng.uniform(-2e-4, 2e-4, grid.shape)
    st = ParticleState(x, rng.uniform(0.8e-3, 1.1e-3, len(x)), density=RHO)
    sim = Simulation(st, law or LinearSpring(), dt=5e-6, walls=open_box(side * pitch), skin=2e-4,
                     num_threads=threads)
    sim.advance(steps)
    return sim


def test_a_pour_comes_to_rest_in_the_box():
    start = _pour(1, 0).energy()
    sim = _pour(1, 40_000)
    s = sim.state
    assert sim.rebuilds > 5
    assert np.all(s.x[:, 2] > 0) and np.all(s.x[:, :2] > 0) and np.all(s.x[:, :2] < 5 * 2.4e-3)
    e = sim.energy()
    drop = start["gravity"] - e["gravity"]
    assert drop > 0 and e["kinetic"] < 1e-2 * drop               # fallen, and come to rest
    assert e["dissipated"] > 0.5 * drop                          # the dashpots took it out


def test_an_elastic_frictionless_pour_keeps_its_energy():
    # e = 1, mu = 0: nothing dissipates, so kinetic + gravity + the law's spring energy
    # (k_n delta^2 / 2, engine_elastic_energy) stay constant. Tolerance 3 % of the drop: the
    # measured imbalance is 1.3 % at this dt and 0.13 % at half of it (contacts that start inside
    # a step); a wrong spring energy would miss by tens of per cent, since the springs hold 0.46
    # of the drop at the start (a few particles begin overlapping a wall)
    law = LinearSpring(restitution=1.0, friction=0.0)
    sim = _pour(1, 20_000, law)
    e = sim.energy()
    drop = _pour(1, 0, law).energy()["gravity"] - e["gravity"]
    assert drop > 0 and e["kinetic"] > 0.1 * drop                # it fell and still bounces
    assert abs(e["dissipated"]) < 3e-2 * drop


@pytest.mark.skipif(not openmp_enabled(), reason="built without OpenMP")
def test_one_and_two_threads_are_bitwise_identical_and_a_checkpoint_resumes(tmp_path):
    a, b = _pour(1, 8000), _pour(2, 8000)
    np.testing.assert_array_equal(a.state.x, b.state.x)
    np.testing.assert_array_equal(a.contacts["xi"], b.contacts["xi"])
    a.save_checkpoint(tmp_path / "cp.npz")
    resumed = Simulation.load_checkpoint(tmp_path / "cp.npz", a.law, a.walls)
    resumed.advance(4000)
    b.advance(4000)
    np.testing.assert_array_equal(resumed.state.x, b.state.x)


def test_bad_input_names_the_parameter():
    with pytest.raises(ValueError, match="normal_stiffness"):
        LinearSpring(normal_stiffness=0)
    with pytest.raises(ValueError, match="restitution"):
        LinearSpring(restitution=1.5)
    sim = _pour(1, 1)
    with pytest.raises(ValueError, match="dt = "):
        Simulation(sim.state, LinearSpring(normal_stiffness=1e9), dt=1e-4)
