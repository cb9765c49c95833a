"""The Burgers law's time step: what the step does to a nearly elastic contact, and to the test.

With constants fitted to the binder-film model (the committed quick ensemble's fit), both Burgers
dashpots lock at a contact's time scale and the law is nearly a spring. The stable-step rule alone
(0.2 x 2 sqrt(m*/K_m), the scenes' Burgers step before ``BurgersContact.steps_per_contact``) gives
such a contact about eight steps, and velocity Verlet then lets a rebound gain energy, depending
on the phase of the step at which the contact begins (docs/physics.md 10.1). This benchmark is
the measurement that chose the rule (13 steps per contact); it runs the rule before it. Two
tables:

1. one 3.46 mm stone (S = 315) striking a wall at 0.3 m/s, the contact begun at 12 phases of the
   step: the rebound's restitution e, its lowest and highest value, against the converged value at
   140 steps per contact, for 8.6 (the stable-step rule's step for this contact) to 69 steps per
   contact;
2. the quick Burgers gyratory test (the calibration's runs, seeds 2019, 1, 2, 3) at the stable-step
   rule's dt ("scene dt") and at dt / 1.5 and dt / 2: air-void change over five gyrations, runs
   that stopped, wall time relative to the scene's dt.

    python benchmarks/burgers_time_step.py [--seeds 2019 1 2 3] [--factors 1 1.5 2]
"""

import argparse
import math
import time
from dataclasses import replace

import _common
import numpy as np

from dem_asphalt.contacts import BurgersContact
from dem_asphalt.engine import InstabilityError, ParticleState, PlaneWall, Simulation

#: the Burgers constants the quick ensemble (data/reproduction/quick_ensemble) fitted with the
#: stable-step rule alone, the rule this table replaced (in that folder's history; its fit with
#: the step rule, E_m = 7.58e7 Pa, locks the dashpots in the same way)
FIT = dict(maxwell_modulus=63875877.732317835, maxwell_viscosity=239968795.9251142,
           kelvin_modulus=71018151.20924297, kelvin_viscosity=25994774.472853854)
R, S, V0 = 3.46e-3, 315.0, 0.3


def rebound(law, dt, phase):
    """e of one stone striking a wall, the contact begun a fraction ``phase`` into a step."""
    st = ParticleState(np.array([[0.0, 0.0, R + phase * V0 * dt]]), np.array([R]), density=2650,
                       mass_scaling=S, v=np.array([[0.0, 0.0, -V0]]))
    sim = Simulation(st, law, dt=dt, walls=[PlaneWall((0, 0, 0), (0, 0, 1))], gravity=(0, 0, 0),
                     num_threads=1)
    for _ in range(100000):
        sim.advance(1)
        if sim.state.x[0, 2] > R and sim.state.v[0, 2] > 0:
            return float(sim.state.v[0, 2] / V0)
    raise RuntimeError("no rebound")


def impact_table():
    law = BurgersContact(**FIT)
    m = float(ParticleState(np.zeros((1, 3)), np.array([R]), density=2650, mass_scaling=S).inertial_mass[0])
    # the contact time of the locked law, a spring K_m = E_m R on mass m: pi sqrt(m / K_m)
    tc = math.pi * math.sqrt(m / (FIT["maxwell_modulus"] * R))
    phases = np.arange(12) / 12
    ref = np.mean([rebound(law, tc / 140, p) for p in phases])
    rows = []
    for per in (8.6, 13, 17, 26, 35, 69):
        es = [rebound(law, tc / per, p) for p in phases]
        rows.append({"steps_per_contact": per, "e_min": min(es), "e_max": max(es),
                     "max_error_vs_140_steps": max(abs(e - ref) for e in es), "cost_vs_8_6": per / 8.6})
    return ref, rows


def gyratory_table(seeds, factors):
    """The runs at the scene's own dt first (each seed's dt read from its summary), then at that
    dt / f for every other factor f; a seed whose scene-dt run stopped has no smaller-dt runs."""
    from dem_asphalt.study import calibration_runs, execute

    _, templates = calibration_runs(seeds[0], seeds=seeds, steps_per_contact=None)   # the rule before
    templates = [replace(r, constants=tuple(sorted(FIT.items()))) for r in templates]
    scene_dt = {}
    rows = []
    for f in [1.0] + [f for f in factors if f != 1]:
        changes, stopped, wall, runs = [], 0, 0.0, 0
        for run in templates:
            if f != 1:
                if run.seed not in scene_dt:
                    continue
                run = replace(run, options=tuple(sorted({**dict(run.options),
                                                         "dt": scene_dt[run.seed] / f}.items())))
            runs += 1
            t0 = time.perf_counter()
            try:
                out = execute(run, 1)
                changes.append(100 * (out["air_voids"][-1] - out["air_voids"][0]))
                if f == 1:
                    scene_dt[run.seed] = out["parameters"]["dt"]
            except InstabilityError:
                stopped += 1
            wall += time.perf_counter() - t0
        rows.append({"dt": f"scene dt / {f:g}", "runs": runs, "stopped": stopped,
                     "change_mean_pct_points": float(np.mean(changes)) if changes else float("nan"),
                     "change_min": min(changes, default=float("nan")),
                     "change_max": max(changes, default=float("nan")), "wall_s": wall})
    for r in rows:
        r["wall_vs_scene_dt"] = r["wall_s"] / rows[0]["wall_s"]
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, nargs="+", default=[2019, 1, 2, 3])
    p.add_argument("--factors", type=float, nargs="+", default=[1.0, 1.5, 2.0])
    a = p.parse_args(argv)
    ref, impacts = impact_table()
    gyr = gyratory_table(a.seeds, a.factors)
    fit = ", ".join(f"{k} = {v:.3g}" for k, v in sorted(FIT.items()))
    lines = ["# The Burgers law's time step", "", f"Constants: {fit} (the quick ensemble's fit); "
             f"environment: {_common.environment()}.", "",
             f"One 3.46 mm stone (S = 315) on a wall at 0.3 m/s, 12 phases of onset; e at 140 steps "
             f"per contact: {ref:.5f}.", "",
             "| steps per contact | e lowest | e highest | largest error vs 140 steps | cost vs 8.6 steps |",
             "|---|---|---|---|---|"]
    for r in impacts:
        lines.append(f"| {r['steps_per_contact']:g} | {r['e_min']:.4f} | {r['e_max']:.4f} | "
                     f"{r['max_error_vs_140_steps']:.4f} | {r['cost_vs_8_6']:.2f} |")
    _common.write("burgers_time_step", impacts, "\n".join(lines))
    lines = [f"Quick Burgers gyratory test, seeds {', '.join(map(str, a.seeds))}, five gyrations:", "",
             "| dt | runs | stopped | air-void change, mean (min..max) [%-points] | wall time vs scene dt |",
             "|---|---|---|---|---|"]
    for r in gyr:
        lines.append(f"| {r['dt']} | {r['runs']} | {r['stopped']} | {r['change_mean_pct_points']:.2f} "
                     f"({r['change_min']:.2f}..{r['change_max']:.2f}) | {r['wall_vs_scene_dt']:.2f} |")
    _common.write("burgers_time_step_gyratory", gyr, "\n".join(lines))


if __name__ == "__main__":
    main()
