"""``scenes.with_twist``: one settled binder-film sample, its test under another twist rule.

References that are not the function's own code: with the rule the sample already has (D18) the
copy runs bit for bit as ``copy_sample``'s copy does (the exchange of the law through a checkpoint
adds nothing); with another rule the copy starts from the same settled positions, records the new
rule, and ends elsewhere (the rule acts on stored shear, which a gyration builds); a sample of
another law, or a rule that is not one, is refused by name.
"""

import numpy as np
import pytest

from dem_asphalt.contacts import BurgersContact
from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import GyratoryCompaction, copy_sample, with_twist

MIX = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=4e-3)
# a small, fast gyratory: 40 stones, 1 gyration at 5 rev/s, a 0.2 s ramp
SMALL = {"n_stones": 40, "gyrations": 1, "diameter": 0.03, "speed_rev_s": 5.0, "ramp_time": 0.2,
         "num_threads": 1}


@pytest.fixture(scope="module")
def settled():
    return GyratoryCompaction(MIX, **SMALL).prepare(progress=False)


@pytest.fixture(scope="module")
def plain(settled):
    return GyratoryCompaction(MIX, **SMALL).run(progress=False, sample=copy_sample(settled))


def test_the_same_rule_runs_bit_for_bit_as_a_plain_copy(settled, plain):
    same = GyratoryCompaction(MIX, **SMALL).run(progress=False, sample=with_twist(settled, True))
    assert np.array_equal(same.height, plain.height)
    assert np.array_equal(same.air_voids, plain.air_voids)


def test_another_rule_starts_from_the_same_sample_and_ends_elsewhere(settled, plain):
    off = with_twist(settled, False)
    assert off.sim.law.twist is False and settled.sim.law.twist is True     # the original is kept
    assert np.array_equal(off.sim.state.x, settled.sim.state.x)
    res = GyratoryCompaction(MIX, **SMALL).run(progress=False, sample=off)
    assert res.parameters["law_parameters"]["twist"] is False
    assert np.array_equal(res.sample.settled_x, settled.settled_x)
    assert res.height[-1] != plain.height[-1]


def test_a_rule_that_is_not_one_and_another_law_are_refused(settled):
    with pytest.raises(ValueError, match="twist"):
        with_twist(settled, "walls")
    burgers = GyratoryCompaction(MIX, **SMALL, law=BurgersContact(
        maxwell_modulus=5e7, maxwell_viscosity=5e8, kelvin_modulus=2e7,
        kelvin_viscosity=2e7)).prepare(progress=False)
    with pytest.raises(ValueError, match="sample.law = BurgersContact"):
        with_twist(burgers, False)
