"""The stored regression tier (tests/regression_runs.py): each law's small seeded run ends in
the committed state. On a platform that has stored its end state, bit for bit; on any platform,
the run's early state to 1e-6 of each field's largest value (over 800x the growth of a last-bit
perturbation over that many steps). A failure here means the arithmetic changed: if on purpose,
regenerate the files (``python tests/regression_runs.py``) and say so in the commit; a new
platform whose early states pass adds its end states with ``--add-platform``."""

import numpy as np
import pytest
from regression_runs import EARLY, RUNS, end_state, fingerprint
from regression_runs import stored as _stored_run


@pytest.mark.parametrize("name", sorted(RUNS))
def test_early_state_matches_the_stored_one_on_any_platform(name):
    stored = _stored_run(name)[0]
    got = end_state(RUNS[name](EARLY[name]))
    assert sorted(got) == sorted(stored)
    for key, want in stored.items():
        if want.dtype.kind == "f":
            scale = float(np.abs(want).max(initial=0.0))
            np.testing.assert_allclose(got[key], want, rtol=0, atol=1e-6 * scale,
                                       err_msg=f"{name}: {key}")
        else:        # counts, flags, the contact list: exact
            np.testing.assert_array_equal(got[key], want, err_msg=f"{name}: {key}")
    assert np.any(stored["pair_out"] != 0)      # contacts carry force by then


@pytest.mark.parametrize("name", sorted(RUNS))
def test_end_state_is_bitwise_the_stored_one(name):
    ends = _stored_run(name)[1]
    if fingerprint() not in ends:
        pytest.skip(f"stored on {sorted(ends)}, this is {fingerprint()!r}: bits differ by platform "
                    "(the early-state test runs here; tests/regression_runs.py --add-platform "
                    "stores this one)")
    stored = ends[fingerprint()]
    got = end_state(RUNS[name]())
    assert sorted(got) == sorted(stored)
    for key in stored:
        np.testing.assert_array_equal(got[key], stored[key], err_msg=f"{name}: {key}")
    # the runs exercise what they are for (else a bitwise match would prove little)
    assert int(stored["rebuilds"]) > 10 and np.any(stored["pair_out"] != 0)
    if name == "binder_compression":
        assert stored["fracture_events"].shape[0] > 0
