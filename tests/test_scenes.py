"""The laboratory scenes on small samples: conservation checks, the paper's trends, bad input.

Each run is seeded; the sizes are the smallest that show the effect (about 20-40 s each on two
cores). Tolerances are stated where they are used.
"""

import copy
import dataclasses
import math

import numpy as np
import pytest

from dem_asphalt.contacts import BurgersContact
from dem_asphalt.io import load_results
from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import CompactionFlowTest, CreepTest, GyratoryCompaction, hertz_control_law
from dem_asphalt.scenes.sample import safe_step


def sma(binder=0.06):
    return MixDesign(Gradation.preset("SMA11"), binder, cutoff=4e-3)


@pytest.fixture(scope="module")
def gyr150():
    return GyratoryCompaction(sma(), 150.0, n_stones=200, gyrations=3).run(progress=False)


def _void_drop(temperature, seed):
    r = GyratoryCompaction(sma(), temperature, n_stones=200, gyrations=3, seed=seed).run(progress=False)
    return r.air_voids[0] - r.air_voids[-1]


def test_gyratory_plate_holds_600_kpa_and_the_mould_keeps_every_particle(gyr150):
    r = gyr150
    t = r.series["time"]
    t_gyr = t > t[0] + 1.0 + 0.2                    # after the ramp and the first 0.2 s
    p = r.series["pressure"][t_gyr]
    # the force-controlled plate: the particles' vertical force on it, averaged over each
    # gyration, is the applied 600 kPa within 2 % (the spec's tolerance); single records
    # oscillate with the plate's own dynamics (PLACEHOLDER plate mass)
    per_gyr = np.array_split(p, 3)
    for chunk in per_gyr:
        assert np.mean(chunk) == pytest.approx(600e3, rel=0.02)
    x = r.sample.sim.state.x
    assert np.all(np.hypot(x[:, 0], x[:, 1]) < 0.025) and np.all(x[:, 2] > 0)
    assert np.all(x[:, 2] < r.height[-1])
    # voids: computed from the plate height (independent formula, §9.3)
    vm = 4 / 3 * math.pi * np.sum((r.sample.stone_radii + r.sample.film_thickness) ** 3)
    np.testing.assert_allclose(r.air_voids, 1 - vm / (math.pi / 4 * 0.05**2 * r.height), rtol=1e-12)
    assert np.all(np.diff(r.air_voids) < 0)         # every gyration compacts the loose sample


def test_gyratory_records_every_gyration_and_the_inertial_number(gyr150):
    r = gyr150
    np.testing.assert_array_equal(r.gyration, np.arange(4))
    assert r.parameters["mass_scaling"] >= 1 and r.checks["inertial_number"] <= 1e-3
    assert sorted(r.force_distributions) == [1, 3]
    f = r.force_distributions[3]
    assert f.size > 100 and np.all(np.diff(f) >= 0) and f[0] > 0


def test_gyratory_records_the_stone_wall_contacts_of_d15(gyr150):
    from dem_asphalt.analysis import normalised_wall_forces

    r = gyr150
    assert sorted(r.wall_force_distributions) == sorted(r.stone_wall_force_distributions) == [1, 3]
    # the last record is the run's end state (no step after it); the measure itself is tested
    # against a resting sphere's weight and filmed stones over a floor (test_analysis_io)
    np.testing.assert_array_equal(r.wall_force_distributions[3], normalised_wall_forces(r.sample.sim))
    np.testing.assert_array_equal(r.stone_wall_force_distributions[3],
                                  normalised_wall_forces(r.sample.sim, "stone"))
    for g in (1, 3):
        walls, stone = r.wall_force_distributions[g], r.stone_wall_force_distributions[g]
        # 200 stones in a 50 mm mould: dozens touch the floor, the cylinder and the plate
        assert walls.size > 30 and np.all(walls > 0) and np.all(np.diff(walls) >= 0)
        assert 0 < stone.size <= walls.size and np.all(np.isin(stone, walls))
        d15 = r.d15_forces(g)
        assert d15.size == r.stone_force_distributions[g].size + stone.size
        np.testing.assert_array_equal(d15, np.sort(np.r_[r.stone_force_distributions[g], stone]))
        assert r.d15_forces(g, "all").size == r.force_distributions[g].size + walls.size
    with pytest.raises(ValueError, match="gyration = 2 was not recorded"):
        r.d15_forces(2)
    with pytest.raises(ValueError, match="contacts"):
        r.d15_forces(3, "walls")


def test_a_result_saves_its_folder(gyr150, tmp_path):
    import csv
    import json

    out = gyr150.save(tmp_path / "run", extra={"note": "api"})
    for name in ("parameters.json", "gyratory.csv", "timeseries.csv", "air_voids.png", "final.vtk",
                 "sample.png", "contact_forces.png", "contact_forces_gyration003.csv",
                 "wall_contact_forces_gyration003.csv", "stone_wall_contact_forces_gyration003.csv"):
        assert (out / name).stat().st_size > 0, name
    params = json.loads((out / "parameters.json").read_text())
    assert params["note"] == "api" and params["seed"] == 2019
    assert params["checks"]["particles_outside_mould"] == 0
    with open(out / "gyratory.csv") as f:
        rows = list(csv.DictReader(f))
    # the CSV holds the result's own numbers (10 significant digits)
    assert [float(r["air_voids"]) for r in rows] == pytest.approx(list(gyr150.air_voids), rel=1e-9)
    # and the folder reads back into Python: the series, the parameters, the final state
    back = load_results(out)
    assert back.parameters["note"] == "api"
    np.testing.assert_allclose(back.gyratory["air_voids"], gyr150.air_voids, rtol=1e-9)
    np.testing.assert_allclose(back.timeseries["pressure"], gyr150.series["pressure"], rtol=1e-9)
    np.testing.assert_allclose(back.final["x"], gyr150.sample.sim.state.x, rtol=1e-8, atol=1e-12)
    # the frames for ``animate``: the first at the start, the last at the end of the run; the
    # plate in the frames is where the run left it
    from dem_asphalt.frames import load_frames

    fr = load_frames(out)
    assert 50 <= fr["x"].shape[0] <= 120 and fr["meta"]["labels"][0] == "start"
    assert fr["meta"]["labels"][-1] == "gyration 3"
    np.testing.assert_allclose(fr["x"][-1], gyr150.sample.sim.state.x, rtol=1e-6, atol=1e-9)   # float32
    plate = fr["meta"]["walls"][-1][0]
    assert plate["point"][2] == pytest.approx(gyr150.height[-1], rel=1e-12)


@pytest.mark.slow
def test_colder_binder_compacts_more_slowly(gyr150):
    # §9.3 / paper: lower temperature (stiffer binder) -> slower void reduction (the
    # 130 °C PLACEHOLDER binder has a 4x larger G0 and longer relaxation times). One quick sample
    # is a handful of stone chains, and the drop over 3 gyrations moves by a third or more from
    # one sample to the next, so the test averages four samples (seeds) per temperature: with the
    # scene's graded mass scaling (D21) two seeds were not enough (seed 7 at 130 °C drops 5.8
    # %-points, more than either 150 °C sample: ratio 0.87); the four give 0.72. Seven gyratory
    # runs (6.6 min on the slowest CI machine): a slow study; the temperature's effect on the
    # binder itself is tested in test_materials (the 130 and 150 °C sets and the shift between)
    seeds = (7, 11, 12)
    drop150 = np.mean([gyr150.air_voids[0] - gyr150.air_voids[-1]] + [_void_drop(150.0, k) for k in seeds])
    drop130 = np.mean([_void_drop(130.0, k) for k in (2019, *seeds)])
    assert drop130 < 0.8 * drop150


def _solid_fraction(x, radius, core_radius, z0, z1, points=100_000, seed=0):
    """Monte Carlo volume fraction of the spheres inside the cylinder rho < core_radius,
    z0 < z < z1 (points uniform in it; one point is solid if it lies in any sphere)."""
    rng = np.random.default_rng(seed)
    rr = core_radius * np.sqrt(rng.random(points))
    a = 2 * np.pi * rng.random(points)
    p = np.c_[rr * np.cos(a), rr * np.sin(a), z0 + (z1 - z0) * rng.random(points)]
    solid = np.zeros(points, dtype=bool)
    for k in range(0, points, 5000):
        d2 = np.sum((p[k:k + 5000, None, :] - x[None, :, :]) ** 2, axis=2)
        solid[k:k + 5000] = np.any(d2 < radius[None, :] ** 2, axis=1)
    return solid.mean()


def test_binder_free_frictionless_control_packs_near_random_close_packing():
    # bare elastic spheres, no friction, no binder, under 600 kPa: the solid fraction of the core
    # of the mould (one mean diameter away from the walls, floor and plate, where the wall
    # ordering fades) lies in the random-close-packing range of polydisperse spheres, 0.60-0.68
    # (Monte Carlo with 1e5 points: +-0.0015 statistical error)
    r = GyratoryCompaction(sma(), 150.0, law=lambda m: hertz_control_law(m, friction=0.0),
                           n_stones=300, gyrations=1).run(progress=False)
    st = r.sample.sim.state
    d = 2 * st.radius.mean()
    phi = _solid_fraction(st.x, st.radius, 0.025 - d, d, r.height[-1] - d)
    assert 0.60 < phi < 0.68


@pytest.fixture(scope="module")
def cft():
    # 1 mm of travel: the balance holds at every step; the quick size's 5 mm are 20 s of test
    return {0.06: CompactionFlowTest(sma(0.06), 150.0, travel=1e-3).run(progress=False)}


def test_cft_strip_force_balances_the_walls_and_the_weight(cft):
    r = cft[0.06]
    sim = r.sample.sim
    # Newton's third law closes the books: pair forces cancel, so the net vertical force on all
    # particles is the weight plus what the walls (box and strip) push; the strip force the scene
    # reports must be the one that enters this balance (to round-off)
    on_walls = sum(float(sim.wall_force(k)[2]) for k in range(len(sim.walls)))
    weight = float(np.sum(sim.state.mass)) * 9.81
    net = float(np.sum(sim.force[:, 2]))
    strip = float(sim.wall_force(len(sim.walls) - 1)[2])
    assert net == pytest.approx(-on_walls - weight, abs=1e-9 * abs(strip))
    assert r.pressure[-1] * r.parameters["strip_area_m2"] == pytest.approx(strip, rel=1e-12)
    # and the sample is nearly at rest: the net force is a small part of the strip force
    assert abs(net) < 0.05 * abs(strip)
    assert r.checks["particles_outside_box"] == 0


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="not reproduced by this build: the medium study's CFT runs "
                   "(data/reproduction/medium, the same seeded 1200-stone box, 12 mm of travel) give a "
                   "mean strip pressure over the first 8 mm of 25.6 kPa at 4 % and 199 kPa at 6 % binder")
def test_more_binder_gives_a_more_compliant_cft_and_less_uplift():
    # paper: more binder -> a more compliant response and a smaller uplift. A quick box has only
    # a handful of stones under its strip, whose arrangement decides the pressure, so this runs
    # on a larger box (1200 stones, 100 x 60 mm, 30 mm strip): the mean strip pressure over
    # 8 mm of travel and the final uplift, 6 % against 4 % binder. An earlier build's notebook 10
    # reported the paper's order in this box; on this build the 6 % box is the stiffer (the
    # xfail's reason)
    runs = {b: CompactionFlowTest(sma(b), 150.0, length=0.1, width=0.06, strip_length=0.03,
                                  n_stones=1200, travel=8e-3).run(progress=False) for b in (0.04, 0.06)}
    assert np.mean(runs[0.06].pressure) < np.mean(runs[0.04].pressure)
    assert runs[0.06].uplift[-1] < runs[0.04].uplift[-1]


def test_creep_deforms_fast_then_levels_off():
    r = CreepTest(sma(), 150.0, n_stones=200, hold_time=3.0).run(progress=False)
    e_ramp = np.interp(1.5, r.time, r.strain)
    assert e_ramp > 0.01
    # paper: with the new model the strain is essentially constant after the first ~2 s
    assert r.strain[-1] - np.interp(2.0, r.time, r.strain) < 0.1 * e_ramp
    assert r.checks["pressure_mean_deviation"] == pytest.approx(0.0, abs=0.02)


def test_burgers_creep_keeps_flowing_where_the_new_model_levels_off():
    # paper (§9.4): with Burgers contacts, rapid deformation then nearly linear growth
    # (the Maxwell dashpots flow under a held load); the same sample with the new model is
    # flat after ~2 s (test above). PLACEHOLDER Burgers values (Kelvin time 1 s)
    law = BurgersContact(maxwell_modulus=5e7, maxwell_viscosity=5e8, kelvin_modulus=2e7,
                         kelvin_viscosity=2e7)
    r = CreepTest(sma(), 150.0, n_stones=200, hold_time=3.0, law=law).run(progress=False)
    assert r.parameters["law"] == "burgers" and r.parameters["fracture"] is False
    assert r.parameters["particles"] == "bare stones"               # D16
    e2 = np.interp(2.0, r.time, r.strain)
    late = r.strain[-1] - e2                         # 2 s of the hold after t = 2 s
    mid = e2 - np.interp(1.5, r.time, r.strain)      # half a second before it
    assert late > 0.03 * e2                          # still flowing
    assert late < 4 * mid                            # slowing, not accelerating: no collapse
    assert r.checks["particles_outside_mould"] == 0


def test_cft_runs_with_the_burgers_law():
    # the comparison model on the CFT sample: it runs, the strip pushes into the sample (a
    # positive pressure once it has met the stones) and the parameters say which law ran. The
    # travel is 8 mm, not the quick 5: a Burgers bed creeps away under its own weight, and the
    # strip of this sample meets it after about 6 mm at the Burgers step (2.4 mm at the step before)
    law = BurgersContact(maxwell_modulus=5e7, maxwell_viscosity=5e8, kelvin_modulus=2e7,
                         kelvin_viscosity=2e7)
    r = CompactionFlowTest(sma(), 150.0, size="quick", travel=0.008, law=law).run(progress=False)
    assert r.parameters["law"] == "burgers"
    assert r.pressure.max() > 0 and np.all(np.isfinite(r.pressure))
    assert r.parameters["dt"] == r.parameters["dt_contact_limit"]     # the step rule set the step


def test_law_option_takes_a_law_or_a_factory():
    with pytest.raises(ValueError, match="law = 'yes'"):
        GyratoryCompaction(sma(), 150.0, n_stones=20, gyrations=1, law="yes")
    with pytest.raises(ValueError, match="fracture = True"):
        GyratoryCompaction(sma(), 150.0, n_stones=20, gyrations=1, law=BurgersContact(),
                           fracture=True).run(progress=False)


@pytest.mark.parametrize("kwargs, name", [
    ({"pressure": -1.0}, "pressure"), ({"speed_rev_s": 0.0}, "speed_rev_s"),
    ({"gyrations": 0}, "gyrations"), ({"diameter": -0.1}, "diameter"), ({"size": "huge"}, "size"),
    ({"force_gyrations": (7,)}, "force_gyrations"), ({"tilt_deg": 0.0}, "tilt_deg"),
    ({"n_stones": 0}, "n_stones"), ({"n_stones": 2.5}, "n_stones")])
def test_gyratory_rejects_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=name):
        GyratoryCompaction(sma(), 150.0, **kwargs)


def test_a_temperature_outside_the_binder_table_is_refused_at_construction():
    with pytest.raises(ValueError, match="temperature_c = 500"):
        GyratoryCompaction(sma(), 500.0)
    with pytest.raises(ValueError, match="temperature_c = 500"):
        CompactionFlowTest(sma(), 500.0)
    GyratoryCompaction(sma(), 500.0, law=BurgersContact())     # a law of one's own: any temperature


def test_a_sample_that_does_not_fit_is_refused():
    with pytest.raises(ValueError, match="does not fit"):
        GyratoryCompaction(sma(), 150.0, diameter=0.012, n_stones=20, gyrations=1).run(progress=False)


@pytest.mark.parametrize("kwargs, name", [
    ({"speed": -1e-3}, "speed"), ({"travel": 0.0}, "travel"), ({"strip_length": 0.2}, "strip_length")])
def test_cft_rejects_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=name):
        CompactionFlowTest(sma(), 150.0, **kwargs)


def test_creep_rejects_gyration_options():
    with pytest.raises(ValueError, match="gyrations"):
        CreepTest(sma(), 150.0, gyrations=3)
    with pytest.raises(ValueError, match="hold_time"):
        CreepTest(sma(), 150.0, hold_time=-1.0)


def test_weak_stones_fracture_during_gyration_the_same_whatever_the_check_interval():
    # stones at 8 % of their Weibull strengths fracture in the ramp and during the gyration. The
    # kernel stops at the step a stone contact exceeds sigma_F R0s^2 with a fracture direction
    # and opens and closes the planes at every step, so the engine's periodic check (every 1000
    # steps by default, 50 before) finds nothing new: checks every step give the same run bit
    # for bit.
    # Before, the plane states changed only at the periodic check and the count moved with it
    # (46 fractures at every 50 steps, 30 at every step; docs/physics.md §6.2).
    scene = GyratoryCompaction(sma(), 150.0, n_stones=100, gyrations=1, seed=5)
    smp = scene.prepare(progress=False)
    smp.sim.state.strength = smp.sim.state.strength * 0.08
    runs = {}
    assert smp.sim.fracture_every == 1000                      # the default
    for every in (1000, 1):
        s = dataclasses.replace(smp, sim=smp.sim.copy())
        s.sim.fracture_every = every
        runs[every] = (scene.run(progress=False, sample=s), s.sim)
    (rd, simd), (r1, sim1) = runs[1000], runs[1]
    assert 0 < rd.fractured[0] < rd.fractured[-1]          # in the ramp, and more gyrating
    assert simd.fracture_events == sim1.fracture_events
    np.testing.assert_array_equal(rd.fractured, r1.fractured)
    np.testing.assert_array_equal(simd.state.x, sim1.state.x)


def test_gyratory_runs_a_given_sample_at_an_explicit_dt_and_refuses_one_above_the_critical_step():
    # the speed-against-error table runs one settled sample at several dt
    # (benchmarks/gyratory_levers.py): with a sample, an explicit dt is the test's time step, the
    # steps of a gyration follow from it, and the settling's dt is kept beside it
    scene = GyratoryCompaction(sma(), 150.0, n_stones=100, gyrations=1, seed=7)
    smp = scene.prepare(progress=False)
    dt0 = smp.sim.dt
    par0 = copy.deepcopy(smp.parameters)      # the runs below write into the sample's record
    limit = smp.sim.law.critical_time_step(smp.sim.state)["stiffness"]
    half = GyratoryCompaction(sma(), 150.0, n_stones=100, gyrations=1, seed=7, dt=0.5 * dt0)
    s = dataclasses.replace(smp, sim=smp.sim.copy())
    r = half.run(progress=False, sample=s)
    assert s.sim.dt == 0.5 * dt0
    assert r.parameters["dt"] == 0.5 * dt0 and r.parameters["settle_dt"] == dt0
    assert r.parameters["steps_per_gyration"] == round(1.0 / (0.5 * 0.5 * dt0))   # 0.5 rev/s
    assert np.isfinite(r.air_voids).all() and r.air_voids[-1] < r.air_voids[0]
    # the stiffest contact met, stable (below 4), and the headroom it leaves for dt
    ratio = r.checks["stiffness_ratio_max"]
    assert 0.0 < ratio < 4.0
    assert r.checks["dt_headroom"] == pytest.approx(2.0 / math.sqrt(ratio), rel=1e-12)
    too_big = GyratoryCompaction(sma(), 150.0, n_stones=100, gyrations=1, seed=7, dt=1.5 * limit)
    with pytest.raises(ValueError, match=r"dt = .* outside the valid range"):
        too_big.run(progress=False, sample=dataclasses.replace(smp, sim=smp.sim.copy()))
    # dt_safety of its own: the step is that share of the normal estimate, so twice the default's
    # share is twice the default's step (the settling ran at 0.2); one above the stiffest
    # spring's estimate (the Mindlin spring of the film, 0.56 of the normal one) is refused
    # before anything runs, and the sample is left as it was
    assert par0["dt_safety"] == 0.2
    double = GyratoryCompaction(sma(), 150.0, n_stones=100, gyrations=1, seed=7, dt_safety=0.4)
    s = dataclasses.replace(smp, sim=smp.sim.copy(), parameters=copy.deepcopy(par0))
    double._rescale(s)
    assert s.sim.dt == pytest.approx(2.0 * dt0, rel=1e-15)
    assert (s.parameters["dt_safety"], s.parameters["settle_dt"]) == (0.4, dt0)
    unstable = GyratoryCompaction(sma(), 150.0, n_stones=100, gyrations=1, seed=7, dt_safety=0.6)
    s = dataclasses.replace(smp, sim=smp.sim.copy(), parameters=copy.deepcopy(par0))
    with pytest.raises(ValueError, match=r"dt_safety = 0.6 is outside the valid range \(0, 0.5\d*\]"):
        unstable.run(progress=False, sample=s)
    assert (s.sim.dt, s.sim.state.mass_scaling) == (dt0, smp.sim.state.mass_scaling)


def test_the_step_is_its_share_of_the_normal_estimate_and_never_above_the_stiffest_spring():
    # hand-made estimates [s]: 0.4 x 10 us = 4 us; the stiffest spring's 5.6 us caps the share at
    # 0.56 (refused above it, not clipped); a law's contact step (Burgers) is an upper bound; a
    # law with only an overall estimate takes its share of that
    est = {"normal": 1e-5, "tangential": 5.6e-6, "stiffness": 5.6e-6}
    assert safe_step(0.4, est) == pytest.approx(4e-6, rel=1e-15)
    assert safe_step(0.55, est) == pytest.approx(5.5e-6, rel=1e-15)
    with pytest.raises(ValueError, match=r"dt_safety = 0.6 is outside the valid range \(0, 0.56\]"):
        safe_step(0.6, est)
    assert safe_step(0.4, {**est, "contact": 1e-6}) == 1e-6
    assert safe_step(0.5, {"stiffness": 2e-5}) == pytest.approx(1e-5, rel=1e-15)
    for bad in (0.0, -0.2, 1.5, math.nan):
        with pytest.raises(ValueError, match="dt_safety"):
            safe_step(bad, est)
