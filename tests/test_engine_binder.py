"""The engine with the binder-film law: consistency with the single-contact driver, equilibrium on
a film, thread independence."""

import math

import numpy as np
import pytest

from dem_asphalt._core import openmp_enabled
from dem_asphalt.contacts import BinderFilmContact, simulate_contact
from dem_asphalt.engine import ParticleState, PlaneWall, Simulation, open_box
from dem_asphalt.materials import Binder, Stone

T = 0.5e-3
BINDER = Binder.at_temperature(150).scaled(0.43)
LAW = BinderFilmContact(Stone(), BINDER, T, surface_energy=20.0)


def test_particle_on_a_film_settles_where_the_relaxed_film_carries_its_weight():
    r = 4e-3
    st = ParticleState.from_stones(np.array([[0, 0, r + T - 1e-5]]), np.array([r]), T, density=2650)
    sim = Simulation(st, LAW, dt=5e-6, walls=[PlaneWall()], gravity=(0, 0, -9.81))
    sim.advance(200_000)                                   # 1 s = 60 tau_1
    weight = st.mass[0] * 9.81
    # relaxed wall film: (16/3) sqrt(r + t) G_inf h^{3/2} = m g (PHYSICS §2.3)
    h_eq = (weight / (16 / 3 * math.sqrt(r + T) * BINDER.long_time_modulus)) ** (2 / 3)
    h = st.radius[0] - st.x[0, 2]
    assert h == pytest.approx(h_eq, rel=5e-3)               # residual oscillation after 1 s
    assert sim.wall_forces[0, 0] == pytest.approx(weight, rel=5e-3)
    assert h < T                                            # the stone never reaches the wall


def test_engine_pair_force_equals_the_single_contact_driver():
    # two particles driven at a constant closing speed (inertia scaled by 1e12: the contact force
    # does not change their motion); the engine's h(t) replayed through simulate_contact must
    # give the same forces: same law, same steps, geometry and history handled by the engine.
    r_i, r_j = 4e-3, 3e-3
    x = np.array([[0.0, 0, 0], [r_i + r_j + 2 * T + 2e-5, 0, 0]])
    st = ParticleState.from_stones(x, np.array([r_i, r_j]), T, density=2650, mass_scaling=1e12,
                                   v=np.array([[5e-3, 0, 0], [-5e-3, 0, 0]]))
    sim = Simulation(st, LAW, dt=2e-5, gravity=(0, 0, 0), skin=2e-3)
    rec = sim.run(steps=11_000, record_every=1, progress=False, recorders={
        "h": lambda s: s._pair_overlaps()[0] if s.pairs.shape[0] else -1.0,
        "f": lambda s: s.pair_forces[0, 0] if s.pairs.shape[0] else 0.0})
    assert rec["h"].max() > 2 * T                          # through the films into stone contact
    ref = simulate_contact(LAW, rec["time"], rec["h"], stone_radii=(r_i, r_j))
    np.testing.assert_allclose(rec["f"], ref.normal_force, rtol=1e-9, atol=1e-12)


@pytest.mark.skipif(not openmp_enabled(), reason="built without OpenMP")
def test_binder_pour_is_bitwise_identical_for_one_and_two_threads():
    def pour(threads):
        rng = np.random.default_rng(5)
        n, side = 125, 5
        grid = np.stack(np.meshgrid(*[np.arange(side)] * 3, indexing="ij"), -1).reshape(-1, 3)[:n]
        x = (grid + 0.5) * 11e-3 + rng.uniform(-3e-4, 3e-4, (n, 3))
        r = rng.uniform(2e-3, 4e-3, n)
        st = ParticleState.from_stones(x, r, T, density=2650)
        sim = Simulation(st, LAW, dt=2e-6, walls=open_box(side * 11e-3), skin=1e-3, num_threads=threads)
        sim.advance(30_000)
        return sim
    a, b = pour(1), pour(2)
    assert a.rebuilds > 1 and np.count_nonzero(a.pair_forces[:, 0]) > 10
    np.testing.assert_array_equal(a.state.x, b.state.x)
    np.testing.assert_array_equal(a.pair_history.q, b.pair_history.q)


def test_binder_engine_rejects_inconsistent_particles():
    st = ParticleState(np.zeros((1, 3)), np.array([4e-3]))          # no film around the stone
    with pytest.raises(ValueError, match="from_stones"):
        Simulation(st, LAW, dt=1e-6)
