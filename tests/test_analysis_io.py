"""Analysis measures and result files against hand-computed values."""

import json
import math

import numpy as np
import pytest

from dem_asphalt import io
from dem_asphalt.analysis import cylinder_air_voids, empirical_cdf, top_surface
from dem_asphalt.scenes import inertial_number, quasi_static_mass_scaling


def test_cylinder_air_voids_by_hand():
    # 1 litre of material in a 100 mm mould filled to 150 mm: 1 - 1e-3 / (pi/4 0.1^2 0.15)
    assert cylinder_air_voids(1e-3, 0.1, 0.15) == pytest.approx(1 - 1e-3 / 1.1780972450961724e-3,
                                                                rel=1e-14)
    with pytest.raises(ValueError, match="height"):
        cylinder_air_voids(1e-3, 0.1, -0.1)


def test_top_surface_is_the_mean_of_the_k_highest_points():
    z = np.arange(20.0)
    r = np.full(20, 0.5)
    assert top_surface(z, r, k=10) == pytest.approx(np.mean(np.arange(10, 20)) + 0.5)
    with pytest.raises(ValueError, match="k = 30"):
        top_surface(z, r, k=30)


def test_empirical_cdf_ends_at_one():
    x, p = empirical_cdf([3.0, 1.0, 2.0])
    np.testing.assert_array_equal(x, [1, 2, 3])
    np.testing.assert_allclose(p, [1 / 3, 2 / 3, 1])


def test_inertial_number_reproduces_the_physics_table():
    # §10.2 table: gyratory (0.11 /s, 600 kPa, d = 8 mm): I = 5.9e-5 at S = 1, 5.9e-4 at
    # S = 100 (two digits in the table)
    assert inertial_number(0.11, 8e-3, 2650, 600e3) == pytest.approx(5.9e-5, rel=1e-2)
    assert inertial_number(0.11, 8e-3, 2650 * 100, 600e3) == pytest.approx(5.9e-4, rel=1e-2)
    # CFT early (5e-3 /s, 10 kPa): 2.1e-5 at S = 1
    assert inertial_number(5e-3, 8e-3, 2650, 1e4) == pytest.approx(2.1e-5, rel=3e-2)


def test_mass_scaling_is_the_largest_one_digit_value_under_the_target():
    # S_max = (1e-3 / (0.11 x 0.008))^2 x 600e3 / 2650 = 292.4 -> 200 (one digit, rounded down)
    s_max = (1e-3 / (0.11 * 0.008)) ** 2 * 600e3 / 2650
    assert 292 < s_max < 293
    assert quasi_static_mass_scaling(0.11, 8e-3, 2650, 600e3) == 200.0
    assert inertial_number(0.11, 8e-3, 2650 * 200, 600e3) <= 1e-3
    assert quasi_static_mass_scaling(10.0, 8e-3, 2650, 1e3) == 1.0      # never below 1
    with pytest.raises(ValueError, match="pressure"):
        quasi_static_mass_scaling(0.11, 8e-3, 2650, 0.0)


def test_vtk_file_lists_every_particle(tmp_path):
    x = np.array([[0.0, 0, 0], [1e-3, 2e-3, 3e-3]])
    io.write_vtk(tmp_path / "a.vtk", x, [1e-3, 2e-3], velocity=np.zeros((2, 3)),
                 fields={"fractured": [0, 1]})
    text = (tmp_path / "a.vtk").read_text().splitlines()
    assert text[0] == "# vtk DataFile Version 3.0" and "POINTS 2 double" in text
    k = text.index("POINTS 2 double")
    np.testing.assert_allclose([float(q) for q in text[k + 2].split()], x[1])
    assert "SCALARS fractured double 1" in text and "VECTORS velocity double" in text


def test_csv_and_parameters_round_trip(tmp_path):
    io.write_csv(tmp_path / "a.csv", {"gyration": [0, 1], "air_voids": [0.2, 0.19]})
    assert (tmp_path / "a.csv").read_text().splitlines() == ["gyration,air_voids", "0,0.2", "1,0.19"]
    with pytest.raises(ValueError, match="equal lengths"):
        io.write_csv(tmp_path / "b.csv", {"a": [1], "b": [1, 2]})
    io.write_parameters(tmp_path / "p.json", {"s": np.float64(2.0), "a": np.arange(2), "m": math.pi})
    assert json.loads((tmp_path / "p.json").read_text()) == {"s": 2.0, "a": [0, 1], "m": math.pi}


def test_a_vtk_snapshot_reads_back_as_written(tmp_path):
    rng = np.random.default_rng(3)
    x, r, v = rng.uniform(-1, 1, (5, 3)), rng.uniform(1e-3, 2e-3, 5), rng.normal(size=(5, 3))
    io.write_vtk(tmp_path / "a.vtk", x, r, stone_radius=0.9 * r, velocity=v,
                 fields={"fractured": [0, 1, 0, 2, 0]})
    back = io.read_vtk(tmp_path / "a.vtk")
    # written with 9 significant digits
    np.testing.assert_allclose(back["x"], x, rtol=1e-8)
    np.testing.assert_allclose(back["radius"], r, rtol=1e-8)
    np.testing.assert_allclose(back["stone_radius"], 0.9 * r, rtol=1e-8)
    np.testing.assert_allclose(back["velocity"], v, rtol=1e-8)
    np.testing.assert_array_equal(back["fractured"], [0, 1, 0, 2, 0])


def test_a_bad_csv_row_names_the_file_and_line(tmp_path):
    (tmp_path / "a.csv").write_text("a,b\n1,2\n3\n")
    with pytest.raises(ValueError, match=r"a\.csv, line 3"):
        io.read_csv(tmp_path / "a.csv")
    with pytest.raises(ValueError, match="not a results folder"):
        io.load_results(tmp_path)


def test_the_normalised_contact_forces_count_every_compressive_contact_or_the_stone_bearing_ones():
    """D15: F / R0s^2 with R0s = r_i r_j / (r_i + r_j) of the stone radii (by hand here). Three
    stones with films on a line: 0-1 with their stones pressed into each other (film overlap
    h = 2t + 5 um: stone-bearing), 1-2 with the films alone overlapping (h = t), 2-3 apart. The
    forces are the engine's pair forces (tested against Hertz and Lee-Radok elsewhere); what is
    tested is which contacts count and their normalisation."""
    from dem_asphalt.analysis import normalised_contact_forces
    from dem_asphalt.contacts import BinderFilmContact
    from dem_asphalt.engine import ParticleState, Simulation
    from dem_asphalt.materials import Binder, Stone

    t = 0.1e-3
    r = np.array([2e-3, 3e-3, 2.5e-3, 2e-3])
    R = r + t
    x = np.zeros((4, 3))
    x[1, 0] = R[0] + R[1] - (2 * t + 5e-6)
    x[2, 0] = x[1, 0] + R[1] + R[2] - t
    x[3, 0] = x[2, 0] + R[2] + R[3] + 1e-4
    law = BinderFilmContact(Stone(), Binder.at_temperature(150).scaled(0.3), t)
    sim = Simulation(ParticleState.from_stones(x, r, t, density=2650), law, dt=1e-9, gravity=(0, 0, 0))
    f = dict(zip(map(tuple, sim.pairs.tolist()), sim.pair_normal_forces(), strict=True))
    r01, r12 = r[0] * r[1] / (r[0] + r[1]), r[1] * r[2] / (r[1] + r[2])
    want_all = np.sort([f[(0, 1)] / r01**2, f[(1, 2)] / r12**2])
    np.testing.assert_allclose(normalised_contact_forces(sim), want_all, rtol=1e-12)
    np.testing.assert_allclose(normalised_contact_forces(sim, "stone"), [f[(0, 1)] / r01**2], rtol=1e-12)
    with pytest.raises(ValueError, match="contacts = 'walls'"):
        normalised_contact_forces(sim, "walls")


def test_the_normalised_wall_forces_count_every_touching_particle_or_the_stone_bearing_ones():
    """D15's stone-wall part: F / r^2 with r the stone radius. Three stones with films over a
    floor: A pressed through its film into the floor (overlap t + 5 um: its stone touches), B in
    its film only (overlap t/2), C clear of it. The forces are the engine's (the wall laws are
    tested elsewhere); what is tested is which contacts count and the normalisation."""
    from dem_asphalt.analysis import normalised_wall_forces
    from dem_asphalt.contacts import BinderFilmContact
    from dem_asphalt.engine import ParticleState, PlaneWall, Simulation
    from dem_asphalt.materials import Binder, Stone

    t = 0.1e-3
    r = np.array([2e-3, 3e-3, 2.5e-3])
    x = np.array([[0.0, 0.0, r[0] + t - (t + 5e-6)], [0.01, 0.0, r[1] + t - t / 2],
                  [0.02, 0.0, r[2] + t + 1e-4]])
    law = BinderFilmContact(Stone(), Binder.at_temperature(150).scaled(0.3), t)
    sim = Simulation(ParticleState.from_stones(x, r, t, density=2650), law, dt=1e-9, walls=[PlaneWall()],
                     gravity=(0, 0, 0))
    fz = sim.walls.pp[:, 2]                                   # the floor's force on each stone
    assert fz[0] > fz[1] > 0.0 and fz[2] == 0.0
    np.testing.assert_allclose(normalised_wall_forces(sim), np.sort(fz[:2] / r[:2] ** 2), rtol=1e-12)
    np.testing.assert_allclose(normalised_wall_forces(sim, "stone"), [fz[0] / r[0] ** 2], rtol=1e-12)
    assert np.sum(fz) == pytest.approx(-sim.wall_force(0)[2], rel=1e-12)   # no other floor contact
    with pytest.raises(ValueError, match="contacts = 'pairs'"):
        normalised_wall_forces(sim, "pairs")


def test_a_resting_sphere_s_wall_force_is_its_weight_over_its_radius_squared():
    """Independent reference: a bare Hertz sphere at rest on a floor carries its weight, so
    F / r^2 = m g / r^2 (to the residual oscillation of a damped settling, 1e-6)."""
    from dem_asphalt.analysis import normalised_wall_forces
    from dem_asphalt.contacts.hertz_mindlin import HertzMindlin
    from dem_asphalt.engine import ParticleState, PlaneWall, Simulation

    r = 2e-3
    st = ParticleState(np.array([[0.0, 0.0, r + 1e-6]]), np.array([r]), density=2700)
    sim = Simulation(st, HertzMindlin(restitution=0.3, friction=0.0), dt=1e-6, walls=[PlaneWall()],
                     gravity=(0, 0, -9.81))
    sim.damping = 0.3
    sim.advance(60_000)
    want = st.mass[0] * 9.81 / r**2
    for contacts in ("all", "stone"):                          # a bare stone: the two are one
        np.testing.assert_allclose(normalised_wall_forces(sim, contacts), [want], rtol=1e-6)
