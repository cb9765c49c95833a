"""A simulation built from positions alone (issue 16): contacts that already overlap start
relaxed by default — as if each overlap had been held for a long time — instead of as a step load
at t = 0. The references are Eq (2)'s own limits, not values from the code: a step of the
overlap u = h^{3/2} at t = 0 gives F(0+) = C sqrt(R0b) G(0) u (the glassy response), the same
overlap held forever F = C sqrt(R0b) G(inf) u; the ratio of the two starts is G(inf)/G(0)
whatever C and R0b are (1e-9: both forces come from the same arithmetic of the same geometry)."""

import numpy as np
import pytest

from dem_asphalt.contacts import BinderFilmContact
from dem_asphalt.engine import ParticleState, PlaneWall, Simulation
from dem_asphalt.materials import Binder, Stone

R, T = 2e-3, 0.1e-3
BINDER = Binder.at_temperature(150).scaled(0.3)
LAW = BinderFilmContact(Stone(), BINDER, T)


def _pair(start, h=0.5 * T, walls=(), z=0.0):
    # two stones + films whose film overlap is h (below 2t: the films alone carry the load)
    d = 2 * (R + T) - h
    st = ParticleState.from_stones(np.array([[0.0, 0.0, z], [d, 0.0, z]]), np.full(2, R), T,
                                   density=2650, mass_scaling=1.0)
    return Simulation(st, LAW, dt=1e-8, walls=walls, gravity=(0, 0, 0), initial_contacts=start)


def test_an_overlap_given_by_positions_starts_relaxed_not_as_a_step_load():
    relaxed, fresh = _pair("relaxed"), _pair("fresh")
    f_r, f_f = relaxed.pair_normal_forces()[0], fresh.pair_normal_forces()[0]
    g0, g_inf = BINDER.relaxation_modulus(0.0), BINDER.relaxation_modulus(1e12)
    assert f_f > 0 and f_r > 0
    assert f_r / f_f == pytest.approx(g_inf / g0, rel=1e-9)
    # and the relaxed start carries on from there: no jump in the first step (the overlap
    # hardly changes in 1e-8 s), while the film's force relaxes no further (it has relaxed)
    relaxed.advance(1)
    assert relaxed.pair_normal_forces()[0] == pytest.approx(f_r, rel=1e-6)


def test_a_particle_resting_on_a_wall_at_an_overlap_starts_relaxed_too():
    floor = PlaneWall((0, 0, 0), (0, 0, 1))
    z = R + T - 0.3 * T                 # film overlap 0.3 t with the floor
    forces = {}
    for start in ("relaxed", "fresh"):
        sim = _pair(start, h=-1e-3, walls=[floor], z=z)      # the two stones far apart
        forces[start] = float(sim.force[0, 2])
    g0, g_inf = BINDER.relaxation_modulus(0.0), BINDER.relaxation_modulus(1e12)
    assert forces["relaxed"] / forces["fresh"] == pytest.approx(g_inf / g0, rel=1e-9)


def test_initial_contacts_must_be_relaxed_or_fresh():
    with pytest.raises(ValueError, match="initial_contacts = 'jolt'"):
        _pair("jolt")
