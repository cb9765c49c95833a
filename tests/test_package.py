"""Packaging and the command line: every module is installed, the main job writes its folder."""

import csv
import json
import re
from pathlib import Path

import matplotlib
import pytest

import dem_asphalt
from dem_asphalt.__main__ import main

ROOT = Path(__file__).resolve().parents[1]


def test_every_module_is_listed_for_installation():
    listed = set()
    for build in (ROOT / "dem_asphalt").rglob("meson.build"):
        sub = build.parent.relative_to(ROOT / "dem_asphalt")
        for name in re.findall(r"'([\w/]+\.(?:py|pyx))'", build.read_text()):
            listed.add((sub / name).as_posix().lstrip("./"))
    sources = {p.relative_to(ROOT / "dem_asphalt").as_posix()
               for p in (ROOT / "dem_asphalt").rglob("*.py*") if p.suffix in (".py", ".pyx")}
    missing = sorted(s for s in sources if s not in listed)
    assert not missing, f"not listed in a meson.build: {missing}"


def test_contact_command_writes_a_results_folder(tmp_path, capsys):
    matplotlib.use("Agg")
    out = tmp_path / "run"
    assert main(["contact", "--out", str(out), "--steps", "400"]) == 0
    for name in ("parameters.json", "contact_history.csv", "summary.csv", "binder_force_pair.png",
                 "regimes_pair.png", "tangential_pair.png", "crush.csv", "crush.png"):
        assert (out / name).stat().st_size > 0, name
    params = json.loads((out / "parameters.json").read_text())
    assert params["binder_placeholder"] is True
    # the film comes from the mix design (SMA11, 6 %: about 0.51 mm, §1.3)
    assert params["law"]["film_thickness"] == pytest.approx(0.51e-3, abs=0.015e-3)
    assert params["mix"]["phi_b"] == pytest.approx(0.43, abs=0.005)
    assert params["gradation_placeholder"] is True and params["mix"]["crush_fractured"] is True
    with open(out / "summary.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 6
    # the fast pulls break the bond, the slowest does not (w = 5 J/m^2 default)
    broke = {(r["contact"], float(r["rate_mm_per_s"])): r["bond_broke"] == "True" for r in rows}
    assert broke[("pair", 100.0)] and not broke[("pair", 1.0)]
    assert "peak F" in capsys.readouterr().out


def _refused(capsys, argv, match):
    """A user error: exit status 2, one line on stderr naming the value, no traceback."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert match in err and "Traceback" not in err and err.count("\n") == 1, err


def test_contact_command_rejects_bad_input(tmp_path, capsys):
    _refused(capsys, ["contact", "--out", str(tmp_path / "a"), "--film", "-0.1"], "--film = -0.1 mm")
    _refused(capsys, ["contact", "--out", str(tmp_path / "b"), "--temperature", "200"], "temperature_c")
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()   # no empty folders left


def test_gyratory_command_writes_a_results_folder(tmp_path, capsys):
    matplotlib.use("Agg")
    out = tmp_path / "gyr"
    assert main(["gyratory", "--size", "quick", "--stones", "80", "--gyrations", "1", "--diameter", "40",
                 "--out", str(out)]) == 0
    for name in ("parameters.json", "gyratory.csv", "timeseries.csv", "air_voids.png",
                 "contact_forces.png", "sample.png", "settled.vtk", "final.vtk",
                 "contact_forces_gyration001.csv"):
        assert (out / name).stat().st_size > 0, name
    with open(out / "gyratory.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["gyration"] for r in rows] == ["0", "1"] and "air_voids" in rows[0]
    params = json.loads((out / "parameters.json").read_text())
    assert params["diameter_m"] == pytest.approx(0.04) and params["n_stones"] == 80
    assert params["binder_placeholder"] is True and params["diameter_placeholder"] is True
    assert params["mix"]["cutoff_m"] == pytest.approx(4e-3)          # the quick size's cut-off
    # the wall time of each phase, and the parts are within the whole
    t = params["timings"]
    assert len(t["gyrations_s"]) == 1 and min(t["settle_s"], t["ramp_s"], t["gyrations_s"][0]) > 0
    assert t["settle_s"] + t["ramp_s"] + sum(t["gyrations_s"]) <= params["wall_time_s"]
    printed = capsys.readouterr().out
    assert "air voids after 1 gyrations" in printed and "time: settle [s]" in printed


def test_creep_command_runs_the_burgers_comparison(tmp_path, capsys):
    matplotlib.use("Agg")
    out = tmp_path / "creep"
    assert main(["creep", "--stones", "60", "--hold", "0.5", "--diameter", "40",
                 "--burgers", "5e7", "5e8", "2e7", "2e7", "--out", str(out)]) == 0
    params = json.loads((out / "parameters.json").read_text())
    assert params["law"] == "burgers" and "maxwell_viscosity" in params["law_placeholders"]
    assert params["law_parameters"]["maxwell_viscosity"] == pytest.approx(5e8)
    assert (out / "strain.png").stat().st_size > 0
    control = tmp_path / "control"
    assert main(["creep", "--stones", "60", "--hold", "0.5", "--diameter", "40", "--law",
                 "hertz_control", "--out", str(control)]) == 0
    params = json.loads((control / "parameters.json").read_text())
    assert params["law"] == "hertz_mindlin" and params["particles"] == "bare stones"
    capsys.readouterr()
    _refused(capsys, ["creep", "--out", str(tmp_path / "bad2"), "--law", "binder_film", "--burgers", "1", "1",
                      "1", "1"], "--burgers")
    _refused(capsys, ["creep", "--out", str(tmp_path / "bad"), "--burgers", "0", "5e8", "2e7", "2e7"],
             "maxwell_modulus")
    # an --out that holds results already is refused, not written over
    _refused(capsys, ["creep", "--out", str(control)], "not empty")


def test_scene_commands_reject_bad_input(tmp_path, capsys):
    _refused(capsys, ["gyratory", "--out", str(tmp_path / "g"), "--gyrations", "0"], "gyrations")
    _refused(capsys, ["cft", "--out", str(tmp_path / "c"), "--travel", "-1"], "travel")
    _refused(capsys, ["reproduce", "--out", str(tmp_path / "r"), "--only", "fig9"], "fig9")
    _refused(capsys, ["reproduce", "--out", str(tmp_path / "r"), "--burgers", "5e7", "5e8"], "--burgers")
    _refused(capsys, ["reproduce", "--out", str(tmp_path / "r"), "--burgers", "guess"], "--burgers")
    _refused(capsys, ["reproduce", "--out", str(tmp_path / "r"), "--burgers", "5e7", "5e8", "0", "2e7"],
             "kelvin_modulus")
    _refused(capsys, ["reproduce", "--out", str(tmp_path / "r"), "--calibration-evaluations", "0"],
             "max_evaluations")
    _refused(capsys, ["reproduce", "--out", str(tmp_path / "r"), "--burgers-steps-per-contact", "0"],
             "steps_per_contact = 0")
    _refused(capsys, ["reproduce", "--out", str(tmp_path / "r"), "--burgers-steps-per-contact", "many"],
             "--burgers-steps-per-contact")
    # a negative number in exponent form is a value, not an option (argparse alone would print
    # its usage and 'expected 4 arguments'): it reaches the value check
    _refused(capsys, ["creep", "--out", str(tmp_path / "n"), "--burgers", "-2e7", "5e8", "2e7", "2e7"],
             "maxwell_modulus = -2e+07")
    _refused(capsys, ["reproduce", "--out", str(tmp_path / "r"), "--burgers", "5e7", "-1.5E-3", "2e7",
                      "2e7"], "maxwell_viscosity'] = -0.0015")
    _refused(capsys, ["gyratory", "--out", str(tmp_path / "m"), "--gradation", str(tmp_path / "none.csv")],
             "--gradation")
    _refused(capsys, ["gyratory", "--out", str(tmp_path / "s"), "--mass-scaling-radius", "median"],
             "--mass-scaling-radius")
    # a time step above the critical one: refused before any settling, naming dt and its range
    _refused(capsys, ["gyratory", "--out", str(tmp_path / "d"), "--stones", "40", "--dt", "1e-2"],
             "dt = 0.01")
    bad = tmp_path / "bad.csv"
    bad.write_text("sieve_mm,passing_percent\n11.2,100\n4,x\n")
    _refused(capsys, ["gyratory", "--out", str(tmp_path / "b"), "--gradation", str(bad)], "line 3")
    assert not any((tmp_path / k).exists() for k in "msdb")     # no empty folders left


def test_default_results_folders_of_one_second_do_not_collide(tmp_path, monkeypatch):
    from argparse import Namespace

    from dem_asphalt.__main__ import _results_folder

    monkeypatch.chdir(tmp_path)
    a = _results_folder(Namespace(out=None, scene="creep"))
    b = _results_folder(Namespace(out=None, scene="creep"))
    assert a != b and a.is_dir() and b.is_dir()


def test_version():
    assert dem_asphalt.__version__ == "0.1.0"
