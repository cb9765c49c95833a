"""The chaos floor of one run: ``perturb=True`` of every scene (CLI ``--perturb``).

What the option promises, each against a reference that is not the option's own code: every
coordinate moves to the next double above it (numpy's nextafter read back the other way: no
double lies between the old and the new value); the perturbed run starts from the same settled
sample as the unperturbed run of that seed (the default run itself) and ends elsewhere (one unit
in the last place grows through the contacts: the runs differ in their final plate height), while
the same perturbed run made twice ends bit for bit the same (the perturbation is deterministic,
so the chaos floor it measures is reproducible). The creep test and the compaction flow test
keep the same promise on their own small runs.
"""

import json

import matplotlib
import numpy as np
import pytest

from dem_asphalt.__main__ import main
from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import (
    CompactionFlowTest,
    CreepTest,
    GyratoryCompaction,
    copy_sample,
    perturb_positions,
)

MIX = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=4e-3)
# a small, fast gyratory: 40 stones, 1 gyration at 5 rev/s, a 0.2 s ramp
SMALL = {"n_stones": 40, "gyrations": 1, "diameter": 0.03, "speed_rev_s": 5.0, "ramp_time": 0.2,
         "num_threads": 1}


@pytest.fixture(scope="module")
def runs():
    settled = GyratoryCompaction(MIX, **SMALL).prepare(progress=False)
    copies = [copy_sample(settled) for _ in range(3)]
    plain = GyratoryCompaction(MIX, **SMALL).run(progress=False, sample=copies[0])
    moved = [GyratoryCompaction(MIX, **SMALL, perturb=True).run(progress=False, sample=c)
             for c in copies[1:]]
    return settled, plain, moved


def test_every_coordinate_moves_to_the_next_double_above_it():
    settled = GyratoryCompaction(MIX, **SMALL).prepare(progress=False)
    before = settled.sim.state.x.copy()
    perturb_positions(settled)
    after = settled.sim.state.x
    assert np.all(after > before)
    assert np.array_equal(np.nextafter(after, -np.inf), before)     # nothing in between
    # (the engine's own array: the simulation sees the moved stones)
    assert np.array_equal(settled.sim.copy().state.x, after)


def test_the_perturbed_run_starts_from_the_same_sample_and_ends_elsewhere(runs):
    settled, plain, (moved, _) = runs
    assert np.array_equal(moved.sample.settled_x, settled.settled_x)
    assert moved.parameters["perturbed"] is True and plain.parameters["perturbed"] is False
    assert moved.height[-1] != plain.height[-1]
    # both are the same test: one ramp and one gyration, and the sample compacted in each
    assert moved.gyration.tolist() == plain.gyration.tolist() == [0, 1]
    assert moved.air_void_change[-1] < 0.0 and plain.air_void_change[-1] < 0.0


def test_the_same_perturbed_run_twice_ends_bit_for_bit_the_same(runs):
    _, _, (a, b) = runs
    assert np.array_equal(a.height, b.height)
    assert np.array_equal(a.sample.sim.state.x, b.sample.sim.state.x)


def test_the_command_line_flag_runs_the_perturbed_test_and_says_so(tmp_path, capsys):
    matplotlib.use("Agg")
    out = tmp_path / "moved"
    assert main(["gyratory", "--stones", "40", "--gyrations", "1", "--diameter", "30", "--threads", "1",
                 "--perturb", "--out", str(out)]) == 0
    assert json.loads((out / "parameters.json").read_text())["perturbed"] is True
    assert "stones moved one unit in the last place (--perturb)" in capsys.readouterr().out


def test_a_perturbed_creep_test_starts_from_the_same_sample_and_ends_elsewhere():
    kw = {"n_stones": 40, "diameter": 0.03, "hold_time": 0.3, "ramp_time": 0.2, "num_threads": 1}
    settled = CreepTest(MIX, **kw).prepare(progress=False)
    plain = CreepTest(MIX, **kw).run(progress=False, sample=copy_sample(settled))
    moved = CreepTest(MIX, **kw, perturb=True).run(progress=False, sample=copy_sample(settled))
    assert np.array_equal(moved.sample.settled_x, plain.sample.settled_x)
    assert moved.parameters["perturbed"] is True and plain.parameters["perturbed"] is False
    assert moved.time.tolist() == plain.time.tolist()
    assert moved.height[-1] != plain.height[-1] and moved.strain[-1] > 0.0


def test_a_perturbed_compaction_flow_test_settles_the_same_sample_and_ends_elsewhere():
    kw = {"n_stones": 60, "travel": 2e-3, "num_threads": 1}
    plain = CompactionFlowTest(MIX, **kw).run(progress=False)
    moved = CompactionFlowTest(MIX, **kw, perturb=True).run(progress=False)
    assert np.array_equal(moved.sample.settled_x, plain.sample.settled_x)
    assert moved.parameters["perturbed"] is True and plain.parameters["perturbed"] is False
    assert not np.array_equal(moved.sample.sim.state.x, plain.sample.sim.state.x)
    assert moved.pressure.max() > 0.0
