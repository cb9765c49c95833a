"""Burgers contact law (§8): the NumPy reference against the closed forms of §11.6
checks 6(a)-(c), written out here from the Burgers ODE (not taken from the law)."""

import numpy as np
import pytest
from scipy.linalg import expm

from dem_asphalt.contacts.burgers import BurgersContact

# contact-level test values of §11.6(c): K_m = 2e4 N/m, C_m = 50 N s/m, K_k = 5e3 N/m,
# C_k = 20 N s/m, given here as material values on Rbar = 1 cm (K = E Rbar)
RBAR = 0.01
KM, CM, KK, CK = 2e4, 50.0, 5e3, 20.0
LAW = BurgersContact(maxwell_modulus=KM / RBAR, maxwell_viscosity=CM / RBAR, kelvin_modulus=KK / RBAR,
                     kelvin_viscosity=CK / RBAR, friction=0.0)


def relaxation_terms():
    """(c1, r1, c2, r2) of the relaxation function K(t) = c1 exp(-r1 t) + c2 exp(-r2 t) of the
    Burgers ODE F + p1 F' + p2 F'' = q1 u' + q2 u'' (§7.3 in contact form)."""
    p1 = CM / KM + CM / KK + CK / KK
    p2 = CM * CK / (KM * KK)
    q1, q2 = CM, CM * CK / KK
    a = np.sqrt(p1**2 - 4 * p2)
    r1, r2 = (p1 - a) / (2 * p2), (p1 + a) / (2 * p2)
    return (q1 - q2 * r1) / a, r1, -(q1 - q2 * r2) / a, r2


def test_relaxation_terms_start_at_the_maxwell_spring():
    # K(0) = c1 + c2 = K_m: a check of the closed form used below, not of the law
    c1, _, c2, _ = relaxation_terms()
    assert c1 + c2 == pytest.approx(KM, rel=1e-12)


def constant_rate_force(law, rate, dt, n):
    hist = law.new_history(1)
    out = []
    for k in range(1, n + 1):
        out.append(law.step(hist, [rate * k * dt], dt, rbar=RBAR)[0, 2])
    return np.array(out)


def test_constant_velocity_matches_the_closed_form_to_second_order():
    # F(t) = v [c1/r1 (1 - exp(-r1 t)) + c2/r2 (1 - exp(-r2 t))]; the trapezoidal update is
    # second order, so halving dt quarters the error (observed order within 0.1 of 2)
    c1, r1, c2, r2 = relaxation_terms()
    rate, t_end = 1e-3, 0.02
    errs = []
    for n in (100, 200, 400):
        dt = t_end / n
        t = dt * np.arange(1, n + 1)
        exact = rate * (c1 / r1 * (1 - np.exp(-r1 * t)) + c2 / r2 * (1 - np.exp(-r2 * t)))
        errs.append(np.max(np.abs(constant_rate_force(LAW, rate, dt, n) - exact)) / exact.max())
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(orders - 2.0) < 0.1), (errs, orders)
    assert errs[-1] < 1e-4


def restitution_exact(m_eff, v0, contact=(KM, CM, KK, CK), h=1e-7):
    """e and contact time of the linear system u' = v, v' = -F/m, u_k' = (F - K_k u_k)/C_k,
    F' = K_m (v - u_k' - F/C_m), from u = 0, v = v0, by the matrix exponential until F returns
    to 0 (§11.6(c)); contact = (K_m, C_m, K_k, C_k), h the sampling interval [s]."""
    km, cm, kk, ck = contact
    a = np.array([[0, 1, 0, 0], [0, 0, 0, -1 / m_eff], [0, 0, -kk / ck, 1 / ck],
                  [0, km, km * kk / ck, -km / ck - km / cm]])
    step = expm(a * h)
    s = np.array([0.0, v0, 0.0, 0.0])
    t = 0.0
    while True:
        s_new = step @ s
        t += h
        if s_new[3] < 0.0:              # F crossed zero between the samples: interpolate
            w = s[3] / (s[3] - s_new[3])
            end = s + w * (s_new - s)
            return -end[1] / v0, t - h + w * h
        s = s_new


def test_restitution_exact_reference_is_the_one_physics_quotes():
    e, tc = restitution_exact(1e-3, 0.1)
    assert e == pytest.approx(0.625, abs=1e-3)
    assert tc == pytest.approx(0.716e-3, abs=1e-6)


@pytest.mark.parametrize("v0", [0.01, 0.1, 1.0])
def test_impact_with_the_reference_law_recovers_the_exact_restitution(v0):
    # one body of mass m* on the law, velocity Verlet with dt = contact time / 700: e and the
    # contact time within 0.5 % of the exact linear solution (e does not depend on v0)
    m, dt = 1e-3, 1e-6
    e_ref, tc_ref = restitution_exact(m, v0)
    hist = LAW.new_history(1)
    u, vel, f, t = 0.0, v0, 0.0, 0.0
    while True:
        vel -= 0.5 * dt * f / m
        u += dt * vel
        t += dt
        f = LAW.step(hist, [u], dt, rbar=RBAR)[0, 2]
        vel -= 0.5 * dt * f / m
        if f <= 0.0 and t > dt:
            break
    assert -vel / v0 == pytest.approx(e_ref, rel=5e-3)
    assert t == pytest.approx(tc_ref, rel=5e-3)


def test_no_tension_and_reset_on_separation():
    # pulled back fast, the force would go negative: it stays at 0; an overlap <= 0 resets
    hist = LAW.new_history(1)
    dt = 1e-4
    LAW.step(hist, [1e-4], dt, rbar=RBAR)
    f = LAW.step(hist, [1e-6], dt, rbar=RBAR)[0, 2]
    assert f == 0.0
    LAW.step(hist, [-1e-6], dt, rbar=RBAR)
    assert np.all(hist.rows == 0.0)


def test_coulomb_slider_caps_the_shear_force():
    law = BurgersContact(friction=0.7)
    hist = law.new_history(1)
    dt = 1e-4
    for k in range(1, 50):
        f = law.step(hist, [1e-5 * k], dt, rbar=RBAR, ds=[[1e-4, 0.0, 0.0]])
    fn, ft = f[0, 2], np.hypot(f[0, 0], f[0, 1])
    assert fn > 0
    assert ft == pytest.approx(0.7 * fn, rel=1e-12)
    assert f[0, 0] < 0          # the shear force on the first body opposes its slip


def test_shear_below_the_cap_follows_the_burgers_form_with_shear_moduli():
    # a slow tangential ramp far below the cap: the shear force is the normal constant-rate
    # response with every modulus and viscosity divided by 2 (1 + nu)
    nu = 0.35
    law = BurgersContact(maxwell_modulus=KM / RBAR, maxwell_viscosity=CM / RBAR, kelvin_modulus=KK / RBAR,
                         kelvin_viscosity=CK / RBAR, friction=1e6, poisson_ratio=nu)
    dt, n, rate = 1e-4, 100, 1e-4
    hist = law.new_history(1)
    ft = [law.step(hist, [1e-3], dt, rbar=RBAR, ds=[[rate * dt, 0, 0]])[0, 0] for _ in range(n)]
    c1, r1, c2, r2 = relaxation_terms()
    t = dt * np.arange(1, n + 1)
    exact = rate * (c1 / r1 * (1 - np.exp(-r1 * t)) + c2 / r2 * (1 - np.exp(-r2 * t))) / (2 * (1 + nu))
    np.testing.assert_allclose(-np.array(ft), exact, rtol=2e-3)


@pytest.mark.parametrize("field,value", [("maxwell_modulus", 0.0), ("kelvin_viscosity", -1.0),
                                         ("poisson_ratio", 0.6), ("friction", -0.1),
                                         ("length_factor", 0.0)])
def test_bad_parameters_are_refused_by_name(field, value):
    with pytest.raises(ValueError, match=field):
        BurgersContact(**{field: value})


def test_constant_force_creep_matches_the_closed_form():
    # u(t) = F0 [1/K_m + t/C_m + (1/K_k)(1 - exp(-K_k t/C_k))]: Maxwell spring, its dashpot's
    # flow and the Kelvin unit's delayed part, driven through the public single-contact driver
    # (Brent on the overlap each step; Rbar = the mean of the two radii). The force jumps to F0
    # in the first step, which the trapezoidal rule sees as a ramp over dt: the dashpots start
    # F0 dt/(2 C) behind. The Kelvin unit's lag decays with it (exp(-K_k t/C_k)), the Maxwell
    # dashpot's stays, so the error never exceeds F0 dt/2 (1/C_m + 1/C_k) and ends at
    # -F0 dt/(2 C_m) (within 0.1 %)
    from dem_asphalt.contacts import simulate_contact_under_load

    f0, dt = 1.0, 1e-4
    t = dt * np.arange(0, 2001)
    res = simulate_contact_under_load(LAW, t, np.where(t > 0, f0, 0.0), stone_radii=(0.5 * RBAR, 1.5 * RBAR))
    exact = f0 * (1 / KM + t[1:] / CM + (1 - np.exp(-KK * t[1:] / CK)) / KK)
    err = res.penetration[1:] - exact
    assert np.max(np.abs(err)) <= 1.001 * f0 * dt / 2 * (1 / CM + 1 / CK)
    assert err[-1] == pytest.approx(-f0 * dt / (2 * CM), rel=1e-3)
    assert np.max(np.abs(err)) < 1e-3 * exact.max()
    np.testing.assert_allclose(res.normal_force[1:], f0, rtol=1e-9)
    # energy: the springs hold F0^2/(2 K_m) + K_k u_k^2/2 with u_k -> F0/K_k
    assert res.recoverable_energy == pytest.approx(f0**2 / (2 * KM) + f0**2 / (2 * KK), rel=1e-6)
