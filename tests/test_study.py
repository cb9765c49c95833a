"""The paper's study on Dask (dem_asphalt.study): the plan, a small study on a local cluster and
on a separately started scheduler with two workers (the same numbers), resuming, faults, and the
Burgers calibration as a task of the study."""

import json
import shutil
import subprocess
import time

import numpy as np
import pytest

from dem_asphalt.study import BURGERS, Run, _safe_execute, execute, load_study, plan, run_study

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
    res = run_study("quick", ["fig7"], tmp_path, workers=1, stones=30, burgers=given, progress=False)
    # no calibration and none of its target runs: just the two creep runs
    assert not res.failed and res.calibration is None and len(res.results) == 2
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
    import os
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
        study = threading.Thread(target=lambda: box.update(res=run_study(
            "quick", ["fig7"], tmp_path / "killed", scheduler=address, stones=60, burgers="placeholder",
            progress=False)))
        study.start()
        victim = None
        for _ in range(600):                          # a worker that has held a run for 2 s
            busy = [w for w, keys in watcher.processing().items() if keys]
            if busy:
                time.sleep(2.0)
                busy = [w for w, keys in watcher.processing().items() if keys]
                if busy:
                    victim = busy[0]
                    break
            time.sleep(0.05)
        assert victim is not None, "no run was seen on a worker"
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
