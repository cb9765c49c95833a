"""The binder-film law's equations one by one (contacts/binder_film.py), each against its own
closed form or an independent computation: what a student can call alone."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from dem_asphalt.contacts.binder_film import (
    BinderFilmContact,
    binder_shear_stiffness,
    coulomb_cap,
    hertz_stone_force,
    jkr_limit,
    lee_radok_force,
    prony_step,
    rotate_frame,
    tangential_increment,
)
from dem_asphalt.materials import Binder, Stone


def test_prony_step_is_the_hereditary_integral_of_a_linear_ramp():
    # one branch G e^{-t/tau}; u rises linearly by du over dt from a state q0: the exact
    # q(dt) = e^{-dt/tau} q0 + integral_0^dt G e^{-(dt-s)/tau} du/dt ds (quadrature to 1e-12)
    g, tau, dt, du, q0 = 2e5, 0.03, 0.01, 3e-6, 0.4
    exact = math.exp(-dt / tau) * q0 + quad(lambda s: g * math.exp(-(dt - s) / tau) * du / dt, 0, dt,
                                           epsabs=0, epsrel=1e-13)[0]
    x = dt / tau
    q = prony_step(np.array([[q0]]), np.array([1e-6]), np.array([1e-6 + du]), np.array([math.exp(-x)]),
                   np.array([-math.expm1(-x) / x]), np.array([g]))
    assert q[0, 0] == pytest.approx(exact, rel=1e-12)


def test_lee_radok_force_is_c_sqrt_r_times_the_modulus_sum():
    q = np.array([[1.0, 2.0]])
    f = lee_radok_force(8 / 3, np.array([4e-3]), 1e3, np.array([2e-6]), q)
    assert f[0] == pytest.approx(8 / 3 * math.sqrt(4e-3) * (1e3 * 2e-6 + 3.0), rel=1e-15)


def test_jkr_limit_holds_tension_to_minus_fc_then_breaks_and_only_pushes():
    f_lr = np.array([-0.5, -1.5, -1.5, 2.0])
    bonded = np.array([1, 1, 0, 0], dtype=np.uint8)
    f_b, b = jkr_limit(f_lr, bonded, np.full(4, 1.0))
    np.testing.assert_array_equal(b, [1, 0, 0, 0])          # the second bond breaks at < -F_c
    np.testing.assert_array_equal(f_b, [-0.5, 0.0, 0.0, 2.0])


def test_hertz_stone_force_is_eq4_and_zero_before_contact():
    e_star, r_s = 37.85e9, 1.5e-3
    delta = np.array([-1e-6, 0.0, 2e-6])
    f = hertz_stone_force(delta, r_s, e_star)
    assert f[0] == 0.0 and f[1] == 0.0
    assert f[2] == pytest.approx(4 / 3 * e_star * math.sqrt(r_s) * 2e-6**1.5, rel=1e-14)


def test_binder_shear_stiffness_area_and_mindlin_forms():
    t = 0.5e-3
    area = BinderFilmContact(Stone(), Binder.at_temperature(150), t)
    mindlin = BinderFilmContact(Stone(), Binder.at_temperature(150), t, binder_tangential="mindlin")
    r_b, h = np.array([2e-3]), np.array([1e-4])
    # D6: c_t pi a^2 / (2t) for a pair (t for a wall), with a^2 = R0b h; (8/3) a
    a2 = 2e-3 * 1e-4
    assert binder_shear_stiffness(area, r_b, h, False)[0] == pytest.approx(4 * math.pi * a2 / (2 * t))
    assert binder_shear_stiffness(area, r_b, h, True)[0] == pytest.approx(4 * math.pi * a2 / t)
    assert binder_shear_stiffness(mindlin, r_b, h, False)[0] == pytest.approx(8 / 3 * math.sqrt(2e-7))


def test_tangential_increment_lies_in_the_new_tangent_plane():
    rng = np.random.default_rng(1)
    n_old = np.array([[0.0, 0.0, 1.0]])
    n_new = np.array([[0.0, math.sin(0.1), math.cos(0.1)]])
    ds = rng.normal(size=(1, 3))
    dst = tangential_increment(ds, n_old, n_new)
    assert abs(float(dst[0] @ n_new[0])) < 1e-15
    # a pure normal motion along the mid-step normal carries no shear
    mid = (n_old + n_new) / np.linalg.norm(n_old + n_new)
    assert np.linalg.norm(tangential_increment(3e-6 * mid, n_old, n_new)) < 1e-20


def test_coulomb_cap_scales_onto_the_cap_and_keeps_the_direction():
    t = np.array([[3.0, 4.0, 0.0], [0.3, 0.4, 0.0]])
    out = coulomb_cap(t, np.array([1.0, 1.0]))
    np.testing.assert_allclose(out[0], [0.6, 0.8, 0.0], rtol=1e-15)   # slipping: |T| = mu F
    np.testing.assert_array_equal(out[1], t[1])                        # sticking: unchanged


def test_rotate_frame_is_a_rotation_that_takes_the_old_normal_to_the_new():
    rng = np.random.default_rng(2)
    n_old = rng.normal(size=3)
    n_old /= np.linalg.norm(n_old)
    n_new = n_old + 0.3 * rng.normal(size=3)
    n_new /= np.linalg.norm(n_new)
    np.testing.assert_allclose(rotate_frame(n_old[None], n_old[None], n_new[None])[0], n_new, atol=1e-15)
    v = rng.normal(size=(1, 3))
    assert np.linalg.norm(rotate_frame(v, n_old[None], n_new[None])) == pytest.approx(np.linalg.norm(v))
    # a vector along the rotation axis n_old x n_new is left alone
    axis = np.cross(n_old, n_new)[None]
    np.testing.assert_allclose(rotate_frame(axis, n_old[None], n_new[None]), axis, atol=1e-16)
