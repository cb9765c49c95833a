"""Bad input that used to pass silently or fail with an unrelated error: each gives a ValueError
naming the parameter, its value and what is valid (the API's rule, _validate.py)."""

import numpy as np
import pytest

from dem_asphalt.contacts import BinderFilmContact, simulate_contact
from dem_asphalt.materials import Binder, Stone
from dem_asphalt.mix import Gradation

BINDER = Binder.at_temperature(150)


@pytest.mark.parametrize("t", [-1.0, np.nan, [0.0, -1e-3]])
@pytest.mark.parametrize("fn", ["relaxation_modulus", "creep_compliance"])
def test_moduli_refuse_times_before_the_load_and_nan(fn, t):
    # G(-1) was 9.6e31 Pa and G(nan) NaN
    with pytest.raises(ValueError, match="t"):
        getattr(BINDER, fn)(t)


def test_a_bool_is_not_a_number():
    # Stone(density=True) was taken as 1 kg/m^3
    with pytest.raises(ValueError, match="density must be a real number, got True"):
        Stone(density=True)


def test_simulate_contact_refuses_what_is_not_a_law_and_a_scalar_radius():
    times, h = np.linspace(0, 1e-3, 11), np.linspace(0, 1e-5, 11)
    with pytest.raises(ValueError, match="law must be a contact law.*'x'"):
        simulate_contact("x", times, h, stone_radii=(1e-3, 1e-3))
    law = BinderFilmContact(Stone(), BINDER, 1e-4)
    with pytest.raises(ValueError, match="stone_radii must be a pair"):
        simulate_contact(law, times, h, stone_radii=1e-3)


@pytest.mark.parametrize("value", [-0.5, np.nan, np.inf])
def test_the_necks_length_must_be_a_finite_non_negative_multiple_of_t(value):
    # D19: film_stretch = h_s / t; a negative or infinite neck has no meaning
    with pytest.raises(ValueError, match="film_stretch"):
        BinderFilmContact(Stone(), BINDER, 1e-4, film_stretch=value)


def test_a_bad_cell_in_a_gradation_csv_names_the_file_and_line(tmp_path):
    f = tmp_path / "mix.csv"
    f.write_text("# a test sieve curve\nsieve_mm,passing_percent\n11.2,100\n8,abc\n2,20\n")
    msg = r"mix.csv, line 4: passing_percent must be a real number, got 'abc'"
    with pytest.raises(ValueError, match=msg):
        Gradation.from_csv(f)
    f.write_text("sieve_mm,passing_percent\n")
    with pytest.raises(ValueError, match="no sieve rows"):
        Gradation.from_csv(f)


def _sim(x, r, walls=()):
    from dem_asphalt.contacts.hertz_mindlin import HertzMindlin
    from dem_asphalt.engine import ParticleState, Simulation

    law = HertzMindlin(youngs_modulus=50e9, poisson_ratio=0.2, restitution=0.5, friction=0.5)
    return Simulation(ParticleState(np.asarray(x, float), np.asarray(r, float), mass_scaling=100.0), law,
                      dt=1e-7, walls=walls, gravity=(0, 0, 0))


@pytest.mark.parametrize("gap", [0.0, 0.1e-3])         # the same centre twice; 90 % overlap
def test_stones_that_start_inside_each_other_are_refused_naming_them(gap):
    with pytest.raises(ValueError, match=r"particles 0 and 1 start with their centres"):
        _sim([[0, 0, 0], [gap, 0, 0]], [1e-3, 1e-3])
    _sim([[0, 0, 0], [1.9e-3, 0, 0]], [1e-3, 1e-3])     # 5 % overlap: a packed state, accepted


def test_a_particle_outside_a_wall_is_refused_naming_it():
    from dem_asphalt.engine import CylinderWall, PlaneWall

    floor = PlaneWall((0, 0, 0), (0, 0, 1))
    with pytest.raises(ValueError, match=r"particle 1 starts outside wall 0 \(PlaneWall"):
        _sim([[0, 0, 5e-3], [5e-3, 0, -2e-3]], [1e-3, 1e-3], walls=[floor])
    mould = CylinderWall((0, 0, 0), (0, 0, 1), 0.01)
    with pytest.raises(ValueError, match=r"particle 0 starts outside wall 1 \(CylinderWall"):
        _sim([[0.02, 0, 5e-3], [0, 0, 5e-3]], [1e-3, 1e-3], walls=[floor, mould])
