"""Speed against error of the gyratory test's levers, judged on an ensemble of settled samples.

One settled sample per seed (the scene's defaults: SMA11 6 %, 150 °C, 2 mm cut-off as in the
paper, 300 stones in a 50 mm mould, uniform S from the inertial number, §10.2), copied, and the
test run on each copy with each lever:

- uniform S/16 (the reference, the best converged run the others are compared with), S/4 and
  S: uniform mass scaling, S the scene's choice from the inertial number;
- uniform S, perturbed: the same with every position moved by one unit in the last place --
  the chaos floor, the spread of runs that differ only by rounding;
- graded "mean" at S/4 and S (D21): stones below the mean stone radius scaled up to that
  radius's inertial number, so the small stones no longer set the time step (dt about 2x).

With --set time-step, the time step alone at the scene's S with graded scaling: dt/4 (the
reference), dt/2, the scene's dt (0.2 of the normal estimate of the critical step, §10.1) and its
last-bit perturbed copy (the chaos floor), and 2 dt.

With --set reference, whether the reference itself has converged: uniform S/64 against S/16 (no
perturbed pair: the chaos floors are those of the mass-scaling set on the same seeds).

With --set unscaled, the same at the real mass: S = 1 (the reference) against uniform S/64.
With --reuse its S/64 runs are the reference set's stored runs of the same seeds (the same
settled sample and the same lever, so the same numbers bit for bit), not run again.

With --set near-real, the two cheaper runs nearest the real mass against S = 1: graded scaling
at S = 1 (the stones below the mean radius get its inertia, so the smallest no longer set dt;
D21) and uniform S = 4 (half the steps); with --reuse the S = 1 runs are the unscaled set's.
With --set real-dt, S = 1 at twice the scene's dt (the dt of uniform S = 4) against S = 1:
whether what moves between S = 1 and S = 4 is the mass or the step.
With --set near-real-dt, graded scaling at S = 1 at twice its scene dt (a quarter of the steps
of S = 1) against S = 1. (Three times that dt is refused: above the critical step of the
tangential spring of the stiffest expected contact.) With --set near-real-max, the same with
every stone below the largest scaled up to its inertia (radius "max": dt about 2.2x that of
"mean", the total inertial mass 4.5x the real one on seed 2019's sample, against 1.15x).
With --set real-chaos, S = 1 and its last-bit perturbed copy: the chaos floor at the real mass
(with --reuse the S = 1 runs are the unscaled set's, or the near-real-dt set's for seeds the
unscaled set does not have).

With --set sample-size, whether the scene's default holds on larger samples, where one sample is
closer to an ensemble (--stones 1000 --diameter 0.07: the medium study's; --stones 5000
--diameter 0.10: the paper's; stored per stone count, benchmarks/out/gyratory_size_<N>_runs.json):
the scene's default (graded "mean" at the scene's S and dt) and its last-bit perturbed copy (the
chaos floor of that size) against graded "mean" at S = 1 and twice its dt -- the run nearest the
real mass that larger samples afford (at 300 stones it ends -0.05 +- 0.27 %-points from S = 1
on nine seeds, the near-real-dt set; S = 1 itself takes four times its steps), so the reference
of this set stands in for S = 1 and is not S = 1.

With --set neck, whether the neck of D19 is what makes the answer depend on S: the test run
without it (film_stretch = 0, the tension drops at h = 0; the samples settled with it) at uniform
S/16 (the reference), uniform S and its perturbed copy (the floor), and graded S. Set beside the
mass-scaling set's rows (with the neck), the paired S-minus-S/16 difference with and without the
neck says how much of it the neck makes.

Per run: the change of air voids over the gyrations, the median F/R0^2 of the stone-bearing
contacts at the last gyration (D15), the fractured count, and the test's wall time. The table
gives, per lever, the ensemble mean of each quantity, the mean paired difference to the reference
with its standard error, the chaos floor beside it, and the wall time relative to the reference.

    python benchmarks/gyratory_levers.py [--set mass-scaling|time-step|reference|unscaled|near-real|
                                                near-real-dt|near-real-max|real-dt|
                                                real-chaos|sample-size|neck]
                                         [--seeds 5]
                                         [--first-seed 2019] [--append] [--reuse]
                                         [--gyrations 3] [--stones 300] [--diameter 0.05]
                                         [--threads N]
"""

import argparse
import dataclasses
import json
import math

import _common
import numpy as np

from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import GyratoryCompaction
from dem_asphalt.scenes.sample import copy_sample, perturb_positions, resolve_scaling_radius

# each set: its levers (the first is the reference), and the pair whose rms difference is the
# chaos floor (a run and its last-bit perturbed copy; chaos None: the pair of the set chaos_from
# names, default mass-scaling); dt_factor: that multiple of the scene's dt at the lever's S and radius
SETS = {
    "mass-scaling": dict(name="gyratory_levers", chaos=(2, 3), levers=(
        ("uniform S/16 (reference)", dict(factor=1 / 16, radius=None)),
        ("uniform S/4", dict(factor=0.25, radius=None)),
        ("uniform S (the scene's S)", dict(factor=1.0, radius=None)),
        ("uniform S, perturbed", dict(factor=1.0, radius=None, perturb=True)),
        ('graded "mean", S/4', dict(factor=0.25, radius="mean")),
        ('graded "mean", S', dict(factor=1.0, radius="mean")))),
    "time-step": dict(name="gyratory_time_step", chaos=(2, 3), levers=(
        ('graded "mean", S, dt/4 (reference)', dict(factor=1.0, radius="mean", dt_factor=0.25)),
        ('graded "mean", S, dt/2', dict(factor=1.0, radius="mean", dt_factor=0.5)),
        ('graded "mean", S, the scene\'s dt', dict(factor=1.0, radius="mean")),
        ('graded "mean", S, the scene\'s dt, perturbed', dict(factor=1.0, radius="mean", perturb=True)),
        ('graded "mean", S, 2 dt', dict(factor=1.0, radius="mean", dt_factor=2.0)))),
    "reference": dict(name="gyratory_reference", chaos=None, levers=(
        ("uniform S/64 (reference)", dict(factor=1 / 64, radius=None)),
        ("uniform S/16", dict(factor=1 / 16, radius=None)))),
    "unscaled": dict(name="gyratory_unscaled", chaos=None, chaos_from="real-chaos", levers=(
        ("S = 1, no mass scaling (reference)", dict(mass_scaling=1.0, radius=None)),
        ("uniform S/64", dict(factor=1 / 64, radius=None))),
        reuse={"uniform S/64": [("reference", "uniform S/64 (reference)")]}),
    "near-real": dict(name="gyratory_near_real", chaos=None, chaos_from="real-chaos", levers=(
        ("S = 1, no mass scaling (reference)", dict(mass_scaling=1.0, radius=None)),
        ('graded "mean", S = 1', dict(mass_scaling=1.0, radius="mean")),
        ("uniform S = 4", dict(mass_scaling=4.0, radius=None))),
        reuse={"S = 1, no mass scaling (reference)": [("unscaled", "S = 1, no mass scaling (reference)")]}),
    "real-dt": dict(name="gyratory_real_dt", chaos=None, chaos_from="real-chaos", levers=(
        ("S = 1, no mass scaling (reference)", dict(mass_scaling=1.0, radius=None)),
        ("S = 1, 2 dt", dict(mass_scaling=1.0, radius=None, dt_factor=2.0))),
        reuse={"S = 1, no mass scaling (reference)": [("unscaled", "S = 1, no mass scaling (reference)")]}),
    "near-real-dt": dict(name="gyratory_near_real_dt", chaos=None, chaos_from="real-chaos", levers=(
        ("S = 1, no mass scaling (reference)", dict(mass_scaling=1.0, radius=None)),
        ('graded "mean", S = 1, 2 dt', dict(mass_scaling=1.0, radius="mean", dt_factor=2.0))),
        reuse={"S = 1, no mass scaling (reference)": [("unscaled", "S = 1, no mass scaling (reference)")]}),
    "near-real-max": dict(name="gyratory_near_real_max", chaos=None, chaos_from="real-chaos", levers=(
        ("S = 1, no mass scaling (reference)", dict(mass_scaling=1.0, radius=None)),
        ('graded "max", S = 1, 2 dt', dict(mass_scaling=1.0, radius="max", dt_factor=2.0))),
        reuse={"S = 1, no mass scaling (reference)": [("unscaled", "S = 1, no mass scaling (reference)")]}),
    "real-chaos": dict(name="gyratory_real_chaos", chaos=(0, 1), levers=(
        ("S = 1, no mass scaling (reference)", dict(mass_scaling=1.0, radius=None)),
        ("S = 1, perturbed", dict(mass_scaling=1.0, radius=None, perturb=True))),
        # S = 1 from the unscaled set, or (seeds 2024-2027) from the near-real-dt set
        reuse={"S = 1, no mass scaling (reference)": [
            ("unscaled", "S = 1, no mass scaling (reference)"),
            ("near-real-dt", "S = 1, no mass scaling (reference)")]}),
    "sample-size": dict(name="gyratory_size_{stones}", chaos=(1, 2), levers=(
        ('graded "mean", S = 1, 2 dt (reference)', dict(mass_scaling=1.0, radius="mean", dt_factor=2.0)),
        ('graded "mean", S (the scene\'s default)', dict(factor=1.0, radius="mean")),
        ('graded "mean", S, perturbed', dict(factor=1.0, radius="mean", perturb=True)))),
    "neck": dict(name="gyratory_neck", chaos=(1, 2), levers=(
        ("no neck, uniform S/16 (reference)", dict(factor=1 / 16, radius=None, film_stretch=0.0)),
        ("no neck, uniform S", dict(factor=1.0, radius=None, film_stretch=0.0)),
        ("no neck, uniform S, perturbed", dict(factor=1.0, radius=None, film_stretch=0.0, perturb=True)),
        ('no neck, graded "mean", S', dict(factor=1.0, radius="mean", film_stretch=0.0)))),
}


def scene_dt(settled, s, radius):
    """The test's dt that the scene gives the settled sample at S = s and graded radius
    (Simulation.set_mass_scaling on a copy)."""
    sim = settled.sim.copy()
    sim.set_mass_scaling(s, radius=resolve_scaling_radius(radius, settled.stone_radii))
    return sim.dt


def run_lever(mix, settled, lever, gyrations, n_stones, cutoff_seed, threads=None, diameter=0.05):
    """One lever's test on a copy of the settled sample (film_stretch: the test's law with that
    D19 neck length, the sample settled with the scene's)."""
    smp = copy_sample(settled)
    if "film_stretch" in lever:
        law = dataclasses.replace(smp.sim.law, film_stretch=lever["film_stretch"])
        smp.sim.law = law
        smp = dataclasses.replace(smp, law=law)
        smp.parameters["law_parameters"]["film_stretch"] = lever["film_stretch"]
    if lever.get("perturb"):
        perturb_positions(smp)
    s = lever.get("mass_scaling") or settled.parameters["mass_scaling"] * lever["factor"]
    dt = scene_dt(settled, s, lever["radius"]) * lever["dt_factor"] if "dt_factor" in lever else None
    g = GyratoryCompaction(mix, 150.0, diameter=diameter, n_stones=n_stones, gyrations=gyrations,
                           mass_scaling=s, mass_scaling_radius=lever["radius"], dt=dt, seed=cutoff_seed,
                           num_threads=threads)
    r = g.run(progress=False, sample=smp)
    f = r.force_distributions[gyrations]
    return dict(change=float(r.air_void_change[-1]), voids_start=float(r.air_voids[0]),
                voids_end=float(r.air_voids[-1]),
                median_f=float(np.median(f)) if f.size else math.nan, fractured=int(r.fractured[-1]),
                dt=r.parameters["dt"], wall=r.wall_time)


def se(d):
    """The standard error of a paired mean (none from one seed: nan, which the table names)."""
    return float(d.std(ddof=1) / math.sqrt(d.size)) if d.size > 1 else math.nan


def chaos_pairs(chosen, runs, seeds):
    """The (perturbed, unperturbed) run pairs of the chaos floor, and what they are: this set's
    pair, or (chaos None) the stored pair of the set named by chaos_from (default the
    mass-scaling set; at the real mass the real-chaos set) on the seeds both have (none: no floor)."""
    if chosen["chaos"] is not None:
        levers = chosen["levers"]
        base, pert = (runs[levers[k][0]] for k in chosen["chaos"])
        return (list(zip(pert, base, strict=True)), "the chaos floor is the rms difference between "
                f"the {levers[chosen['chaos'][0]][0]} run and its last-bit perturbed copy")
    from_set = chosen.get("chaos_from", "mass-scaling")
    other = SETS[from_set]
    store = _common.OUT / f"{other['name']}_runs.json"
    if store.exists():
        saved = json.loads(store.read_text())["runs"]
        base, pert = (saved[other["levers"][k][0]] for k in other["chaos"])
        by_seed = {q["seed"]: q for q in base}
        pairs = [(q, by_seed[q["seed"]]) for q in pert if q["seed"] in seeds]
        have = sorted(q["seed"] for q, _ in pairs)
        if have:
            which = ("these seeds" if set(have) == set(seeds) else
                     f"seeds {', '.join(map(str, have))} of these (the others have no pair)")
            return pairs, (f"the chaos floor is the rms difference between the {from_set} set's "
                           f"{other['levers'][other['chaos'][0]][0]} run and its last-bit perturbed "
                           f"copy on {which}")
    nan = dict(change=math.nan, voids_end=math.nan, median_f=math.nan)
    return [(nan, nan)], f"no chaos floor (the {from_set} set has no runs of these seeds)"


def stored_run(chosen, name, seed):
    """The run of lever `name` on `seed` that another set has stored (the set's `reuse` names it:
    the same lever under that set's name; a list of such sets: the first that has the seed), or
    None."""
    for other_set, other_name in chosen.get("reuse", {}).get(name, []):
        store = _common.OUT / f"{SETS[other_set]['name']}_runs.json"
        if not store.exists():
            continue
        by_seed = {q["seed"]: q for q in json.loads(store.read_text())["runs"][other_name]}
        if seed in by_seed:
            return {**by_seed[seed], "reused_from": SETS[other_set]["name"]}
    return None


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--first-seed", type=int, default=2019)
    p.add_argument("--append", action="store_true",
                   help="add these seeds to the set's stored runs (benchmarks/out/<name>_runs.json)")
    p.add_argument("--gyrations", type=int, default=3)
    p.add_argument("--stones", type=int, default=300)
    p.add_argument("--diameter", type=float, default=0.05, help="the mould's diameter [m]")
    p.add_argument("--threads", type=int, default=None,
                   help="threads of every run (default: the engine's choice)")
    p.add_argument("--set", choices=sorted(SETS), default="mass-scaling",
                   help="the levers: mass scaling (uniform, graded), the time step at the scene's S, "
                        "S/64 against S/16 (reference), S = 1 against S/64 (unscaled), graded S = 1 "
                        "and uniform S = 4 against S = 1 (near-real), graded S = 1 at 2 dt (near-real-dt), "
                        "the same graded below the largest radius (near-real-max), "
                        "S = 1 at 2 dt (real-dt), S = 1 and its "
                        "perturbed copy (real-chaos), the scene's default and its perturbed copy "
                        "against graded S = 1 at 2 dt on larger samples (sample-size), or the test "
                        "without the D19 neck (neck)")
    p.add_argument("--reuse", action="store_true",
                   help="take a lever's run from another set's stored runs of the same seed where "
                        "the set names one (unscaled: S/64 from the reference set; near-real, "
                        "near-real-dt, near-real-max, real-dt and real-chaos: S = 1 from the "
                        "unscaled set; real-chaos also from the near-real-dt set) instead of "
                        "running it again")
    p.add_argument("--table-only", action="store_true",
                   help="rebuild the table from the set's benchmarks/out/<name>_runs.json")
    a = p.parse_args(argv)
    chosen = SETS[a.set]
    LEVERS = chosen["levers"]
    set_name = chosen["name"].format(stones=a.stones)    # (sample-size: one store per stone count)
    store = _common.OUT / f"{set_name}_runs.json"
    if a.table_only:
        saved = json.loads(store.read_text())
        runs, scene_s = saved["runs"], saved["scene_mass_scaling"]
        a.stones, a.gyrations = saved["stones"], saved["gyrations"]
        a.diameter = saved.get("diameter", 0.05)      # (stores written before the option: 50 mm)
    else:
        mix = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=2e-3)
        runs = {name: [] for name, _ in LEVERS}
        seeds = range(a.first_seed, a.first_seed + a.seeds)
        if a.append:
            saved = json.loads(store.read_text())
            have_d = saved.get("diameter", 0.05)
            if (saved["stones"], saved["gyrations"], have_d) != (a.stones, a.gyrations, a.diameter):
                raise SystemExit(f"--append: the stored runs have {saved['stones']} stones, "
                                 f"{saved['gyrations']} gyrations and a {have_d} m mould, not "
                                 f"{a.stones}, {a.gyrations} and {a.diameter} m")
            runs = saved["runs"]
            if list(runs) != [name for name, _ in LEVERS]:
                raise SystemExit(f"--append: the stored levers {list(runs)} are not this set's")
            have = {q["seed"] for q in runs[LEVERS[0][0]]}
            if have & set(seeds):
                raise SystemExit(f"--append: seeds {sorted(have & set(seeds))} are stored already")
        for seed in seeds:
            settled = GyratoryCompaction(mix, 150.0, diameter=a.diameter, n_stones=a.stones,
                                         gyrations=a.gyrations, seed=seed,
                                         mass_scaling_radius=None,
                                         num_threads=a.threads).prepare(progress=False)
            scene_s = settled.parameters["mass_scaling"]
            for name, lever in LEVERS:
                out = stored_run(chosen, name, seed) if a.reuse else None
                if out is None:
                    out = run_lever(mix, settled, lever, a.gyrations, a.stones, seed, a.threads,
                                    a.diameter)
                out.pop("seed", None)
                runs[name].append({"seed": seed, **out})
                print(f"seed {seed} {name}: {out}", flush=True)
        _common.OUT.mkdir(exist_ok=True)
        store.write_text(json.dumps({"runs": runs, "scene_mass_scaling": scene_s, "stones": a.stones,
                                     "gyrations": a.gyrations, "diameter": a.diameter}, indent=1))
    ref = runs[LEVERS[0][0]]
    pairs, floor_from = chaos_pairs(chosen, runs, [q["seed"] for q in ref])
    floor_c = float(np.sqrt(np.mean([(q["change"] - b["change"]) ** 2 for q, b in pairs])))
    floor_e = float(np.sqrt(np.mean([(q["voids_end"] - b["voids_end"]) ** 2 for q, b in pairs])))
    floor_f = float(np.sqrt(np.mean([(q["median_f"] / b["median_f"] - 1) ** 2 for q, b in pairs])))
    rows = []
    for name, _ in LEVERS:
        rs = runs[name]
        dc = np.array([q["change"] - r["change"] for q, r in zip(rs, ref, strict=True)])
        d0 = np.array([q["voids_start"] - r["voids_start"] for q, r in zip(rs, ref, strict=True)])
        de = np.array([q["voids_end"] - r["voids_end"] for q, r in zip(rs, ref, strict=True)])
        df = np.array([q["median_f"] / r["median_f"] - 1.0 for q, r in zip(rs, ref, strict=True)])
        n = len(rs)
        rows.append(dict(lever=name, seeds=n, dt=float(np.mean([q["dt"] for q in rs])),
                         change_mean=float(np.mean([q["change"] for q in rs])),
                         change_diff=float(dc.mean()), change_diff_se=se(dc),
                         change_floor=floor_c,
                         start_diff=float(d0.mean()), start_diff_se=se(d0),
                         end_diff=float(de.mean()), end_diff_se=se(de),
                         end_floor=floor_e, voids_end_mean=float(np.mean([q["voids_end"] for q in rs])),
                         median_f_mean=float(np.mean([q["median_f"] for q in rs])),
                         median_f_diff=float(df.mean()),
                         median_f_diff_se=se(df),
                         median_f_floor=floor_f,
                         fractured_mean=float(np.mean([q["fractured"] for q in rs])),
                         wall_vs_reference=sum(q["wall"] for q in rs) / sum(q["wall"] for q in ref)))
    lines = ["# Gyratory compaction: levers against the reference on an ensemble", "",
             f"{a.stones} stones, {1e3 * a.diameter:g} mm mould, SMA11 6 %, 150 °C, 2 mm cut-off, "
             f"{a.gyrations} gyration{'s' if a.gyrations != 1 else ''}, "
             f"seeds {', '.join(str(q['seed']) for q in ref)}, one settled sample per seed run with every "
             "lever; the scene's S (from each sample's mean stone diameter, §10.2; the last seed's) = "
             f"{scene_s:g}. Differences are paired (lever minus reference on "
             f"the same sample), mean ± standard error over the seeds; {floor_from}. "
             f"Environment: "
             f"{_common.environment()}.", "",
             "| lever | dt [s] | voids after the ramp, minus reference [%-pt] | voids at the end [%] | "
             "minus reference [%-pt] | chaos floor [%-pt] | change over the gyrations [%-pt] | "
             "minus reference [%-pt] | chaos floor [%-pt] | median F/R0² [MPa] | vs reference | "
             "chaos floor | fractured | wall time vs reference |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]

    def pm(mean, se, digits=2):      # mean ± its standard error in percent (one seed: no error)
        return f"{100 * mean:+.{digits}f}" + (f" ± {100 * se:.{digits}f}" if se == se else " (one seed)")

    for r in rows:
        lines.append(f"| {r['lever']} | {r['dt']:.3g} | "
                     f"{pm(r['start_diff'], r['start_diff_se'])} | "
                     f"{100 * r['voids_end_mean']:.2f} | "
                     f"{pm(r['end_diff'], r['end_diff_se'])} | "
                     f"{100 * r['end_floor']:.2f} | "
                     f"{100 * r['change_mean']:.2f} | "
                     f"{pm(r['change_diff'], r['change_diff_se'])} | "
                     f"{100 * r['change_floor']:.2f} | {1e-6 * r['median_f_mean']:.3f} | "
                     f"{pm(r['median_f_diff'], r['median_f_diff_se'], 1)} % | "
                     f"{100 * r['median_f_floor']:.1f} % | {r['fractured_mean']:.1f} | "
                     f"{r['wall_vs_reference']:.2f} |")
    _common.write(set_name, rows, "\n".join(lines))


if __name__ == "__main__":
    main()
