"""The confined film (D20, beyond the paper): the thin-layer force of a bonded incompressible film
against its closed forms, its limits, and in the engine (docs/physics.md §2.7)."""

import math

import numpy as np
import pytest
from refs import lee_radok_constant_rate, series, thin_layer_constant_rate
from scipy.integrate import quad

from dem_asphalt.contacts import BinderFilmContact, simulate_contact
from dem_asphalt.engine import ParticleState, PlaneWall, Simulation
from dem_asphalt.materials import Binder, Stone

# parameters of these tests' own (not the package's defaults)
R_I, R_J = 3.2e-3, 5.1e-3
BINDER = Binder(0.9e6, (0.97, 0.02), (0.021, 0.35)).scaled(0.5)
G0, ALPHAS, TAUS = BINDER.shear_modulus_0, BINDER.alphas, BINDER.taus
ELASTIC = Binder(0.8e6, (0.0,), (1.0,))


def law(t_film, binder=BINDER, **kw):
    return BinderFilmContact(Stone(), binder, t_film, film_law="confined", **kw)


def thin_force(g, r_b, h, layer):
    """§10.5: a sphere of radius R pressed by h into a bonded incompressible layer of thickness
    t_L: p = (12 G / t_L^3)(a^2 - r^2)^2 / (32 R), a^2 = 4 R h, F = int p 2 pi r dr."""
    a2 = 4 * r_b * h
    p = lambda r: 12 * g / layer**3 * (a2 - r * r) ** 2 / (32 * r_b)     # noqa: E731
    return quad(lambda r: p(r) * 2 * math.pi * r, 0.0, math.sqrt(a2))[0]


@pytest.mark.parametrize("wall", [False, True])
def test_elastic_film_force_is_lee_radok_plus_the_thin_layer_pressure(backend, wall):
    t_film = 0.05e-3
    r_b = R_I + t_film if wall else series(R_I + t_film, R_J + t_film)
    layer = t_film if wall else 2 * t_film
    # a = sqrt(4 R0b h) = 5 t_L at the end of the ramp: far into the thin-layer regime
    h_end = 25 * layer**2 / (4 * r_b)
    assert h_end < (t_film if wall else 2 * t_film)          # before the stones touch
    t = np.linspace(0, 1, 201)
    res = simulate_contact(law(t_film, ELASTIC), t, h_end * t, stone_radii=(R_I, None if wall else R_J),
                           wall=wall, backend=backend)
    c = 16 / 3 if wall else 8 / 3
    f_lr = c * math.sqrt(r_b) * 0.8e6 * h_end**1.5
    f_thin = thin_force(0.8e6, r_b, h_end, layer)
    # elastic binder: the recursion is exact, quad to 1e-12
    assert res.normal_force[-1] == pytest.approx(f_lr + f_thin, rel=1e-10)
    # where a >> t_L the thin layer carries almost all of it: F_LR / F_thin = 8 / (375 pi) = 0.7 %
    # (pair), 16 / (375 pi) = 1.4 % (wall) at a = 5 t_L
    assert res.normal_force[-1] / f_thin - 1 == pytest.approx(f_lr / f_thin, rel=1e-9)
    assert f_lr / f_thin < 0.015


def test_thick_film_recovers_the_half_space_law():
    # a = sqrt(4 R0b h) = 0.07 t_L: the elastic thin-layer share (3 pi / 8)(R0b h)^{3/2} / t^3 is 4e-4
    t_film = 1e-3
    r_b = series(R_I + t_film, R_J + t_film)
    t = np.linspace(0, 0.2, 401)
    h = 2e-6 * t / 0.2
    conf = simulate_contact(law(t_film), t, h, stone_radii=(R_I, R_J))
    half = simulate_contact(BinderFilmContact(Stone(), BINDER, t_film), t, h, stone_radii=(R_I, R_J))
    share = 3 * math.pi / 8 * (r_b * h[-1]) ** 1.5 / t_film**3
    assert share < 5e-4
    rel = conf.normal_force[1:] / half.normal_force[1:] - 1
    assert np.all(rel >= 0) and rel.max() <= 1.5 * share


def _ramp_error(dt, backend="cython", rate=1.5e-3, t_end=0.4, t_film=0.4e-3):
    n = int(round(t_end / dt))
    t = np.linspace(0.0, t_end, n + 1)
    res = simulate_contact(law(t_film), t, rate * t, stone_radii=(R_I, R_J), backend=backend)
    r_b = series(R_I + t_film, R_J + t_film)
    c_t = 8 * math.pi / (2 * t_film) ** 3
    ref = (8 / 3 * math.sqrt(r_b) * lee_radok_constant_rate(t_end, rate, G0, ALPHAS, TAUS)
           + c_t * r_b**2 * thin_layer_constant_rate(t_end, rate, G0, ALPHAS, TAUS))
    assert rate * t_end < 2 * t_film                         # films only
    return abs(res.normal_force[-1] - ref) / ref


def test_the_closed_form_of_the_ramp_is_the_hereditary_integral():
    # the reference itself, against quadrature of int G(t - s) 3 v^3 s^2 ds
    v, t_end = 1.5e-3, 0.3
    def g(s):
        return G0 * (1 - sum(ALPHAS)) + sum(a * G0 * math.exp(-s / tau)
                                            for a, tau in zip(ALPHAS, TAUS, strict=True))
    num = quad(lambda s: g(t_end - s) * 3 * v**3 * s**2, 0, t_end, limit=200)[0]
    assert thin_layer_constant_rate(t_end, v, G0, ALPHAS, TAUS) == pytest.approx(num, rel=1e-10)


def test_viscoelastic_ramp_matches_the_closed_form(backend):
    # the recursion is exact for piecewise-linear u3 = h^3; its error is the curvature of u3
    # within a step, O(dt^2) (as for Lee-Radok): 2.4e-8 seen at dt = 1e-4 s, 2.4e-6 at 1e-3 s
    assert _ramp_error(1e-4, backend) <= 1e-6


def test_viscoelastic_ramp_converges_at_second_order():
    dts = np.array([4e-3, 2e-3, 1e-3, 5e-4])
    errs = np.array([_ramp_error(dt) for dt in dts])
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all(np.abs(orders - 2.0) <= 0.1), orders


def test_relaxed_confined_film_holds_the_long_time_share():
    # held at h: F -> (8/3) sqrt(R0b) G_inf h^{3/2} + C_t R0b^2 G_inf h^3 (every branch relaxed)
    t_film = 0.3e-3
    r_b = series(R_I + t_film, R_J + t_film)
    h0 = 0.4e-3
    t = np.concatenate([np.linspace(0, 0.01, 101), np.linspace(0.02, 20, 1000)])
    res = simulate_contact(law(t_film), t, np.minimum(t / 0.01, 1.0) * h0, stone_radii=(R_I, R_J))
    ginf = G0 * (1 - sum(ALPHAS))
    ref = 8 / 3 * math.sqrt(r_b) * ginf * h0**1.5 + math.pi / t_film**3 * r_b**2 * ginf * h0**3
    # 20 s = 57 tau_2: exp(-57) of the branches left
    assert res.normal_force[-1] == pytest.approx(ref, rel=1e-9)


def test_elastic_cycle_of_the_confined_film_returns_its_work():
    t = np.linspace(0, 1, 20_001)
    h = np.interp(t, [0, 0.5, 1.0], [0, 0.9e-3, 0.0])
    res = simulate_contact(law(0.5e-3, ELASTIC), t, h, stone_radii=(R_I, R_J))
    # trapezoidal work of a conservative force over a closed path: O(dh^2) of the peak
    assert abs(res.dissipated_energy) < 1e-5 * res.work.max()


def test_the_engine_pair_force_equals_the_single_contact_driver():
    t_film = 0.5e-3
    lw = law(t_film, surface_energy=20.0)
    x = np.array([[0.0, 0, 0], [R_I + R_J + 2 * t_film + 2e-5, 0, 0]])
    st = ParticleState.from_stones(x, np.array([R_I, R_J]), t_film, density=2650, mass_scaling=1e12,
                                   v=np.array([[5e-3, 0, 0], [-5e-3, 0, 0]]))
    sim = Simulation(st, lw, dt=2e-5, gravity=(0, 0, 0), skin=2e-3)
    rec = sim.run(steps=11_000, record_every=1, progress=False, recorders={
        "h": lambda s: s.pair_overlaps()[0] if s.pairs.shape[0] else -1.0,
        "f": lambda s: s.contacts["forces"][0, 0] if s.pairs.shape[0] else 0.0})
    assert rec["h"].max() > 2 * t_film                       # through the films into stone contact
    assert sim.contacts["q"].shape[1] == 2 * BINDER.n_branches
    ref = simulate_contact(lw, rec["time"], rec["h"], stone_radii=(R_I, R_J))
    np.testing.assert_allclose(rec["f"], ref.normal_force, rtol=1e-9, atol=1e-12)


def test_a_stone_on_a_confined_film_settles_where_the_relaxed_film_carries_its_weight():
    r, t_film = 4e-3, 0.5e-3
    lw = law(t_film, surface_energy=20.0)
    st = ParticleState.from_stones(np.array([[0, 0, r + t_film - 1e-5]]), np.array([r]), t_film,
                                   density=2650)
    sim = Simulation(st, lw, dt=5e-6, walls=[PlaneWall()], gravity=(0, 0, -9.81))
    sim.advance(200_000)                                     # 1 s
    weight = st.mass[0] * 9.81
    ginf = G0 * (1 - sum(ALPHAS))
    # wall: (16/3) sqrt(r + t) G_inf h^{3/2} + 8 pi (r + t)^2 G_inf h^3 / t^3 = m g
    from scipy.optimize import brentq
    f = lambda h: (16 / 3 * math.sqrt(r + t_film) * ginf * h**1.5              # noqa: E731
                   + 8 * math.pi * (r + t_film) ** 2 * ginf * h**3 / t_film**3 - weight)
    h_eq = brentq(f, 1e-12, t_film)
    assert st.radius[0] - st.x[0, 2] == pytest.approx(h_eq, rel=5e-3)   # residual oscillation


def test_confined_film_makes_the_critical_step_no_longer():
    stones = np.array([3e-3, 5e-3])
    st = ParticleState.from_stones(np.array([[0, 0, 0], [1, 0, 0]]), stones, 0.5e-3, density=2650)
    glassy = Binder(2e9, (0.5,), (1.0,))           # a film stiffer than the stones' Hertz contact
    half = BinderFilmContact(Stone(), glassy, 0.5e-3).critical_time_step(st)
    conf = law(0.5e-3, glassy).critical_time_step(st)
    # the film's normal spring grows by 3 C_t R0b^2 G0 h^2 (h = 2t + 1 % of r): the step shrinks
    assert conf["normal"] < half["normal"] and conf["tangential"] == half["tangential"]


def test_film_law_is_checked():
    with pytest.raises(ValueError, match="film_law"):
        BinderFilmContact(Stone(), BINDER, 1e-4, film_law="squeezed")
    # no film, nothing to confine: the law is plain Hertz (no thin-layer states)
    bare = BinderFilmContact(Stone(), BINDER, 0.0, film_law="confined")
    assert bare.new_history(3).q.shape == (3, BINDER.n_branches)


@pytest.mark.parametrize("wall", [False, True])
def test_compiled_twin_follows_the_numpy_reference_through_a_cycle_and_a_neck(wall):
    # load into stone contact, shear, unload fast into the neck (D19) and out: every branch of
    # the confined law (its u3 recursion in the neck too), both twins to round-off
    t_film = 0.4e-3
    t = np.linspace(0, 0.3, 3001)
    h_max = 0.3e-3 if wall else 0.85e-3    # pair: past the stones' gap 2t; wall: the film only (at t its
    # pulled-off tension would break the bond before the neck)
    h = np.interp(t, [0, 0.1, 0.15, 0.16, 0.3], [0, h_max, h_max, -0.5e-3, -0.5e-3])
    s = np.stack([2e-5 * np.sin(30 * t), 1e-5 * t, 0 * t], axis=1)
    lw = law(t_film)                  # the default w: the bond holds the neck's tension
    radii = (R_I, None) if wall else (R_I, R_J)
    a = simulate_contact(lw, t, h, stone_radii=radii, tangential=s, wall=wall, backend="cython")
    b = simulate_contact(lw, t, h, stone_radii=radii, tangential=s, wall=wall, backend="numpy")
    assert np.any(a.normal_force < 0) and np.any((h < 0) & (a.normal_force < 0))   # a neck in tension
    scale = np.abs(b.normal_force).max()
    np.testing.assert_allclose(a.normal_force, b.normal_force, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(a.tangential_force, b.tangential_force, rtol=0,
                               atol=1e-12 * np.abs(b.tangential_force).max())
