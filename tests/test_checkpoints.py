"""Scene checkpoints (scenes/checkpoints.py, issue 16): a run stopped anywhere — settling, the
pressure ramp, a gyration, the creep hold — and resumed from its last checkpoint ends in the state
of a run that was never stopped, bit for bit. The reference is that uninterrupted run itself
(the same scene, options and seed), not a value from the code under test; the tolerance is
zero because the resumed run must make the very same floating-point operations."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from dem_asphalt.__main__ import main
from dem_asphalt.frames import load_frames
from dem_asphalt.io import load_results
from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import CompactionFlowTest, CreepTest, GyratoryCompaction
from dem_asphalt.scenes.checkpoints import SceneCheckpoint, read_meta
from dem_asphalt.study import build_fingerprint, platform_record

MIX = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=4e-3)
# a small, fast gyratory: 40 stones, 2 gyrations at 5 rev/s, a 0.2 s ramp
SMALL = {"n_stones": 40, "gyrations": 2, "diameter": 0.03, "speed_rev_s": 5.0, "ramp_time": 0.2}


class Stopped(Exception):
    pass


class StopAfter(SceneCheckpoint):
    """Writes at every chance and stops the run (as a kill would) right after the ``nth`` write
    made in ``where`` ("settle", or the test's stage: "ramp", "test" = gyrating, "hold"): what the
    process held after it is lost, exactly as when it is killed later."""

    def __init__(self, path, where, nth):
        super().__init__(path, every=0)
        self.where, self.nth, self.seen = where, nth, 0

    def write(self, sim, state, frames=None):
        super().write(sim, state, frames)
        here = state["run"]["stage"] if state["phase"] == "test" else state["phase"]
        if here == self.where:
            self.seen += 1
            if self.seen == self.nth:
                raise Stopped(here)


def same_end(a, b):
    sa, sb = a.sample.sim, b.sample.sim
    assert np.array_equal(sa.state.x, sb.state.x)
    assert np.array_equal(sa.state.v, sb.state.v)
    assert np.array_equal(sa.state.omega, sb.state.omega)
    assert np.array_equal(sa.pairs, sb.pairs)
    for name, arr in sa.contacts.arrays.items():
        assert np.array_equal(arr, sb.contacts.arrays[name]), name
    assert np.array_equal(sa.fracture_state.count, sb.fracture_state.count)
    assert sa.step_count == sb.step_count and sa.time == sb.time


@pytest.fixture(scope="module")
def gyratory_reference():
    return GyratoryCompaction(MIX, **SMALL, num_threads=1).run(progress=False)


# threads None: the default chooser, 1 or 2 threads call by call (a fixed two threads collapse,
# 10x and more, while another process holds a core, as the test suite's other worker does)
@pytest.mark.parametrize("where, nth, threads", [("settle", 100, 1), ("ramp", 50, 1), ("test", 120, None)])
def test_a_gyratory_stopped_and_resumed_ends_bit_for_bit_where_the_uninterrupted_run_ends(
        gyratory_reference, tmp_path, where, nth, threads):
    path = tmp_path / "checkpoint.npz"
    with pytest.raises(Stopped, match=where):
        GyratoryCompaction(MIX, **SMALL, num_threads=1).run(progress=False,
                                                            checkpoint=StopAfter(path, where, nth))
    # resumed on another thread count (results do not depend on it), writing no more checkpoints
    res = GyratoryCompaction(MIX, **SMALL, num_threads=threads).run(
        progress=False, checkpoint=SceneCheckpoint(path, every=float("inf")), resume=True)
    ref = gyratory_reference
    same_end(res, ref)
    assert np.array_equal(res.air_voids, ref.air_voids) and np.array_equal(res.fractured, ref.fractured)
    for key in ref.series:
        assert np.array_equal(res.series[key], ref.series[key]), key
    assert res.force_distributions.keys() == ref.force_distributions.keys()
    for g in ref.force_distributions:
        assert np.array_equal(res.force_distributions[g], ref.force_distributions[g])
    for key in ("stone_force_distributions", "wall_force_distributions",
                "stone_wall_force_distributions"):
        a, b = getattr(res, key), getattr(ref, key)
        assert a.keys() == b.keys() and all(np.array_equal(a[g], b[g]) for g in b), key
    assert np.array_equal(res.sample.settled_x, ref.sample.settled_x)
    assert len(res.frames.frames) == len(ref.frames.frames)
    for fa, fb in zip(res.frames.frames, ref.frames.frames, strict=True):
        assert np.array_equal(fa["x"], fb["x"]) and fa["time"] == fb["time"] and fa["label"] == fb["label"]
    assert res.parameters["resumed_from_checkpoint"] == 1
    assert not path.exists()            # the finished run deletes its checkpoint
    # where each piece was made: the uninterrupted run one, the resumed run two, on this machine
    here = platform_record()
    assert [(p["platform"], p["began"]) for p in ref.parameters["made_on"]] == [(here, "start")]
    pieces = res.parameters["made_on"]
    assert [p["platform"] for p in pieces] == [here, here] and pieces[0]["began"] == "start"
    assert pieces[1]["began"] in ({"test": ("gyration 1", "gyration 2")}.get(where, (where,)))
    assert pieces[1]["after_s"] > 0.0       # the wall time the run had spent before the stop


def _uninterrupted_and_resumed(tmp_path, opts, where, nth):
    """The run of ``opts`` (one thread) made in one go, and made again stopped after the nth
    checkpoint write in ``where`` and resumed from it."""
    ref = GyratoryCompaction(MIX, **opts, num_threads=1).run(progress=False)
    path = tmp_path / "checkpoint.npz"
    with pytest.raises(Stopped, match=where):
        GyratoryCompaction(MIX, **opts, num_threads=1).run(progress=False,
                                                           checkpoint=StopAfter(path, where, nth))
    res = GyratoryCompaction(MIX, **opts, num_threads=1).run(
        progress=False, checkpoint=SceneCheckpoint(path, every=float("inf")), resume=True)
    same_end(res, ref)
    assert np.array_equal(res.air_voids, ref.air_voids)
    return ref, res


@pytest.mark.parametrize("where, nth", [("settle", 100), ("test", 50)])
def test_a_converged_gyratory_stopped_and_resumed_ends_bit_for_bit_where_its_uninterrupted_run_ends(
        tmp_path, where, nth):
    # converged=True changes S and dt between settling and the test (scenes/gyratory.py): a run
    # stopped before the change makes it after resuming, one stopped after it keeps it
    ref, res = _uninterrupted_and_resumed(tmp_path, {**SMALL, "gyrations": 1, "converged": True}, where, nth)
    assert res.sample.sim.dt == ref.sample.sim.dt and res.parameters["mass_scaling"] == 1.0
    assert res.parameters["settle_mass_scaling"] == ref.parameters["settle_mass_scaling"] > 1.0


@pytest.mark.parametrize("where, nth", [("settle", 100), ("test", 50)])
def test_a_perturbed_gyratory_stopped_and_resumed_ends_bit_for_bit_where_its_uninterrupted_run_ends(
        tmp_path, where, nth):
    # perturb=True moves the stones when the test begins: a run stopped in settling moves them
    # after resuming, one stopped in the test has them moved in its checkpoint (not moved again)
    opts = {**SMALL, "gyrations": 1, "perturb": True}
    ref, res = _uninterrupted_and_resumed(tmp_path, opts, where, nth)
    assert res.parameters["perturbed"] is True
    plain = GyratoryCompaction(MIX, **{**opts, "perturb": False}, num_threads=1).run(progress=False)
    assert not np.array_equal(plain.air_voids, ref.air_voids)      # (it was perturbed at all)


def _edit_state(path, edit):
    """Rewrite the state record of a checkpoint file (as an older or another machine's would be)."""
    with np.load(path) as z:
        files = {k: z[k] for k in z.files}
    state = json.loads(str(files["state"]))
    edit(state)
    files["state"] = np.array(json.dumps(state))
    with open(path, "wb") as f:
        np.savez(f, **files)


def test_a_run_resumed_on_another_kind_of_cpu_warns_and_records_each_piece(tmp_path):
    path = tmp_path / "checkpoint.npz"
    with pytest.raises(Stopped):
        GyratoryCompaction(MIX, **SMALL, num_threads=1).run(progress=False,
                                                            checkpoint=StopAfter(path, "settle", 3))
    other = {"cpu": "Another CPU", "machine": "x86_64", "numpy_simd": [], "numpy": "0"}

    def elsewhere(state):
        state["parameters"]["made_on"][0]["platform"] = other
    _edit_state(path, elsewhere)
    with pytest.warns(RuntimeWarning, match="made so far on Another CPU"):
        res = GyratoryCompaction(MIX, **{**SMALL, "gyrations": 1}, num_threads=1).run(
            progress=False, checkpoint=SceneCheckpoint(path, every=float("inf")), resume=True)
    assert [p["platform"] for p in res.parameters["made_on"]] == [other, platform_record()]
    assert [p["began"] for p in res.parameters["made_on"]] == ["start", "settle"]


def test_a_run_resumed_by_another_build_warns_and_records_each_piece_s_build(tmp_path):
    path = tmp_path / "checkpoint.npz"
    with pytest.raises(Stopped):
        GyratoryCompaction(MIX, **SMALL, num_threads=1).run(progress=False,
                                                            checkpoint=StopAfter(path, "settle", 3))
    here = build_fingerprint()
    with np.load(path) as z:            # the first piece recorded the build that made it
        assert json.loads(str(z["state"]))["parameters"]["made_on"][0]["build"] == here

    def other_build(state):
        state["parameters"]["made_on"][0]["build"] = "0123456789ab"
    _edit_state(path, other_build)
    with pytest.warns(RuntimeWarning, match="another build of dem_asphalt \\(0123456789ab\\)"):
        res = GyratoryCompaction(MIX, **{**SMALL, "gyrations": 1}, num_threads=1).run(
            progress=False, checkpoint=SceneCheckpoint(path, every=float("inf")), resume=True)
    assert [p["build"] for p in res.parameters["made_on"]] == ["0123456789ab", here]


def test_the_build_fingerprint_changes_with_any_file_of_the_code(tmp_path, monkeypatch):
    # a copy of the package's Python files hashed as the package's own: equal; one byte changed
    # in one file: another fingerprint (the compiled kernels are the same in both)
    import shutil

    import dem_asphalt
    from dem_asphalt import study

    root = Path(dem_asphalt.__file__).resolve().parent
    copy = tmp_path / "dem_asphalt"
    shutil.copytree(root, copy, ignore=lambda d, names: [n for n in names if not (n.endswith(".py")
                                                          or (Path(d) / n).is_dir())])
    fake = copy / "study.py"
    monkeypatch.setattr(study, "__file__", str(fake))
    assert study.build_fingerprint.__wrapped__() == build_fingerprint()
    fake.write_text(fake.read_text() + "\n")
    assert study.build_fingerprint.__wrapped__() != build_fingerprint()


def test_a_checkpoint_older_than_the_record_counts_its_pieces_as_not_recorded(tmp_path):
    # a checkpoint written before made_on existed, of a run resumed once already
    path = tmp_path / "checkpoint.npz"
    with pytest.raises(Stopped):
        GyratoryCompaction(MIX, **SMALL, num_threads=1).run(progress=False,
                                                            checkpoint=StopAfter(path, "settle", 3))

    def older(state):
        del state["parameters"]["made_on"]
        state["resumed"] = 1
    _edit_state(path, older)
    res = GyratoryCompaction(MIX, **{**SMALL, "gyrations": 1}, num_threads=1).run(
        progress=False, checkpoint=SceneCheckpoint(path, every=float("inf")), resume=True)
    pieces = res.parameters["made_on"]
    assert [p["platform"] for p in pieces] == [None, None, platform_record()]
    assert res.parameters["resumed_from_checkpoint"] == 2


def test_a_stopped_gyratory_resumed_with_fewer_gyrations_ends_as_a_run_started_with_that_many(tmp_path):
    # the 2-gyration run stopped in its ramp, ended after 1 gyration: the reference is the
    # 1-gyration run never stopped (the steps of a gyration do not depend on how many follow)
    ref = GyratoryCompaction(MIX, **{**SMALL, "gyrations": 1}, num_threads=1).run(progress=False)
    path = tmp_path / "checkpoint.npz"
    with pytest.raises(Stopped, match="ramp"):
        GyratoryCompaction(MIX, **SMALL, num_threads=1).run(progress=False,
                                                            checkpoint=StopAfter(path, "ramp", 50))
    res = GyratoryCompaction(MIX, **{**SMALL, "gyrations": 1}, num_threads=1).run(
        progress=False, checkpoint=SceneCheckpoint(path, every=float("inf")), resume=True)
    same_end(res, ref)
    assert np.array_equal(res.air_voids, ref.air_voids) and res.gyration.tolist() == [0, 1]
    assert sorted(res.force_distributions) == [1]
    assert np.array_equal(res.force_distributions[1], ref.force_distributions[1])
    # a checkpoint written in the second gyration cannot end after the first
    with pytest.raises(Stopped, match="test"):
        GyratoryCompaction(MIX, **SMALL, num_threads=1).run(progress=False,
                                                            checkpoint=StopAfter(path, "test", 150))
    with pytest.raises(ValueError, match=r"gyrations = 1 is below the 2 gyration\(s\)"):
        GyratoryCompaction(MIX, **{**SMALL, "gyrations": 1}, num_threads=1).run(
            progress=False, checkpoint=SceneCheckpoint(path, every=float("inf")), resume=True)


def test_a_creep_test_stopped_in_its_hold_resumes_bit_for_bit(tmp_path):
    kw = {"n_stones": 40, "diameter": 0.03, "hold_time": 0.3, "ramp_time": 0.2, "num_threads": 1}
    ref = CreepTest(MIX, **kw).run(progress=False)
    path = tmp_path / "checkpoint.npz"
    with pytest.raises(Stopped, match="hold"):
        CreepTest(MIX, **kw).run(progress=False, checkpoint=StopAfter(path, "hold", 10))
    res = CreepTest(MIX, **kw).run(progress=False, checkpoint=SceneCheckpoint(path, every=float("inf")),
                                   resume=True)
    same_end(res, ref)
    assert np.array_equal(res.time, ref.time) and np.array_equal(res.strain, ref.strain)


CFT = {"n_stones": 60, "travel": 2e-3, "num_threads": 1}


@pytest.fixture(scope="module")
def cft_reference():
    return CompactionFlowTest(MIX, **CFT).run(progress=False)


@pytest.mark.parametrize("where, nth", [("approach", 3), ("travel", 20)])
def test_a_compaction_flow_test_stopped_in_its_approach_or_travel_resumes_bit_for_bit(
        cft_reference, tmp_path, where, nth):
    kw, ref = CFT, cft_reference
    path = tmp_path / "checkpoint.npz"
    with pytest.raises(Stopped, match=where):
        CompactionFlowTest(MIX, **kw).run(progress=False, checkpoint=StopAfter(path, where, nth))
    res = CompactionFlowTest(MIX, **kw).run(progress=False, resume=True,
                                            checkpoint=SceneCheckpoint(path, every=float("inf")))
    same_end(res, ref)
    for key in ("time", "displacement", "pressure", "uplift"):
        assert np.array_equal(getattr(res, key), getattr(ref, key)), key
    assert res.parameters["approach_time_s"] == ref.parameters["approach_time_s"]


def test_a_cft_settled_at_a_larger_mass_scaling_resumes_bit_for_bit_and_tests_at_its_own_s(
        cft_reference, tmp_path):
    # settle_mass_scaling=16: the settling at 16 S (dt x 4 for uniform scaling), then the
    # scene's S and dt for the test. Stopped in its settling and resumed, it ends in the state
    # of the uninterrupted run (the settling's S and dt come back from the checkpoint, not
    # applied twice); the test runs at the default's S and dt; its slow creep under its own
    # weight takes fewer steps (quasi-static: about the same simulated time at a 4x step)
    kw = {**CFT, "settle_mass_scaling": 16.0}
    ref = CompactionFlowTest(MIX, **kw).run(progress=False)
    path = tmp_path / "checkpoint.npz"
    with pytest.raises(Stopped, match="settle"):
        CompactionFlowTest(MIX, **kw).run(progress=False, checkpoint=StopAfter(path, "settle", 20))
    res = CompactionFlowTest(MIX, **kw).run(progress=False, resume=True,
                                            checkpoint=SceneCheckpoint(path, every=float("inf")))
    same_end(res, ref)
    assert np.array_equal(res.pressure, ref.pressure)
    base = cft_reference.parameters
    assert ref.sample.sim.dt == base["dt"] == ref.parameters["dt"]
    assert ref.sample.sim.state.mass_scaling == base["mass_scaling"]
    assert ref.parameters["settle_mass_scaling_factor"] == 16.0
    assert ref.parameters["settle"]["steps"] < base["settle"]["steps"]
    with pytest.raises(ValueError, match="settle_mass_scaling"):
        CompactionFlowTest(MIX, settle_mass_scaling=0.0)


def test_resume_without_a_checkpoint_file_is_refused(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        GyratoryCompaction(MIX, **SMALL).run(progress=False, checkpoint=tmp_path / "none.npz", resume=True)
    with pytest.raises(ValueError, match="every"):
        SceneCheckpoint(tmp_path / "c.npz", every=-1)


CLI = ["gyratory", "--stones", "40", "--gyrations", "1", "--diameter", "30"]   # default threads


def test_the_command_line_run_killed_halfway_resumes_to_the_uninterrupted_results(tmp_path):
    """A real kill (SIGKILL) of ``python -m dem_asphalt gyratory`` once it has written a
    checkpoint, then ``--resume DIR``: the same gyratory.csv and frames as a run never stopped."""
    ref = tmp_path / "ref"
    assert main(CLI + ["--out", str(ref), "--checkpoint-every", "0"]) == 0
    run = tmp_path / "run"
    env = {**os.environ, "TQDM_DISABLE": "1"}
    proc = subprocess.Popen([sys.executable, "-m", "dem_asphalt", *CLI, "--out", str(run),
                             "--checkpoint-every", "0.002"], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    ck = run / "checkpoint.npz"
    t0 = time.time()
    while time.time() - t0 < 120 and proc.poll() is None:
        if ck.is_file() and read_meta(ck) and _phase(ck) == "test":
            break
        time.sleep(0.05)
    assert proc.poll() is None, "the run ended before it could be killed halfway"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (run / "gyratory.csv").exists()
    assert main(["gyratory", "--resume", str(run), "--threads", "1"]) == 0   # another thread count
    a, b = load_results(run), load_results(ref)
    for col in b["gyratory"]:
        assert np.array_equal(a["gyratory"][col], b["gyratory"][col]), col
    assert np.array_equal(load_frames(run)["x"], load_frames(ref)["x"])
    assert a.parameters["command_line"][:len(CLI)] == CLI
    assert a.parameters["resumed_from_checkpoint"] == 1
    assert not ck.exists()


def test_the_command_line_ends_a_stopped_run_early_in_a_new_folder_and_keeps_its_checkpoint(tmp_path, capsys):
    """``--resume DIR --gyrations N --out NEW``: the stopped 2-gyration run's results after 1
    gyration, the same as the 1-gyration command's; DIR's checkpoint stays."""
    two = ["gyratory", "--stones", "40", "--gyrations", "2", "--diameter", "30", "--threads", "1"]
    run = tmp_path / "run"
    run.mkdir()
    # stopped in its ramp (the command's scene, through the API, with the command line kept
    # in the checkpoint as the command keeps it)
    stop = StopAfter(run / "checkpoint.npz", "ramp", 20)
    stop.meta = {"command_line": two + ["--out", str(run)]}
    with pytest.raises(Stopped):
        GyratoryCompaction(MIX, n_stones=40, gyrations=2, diameter=0.03, num_threads=1).run(
            progress=False, checkpoint=stop)
    assert main(["gyratory", "--resume", str(run), "--gyrations", "1"]) == 2
    assert "give --out NEW" in capsys.readouterr().err
    assert main(["gyratory", "--resume", str(run), "--gyrations", "1", "--out", str(run)]) == 2
    assert "stopped run's folder" in capsys.readouterr().err
    assert main(["gyratory", "--resume", str(run), "--gyrations", "1", "--out", str(tmp_path / "early")]) == 0
    ref = tmp_path / "ref"
    assert main(CLI + ["--out", str(ref), "--checkpoint-every", "0"]) == 0
    a, b = load_results(tmp_path / "early"), load_results(ref)
    for col in b["gyratory"]:
        assert np.array_equal(a["gyratory"][col], b["gyratory"][col]), col
    assert a.parameters["command_line"][-2:] == ["--gyrations", "1"]
    assert (run / "checkpoint.npz").is_file() and not (tmp_path / "early" / "checkpoint.npz").exists()


def _phase(path):
    import json

    try:
        with np.load(path) as z:
            return json.loads(str(z["state"]))["phase"]
    except (OSError, ValueError, KeyError):      # being replaced this instant
        return None


def test_resume_refuses_other_options_and_a_folder_without_checkpoint(tmp_path, capsys):
    assert main(["gyratory", "--resume", str(tmp_path)]) == 2
    assert "holds no checkpoint" in capsys.readouterr().err
    (tmp_path / "x").mkdir()
    assert main(["gyratory", "--resume", str(tmp_path / "x"), "--seed", "3"]) == 2
    assert "--seed" in capsys.readouterr().err


def test_an_existing_out_is_replaced_only_with_overwrite_and_only_if_it_is_a_results_folder(tmp_path, capsys):
    out = tmp_path / "old"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    assert main(["gyratory", "--out", str(out), "--stones", "1"]) == 2
    assert "--overwrite" in capsys.readouterr().err
    assert main(["gyratory", "--out", str(out), "--overwrite", "--stones", "1"]) == 2
    assert "not a results folder" in capsys.readouterr().err
    assert (out / "notes.txt").read_text() == "mine"
