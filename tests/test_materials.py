"""Stone and Binder: moduli, creep compliance, Burgers conversion, presets, bad input."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from dem_asphalt.materials import Binder, Stone, binder_presets


def test_granite_defaults_match_the_paper():
    s = Stone()
    # paper: E = 74 GPa, nu = 0.15 -> G = E / (2 (1 + nu)) = 32.17 GPa (§4)
    assert s.youngs_modulus == 74e9 and s.poisson_ratio == 0.15
    assert s.shear_modulus == pytest.approx(32.17e9, rel=2e-4)  # 4 printed digits


@pytest.mark.parametrize("kw, name", [
    ({"youngs_modulus": 0.0}, "youngs_modulus"),
    ({"youngs_modulus": -1.0}, "youngs_modulus"),
    ({"poisson_ratio": 0.5}, "poisson_ratio"),
    ({"poisson_ratio": -0.1}, "poisson_ratio"),
    ({"density": 0.0}, "density"),
    ({"density": float("nan")}, "density"),
])
def test_stone_rejects_bad_input(kw, name):
    with pytest.raises(ValueError, match=name):
        Stone(**kw)


@pytest.mark.parametrize("args, name", [
    ((0.0, (0.5,), (1.0,)), "shear_modulus_0"),
    ((-1e6, (0.5,), (1.0,)), "shear_modulus_0"),
    ((1e6, (0.7, 0.4), (1.0, 2.0)), "sum"),
    ((1e6, (-0.1,), (1.0,)), r"alphas\[0\]"),
    ((1e6, (0.5,), (0.0,)), r"taus\[0\]"),
    ((1e6, (0.5,), (-1.0,)), r"taus\[0\]"),
    ((1e6, (0.5, 0.2), (1.0,)), "same length"),
])
def test_binder_rejects_bad_input(args, name):
    with pytest.raises(ValueError, match=name):
        Binder(*args)


def test_relaxation_modulus_limits():
    b = Binder(1e6, (0.6, 0.3), (0.1, 10.0))
    assert b.relaxation_modulus(0.0) == pytest.approx(1e6, rel=1e-15)
    assert b.relaxation_modulus(1e6) == pytest.approx(1e5, rel=1e-12)   # G0 (1 - 0.9)
    # one relaxation time of the first branch: G0 [1 - 0.6 (1 - 1/e) - 0.3 (1 - e^-0.01)]
    expected = 1e6 * (1 - 0.6 * (1 - math.exp(-1)) - 0.3 * (1 - math.exp(-0.01)))
    assert b.relaxation_modulus(0.1) == pytest.approx(expected, rel=1e-14)


def test_creep_compliance_standard_linear_solid():
    # §11.3: J = 1/Ginf - (1/Ginf - 1/G0) exp(-t/tau_r), tau_r = tau G0 / Ginf
    g0, a, tau = 2e6, 0.8, 0.05
    b = Binder(g0, (a,), (tau,))
    ginf = g0 * (1 - a)
    t = np.linspace(0, 2, 41)
    ref = 1 / ginf - (1 / ginf - 1 / g0) * np.exp(-t / (tau * g0 / ginf))
    np.testing.assert_allclose(b.creep_compliance(t), ref, rtol=1e-12)  # closed form, roundoff


@pytest.mark.parametrize("binder", [
    Binder(1e6, (0.5, 0.3, 0.15), (0.01, 0.3, 5.0)),
    Binder(0.67e6, (0.99, 0.01), (0.0166, 0.48)),          # no long-time modulus: J grows
])
def test_creep_compliance_inverts_the_relaxation_modulus(binder):
    # integral_0^t G(t - s) dJ(s) = 1 for every t (the definition of J), summed on a fine grid.
    # Midpoint Stieltjes sum with 2e5 cells: error O(h^2) ~ 1e-8 relative.
    for t_end in (0.02, 0.5, 3.0):
        s = np.linspace(0.0, t_end, 200_001)
        j = binder.creep_compliance(s)
        mid = 0.5 * (s[1:] + s[:-1])
        total = binder.relaxation_modulus(t_end) * j[0] + np.sum(
            binder.relaxation_modulus(t_end - mid) * np.diff(j))
        assert total == pytest.approx(1.0, abs=1e-6)


def test_from_burgers_matches_the_burgers_ode():
    # Independent reference: the Burgers model (Maxwell spring + dashpot in series with a Kelvin
    # unit) under a unit strain step, integrated by solve_ivp; E(t) = sigma(t), G = E/3.
    em, eta_m, ek, eta_k = 2e6, 4e4, 0.5e6, 2e5
    b = Binder.from_burgers(em, eta_m, ek, eta_k)

    def rhs(_t, y):
        eps_d, eps_k = y
        sigma = em * (1.0 - eps_d - eps_k)
        return [sigma / eta_m, (sigma - ek * eps_k) / eta_k]

    times = np.array([0.0, 0.005, 0.02, 0.1, 0.5, 2.0])
    sol = solve_ivp(rhs, (0, 2.0), [0.0, 0.0], t_eval=times, method="Radau", rtol=1e-11, atol=1e-14)
    sigma = em * (1.0 - sol.y[0] - sol.y[1])
    # ODE tolerance 1e-11; relative error at the smallest stresses (1e4 Pa) stays below 1e-7
    np.testing.assert_allclose(3.0 * b.relaxation_modulus(times), sigma, rtol=1e-7, atol=1e-3)
    # §7.3 example, to the digits printed there
    c = 3 * b.shear_modulus_0 * np.array(b.alphas)
    assert c[0] == pytest.approx(1.985e6, rel=5e-4) and c[1] == pytest.approx(1.479e4, rel=5e-4)
    assert b.taus[0] == pytest.approx(0.01655, rel=5e-4) and b.taus[1] == pytest.approx(0.4835, rel=5e-4)
    assert b.long_time_modulus == 0.0


def test_scaled_binder_has_the_papers_long_time_modulus():
    b = Binder(1e6, (0.9, 0.1), (0.01, 1.0)).scaled(0.43)
    assert b.long_time_modulus == pytest.approx(1e6 * (1 - 0.43), rel=1e-14)
    with pytest.raises(ValueError, match="binder_volume_fraction"):
        b.scaled(1.2)


def test_presets_are_labelled_placeholders():
    table = binder_presets()
    assert sorted(table) == [130.0, 150.0]
    for b in table.values():
        assert b.placeholder and "PLACEHOLDER" in b.source
    assert Binder.at_temperature(150).shear_modulus_0 == 0.67e6


def test_temperature_outside_the_table_raises():
    with pytest.raises(ValueError, match="temperature_c = 170"):
        Binder.at_temperature(170)
    with pytest.raises(ValueError, match="temperature_c = 100"):
        Binder.at_temperature(100, interpolate=True)   # beyond the shift range [110, 170]
    with pytest.raises(ValueError, match="interpolate=True"):
        Binder.at_temperature(140)
    b = Binder.at_temperature(140, interpolate=True)
    # log-linear midpoint of 2.0 and 0.67 MPa
    assert b.shear_modulus_0 == pytest.approx(math.sqrt(2.0e6 * 0.67e6), rel=1e-12)


# --- any temperature in the stated range: time-temperature superposition (issue 19) -----------
# The independent reference is the table itself (data/binders/placeholder_binders.json, numbers
# written here): 130 °C G0 = 2.0 MPa, taus (0.05, 1.5) s; 150 °C G0 = 0.67 MPa, taus (0.0166, 0.48) s.
X130, X150 = 1 / 403.15, 1 / 423.15
LN_A = 0.5 * (math.log(0.05 / 0.0166) + math.log(1.5 / 0.48)) / (X130 - X150)    # A_a by hand
LN_B = math.log(2.0e6 / 0.67e6) / (X130 - X150)                                  # A_b by hand


def test_the_shifted_150_c_set_reproduces_the_130_c_set():
    """Shift 150 -> 130 °C against the tabulated 130 °C set. G0 is exact (b_T is fitted to it,
    1e-12); the sets are not exact time shifts of each other (their branches' tau ratios are 3.01
    and 3.13), so one a_T misses each tau by 1.8-1.9 % and G(t) by at most 1 % of G0 over
    1 ms to 10 s (the bound: the tau errors times the largest |dG/d ln t| = 0.37 alpha G0)."""
    shifted = Binder.at_temperature(150).shifted_to(130)
    table = Binder.at_temperature(130)
    assert shifted.shear_modulus_0 == pytest.approx(2.0e6, rel=1e-12)
    for got, want in zip(shifted.taus, table.taus, strict=True):
        assert got == pytest.approx(want, rel=0.02)
    t = np.logspace(-3, 1, 200)
    dev = np.abs(shifted.relaxation_modulus(t) - table.relaxation_modulus(t)) / table.shear_modulus_0
    assert dev.max() < 0.01
    assert shifted.placeholder and "PLACEHOLDER" in shifted.source


def test_beyond_the_table_the_end_sets_shift_by_the_arrhenius_factors_fitted_by_hand():
    for temp, end, g0, taus in ((170.0, 150.0, 0.67e6, (0.0166, 0.48)), (112.0, 130.0, 2.0e6, (0.05, 1.5))):
        dx = 1 / (temp + 273.15) - 1 / (end + 273.15)
        b = Binder.at_temperature(temp, interpolate=True)
        assert b.shear_modulus_0 == pytest.approx(g0 * math.exp(LN_B * dx), rel=1e-12)
        for got, tau in zip(b.taus, taus, strict=True):
            assert got == pytest.approx(tau * math.exp(LN_A * dx), rel=1e-12)
    # colder is stiffer and slower, hotter softer and faster
    assert Binder.at_temperature(112, interpolate=True).shear_modulus_0 > 2.0e6
    assert Binder.at_temperature(170, interpolate=True).taus[0] < 0.0166


def test_the_temperature_model_is_continuous_at_the_ends_of_the_table_and_refused_beyond_its_range():
    for end, eps in ((130.0, -1e-9), (150.0, 1e-9)):
        near, at = Binder.at_temperature(end + eps, interpolate=True), Binder.at_temperature(end)
        assert near.shear_modulus_0 == pytest.approx(at.shear_modulus_0, rel=1e-9)
        assert near.taus == pytest.approx(at.taus, rel=1e-9)
    for bad in (109.9, 170.1):
        msg = rf"temperature_c = {bad:g} is outside the valid range \[110, 170\]"
        with pytest.raises(ValueError, match=msg):
            Binder.at_temperature(bad, interpolate=True)
