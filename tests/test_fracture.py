"""Weibull strengths, critical force, fracture plane and stiffness reduction (§6, §11.5)."""

import math

import numpy as np
import pytest
from refs import hertz
from scipy import stats

from dem_asphalt.contacts import BinderFilmContact, simulate_contact
from dem_asphalt.fracture import (
    FractureState,
    StoneFracture,
    WeibullStrength,
    critical_force,
    diametral_compression,
    fracture_plane,
    particle_stress,
    stiffness_factor,
)
from dem_asphalt.materials import Binder, Stone
from dem_asphalt.mix import Gradation, sample_stone_radii

W = WeibullStrength()
S0, M, VREF = 386.5e6, 3.87, 244e-9


def weibull_cdf(s, r):
    """Eq (7), written here from the paper: P_f = 1 - exp(-(s/sigma0)^m r^3 / V_ref)."""
    return 1.0 - np.exp(-((s / S0) ** M) * r**3 / VREF)


def test_sampled_strengths_follow_eq7():
    r = 4e-3
    s = W.sample(np.full(100_000, r), rng=7)
    # Kolmogorov-Smirnov against Eq (7), seeded, alpha = 0.01
    assert stats.kstest(s, lambda x: weibull_cdf(x, r)).pvalue > 0.01
    # mean and median of §6.1: sigma0 (V_ref/V)^{1/m} Gamma(1 + 1/m), sigma0 (ln 2 V_ref/V)^{1/m}
    mean = S0 * (VREF / r**3) ** (1 / M) * math.gamma(1 + 1 / M)
    assert W.mean(r) == pytest.approx(mean, rel=1e-14)
    assert W.median(r) == pytest.approx(S0 * (math.log(2) * VREF / r**3) ** (1 / M), rel=1e-14)
    # the sample mean: standard error s_std / sqrt(1e5) ~ 0.1 %; 0.5 % is 5 standard errors
    assert s.mean() == pytest.approx(mean, rel=5e-3)
    # table of §6.1: mean strength at r = 4 mm is 494 MPa
    assert W.mean(4e-3) / 1e6 == pytest.approx(494, abs=0.5)


def test_size_effect_of_the_median():
    # median ∝ r^{-3/m} = r^{-0.775}; from samples of 4e4 stones at 2 and 8 mm
    med2 = np.median(W.sample(np.full(40_000, 2e-3), rng=1))
    med8 = np.median(W.sample(np.full(40_000, 8e-3), rng=2))
    slope = math.log(med8 / med2) / math.log(4.0)
    # sample medians carry ~0.5 % error each: slope error ~ 0.005
    assert slope == pytest.approx(-3 / M, abs=0.01)


def test_papers_plausibility_estimate():
    # §6.2: P(sigma_F < 35 MPa) = 2.4e-5 (r = 4 mm) and 1.9e-4 (r = 8 mm)
    assert W.failure_probability(35e6, 4e-3) == pytest.approx(2.4e-5, abs=0.05e-5)
    assert W.failure_probability(35e6, 8e-3) == pytest.approx(1.9e-4, abs=0.05e-4)
    # 5000 SMA11 stones: the expected number weaker than 35 MPa R^2-level is O(0-few), as the
    # paper's 0-4 fractured stones of 5000 (even if every stone reached the maximum load)
    radii = sample_stone_radii(Gradation.preset("SMA11"), n=5000, rng=2019)
    expected = W.failure_probability(35e6, radii).sum()
    assert 0.0 < expected < 4.0
    counts = [(W.sample(radii, rng=s) < 35e6).sum() for s in range(50)]
    assert max(counts) <= 4


def test_critical_force_is_strength_times_r0_squared():
    assert critical_force(35e6, 2e-3) == pytest.approx(140.0, rel=1e-14)   # §6.2: 35 MPa R^2


def test_diametral_load_fractures_with_the_plane_along_the_load_axis():
    # a stone between two others along x: sigma = -(2 r F / V) e_x e_x
    r, f = 4e-3, 100.0
    stress = particle_stress([[-r, 0, 0], [r, 0, 0]], [[f, 0, 0], [-f, 0, 0]], r)
    expected = -2 * r * f / (4 / 3 * math.pi * r**3)
    assert stress[0, 0] == pytest.approx(expected, rel=1e-14)
    n = fracture_plane(stress)
    assert n is not None and abs(n[0]) < 1e-12          # normal perpendicular to the load axis


def test_hydrostatic_confinement_prevents_fracture():
    r, f = 4e-3, 1e4
    offs, forces = [], []
    for k in range(3):
        for s in (-1, 1):
            e = np.zeros(3)
            e[k] = s
            offs.append(r * e)
            forces.append(-f * e)
    stress = particle_stress(offs, forces, r)
    assert fracture_plane(stress) is None
    rule = StoneFracture()
    state = FractureState.intact(1)
    assert not rule.check(state, 0, stress, np.full(6, 1e9), np.full(6, 2e-3), 1e6)  # any load
    # remove the z pair: a direction without compression opens
    stress2 = particle_stress(offs[:4], forces[:4], r)
    n = fracture_plane(stress2)
    assert n is not None and abs(abs(n[2]) - 1.0) < 1e-12
    assert rule.check(state, 0, stress2, np.full(4, 1e9), np.full(4, 2e-3), 1e6)


def test_stiffness_factor_limits_and_smoothness():
    n = np.array([0.0, 0.0, 1.0])
    theta = np.linspace(0, np.pi / 2, 91)
    dirs = np.stack([np.sin(theta), np.zeros_like(theta), np.cos(theta)], axis=1)
    psi = stiffness_factor(n, dirs, p=2.0)
    assert psi[0] == pytest.approx(1.0, rel=1e-15)       # load perpendicular to the plane
    assert psi[-1] == 1e-6                                # load in the plane: floor psi_min
    assert np.all(np.diff(psi) <= 0)                      # monotone in between
    np.testing.assert_allclose(psi[1:-1], np.cos(theta[1:-1]) ** 2, rtol=1e-12)
    assert np.all(stiffness_factor(n, dirs, closed=True) == 1.0)


def test_fractured_stone_loses_stiffness_in_the_plane_only():
    binder = Binder(1e3, (0.5,), (1.0,))   # a weak binder: the stone part dominates
    law = BinderFilmContact(Stone(), binder, film_thickness=0.5e-3)
    r = 4e-3
    t = np.linspace(0, 1, 1001)
    h = 2 * 0.5e-3 + 20e-6 * t
    intact = simulate_contact(law, t, h, stone_radii=(r, r))
    # psi of the fractured stone for a load parallel to its plane (-> 0) and perpendicular (= 1)
    parallel = simulate_contact(law, t, h, stone_radii=(r, r), psi=(1e-6, 1.0))
    perpendicular = simulate_contact(law, t, h, stone_radii=(r, r), psi=(1.0, 1.0))
    np.testing.assert_allclose(perpendicular.stone_force, intact.stone_force, rtol=1e-15)
    assert parallel.stone_force.max() < 3e-6 * intact.stone_force.max()
    # in between: 1/E* = (1-nu^2)/(psi E) + (1-nu^2)/E, the force scales with E*
    half = simulate_contact(law, t, h, stone_radii=(r, r), psi=(0.5, 1.0))
    e, nu = Stone().youngs_modulus, Stone().poisson_ratio
    e_star = 1 / ((1 - nu**2) / (0.5 * e) + (1 - nu**2) / e)
    ref = hertz(2 * e_star * (1 - nu**2), nu, r / 2, h - 1e-3)   # hertz() takes E of a pair
    np.testing.assert_allclose(half.stone_force[1:], ref[1:], rtol=1e-12)


def test_a_squeezed_stone_fractures_when_the_stone_force_first_exceeds_the_limit():
    law = BinderFilmContact(Stone(), Binder.at_temperature(150).scaled(0.43), film_thickness=0.5e-3)
    h = np.concatenate([np.linspace(0, 1e-3, 200, endpoint=False), 1e-3 + np.linspace(0, 40e-6, 2001)])
    t = np.linspace(0, 1.2, h.size)
    strength = 35e6
    res = diametral_compression(law, t, h, radius=4e-3, neighbour_radius=4e-3, strength=strength)
    f_max = strength * (2e-3) ** 2                                   # R0s = 2 mm
    assert res.critical_force == pytest.approx(f_max)
    k = int(np.argmax(res.fractured))
    assert k > 0
    assert res.stone_force[k] > f_max >= res.stone_force[k - 1]      # the first exceedance
    assert not res.fractured[:k].any() and res.fractured[k:].all()
    assert abs(res.fracture_normal[0]) < 1e-12                       # normal ⊥ load axis (x)
    assert res.psi[k + 1] == 1e-6                                    # load in the plane -> 0
    assert res.stone_force[k + 1] < 1e-5 * f_max
    # a binder-only squeeze never fractures, however weak the stone
    binder_only = diametral_compression(law, t, np.minimum(h, 0.99e-3), radius=4e-3,
                                        neighbour_radius=4e-3, strength=1.0)
    assert not binder_only.fractured.any()


@pytest.mark.parametrize("kwargs, name", [
    (dict(sigma0=0.0), "sigma0"), (dict(sigma0=-1.0), "sigma0"), (dict(modulus=0.0), "modulus"),
    (dict(reference_volume=0.0), "reference_volume"),
])
def test_weibull_rejects_bad_parameters(kwargs, name):
    with pytest.raises(ValueError, match=name):
        WeibullStrength(**kwargs)


def test_bad_input():
    with pytest.raises(ValueError, match="stone_radius"):
        W.sample([1e-3, -1e-3], rng=1)
    with pytest.raises(ValueError, match="stone_radius"):
        W.median(0.0)
    with pytest.raises(ValueError, match="p"):
        StoneFracture(p=-1.0)
    with pytest.raises(ValueError, match="p"):
        stiffness_factor([0, 0, 1], [[1, 0, 0]], p=-0.5)
    with pytest.raises(ValueError, match="max_fractures"):
        StoneFracture(max_fractures=-1)


def test_fracture_factor_reduces_the_stone_tangential_stiffness():
    # k_ts = 8 G* a_s with 1/G* = (2 - nu)/(psi_i G) + (2 - nu)/(psi_j G) (§6.3 step 4)
    tiny = Binder(1e-3, (0.5,), (1.0,))
    law = BinderFilmContact(Stone(), tiny, film_thickness=0.5e-3)
    r, delta = 4e-3, 10e-6
    t = np.linspace(0, 1, 11)
    s = 1e-8 * t                           # far below the Coulomb limit: stick
    res = simulate_contact(law, t, np.full_like(t, 1e-3 + delta), stone_radii=(r, r), tangential=s,
                           psi=(0.25, 1.0))
    g, nu = Stone().shear_modulus, Stone().poisson_ratio
    g_star = 1 / ((2 - nu) / (0.25 * g) + (2 - nu) / g)
    k_ts = 8 * g_star * math.sqrt(r / 2 * delta)
    # the overlap jumps from 0 in the first step, whose mid-point overlap is below the gap: the
    # stone spring takes the increments from the second step on (test_binder_film)
    np.testing.assert_allclose(res.tangential_magnitude[2:], k_ts * (s[2:] - s[1]), rtol=1e-9)


def test_a_compressed_plane_closes_only_if_its_contacts_stay_within_the_critical_force():
    # Closing multiplies each stone contact's force by the compliance ratio: a contact in the
    # plane (psi = 0.01) against an intact stone of the same compliance gains
    # (1/0.01 + 1) / (1 + 1) = 50.5. Strength 1 MPa, R0s = 1 mm: F_max = 1 N (Eq 8).
    fr = StoneFracture()
    gain = (1 / 0.01 + 1) / 2
    assert fr.may_close([1.0 / gain * 0.99], [gain], [1e-3], 1e6)       # 0.99 N after closing
    assert not fr.may_close([1.0 / gain * 1.01], [gain], [1e-3], 1e6)   # 1.01 N > F_max
    # one contact too many keeps the plane open; no stone contact at all lets it close
    assert not fr.may_close([0.1, 0.5], [1.0, 3.0], [1e-3, 1e-3], 1e6)
    assert fr.may_close([], [], [], 1e6)
