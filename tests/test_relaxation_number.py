"""The relaxation number tau_1 / period of §10.2: what the inertial number does not see."""

import math

import numpy as np
import pytest

from dem_asphalt.contacts import BinderFilmContact, BurgersContact
from dem_asphalt.materials import Binder, Stone
from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import GyratoryCompaction, relaxation_number
from dem_asphalt.scenes.sample import build_sample, relaxation_mass_scaling

R = 2.66e-3      # the mean stone radius of the 300-stone gyratory samples (§10.2)
T_FILM = 0.5e-3  # the film of a 6 % SMA11 with the 2 mm cut-off (0.504 mm, seed 2019)


def _glassy_stiffness_from_the_law(law, r, h):
    """dF/dh at h of the film's Lee-Radok force loaded in 1e-12 s (no branch relaxes: dt/tau_1 ~
    6e-11), by a central difference of the law's own step (the NumPy reference), two contacts
    loaded from h = 0 to h -/+ eps."""
    eps = 1e-3 * h
    hist = law.new_history(2, tangential=False)
    f = law.step(hist, np.array([h - eps, h + eps]), 1e-12, stone_radii=np.full((2, 2), r),
                 backend="numpy")
    return (f.normal[1] - f.normal[0]) / (2 * eps)


def test_relaxation_number_is_tau_1_over_the_period_of_a_stone_on_the_laws_glassy_film():
    # The reference: the period 2 pi sqrt(m*/k) of a linear oscillator (m* half a stone's mass,
    # the pair's reduced mass) on the stiffness the law itself gives at h = t/2; the finite
    # difference of h^{3/2} over +-0.1 % has a relative error of about 1e-7, the law's force
    # at dt/tau = 6e-11 departs from the glassy one by the same order, so 1e-5 is loose.
    b = Binder.at_temperature(150)
    law = BinderFilmContact(Stone(), b, T_FILM)
    k = _glassy_stiffness_from_the_law(law, R, 0.5 * T_FILM)
    m_star = 0.5 * 2650.0 * 4.0 / 3.0 * math.pi * R ** 3
    for s in (1.0, 10.0, 700.0):
        period = 2 * math.pi * math.sqrt(m_star * s / k)
        assert relaxation_number(law, R, 2650.0, s) == pytest.approx(min(b.taus) / period, rel=1e-5)


def test_the_relaxation_number_falls_as_one_over_the_root_of_s():
    # period ~ sqrt(S): a factor 4 in S halves Rx, to rounding (1e-12)
    law = BinderFilmContact(Stone(), Binder.at_temperature(150), T_FILM)
    a, b = (relaxation_number(law, R, 2650.0, s) for s in (16.0, 64.0))
    assert a / b == pytest.approx(2.0, rel=1e-12)


def test_the_150_c_binder_is_glassy_to_a_stone_at_the_real_mass_and_a_dashpot_at_the_scenes_s():
    # §10.2's reading, from the PLACEHOLDER 150 °C set (tau_1 = 16.6 ms): a stone of 2.66 mm is
    # several periods inside tau_1 at S = 1 and well outside it at S = 700 (a factor
    # sqrt(700) = 26 apart; Rx moves as t^(1/4) with the film thickness)
    law = BinderFilmContact(Stone(), Binder.at_temperature(150), T_FILM)
    assert relaxation_number(law, R, 2650.0, 1.0) > 3.0
    assert relaxation_number(law, R, 2650.0, 700.0) < 1.0


def test_a_law_without_a_film_has_no_relaxation_number_and_bad_input_is_refused():
    assert relaxation_number(BurgersContact(), R, 2650.0, 1.0) is None
    law = BinderFilmContact(Stone(), Binder.at_temperature(150), T_FILM)
    for name, args in (("stone_radius", (-1e-3, 2650.0, 1.0)), ("density", (R, 0.0, 1.0)),
                       ("mass_scaling", (R, 2650.0, -2.0))):
        with pytest.raises(ValueError, match=name):
            relaxation_number(law, *args)


def test_a_sample_records_the_relaxation_number_at_its_s():
    # two samples of the same stones at S = 100 and 400 (built, not settled): the record halves
    mix = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=2e-3)
    rx = [build_sample(mix, temperature_c=150.0, n_stones=300, container=("cylinder", 0.05),
                       mass_scaling=s, seed=2019, progress=False).parameters["relaxation_number"]
          for s in (100.0, 400.0)]
    assert rx[0] / rx[1] == pytest.approx(2.0, rel=1e-12)
    assert 0.1 < rx[1] < rx[0] < 10.0


def test_a_sample_run_at_another_s_records_the_relaxation_number_of_that_s():
    # the levers run one settled sample at several S (GyratoryCompaction(mass_scaling=...)
    # with sample=): the record follows the test's S, a factor 1/4 doubling Rx
    mix = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=2e-3)
    smp = build_sample(mix, temperature_c=150.0, n_stones=300, container=("cylinder", 0.05),
                       mass_scaling=400.0, seed=2019, progress=False)
    before = smp.parameters["relaxation_number"]
    GyratoryCompaction(mix, 150.0, n_stones=300, seed=2019, mass_scaling=100.0,
                       mass_scaling_radius=None)._rescale(smp)
    assert smp.parameters["mass_scaling"] == 100.0
    assert smp.parameters["relaxation_number"] / before == pytest.approx(2.0, rel=1e-12)


def test_the_relaxation_mass_scaling_is_the_largest_one_digit_s_that_meets_the_target():
    # the reference: a scan of one-significant-digit S (1, 2, ..., 9, 10, 20, ...) with
    # relaxation_number itself; the chosen S meets the target and the next value up does not
    law = BinderFilmContact(Stone(), Binder.at_temperature(150), T_FILM)
    grid = [d * 10.0 ** e for e in range(4) for d in range(1, 10)]
    for target in (0.5, 1.0, 3.0, 10.0):
        meets = [s for s in grid if relaxation_number(law, R, 2650.0, s) >= target]
        s = relaxation_mass_scaling(law, R, 2650.0, target)
        assert s == max(meets)
    # a target the real mass does not reach: S = 1, and the record's Rx says it is short
    assert relaxation_mass_scaling(law, R, 2650.0, 100.0) == 1.0


def test_a_sample_with_a_relaxation_target_takes_the_smaller_s_and_an_explicit_s_is_refused():
    mix = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=2e-3)
    par = build_sample(mix, temperature_c=150.0, n_stones=300, container=("cylinder", 0.05),
                       mass_scaling=lambda d: 600.0, seed=2019, relaxation_target=3.0,
                       progress=False).parameters
    assert par["mass_scaling"] == 10.0             # (10.66 / 3)^2 = 12.6, one digit down
    assert par["relaxation_number"] >= 3.0 and par["relaxation_target"] == 3.0
    with pytest.raises(ValueError, match="relaxation_target"):
        GyratoryCompaction(mix, 150.0, mass_scaling=10.0, relaxation_target=3.0)
    with pytest.raises(ValueError, match="relaxation_target"):
        GyratoryCompaction(mix, 150.0, relaxation_target=-1.0)
    with pytest.raises(ValueError, match="relaxation_target"):
        build_sample(mix, temperature_c=150.0, n_stones=300, container=("cylinder", 0.05),
                     mass_scaling=10.0, seed=2019, relaxation_target=3.0, progress=False)
    with pytest.raises(ValueError, match="binder film"):
        relaxation_mass_scaling(BurgersContact(), R, 2650.0, 3.0)
