"""The paper's study on Dask (dem_asphalt.study): the plan, a small study on a local cluster and
on a separately started scheduler with two workers (the same numbers), resuming, faults."""

import json
import shutil
import subprocess
import time

import numpy as np
import pytest

from dem_asphalt.study import Run, _safe_execute, plan, run_study


def test_plan_runs_a_run_two_figures_need_once():
    figs = plan("quick")
    keys5 = {r.key for r in figs["fig5"]}
    keys6 = {r.key for r in figs["fig6"]}
    assert len(keys5) == 8 and len(keys6) == 3
    assert len(keys5 & keys6) == 2           # SMA11 4 % and 6 % at 150 °C serve both figures
    burgers = [r for r in figs["fig6"] if r.law == "burgers"]
    assert len(burgers) == 1                 # one Burgers line for both binder contents


def test_bad_options_are_refused():
    with pytest.raises(ValueError, match="only"):
        plan("quick", ["fig9"])
    with pytest.raises(ValueError, match="size"):
        plan("huge")


def test_a_failing_run_is_reported_with_its_parameters():
    res = _safe_execute(Run("creep", "NOPE", 0.06, 150.0, "binder_film", (("n_stones", 20),)), 1)
    assert "error" in res and res["run"]["gradation"] == "NOPE"


@pytest.fixture(scope="module")
def local_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    return out, run_study("quick", ["fig7"], out, workers=2, stones=60, progress=False)


def test_a_small_study_on_a_local_cluster_writes_its_report(local_study):
    out, res = local_study
    assert not res.failed and len(res.results) == 2 and res.skipped == 0
    report = (out / "report.md").read_text()
    assert "creep: binder-film model levels off" in report and "| fig7 |" in report
    assert (out / "fig7_creep.png").stat().st_size > 0
    runs = [json.loads(p.read_text()) for p in (out / "runs").glob("*.json")]
    laws = sorted(r["run"]["law"] for r in runs)
    assert laws == ["binder_film", "burgers"]
    assert all(r["parameters"]["n_stones"] == 60 and r["parameters"]["seed"] == 2019 for r in runs)


def test_a_study_started_again_runs_nothing_it_has(local_study, monkeypatch):
    import dask.distributed

    def no_cluster(*args, **kw):
        raise AssertionError("a cluster was started for a study that has all its runs")

    monkeypatch.setattr(dask.distributed, "LocalCluster", no_cluster)
    out, _ = local_study
    again = run_study("quick", ["fig7"], out, workers=2, stones=60, progress=False)
    assert again.skipped == 2 and len(again.results) == 2


@pytest.mark.skipif(shutil.which("dask") is None, reason="the dask command comes with the package")
def test_the_same_study_on_a_started_scheduler_and_two_workers_gives_the_same_numbers(local_study,
                                                                                      tmp_path):
    _, ref = local_study
    sched_file = tmp_path / "scheduler.json"
    procs = [subprocess.Popen(["dask", "scheduler", "--host", "127.0.0.1", "--port", "0",
                               "--no-dashboard", "--scheduler-file", str(sched_file)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(100):
            if sched_file.exists() and sched_file.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        procs.append(subprocess.Popen(["dask", "worker", address, "--nworkers", "2", "--nthreads", "1",
                                       "--no-dashboard"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        res = run_study("quick", ["fig7"], tmp_path / "remote", scheduler=address, stones=60,
                        progress=False)
    finally:
        for p in procs[::-1]:
            p.terminate()
            p.wait(timeout=30)
    assert not res.failed
    for key, got in res.results.items():
        np.testing.assert_array_equal(got["strain"], ref.results[key]["strain"])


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
