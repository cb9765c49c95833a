"""Finite rectangles (loading strips), force-controlled gyrating plates and stone fracture inside
the engine, each against a closed-form reference."""

import math

import numpy as np
import pytest

from dem_asphalt.contacts import BinderFilmContact
from dem_asphalt.contacts.hertz_mindlin import HertzMindlin
from dem_asphalt.engine import CylinderWall, ParticleState, PlaneWall, RectangleWall, Simulation
from dem_asphalt.fracture import FractureState, StoneFracture
from dem_asphalt.materials import Binder, Stone

R = 2e-3
LAW = HertzMindlin(restitution=0.3, friction=0.0)


def _hertz_overlap(force):
    # a sphere on a flat: F = (4/3) Y* sqrt(R) delta^{3/2}
    return (3 * force / (4 * LAW.y_star * math.sqrt(R))) ** (2 / 3)


def _rest_on(wall, x0):
    st = ParticleState(np.array([x0]), np.array([R]), density=2700)
    sim = Simulation(st, LAW, dt=1e-6, walls=[wall], gravity=(0, 0, -9.81))
    sim.damping = 0.3
    sim.advance(60_000)
    return sim


def test_a_sphere_rests_on_a_rectangle_face_as_on_a_plane():
    strip = RectangleWall((0, 0, 0), (0, 0, 1), (1, 0, 0), size=(0.02, 0.01))
    sim = _rest_on(strip, (0.003, -0.002, R + 1e-6))
    weight = sim.state.mass[0] * 9.81
    assert R - sim.state.x[0, 2] == pytest.approx(_hertz_overlap(weight), rel=1e-3)
    assert sim.wall_force(0)[2] == pytest.approx(-weight, rel=1e-6)


def test_a_sphere_on_the_edge_of_a_rectangle_is_pushed_along_the_edge_normal():
    # centre 0.5 R beyond the edge x = 0.01, one radius above: the contact is with the edge, so
    # the force points from the edge to the centre, at 60 degrees from the face normal; a
    # particle beyond the reach of the edge feels nothing
    strip = RectangleWall((0, 0, 0), (0, 0, 1), (1, 0, 0), size=(0.02, 0.01))
    delta = 1e-6
    c = np.array([0.01, 0.0, 0.0]) + (R - delta) * np.array([0.5, 0.0, math.sqrt(3) / 2])
    st = ParticleState(np.array([c, [0.01 + 1.2 * R, 0.004, 0.0]]), np.array([R, R]), density=2700)
    sim = Simulation(st, LAW, dt=1e-6, walls=[strip], gravity=(0, 0, 0))
    f = -sim.walls.pp.reshape(2, 1, 3)[:, 0]          # force of the particles on the wall
    assert np.all(f[1] == 0.0)
    direction = -f[0] / np.linalg.norm(f[0])
    np.testing.assert_allclose(direction, [0.5, 0.0, math.sqrt(3) / 2], atol=1e-9)
    assert np.linalg.norm(f[0]) == pytest.approx(4 / 3 * LAW.y_star * math.sqrt(R) * delta**1.5,
                                                 rel=1e-5)


def test_rectangle_rejects_bad_input():
    with pytest.raises(ValueError, match="size"):
        RectangleWall(size=(0.0, 0.1))
    with pytest.raises(ValueError, match="axis"):
        RectangleWall(normal=(0, 0, 1), axis=(0, 0, 2))
    with pytest.raises(ValueError, match="normal"):
        RectangleWall(normal=(0, 0, 0))


def test_a_gyrating_force_controlled_plate_moves_vertically_and_carries_its_load():
    # one sphere on the floor, held sideways by a cylinder that fits it, under a plate tilted
    # 1 degree that gyrates while pressing with 1 N: the plate's centre stays on the axis (it
    # moves along z only) and, once its oscillation has died out, carries the 1 N
    tilt = math.radians(1.0)
    st = ParticleState(np.array([[0.0, 0.0, R]]), np.array([R]), density=2700)
    plate = PlaneWall((0, 0, 2 * R + 1e-5), (0, 0, -1), mass=0.005, force=(0, 0, -1.0),
                      gyration=(tilt, math.pi, 0.0))
    sim = Simulation(st, HertzMindlin(restitution=0.3, friction=0.0), dt=1e-6,
                     walls=[PlaneWall(), plate, CylinderWall((0, 0, 0), (0, 0, 1), R)],
                     gravity=(0, 0, 0))
    sim.damping = 0.3
    sim.advance(200_000)
    p = sim.wall_position(1)
    assert p[0] == 0.0 and p[1] == 0.0
    np.testing.assert_allclose(sim.wall_velocity(1)[:2], 0.0, atol=0.0)
    # the plate pushes along its tilted normal: the vertical part of its force is 1 N
    assert sim.wall_force(1)[2] == pytest.approx(1.0, rel=1e-3)


# --- fracture inside the engine ----------------------------------------------------------------------
T = 0.5e-3
BLAW = BinderFilmContact(Stone(), Binder.at_temperature(150).scaled(0.43), T, surface_energy=20.0)


def _squeezed_stone(fracture, strength, speed=1e-2):
    # one 4 mm stone between two plates closing symmetrically at `speed` each: by symmetry the
    # stone stays at rest and is loaded quasi-statically through two equal wall contacts (R0s = r)
    r = 4e-3
    st = ParticleState.from_stones(np.zeros((1, 3)), np.array([r]), T, density=2650,
                                   mass_scaling=1e4)
    gap = r + T + 1e-5
    walls = [PlaneWall((0, 0, -gap), (0, 0, 1), velocity=(0, 0, speed)),
             PlaneWall((0, 0, gap), (0, 0, -1), velocity=(0, 0, -speed))]
    return Simulation(st, BLAW, dt=2e-5, walls=walls, gravity=(0, 0, 0),
                      fracture=fracture, strength=strength, fracture_every=1)


def test_a_stone_fractures_in_the_engine_at_eq_8_and_loses_its_stone_stiffness():
    sigma_f = 35e6                         # a weak stone: F_crit = sigma_F r^2 = 560 N (Eq 8)
    r = 4e-3
    sim = _squeezed_stone(StoneFracture(), np.array([sigma_f]))
    rec = sim.run(steps=4000, record_every=1, progress=False,
                  recorders={"fs": lambda s: s.wall_rows["forces"][1, 2]})
    assert len(sim.fracture_events) == 1
    step = sim.fracture_events[0][0]
    k = step                               # records start at step 0
    assert rec["fs"][k] > sigma_f * r**2 > rec["fs"][k - 1]        # the first step past F_crit
    # the plane's normal is perpendicular to the load (z): psi = cos^2(90 deg) -> psi_min at both
    # wall contacts, so the stone part of the force vanishes after the fracture
    nf = sim.fracture_state.normal[0]
    assert abs(nf[2]) < 1e-9
    assert rec["fs"][k + 2] < 1e-3 * rec["fs"][k]


def test_no_fracture_without_the_model_and_below_the_strength():
    sim = _squeezed_stone(StoneFracture(), np.array([1e12]))
    sim.advance(4000)
    assert sim.fracture_events == []
    assert sim.wall_rows["forces"][1, 2] > 1e3                   # loaded far beyond 560 N
    plain = _squeezed_stone(None, None)
    plain.advance(4000)
    np.testing.assert_array_equal(plain.state.x, sim.state.x)   # an unbroken stone: no effect


def test_fracture_input_is_checked():
    with pytest.raises(ValueError, match="strength"):
        _squeezed_stone(StoneFracture(), None)
    with pytest.raises(ValueError, match="strength"):
        _squeezed_stone(StoneFracture(), np.array([-1.0]))
    st = ParticleState(np.array([[0.0, 0, R]]), np.array([R]))
    with pytest.raises(ValueError, match="binder-film"):
        Simulation(st, LAW, dt=1e-6, fracture=StoneFracture(), strength=np.array([1e8]))
    with pytest.raises(ValueError, match=r"strength\[0\] = -1 Pa"):
        ParticleState(np.array([[0.0, 0, R]]), np.array([R]), strength=[-1.0])
    with pytest.raises(ValueError, match="fracture_state"):
        ParticleState(np.array([[0.0, 0, R]]), np.array([R]),
                      fracture_state=FractureState.intact(2))


def test_strengths_and_fracture_state_live_in_the_particle_state():
    # the strengths given to the state (not to the simulation) are the ones the checks use, and
    # the fracture recorded by the engine is the state's
    r = 4e-3
    st = ParticleState.from_stones(np.zeros((1, 3)), np.array([r]), T, density=2650,
                                   mass_scaling=1e4, strength=[35e6])
    gap = r + T + 1e-5
    walls = [PlaneWall((0, 0, -gap), (0, 0, 1), velocity=(0, 0, 1e-2)),
             PlaneWall((0, 0, gap), (0, 0, -1), velocity=(0, 0, -1e-2))]
    sim = Simulation(st, BLAW, dt=2e-5, walls=walls, gravity=(0, 0, 0), fracture=StoneFracture(),
                     fracture_every=1)
    sim.advance(4000)
    assert len(sim.fracture_events) == 1
    assert st.fracture_state.count[0] == 1 and sim.fracture_state is st.fracture_state


# --- energy bookkeeping ----------------------------------------------------------------------------
def test_work_of_a_moving_wall_balances_the_energy_of_an_elastic_bed():
    # frictionless elastic spheres (e = 1) between a fixed floor and a lid pushed down at a
    # prescribed speed, no gravity: the lid's work equals the rise of kinetic + elastic energy
    # (nothing dissipates); the trapezoidal work and velocity Verlet are second order, so the
    # residual is small against the work (1e-3 tolerance)
    rng = np.random.default_rng(3)
    grid = np.stack(np.meshgrid(*[np.arange(3)] * 3, indexing="ij"), -1).reshape(-1, 3)
    x = (grid + 0.5) * 4.2e-3 + rng.uniform(-1e-4, 1e-4, (27, 3))
    st = ParticleState(x, np.full(27, R), density=2700)
    law = HertzMindlin(restitution=1.0, friction=0.0)
    w = 3 * 4.2e-3
    lid = PlaneWall((0, 0, w), (0, 0, -1), velocity=(0, 0, -0.05))
    from dem_asphalt.engine import open_box

    sim = Simulation(st, law, dt=2e-7, walls=open_box(w) + [lid], gravity=(0, 0, 0))
    sim.advance(20_000)                           # 0.2 mm of lid travel
    e = sim.energy()
    assert e["work_walls"] > 1e-6
    assert abs(e["dissipated"]) < 1e-3 * e["work_walls"]
    # with damping (e = 0.3) the same loading dissipates a positive share of the work
    damped = Simulation(ParticleState(x, np.full(27, R), density=2700),
                        HertzMindlin(restitution=0.3, friction=0.0), dt=2e-7,
                        walls=open_box(w) + [PlaneWall((0, 0, w), (0, 0, -1), velocity=(0, 0, -0.05))],
                        gravity=(0, 0, 0))
    damped.advance(20_000)
    assert damped.energy()["dissipated"] > 0.01 * damped.energy()["work_walls"]


def test_gravity_work_is_the_potential_energy_in_the_balance():
    # a ball dropped on the floor with e = 1 and no walls moving: no wall work, total conserved
    st = ParticleState(np.array([[0.0, 0.0, 5 * R]]), np.array([R]), density=2700)
    sim = Simulation(st, HertzMindlin(restitution=1.0, friction=0.0), dt=1e-6, walls=[PlaneWall()])
    sim.advance(40_000)                           # falls, bounces
    e = sim.energy()
    assert e["work_walls"] == 0.0
    assert abs(e["dissipated"]) < 1e-6 * st.mass[0] * 9.81 * 5 * R


def test_a_gyrating_plate_s_turning_work_closes_the_energy_balance():
    # the elastic frictionless bed of the test above under a force-controlled plate tilted 3
    # degrees that gyrates at 50 rev/s: the plate works on the bed both by moving down and by
    # turning (the overlaps change as its normal turns). With e = 1 nothing dissipates, so the
    # work counted must equal the rise of kinetic + elastic energy. The turning work is checked
    # to be a visible share (against the translation alone), so a balance without it fails.
    rng = np.random.default_rng(3)
    grid = np.stack(np.meshgrid(*[np.arange(3)] * 3, indexing="ij"), -1).reshape(-1, 3)
    x = (grid + 0.5) * 4.2e-3 + rng.uniform(-1e-4, 1e-4, (27, 3))
    w = 3 * 4.2e-3
    from dem_asphalt.engine import open_box

    st = ParticleState(x, np.full(27, R), density=2700)
    plate = PlaneWall((w / 2, w / 2, x[:, 2].max() + R + 1e-6), (0, 0, -1), mass=0.01,
                      force=(0, 0, -20.0), gyration=(math.radians(3.0), 2 * math.pi * 50, 0.0))
    sim = Simulation(st, HertzMindlin(restitution=1.0, friction=0.0), dt=2e-7,
                     walls=open_box(w) + [plate], gravity=(0, 0, 0))
    # the translation's work, integrated here from the plate's force and velocity (every 10 steps)
    rec = sim.run(steps=50_000, record_every=10, progress=False,      # 10 ms: half a turn
                  recorders={"f": lambda s: -s.wall_force(5), "v": lambda s: s.wall_velocity(5)})
    p_trans = np.sum(rec["f"] * rec["v"], axis=1)
    w_trans = float(np.sum(0.5 * (p_trans[1:] + p_trans[:-1]) * np.diff(rec["time"])))
    e = sim.energy()
    rise = e["total"] - sim._energy0["total"]
    # the turning's share (measured: -5 % of the rise) is ten times the tolerance below
    assert abs(rise - w_trans) > 0.02 * rise
    assert abs(e["work_walls"] - rise) < 2e-3 * e["work_walls"]
