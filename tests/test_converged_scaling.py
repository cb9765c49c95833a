"""The gyratory test at the converged mass scaling (``converged=True``, docs/physics.md §10.2).

What the option promises, each against a reference that is not the option's own code: the
settled sample is the default run's of the same seed, bit for bit (the default run itself); the
test runs at S = 1 with every stone below the mean stone radius given the inertial mass of the
graded rule (D21: m_i (r_mean / r_i)^2 at S = 1, a hand formula) and every other stone its real
mass; the step is twice the one the default's rule gives the settled sample at that S (the route
of the ensemble study, benchmarks/gyratory_levers.py: Simulation.set_mass_scaling on a copy, then
x 2), equal to rounding (rel 1e-12: the two routes multiply the same estimate in another order).
"""

import numpy as np
import pytest

from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import CONVERGED_SCALING, GyratoryCompaction

MIX = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=4e-3)
# a small, fast gyratory: 40 stones, 1 gyration at 5 rev/s, a 0.2 s ramp
SMALL = {"n_stones": 40, "gyrations": 1, "diameter": 0.03, "speed_rev_s": 5.0, "ramp_time": 0.2,
         "num_threads": 1}


@pytest.fixture(scope="module")
def runs():
    default = GyratoryCompaction(MIX, **SMALL)
    settled = default.prepare(progress=False)
    kept = settled.sim.copy()
    conv = GyratoryCompaction(MIX, **SMALL, converged=True).run(progress=False)
    return settled, kept, conv


def test_the_converged_run_settles_the_default_runs_sample(runs):
    settled, _, conv = runs
    assert np.array_equal(conv.sample.settled_x, settled.settled_x)
    assert conv.parameters["settle_mass_scaling"] == settled.parameters["mass_scaling"] > 1.0
    assert conv.parameters["converged"] is True


def test_the_converged_test_gives_each_stone_the_graded_inertial_mass_at_s_1(runs):
    settled, _, conv = runs
    st = conv.sample.sim.state
    r = settled.stone_radii
    r_mean = float(np.mean(r))
    hand = np.where(r < r_mean, (r_mean / r) ** 2, 1.0)
    assert conv.parameters["mass_scaling"] == 1.0
    assert conv.parameters["mass_scaling_radius_m"] == pytest.approx(r_mean, rel=1e-14)
    assert np.allclose(st.mass_scaling_factor, hand, rtol=1e-12, atol=0.0)


def test_the_converged_step_is_twice_the_default_rules_step_at_s_1(runs):
    settled, kept, conv = runs
    sim = kept
    sim.set_mass_scaling(1.0, radius=float(np.mean(settled.stone_radii)))
    assert CONVERGED_SCALING["dt_safety"] == 2 * settled.parameters["dt_safety"]
    assert conv.sample.sim.dt == pytest.approx(2.0 * sim.dt, rel=1e-12)
    assert conv.parameters["settle_dt"] == settled.sim.dt
    # the test ran: a ramp and one gyration at that step, and the sample compacted
    assert conv.gyration.tolist() == [0, 1] and conv.air_void_change[-1] < 0.0
