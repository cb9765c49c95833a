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
    # relaxed wall film: (16/3) sqrt(r + t) G_inf h^{3/2} = m g (§2.3)
    h_eq = (weight / (16 / 3 * math.sqrt(r + T) * BINDER.long_time_modulus)) ** (2 / 3)
    h = st.radius[0] - st.x[0, 2]
    assert h == pytest.approx(h_eq, rel=5e-3)               # residual oscillation after 1 s
    assert sim.wall_rows["forces"][0, 0] == pytest.approx(weight, rel=5e-3)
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
        "h": lambda s: s.pair_overlaps()[0] if s.pairs.shape[0] else -1.0,
        "f": lambda s: s.contacts["forces"][0, 0] if s.pairs.shape[0] else 0.0})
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
    assert a.rebuilds > 1 and np.count_nonzero(a.contacts["forces"][:, 0]) > 10
    np.testing.assert_array_equal(a.state.x, b.state.x)
    np.testing.assert_array_equal(a.contacts["q"], b.contacts["q"])


def test_binder_engine_rejects_inconsistent_particles():
    st = ParticleState(np.zeros((1, 3)), np.array([4e-3]))          # no film around the stone
    with pytest.raises(ValueError, match="from_stones"):
        Simulation(st, LAW, dt=1e-6)


def test_binder_checkpoint_with_fracture_and_a_loaded_lid_resumes_bitwise(tmp_path):
    from dem_asphalt.fracture import StoneFracture

    def build():
        rng = np.random.default_rng(6)
        n, side = 64, 4
        grid = np.stack(np.meshgrid(*[np.arange(side)] * 3, indexing="ij"), -1).reshape(-1, 3)
        x = (grid + 0.5) * 9.5e-3 + rng.uniform(-2e-4, 2e-4, (n, 3))
        r = rng.uniform(2.5e-3, 3.5e-3, n)
        st = ParticleState.from_stones(x, r, T, density=2650, mass_scaling=100)
        w = side * 9.5e-3
        lid = PlaneWall((0, 0, w), (0, 0, -1), mass=0.05, force=(0, 0, -20.0))
        # four weak stones (5 MPa) in the bottom layer fracture during the run
        strength = np.full(n, 1e12)
        strength[[0, 4, 8, 12]] = 5e6
        return Simulation(st, LAW, dt=4e-6, walls=open_box(w) + [lid], skin=1e-3,
                          fracture=StoneFracture(), strength=strength, fracture_every=20)

    ref = build()
    ref.advance(12_000)
    part = build()
    part.advance(6000)
    part.save_checkpoint(tmp_path / "cp.npz")
    resumed = Simulation.load_checkpoint(tmp_path / "cp.npz", LAW, part.walls, fracture=StoneFracture())
    resumed.advance(6000)
    assert len(ref.fracture_events) > 0 and ref.rebuilds > 1
    # a hard case: with the four weak stones split under the lid, a plane that closed at the
    # deep in-plane overlaps it had let in shot stones out at > 100 m/s; closing only within
    # the critical force (StoneFracture.may_close) keeps the bed at compaction speeds
    assert np.linalg.norm(ref.state.v, axis=1).max() < 2.0
    np.testing.assert_array_equal(resumed.state.x, ref.state.x)
    np.testing.assert_array_equal(resumed.contacts["q"], ref.contacts["q"])
    np.testing.assert_array_equal(resumed.wall_velocity(5), ref.wall_velocity(5))
    assert resumed.fracture_events == ref.fracture_events
    assert resumed.energy()["work_walls"] == ref.energy()["work_walls"]


def test_a_copy_runs_exactly_like_the_original_and_mass_scaling_can_change_mid_run():
    rng = np.random.default_rng(7)
    grid = np.stack(np.meshgrid(*[np.arange(3)] * 3, indexing="ij"), -1).reshape(-1, 3)
    x = (grid + 0.5) * 9.5e-3 + rng.uniform(-2e-4, 2e-4, (27, 3))
    st = ParticleState.from_stones(x, rng.uniform(2.5e-3, 3.5e-3, 27), T, density=2650,
                                   mass_scaling=100)
    sim = Simulation(st, LAW, dt=1e-5, walls=open_box(3 * 9.5e-3), skin=1e-3)
    sim.advance(2000)
    twin = sim.copy()
    sim.advance(1000)
    twin.advance(1000)
    np.testing.assert_array_equal(twin.state.x, sim.state.x)
    # S x 4 -> dt x 2 (the stable step grows as sqrt(S)); the time runs on continuously
    t = twin.time
    twin.set_mass_scaling(400)
    assert twin.dt == pytest.approx(2e-5, rel=1e-12)
    np.testing.assert_allclose(twin.state.inertial_mass, 400 * twin.state.mass, rtol=1e-15)
    twin.advance(10)
    assert twin.time == pytest.approx(t + 10 * 2e-5, rel=1e-12)
    # a refused change names the S asked for (not the one kept) and leaves the state as it was
    with pytest.raises(ValueError, match=r"dt = 1 s .* for mass_scaling = 1600 \(uniform\)"):
        twin.set_mass_scaling(1600, dt=1.0)
    assert twin.state.mass_scaling == 400 and twin.dt == pytest.approx(2e-5, rel=1e-12)


@pytest.mark.parametrize("v0", [0.05, 0.5])
def test_an_oblique_film_contact_converges_at_second_order_in_dt(v0):
    # two stones in their films meet obliquely (a tangential speed, the contact normal turning):
    # positions after a fixed time at dt = 4, 2, 1 us against dt = 0.125 us. Velocity Verlet is
    # second order, and so must the contact be: the tangential stiffnesses are taken at the
    # step's mid-point overlap and the shear increment in the mid-step plane (taken at the end
    # of the step, both gave first order: observed orders 1.05-1.2). Observed orders within 0.15
    # of 2
    r = 4e-3
    law = BinderFilmContact(Stone(), Binder.at_temperature(150).scaled(0.43), T)

    def end(dt):
        x = np.array([[0, 0, 0], [2 * (r + T) - 1e-6, 0, 0.0]])
        st = ParticleState.from_stones(x, np.array([r, r]), T, density=2650, mass_scaling=300,
                                       v=np.array([[v0 / 2, 0, 0], [-v0 / 2, 0.01, 0]]))
        sim = Simulation(st, law, dt=dt, gravity=(0, 0, 0), skin=1e-3)
        sim.advance(int(round(2e-3 / dt)))
        assert np.any(sim.contacts["tangential_force"] != 0) and np.any(sim.contacts["forces"][:, 0] != 0)
        return sim.state.x.copy()

    ref = end(1.25e-7)
    errs = np.array([np.abs(end(dt) - ref).max() for dt in (4e-6, 2e-6, 1e-6)])
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all(np.abs(orders - 2.0) < 0.15), (errs, orders)


@pytest.mark.parametrize("spin, twist", [(3.0, True), (-40.0, True), (3.0, "pairs")])
def test_stored_shear_turns_with_a_pair_that_spins_about_its_normal(spin, twist):
    # D18: two particles in binder contact (h < 2t) spin together about their common normal n
    # at the same rate: their contact points do not move relative to each other (ds = 0), so
    # the stored tangential force must turn with the pair about n, by spin x time, its magnitude
    # kept (the equilibrium branch T_inf does not relax). Inertia x 1e12: the forces do not
    # change the motion. Reference: Rodrigues' rotation of the first vector about n.
    # D6 alone (shear_in_series=False): in series with the stones' spring (D17) the relaxing
    # Maxwell branches would feed the equilibrium branch a little (5e-4 of their relaxation),
    # which is not what this test isolates. twist="pairs" keeps D18 at pairs: the same turn
    import dataclasses

    law = dataclasses.replace(LAW, shear_in_series=False, twist=twist)
    r = 4e-3
    x = np.array([[0.0, 0, 0], [2 * (r + T) - 2e-4, 0, 0]])
    st = ParticleState.from_stones(x, np.array([r, r]), T, density=2650, mass_scaling=1e12,
                                   v=np.array([[0.0, 2e-3, 0], [0, 0, 0]]))
    sim = Simulation(st, law, dt=1e-5, gravity=(0, 0, 0), skin=1e-3)
    sim.advance(100)                                  # shear the film along y by 2 um
    sim.state.v[:] = 0.0
    d = sim.state.x[0] - sim.state.x[1]
    n = d / np.linalg.norm(d)                         # the contact normal, from 1 to 0
    sim.state.omega[:] = spin * n
    t0 = sim.contacts["t_inf"][0].copy()
    assert np.linalg.norm(t0) > 0 and abs(t0 @ n) < 1e-9 * np.linalg.norm(t0)
    steps = 2000
    sim.advance(steps)
    a = spin * steps * 1e-5                           # the pair's turn about n
    expect = t0 * np.cos(a) + np.cross(n, t0) * np.sin(a) + n * (n @ t0) * (1 - np.cos(a))
    # tolerance 1e-7 |T|: the per-step rotation is exact to theta^5/120 < 1e-18, the rest is the
    # slow drift of the (heavy) particles over 2000 steps (measured: 5e-9 |T|); without the twist
    # the error is the whole turn, 6 % of |T| and more
    np.testing.assert_allclose(sim.contacts["t_inf"][0], expect, rtol=0, atol=1e-7 * np.linalg.norm(t0))
    assert abs(a) > 0.05                              # it did turn


def _wall_shear_then_spin(twist, spin, steps):
    # one stone in binder contact with a plane wall (h = 1e-4 m < the wall gap t), sheared along
    # y by 2 um, then held still and spun about the wall normal z: its contact point does not
    # move (w x (-R n) = 0, ds = 0). Inertia x 1e12: the forces do not change the motion. D6
    # alone (as the pair test above). Returns the wall contact's T_inf before and after the spin
    import dataclasses

    law = dataclasses.replace(LAW, shear_in_series=False, twist=twist)
    r = 4e-3
    st = ParticleState.from_stones(np.array([[0.0, 0.0, r + T - 1e-4]]), np.array([r]), T,
                                   density=2650, mass_scaling=1e12, v=np.array([[0.0, 2e-3, 0.0]]))
    sim = Simulation(st, law, dt=1e-5, walls=[PlaneWall()], gravity=(0, 0, 0), skin=1e-3)
    sim.advance(100)
    sim.state.v[:] = 0.0
    sim.state.omega[:] = (0.0, 0.0, spin)
    t0 = sim.wall_rows["t_inf"][0].copy()
    assert np.linalg.norm(t0) > 0 and abs(t0[2]) < 1e-9 * np.linalg.norm(t0)
    sim.advance(steps)
    return t0, sim.wall_rows["t_inf"][0].copy()


@pytest.mark.parametrize("spin", [3.0, -40.0])
def test_at_a_wall_d18_turns_the_stored_shear_with_half_the_spin(spin):
    # D18 at a wall contact (twist=True, the specification's): the mean of the stone's spin and
    # the wall's (zero) about n = z, so the stored shear turns by spin t / 2. Reference: the
    # rotation of t0 about z by that angle; tolerance 1e-7 |T| as in the pair test (the turn is
    # 0.03-0.4 rad, so a whole or no turn misses by 3 % of |T| and more)
    steps = 2000
    t0, t1 = _wall_shear_then_spin(True, spin, steps)
    a = 0.5 * spin * steps * 1e-5
    expect = np.array([t0[0] * np.cos(a) - t0[1] * np.sin(a), t0[0] * np.sin(a) + t0[1] * np.cos(a), t0[2]])
    np.testing.assert_allclose(t1, expect, rtol=0, atol=1e-7 * np.linalg.norm(t0))


def test_with_twist_at_pairs_only_a_wall_contact_keeps_the_wall_s_frame():
    # twist="pairs": a wall contact's stored shear does not turn with the stone's spin (the
    # spin does not strain it: ds = 0), while at pairs D18 holds (the parametrised pair test)
    t0, t1 = _wall_shear_then_spin("pairs", 3.0, 2000)
    np.testing.assert_allclose(t1, t0, rtol=0, atol=1e-7 * np.linalg.norm(t0))


def test_without_the_twist_the_stored_shear_stays_put_while_the_pair_spins():
    # the option of D18 (model only what a scene needs): twist=False leaves out the turn about n
    import dataclasses

    law = dataclasses.replace(LAW, twist=False, shear_in_series=False)   # D6 alone: as above
    r = 4e-3
    x = np.array([[0.0, 0, 0], [2 * (r + T) - 2e-4, 0, 0]])
    st = ParticleState.from_stones(x, np.array([r, r]), T, density=2650, mass_scaling=1e12,
                                   v=np.array([[0.0, 2e-3, 0], [0, 0, 0]]))
    sim = Simulation(st, law, dt=1e-5, gravity=(0, 0, 0), skin=1e-3)
    sim.advance(100)
    sim.state.v[:] = 0.0
    d = sim.state.x[0] - sim.state.x[1]
    sim.state.omega[:] = 3.0 * d / np.linalg.norm(d)
    t0 = sim.contacts["t_inf"][0].copy()
    sim.advance(2000)
    np.testing.assert_allclose(sim.contacts["t_inf"][0], t0, rtol=0, atol=1e-7 * np.linalg.norm(t0))
