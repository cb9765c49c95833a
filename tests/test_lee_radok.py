"""The three evaluations of the hereditary integral and the closed form."""

import numpy as np
import pytest
from refs import lee_radok_constant_rate
from scipy.integrate import quad

from dem_asphalt.contacts import lee_radok as lr
from dem_asphalt.materials import Binder

B = Binder(1e6, (0.6, 0.3), (0.02, 0.5))


def test_closed_form_matches_direct_integration():
    # independent: adaptive quadrature of integral_0^t G(t - s) (3/2) v^{3/2} s^{1/2} ds
    rate = 1e-3
    for t in (0.003, 0.05, 1.0):
        val, _ = quad(lambda s, t=t: B.relaxation_modulus(t - s) * 1.5 * rate**1.5 * np.sqrt(s), 0, t,
                      epsabs=0, epsrel=1e-13, limit=200)
        assert lr.constant_rate_response(t, rate, B) == pytest.approx(val, rel=1e-10)
        assert lee_radok_constant_rate(t, rate, 1e6, B.alphas, B.taus) == pytest.approx(val, rel=1e-10)


@pytest.mark.parametrize("scheme, order", [(lr.prony_recursion, 2.0), (lr.hereditary_quadrature, 2.0),
                                           (lr.maxwell_explicit_euler, 1.0)])
def test_schemes_converge_at_their_order(scheme, order):
    rate, t_end = 1e-3, 0.2
    ref = lee_radok_constant_rate(t_end, rate, 1e6, B.alphas, B.taus)
    errs = []
    for n in (100, 200, 400):
        t = np.linspace(0, t_end, n + 1)
        errs.append(abs(scheme(t, (rate * t) ** 1.5, B)[-1] - ref) / ref)
    observed = np.log2(errs[0] / errs[1]), np.log2(errs[1] / errs[2])
    # asymptotic order within 0.25 at these resolutions (dt = tau_1/10 ... tau_1/40)
    assert all(abs(p - order) < 0.25 for p in observed), observed


def test_explicit_euler_blows_up_beyond_two_tau_and_the_recursion_does_not():
    t = np.linspace(0, 2.0, 41)           # dt = 0.05 s = 2.5 tau_1
    u = (1e-3 * t) ** 1.5
    # amplification |1 - dt/tau_1| = 1.5 per step: the error grows geometrically
    euler = lr.maxwell_explicit_euler(t, u, B)
    assert np.abs(euler).max() > 1e3 * B.shear_modulus_0 * u.max()
    rec = lr.prony_recursion(t, u, B)
    assert np.all(np.isfinite(rec))
    assert np.all(rec <= B.shear_modulus_0 * u + 1e-30)


def test_bad_input():
    with pytest.raises(ValueError, match="times"):
        lr.prony_recursion([0.0, 0.0, 1.0], [0.0, 1.0, 2.0], B)
    with pytest.raises(ValueError, match="u"):
        lr.prony_recursion([0.0, 1.0], [0.0, np.nan], B)
