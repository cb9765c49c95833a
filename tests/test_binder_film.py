"""The binder-film law against analytic references (§11) and on hard cases."""

import math

import numpy as np
import pytest
from refs import hertz, lee_radok_constant_rate, series

from dem_asphalt.contacts import BinderFilmContact, simulate_contact, simulate_contact_under_load
from dem_asphalt.materials import Binder, Stone

T_FILM = 0.5e-3
R_I, R_J = 4e-3, 3e-3
R0B = series(R_I + T_FILM, R_J + T_FILM)
R0S = series(R_I, R_J)
BINDER = Binder(0.67e6, (0.99, 0.01), (0.0166, 0.48)).scaled(0.43)   # G_inf = 0.57 G0
G0, ALPHAS, TAUS = BINDER.shear_modulus_0, BINDER.alphas, BINDER.taus
STONE = Stone()


def law(**kw):
    kw.setdefault("film_thickness", T_FILM)
    return BinderFilmContact(STONE, kw.pop("binder", BINDER), **kw)


# --- Lee-Radok at constant rate -------------------------------------------------------------
def _ramp_error(dt, backend="cython", rate=2e-3, t_end=0.4):
    n = int(round(t_end / dt))
    t = np.linspace(0.0, t_end, n + 1)
    res = simulate_contact(law(), t, rate * t, stone_radii=(R_I, R_J), backend=backend)
    ref = 8 / 3 * math.sqrt(R0B) * lee_radok_constant_rate(t_end, rate, G0, ALPHAS, TAUS)
    return abs(res.normal_force[-1] - ref) / ref


def test_constant_rate_matches_the_dawson_closed_form(backend):
    # §2.4: the recursion is exact for piecewise-linear u = h^{3/2}; its only error is
    # the curvature of u within a step, O(dt^2): 1e-6 needs dt ~ 1e-4 s here (tau_1 = 16.6 ms).
    assert _ramp_error(1e-4, backend) <= 1e-6


def test_constant_rate_converges_at_second_order():
    dts = np.array([4e-3, 2e-3, 1e-3, 5e-4])
    errs = np.array([_ramp_error(dt) for dt in dts])
    orders = np.log2(errs[:-1] / errs[1:])
    # observed order from successive halvings; the issue asks for 2 +- 0.1
    assert np.all(np.abs(orders - 2.0) <= 0.1), orders


def test_stiff_and_soft_branch_limits():
    rate, t_end = 2e-3, 0.3
    # tau = 1e4 dt: the branch is a spring, F -> C sqrt(R) G0 u within O(t/tau) = 3e-2 * ...
    dt = 1e-3
    t = np.linspace(0, t_end, 301)
    spring = Binder(1e6, (0.5,), (1e4 * dt,))
    res = simulate_contact(law(binder=spring), t, rate * t, stone_radii=(R_I, R_J))
    ref = 8 / 3 * math.sqrt(R0B) * lee_radok_constant_rate(t, rate, 1e6, (0.5,), (1e4 * dt,))
    # the recursion's O(dt^2) error from the curvature of u within a step: 1.2e-7 seen at dt = 1 ms
    np.testing.assert_allclose(res.normal_force[50:], ref[50:], rtol=1e-6)
    # near the elastic limit: G(t_end) >= G0 (1 - 0.5 t_end / tau) = 0.985 G0
    elastic = 8 / 3 * math.sqrt(R0B) * 1e6 * (rate * t_end) ** 1.5
    assert 0.985 * elastic <= res.normal_force[-1] <= elastic


def test_viscous_limit_when_tau_is_much_shorter_than_dt():
    # §11.7: tau << dt turns the branch into a dashpot, F / (C sqrt R) -> G tau du/dt.
    # With u linear in time the recursion is exact: q_n = G tau c (1 - exp(-t_n / tau)).
    dt = 1e-3
    tau = dt / 100
    g = 1e6
    b = Binder(g, (1.0,), (tau,))
    c = 2e-5 / 0.1  # du/dt [m^1.5/s]
    t = np.arange(0, 101) * dt
    h = (c * t) ** (2.0 / 3.0)
    res = simulate_contact(law(binder=b), t, h, stone_radii=(R_I, R_J))
    expected = 8 / 3 * math.sqrt(R0B) * g * tau * c
    # exact up to roundoff of h^{3/2} after (c t)^{2/3}: 1e-12
    np.testing.assert_allclose(res.binder_force[1:], expected, rtol=1e-12)


# --- relaxation, creep ------------------------------------------------------------------------
def test_relaxation_at_fixed_penetration_tends_to_the_long_time_share():
    h0 = 0.8e-3
    t = np.concatenate([np.linspace(0, 1e-3, 11), np.linspace(2e-3, 40.0, 4000)])
    h = np.minimum(t / 1e-3, 1.0) * h0
    res = simulate_contact(law(), t, h, stone_radii=(R_I, R_J))
    c = 8 / 3 * math.sqrt(R0B)
    g_inf = G0 * (1 - sum(ALPHAS))
    # after 40 s = 83 tau_2 every branch has relaxed to e^-83: only G_inf u remains (roundoff)
    assert res.normal_force[-1] == pytest.approx(c * g_inf * h0**1.5, rel=1e-10)
    # just after the 1 ms ramp the force is close to the instantaneous value (tau_1 = 16.6 ms)
    assert res.normal_force[10] > 0.9 * c * G0 * h0**1.5


def test_creep_under_constant_load_follows_the_compliance():
    # §11.3, SLS binder: h(t) = [F0 J(t) / (C sqrt R0b)]^{2/3},
    # J = 1/Ginf - (1/Ginf - 1/G0) exp(-t / tau_r), tau_r = tau G0 / Ginf.
    g0, a, tau = 1e6, 0.6, 0.02
    b = Binder(g0, (a,), (tau,))
    ginf = g0 * (1 - a)
    f0 = 0.3
    # the load is applied within the first 10 ns (a step), then held
    t = np.concatenate([[0.0], 1e-8 + np.linspace(0, 0.5, 2001)])
    res = simulate_contact_under_load(law(binder=b), t, np.full_like(t, f0), stone_radii=(R_I, R_J))
    j = 1 / ginf - (1 / ginf - 1 / g0) * np.exp(-t / (tau * g0 / ginf))
    h_ref = (f0 * j / (8 / 3 * math.sqrt(R0B))) ** (2 / 3)
    assert h_ref.max() < 2 * T_FILM  # binder-only regime throughout
    # u(t) ~ J(t) is smooth after the step: the recursion's O(dt^2) error, (dt/tau_r)^2 ~ 3e-5
    np.testing.assert_allclose(res.penetration[1:], h_ref[1:], rtol=1e-4)
    assert res.penetration[-1] == pytest.approx((f0 / (8 / 3 * math.sqrt(R0B) * ginf)) ** (2 / 3),
                                                rel=1e-3)


# --- stones ------------------------------------------------------------------------------------
@pytest.mark.parametrize("wall", [False, True])
def test_hertz_regime(backend, wall):
    radii = (R_I, None) if wall else (R_I, R_J)
    gap = T_FILM if wall else 2 * T_FILM
    r_s = R_I if wall else R0S
    t = np.linspace(0, 0.1, 201)
    h = gap + 20e-6 * t / 0.1
    res = simulate_contact(law(), t, h, stone_radii=radii, wall=wall, backend=backend)
    ref = hertz(STONE.youngs_modulus, STONE.poisson_ratio, r_s, h - gap, wall=wall)
    # the stone force is a function of h alone: equal up to roundoff
    np.testing.assert_allclose(res.stone_force[1:], ref[1:], rtol=1e-12, atol=1e-12)
    assert res.stones_touching[1:].all()
    # the binder force stays active after the stones touch (Eq 6)
    assert np.all(res.binder_force[1:] > 0)


def test_force_is_continuous_where_the_stones_touch():
    # At h = 2t the Hertz term enters at zero force and zero stiffness (§10.4): the jump
    # across the first touching step is only the Hertz force at delta < v dt, which vanishes
    # like dt^{3/2}; the binder part is unaffected by the stones.
    jumps = []
    for n in (20_001, 40_001):
        t = np.linspace(0, 1.0, n)
        h = 1.2 * 2 * T_FILM * t
        res = simulate_contact(law(), t, h, stone_radii=(R_I, R_J))
        k = int(np.argmax(res.stones_touching))
        step_binder = res.binder_force[k] - res.binder_force[k - 1]
        jump = res.normal_force[k] - res.normal_force[k - 1] - step_binder
        bound = hertz(STONE.youngs_modulus, STONE.poisson_ratio, R0S, h[k] - h[k - 1])
        assert 0.0 < jump <= bound
        jumps.append(bound)
    assert jumps[0] / jumps[1] == pytest.approx(2**1.5, rel=1e-3)   # halving dt: (1/2)^{3/2}


def test_zero_film_recovers_pure_hertz():
    t = np.linspace(0, 0.1, 101)
    h = 30e-6 * t / 0.1
    pure = hertz(STONE.youngs_modulus, STONE.poisson_ratio, R0S, h)
    res0 = simulate_contact(law(film_thickness=0.0), t, h, stone_radii=(R_I, R_J))
    np.testing.assert_allclose(res0.normal_force, pure, rtol=1e-13)
    # a vanishing film: the binder adds (8/3) G sqrt(R0b) u against (4/3) E* sqrt(R0s) u, i.e. a
    # share 2 G0 / E* ~ 4e-5, and shifts delta by 2t (3e-4 relative at t = 1 nm, h = 30 um... )
    res = simulate_contact(law(film_thickness=1e-9), t, h, stone_radii=(R_I, R_J))
    np.testing.assert_allclose(res.normal_force[20:], pure[20:], rtol=5e-4)


# --- cohesion --------------------------------------------------------------------------------------
@pytest.mark.parametrize("g0, unload_rate", [(0.67e6, 0.02), (2e6, 0.02), (0.67e6, 0.2)])
@pytest.mark.parametrize("wall", [False, True])
def test_jkr_pull_off_is_independent_of_rate_and_modulus(g0, unload_rate, wall):
    w = 20.0  # J/m^2: small enough for the viscous tension to reach it before h = 0
    b = Binder(g0, (0.99, 0.01), (0.0166, 0.48)).scaled(0.43)
    c = law(binder=b, surface_energy=w)
    h0 = 0.8e-3
    # load in 10 ms, hold 0.2 s, unload at a constant rate to h = -0.1 mm
    t1, t2 = 0.01, 0.21
    t3 = t2 + (h0 + 1e-4) / unload_rate
    t = np.linspace(0, t3, 50_001)
    h = np.interp(t, [0, t1, t2, t3], [0, h0, h0, -1e-4])
    radii = (R_I, None) if wall else (R_I, R_J)
    res = simulate_contact(c, t, h, stone_radii=radii, wall=wall)
    r_b = (R_I + T_FILM) if wall else R0B
    f_c = 1.5 * math.pi * w * r_b
    assert not res.bonded[np.argmax(h < 0) - 1]          # the bond broke before separation
    k = int(np.argmax(~res.bonded))
    # the most tensile force carried is -F_c to within one step's force change
    df = np.max(np.abs(np.diff(res.binder_force[k - 5:k])))
    assert res.binder_force[:k].min() == pytest.approx(-f_c, abs=df)
    assert res.binder_force[k:].min() >= 0.0               # no tension after breaking


def test_non_adhesive_walls_never_pull():
    c = law(adhesive_walls=False, surface_energy=1e6)
    t = np.linspace(0, 1, 10_001)
    h = np.interp(t, [0, 0.01, 0.5, 0.6], [0, 0.8e-3, 0.8e-3, 0.0])
    res = simulate_contact(c, t, h, stone_radii=(R_I, None), wall=True)
    assert res.binder_force.min() == 0.0
    # the same history bonded pulls (the memory makes F_LR < 0 on fast unloading)
    res_b = simulate_contact(law(surface_energy=1e6), t, h, stone_radii=(R_I, None), wall=True)
    assert res_b.binder_force.min() < 0.0


# --- tangential ---------------------------------------------------------------------------------
def test_binder_tangential_stick_follows_the_area_law():
    h0 = 0.6e-3
    c = law()
    a2 = R0B * h0
    k_area = 4.0 * math.pi * a2 / (2 * T_FILM)  # D6: c_t G pi a^2 / (2t), c_t = 4
    # fast shear (0.1 ms << tau_1): the binder answers with G0; slow shear: with G_inf
    for duration, modulus in ((1e-4, G0), (200.0, G0 * (1 - sum(ALPHAS)))):
        t = np.concatenate([[0.0, 1e-6], 1e-6 + np.linspace(0, duration, 2001)[1:]])
        h = np.full_like(t, h0)
        h[0] = 0.0
        s = np.where(t > 1e-6, (t - 1e-6) / duration * 1e-5, 0.0)
        res = simulate_contact(c, t, h, stone_radii=(R_I, R_J), tangential=s)
        # fast: viscous relaxation during 0.1 ms costs 1 - exp(-0.1/16.6) ~ 0.3 % of G0;
        # slow: tau_2 / duration ~ 0.2 % left of the branch stress
        assert res.tangential_force[-1, 0] == pytest.approx(k_area * modulus * 1e-5, rel=5e-3)
        assert not res.stones_touching.any()


def test_stone_tangential_sticks_then_slips_at_mu_f_stone():
    tiny = Binder(1e-3, (0.5,), (1.0,))   # binder 1e-9 of the stone stiffness: stone part only
    c = law(binder=tiny)
    delta = 10e-6
    h0 = 2 * T_FILM + delta
    t = np.linspace(0, 1, 2001)
    h = np.full_like(t, h0)
    s = 2e-5 * t        # 20 um of tangential travel
    res = simulate_contact(c, t, h, stone_radii=(R_I, R_J), tangential=s)
    g = STONE.shear_modulus
    g_star = g / (2 * (2 - STONE.poisson_ratio))
    k_ts = 8 * g_star * math.sqrt(R0S * delta)
    f_s = hertz(STONE.youngs_modulus, STONE.poisson_ratio, R0S, delta)
    mu_f = 0.7 * f_s
    tmag = res.tangential_magnitude
    # the spring's stiffness is taken at the step's mid-point overlap: in the first step the
    # overlap jumps from 0 to h0, its mid-point (h0/2) is below the gap, so the stone spring
    # starts with the second step (the increment from s[1])
    expected = k_ts * (s - s[1])
    stick = (expected < 0.5 * mu_f) & (np.arange(t.size) >= 1)
    np.testing.assert_allclose(tmag[stick], expected[stick], rtol=1e-9, atol=1e-12)
    assert tmag[-1] == pytest.approx(mu_f, rel=1e-9)   # slip: rescaled exactly to the cap
    assert tmag.max() <= mu_f * (1 + 1e-9)


def test_frame_rotation_keeps_the_tangential_force():
    # hold h and s, rotate the contact frame by 90 degrees about y in 1000 steps:
    # the stored force rotates with it, |T| is unchanged and T stays perpendicular to n.
    c = law()
    n = 1001
    t = np.linspace(0, 1e-3, n)
    h = np.full(n, 0.6e-3)
    ang = np.where(np.arange(n) < 11, 0.0, (np.arange(n) - 10) / (n - 11) * math.pi / 2)
    normals = np.stack([np.sin(ang), np.zeros(n), np.cos(ang)], axis=1)
    # s grows along e_x during the first 10 steps (frame fixed), then is held: ds = 0
    s = np.minimum(np.arange(n), 10) / 10 * 1e-6
    tiny = Binder(1e6, (0.01,), (1e9,))  # nearly elastic binder, so |T| is constant while held
    res = simulate_contact(law(binder=tiny), t, h, stone_radii=(R_I, R_J), tangential=s,
                           normals=normals)
    tf = res.tangential_force
    mag = np.linalg.norm(tf, axis=1)
    np.testing.assert_allclose(mag[10:], mag[10], rtol=1e-10)   # tau = 1e9 s: no relaxation
    np.testing.assert_allclose(np.sum(tf * normals, axis=1)[10:], 0.0, atol=1e-12 * mag[10])
    np.testing.assert_allclose(tf[-1] / mag[-1], [0.0, 0.0, -1.0], atol=1e-12)
    del c


# --- hard cases --------------------------------------------------------------------------------------
def test_crossing_two_films_inside_one_step():
    t = np.array([0.0, 1e-3, 2e-3])
    h = np.array([0.0, 0.9e-3, 1.05e-3])   # 2t = 1 mm is crossed inside the second step
    res = simulate_contact(law(), t, h, stone_radii=(R_I, R_J), tangential=np.zeros(3))
    assert res.stones_touching.tolist() == [False, False, True]
    assert res.stone_force[-1] == pytest.approx(
        hertz(STONE.youngs_modulus, STONE.poisson_ratio, R0S, 0.05e-3), rel=1e-13)
    assert np.all(res.tangential_force == 0.0)


def test_jump_from_zero_to_beyond_two_films_in_one_step():
    # one step of length dt from h = 0 to h1 > 2t is the exact response to a linear ramp of u:
    # F_binder = C sqrt(R0b) (G_inf + sum G_i phi_i) u1, phi_i = (1 - exp(-dt/tau_i)) / (dt/tau_i)
    dt, h1 = 1e-3, 1.2e-3
    res = simulate_contact(law(), np.array([0.0, dt]), np.array([0.0, h1]), stone_radii=(R_I, R_J))
    x = dt / np.array(TAUS)
    phi = (1 - np.exp(-x)) / x
    gi = G0 * np.array(ALPHAS)
    fb = 8 / 3 * math.sqrt(R0B) * (G0 * (1 - sum(ALPHAS)) + np.dot(gi, phi)) * h1**1.5
    assert res.binder_force[-1] == pytest.approx(fb, rel=1e-13)
    assert res.stone_force[-1] == pytest.approx(
        hertz(STONE.youngs_modulus, STONE.poisson_ratio, R0S, h1 - 2 * T_FILM), rel=1e-13)


def test_separation_while_bonded_resets_the_contact_with_film_stretch_zero():
    # film_stretch = 0 is D4's reset (the option D19 replaced): the tension drops at h = 0
    t = np.linspace(0, 0.2, 2001)
    h = np.interp(t, [0, 0.01, 0.05, 0.052, 0.06, 0.07], [0, 0.8e-3, 0.8e-3, -1e-5, -1e-5, 0.5e-3])
    unscaled = Binder(0.67e6, (0.99, 0.01), (0.0166, 0.48))   # G_inf = 0: relaxed memory pulls
    c = law(binder=unscaled, surface_energy=1e6, film_stretch=0.0)  # the bond holds
    res = simulate_contact(c, t, h, stone_radii=(R_I, R_J))
    k_sep = int(np.argmax((h <= 0) & (t > 0.01)))
    assert res.bonded[k_sep - 1] and res.binder_force[k_sep - 1] < 0   # in tension, bonded
    assert res.normal_force[k_sep] == 0.0 and res.bonded[k_sep]
    # the second contact starts from a virgin state: same force as a fresh contact
    k_back = int(np.argmax((h > 0) & (np.arange(h.size) > k_sep)))
    fresh = simulate_contact(c, t[k_back - 1:] - t[k_back - 1], h[k_back - 1:], stone_radii=(R_I, R_J))
    np.testing.assert_allclose(res.normal_force[k_back - 1:], fresh.normal_force, rtol=1e-12)


# --- D19: the end of a bonded contact, a neck without a force jump ---------------------------------
UNSCALED = Binder(0.67e6, (0.99, 0.01), (0.0166, 0.48))      # G_inf = 0: the memory pulls


def _neck_path(n=4000, stretch=1.0):
    """u = h^{3/2} piecewise linear in time (the recursion is then exact): up to u1 in 10 ms,
    down to 0 in 2 ms (fast: tension), then h linear from 0 to -1.5 h_s in 20 ms."""
    h_s = stretch * T_FILM
    u1 = (0.8e-3) ** 1.5
    t = np.linspace(0.0, 0.032, n + 1)
    u = np.interp(t, [0.0, 0.010, 0.012], [0.0, u1, 0.0])
    h = np.where(t <= 0.012, u ** (2.0 / 3.0), -1.5 * h_s * (t - 0.012) / 0.020)
    return t, h, h_s, [(0.0, 0.010, u1 / 0.010), (0.010, 0.012, -u1 / 0.002)]


def _lee_radok_closed_form(t, pieces, binder, prefactor, r_b):
    """F_LR(t) = C sqrt(R0b) integral G(t - s) du/ds ds for u linear on each piece (a, b, rate):
    integral_a^b G(t - s) ds = G_inf (b - a) + sum G_i tau_i (exp(-(t-b)/tau_i) - exp(-(t-a)/tau_i))."""
    t = np.asarray(t, dtype=float)
    out = np.zeros_like(t)
    for a, b, rate in pieces:
        lo, hi = np.minimum(t, a), np.minimum(t, b)
        part = binder.long_time_modulus * (hi - lo)
        for gi, tau in zip(binder.branch_moduli, binder.taus, strict=True):
            part = part + gi * tau * (np.exp(-(t - hi) / tau) - np.exp(-(t - lo) / tau))
        out += rate * part
    return prefactor * math.sqrt(r_b) * out


def test_a_bonded_film_that_parts_stretches_into_a_neck_that_follows_the_closed_form(backend):
    # D19: for -h_s < h <= 0 the recursion relaxes the tension at u = 0 and F = (1 + h/h_s) F_LR.
    # Reference: the hereditary integral in closed form for the piecewise-linear u of the path;
    # the recursion is exact there, so only round-off is left (1e-9 of the peak force)
    c = law(binder=UNSCALED, surface_energy=1e6)     # the bond holds (JKR far away)
    t, h, h_s, pieces = _neck_path()
    res = simulate_contact(c, t, h, stone_radii=(R_I, R_J), backend=backend)
    f_lr = _lee_radok_closed_form(t, pieces, UNSCALED, 8 / 3, R0B)
    neck = (h <= 0) & (h > -h_s) & (t >= 0.012)
    ref = np.where(h > 0, f_lr, np.where(neck, (1 + h / h_s) * f_lr, 0.0))
    peak = np.abs(ref).max()
    assert f_lr[np.argmax(t >= 0.012)] < -0.05 * peak             # the film parts in tension
    np.testing.assert_allclose(res.binder_force, ref, rtol=0, atol=1e-9 * peak)
    assert np.all(res.bonded)                                      # no break: the neck ended it


def test_the_neck_has_no_force_jump_where_the_reset_had_one():
    # the largest change of force over one step around the parting (h = 0): with the neck it is
    # the path's own rate (~ the loading steps'), with the reset (film_stretch = 0) it is the
    # whole tension at h = 0 in one step
    t, h, h_s, pieces = _neck_path()
    around = (t > 0.0115) & (t < 0.0125)
    jumps = {}
    for stretch in (1.0, 0.0):
        res = simulate_contact(law(binder=UNSCALED, surface_energy=1e6, film_stretch=stretch), t, h,
                               stone_radii=(R_I, R_J))
        jumps[stretch] = np.abs(np.diff(res.normal_force))[around[1:]].max()
    f_part = abs(_lee_radok_closed_form(np.array([0.012]), pieces, UNSCALED, 8 / 3, R0B)[0])
    assert jumps[0.0] == pytest.approx(f_part, rel=0.02)           # the reset: one jump of F(0)
    assert jumps[1.0] < 0.02 * f_part                              # the neck: the rate alone


def test_the_neck_takes_its_work_from_the_separating_bodies_and_then_resets():
    # the energy balance through the contact's end: the work done on the contact along the neck
    # (int F dh > 0: tension while separating) equals the closed form's, to the trapezoid error of
    # the sampled path (O(dt^2) of a smooth integrand, 1e-4 here); after h = -h_s nothing is left:
    # zero force, fresh state, and a later contact starts as a fresh one
    c = law(binder=UNSCALED, surface_energy=1e6)
    t, h, h_s, pieces = _neck_path()
    res = simulate_contact(c, t, h, stone_radii=(R_I, R_J))
    neck = (t >= 0.012) & (h > -h_s)
    f_ref = (1 + h / h_s) * _lee_radok_closed_form(t, pieces, UNSCALED, 8 / 3, R0B)
    k = np.flatnonzero(neck)
    w_ref = np.trapezoid(f_ref[k], h[k])
    w = res.work[k[-1]] - res.work[k[0]]
    assert w > 0 and w == pytest.approx(w_ref, rel=1e-4)
    assert np.all(res.normal_force[h <= -h_s] == 0.0)
    # back into contact after the neck ended: the same forces as a fresh contact
    t2 = np.concatenate([t, t[-1] + np.linspace(1e-4, 0.01, 100)])
    h2 = np.concatenate([h, np.linspace(-1.4 * h_s, 0.4e-3, 100)])
    again = simulate_contact(c, t2, h2, stone_radii=(R_I, R_J))
    k0 = t.size - 1
    fresh = simulate_contact(c, t2[k0:] - t2[k0], h2[k0:], stone_radii=(R_I, R_J))
    np.testing.assert_allclose(again.normal_force[k0:], fresh.normal_force, rtol=1e-12, atol=0)


def test_a_neck_that_comes_back_into_contact_keeps_its_memory():
    # u = 0 through the neck: re-entering contact continues the same hereditary integral (the
    # closed form with the pieces so far), no reset
    c = law(binder=UNSCALED, surface_energy=1e6)
    h_s = T_FILM
    u1 = (0.8e-3) ** 1.5
    t = np.linspace(0.0, 0.024, 2401)
    # up, down to u = 0 at 12 ms, neck to -0.5 h_s and back to 0 by 16 ms, then u up again
    u = np.interp(t, [0.0, 0.010, 0.012, 0.016, 0.024], [0.0, u1, 0.0, 0.0, 0.5 * u1])
    h = np.where((t > 0.012) & (t < 0.016), -0.5 * h_s * (1 - np.abs(t - 0.014) / 0.002),
                 u ** (2.0 / 3.0))
    res = simulate_contact(c, t, h, stone_radii=(R_I, R_J))
    pieces = [(0.0, 0.010, u1 / 0.010), (0.010, 0.012, -u1 / 0.002), (0.016, 0.024, 0.5 * u1 / 0.008)]
    f_lr = _lee_radok_closed_form(t, pieces, UNSCALED, 8 / 3, R0B)
    ref = np.where(h > 0, f_lr, (1 + h / h_s) * f_lr)
    np.testing.assert_allclose(res.binder_force, ref, rtol=0, atol=1e-9 * np.abs(ref).max())


def test_the_neck_breaks_by_jkr_when_its_tension_exceeds_the_pull_off_force():
    # a weak bond: the tension at parting is beyond F_c, so the bond breaks (D4) and the neck
    # never forms -- the force is max(F_LR, 0) while h > 0 and zero after
    t, h, h_s, pieces = _neck_path()
    f_part = abs(_lee_radok_closed_form(np.array([0.012]), pieces, UNSCALED, 8 / 3, R0B)[0])
    w = 0.5 * f_part / (1.5 * math.pi * R0B)           # F_c = half the tension at parting
    res = simulate_contact(law(binder=UNSCALED, surface_energy=w), t, h, stone_radii=(R_I, R_J))
    broke = np.flatnonzero(~res.bonded)
    assert broke.size and t[broke[0]] < 0.012                 # it broke before the parting
    assert np.all(res.normal_force[broke[0]:] >= 0.0)


def test_very_large_steps_stay_bounded():
    # dt = 1000 tau_2: the recursion is unconditionally stable; a monotone loading gives a force
    # between the long-time and the instantaneous elastic responses at every step.
    t = np.linspace(0, 5000.0, 11)
    h = 0.9e-3 * t / t[-1]
    res = simulate_contact(law(), t, h, stone_radii=(R_I, R_J))
    c = 8 / 3 * math.sqrt(R0B) * h**1.5
    assert np.all(np.isfinite(res.normal_force))
    assert np.all(res.normal_force >= c * G0 * (1 - sum(ALPHAS)) * (1 - 1e-12))
    assert np.all(res.normal_force <= c * G0 * (1 + 1e-12))


def test_energy_elastic_cycle_returns_the_work_and_a_viscous_cycle_dissipates():
    elastic = Binder(1e6, (0.0,), (1.0,))
    t = np.linspace(0, 1, 20_001)
    h = np.interp(t, [0, 0.5, 1.0], [0, 1.05e-3, 0.0])
    res = simulate_contact(law(binder=elastic), t, h, stone_radii=(R_I, R_J))
    peak = res.work.max()
    # trapezoidal work of a conservative force over a closed path: O(dh^2) ~ 1e-6 of the peak
    assert abs(res.dissipated_energy) < 1e-5 * peak
    # a fast binder-only cycle (50 ms ~ 3 tau_1) ending out of contact: all work is dissipated,
    # and it is a large share of the peak work
    t = np.linspace(0, 0.05, 20_001)
    h = np.interp(t, [0, 0.025, 0.05], [0, 0.9e-3, 0.0])
    res_v = simulate_contact(law(), t, h, stone_radii=(R_I, R_J))
    assert res_v.dissipated_energy == res_v.work[-1]
    assert res_v.dissipated_energy > 0.1 * res_v.work.max()


# --- bad input ----------------------------------------------------------------------------------------
def test_law_rejects_bad_input():
    with pytest.raises(ValueError, match="film_thickness"):
        law(film_thickness=-1e-4)
    with pytest.raises(ValueError, match="friction"):
        law(friction=-0.1)
    with pytest.raises(ValueError, match="binder_tangential"):
        law(binder_tangential="spring")
    with pytest.raises(ValueError, match="surface_energy"):
        law(surface_energy=float("inf"))


@pytest.mark.parametrize("kwargs, name", [
    ({"penetration": np.array([0.0, np.nan, 1e-4])}, "penetration"),
    ({"penetration": np.array([0.0, np.inf, 1e-4])}, "penetration"),
    ({"times": np.array([0.0, 2.0, 1.0])}, "times"),
    ({"penetration": np.zeros(4)}, "penetration"),
    ({"tangential": np.zeros(5)}, "tangential"),
    ({"tangential": np.ones((3, 2))}, "tangential"),
    ({"stone_radii": (-1e-3, 1e-3)}, r"stone_radii\[0\]"),
    ({"stone_radii": (1e-3, None)}, r"stone_radii\[1\]"),
])
def test_simulate_contact_rejects_bad_histories(kwargs, name):
    args = {"times": np.array([0.0, 1.0, 2.0]), "penetration": np.array([0.0, 1e-4, 2e-4]),
            "stone_radii": (R_I, R_J)}
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        simulate_contact(law(), args.pop("times"), args.pop("penetration"), **args)
