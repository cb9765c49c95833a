"""Sample generation: the random gas and gravity settling (§9.1)."""

import math

import numpy as np
import pytest

from dem_asphalt.contacts import BinderFilmContact
from dem_asphalt.engine import ParticleState, Simulation, brute_force_pairs, open_box
from dem_asphalt.materials import Binder, Stone
from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import random_gas, settle


def _mix(n):
    mix = MixDesign(Gradation.preset("SMA11"), 0.06)
    stones, t, vol = mix.sample(n=n, rng=1)
    return stones, t, vol


def test_gas_has_no_overlaps_and_the_requested_packing_fraction():
    stones, t, _ = _mix(400)
    r = stones + t
    x, height = random_gas(r, 0.06, rng=7, packing_fraction=0.3)
    assert brute_force_pairs(x, r, 0.0).shape[0] == 0                 # independent check
    assert np.all(x - r[:, None] >= 0) and np.all(x[:, :2] + r[:, None] <= 0.06)
    assert np.all(x[:, 2] + r <= height)
    phi = 4 / 3 * math.pi * np.sum(r**3) / (0.06 * 0.06 * height)
    assert phi == pytest.approx(0.3, rel=1e-12)
    x2, _ = random_gas(r, 0.06, rng=7, packing_fraction=0.3)
    np.testing.assert_array_equal(x, x2)                               # seeded


def test_gas_rejects_impossible_requests():
    with pytest.raises(ValueError, match="packing_fraction"):
        random_gas(np.full(10, 1e-3), 0.05, rng=1, packing_fraction=0.6)
    with pytest.raises(ValueError, match="does not fit"):
        random_gas(np.full(10, 3e-2), 0.05, rng=1)
    with pytest.raises(ValueError, match="radii"):
        random_gas(np.array([1e-3, -1e-3]), 0.05, rng=1)
    with pytest.raises(ValueError, match="could not place"):
        random_gas(np.full(300, 4e-3), 0.03, rng=1, packing_fraction=0.49, max_tries=50)
    # too few particles for the container: 3 stones of 4 mm in a 100 mm cylinder make a gas
    # 3 (4/3) pi r^3 / (0.3 pi/4 D^2) = 0.34 mm high at 30 %, below one diameter (8 mm); the
    # gas height must hold the largest particle (it raised numpy's "high - low < 0" before)
    with pytest.raises(ValueError, match=r"packing_fraction = 0.3 of these 3 particles gives a gas "
                                         r"0.000341 m high"):
        random_gas(np.full(3, 4e-3), 0.1, rng=1, cylinder=True)
    x, h = random_gas(np.full(3, 4e-3), 0.1, rng=1, cylinder=True, packing_fraction=0.004)
    assert h == pytest.approx(3 * 4 / 3 * np.pi * 4e-3**3 / (0.004 * np.pi / 4 * 0.01))   # 25.6 mm
    assert np.all(x[:, 2] >= 4e-3) and np.all(x[:, 2] <= h - 4e-3)


def test_a_binder_gas_settles_into_the_box():
    stones, t, vol = _mix(80)
    law = BinderFilmContact(Stone(), Binder.at_temperature(150).scaled(vol.binder_volume_fraction), t)
    x, height = random_gas(stones + t, 0.03, rng=1)
    st = ParticleState.from_stones(x, stones, t, density=2650, mass_scaling=100)
    sim = Simulation(st, law, dt=5e-6, walls=open_box(0.03), skin=5e-4)
    res = settle(sim, threshold=1e-5, check_every=2000, max_steps=800_000, progress=False)
    assert res.settled and res.kinetic_energy < res.threshold
    assert sim.damping == 0.0                                          # settling aid switched off
    s = sim.state
    assert s.x[:, 2].max() < 0.8 * height                              # it fell and packed
    assert np.all(s.x[:, 2] > 0) and np.all((s.x[:, :2] > 0) & (s.x[:, :2] < 0.03))


def test_settling_waits_for_a_stone_still_falling_under_mass_scaling():
    """The weight is not mass-scaled (D12): with S = 1e4 a free stone falls at (1 - d) g / S
    (local damping d), so a stone released 20 mm above a resting one lands only after
    t = sqrt(2 x 20 mm / ((1 - d) g / S)) ~ 7 s, while the energy test alone passes at once
    (its kinetic energy is ~1e-9 of the threshold's scale). The kinematic landing time is the
    reference: settling must not end before it, and it ends with the stone resting on the other
    (centre 2r above it to 1 % of r: Hertz overlap under its own weight is ~1e-5 r)."""
    from dem_asphalt.contacts.hertz_mindlin import HertzMindlin

    r, gap, s_mass, damping = 2e-3, 20e-3, 1e4, 0.2
    x0 = np.array([[5e-3, 5e-3, r], [5e-3, 5e-3, 3 * r + gap]])
    law = HertzMindlin(youngs_modulus=1e8, restitution=0.1)
    st = ParticleState(x0.copy(), np.full(2, r), density=2650, mass_scaling=s_mass)
    sim = Simulation(st, law, dt=2e-4, walls=open_box(0.01), skin=1e-3)
    g = 9.81
    t_land = math.sqrt(2 * gap / ((1 - damping) * g / s_mass))
    res = settle(sim, threshold=1e-6, damping=damping, max_floating=0.0, check_every=250,
                 max_steps=200_000, progress=False)
    assert res.settled and res.floating == 0
    assert res.time >= t_land
    assert sim.state.x[1, 2] - sim.state.x[0, 2] == pytest.approx(2 * r, abs=0.01 * r)
    # with one particle allowed to float, the energy test decides: it ends long before landing
    st2 = ParticleState(x0.copy(), np.full(2, r), density=2650, mass_scaling=s_mass)
    sim2 = Simulation(st2, law, dt=2e-4, walls=open_box(0.01), skin=1e-3)
    early = settle(sim2, threshold=1e-6, damping=damping, max_floating=0.5, check_every=250,
                   max_steps=200_000, progress=False)
    assert early.settled and early.floating == 1 and early.time < 0.2 * t_land
    with pytest.raises(ValueError, match="max_floating"):
        settle(sim2, max_floating=1.5, progress=False)
