"""The paper's study on Dask (dem_asphalt.study): the plan, a small study on a local cluster and
on a separately started scheduler with two workers (the same numbers), resuming, faults, and the
Burgers calibration as a task of the study."""

import json
import os
import shutil
import subprocess
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from dem_asphalt.study import (
    BURGERS,
    Run,
    _calibration_key,
    _safe_execute,
    calibrate,
    calibration_runs,
    execute,
    load_study,
    plan,
    platform_label,
    platform_record,
    run_study,
    write_report,
)

#: the committed studies (data/reproduction/)
DATA = Path(__file__).resolve().parents[1] / "data" / "reproduction"

#: the small study's calibration budget: three evaluations (a first simplex is five), so the
#: fit is short; what is tested is the wiring, not the quality of the fit (test_calibration)
BUDGET = {"max_evaluations": 3}


def test_plan_runs_a_run_two_figures_need_once():
    figs = plan("quick")
    keys5 = {r.key for r in figs["fig5"]}
    keys6 = {r.key for r in figs["fig6"]}
    assert len(keys5) == 8 and len(keys6) == 3
    assert len(keys5 & keys6) == 2           # SMA11 4 % and 6 % at 150 °C serve both figures
    burgers = [r for r in figs["fig6"] if r.law == "burgers"]
    assert len(burgers) == 1                 # one Burgers line for both binder contents
    assert dict(burgers[0].constants) == BURGERS


def test_a_run_without_law_constants_keeps_the_key_it_had_before_they_existed():
    # the key of the quick study's SMA11 6 % gyratory run, as the committed quick report
    # (data/reproduction/quick/report.md) lists it: written before Run had the constants field
    run = next(r for r in plan("quick")["fig6"] if r.binder_content == 0.06 and r.law == "binder_film")
    assert run.key == "22f0cbfa2e99c03b"
    given = dict(BURGERS, maxwell_modulus=1e8)
    b1 = next(r for r in plan("quick", ["fig6"])["fig6"] if r.law == "burgers")
    b2 = next(r for r in plan("quick", ["fig6"], burgers=given)["fig6"] if r.law == "burgers")
    assert b1.key != b2.key                  # the constants are part of a Burgers run's key


def test_bad_options_are_refused():
    with pytest.raises(ValueError, match="only"):
        plan("quick", ["fig9"])
    with pytest.raises(ValueError, match="size"):
        plan("huge")
    with pytest.raises(ValueError, match="burgers"):
        plan("quick", burgers={"maxwell_modulus": 1e7})
    with pytest.raises(ValueError, match=r"burgers\['kelvin_modulus'\]"):
        plan("quick", burgers=dict(BURGERS, kelvin_modulus=-1.0))
    with pytest.raises(ValueError, match="burgers"):
        run_study("quick", ["fig7"], "unused", burgers="guess")
    with pytest.raises(ValueError, match="max_evaluations"):
        run_study("quick", ["fig7"], "unused", calibration={"max_evaluations": 0})
    with pytest.raises(ValueError, match="tolerance"):
        run_study("quick", ["fig7"], "unused", calibration={"tolerance": -0.1})
    with pytest.raises(ValueError, match="workers"):
        run_study("quick", ["fig7"], "unused", workers=0)
    with pytest.raises(ValueError, match="constants"):
        execute(Run("creep", "SMA11", 0.06, 150.0, "burgers", (("n_stones", 20),)))


def test_a_failing_run_is_reported_with_its_parameters():
    res = _safe_execute(Run("creep", "NOPE", 0.06, 150.0, "binder_film", (("n_stones", 20),)), 1)
    assert "error" in res and res["run"]["gradation"] == "NOPE"


@pytest.fixture(scope="module")
def local_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    return out, run_study("quick", ["fig7"], out, workers=2, stones=60, calibration=BUDGET, progress=False)


def test_a_small_study_on_a_local_cluster_writes_its_report(local_study):
    out, res = local_study
    # the two creep runs of fig7 and the calibration's two binder-film target runs
    assert not res.failed and len(res.results) == 4 and res.skipped == 0
    report = (out / "report.md").read_text()
    assert "creep: binder-film model levels off" in report and "| fig7 |" in report
    assert (out / "fig7_creep.png").stat().st_size > 0
    runs = [json.loads(p.read_text()) for p in (out / "runs").glob("*.json")]
    laws = sorted((r["run"]["scene"], r["run"]["law"]) for r in runs)
    assert laws == [("creep", "binder_film"), ("creep", "burgers"), ("gyratory", "binder_film"),
                    ("gyratory", "binder_film")]
    assert all(r["parameters"]["n_stones"] == 60 and r["parameters"]["seed"] == 2019 for r in runs)
    # each run's row carries the mass scaling and relaxation number the run recorded (a Burgers
    # run has no film, so no relaxation number)
    for r in runs:
        row = next(line for line in report.splitlines() if f"| {r['key']} |" in line)
        s_cell, rx_cell = (c.strip() for c in row.split("|")[5:7])
        par = r["parameters"]
        assert float(s_cell) == pytest.approx(par["mass_scaling"], rel=1e-3)
        if r["run"]["law"] == "burgers":
            assert rx_cell == "none (no film)"
        else:
            assert par["relaxation_number"] > 0 and float(rx_cell) == pytest.approx(
                par["relaxation_number"], rel=0.05)


def test_the_burgers_runs_use_the_constants_the_calibration_found(local_study):
    out, res = local_study
    fit = res.calibration
    assert fit is not None and fit["evaluations"] == BUDGET["max_evaluations"]
    assert len(list((out / "calibration").glob("*.json"))) == 1
    burgers = [r for r in res.results.values() if r["run"]["law"] == "burgers"]
    assert len(burgers) == 1 and dict(burgers[0]["run"]["constants"]) == fit["constants"]
    # the fit's target is the mean air-void change of its two binder-film runs, recomputed here
    targets = [res.results[k]["air_voids"] for k in fit["targets"]]
    want = np.mean([np.subtract(a, a[0]) for a in targets], axis=0)
    np.testing.assert_allclose(fit["target"], want, rtol=0, atol=1e-15)
    # the stored best curve is what a Burgers run with the stored constants gives (run again here)
    again = execute(Run(**{**fit["template"], "options": tuple(map(tuple, fit["template"]["options"])),
                           "constants": tuple(sorted(fit["constants"].items()))}))
    av = np.asarray(again["air_voids"])
    np.testing.assert_array_equal(av - av[0], fit["fitted"])
    rms = float(np.sqrt(np.mean((np.asarray(fit["fitted"]) - want) ** 2)))
    assert rms == pytest.approx(fit["rms"], rel=1e-12)
    assert "calibrated in this study" in (out / "report.md").read_text()
    assert (out / "fig6c_burgers_calibration.png").stat().st_size > 0


def test_a_study_folder_is_read_back_with_the_constants_it_used(local_study):
    out, res = local_study
    figures, results, fit = load_study(out)
    assert list(figures) == ["fig7"] and fit == res.calibration
    burgers = next(r for r in figures["fig7"] if r.law == "burgers")
    assert dict(burgers.constants) == res.calibration["constants"] and burgers.key in results
    assert all(r.key in results for r in figures["fig7"])


def test_given_burgers_constants_need_no_calibration(tmp_path):
    given = dict(BURGERS, maxwell_viscosity=1e9)
    (tmp_path / "failed.json").write_text("[]")      # an earlier start's failures (none here now)
    res = run_study("quick", ["fig7"], tmp_path, workers=1, stones=30, burgers=given, progress=False)
    # no calibration and none of its target runs: just the two creep runs
    assert not res.failed and res.calibration is None and len(res.results) == 2
    assert not (tmp_path / "failed.json").exists()
    assert not (tmp_path / "calibration").exists()
    b = next(r for r in res.results.values() if r["run"]["law"] == "burgers")
    assert dict(b["run"]["constants"]) == given
    assert "given by the user" in (tmp_path / "report.md").read_text()


def test_a_study_started_again_runs_nothing_it_has(local_study, monkeypatch):
    import dask.distributed

    def no_cluster(*args, **kw):
        raise AssertionError("a cluster was started for a study that has all its runs")

    monkeypatch.setattr(dask.distributed, "LocalCluster", no_cluster)
    out, _ = local_study
    again = run_study("quick", ["fig7"], out, workers=2, stones=60, calibration=BUDGET, progress=False)
    assert again.skipped == 4 and len(again.results) == 4
    assert again.calibration["constants"] == local_study[1].calibration["constants"]


class Stopped(Exception):
    pass


def test_a_study_stopped_in_the_middle_of_a_run_continues_it_from_its_checkpoint(local_study, tmp_path,
                                                                                monkeypatch):
    # the reference is the same run (same key) made in one piece by the local study; zero
    # tolerance: the continued run makes the very same floating-point operations (scenes'
    # checkpoints, tests/test_checkpoints.py)
    from dem_asphalt.scenes.checkpoints import SceneCheckpoint

    _, ref = local_study
    run = next(r for r in plan("quick", ["fig7"], stones=60)["fig7"] if r.law == "binder_film")
    out = tmp_path / "stopped"
    real, seen = SceneCheckpoint.write, []

    def write_then_stop(self, sim, state, frames=None):
        real(self, sim, state, frames)
        if state["phase"] == "test" and state["run"]["stage"] == "hold":
            seen.append(1)
            if len(seen) == 40:                   # 0.4 s into the hold: the process dies here
                raise Stopped
    monkeypatch.setattr(SceneCheckpoint, "write", write_then_stop)
    with pytest.raises(Stopped):
        execute(run, 1, out / "checkpoints", 0.0)
    monkeypatch.undo()
    assert (out / "checkpoints" / f"{run.key}.npz").is_file()
    monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    res = run_study("quick", ["fig7"], out, workers=1, stones=60, burgers="placeholder",
                    checkpoint_every=0.0, progress=False)
    got = res.results[run.key]
    # one worker on this machine: its runs choose up to every core (Dask's nanny sets
    # OMP_NUM_THREADS = 1 in its workers, and in the process that starts them, where it is put back)
    cores = os.cpu_count() or 1
    assert got["threads"] == {"fixed": cores == 1, "max": cores}
    assert "OMP_NUM_THREADS" not in os.environ
    # where the run stood, in its log: the continued piece, and its lines to the end of the hold
    log = (out / "logs" / f"{run.key}.log").read_text()
    assert f"key {run.key}: continued from its checkpoint" in log
    if not os.environ.get("TQDM_DISABLE"):
        assert "creep: 100 %" in log
    assert not res.failed and got["parameters"]["resumed_from_checkpoint"] == 1
    np.testing.assert_array_equal(got["strain"], ref.results[run.key]["strain"])
    np.testing.assert_array_equal(got["time"], ref.results[run.key]["time"])
    pieces = got["parameters"]["made_on"]
    assert [p["began"] for p in pieces] == ["start", "hold"] and pieces[1]["after_s"] > 0.0
    assert got["wall_time_s"] > pieces[1]["after_s"]         # the time before the stop is counted
    # the Burgers run wrote checkpoints at every chance too and deleted them; nothing is left
    assert not (out / "checkpoints").exists()
    with pytest.raises(ValueError, match=r"checkpoint_every = -1\.0 s is outside the valid range"):
        run_study("quick", ["fig7"], out, checkpoint_every=-1.0)


def _start_scheduler(tmp_path):
    sched_file = tmp_path / "scheduler.json"
    proc = subprocess.Popen(["dask", "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                             "--scheduler-file", str(sched_file)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    for _ in range(200):
        if sched_file.exists() and sched_file.stat().st_size:
            break
        time.sleep(0.1)
    return proc, json.loads(sched_file.read_text())["address"]


@pytest.mark.skipif(shutil.which("dask") is None, reason="the dask command comes with the package")
def test_the_same_study_on_a_started_scheduler_and_two_workers_gives_the_same_numbers(local_study,
                                                                                      tmp_path):
    _, ref = local_study
    sched, address = _start_scheduler(tmp_path)
    procs = [sched]
    try:
        procs.append(subprocess.Popen(["dask", "worker", address, "--nworkers", "2", "--nthreads", "1",
                                       "--no-dashboard"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        res = run_study("quick", ["fig7"], tmp_path / "remote", scheduler=address, stones=60,
                        calibration=BUDGET, progress=False)
    finally:
        for p in procs[::-1]:
            p.terminate()
            p.wait(timeout=30)
    assert not res.failed and set(res.results) == set(ref.results)
    assert res.calibration["constants"] == ref.calibration["constants"]
    for key, got in res.results.items():
        name = "strain" if got["run"]["scene"] == "creep" else "air_voids"
        np.testing.assert_array_equal(got[name], ref.results[key][name])


@pytest.mark.skipif(shutil.which("dask") is None, reason="the dask command comes with the package")
def test_a_worker_killed_mid_run_costs_nothing_but_time(local_study, tmp_path):
    import signal
    import threading

    from dask.distributed import Client

    _, ref = local_study
    sched, address = _start_scheduler(tmp_path)
    # two workers without nannies, so that a killed one stays dead
    workers = [subprocess.Popen(["dask", "worker", address, "--nthreads", "1", "--no-nanny",
                                 "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
               for _ in range(2)]
    box = {}
    try:
        watcher = Client(address, timeout="10s")
        watcher.wait_for_workers(2, timeout=60)
        # checkpoints at every chance: the run of the killed worker continues from its last one
        study = threading.Thread(target=lambda: box.update(res=run_study(
            "quick", ["fig7"], tmp_path / "killed", scheduler=address, stones=60, burgers="placeholder",
            checkpoint_every=0.0, progress=False)))
        study.start()
        ck, victim, held = tmp_path / "killed" / "checkpoints", None, None
        for _ in range(1200):         # a worker whose run has written a checkpoint (a busy machine
            for w, keys in watcher.processing().items():     # can take seconds to get there)
                wrote = [k for k in keys if (ck / f"{k.removeprefix('run-')}.npz").is_file()]
                if wrote:
                    victim, held = w, wrote[0]
                    break
            if victim is not None:
                break
            time.sleep(0.05)
        assert victim is not None, "no run was seen on a worker with a checkpoint written"
        pid = watcher.run(os.getpid, workers=[victim])[victim]
        os.kill(pid, signal.SIGKILL)
        study.join(timeout=600)
        assert not study.is_alive()
        watcher.close()
    finally:
        for p in [*workers, sched]:
            if p.poll() is None:
                p.terminate()
                p.wait(timeout=30)
    assert sum(p.returncode == -signal.SIGKILL for p in workers) == 1     # one worker was killed
    res = box["res"]
    assert not res.failed and len(res.results) == 2
    # the binder-film creep run is the same run as the local study's (same key): the same numbers
    key = next(k for k, r in res.results.items() if r["run"]["law"] == "binder_film")
    np.testing.assert_array_equal(res.results[key]["strain"], ref.results[key]["strain"])
    # the killed worker's run was run again from its checkpoint, not from the start
    killed = res.results[held.removeprefix("run-")]["parameters"]
    assert killed["resumed_from_checkpoint"] == 1 and len(killed["made_on"]) == 2
    assert not (tmp_path / "killed" / "checkpoints").exists()


def test_a_scheduler_that_does_not_answer_is_refused_within_seconds(tmp_path):
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="does not answer"):
        run_study("quick", ["fig7"], tmp_path, scheduler="tcp://127.0.0.1:9", stones=20, progress=False)
    assert time.perf_counter() - t0 < 30


@pytest.mark.slow
def test_the_quick_study_runs_every_figure(tmp_path):
    res = run_study("quick", None, tmp_path, progress=False)
    assert not res.failed
    report = (tmp_path / "report.md").read_text()
    assert report.count("| fig") >= 15 and "not run" not in report


def _fig6_records(walls: bool) -> tuple[dict, dict]:
    """fig6 of the quick plan with hand-made gyratory records: the binder-film SMA11 6 % run's
    stone-stone forces 1..9 MPa, Burgers' 2..18 (median ratio 2); the wall forces 100 MPa (film)
    and 1 MPa (Burgers), so that counting them moves every median and the film's maximum."""
    figs = plan("quick", ["fig6"])
    mpa = np.arange(1.0, 10.0) * 1e6
    results = {}
    for r, scale, wall in zip(figs["fig6"], (1.0, 1.0, 2.0), (100e6, 100e6, 1e6), strict=True):
        rec = {"gyration": [0, 5], "air_voids": [0.30, 0.25], "fractured": [0, 0],
               "forces_last": list(scale * mpa), "stone_forces_last": list(scale * mpa[3:])}
        if walls:
            rec.update(wall_forces_last=[wall] * 9, stone_wall_forces_last=[wall] * 9)
        results[r.key] = rec
    return figs, results


def test_the_force_claims_count_the_stone_wall_contacts_where_the_runs_recorded_them():
    from dem_asphalt.study import claims

    def rows(walls):
        return {c["claim"]: c["ours"] for c in claims(*_fig6_records(walls))}

    old = rows(False)              # runs made before the wall records: stone-stone contacts only
    assert old["median F/R0s^2, Burgers over binder-film model"] == "2"
    assert old["median F/R0s^2, Burgers over binder-film model, stone-bearing contacts only (D15)"] == "2"
    assert old["F_max/R0s^2 at the last gyration, binder-film model vs Burgers"] == "9 vs 18 MPa"
    new = rows(True)               # D15: nine more contacts each, at 100 MPa (film) and 1 MPa
    where = ", stone-stone and stone-wall"
    # film: median of 1..9 and nine 100s = (9 + 100)/2 = 54.5 MPa; Burgers: of 2, 4, .., 18
    # and nine 1s = (1 + 2)/2 = 1.5 MPa; 1.5/54.5 = 0.0275
    assert new["median F/R0s^2, Burgers over binder-film model" + where] == "0.028"
    # stone-bearing: film 4..9 and nine 100s (15 values, the 8th: 100); Burgers 8, .., 18 and
    # nine 1s (the 8th: 1): 0.01
    assert new["median F/R0s^2, Burgers over binder-film model, stone-bearing contacts only (D15)"
               + where] == "0.01"
    assert new["F_max/R0s^2 at the last gyration, binder-film model vs Burgers" + where] == "100 vs 18 MPa"


# --- ensembles: several seeds -------------------------------------------------------------------
def test_an_ensemble_plan_runs_every_figure_once_per_seed_with_the_single_seed_keys():
    from dem_asphalt.study import seeds_of

    ens = plan("quick", ["fig4", "fig7"], seeds=[7, 2019, 3])
    assert seeds_of(ens) == [7, 2019, 3] and len(ens["fig4"]) == 6 and len(ens["fig7"]) == 6
    # an ensemble's runs are the single-seed studies' runs: a committed or earlier study's runs of
    # one seed are found done by an ensemble that includes the seed
    one = plan("quick", ["fig4", "fig7"], seed=2019)
    assert {r.key for r in one["fig4"] + one["fig7"]} <= {r.key for r in ens["fig4"] + ens["fig7"]}
    assert [r.key for r in plan("quick", seeds=[2019])["fig6"]] == [r.key for r in plan("quick")["fig6"]]
    for bad in ([], [1, 1], [-1], [True, 2], [1.5]):
        with pytest.raises(ValueError, match="seeds"):
            plan("quick", seeds=bad)
    with pytest.raises(ValueError, match="seed = -3"):
        plan("quick", seed=-3)


def _synthetic(figures, rng):
    """Hand-made summaries for every run of a plan, drawn at random so that each claim's verdict
    comes out both ways across the runs (the margins' signs are tested against the verdicts)."""
    res = {}
    for r in (r for rs in figures.values() for r in rs):
        if r.scene == "cft":
            p = rng.uniform(1e3, 5e3)
            res[r.key] = {"pressure": [0.5 * p, 1.5 * p], "uplift": list(rng.uniform(-1e-3, 1e-3, 3))}
        elif r.scene == "gyratory":
            mpa = rng.uniform(1e6, 3e7, 12)
            res[r.key] = {"parameters": {"n_stones": 300}, "gyration": [0, 5],
                          "air_voids": [0.3, 0.3 - rng.uniform(0.01, 0.05)],
                          "fractured": [0, int(rng.integers(0, 7))], "forces_last": list(mpa),
                          "stone_forces_last": list(mpa[:6]), "wall_forces_last": list(mpa[6:]),
                          "stone_wall_forces_last": list(mpa[9:])}
        else:
            late = rng.uniform(0.0, 0.12)
            res[r.key] = {"time": [0.0, 2.0, 4.0], "strain": [0.0, 0.01, 0.01 * (1 + late)]}
    return res


def test_every_claims_margin_has_the_sign_of_its_verdict():
    from dem_asphalt.study import claims

    figs = plan("quick", seeds=list(range(40)))
    rows = claims(figs, _synthetic(figs, np.random.default_rng(5)))
    assert {r["seed"] for r in rows} == set(range(40))
    seen = set()
    for r in rows:
        if r["verdict"].startswith("not resolved"):
            assert r["margin"] is None, r
        else:
            assert (r["margin"] > 0) == (r["verdict"] == "reproduced"), r
            seen.add((r["claim"], r["verdict"]))
    # every claim came out both ways at least once, so each sign rule was exercised
    assert len(seen) == 2 * len({r["claim"] for r in rows})


def _fig4_ensemble(margins):
    """fig4 of an ensemble whose pressure claim has the given margins: with p6 = 1 kPa,
    (p4 - p6) / mean(p4, p6) = m for p4 = (2 + m) / (2 - m) kPa."""
    figs = plan("quick", ["fig4"], seeds=list(range(1, len(margins) + 1)))
    res = {}
    for r in figs["fig4"]:
        m = margins[r.seed - 1]
        p = 1e3 * ((2 + m) / (2 - m) if r.binder_content == 0.04 else 1.0)
        res[r.key] = {"pressure": [p], "uplift": [0.0]}
    return figs, res


@pytest.mark.parametrize("margins, t, verdict", [
    # t_{0.975, n-1} from a table of Student's t: 4.303 (2 degrees of freedom), 3.182 (3)
    ([1.0, 0.5, 1 / 3], 4.302652729911275, "not resolved by 3 seeds (the interval spans 0)"),
    ([1.0, 0.9, 1.1, 1.0], 3.182446305284263, "reproduced"),
    ([-1.0, -0.9, -1.1, -1.0], 3.182446305284263, "not reproduced"),
])
def test_an_ensemble_verdict_is_that_of_the_mean_margins_t_interval(margins, t, verdict):
    from dem_asphalt.study import ensemble_claims

    row = next(r for r in ensemble_claims(*_fig4_ensemble(margins)) if r["claim"].startswith("CFT: more"))
    m = np.asarray(margins)
    assert row["n"] == m.size and row["seeds"] == list(range(1, m.size + 1))
    assert row["mean"] == pytest.approx(m.mean(), rel=1e-12)          # float rounding of p4 only
    half = t * np.sqrt(np.sum((m - m.mean()) ** 2) / (m.size - 1)) / np.sqrt(m.size)
    assert row["half"] == pytest.approx(half, rel=1e-9)               # the table's t has 16 digits
    assert row["verdict"] == verdict
    assert row["reproduced"] == int(np.sum(m > 0))
    # the uplift never rose: no seed resolves it, and the ensemble says so rather than judging
    up = next(r for r in ensemble_claims(*_fig4_ensemble(margins)) if "uplift" in r["claim"])
    assert up["n"] == 0 and up["verdict"] == "not resolved at this size (no seed resolved it)"
    with pytest.raises(ValueError, match="confidence"):
        ensemble_claims(*_fig4_ensemble(margins), confidence=1.0)


def test_an_ensemble_study_calibrates_on_every_seed_and_reports_each_claim_over_the_seeds(tmp_path):
    res = run_study("quick", ["fig7"], tmp_path, workers=2, stones=30, seeds=[5, 6], calibration=BUDGET,
                    progress=False)
    # two creep runs per seed and the calibration's two target runs on each seed's sample
    assert not res.failed and len(res.results) == 8
    fit = res.calibration
    assert fit["seeds"] == [5, 6] and fit["runs_per_evaluation"] == 2 and fit["failed_evaluations"] == 0
    assert sorted(res.results[k]["run"]["seed"] for k in fit["targets"]) == [5, 5, 6, 6]
    # the target is the mean of the four target curves, recomputed here
    curves = [np.subtract(res.results[k]["air_voids"], res.results[k]["air_voids"][0])
              for k in fit["targets"]]
    np.testing.assert_allclose(fit["target"], np.mean(curves, axis=0), rtol=0, atol=1e-15)
    # the fitted curve is the mean of the two seeds' Burgers runs with the fitted constants, run
    # again here outside Dask, one after the other (the sub-tasks gave the same bits)
    template = Run(**{**fit["template"], "options": tuple(map(tuple, fit["template"]["options"]))})
    again = [execute(replace(template, seed=sd, constants=tuple(sorted(fit["constants"].items()))))
             for sd in (5, 6)]
    want = np.mean([np.subtract(a["air_voids"], a["air_voids"][0]) for a in again], axis=0)
    np.testing.assert_array_equal(want, fit["fitted"])
    assert fit["rms"] == pytest.approx(float(np.sqrt(np.mean((want - np.asarray(fit["target"])) ** 2))),
                                       rel=1e-12)
    burgers = [r for r in res.results.values() if r["run"]["law"] == "burgers"]
    assert sorted(r["run"]["seed"] for r in burgers) == [5, 6]
    assert all(dict(r["run"]["constants"]) == fit["constants"] for r in burgers)
    report = (tmp_path / "report.md").read_text()
    assert "## Each claim over 2 seeds (5, 6)" in report and "### Seed by seed" in report
    assert "| creep: binder-film model levels off" in report and report.count("| fig7 |") == 4
    assert "seeds 5, 6: the mean of every seed's curves" in report
    assert f"Made on: {platform_label(platform_record())} (8 runs)" in report
    figures, results, fit = load_study(tmp_path)
    assert [r.seed for r in figures["fig7"]] == [5, 5, 6, 6] and fit == res.calibration
    assert all(r.key in results for r in figures["fig7"])
    assert json.loads((tmp_path / "study.json").read_text())["seeds"] == [5, 6]


def test_one_seed_keeps_the_calibration_key_of_the_committed_studies():
    # the key the quick and medium studies named before they were made again with the Burgers
    # step rule (written before ensembles were calibrated)
    from dem_asphalt.study import CALIBRATION
    # and made before the Burgers step rule (steps_per_contact=None)
    for seeds in (None, [2019]):
        targets, template = calibration_runs(2019, seeds=seeds, steps_per_contact=None)
        assert _calibration_key(targets, template, dict(BURGERS), dict(CALIBRATION)) == "7e0bbb6e06ced488"
    targets, template = calibration_runs(2019)      # the rule is part of the calibration's key
    assert _calibration_key(targets, template, dict(BURGERS), dict(CALIBRATION)) != "7e0bbb6e06ced488"


def test_the_burgers_step_rule_is_part_of_a_burgers_run_s_key_and_nothing_else_s():
    from dem_asphalt.study import STEPS_PER_CONTACT

    old = plan("quick", steps_per_contact=None)
    new = plan("quick")
    for f in old:
        for a, b in zip(old[f], new[f], strict=True):
            if a.law == "burgers":
                assert a.key != b.key and a.steps_per_contact == 0.0
                assert b.steps_per_contact == STEPS_PER_CONTACT == 13.0
            else:
                assert a.key == b.key and b.steps_per_contact == 0.0
    twenty = next(r for r in plan("quick", ["fig7"], steps_per_contact=20)["fig7"] if r.law == "burgers")
    assert twenty.key != next(r for r in new["fig7"] if r.law == "burgers").key
    with pytest.raises(ValueError, match="steps_per_contact"):
        plan("quick", steps_per_contact=-1)


def test_converged_puts_every_gyratory_run_and_the_calibration_at_the_converged_scaling_and_nothing_else():
    default, conv = plan("paper"), plan("paper", converged=True)
    for f in default:
        for a, b in zip(default[f], conv[f], strict=True):
            if a.scene == "gyratory":          # binder film and Burgers: a key of their own
                assert dict(b.options) == {**dict(a.options), "converged": True} and a.key != b.key
            else:                              # the CFT and the creep are not touched
                assert b == a
    assert "converged" not in dict(default["fig6"][0].options)   # the default's keys stay
    targets, template = calibration_runs(2019, converged=True)
    assert all(dict(r.options).get("converged") is True for r in [*targets, template])
    with pytest.raises(ValueError, match="converged"):
        plan("quick", converged="yes")


def test_a_converged_study_run_is_run_converged_and_its_study_json_reads_back(tmp_path):
    tiny = (("diameter", 0.03), ("gyrations", 1), ("n_stones", 40), ("ramp_time", 0.2),
            ("speed_rev_s", 5.0), ("converged", True))
    res = execute(Run("gyratory", "SMA11", 0.06, 150.0, "binder_film", tuple(sorted(tiny))))
    par = res["parameters"]
    assert par["converged"] is True and par["mass_scaling"] == 1.0 and par["dt_safety"] == 0.4
    assert par["settle_mass_scaling"] > 1.0
    spec = {"size": "quick", "only": ["fig6"], "stones": None, "seed": 2019, "burgers": "given",
            "constants": dict(BURGERS), "steps_per_contact": 13.0, "converged": True,
            "calibration": None}
    (tmp_path / "runs").mkdir()
    (tmp_path / "study.json").write_text(json.dumps(spec))
    figures, _, _ = load_study(tmp_path)
    assert figures == plan("quick", ["fig6"], converged=True)
    text = write_report(tmp_path, figures, {}, "quick", burgers="given").read_text()
    assert "The gyratory runs, the calibration's included, are at the converged mass scaling" in text
    assert "Every run is mass-scaled" not in text


def test_the_committed_studies_find_their_burgers_runs_and_an_older_study_json_its_old_keys(tmp_path):
    # the quick, medium and quick-ensemble studies were made again with the step rule: each
    # finds its Burgers runs, whose step the rule set
    for name in ("quick_ensemble", "quick", "medium"):
        figures, results, _ = load_study(DATA / name)
        burgers = [r for rs in figures.values() for r in rs if r.law == "burgers"]
        assert burgers and all(r.steps_per_contact == 13.0 and r.key in results for r in burgers)
        assert all(r.key in (DATA / name / "report.md").read_text() for r in burgers)
        for r in burgers:
            par = results[r.key]["parameters"]
            assert par.get("dt_contact_limit") == par["dt"]
    # a study.json written before the rule (no steps_per_contact: the quick ensemble's, with the
    # constants of its fit then) plans its Burgers runs with the rule before, under the keys its
    # report of then listed (in the folder's history)
    spec = json.loads((DATA / "quick_ensemble" / "study.json").read_text())
    del spec["steps_per_contact"]
    spec["constants"] = dict(kelvin_modulus=71018151.20924297, kelvin_viscosity=25994774.472853854,
                             maxwell_modulus=63875877.732317835, maxwell_viscosity=239968795.9251142)
    spec["calibration"] = None                  # its fit file is in the history too
    (tmp_path / "study.json").write_text(json.dumps(spec))
    figures, results, _ = load_study(tmp_path)
    burgers = [r for rs in figures.values() for r in rs if r.law == "burgers"]
    assert len(burgers) == 8 and all(r.steps_per_contact == 0.0 for r in burgers) and not results
    assert {r.key for r in burgers} == {
        "8b9066d20bda087a", "8381a7b9c153c5d3", "049c79fb394c95c7", "9abf4d921beab3ac",
        "514b189db1adfd52", "fb5f14807a9f316e", "b271525f5953f8cf", "4cc154d5782f2362"}


@pytest.mark.parametrize("name", sorted(p.name for p in DATA.iterdir() if (p / "study.json").exists()))
def test_each_committed_report_follows_from_its_runs(name, tmp_path):
    # the committed report.md, written again from the committed runs (DIR/runs) and study.json by
    # today's code, is the same byte for byte: every number and verdict in it (the claims
    # table, the wall times, the keys) follows from the runs beside it, with today's verdict rules
    out = DATA / name
    figures, results, fit = load_study(out)
    spec = json.loads((out / "study.json").read_text())
    failed = out / "failed.json"
    failed = [f["key"] for f in json.loads(failed.read_text())] if failed.exists() else []
    assert results and all(r.key in results for rs in figures.values() for r in rs)
    write_report(tmp_path, figures, results, spec["size"],
                 burgers=fit if fit is not None else spec["burgers"], failed=failed)
    assert (tmp_path / "report.md").read_text() == (out / "report.md").read_text()


def test_a_calibration_evaluation_whose_run_fails_has_an_infinite_misfit():
    # a Burgers run that cannot run (an unknown gradation) beside one that does: the evaluation
    # has no mean curve, its misfit is infinite and it is counted, and the fit does not stop
    target = {"key": "t", "gyration": [0, 1, 2], "air_voids": [0.2, 0.19, 0.185]}
    bad = Run("gyratory", "NOPE", 0.06, 150.0, "burgers", (("n_stones", 20),))
    fit = calibrate([target], [bad, bad], dict(BURGERS), {"max_evaluations": 2, "tolerance": 0.02})
    assert fit["evaluations"] == 2 and fit["failed_evaluations"] == 2 and fit["rms"] == float("inf")
    assert fit["seeds"] == [2019, 2019]


def test_every_run_says_what_kind_of_machine_made_it(local_study):
    out, res = local_study
    here = platform_record()
    assert here["cpu"] and here["machine"] and here["numpy"] == np.__version__
    assert set(here["numpy_simd"]) <= {"AVX2", "FMA3", "AVX512F", "AVX512_SKX"}
    assert all(r["platform"] == here for r in res.results.values())
    assert platform_label(None) == "not recorded"
    assert platform_label({"cpu": "X", "numpy_simd": []}) == "X, numpy SIMD baseline"


def test_a_twist_rule_gives_the_binder_film_runs_and_the_calibration_targets_keys_of_their_own():
    default = plan("paper")
    for rule in ("pairs", False):
        other = plan("paper", twist=rule)
        for f in default:
            for a, b in zip(default[f], other[f], strict=True):
                if a.law == "binder_film":       # every scene's binder-film run
                    assert b == replace(a, twist=rule) and a.key != b.key
                else:                            # the Burgers law has no twist: the same run
                    assert b == a
        targets, template = calibration_runs(2019, twist=rule)
        assert all(r.twist == rule for r in targets) and template.twist is True
    assert plan("paper", twist=True) == default  # D18, the default, keeps the committed keys
    with pytest.raises(ValueError, match=r"twist = 'mean' is not valid: True \(D18\), 'pairs' or False"):
        plan("quick", twist="mean")


def test_a_run_without_the_twist_runs_without_it_and_its_study_json_reads_back(tmp_path):
    tiny = (("diameter", 0.03), ("gyrations", 1), ("n_stones", 40), ("ramp_time", 0.2),
            ("speed_rev_s", 5.0))
    runs = {t: execute(Run("gyratory", "SMA11", 0.06, 150.0, "binder_film", tiny, twist=t))
            for t in (True, False)}
    assert runs[False]["parameters"]["law_parameters"]["twist"] is False
    assert runs[True]["parameters"]["law_parameters"].get("twist", True) is True
    # the rule is in the run: the twist acts from the first settling step on, so the two end apart
    assert runs[False]["air_voids"] != runs[True]["air_voids"]
    spec = {"size": "quick", "only": ["fig7"], "stones": None, "seed": 2019, "burgers": "given",
            "constants": dict(BURGERS), "steps_per_contact": 13.0, "twist": "pairs",
            "calibration": None}
    (tmp_path / "runs").mkdir()
    (tmp_path / "study.json").write_text(json.dumps(spec))
    figures, _, _ = load_study(tmp_path)
    assert figures == plan("quick", ["fig7"], twist="pairs")
    text = write_report(tmp_path, figures, {}, "quick", burgers="given").read_text()
    assert "use the twist of D18 at particle pairs only (`--twist pairs`) instead of D18" in text
    assert "instead of D18" not in write_report(tmp_path, plan("quick", ["fig7"]), {}, "quick",
                                                burgers="given").read_text()
