"""Hard cases of the engine: where an explicit DEM step breaks (PHYSICS D17-D19, issue list).

First: the critical time step from every spring of a law, each against a reference that does not
use the estimate's code (the law's own forces differentiated numerically, or the eigenvalues of
the linearised two-sphere system).
"""

import dataclasses
import math

import numpy as np
import pytest

from dem_asphalt.contacts import BinderFilmContact
from dem_asphalt.contacts.binder_film import ContactHistory
from dem_asphalt.contacts.hertz_mindlin import HertzMindlin
from dem_asphalt.engine import ParticleState, Simulation, critical_time_step, open_box
from dem_asphalt.materials import Binder, Stone

R, T = 0.5e-3, 0.05e-3


def _stones():
    # two stones of the smallest radius (the estimate's pair), far apart: only the masses matter
    x = np.array([[0.0, 0.0, 0.0], [0.01, 0.0, 0.0]])
    return ParticleState.from_stones(x, np.full(2, R), T, density=2650, mass_scaling=1)


def _instantaneous_normal_force(law, h):
    """F(h) of a fresh pair contact loaded to h in one step of 1e-12 s: the binder at G(0)."""
    hist = ContactHistory.empty(1, law.binder.n_branches, tangential=False)
    out = law.step(hist, np.array([h]), 1e-12, stone_radii=np.array([[R, R]]))
    return float(out.normal[0])


def test_a_glassy_binder_shortens_the_normal_time_step_as_its_instantaneous_stiffness_says():
    # G0 = 1 GPa (a cold binder): the film's stiffness at the stones' contact is comparable with
    # the stones' Hertz stiffness. Reference: k = dF/dh of the law's own force at h = 2t + delta
    # (central difference, relative error ~(eps/delta)^2 = 1e-6), in 2 sqrt(m*/k).
    glassy = dataclasses.replace(Binder.at_temperature(150), shear_modulus_0=1e9)
    law = BinderFilmContact(Stone(), glassy, T)
    st = _stones()
    delta = 0.01 * R
    h, eps = 2 * T + delta, 1e-3 * delta
    k = (_instantaneous_normal_force(law, h + eps) - _instantaneous_normal_force(law, h - eps)) / (2 * eps)
    m_eff = 0.5 * st.inertial_mass[0]
    est = critical_time_step(st, law)
    assert est["normal"] == pytest.approx(2 * math.sqrt(m_eff / k), rel=1e-4)
    # and it is the film that made it shorter: the same stones with a soft binder
    soft = critical_time_step(st, BinderFilmContact(Stone(), Binder.at_temperature(150), T))
    assert est["normal"] < 0.95 * soft["normal"]


def _two_sphere_tangential_omega_max(k_t, m, radius):
    """Largest angular frequency of two equal spheres (mass m, inertia 0.4 m r^2) joined at their
    contact point by a tangential spring k_t: DOFs (x1, theta1, x2, theta2) along one tangential
    direction, the spring stretched by s = x1 + r theta1 - x2 + r theta2."""
    b = np.array([1.0, radius, -1.0, radius])
    stiff = k_t * np.outer(b, b)
    mass = np.diag([m, 0.4 * m * radius**2, m, 0.4 * m * radius**2])
    return math.sqrt(np.max(np.linalg.eigvals(np.linalg.solve(mass, stiff)).real))


def test_the_tangential_time_step_is_the_stuck_pairs_fastest_mode():
    law = HertzMindlin(friction=0.5)
    st = ParticleState(np.array([[0.0, 0, 0], [0.01, 0, 0]]), np.full(2, 1e-3), density=2650)
    est = critical_time_step(st, law)
    a = math.sqrt(0.5 * 1e-3 * 0.01 * 1e-3)          # contact radius at delta = 1 % of r
    k_t = 8 * law.g_star * a
    omega = _two_sphere_tangential_omega_max(k_t, st.inertial_mass[0], 1e-3)
    assert est["tangential"] == pytest.approx(2 / omega, rel=1e-12)
    assert est["stiffness"] == min(est["normal"], est["tangential"])
    # frictionless: no tangential spring, the normal estimate alone
    assert "tangential" not in critical_time_step(st, HertzMindlin(friction=0.0))


def test_a_time_step_between_the_tangential_and_normal_limits_is_refused_naming_the_spring():
    st = ParticleState(np.array([[0.0, 0, 0], [0.01, 0, 0]]), np.full(2, 1e-3), density=2650)
    est = critical_time_step(st, HertzMindlin(friction=0.5))
    dt = 0.5 * (est["tangential"] + est["normal"])
    with pytest.raises(ValueError, match="tangential spring"):
        Simulation(st, HertzMindlin(friction=0.5), dt=dt, gravity=(0, 0, 0))
    Simulation(st, HertzMindlin(friction=0.0), dt=dt, gravity=(0, 0, 0))   # no shear spring: fine


def _weak_stone_compression(fracture_every):
    """64 binder-coated stones under a force-controlled lid; four weak stones fracture (the
    regression tier's binder run, at a chosen check interval)."""
    import regression_runs

    return regression_runs.binder_compression(fracture_every=fracture_every)


def test_fracture_is_caught_at_the_step_the_strength_is_exceeded_whatever_the_check_interval():
    # the kernel stops a call at the step in which a stone contact exceeds sigma_F R0s^2, so the
    # periodic check (planes opening and closing) no longer decides when a stone breaks: every
    # stone breaks at the same step with checks every step, every 50 (the default) or every 1000
    # (with checks only every 50 steps, the events used to land on multiples of 50, up to 49
    # steps after the peak that caused them)
    every_step = _weak_stone_compression(1).fracture_events
    assert len(every_step) == 4 and any(step % 50 for step, _ in every_step)
    for every in (50, 1000):
        assert _weak_stone_compression(every).fracture_events == every_step


def test_a_stone_over_strength_without_a_fracture_direction_does_not_stop_every_step(monkeypatch):
    # one weak stone squeezed by six walls: every stone contact far above sigma_F R0s^2, the
    # stress compressive on all sides (no fracture direction, §6.3), so it cannot fracture. The
    # kernel tests the direction itself and does not stop for it at all (it once stopped at
    # every step: one call of the kernel per step, a 1.8x slower quick gyratory); the periodic
    # check (at step 1000) finds it over strength and leaves it to the kernel's test (no recheck
    # margin: a direction may appear at the same load)
    from dem_asphalt.engine import PlaneWall
    from dem_asphalt.fracture import StoneFracture

    r, t = 1e-3, 1e-5
    law = BinderFilmContact(Stone(), Binder.at_temperature(150), t)
    half = r - 1e-6                 # each wall 1 um into the stone, through the film
    walls = [PlaneWall((0, 0, -half), (0, 0, 1)), PlaneWall((0, 0, half), (0, 0, -1)),
             PlaneWall((-half, 0, 0), (1, 0, 0)), PlaneWall((half, 0, 0), (-1, 0, 0)),
             PlaneWall((0, -half, 0), (0, 1, 0)), PlaneWall((0, half, 0), (0, -1, 0))]
    st = ParticleState.from_stones(np.zeros((1, 3)), np.array([r]), t, density=2650, mass_scaling=100)
    sim = Simulation(st, law, dt=1e-7, walls=walls, fracture=StoneFracture(), strength=np.array([1e3]),
                     fracture_every=1000)
    calls = []
    inner = BinderFilmContact.engine_advance

    def counted(self, ctx, n):
        done, status = inner(self, ctx, n)
        calls.append(status)
        return done, status

    monkeypatch.setattr(BinderFilmContact, "engine_advance", counted)
    sim.advance(1500)
    assert sim.fracture_state.count[0] == 0 and not sim.fracture_events
    assert sim.wall_rows["forces"][:, 2].max() > 100 * 1e3 * r**2    # ~2e3 x over strength
    assert 5 not in calls and 6 not in calls, calls     # no stop for it (before: every step)
    assert sim.fracture_recheck[0] == 1.0


# --- D17: the film's shear spring in series with the stones' Mindlin spring --------------------
GLASSY = dataclasses.replace(Binder.at_temperature(150), shear_modulus_0=1e9)


def _shear_step(law, hist, h, ds, dt=1e-12):
    """One step of a single pair contact along x (normal z) with shear increment ds along x."""
    out = law.step(hist, np.array([h]), dt, stone_radii=np.array([[R, R]]),
                   ds=np.array([[ds, 0.0, 0.0]]), normal=np.array([[0.0, 0.0, 1.0]]))
    return float(out.tangential[0, 0])


def test_as_the_film_vanishes_the_shear_stiffness_becomes_the_stones_mindlin_spring():
    # t = 1 pm of a glassy binder: the film alone (D6) would be ~2500x stiffer than the stones'
    # Mindlin spring 8 G* a at the film's contact radius a = sqrt(R0b h); in series the contact is
    # as stiff as the stones (reference: Mindlin's 8 G* a, 1/G* = 2 (2 - nu)/G for equal stones;
    # the series error k_M/k_film ~ 4e-4 sets the tolerance)
    t = 1e-12
    h = 1.5 * t
    stone = Stone()
    g = stone.youngs_modulus / (2 * (1 + stone.poisson_ratio))
    k_mindlin = 8 * g / (2 * (2 - stone.poisson_ratio)) * math.sqrt(0.5 * (R + t) * h)
    ds = 1e-15
    series = BinderFilmContact(stone, GLASSY, t)
    alone = BinderFilmContact(stone, GLASSY, t, shear_in_series=False)
    k = {}
    for name, law in (("series", series), ("alone", alone)):
        hist = ContactHistory.empty(1, law.binder.n_branches)
        _shear_step(law, hist, h, 0.0)        # reach h first: the next step's mid-point is h
        k[name] = _shear_step(law, hist, h, ds) / ds
    assert k["series"] == pytest.approx(k_mindlin, rel=1e-3)
    assert k["alone"] > 1000 * k_mindlin          # D6 alone grows without bound as t -> 0


def test_the_stored_film_shear_falls_with_the_film_stiffness_as_the_contact_shrinks():
    # shear a film contact, then halve its overlap with no further shear, in steps of 1e-12 s
    # (no relaxation): the stored shear follows k_film(h)/k_film(h_prev) = h/h_prev (the "area"
    # law, D6) and so goes to 0 as h -> 0, where D6 alone keeps it until the contact resets
    t = 0.05e-3
    for in_series, expect in ((True, 0.5), (False, 1.0)):
        law = BinderFilmContact(Stone(), Binder.at_temperature(150), t, shear_in_series=in_series)
        hist = ContactHistory.empty(1, law.binder.n_branches)
        h1 = 0.5 * t
        _shear_step(law, hist, h1, 0.0)
        before = _shear_step(law, hist, h1, 1e-7)
        after = _shear_step(law, hist, 0.5 * h1, 0.0)
        assert after / before == pytest.approx(expect, rel=1e-6)


# --- engine-level hard cases: each runs with bounded energy and no NaN, or stops naming why -----
def _scene_dt(state, law):
    """The scenes' choice: 0.2 of the normal estimate, never above the overall one."""
    est = critical_time_step(state, law)
    return min(0.2 * est["normal"], est["stiffness"])


def _impact(law, speed, r=2e-3, t=0.1e-3, steps=None):
    """Two equal stones meeting head-on at a closing speed, no gravity; returns the simulation
    after the rebound (or after ``steps``) and the largest stone force seen."""
    gap = 2 * (r + t) + 1e-5
    x = np.array([[0.0, 0.0, 0.0], [gap, 0.0, 0.0]])
    v = np.array([[0.5 * speed, 0.0, 0.0], [-0.5 * speed, 0.0, 0.0]])
    st = ParticleState.from_stones(x, np.full(2, r), t, density=2650, mass_scaling=1, v=v)
    sim = Simulation(st, law, dt=_scene_dt(st, law), gravity=(0, 0, 0), skin=0.5 * r)
    e0 = sim.energy()["total"]
    f_stone = 0.0
    n = steps or int(4 * (gap / speed) / sim.dt) + 2000
    for _ in range(n // 10 + 1):          # the stone contact lasts microseconds: look often
        sim.advance(10)
        if sim.contacts["forces"].shape[0]:
            f_stone = max(f_stone, float(sim.contacts["forces"][:, 2].max()))
    return sim, e0, f_stone


@pytest.mark.parametrize("speed, gain", [(1.0, 1e-6), (10.0, 5e-3)])
def test_an_impact_through_the_film_into_stone_contact_keeps_its_energy_bounded(speed, gain):
    # at 1-10 m/s the films are pierced in microseconds (the binder's Maxwell branches act as a
    # dashpot at that rate) and the stones meet: the stones' Hertz force must appear, and the
    # pair may only lose energy (films dissipate, Hertz is elastic, no damping) -- up to the
    # integration error: the scenes' step is set for an overlap of 1 % of r, a 10 m/s impact of
    # 2 mm stones reaches ~3.5 % (Hertz: (15 m* v^2 / (16 E* sqrt(R*)))^(2/5)), omega dt ~ 0.55
    # at the peak, and velocity Verlet then gains 1.2e-3 of the energy (measured); at 1 m/s
    # nothing measurable
    law = BinderFilmContact(Stone(), Binder.at_temperature(150), 0.1e-3)
    sim, e0, f_stone = _impact(law, speed)
    assert np.all(np.isfinite(sim.state.x)) and np.all(np.isfinite(sim.state.v))
    assert f_stone > 0.0                                   # the stones touched
    e1 = sim.energy()["total"]
    assert e1 <= e0 * (1 + gain)                           # no energy from nowhere
    assert np.all(sim.state.x[0, 0] < sim.state.x[1, 0])   # nobody passed through


def test_a_glassy_binder_impact_runs_at_the_scenes_time_step():
    # G0 = 1 GPa: the film's instantaneous stiffness enters the estimate (the step is shorter), and
    # the impact then runs without an instability
    law = BinderFilmContact(Stone(), GLASSY, 0.1e-3)
    sim, e0, f_stone = _impact(law, 1.0)
    assert np.all(np.isfinite(sim.state.v)) and sim.energy()["total"] <= e0 * (1 + 1e-6)


def test_a_prony_time_far_below_the_step_acts_as_its_relaxed_share():
    # tau = dt/100: the branch relaxes within each step (E = exp(-100), phi = 0.01), so it adds
    # 1 % of its modulus instantaneously and the rest never acts; driven at a constant closing
    # speed (inertia x 1e12: the force does not change the motion) into h = t, the force must stay
    # between the relaxed and the instantaneous Lee-Radok forces (§2.4) and finite
    r, t, dt = 2e-3, 0.1e-3, 1e-6
    binder = Binder(shear_modulus_0=1e6, alphas=[0.5, 0.4], taus=[dt / 100, 1.0])
    law = BinderFilmContact(Stone(), binder, t)
    x0 = np.array([[0.0, 0.0, 0.0], [2 * (r + t) + 1e-5, 0.0, 0.0]])
    v = np.array([[5e-3, 0.0, 0.0], [-5e-3, 0.0, 0.0]])
    st = ParticleState.from_stones(x0, np.full(2, r), t, density=2650, mass_scaling=1e12, v=v)
    sim = Simulation(st, law, dt=dt, gravity=(0, 0, 0), skin=0.5 * r)
    sim.advance(int((1e-5 + t) / 1e-2 / dt))
    h = float(sim.pair_overlaps()[0])
    f = float(sim.contacts["forces"][0, 1])
    assert np.all(np.isfinite(sim.state.x)) and 0.5 * t < h < 2 * t
    pre = 8 / 3 * math.sqrt(0.5 * (r + t)) * h**1.5
    assert pre * binder.long_time_modulus < f < pre * binder.shear_modulus_0


def test_a_one_nanometre_film_pour_with_a_size_ratio_of_ten_stays_finite_and_in_its_box():
    # the film's shear bounded by D17, a 10:1 size ratio (the small stones' step sets dt), a pour
    # into a box under gravity: no NaN, nobody leaves the box, the kinetic energy never exceeds
    # the potential energy the pour has released (+ the initial kinetic energy)
    rng = np.random.default_rng(4)
    t = 1e-9
    big, small = 2.5e-3, 0.25e-3
    width = 12e-3
    # two big stones a layer (4 layers), 6 x 6 small stones on a lattice above them, no overlaps
    xb = np.array([[3e-3 + 6e-3 * (k % 2), 3e-3 + 6e-3 * ((k // 2) % 2), 3e-3 + 6e-3 * (k // 4)]
                   for k in range(8)]) + rng.uniform(-2e-4, 2e-4, (8, 3))
    g = (np.arange(6) + 0.5) * (width / 6)
    xs = np.array([[a, b, 28e-3 + 1.2e-3 * c] for a in g for b in g for c in range(2)])
    xs += rng.uniform(-1e-4, 1e-4, xs.shape)
    x = np.concatenate([xb, xs])
    r = np.concatenate([np.full(len(xb), big), np.full(len(xs), small)])
    law = BinderFilmContact(Stone(), Binder.at_temperature(150), t)
    st = ParticleState.from_stones(x, r, t, density=2650, mass_scaling=100)
    sim = Simulation(st, law, dt=_scene_dt(st, law), walls=open_box(width),
                     gravity=(0, 0, -9.81), skin=0.4 * small)
    e0 = sim.energy()
    kin_max = 0.0
    for _ in range(20):
        sim.advance(1500)
        e = sim.energy()
        kin_max = max(kin_max, e["kinetic"] + e["rotational"])
        released = e0["gravity"] - e["gravity"]
        assert e["kinetic"] + e["rotational"] <= e0["kinetic"] + released * (1 + 1e-9) + 1e-15
    s = sim.state
    assert np.all(np.isfinite(s.x))
    inside = (s.x[:, :2] > -1e-6) & (s.x[:, :2] < width + 1e-6)
    assert inside.all() and np.all(s.x[:, 2] > 0)
    assert kin_max > 0.0


# --- D19: a bonded contact's end in the engine ---------------------------------------------------
def _pull_apart(film_stretch, skin_ratio=0.2, speed=0.5, r=2e-3, t=0.1e-3):
    """Two stones held at a film overlap h0 = t/2 for five relaxation times (the test zeroes their
    velocities), then sent apart at a relative speed: returns per step (h, F on the pair, kinetic
    energy), the number of pairs listed while h < -skin, and the simulation."""
    binder = Binder(shear_modulus_0=0.67e6, alphas=[0.9], taus=[2e-4])   # G_inf = 0.1 G0
    law = BinderFilmContact(Stone(), binder, t, film_stretch=film_stretch)
    x = np.array([[0.0, 0.0, 0.0], [2 * (r + t) - 0.5 * t, 0.0, 0.0]])
    st = ParticleState.from_stones(x, np.full(2, r), t, density=2650, mass_scaling=1)
    h_s = max(film_stretch, 0.5) * t
    sim = Simulation(st, law, dt=0.5 * critical_time_step(st, law)["stiffness"], gravity=(0, 0, 0),
                     skin=skin_ratio * h_s)
    for _ in range(int(1e-3 / sim.dt / 50)):
        sim.advance(50)
        sim.state.v[:] = 0.0
    sim.state.v[:, 0] = [-0.5 * speed, 0.5 * speed]
    rec, listed_beyond = [], []
    m = sim.state.mass[0]
    for _ in range(int(2.5 * h_s / speed / sim.dt)):
        sim.advance(1)
        d = float(np.linalg.norm(sim.state.x[1] - sim.state.x[0]))
        h = 2 * (r + t) - d
        f = float(sim.contacts["forces"][0, 0]) if len(sim.pairs) else 0.0
        rec.append((h, f, 0.5 * m * float(np.sum(sim.state.v**2))))
        if -h_s < h < -sim.skin:
            listed_beyond.append((len(sim.pairs), f))
    return np.array(rec), listed_beyond, sim


def test_a_bonded_pair_pulled_apart_in_the_engine_ends_without_a_jump_and_pays_the_necks_work():
    # D19 in the engine: the pair stays a contact beyond the skin while its neck holds tension,
    # its force has no jump at h = 0 (the reset's jump is the whole tension there), the neck ends
    # with zero force at h = -h_s, and the kinetic energy the pair loses is the work of the
    # recorded force, -int F dh (trapezoid of per-step records: O(dt) of the step's force change,
    # 1e-3 of the work here)
    rec, beyond, sim = _pull_apart(1.0)
    h, f, kin = rec.T
    part = int(np.argmax(h <= 0))
    f_part = abs(f[part])
    assert f[part] < 0 and f_part > 1e-3                  # the film parts in tension
    assert np.abs(np.diff(f)).max() < 0.05 * f_part      # no jump anywhere
    assert beyond and all(n == 1 for n, _ in beyond) and min(fb for _, fb in beyond) < 0
    assert f[-1] == 0.0 and not sim.contacts["live"].any()
    work = np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(h))      # done on the contact (h falls, F < 0)
    assert work > 0
    assert kin[0] - kin[-1] == pytest.approx(work, rel=1e-3)
    # the reset (film_stretch = 0): the same tension at h = 0 drops in one step
    rec0, _, _ = _pull_apart(0.0)
    h0, f0, _ = rec0.T
    k0 = int(np.argmax(h0 <= 0))
    assert f0[k0] == 0.0 and abs(f0[k0 - 1]) > 0.5 * f_part


def test_the_per_step_stability_check_sees_a_glassy_film():
    # the film's own stiffness is in the kernel's dt^2 k / m* check: a glassy binder (G0 = 1 GPa)
    # at a film overlap below the stones' contact, with a dt twice the film's critical
    # step stops with the instability diagnostic; the stones alone (no stone contact here) would
    # never trip it
    from dem_asphalt.engine.simulation import InstabilityError

    r, t = 2e-3, 0.1e-3
    law = BinderFilmContact(Stone(), GLASSY, t)
    h0 = 0.2 * t
    x = np.array([[0.0, 0.0, 0.0], [2 * (r + t) - h0, 0.0, 0.0]])
    st = ParticleState.from_stones(x, np.full(2, r), t, density=2650, mass_scaling=1)
    r_b = 0.5 * (r + t)
    k_film = 1.5 * 8 / 3 * math.sqrt(r_b * h0) * GLASSY.shear_modulus_0   # dF/dh at G0
    m_star = 0.5 * st.mass[0]
    dt_film = 2 * math.sqrt(m_star / k_film)
    sim = Simulation(st, law, dt=min(0.99 * critical_time_step(st, law)["stiffness"], 1.0),
                     gravity=(0, 0, 0))
    sim.dt = 2.0 * dt_film            # past the refusal at construction: the kernel must see it
    # velocities that the first half kick cancels: the pair stays at h0 for the check
    sim.state.v[:] = -0.5 * sim.dt * sim.force / st.inertial_mass[:, None]
    with pytest.raises(InstabilityError, match="between particles 0 and 1 is too stiff") as err:
        sim.advance(1)                # at its first step, before any motion could blow up
    crit = float(err.value.args[0].split("2 sqrt(m*/k) = ")[1].split(" s")[0])
    assert crit == pytest.approx(dt_film, rel=0.05)   # G_inf + sum G_i phi_i ~ G0 at this dt
