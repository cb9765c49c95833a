"""The engine with the Hertz-Mindlin law against analytic references (§11.1) and hard cases."""

import math

import numpy as np
import pytest

from dem_asphalt._core import openmp_enabled
from dem_asphalt.contacts.hertz_mindlin import HertzMindlin
from dem_asphalt.engine import (
    CylinderWall,
    InstabilityError,
    ParticleState,
    PlaneWall,
    Simulation,
    SlowThreadsWarning,
    brute_force_pairs,
    open_box,
    verlet_pairs,
)

R = 2e-3


def two_spheres(v0, law, dt, gap=1e-5):
    st = ParticleState(np.array([[0, 0, 0], [2 * R + gap, 0, 0.0]]), np.array([R, R]), density=2700,
                       v=np.array([[v0 / 2, 0, 0], [-v0 / 2, 0, 0]]))
    return Simulation(st, law, dt=dt, gravity=(0, 0, 0), skin=1e-4)


def test_cell_list_equals_brute_force(rng):
    # size ratio 10 (1 mm and 10 mm) in a loose random cloud
    n = 600
    r = np.where(rng.random(n) < 0.9, 1e-3, 10e-3)
    x = rng.uniform(0, 0.15, size=(n, 3))
    for skin in (0.0, 2e-4, 3e-3):
        np.testing.assert_array_equal(verlet_pairs(x, r, skin), brute_force_pairs(x, r, skin))


def test_hertz_impact_duration_and_restitution():
    v0, dt = 0.5, 1e-7
    elastic = HertzMindlin(restitution=1.0, friction=0.0)
    sim = two_spheres(v0, elastic, dt)
    m_eff = sim.state.mass[0] / 2
    y_star = 1e8 / (2 * (1 - 0.3**2))                        # Y* of two equal bodies
    tc = 2.87 * (m_eff**2 / (R / 2 * y_star**2 * v0)) ** 0.2  # §11.1
    rec = sim.run(steps=int(2 * tc / dt), record_every=1, progress=False,
                  recorders={"d": lambda s: 2 * R - np.linalg.norm(s.state.x[0] - s.state.x[1])})
    touching = np.flatnonzero(rec["d"] > 0)
    duration = (touching[-1] - touching[0] + 1) * dt
    assert duration == pytest.approx(tc, rel=0.01)          # 2.87 (m*^2/(R* Y*^2 v))^{1/5}, 1 %
    for e in (0.3, 0.5, 0.9):
        sim = two_spheres(v0, HertzMindlin(restitution=e, friction=0.0), dt)
        sim.run(steps=int(3 * tc / dt), record_every=10_000, progress=False)
        v_out = sim.state.v[1, 0] - sim.state.v[0, 0]
        assert v_out / v0 == pytest.approx(e, rel=0.01)      # the damping law's restitution


def test_elastic_frictionless_energy_drift_over_1e5_steps():
    # one sphere bouncing between two walls, no gravity, no damping, no friction
    law = HertzMindlin(restitution=1.0, friction=0.0)
    st = ParticleState(np.array([[0.01, 0, 0.0]]), np.array([R]), density=2700, v=np.array([[1.0, 0, 0]]))
    walls = [PlaneWall((0, 0, 0), (1, 0, 0)), PlaneWall((0.02, 0, 0), (-1, 0, 0))]
    sim = Simulation(st, law, dt=1e-7, walls=walls, gravity=(0, 0, 0))
    e0 = sim.energy()["total"]
    rec = sim.run(steps=100_000, record_every=50, progress=False,
                  recorders={"E": lambda s: s.energy()["total"]})
    assert np.abs(rec["E"] - e0).max() / e0 <= 1e-6
    # it did bounce: in 10 ms at 1 m/s it reaches the right wall (8 mm away) and turns back
    assert sim.state.v[0, 0] < 0


def test_trajectory_converges_at_second_order():
    # elastic: velocity Verlet is second order. (With damping the dashpot sees the half-step
    # velocity, as in LIGGGHTS, which is first order in dt.)
    law = HertzMindlin(restitution=1.0, friction=0.0)
    t_end = 2.5e-4
    ends = []
    for dt in (4e-7, 2e-7, 1e-7, 5e-8):
        sim = two_spheres(0.5, law, dt)
        sim.advance(int(round(t_end / dt)))
        ends.append(sim.state.x[0, 0])
    ends = np.array(ends)
    diffs = np.abs(np.diff(ends))               # successive differences: Richardson estimate
    orders = np.log2(diffs[:-1] / diffs[1:])
    assert np.all((orders > 1.8) & (orders < 2.3)), orders


@pytest.mark.parametrize("angle_deg, mu, slides", [(20.0, 0.5, False), (35.0, 0.5, True)])
def test_block_on_incline_sticks_or_slides(angle_deg, mu, slides):
    # a sphere resting on an inclined plane with its spin locked by heavy rotational inertia is a
    # sliding block: it sticks below atan(mu) = 26.6 deg and slides above
    th = math.radians(angle_deg)
    g = 9.81 * np.array([math.sin(th), 0.0, -math.cos(th)])
    law = HertzMindlin(restitution=0.5, friction=mu)
    st = ParticleState(np.array([[0, 0, R - 1e-6]]), np.array([R]), density=2700)
    st.inertia *= 1e8                        # no rolling: the contact must stick or slip
    sim = Simulation(st, law, dt=1e-6, walls=[PlaneWall((0, 0, 0), (0, 0, 1))], gravity=g)
    sim.advance(50_000)                      # 50 ms
    vx = sim.state.v[0, 0]
    if slides:
        # a = g (sin - mu cos) once sliding (after the short settling transient)
        assert vx == pytest.approx(9.81 * (math.sin(th) - mu * math.cos(th)) * 0.05, rel=0.05)
    else:
        assert abs(vx) < 1e-4


def test_rolling_without_slip_accelerates_at_five_sevenths_g_sin():
    th = math.radians(10.0)
    g = 9.81 * np.array([math.sin(th), 0.0, -math.cos(th)])
    law = HertzMindlin(restitution=0.5, friction=0.9)
    st = ParticleState(np.array([[0, 0, R - 1e-6]]), np.array([R]), density=2700)
    sim = Simulation(st, law, dt=1e-6, walls=[PlaneWall((0, 0, 0), (0, 0, 1))], gravity=g)
    sim.advance(20_000)
    v1 = sim.state.v[0, 0]
    sim.advance(40_000)
    a = (sim.state.v[0, 0] - v1) / 0.04
    # a solid sphere rolling without slip: a = 5/7 g sin(theta); 1 % for the contact's elasticity
    assert a == pytest.approx(5 / 7 * 9.81 * math.sin(th), rel=0.01)
    # and it really rolls: v = omega r
    assert sim.state.omega[0, 1] * R == pytest.approx(sim.state.v[0, 0], rel=0.01)


def _pour(n=300, steps=3000, threads=1, seed=3):
    rng = np.random.default_rng(seed)
    side = int(math.ceil(n ** (1 / 3)))
    grid = np.stack(np.meshgrid(*[np.arange(side)] * 3, indexing="ij"), -1).reshape(-1, 3)[:n]
    x = (grid + 0.5) * 8.4e-3 + rng.uniform(-2e-4, 2e-4, (n, 3))
    r = rng.uniform(2e-3, 4e-3, n)
    w = side * 8.4e-3
    walls = open_box(w)
    st = ParticleState(x, r, density=2700)
    sim = Simulation(st, HertzMindlin(), dt=1e-5, walls=walls, skin=8e-4, num_threads=threads)
    sim.advance(steps)
    return sim, w


@pytest.mark.skipif(not openmp_enabled(), reason="built without OpenMP")
def test_one_and_two_threads_are_bitwise_identical():
    a, _ = _pour(threads=1)
    b, _ = _pour(threads=2)
    assert a.rebuilds > 1
    np.testing.assert_array_equal(a.state.x, b.state.x)
    np.testing.assert_array_equal(a.state.omega, b.state.omega)
    np.testing.assert_array_equal(a.contacts["xi"], b.contacts["xi"])


def test_no_particle_escapes_the_box():
    sim, w = _pour(n=300, steps=6000)
    x, r = sim.state.x, sim.state.radius
    assert np.all(x[:, 2] > 0) and np.all((x[:, 0] > 0) & (x[:, 0] < w) & (x[:, 1] > 0) & (x[:, 1] < w))
    assert np.all(x[:, 2] - r > -0.2 * r)          # wall overlaps stay small


def test_history_survives_rebuilds():
    law = HertzMindlin(restitution=0.5, friction=0.5)
    def shear(force_rebuilds):
        st = ParticleState(np.array([[0, 0, 0], [2 * R - 2e-5, 0, 0.0]]), np.array([R, R]), density=2700,
                           v=np.array([[0, 0.01, 0], [0, -0.01, 0]]))
        sim = Simulation(st, law, dt=1e-7, gravity=(0, 0, 0), skin=1e-3)
        for _ in range(20):
            sim.advance(50)
            if force_rebuilds:
                sim._rebuild()
        return sim
    a, b = shear(False), shear(True)
    assert np.any(a.contacts["xi"] != 0)
    np.testing.assert_array_equal(a.state.x, b.state.x)
    np.testing.assert_array_equal(a.contacts["xi"], b.contacts["xi"])


def test_checkpoint_resume_is_bitwise(tmp_path):
    sim, _ = _pour(n=200, steps=1000)
    ref, _ = _pour(n=200, steps=2000)
    sim.save_checkpoint(tmp_path / "cp.npz")
    resumed = Simulation.load_checkpoint(tmp_path / "cp.npz", sim.law, sim.walls)
    resumed.advance(1000)
    np.testing.assert_array_equal(resumed.state.x, ref.state.x)
    np.testing.assert_array_equal(resumed.state.v, ref.state.v)
    # the wall rows and their flags (saved with the walls) agree too
    assert np.count_nonzero(ref.walls.touch) > 0
    np.testing.assert_array_equal(resumed.wall_rows["xi"], ref.wall_rows["xi"])
    np.testing.assert_array_equal(resumed.walls.touch, ref.walls.touch)


def test_particle_in_a_corner_of_three_walls():
    walls = [PlaneWall((0, 0, 0), n) for n in ((1, 0, 0), (0, 1, 0), (0, 0, 1))]
    st = ParticleState(np.array([[R, R, R]]) * 1.001, np.array([R]), density=2700)
    sim = Simulation(st, HertzMindlin(), dt=1e-6, walls=walls, gravity=(-5.0, -5.0, -9.81))
    sim.advance(100_000)
    assert np.all(sim.state.x[0] > 0.99 * R)      # held by all three walls
    assert np.abs(sim.state.v).max() < 1e-3


def test_a_step_twice_the_critical_is_refused_or_stopped_with_a_diagnostic():
    law = HertzMindlin(restitution=0.5, friction=0.5)
    # two spheres stacked on the floor, at rest under gravity
    st = ParticleState(np.array([[0, 0, R], [0, 0, 3 * R]]) * 0.9999, np.array([R, R]), density=2700)
    sim = Simulation(st, law, dt=1e-6, walls=[PlaneWall()], skin=1e-4)
    sim.advance(50_000)
    d = 2 * R - np.linalg.norm(sim.state.x[0] - sim.state.x[1])
    k = 2 * law.y_star * math.sqrt(R / 2 * d)
    crit = 2 * math.sqrt(sim.state.mass[0] / 2 / k)
    # refused up front when it exceeds the estimate for the stiffest expected contact
    with pytest.raises(ValueError, match="dt = .* critical time step"):
        Simulation(ParticleState(st.x.copy(), st.radius, density=2700), law, dt=1.0, walls=[PlaneWall()])
    # and stopped in the run, naming the contact, when the actual contact is stiffer than that
    sim.dt = 2.0 * crit
    with pytest.raises(InstabilityError, match=r"particles 0 and 1.*dt = .* critical"):
        sim.advance(10)
    assert np.all(np.isfinite(sim.state.x))


def test_stiffness_ratio_is_the_stiffest_contact_of_the_last_step():
    # two spheres stacked on the floor at rest: the pair (R* = R/2, m* = m/2) and the floor
    # contact of the lower one (R* = R, m* = m; a wall is a body of the same material) at the
    # overlaps the positions give, ratio = dt^2 2 Y* sqrt(R* d) / m* (Hertz's dF/dd); rel 1e-9:
    # the kernel's and this arithmetic differ in rounding only
    law = HertzMindlin(restitution=0.5, friction=0.5)
    st = ParticleState(np.array([[0, 0, R], [0, 0, 3 * R]]) * 0.9999, np.array([R, R]), density=2700)
    sim = Simulation(st, law, dt=1e-6, walls=[PlaneWall()], skin=1e-4)
    sim.advance(50_000)
    m = sim.state.mass[0]
    d = 2 * R - np.linalg.norm(sim.state.x[0] - sim.state.x[1])
    d_w = R - sim.state.x[0, 2]
    pair = sim.dt**2 * 2 * law.y_star * math.sqrt(R / 2 * d) / (m / 2)
    wall = sim.dt**2 * 2 * law.y_star * math.sqrt(R * d_w) / m
    assert d > 0 and d_w > 0
    assert sim.stiffness_ratio() == pytest.approx(max(pair, wall), rel=1e-9)
    far = Simulation(ParticleState(np.array([[0, 0, 0.1]]), np.array([R]), density=2700), law, dt=1e-6,
                     gravity=(0, 0, 0))
    assert far.stiffness_ratio() == 0.0          # no contact


def test_a_contact_that_starts_in_the_step_of_a_rebuild_gets_its_force():
    # Two spheres approach at 0.4 skin per step each, starting just outside the list's reach
    # (gap 1.05 skin). Step 1: gap 0.25 skin, nobody beyond half the skin. Step 2: each has
    # moved 0.8 skin (> skin/2) and the spheres overlap by 0.55 skin. The list is rebuilt after
    # the drift and before the forces, so step 2 already has the Hertz force of that overlap
    # (a list rebuilt after the forces would give zero there).
    skin, dt = 1e-4, 1e-7
    speed = 0.4 * skin / dt
    gap = 1.05 * skin
    st = ParticleState(np.array([[0, 0, 0], [2 * R + gap, 0, 0.0]]), np.array([R, R]), density=2700,
                       v=np.array([[speed, 0, 0], [-speed, 0, 0]]))
    sim = Simulation(st, HertzMindlin(restitution=1.0, friction=0.0), dt=dt, gravity=(0, 0, 0),
                     skin=skin)
    sim.advance(1)
    assert sim.force[0, 0] == 0.0 and sim.rebuilds == 1            # the build at the start only
    sim.advance(1)
    delta = 2 * R - (sim.state.x[1, 0] - sim.state.x[0, 0])
    assert delta == pytest.approx(0.55 * skin, rel=1e-6)
    y_star = 1e8 / (2 * (1 - 0.3**2))
    hertz = 4.0 / 3.0 * y_star * math.sqrt(R / 2 * delta) * delta    # no damping at e = 1
    assert sim.rebuilds == 2
    assert -sim.force[0, 0] == pytest.approx(hertz, rel=1e-12)       # the same formula, rounding


def test_a_particle_that_drifts_more_than_half_the_skin_in_one_step_stops_the_run():
    def shot(speed):
        st = ParticleState(np.array([[0, 0, 0.0], [0.05, 0, 0]]), np.array([R, R]), density=2700,
                           v=np.array([[speed, 0, 0], [0, 0, 0]]))
        return Simulation(st, HertzMindlin(), dt=1e-5, gravity=(0, 0, 0), skin=1e-3)

    sim = shot(60.0)                                          # 0.6 mm a step > 0.5 mm
    with pytest.raises(InstabilityError,
                       match=r"particle 0 drifted 0.6 mm in one step.*half the skin") as err:
        sim.advance(10)
    # no spin, nothing touched: the diagnostic says so and does not point to the tangential forces
    assert "touches 0 other particle(s) and no wall" in str(err.value)
    assert "tangential forces" not in str(err.value)
    sim = shot(40.0)                                          # 0.4 mm a step: runs
    sim.advance(10)
    assert sim.state.x[0, 0] == pytest.approx(4e-3, rel=1e-12)
    assert sim.rebuilds == 6                                  # the start, then every other step


def test_the_drift_diagnostic_names_the_spin_and_what_the_particle_touches():
    # one particle pressed 0.1 mm into a plane, shot along it at 60 m/s (0.6 mm a step, over half
    # the 1 mm skin) and spinning at 1e5 rad/s (its surface at 1e5 R = 200 m/s)
    st = ParticleState(np.array([[0, 0, R - 1e-4]]), np.array([R]), density=2700,
                       v=np.array([[60.0, 0, 0]]), omega=np.array([[0, 1e5, 0]]))
    sim = Simulation(st, HertzMindlin(), dt=1e-5, walls=[PlaneWall()], gravity=(0, 0, 0), skin=1e-3)
    with pytest.raises(InstabilityError, match=r"particle 0 drifted.*spins at 1e\+05 rad/s \(its surface at "
                                               r"200 m/s\) and touches 0 other particle\(s\) and wall\(s\) 0;"
                                               r".*tangential forces.*twist=\"pairs\""):
        sim.advance(10)


def test_a_particle_far_from_a_wall_meets_it_after_many_rebuilds():
    # Walls are checked only by particles that were within the skin at the last build; a
    # sphere launched at a floor from 20 skins away must still bounce off it (elastic,
    # frictionless: it comes back at the speed it arrived with, to 1e-3: the e = 1 law on a
    # rigid plane conserves energy up to the integrator's O(dt^2) error over one contact).
    skin, dt, v0 = 1e-4, 1e-7, 1.0
    st = ParticleState(np.array([[0, 0, R + 20 * skin]]), np.array([R]), density=2700,
                       v=np.array([[0, 0, -v0]]))
    sim = Simulation(st, HertzMindlin(restitution=1.0, friction=0.0), dt=dt, walls=[PlaneWall()],
                     gravity=(0, 0, 0), skin=skin)
    sim.advance(40_000)                                   # 2 ms: 2 mm down, contact, 2 mm up
    assert sim.rebuilds > 30
    assert sim.state.v[0, 2] == pytest.approx(v0, rel=1e-3)
    assert sim.state.x[0, 2] > R


def _bed27():
    """27 spheres on a 3 x 3 x 3 lattice in a box of width w (no overlaps): (state, w)."""
    grid = np.stack(np.meshgrid(*[np.arange(3)] * 3, indexing="ij"), -1).reshape(-1, 3)
    return ParticleState((grid + 0.5) * 4.2e-3, np.full(27, R), density=2700), 3 * 4.2e-3


def test_walls_moving_fast_do_not_lose_particles():
    # a lid moving down at 0.1 m/s (400x the CFT strip's 15 mm/min) onto a bed of 27
    st, w = _bed27()
    walls = open_box(w) + [PlaneWall((0, 0, w + 2e-3), (0, 0, -1), velocity=(0, 0, -0.1))]
    sim = Simulation(st, HertzMindlin(youngs_modulus=1e9), dt=2e-7, walls=walls)
    sim.advance(5_000)                                   # the lid travels 0.1 mm
    assert np.all(sim.state.x[:, 2] < w + 2e-3 - 0.1e-3)


@pytest.mark.parametrize("kwargs, name", [
    (dict(x=np.zeros((2, 3)), radius=np.array([1e-3, -1e-3])), r"radius\[1\]"),
    (dict(x=np.zeros((2, 3)), radius=np.array([1e-3, 1e-3]), density=-1.0), "density"),
    (dict(x=np.zeros((2, 3)), radius=np.array([1e-3, 1e-3]), mass_scaling=0.0), "mass_scaling"),
    (dict(x=np.full((2, 3), np.nan), radius=np.array([1e-3, 1e-3])), "x"),
])
def test_bad_particles(kwargs, name):
    with pytest.raises(ValueError, match=name):
        ParticleState(**kwargs)


def test_bad_simulation_input():
    st = ParticleState(np.zeros((1, 3)), np.array([R]))
    with pytest.raises(ValueError, match="dt"):
        Simulation(st, HertzMindlin(), dt=0.0)
    with pytest.raises(ValueError, match="normal"):
        PlaneWall((0, 0, 0), (0, 0, 0))
    with pytest.raises(ValueError, match="restitution"):
        HertzMindlin(restitution=0.0)


def test_cylinder_wall_holds_a_particle_at_the_hertz_overlap():
    # sideways gravity presses one sphere against the inside of a vertical cylinder (no floor)
    law = HertzMindlin(restitution=0.3, friction=0.0)
    rc = 0.05
    st = ParticleState(np.array([[rc - R - 1e-5, 0.0, 0.0]]), np.array([R]), density=2700)
    sim = Simulation(st, law, dt=1e-6, walls=[CylinderWall((0, 0, 0), (0, 0, 1), rc)], gravity=(9.81, 0, 0))
    sim.advance(100_000)
    # (4/3) Y* sqrt(R) delta^{3/2} = m g with the flat-wall law (curvature neglected)
    delta = (3 * st.mass[0] * 9.81 / (4 * law.y_star * math.sqrt(R))) ** (2 / 3)
    rho = np.linalg.norm(sim.state.x[0, :2])
    assert rho - (rc - R) == pytest.approx(delta, rel=1e-3)


def test_nothing_leaves_a_cylindrical_mould():
    rng = np.random.default_rng(2)
    rc, layers = 0.025, 25
    ring = [(0.0, 0.0)] + [(0.012 * np.cos(a), 0.012 * np.sin(a)) for a in np.arange(5) * 2 * np.pi / 5]
    x = np.array([[px, py, 4e-3 + 7e-3 * k] for k in range(layers) for px, py in ring])
    x[:, :2] += rng.uniform(-1e-3, 1e-3, (x.shape[0], 2))       # no two spheres overlap at start
    n = x.shape[0]
    r = rng.uniform(2e-3, 3e-3, n)
    top = x[:, 2].max()
    st = ParticleState(x, r, density=2700)
    walls = [PlaneWall((0, 0, 0), (0, 0, 1)), CylinderWall((0, 0, 0), (0, 0, 1), rc)]
    sim = Simulation(st, HertzMindlin(youngs_modulus=1e8), dt=1e-5, walls=walls, skin=5e-4)
    sim.advance(40_000)
    rho = np.linalg.norm(sim.state.x[:, :2], axis=1)
    assert np.all(rho + r < rc + 0.2 * r) and np.all(sim.state.x[:, 2] > 0)
    assert sim.state.x[:, 2].max() < 0.5 * top                        # it fell and packed


def test_cylinder_rejects_bad_input():
    with pytest.raises(ValueError, match="axis"):
        CylinderWall((0, 0, 0), (0, 0, 0), 0.05)
    with pytest.raises(ValueError, match="radius"):
        CylinderWall((0, 0, 0), (0, 0, 1), -0.05)


def test_force_controlled_plate_reaches_the_applied_load_at_rest():
    # a bed of 27 spheres in a box under a lid of mass 10 g pressed with 2 N: at rest the bed
    # carries exactly the applied force (+ the lid's zero weight: no gravity on walls)
    st, w = _bed27()
    applied = 2.0
    lid = PlaneWall((0, 0, w + 0.5e-3), (0, 0, -1), mass=0.01, force=(0, 0, -applied))
    sim = Simulation(st, HertzMindlin(restitution=0.3, friction=0.3), dt=1e-6,
                     walls=open_box(w) + [lid], gravity=(0, 0, -9.81))
    sim.damping = 0.3
    sim.advance(150_000)
    sim.damping = 0.0
    sim.advance(20_000)
    on_lid = sim.wall_force(5)[2]
    assert on_lid == pytest.approx(applied, rel=0.02)             # the plate holds the load
    assert abs(sim.wall_velocity(5)[2]) < 1e-3
    # the floor carries the load plus the weight of the bed
    assert sim.wall_force(0)[2] == pytest.approx(-(applied + st.mass.sum() * 9.81), rel=0.02)


def test_wall_rejects_bad_mass():
    with pytest.raises(ValueError, match="mass"):
        PlaneWall((0, 0, 0), (0, 0, 1), mass=-1.0)


def test_prescribed_gyration_gives_the_commanded_tilt_at_every_step():
    tilt, omega = math.radians(1.0), math.pi          # 1 degree at 0.5 rev/s (§9.3)
    st, w = _bed27()
    plate = PlaneWall((0, 0, w + 1e-3), (0, 0, -1), gyration=(tilt, omega, 0.0))
    sim = Simulation(st, HertzMindlin(), dt=1e-5, walls=open_box(w) + [plate])
    rec = sim.run(steps=2000, record_every=1, progress=False, recorders={"n": lambda s: s.wall_normal(5)})
    t = rec["time"]
    expected = -np.stack([math.sin(tilt) * np.cos(omega * t), math.sin(tilt) * np.sin(omega * t),
                          np.full_like(t, math.cos(tilt))], axis=1)
    np.testing.assert_allclose(rec["n"], expected, atol=1e-15)
    angle = np.degrees(np.arccos(-rec["n"][:, 2]))
    np.testing.assert_allclose(angle, 1.0, atol=1e-9)


def test_kernel_matches_a_python_verlet_with_the_reference_pair_force():
    # an oblique, spinning, frictional, damped impact: the compiled kernel against a plain Python
    # velocity-Verlet loop that calls HertzMindlin.pair_force (the readable reference) every step
    law = HertzMindlin(restitution=0.5, friction=0.3)
    dt, steps = 1e-7, 3000
    x = np.array([[0.0, 0, 0], [2 * R + 1e-6, 1.2e-3, 0]])
    v = np.array([[0.3, 0.1, 0], [-0.3, -0.1, 0.05]])
    w = np.array([[0, 0, 50.0], [10.0, 0, 0]])
    st = ParticleState(x.copy(), np.array([R, R]), density=2700, v=v.copy(), omega=w.copy())
    sim = Simulation(st, law, dt=dt, gravity=(0, 0, 0), skin=1e-3)
    sim.advance(steps)

    m, inertia = st.mass, st.inertia
    f, t = np.zeros((2, 3)), np.zeros((2, 3))
    xi = np.zeros(3)

    def forces(x, v, w, xi):
        d = x[0] - x[1]
        dist = np.linalg.norm(d)
        n = d / dist
        vr = v[0] - v[1] - np.cross(R * w[0] + R * w[1], n)
        fc, xi = law.pair_force(2 * R - dist, R / 2, m[0] / 2, n, vr, xi, dt)
        ft = fc - (fc @ n) * n
        tq = -R * np.cross(n, ft)
        return np.array([fc, -fc]), np.array([tq, tq]), xi

    for _ in range(steps):
        v = v + 0.5 * dt * f / m[:, None]
        w = w + 0.5 * dt * t / inertia[:, None]
        x = x + dt * v
        f, t, xi = forces(x, v, w, xi)
        v = v + 0.5 * dt * f / m[:, None]
        w = w + 0.5 * dt * t / inertia[:, None]
    # the impact happened and friction acted: velocities and spins changed
    assert np.abs(v[0] - [0.3, 0.1, 0]).max() > 0.01 and np.abs(w[0] - [0, 0, 50.0]).max() > 1.0
    # same operations in a different order: agreement to 1e-9
    np.testing.assert_allclose(sim.state.x, x, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(sim.state.v, v, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(sim.state.omega, w, rtol=1e-9, atol=1e-9)


def test_simulate_contact_drives_hertz_mindlin_with_the_hertz_force():
    from dem_asphalt.contacts import simulate_contact

    law = HertzMindlin(youngs_modulus=7e10, poisson_ratio=0.25, friction=0.0)
    t = np.linspace(0, 1e-3, 51)
    h = 1e-6 * t / 1e-3
    res = simulate_contact(law, t, h, stone_radii=(2e-3, 3e-3))
    y_star = 7e10 / (2 * (1 - 0.25**2))
    r_eff = 2e-3 * 3e-3 / 5e-3
    # Hertz: F = (4/3) Y* sqrt(R*) h^{3/2}, undamped without an effective mass
    np.testing.assert_allclose(res.normal_force, 4 / 3 * y_star * np.sqrt(r_eff) * h**1.5, rtol=1e-12)
    # the recoverable energy is the Hertz potential (8/15) Y* sqrt(R*) h^{5/2}
    assert res.recoverable_energy == pytest.approx(8 / 15 * y_star * math.sqrt(r_eff) * h[-1] ** 2.5,
                                                   rel=1e-12)


class _Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


@pytest.mark.parametrize("slow", [1, 2])
def test_thread_chooser_takes_the_faster_count_and_follows_a_change(slow):
    from dem_asphalt.engine.threads import ThreadChooser

    clock = _Clock()
    ch = ThreadChooser(2, fixed=False, probe_every=1.0, trial_seconds=0.01, clock=clock)
    cost = {1: 1e-3, 2: 1e-3}
    cost[slow] = 1e-2                        # the slow count takes ten times longer per step

    def run(total):
        while total > 0:
            k, n = ch.plan(min(total, 100))
            clock.t += n * cost[k]
            ch.record(k, n, n * cost[k])
            total -= n
    run(5000)
    assert ch.current == 3 - slow
    # the machine changes: now the other count is the slow one; a later trial notices
    cost[1], cost[2] = cost[2], cost[1]
    run(5000)
    assert ch.current == slow


def test_thread_chooser_is_not_misled_by_short_calls_that_paid_a_rebuild():
    # a paper-size gyration: two threads take 1.24 ms a step, one 2.0 ms (measured); a call ends
    # at every neighbour rebuild (here 1 to 79 steps apart, 4.7 ms on two threads) and at the
    # periodic fracture check, so some calls do one step and pay a whole rebuild. Judged call
    # by call, such a call looks five times slower than two threads are: the chooser ran 27 %
    # of a measured gyration's steps on one thread (24 % of this model's); by seconds over
    # steps the two counts' true costs decide, and one thread runs little more than its trials
    # (0.01 s every 1 s: about 1 % of the steps)
    from dem_asphalt.engine.threads import ThreadChooser

    clock = _Clock()
    ch = ThreadChooser(2, fixed=False, probe_every=1.0, trial_seconds=0.01, clock=clock)
    cost, rebuild = {1: 2.0e-3, 2: 1.24e-3}, {1: 6e-3, 2: 4.7e-3}
    done = {1: 0, 2: 0}
    gaps = iter(np.random.default_rng(3).integers(1, 80, size=100_000))   # steps between rebuilds
    step, next_rebuild = 0, next(gaps)
    while step < 200_000:
        k, n = ch.plan(50 - step % 50)          # calls end at the periodic fracture checks ...
        n = min(n, next_rebuild - step)         # ... and at the rebuilds
        step += n
        seconds = n * cost[k]
        if step == next_rebuild:
            seconds += rebuild[k]
            next_rebuild += next(gaps)
        clock.t += seconds
        ch.record(k, n, seconds)
        done[k] += n
    assert ch.current == 2
    assert done[1] / (done[1] + done[2]) < 0.02


def _explicit_two_threads(cost, first_call=0.0, total=40_000, warned=None):
    # an explicit two threads on the simulated clock: calls of up to 100 steps at cost[k] s a
    # step; the first call also pays first_call s (a run's start-up)
    from dem_asphalt.engine.threads import ThreadChooser

    clock = _Clock()
    ch = ThreadChooser(2, fixed=True, trial_seconds=0.02, watch_every=10.0, clock=clock)
    done = {1: 0, 2: 0}
    while total > 0:
        k, n = ch.plan(min(total, 100))
        seconds = n * cost[k] + (first_call if not any(done.values()) else 0.0)
        clock.t += seconds
        ch.record(k, n, seconds)
        done[k] += n
        total -= n
    return ch, done


def test_an_explicit_thread_count_is_kept_and_warns_once_when_it_runs_slower_than_one():
    # a core held busy: two threads take ten times one thread's 1 ms a step (the collapse that
    # benchmarks/threads_under_load.py measures). The explicit count keeps every call but the
    # one-thread checks (0.02 s every 10 s of the run: 20 steps in each 1000-odd) and warns once,
    # at the second check, with the ratio it measured (10, from the simulated costs)
    with pytest.warns(SlowThreadsWarning, match=r"num_threads = 2 runs 10\.0x slower") as rec:
        ch, done = _explicit_two_threads({1: 1e-3, 2: 1e-2})
    assert len(rec) == 1
    assert ch.current == 2 and ch.slow_ratio == pytest.approx(10.0)
    assert done[1] / (done[1] + done[2]) < 0.03


def test_an_explicit_thread_count_on_a_quiet_machine_does_not_warn():
    # quiet: two threads 0.69 of one thread's time (measured). The first call's start-up (here
    # 0.5 s, 5x the call) makes two threads look slower at the first check, not at the second
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", SlowThreadsWarning)
        ch, done = _explicit_two_threads({1: 1e-3, 2: 0.69e-3}, first_call=0.5)
    assert ch.slow_ratio is None and ch.slow_checks == 0
    assert done[1] > 0                     # the checks ran
    # and with no checks at all (watch_every=None) every call runs on the count
    from dem_asphalt.engine.threads import ThreadChooser

    ch = ThreadChooser(2, fixed=True, watch_every=None, clock=_Clock())
    ch.record(2, 100, 0.1)
    assert ch.plan(100) == (2, 100)


def test_adaptive_threads_give_the_same_bits_as_one_fixed_thread():
    a, _ = _pour(threads=1)
    b, _ = _pour(threads=None)
    assert set(b.threads._rate) == {1, b.num_threads}      # both counts ran, in calls of their own
    np.testing.assert_array_equal(a.state.x, b.state.x)
    np.testing.assert_array_equal(a.contacts["xi"], b.contacts["xi"])


def test_a_trial_of_a_collapsed_count_costs_its_trial_time_not_the_slowdown():
    # two processes side by side, each on the default: two threads ran 115x slower than one
    # (14 ms against 0.12 ms a step, measured), so a trial sized by one thread's speed (0.02 s
    # of it) took 2.3 s, every 2 s. Sized by the count's own speed it takes about 0.02 s: two
    # threads may hold at most about trial_seconds / probe_every = 1 % of the wall time (2 % here,
    # for the first trials and the rounding to whole steps)
    from dem_asphalt.engine.threads import ThreadChooser

    clock = _Clock()
    ch = ThreadChooser(2, fixed=False, probe_every=2.0, trial_seconds=0.02, clock=clock)
    cost = {1: 1.2e-4, 2: 1.4e-2}
    wall = {1: 0.0, 2: 0.0}
    while clock.t < 60.0:                    # calls of up to 500 steps (0.06 s on one thread)
        k, n = ch.plan(500)
        clock.t += n * cost[k]
        wall[k] += n * cost[k]
        ch.record(k, n, n * cost[k])
    assert ch.current == 1
    assert wall[2] / (wall[1] + wall[2]) < 0.02
