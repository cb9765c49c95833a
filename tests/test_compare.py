"""``python -m dem_asphalt compare``: results folders of one scene side by side, in pairs.

The expected values are worked by hand from results folders written here with known numbers
(the differences in %-points, per cent and mm are one subtraction each; the medians are of lists
written in the test; the ensemble's mean, standard error and rms floor are worked for three
pairs), and, for real runs, read from the runs' own CSVs with the standard library (csv,
statistics), not with the module under test. Floats are compared to rel 1e-12: a difference of
two numbers read back from 10-digit CSVs is exact to rounding.
"""

import csv
import json
import statistics

import matplotlib
import pytest

from dem_asphalt.__main__ import main
from dem_asphalt.compare import compare, write_comparison


def folder(root, name, scene, parameters, **tables):
    """A results folder with parameters.json and each table {file name: {column: values}}."""
    out = root / name
    out.mkdir()
    (out / "parameters.json").write_text(json.dumps({"scene": scene, **parameters}))
    for file, cols in tables.items():
        with open(out / f"{file}.csv", "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(cols)
            w.writerows(zip(*cols.values(), strict=True))
    return out


def gyratory(root, name, voids, fractured, every, stone, wall, perturbed=False, seed=1, dt=1e-5,
             wall_s=1.0):
    g = len(voids) - 1
    return folder(root, name, "gyratory", {"seed": seed, "perturbed": perturbed, "n_stones": 10,
                                           "mass_scaling": 1.0, "dt": dt, "law": "binder_film",
                                           "wall_time_s": wall_s},
                  gyratory={"gyration": list(range(g + 1)), "air_voids": voids,
                            "fractured_stones": fractured},
                  **{f"contact_forces_gyration{g:03d}": {"F_over_R0s2_pa": every},
                     f"stone_contact_forces_gyration{g:03d}": {"F_over_R0s2_pa": stone},
                     f"stone_wall_contact_forces_gyration{g:03d}": {"F_over_r2_pa": wall}})


def compare_folders(run, reference, perturbed=None):
    return compare([run], [reference], None if perturbed is None else [perturbed])


def by_name(cmp):
    return {r["quantity"]: r for r in cmp["rows"]}


def test_a_gyratory_comparison_by_hand(tmp_path):
    run = gyratory(tmp_path, "run", [0.40, 0.37, 0.35], [0, 1, 2], [1e5, 3e5, 2e5], [4e6, 2e6], [6e6])
    ref = gyratory(tmp_path, "ref", [0.40, 0.36, 0.33], [0, 0, 1], [1e5, 2e5, 2e5, 5e5], [3e6], [1e6])
    pert = gyratory(tmp_path, "pert", [0.40, 0.37, 0.34], [0, 1, 2], [2e5, 3e5, 4e5], [4e6], [2e6],
                    perturbed=True)
    rows = by_name(compare_folders(run, ref, pert))
    end = rows["air voids after 2 gyrations"]
    assert end["difference"] == pytest.approx(2.0, rel=1e-12)          # 35 - 33 %
    assert end["floor"] == pytest.approx(1.0, rel=1e-12)                # 35 - 34 %
    assert end["ratio"] == pytest.approx(2.0, rel=1e-12)
    assert rows["change over 2 gyrations"]["difference"] == pytest.approx(2.0, rel=1e-12)   # -5 - -7
    assert rows["fractured stones after 2 gyrations"]["difference"] == 1
    med = rows["median F/R0s² at gyration 2"]                           # 2e5 against 2e5 and 3e5
    assert med["difference"] == pytest.approx(0.0, abs=1e-12)
    assert med["floor"] == pytest.approx(abs(100 * (2e5 / 3e5 - 1)), rel=1e-12)    # (its size)
    assert rows["max F/R0s² at gyration 2"]["difference"] == pytest.approx(100 * (3e5 / 5e5 - 1), rel=1e-12)
    d15 = rows["median D15 F/R0² (stone-bearing) at gyration 2"]       # [2, 4, 6] MPa: 4; [1, 3]: 2
    assert d15["difference"] == pytest.approx(100.0, rel=1e-12)
    assert d15["floor"] == pytest.approx(100 * (4e6 / 3e6 - 1), rel=1e-12)     # [2, 4] MPa: 3
    files = write_comparison(compare_folders(run, ref, pert), tmp_path / "out")
    assert all(f.stat().st_size > 0 for f in files)


def test_creep_and_cft_comparisons_by_hand(tmp_path):
    t = [0.0, 0.5, 1.0, 2.0, 3.0]
    run = folder(tmp_path, "run", "creep", {"ramp_time_s": 1.0},
                 creep={"time_s": t, "strain": [0.0, 0.01, 0.02, 0.03, 0.04]})
    ref = folder(tmp_path, "ref", "creep", {"ramp_time_s": 1.0},
                 creep={"time_s": t[:4], "strain": [0.0, 0.005, 0.01, 0.02]})
    rows = by_name(compare_folders(run, ref))
    assert rows["strain at the end of the ramp (1 s)"]["difference"] == pytest.approx(1.0, rel=1e-12)
    assert rows["strain at 2 s"]["difference"] == pytest.approx(1.0, rel=1e-12)   # the common end
    assert rows["strain at 2 s"]["floor"] != rows["strain at 2 s"]["floor"]     # no floor: nan
    s = [0.0, 1e-3, 2e-3]
    run = folder(tmp_path, "cr", "cft", {}, cft={"displacement_m": s, "pressure_pa": [0.0, 1e5, 3e5],
                                                 "uplift_m": [0.0, 2e-3, 1e-3]})
    ref = folder(tmp_path, "cf", "cft", {}, cft={"displacement_m": s, "pressure_pa": [0.0, 1e5, 2e5],
                                                 "uplift_m": [0.0, -1e-3, 1e-3]})
    rows = by_name(compare_folders(run, ref))
    assert rows["strip pressure at 2 mm"]["difference"] == pytest.approx(50.0, rel=1e-12)
    assert rows["mean strip pressure over 2 mm"]["difference"] == pytest.approx(100 * (4 / 3 - 1), rel=1e-12)
    assert rows["max uplift up to 2 mm"]["difference"] == pytest.approx(1.0, rel=1e-12)      # 2 - 1 mm
    assert rows["min uplift up to 2 mm"]["difference"] == pytest.approx(1.0, rel=1e-12)      # 0 - -1 mm


def test_mismatched_folders_are_refused_naming_what_is_wrong(tmp_path):
    g = gyratory(tmp_path, "g", [0.4, 0.3], [0, 0], [1e5], [1e6], [1e6])
    c = folder(tmp_path, "c", "creep", {"ramp_time_s": 1.0}, creep={"time_s": [0.0, 1.0], "strain": [0, 0.1]})
    with pytest.raises(ValueError, match="reference 1 = .* creep run"):
        compare_folders(g, c)
    with pytest.raises(ValueError, match="perturbed 1 = .* not run with --perturb"):
        compare_folders(g, g, g)
    with pytest.raises(ValueError, match="reference 1 = .* has seed 2, run 1 seed 1"):
        compare_folders(g, gyratory(tmp_path, "r2", [0.4, 0.3], [0, 0], [1e5], [1e6], [1e6], seed=2))
    with pytest.raises(ValueError, match="pair with the 2 runs"):
        compare([g, g], [g])
    other_seed = gyratory(tmp_path, "s", [0.4, 0.3], [0, 0], [1e5], [1e6], [1e6], perturbed=True, seed=2)
    with pytest.raises(ValueError, match="differs from run 1 in seed"):
        compare_folders(g, g, other_seed)
    with pytest.raises(ValueError, match="folder = .* no parameters.json"):
        compare_folders(tmp_path, g)


def _csv(path, col):
    with open(path, newline="") as fh:
        return [float(r[col]) for r in csv.DictReader(fh)]


def test_the_command_compares_real_runs_with_their_chaos_floor(tmp_path, capsys):
    matplotlib.use("Agg")
    tiny = ["gyratory", "--stones", "40", "--gyrations", "1", "--diameter", "30", "--threads", "1"]
    for name, extra in (("run", []), ("pert", ["--perturb"]), ("ref", ["--dt-safety", "0.1"])):
        assert main([*tiny, *extra, "--out", str(tmp_path / name)]) == 0
    capsys.readouterr()
    assert main(["compare", "--run", str(tmp_path / "run"), "--reference", str(tmp_path / "ref"),
                 "--perturbed", str(tmp_path / "pert"), "--out", str(tmp_path / "cmp")]) == 0
    assert "chaos floor from RUN's perturbed copies" in capsys.readouterr().out
    with open(tmp_path / "cmp" / "comparison.csv", newline="") as fh:
        rows = {r["quantity"]: r for r in csv.DictReader(fh)}
    voids = {k: _csv(tmp_path / k / "gyratory.csv", "air_voids") for k in ("run", "pert", "ref")}
    row = rows["air voids after 1 gyrations"]
    assert float(row["difference"]) == pytest.approx(100 * (voids["run"][1] - voids["ref"][1]), rel=1e-12)
    # one pair: the floor is the size of its one difference
    assert float(row["floor"]) == pytest.approx(abs(100 * (voids["run"][1] - voids["pert"][1])), rel=1e-12)
    assert float(row["floor"]) != 0.0                 # the perturbed run moved
    params = {k: json.loads((tmp_path / k / "parameters.json").read_text()) for k in ("run", "ref")}
    steps = rows["cost: steps RUN / REFERENCE"]
    assert float(steps["run"]) == pytest.approx(params["ref"]["dt"] / params["run"]["dt"], rel=1e-12)
    assert 0.3 < float(steps["run"]) < 0.7            # dt_safety 0.2 against 0.1: about half the steps
    med = {k: statistics.median(_csv(tmp_path / k / "contact_forces_gyration001.csv", "F_over_R0s2_pa"))
           for k in ("run", "ref")}
    assert float(rows["median F/R0s² at gyration 1"]["difference"]) == pytest.approx(
        100 * (med["run"] / med["ref"] - 1), rel=1e-12)


def test_an_ensemble_of_three_pairs_by_hand(tmp_path):
    """Three seeds: run - reference at the end +2, +1, +3 %-points (mean 2, std 1, se 1/sqrt 3);
    run - perturbed +1, -1, +1 (rms 1); steps: dt 2e-5 against 1e-5, half the steps."""
    f = [1e5, 2e5, 3e5]
    runs, refs, perts = [], [], []
    for seed, (end, ref_end, pert_end) in enumerate([(0.35, 0.33, 0.34), (0.34, 0.33, 0.35),
                                                      (0.36, 0.33, 0.35)], start=1):
        runs.append(gyratory(tmp_path, f"a{seed}", [0.4, end], [0, 0], f, f, f, seed=seed, dt=2e-5))
        refs.append(gyratory(tmp_path, f"b{seed}", [0.4, ref_end], [0, 0], f, f, f, seed=seed, wall_s=3.0))
        perts.append(gyratory(tmp_path, f"p{seed}", [0.4, pert_end], [0, 0], f, f, f, seed=seed, dt=2e-5,
                              perturbed=True))
    cmp = compare(runs, refs, perts)
    row = by_name(cmp)["air voids after 1 gyrations"]
    assert row["n"] == 3
    assert row["difference"] == pytest.approx(2.0, rel=1e-12)
    assert row["se"] == pytest.approx(1.0 / 3 ** 0.5, rel=1e-12)
    assert row["floor"] == pytest.approx(1.0, rel=1e-12)
    assert row["ratio"] == pytest.approx(2.0, rel=1e-12)
    assert row["run"] == pytest.approx(0.35, rel=1e-12) and row["reference"] == pytest.approx(0.33, rel=1e-12)
    assert cmp["cost"]["steps"] == pytest.approx(0.5, rel=1e-12)
    assert cmp["cost"]["wall"] == pytest.approx(1.0 / 3.0, rel=1e-12)
    files = write_comparison(cmp, tmp_path / "out")
    assert all(f.stat().st_size > 0 for f in files)
