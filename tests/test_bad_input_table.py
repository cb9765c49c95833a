"""The bad-input table (issue 16): bad values through the API and the command line, each of
which must be refused with a clear error — the API with a ValueError whose message names the
parameter (the expected text is written here, from the rule "name, value, valid range", not
read from the code), the CLI with one line ``error: ...`` naming the option and exit status 2,
no traceback. The test writes the table with its counts to tests/output/bad_input_table.md and
fails on the first case that is not refused as it should be."""

from pathlib import Path

import numpy as np

from dem_asphalt.__main__ import main
from dem_asphalt.contacts import BinderFilmContact, BurgersContact, simulate_contact
from dem_asphalt.contacts.hertz_mindlin import HertzMindlin
from dem_asphalt.fracture import WeibullStrength
from dem_asphalt.materials import Binder, Stone
from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import CompactionFlowTest, CreepTest, GyratoryCompaction

B = Binder.at_temperature(150)
MIX = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=4e-3)
T, H = np.linspace(0, 1e-3, 11), np.linspace(0, 1e-5, 11)
OUT = Path(__file__).parent / "output"

API = [
    ("Binder.relaxation_modulus(-1)", lambda: B.relaxation_modulus(-1.0), "t"),
    ("Binder.relaxation_modulus(nan)", lambda: B.relaxation_modulus(np.nan), "t"),
    ("Binder.creep_compliance(-1)", lambda: B.creep_compliance(-1.0), "t"),
    ("Binder.at_temperature(500)", lambda: Binder.at_temperature(500.0, interpolate=True), "temperature"),
    ("Stone(density=True)", lambda: Stone(density=True), "density"),
    ("Stone(density=-1)", lambda: Stone(density=-1.0), "density"),
    ("Stone(poisson_ratio=0.6)", lambda: Stone(poisson_ratio=0.6), "poisson_ratio"),
    ("Stone(youngs_modulus=nan)", lambda: Stone(youngs_modulus=np.nan), "youngs_modulus"),
    ("MixDesign(binder_content=-0.1)", lambda: MixDesign(Gradation.preset("SMA11"), -0.1), "binder_content"),
    ("MixDesign(binder_content=1.5)", lambda: MixDesign(Gradation.preset("SMA11"), 1.5), "binder_content"),
    ("MixDesign(cutoff=-1)", lambda: MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=-1.0), "cutoff"),
    ("Gradation.preset('XX')", lambda: Gradation.preset("XX"), "XX"),
    ("BinderFilmContact(t=-1)", lambda: BinderFilmContact(Stone(), B, -1e-4), "film_thickness"),
    ("BinderFilmContact(film_stretch=inf)",
     lambda: BinderFilmContact(Stone(), B, 1e-4, film_stretch=np.inf), "film_stretch"),
    ("BinderFilmContact(twist='walls')", lambda: BinderFilmContact(Stone(), B, 1e-4, twist="walls"), "twist"),
    ("BinderFilmContact(twist=1)", lambda: BinderFilmContact(Stone(), B, 1e-4, twist=1), "twist"),
    ("BinderFilmContact(film_law='squeezed')",
     lambda: BinderFilmContact(Stone(), B, 1e-4, film_law="squeezed"), "film_law"),
    ("BinderFilmContact(friction=-1)",
     lambda: BinderFilmContact(Stone(), B, 1e-4, friction=-1.0), "friction"),
    ("BurgersContact(maxwell_modulus=0)", lambda: BurgersContact(maxwell_modulus=0.0), "maxwell_modulus"),
    ("BurgersContact(steps_per_contact=0)", lambda: BurgersContact(steps_per_contact=0.0),
     "steps_per_contact"),
    ("HertzMindlin(restitution=2)", lambda: HertzMindlin(restitution=2.0), "restitution"),
    ("simulate_contact(law='x')", lambda: simulate_contact("x", T, H, stone_radii=(1e-3, 1e-3)), "law"),
    ("simulate_contact(stone_radii=scalar)",
     lambda: simulate_contact(BinderFilmContact(Stone(), B, 1e-4), T, H, stone_radii=1e-3), "stone_radii"),
    ("WeibullStrength(modulus=0)", lambda: WeibullStrength(modulus=0.0), "modulus"),
    ("GyratoryCompaction(temperature_c=500)", lambda: GyratoryCompaction(MIX, 500.0), "temperature"),
    ("GyratoryCompaction(n_stones=0)", lambda: GyratoryCompaction(MIX, n_stones=0), "n_stones"),
    ("GyratoryCompaction(n_stones=2.5)", lambda: GyratoryCompaction(MIX, n_stones=2.5), "n_stones"),
    ("GyratoryCompaction(dt=-1)", lambda: GyratoryCompaction(MIX, dt=-1.0), "dt"),
    ("GyratoryCompaction(dt_safety=0)", lambda: GyratoryCompaction(MIX, dt_safety=0.0), "dt_safety"),
    ("CompactionFlowTest(dt_safety=2)", lambda: CompactionFlowTest(MIX, dt_safety=2.0), "dt_safety"),
    ("GyratoryCompaction(dt_safety=0.9).run()",
     lambda: GyratoryCompaction(MIX, n_stones=40, diameter=0.03, dt_safety=0.9).run(progress=False),
     "dt_safety = 0.9"),
    ("GyratoryCompaction(gyrations=0)", lambda: GyratoryCompaction(MIX, gyrations=0), "gyrations"),
    ("GyratoryCompaction(size='huge')", lambda: GyratoryCompaction(MIX, size="huge"), "size"),
    ("GyratoryCompaction(tilt_deg=45)", lambda: GyratoryCompaction(MIX, tilt_deg=45.0),
     "tilt_deg"),
    ("GyratoryCompaction(pressure=0)", lambda: GyratoryCompaction(MIX, pressure=0.0), "pressure"),
    ("GyratoryCompaction(mass_scaling=-1)",
     lambda: GyratoryCompaction(MIX, mass_scaling=-1.0), "mass_scaling"),
    ("GyratoryCompaction(mass_scaling_radius='big')",
     lambda: GyratoryCompaction(MIX, mass_scaling_radius="big"), "mass_scaling_radius"),
    ("GyratoryCompaction(law=3)", lambda: GyratoryCompaction(MIX, law=3), "law"),
    ("GyratoryCompaction(converged=True, mass_scaling=10)",
     lambda: GyratoryCompaction(MIX, converged=True, mass_scaling=10.0), "mass_scaling"),
    ("GyratoryCompaction(converged=True, dt_safety=0.3)",
     lambda: GyratoryCompaction(MIX, converged=True, dt_safety=0.3), "dt_safety"),
    ("GyratoryCompaction(converged='yes')", lambda: GyratoryCompaction(MIX, converged="yes"), "converged"),
    ("GyratoryCompaction(perturb=2)", lambda: GyratoryCompaction(MIX, perturb=2), "perturb"),
    # a switch is True or False: 1 is refused too, not read as True
    ("GyratoryCompaction(converged=1)", lambda: GyratoryCompaction(MIX, converged=1), "converged"),
    ("GyratoryCompaction(force_gyrations=(99,))",
     lambda: GyratoryCompaction(MIX, force_gyrations=(99,)), "force_gyrations"),
    ("GyratoryCompaction(dt=1).run()",
     lambda: GyratoryCompaction(MIX, n_stones=40, diameter=0.03, dt=1.0).run(progress=False), "dt"),
    ("CreepTest(hold_time=0)", lambda: CreepTest(MIX, hold_time=0.0), "hold_time"),
    ("CreepTest(gyrations=3)", lambda: CreepTest(MIX, gyrations=3), "gyrations"),
    ("CompactionFlowTest(perturb='no')", lambda: CompactionFlowTest(MIX, perturb="no"), "perturb"),
    ("CompactionFlowTest(perturb=None)", lambda: CompactionFlowTest(MIX, perturb=None), "perturb"),
    ("CompactionFlowTest(travel=-1)", lambda: CompactionFlowTest(MIX, travel=-1e-3), "travel"),
    ("CompactionFlowTest(strip_length=1)", lambda: CompactionFlowTest(MIX, strip_length=1.0), "strip_length"),
    ("CompactionFlowTest(n_stones=1)", lambda: CompactionFlowTest(MIX, n_stones=1), "n_stones"),
    ("CompactionFlowTest(settle_mass_scaling=-1)", lambda: CompactionFlowTest(MIX, settle_mass_scaling=-1.0),
     "settle_mass_scaling"),
    ("GyratoryCompaction(seed=-1)", lambda: GyratoryCompaction(MIX, seed=-1), "seed"),
    ("CompactionFlowTest(seed=1.5)", lambda: CompactionFlowTest(MIX, seed=1.5), "seed"),
    ("GyratoryCompaction(mix='SMA11')", lambda: GyratoryCompaction("SMA11"), "mix"),
]

CLI = [
    (["gyratory", "--seed", "-1"], "--seed"),
    (["creep", "--seed", "-1"], "--seed"),
    (["contact", "--seed", "-1"], "--seed"),
    (["contact", "--film", "0"], "--film"),
    (["gyratory", "--stones", "0"], "n_stones"),
    (["gyratory", "--temperature", "500"], "temperature"),
    (["gyratory", "--binder-content", "2"], "binder_content"),
    (["gyratory", "--cutoff", "-2"], "cutoff"),
    (["gyratory", "--dt", "-1"], "dt"),
    (["creep", "--dt-safety", "-0.1"], "dt_safety"),
    (["gyratory", "--gyrations", "0"], "gyrations"),
    (["gyratory", "--mass-scaling", "0"], "mass_scaling"),
    (["gyratory", "--relaxation-target", "0"], "relaxation_target"),
    (["cft", "--mass-scaling", "10", "--relaxation-target", "3"], "relaxation_target"),
    (["gyratory", "--mass-scaling-radius", "huge"], "--mass-scaling-radius"),
    (["gyratory", "--converged", "--mass-scaling", "5"], "mass_scaling"),
    (["gyratory", "--converged", "--mass-scaling-radius", "max"], "mass_scaling_radius"),
    (["gyratory", "--gradation", "no_such_file.csv"], "--gradation"),
    (["gyratory", "--diameter", "-50"], "diameter"),
    (["gyratory", "--threads", "0"], "threads"),
    (["gyratory", "--checkpoint-every", "-1"], "--checkpoint-every"),
    (["gyratory", "--law", "hertz_control", "--burgers", "1", "1", "1", "1"], "--burgers"),
    (["gyratory", "--law", "burgers", "--film-law", "confined"], "--film-law"),
    (["gyratory", "--law", "hertz_control", "--twist", "pairs"], "--twist"),
    (["creep", "--hold", "0"], "hold_time"),
    (["cft", "--travel", "-5"], "travel"),
    (["cft", "--settle-scaling", "0"], "settle_mass_scaling"),
    (["contact", "--steps", "1"], "steps"),
    (["contact", "--radius", "-1"], "--radius"),
    (["contact", "--binder-content", "-1"], "binder_content"),
    (["animate", "no_such_folder"], "frames.npz"),
]


def test_every_bad_input_of_the_table_is_refused_with_a_clear_error(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)      # a run that wrongly starts writes here, not into the repo
    rows, bad = [], []
    for name, call, word in API:
        try:
            call()
            ok, text = False, "accepted"
        except ValueError as err:
            text = str(err).splitlines()[0]
            ok = word in text
        except Exception as err:      # noqa: BLE001 - the table records what else came out
            ok, text = False, f"{type(err).__name__}: {err}"
        rows.append(("API", name, ok, text))
        if not ok:
            bad.append(name)
    for argv, word in CLI:
        code = main(argv)
        err = capsys.readouterr().err.strip()
        lines = err.splitlines()
        ok = code == 2 and len(lines) == 1 and "error:" in lines[0] and word in lines[0] \
            and "Traceback" not in err
        rows.append(("CLI", " ".join(argv), ok, lines[-1] if lines else f"exit {code}, nothing printed"))
        if not ok:
            bad.append(" ".join(argv))
    left = sorted(f.name for f in Path("results").glob("*"))
    n_ok = sum(r[2] for r in rows)
    OUT.mkdir(exist_ok=True)
    table = ["# Bad-input table", "", f"{n_ok} of {len(rows)} refused with a clear error "
             f"(API {sum(r[2] for r in rows if r[0] == 'API')} of {len(API)}, CLI "
             f"{sum(r[2] for r in rows if r[0] == 'CLI')} of {len(CLI)}).", "",
             "| via | input | clear | message |", "|---|---|---|---|"]
    table += [f"| {a} | `{b}` | {'yes' if c else 'NO'} | {d.replace('|', '/')} |" for a, b, c, d in rows]
    (OUT / "bad_input_table.md").write_text("\n".join(table) + "\n")
    assert not bad, f"not refused clearly: {bad}"
    assert not left, f"a refused run left results folders: {left}"
