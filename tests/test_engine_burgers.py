"""The engine with the Burgers law (its own kernel, the engine's step): against the readable
reference in a plain Python loop, against the exact restitution of the linear Burgers impact,
and the engine's guarantees (threads, checkpoints, stability, energy)."""

import math

import numpy as np
import pytest
from test_burgers import CK, CM, KK, KM, restitution_exact

from dem_asphalt._core import openmp_enabled
from dem_asphalt.contacts.burgers import BurgersContact
from dem_asphalt.engine import InstabilityError, ParticleState, PlaneWall, Simulation, open_box

R = 0.01
# m* = 1e-3 kg for two equal spheres of R = 1 cm: m = 2e-3 kg
DENSITY = 2e-3 / (4 / 3 * math.pi * R**3)
# the contact-level test set of §11.6(c) on Rbar = R
LAW = BurgersContact(maxwell_modulus=KM / R, maxwell_viscosity=CM / R, kelvin_modulus=KK / R,
                     kelvin_viscosity=CK / R, friction=0.0)


def two_spheres(v0, law, dt, gap=1e-6, threads=1):
    st = ParticleState(np.array([[0, 0, 0], [2 * R + gap, 0, 0.0]]), np.array([R, R]), density=DENSITY,
                       v=np.array([[v0 / 2, 0, 0], [-v0 / 2, 0, 0]]))
    return Simulation(st, law, dt=dt, gravity=(0, 0, 0), skin=1e-3, num_threads=threads)


@pytest.mark.parametrize("v0", [0.02, 0.2])
def test_head_on_impact_gives_the_exact_restitution_and_contact_time(v0):
    # the linear Burgers impact (§11.6(c)): e = 0.625 and 0.716 ms at every speed; the
    # engine (dt = contact time / 716) within 0.5 % of the matrix-exponential solution
    dt = 1e-6
    e_ref, tc_ref = restitution_exact(1e-3, v0)
    sim = two_spheres(v0, LAW, dt)
    t_in = t_out = None
    for _ in range(3000):
        sim.advance(1)
        loaded = bool(sim.contacts["xi"][:, 0].any())       # F_n > 0 (it ends at 0: no tension)
        if loaded and t_in is None:
            t_in = sim.time
        if t_in is not None and not loaded:
            t_out = sim.time
            break
    assert t_out is not None
    v_rel = sim.state.v[0, 0] - sim.state.v[1, 0]
    assert -v_rel / v0 == pytest.approx(e_ref, rel=5e-3)
    assert t_out - t_in == pytest.approx(tc_ref, abs=3 * dt)


def test_kernel_matches_a_python_verlet_with_the_reference_law():
    # an oblique, spinning impact with the Coulomb slider: the compiled kernel against a plain
    # Python velocity-Verlet loop that calls BurgersContact.step (the readable reference)
    law = BurgersContact(friction=0.3)
    dt, steps = 2e-6, 3000
    x = np.array([[0.0, 0, 0], [2 * R + 1e-6, 3e-3, 0]])
    v = np.array([[0.3, 0.1, 0], [-0.3, -0.1, 0.05]])
    w = np.array([[0, 0, 50.0], [10.0, 0, 0]])
    st = ParticleState(x.copy(), np.array([R, R]), density=DENSITY, v=v.copy(), omega=w.copy())
    sim = Simulation(st, law, dt=dt, gravity=(0, 0, 0), skin=1e-3)
    sim.advance(steps)

    m, inertia = st.mass, st.inertia
    f, t = np.zeros((2, 3)), np.zeros((2, 3))
    hist = law.new_history(1)

    def forces(x, v, w):
        d = x[0] - x[1]
        dist = np.linalg.norm(d)
        n = d / dist
        vr = v[0] - v[1] - np.cross(R * w[0] + R * w[1], n)
        fc = law.step(hist, [2 * R - dist], dt, rbar=R, ds=[vr * dt], normal=[n])[0]
        ft = fc - (fc @ n) * n
        tq = -R * np.cross(n, ft)
        return np.array([fc, -fc]), np.array([tq, tq])

    touched = False
    for _ in range(steps):
        v = v + 0.5 * dt * f / m[:, None]
        w = w + 0.5 * dt * t / inertia[:, None]
        x = x + dt * v
        f, t = forces(x, v, w)
        touched = touched or np.any(f != 0)
        v = v + 0.5 * dt * f / m[:, None]
        w = w + 0.5 * dt * t / inertia[:, None]
    assert touched
    assert np.abs(v[0] - [0.3, 0.1, 0]).max() > 0.01 and np.abs(w[0] - [0, 0, 50.0]).max() > 1.0
    # the same operations in a different order: agreement to 1e-9
    np.testing.assert_allclose(sim.state.x, x, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(sim.state.v, v, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(sim.state.omega, w, rtol=1e-9, atol=1e-9)


def _bed(threads=1, n=150, steps=4000, law=None):
    rng = np.random.default_rng(5)
    side = int(math.ceil(n ** (1 / 3)))
    grid = np.stack(np.meshgrid(*[np.arange(side)] * 3, indexing="ij"), -1).reshape(-1, 3)[:n]
    x = (grid + 0.5) * 8.4e-3 + rng.uniform(-2e-4, 2e-4, (n, 3))
    r = rng.uniform(2e-3, 4e-3, n)
    w = side * 8.4e-3
    law = law or BurgersContact(maxwell_modulus=2e7, kelvin_modulus=5e6, friction=0.7)
    st = ParticleState(x, r, density=2650, mass_scaling=10)
    sim = Simulation(st, law, dt=5e-5, walls=open_box(w), skin=8e-4, num_threads=threads)
    sim.advance(steps)
    return sim, w


@pytest.mark.skipif(not openmp_enabled(), reason="built without OpenMP")
def test_one_and_two_threads_are_bitwise_identical():
    a, _ = _bed(threads=1)
    b, _ = _bed(threads=2)
    assert a.rebuilds > 1 and np.count_nonzero(a.contacts["xi"][:, 3:6]) > 0
    np.testing.assert_array_equal(a.state.x, b.state.x)
    np.testing.assert_array_equal(a.state.omega, b.state.omega)
    np.testing.assert_array_equal(a.contacts["xi"], b.contacts["xi"])
    np.testing.assert_array_equal(a.wall_rows["xi"], b.wall_rows["xi"])


def test_checkpoint_resume_is_bitwise_and_the_bed_stays_in_the_box(tmp_path):
    sim, w = _bed(steps=2000)
    ref, _ = _bed(steps=4000)
    sim.save_checkpoint(tmp_path / "cp.npz")
    resumed = Simulation.load_checkpoint(tmp_path / "cp.npz", sim.law, sim.walls)
    resumed.advance(2000)
    np.testing.assert_array_equal(resumed.state.x, ref.state.x)
    np.testing.assert_array_equal(resumed.wall_rows["xi"], ref.wall_rows["xi"])
    x = ref.state.x
    assert np.all(x[:, 2] > 0) and np.all((x[:, 0] > 0) & (x[:, 0] < w))
    with pytest.raises(ValueError, match="law"):
        from dem_asphalt.contacts.hertz_mindlin import HertzMindlin
        Simulation.load_checkpoint(tmp_path / "cp.npz", HertzMindlin(), sim.walls)


def test_energy_bookkeeping_of_an_impact():
    # two spheres meet at v0 and part at e v0 (e of the exact linear solution): the engine's
    # energy balance books 1/2 m* v0^2 (1 - e^2) as dissipated once the contact has reset, and the
    # springs hold energy while it is loaded
    v0, dt = 0.2, 1e-6
    e_ref, tc_ref = restitution_exact(1e-3, v0)
    sim = two_spheres(v0, LAW, dt)
    sim.advance(int(0.5 * tc_ref / dt))
    assert sim.energy()["elastic"] > 0.1 * 0.5 * 1e-3 * v0**2
    sim.advance(int(1.5 * tc_ref / dt))
    assert not sim.contacts["xi"].any()                      # parted: the contact has reset
    e = sim.energy()
    assert e["elastic"] == 0.0
    assert e["dissipated"] == pytest.approx(0.5 * 1e-3 * v0**2 * (1 - e_ref**2), rel=1e-2)


def test_time_step_beyond_the_instantaneous_stiffness_is_refused():
    # the stable step is 2 sqrt(m*/K_m) (the Kelvin dashpot locks under a fast load)
    crit = 2 * math.sqrt(1e-3 / KM)
    two_spheres(0.1, LAW, 0.9 * crit)
    with pytest.raises(ValueError, match="dt"):
        two_spheres(0.1, LAW, 1.1 * crit)


def test_a_run_that_becomes_too_stiff_stops_naming_the_contact():
    # the check also runs inside the kernel: shrink the masses after construction so that the
    # chosen dt is twice the critical one; the run stops with the contact and dt in the message
    sim = two_spheres(0.1, LAW, 2e-5)
    crit = 2 * math.sqrt(1e-3 / KM)
    s = sim.state
    s.inertial_mass[:] *= (2e-5 / (2 * crit)) ** 2
    with pytest.raises(InstabilityError, match="contact 0 between particles 0 and 1"):
        sim.advance(400)
    assert np.all(np.isfinite(s.x))


def test_a_particle_on_the_floor_creeps_as_the_closed_form():
    # a wall contact (Rbar = R) under the particle's weight W: once the start-up oscillation has
    # died out, the overlap follows the constant-force creep W [1/K_m + t/C_m + (1 - exp(-K_k t/C_k))/K_k]
    # (observed 8e-5 and 4e-5 relative at 0.5 s and 1 s: the start-up's share falls as 1/t;
    # bound 5e-4)
    from dem_asphalt.engine import PlaneWall

    st = ParticleState(np.array([[0.0, 0.0, R]]), np.array([R]), density=DENSITY)
    sim = Simulation(st, LAW, dt=1e-5, walls=[PlaneWall((0, 0, 0), (0, 0, 1))], skin=1e-3)
    w = st.mass[0] * 9.81
    for t in (0.5, 1.0):
        sim.advance(int(round(t / 1e-5)) - sim.step_count)
        exact = w * (1 / KM + t / CM + (1 - math.exp(-KK * t / CK)) / KK)
        assert R - sim.state.x[0, 2] == pytest.approx(exact, rel=5e-4)


def test_bad_input_with_the_burgers_law():
    from dem_asphalt.fracture import StoneFracture

    st = ParticleState(np.array([[0, 0, 0], [3 * R, 0, 0.0]]), np.array([R, R]), density=DENSITY)
    with pytest.raises(ValueError, match="fracture needs a law whose kernel applies the fracture factors"):
        Simulation(st, LAW, dt=1e-5, fracture=StoneFracture(), strength=np.full(2, 1e8))
    with pytest.raises(ValueError, match="tangential=False"):
        Simulation(st, LAW, dt=1e-5, tangential=False)


#: the constants the quick ensemble fitted with the stable-step rule alone (in the history of
#: data/reproduction/quick_ensemble/study.json): at a contact's time scale both of their
#: dashpots lock, and the law is nearly a spring
FITTED = dict(maxwell_modulus=63875877.732317835, maxwell_viscosity=239968795.9251142,
              kelvin_modulus=71018151.20924297, kelvin_viscosity=25994774.472853854)


@pytest.mark.parametrize("per_contact, tol", [(13, 4e-3), (26, 2e-3)])
def test_a_nearly_elastic_burgers_impact_gains_no_energy_at_13_steps_per_contact(per_contact, tol):
    # a 3.46 mm stone (S = 315) striking a wall at 0.3 m/s with the fitted constants, the contact
    # begun at six phases of the step: the rebound's e is the exact linear solution's (K = E R for
    # a wall) within tol (the spread over the phases at that step) and below 1 at every phase. At
    # the stable-step rule alone (0.2 of 2 sqrt(m*/K_m): 8.6 steps in this contact) e reached
    # 1.013: a step that adds energy (docs/physics.md 10.1); hence the scenes' steps_per_contact
    r, v0 = 3.46e-3, 0.3
    law = BurgersContact(**FITTED)
    st0 = ParticleState(np.zeros((1, 3)), np.array([r]), density=2650, mass_scaling=315)
    m = float(st0.inertial_mass[0])
    e_ref, tc = restitution_exact(m, v0, tuple(k * r for k in (FITTED["maxwell_modulus"],
                                  FITTED["maxwell_viscosity"], FITTED["kelvin_modulus"],
                                  FITTED["kelvin_viscosity"])), h=1e-6)
    dt = tc / per_contact
    es = []
    for phase in np.arange(6) / 6:
        st = ParticleState(np.array([[0.0, 0.0, r + phase * v0 * dt]]), np.array([r]), density=2650,
                           mass_scaling=315, v=np.array([[0.0, 0.0, -v0]]))
        sim = Simulation(st, law, dt=dt, walls=[PlaneWall((0, 0, 0), (0, 0, 1))], gravity=(0, 0, 0),
                         num_threads=1)
        for _ in range(int(10 * per_contact)):
            sim.advance(1)
            if sim.state.x[0, 2] > r and sim.state.v[0, 2] > 0:
                break
        es.append(sim.state.v[0, 2] / v0)
    assert 0.99 < e_ref < 1.0                       # nearly elastic: the hard case
    np.testing.assert_allclose(es, e_ref, atol=tol)
    assert max(es) < 1.0


@pytest.mark.parametrize("rule, lo, hi", [(13.0, 12.99, 16.0), (20.0, 19.98, 24.0), (None, 7.5, 9.5)])
def test_the_scenes_default_burgers_step_puts_the_limiting_pair_s_contact_in_enough_steps(rule, lo, hi):
    # a sample built as the scenes build it, at the scenes' default dt: the pair of stones whose
    # inertial mass over radius is the smallest (the shortest contact, m* = m/2, K = E R for an
    # equal pair) has an exact contact time (the linear impact of test_burgers, not the law's own
    # estimate) of at least `rule` steps (less 0.1 %: the reference's sampling); the undamped time
    # the rule counts on is a lower bound, so at most about 1.2x that (the Kelvin spring in
    # series can lengthen the contact; with these constants it hardly does). None: the rule
    # before, 0.2 of the stable step, pi/0.4 = 7.85 steps
    from dem_asphalt.mix import Gradation, MixDesign
    from dem_asphalt.scenes.sample import build_sample

    law = BurgersContact(**FITTED, steps_per_contact=rule)
    mix = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=4e-3)
    smp = build_sample(mix, temperature_c=150.0, n_stones=40, container=("cylinder", 0.05),
                       mass_scaling=315.0, seed=3, law=law, fracture=False, progress=False)
    st = smp.sim.state
    k = int(np.argmin(st.inertial_mass / st.radius))
    r, m_eff = float(st.radius[k]), 0.5 * float(st.inertial_mass[k])
    _, tc = restitution_exact(m_eff, 0.1, tuple(c * r for c in (
        FITTED["maxwell_modulus"], FITTED["maxwell_viscosity"], FITTED["kelvin_modulus"],
        FITTED["kelvin_viscosity"])), h=tc_sampling(m_eff, r))
    steps = tc / smp.sim.dt
    assert lo <= steps <= hi, steps
    assert smp.parameters["dt"] == smp.sim.dt


def tc_sampling(m_eff, r):
    """A sampling interval of about 1/2000 of the undamped contact time."""
    return math.pi * math.sqrt(m_eff / (FITTED["maxwell_modulus"] * r)) / 2000


def test_a_bad_steps_per_contact_is_refused_by_name():
    with pytest.raises(ValueError, match="steps_per_contact"):
        BurgersContact(steps_per_contact=0.0)
    with pytest.raises(ValueError, match="steps_per_contact"):
        BurgersContact(steps_per_contact=float("nan"))
