"""twist="pairs" of the binder-film law in the scenes and on the command line: D18 at particle
pairs, the wall's frame at wall contacts (docs/physics.md 10.2: the wedged-stone spin-up)."""

import json

import matplotlib
import numpy as np

from dem_asphalt.__main__ import main
from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import GyratoryCompaction, binder_film_law

MIX = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=2e-3)
KW = {"n_stones": 40, "diameter": 0.03, "gyrations": 1, "num_threads": 1}


def test_a_gyratory_run_with_the_twist_at_pairs_only_is_another_run():
    # the option reaches the engine: the same seed's run ends elsewhere (the stones touch the
    # mould wall and the plate from the start of settling), and says which twist it used
    plain = GyratoryCompaction(MIX, **KW).run(progress=False)
    pairs = GyratoryCompaction(MIX, **KW, law=lambda m: binder_film_law(m, twist="pairs")).run(progress=False)
    assert plain.parameters["law_parameters"]["twist"] is True
    assert pairs.parameters["law_parameters"]["twist"] == "pairs"
    assert not np.array_equal(pairs.sample.settled_x, plain.sample.settled_x)
    assert np.all(np.isfinite(pairs.air_voids))


def test_the_command_line_names_the_twist_in_parameters_and_titles(tmp_path, capsys):
    matplotlib.use("Agg")
    out = tmp_path / "pairs"
    assert main(["gyratory", "--stones", "40", "--gyrations", "1", "--diameter", "30", "--threads", "1",
                 "--twist", "pairs", "--out", str(out)]) == 0
    par = json.loads((out / "parameters.json").read_text())
    assert par["law_parameters"]["twist"] == "pairs"
    from dem_asphalt.scenes.sample import law_label

    assert law_label(par) == "binder-film model, twist at pairs only"
