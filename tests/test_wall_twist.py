"""The twist of D18 and a wedged stone: twist="pairs" of the binder-film law in the scenes and on the
command line (D18 at particle pairs, the wall's frame at wall contacts), the wall corner it cures and
the wedge between two held stones it does not (docs/physics.md 10.2: the wedged-stone spin-up)."""

import json

import matplotlib
import numpy as np
import pytest
import refs

from dem_asphalt.__main__ import main
from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import GyratoryCompaction, binder_film_law

MIX = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=2e-3)
KW = {"n_stones": 40, "diameter": 0.03, "gyrations": 1, "num_threads": 1}
# the corner's stone: radius, film, and its film overlap at each wall, 13 um past the wall's
# stone gap t (D5 "film": the stones touch at h = t)
R_STONE, FILM = 1.53e-3, 0.513e-3
H_WALL = FILM + 1.3e-5


def test_a_gyratory_run_with_the_twist_at_pairs_only_is_another_run():
    # the option reaches the engine: the same seed's run ends elsewhere (the stones touch the
    # mould wall and the plate from the start of settling), and says which twist it used
    plain = GyratoryCompaction(MIX, **KW).run(progress=False)
    pairs = GyratoryCompaction(MIX, **KW, law=lambda m: binder_film_law(m, twist="pairs")).run(progress=False)
    assert plain.parameters["law_parameters"]["twist"] is True
    assert pairs.parameters["law_parameters"]["twist"] == "pairs"
    assert not np.array_equal(pairs.sample.settled_x, plain.sample.settled_x)
    assert np.all(np.isfinite(pairs.air_voids))


def test_the_command_line_names_the_twist_in_parameters_and_titles(tmp_path, capsys):
    matplotlib.use("Agg")
    out = tmp_path / "pairs"
    assert main(["gyratory", "--stones", "40", "--gyrations", "1", "--diameter", "30", "--threads", "1",
                 "--twist", "pairs", "--out", str(out)]) == 0
    par = json.loads((out / "parameters.json").read_text())
    assert par["law_parameters"]["twist"] == "pairs"
    from dem_asphalt.scenes.sample import law_label

    assert law_label(par) == "binder-film model, twist at pairs only"


def _corner(twist, steps, every=40):
    # a stone (r 1.53 mm, film 0.513 mm, inertia x 6.6: the stone of the 5000-stone converged
    # run) in the 90-degree corner of two planes (normals x and z), pressed 13 um into both with
    # its stones touching, no stone friction (mu = 0: the stone springs carry nothing, as sliding
    # ones along their slide), each wall's film holding a stored shear equal to the other wall's
    # normal force (so that the stone is in balance), and spun at 1 rad/s about the rolling axis
    # (-1, 0, 1)/sqrt 2 of the corner. Returns the spins every `every` steps, the normal force
    # of the first step (= each film's stored shear), dt, the law and the particle state
    import math

    from dem_asphalt.contacts import BinderFilmContact
    from dem_asphalt.engine import ParticleState, PlaneWall, Simulation, critical_time_step
    from dem_asphalt.materials import Binder, Stone

    law = BinderFilmContact(Stone(), Binder.at_temperature(150).scaled(0.43), FILM, surface_energy=20.0,
                            friction=0.0, twist=twist)
    h = H_WALL
    big = R_STONE + FILM
    st = ParticleState.from_stones(np.array([[big - h, 0.0, big - h]]), np.array([R_STONE]), FILM,
                                   density=2650, mass_scaling=6.6)
    est = critical_time_step(st, law)
    dt = 0.2 * min(x for x in est.values() if isinstance(x, float))
    sim = Simulation(st, law, dt=dt, walls=[PlaneWall((0, 0, 0), (1, 0, 0)), PlaneWall((0, 0, 0), (0, 0, 1))],
                     gravity=(0, 0, 0))
    wr = sim.wall_rows
    wr["h_prev"][:2] = h
    wr["touching"][:2] = 1
    wr["normal_prev"][0] = (1, 0, 0)
    wr["normal_prev"][1] = (0, 0, 1)
    sim.advance(1)
    f = float(wr["forces"][0, 0])
    wr["t_inf"][0] = (0, 0, f)          # the force on the stone is -T: wall 0's shear holds it
    wr["t_inf"][1] = (f, 0, 0)          # against wall 1's normal force, and the other way round
    sim.state.omega[0] = np.array([-1.0, 0.0, 1.0]) / math.sqrt(2)
    spins = []
    for _ in range(steps // every):
        sim.advance(every)
        spins.append(float(np.linalg.norm(sim.state.omega[0])))
    return np.array(spins), f, sim.dt, law, sim.state


def test_a_stone_wedged_in_a_corner_spins_up_under_the_half_spin_twist_and_not_without_it():
    # the mode of the 5000-stone converged run (docs/physics.md 10.2), built by hand. Reference:
    # the hand linearisation of 10.2, a sphere in a corner with tangential stiffness k per wall
    # contact and stored shear |T| turned by half its spin about each wall normal: its rolling
    # along the corner diverges at the rate sqrt((2.5 c - 4.5 k) / m), c = |T| / (2R). k is the
    # film's D6 "area" spring, c_t pi R0b h / t (G_inf + sum G_i phi_i), in series with the
    # stones' Mindlin spring at the film's contact radius (8000 times stiffer here; left out:
    # 0.01 % of k)
    import math

    spins, f, dt, law, st = _corner(True, 800)
    b = law.binder
    x = dt / np.asarray(b.taus)
    g_sum = b.long_time_modulus + float(np.sum(b.branch_moduli * (-np.expm1(-x) / x)))
    big = R_STONE + FILM
    k = 4.0 * math.pi * big * H_WALL / FILM * g_sum
    m = st.inertial_mass[0]
    c = f / (2 * big)
    rate = math.sqrt((2.5 * c - 4.5 * k) / m)
    measured = math.log(spins[-1] / spins[4]) / ((len(spins) - 5) * 40 * dt)
    assert np.all(np.diff(spins[4:]) > 0), spins           # a monotonic growth, not a rattle
    # tolerance: the model keeps |T| and k fixed; in the run the films' Maxwell branches relax the
    # stored shear and the normal force rings by about +-20 %: measured 0.95 of the model's rate.
    # A full spin's turn instead of half would double c: 2.1 times the model's rate; no twist
    # gives no growth at all (below)
    assert 0.8 * rate < measured < 1.1 * rate, (measured, rate)
    assert spins[-1] > 20 * spins[0]


def test_with_the_twist_at_pairs_only_the_stone_wedged_in_the_corner_stays_calm():
    # measured: at most 0.97 rad/s of the 1 it started with; the bound 2 leaves room for a change
    # of the law's numbers and is still 33 times below where D18 takes the same stone (66 rad/s)
    spins, *_ = _corner("pairs", 800)
    assert spins.max() < 2.0, spins


def _wedge(twist, steps, every=40):
    # the stone of _corner between two stones of twice its radius instead of the two planes: at
    # (d, 0, 0) and (0, 0, d), so the two pair normals are 90 degrees apart as the corner's wall
    # normals, each film 13 um past the stones' gap 2t (D5: two films), no stone friction. The
    # two big stones are held: their inertial mass and inertia times 1e6 (stones held by their
    # neighbours in a packing). Each film's stored shear balances the other stone's normal
    # push, the small stone spins at 1 rad/s about the rolling axis (1, 0, -1)/sqrt 2. Returns
    # the spins every `every` steps, the normal force f of the first step, the resultant force
    # on the small stone once the shear is in place, and dt
    import math

    from dem_asphalt.contacts import BinderFilmContact
    from dem_asphalt.engine import ParticleState, Simulation, critical_time_step
    from dem_asphalt.materials import Binder, Stone

    law = BinderFilmContact(Stone(), Binder.at_temperature(150).scaled(0.43), FILM, surface_energy=20.0,
                            friction=0.0, twist=twist)
    h = 2 * FILM + 1.3e-5
    d = (R_STONE + FILM) + (2 * R_STONE + FILM) - h
    st = ParticleState.from_stones(np.array([[0.0, 0, 0], [d, 0, 0], [0, 0, d]]),
                                   np.array([R_STONE, 2 * R_STONE, 2 * R_STONE]), FILM,
                                   density=2650, mass_scaling=6.6)
    st.inertial_mass[1:] *= 1e6
    st.inertia[1:] *= 1e6
    est = critical_time_step(st, law)
    dt = 0.2 * min(x for x in est.values() if isinstance(x, float))
    sim = Simulation(st, law, dt=dt, gravity=(0, 0, 0), num_threads=1)
    sim.advance(1)
    f = float(np.linalg.norm(sim.force[1]))        # the normal force on a big stone (no shear yet)
    normal = {1: np.array([1.0, 0, 0]), 2: np.array([0, 0, 1.0])}
    for k, (i, j) in enumerate(sim.contacts.pairs):
        # the force of a pair on its first stone is F n - T: T = -f (the other stone's normal);
        # the big stones' pair (1, 2) is listed but 0.8 mm apart
        if i == 0:
            sim.contacts["t_inf"][k] = -f * normal[3 - j]
    sim.advance(1)
    resultant = float(np.linalg.norm(sim.force[0]))
    sim.state.omega[0] = np.array([1.0, 0.0, -1.0]) / math.sqrt(2)
    spins = []
    for _ in range(steps // every):
        sim.advance(every)
        spins.append(float(np.linalg.norm(sim.state.omega[0])))
    return np.array(spins), f, resultant, sim.dt


def _wedge_reference(f, twist, dt):
    # the wedge's linearisation (refs.sphere_contact_stiffness): normals x and z towards the two
    # held stones at the centre distance d, normal force f, each film's stored shear f along the
    # other normal; k_t the film's D6 spring c_t pi R0b h / (2t) (G_inf + sum G_i phi_i), c_t = 4
    # and two films' thickness 2t at a pair, R0b the film-wrapped stones' 1/(1/a + 1/b)
    import math

    from dem_asphalt.materials import Binder

    b = Binder.at_temperature(150).scaled(0.43)
    a, big = R_STONE + FILM, 2 * R_STONE + FILM
    h = 2 * FILM + 1.3e-5
    x = dt / np.asarray(b.taus)
    g_sum = b.long_time_modulus + float(np.sum(b.branch_moduli * (-np.expm1(-x) / x)))
    k_t = 4.0 * math.pi * (a * big / (a + big)) * h / (2 * FILM) * g_sum
    m = 2650 * 4.0 / 3.0 * math.pi * a**3 * 6.6          # the film's density is the stone's
    d = a + big - h
    # k_n: the film's normal stiffness; the rate moves by less than 1e-6 for k_n from 1e5 to 1e7 N/m
    mat = refs.sphere_contact_stiffness([(1, 0, 0), (0, 0, 1)], [d, d], [f, f], [(0, 0, f), (f, 0, 0)],
                                        1e6, k_t, a, twist)
    return refs.divergence_rate(mat, m, 0.4 * m * a**2)


@pytest.mark.parametrize("twist", [True, "pairs"])
def test_a_stone_wedged_between_two_held_stones_spins_up_under_the_half_spin_twist_at_pairs_too(twist):
    # "pairs" cures the wall corner only: at a pair D18 turns the stored shear by the pair's mean
    # spin, which is half the small stone's when its partner is held, as at a wall. Reference: the
    # wedge's linearisation (refs.sphere_contact_stiffness, twist 1/2), whose normals also turn as
    # the stone moves (the corner's closed form of 10.2 has no such terms and predicts no growth
    # here). Measured 1.4 -> 25 rad/s from step 160 to 800, and on to 2e4 rad/s (the stone thrown
    # out) by step 2240; growth from step 400 to 1200 at 0.94 of the linearisation's 7.0e3 /s
    spins, f, resultant, dt = _wedge(twist, 1200)
    assert resultant < 0.05 * f, (resultant, f)        # the stone starts in balance
    assert np.all(np.diff(spins[4:]) > 0), spins
    rate = _wedge_reference(f, 0.5, dt)
    measured = np.log(spins[-1] / spins[9]) / ((len(spins) - 10) * 40 * dt)
    # tolerance as for the corner: the films' branches relax and the normal forces ring, which the
    # linearisation leaves out (the wall corner ran at 0.95 of its rate)
    assert 0.8 * rate < measured < 1.1 * rate, (measured, rate)


def test_without_the_twist_the_stone_wedged_between_two_held_stones_stays_calm():
    # the linearisation without the twist has no growing mode at 90 degrees; measured: between
    # 0.006 and 2.3 rad/s over 3200 steps, a bounded rattle of the stone between its two films;
    # the bound 4 is below where D18 takes it by step 800 (25 rad/s)
    spins, f, resultant, dt = _wedge(False, 3200, every=160)
    assert resultant < 0.05 * f, (resultant, f)
    assert _wedge_reference(f, 0.0, dt) < 1.0
    assert spins.max() < 4.0, spins


def test_the_wedge_linearisation_reduces_to_the_corner_closed_form_at_two_planes():
    # a check of the reference itself: with planes (no turning normals) it gives 10.2's
    # sqrt((2.5 c - 4.5 k) / m) for c = |T| / (2R), and nothing without the twist
    import math

    f, k, r, m = 184.0, 1.76e4, R_STONE + FILM, 6.2e-4
    mat = refs.sphere_contact_stiffness([(-1, 0, 0), (0, 0, -1)], [np.inf, np.inf], [f, f],
                                        [(0, 0, -f), (-f, 0, 0)], 1e7, k, r, 0.5)
    closed = math.sqrt((2.5 * f / (2 * r) - 4.5 * k) / m)
    assert refs.divergence_rate(mat, m, 0.4 * m * r * r) == pytest.approx(closed, rel=1e-9)
    mat0 = refs.sphere_contact_stiffness([(-1, 0, 0), (0, 0, -1)], [np.inf, np.inf], [f, f],
                                         [(0, 0, -f), (-f, 0, 0)], 1e7, k, r, 0.0)
    assert refs.divergence_rate(mat0, m, 0.4 * m * r * r) < 1e-6 * closed
