"""The stored regression tier (tests/regression_runs.py): each law's small seeded run ends in
exactly the committed state, bit for bit. A failure here means the arithmetic changed: if on
purpose, regenerate the files (``python tests/regression_runs.py``) and say so in the commit."""

import numpy as np
import pytest
from regression_runs import DATA, RUNS, end_state


@pytest.mark.parametrize("name", sorted(RUNS))
def test_end_state_is_bitwise_the_stored_one(name):
    stored = np.load(DATA / f"regression_{name}.npz")
    got = end_state(RUNS[name]())
    assert sorted(got) == sorted(stored.files)
    for key in stored.files:
        np.testing.assert_array_equal(got[key], stored[key], err_msg=f"{name}: {key}")
    # the runs exercise what they are for (else a bitwise match would prove little)
    assert int(stored["rebuilds"]) > 10 and np.any(stored["pair_out"] != 0)
    if name == "binder_compression":
        assert stored["fracture_events"].shape[0] > 0
