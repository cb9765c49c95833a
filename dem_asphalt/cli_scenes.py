"""``python -m dem_asphalt gyratory | cft | creep``: the laboratory tests end to end.

mix design -> stones and film (Eq 1) -> gas at 30 % -> gravity settling -> the test -> a results
folder: parameters.json, a time-series CSV, PNG plots and VTK particle snapshots (settled and
final) for ParaView. The quick size uses a fines cut-off of 4 mm instead of 2 mm (fewer, larger
stones: a larger stable time step) so that it runs in a couple of minutes; ``--cutoff 2`` gives
the paper's.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import io, viz
from .mix import Gradation, MixDesign

SCENES = ("gyratory", "cft", "creep")


def add_arguments(p, scene: str) -> None:
    p.add_argument("--size", default="quick", choices=("quick", "paper"),
                   help="quick: a few hundred stones, short; paper: about 5000 stones, full length")
    p.add_argument("--temperature", type=float, default=150.0,
                   help="binder temperature [°C] (PLACEHOLDER binder sets at 130 and 150 °C)")
    p.add_argument("--mix", default="SMA11", choices=("SMA11", "AC11", "SMA11S_DE"),
                   help="gradation (SMA11 and AC11 are PLACEHOLDER envelopes)")
    p.add_argument("--binder-content", type=float, default=0.06, help="binder, mass fraction of the mix")
    p.add_argument("--cutoff", type=float, default=None,
                   help="fines cut-off sieve [mm] (default: 4 for quick, 2 for paper)")
    p.add_argument("--stones", type=int, default=None, help="number of stones (default: by size)")
    p.add_argument("--mass-scaling", type=float, default=None,
                   help="mass scaling S (default: from the inertial number, PHYSICS §10.2)")
    p.add_argument("--seed", type=int, default=2019, help="seed of the stones, gas and strengths")
    p.add_argument("--threads", type=int, default=None, help="OpenMP threads")
    if scene == "gyratory":
        p.add_argument("--gyrations", type=int, default=None, help="gyrations (quick 5, paper 100)")
        p.add_argument("--diameter", type=float, default=None,
                       help="mould diameter [mm] (quick 50, paper 100: PLACEHOLDER)")
    elif scene == "creep":
        p.add_argument("--hold", type=float, default=None, help="hold time [s] (quick 4, paper 200)")
        p.add_argument("--diameter", type=float, default=None, help="mould diameter [mm]")
    else:
        p.add_argument("--travel", type=float, default=None,
                       help="strip travel [mm] (quick 5, paper 40: PLACEHOLDER)")


def _mix(args) -> MixDesign:
    cutoff = args.cutoff if args.cutoff is not None else (4.0 if args.size == "quick" else 2.0)
    return MixDesign(Gradation.preset(args.mix), args.binder_content, cutoff=cutoff * 1e-3)


def run(args, out: Path):
    """Run the scene of ``args``; write the results folder; return (summary rows, parameters)."""
    from .scenes import CompactionFlowTest, CreepTest, GyratoryCompaction

    mix = _mix(args)
    common = {"size": args.size, "n_stones": args.stones, "mass_scaling": args.mass_scaling,
              "seed": args.seed, "num_threads": args.threads}
    if args.scene == "gyratory":
        res = GyratoryCompaction(mix, args.temperature, gyrations=args.gyrations,
                                 diameter=None if args.diameter is None else args.diameter * 1e-3,
                                 **common).run()
        io.write_csv(out / "gyratory.csv", {"gyration": res.gyration, "air_voids": res.air_voids,
                                            "air_void_change": res.air_void_change,
                                            "height_m": res.height, "fractured_stones": res.fractured})
        io.write_csv(out / "timeseries.csv", res.series)
        for g, f in res.force_distributions.items():
            io.write_csv(out / f"contact_forces_gyration{g:03d}.csv", {"F_over_R0s2_pa": f})
        viz.air_voids_figure({"change of air voids": (res.gyration, res.air_voids)}).savefig(
            out / "air_voids.png", dpi=120)
        viz.force_distribution_figure({f"gyration {g}": f for g, f in res.force_distributions.items()}
                                      ).savefig(out / "contact_forces.png", dpi=120)
        rows = [("air voids after the pressure ramp [%]", 100 * res.air_voids[0]),
                (f"air voids after {res.gyration[-1]} gyrations [%]", 100 * res.air_voids[-1]),
                ("change [%-points]", 100 * res.air_void_change[-1]),
                ("fractured stones", res.fractured[-1])]
        if res.force_distributions:
            g_last = max(res.force_distributions)
            f = res.force_distributions[g_last]
            if f.size:
                rows += [(f"max F/R0s^2 at gyration {g_last} [MPa]", f[-1] / 1e6),
                         (f"median F/R0s^2 at gyration {g_last} [MPa]", float(np.median(f)) / 1e6)]
    elif args.scene == "creep":
        res = CreepTest(mix, args.temperature, hold_time=args.hold,
                        diameter=None if args.diameter is None else args.diameter * 1e-3,
                        **common).run()
        io.write_csv(out / "creep.csv", {"time_s": res.time, "strain": res.strain,
                                         "height_m": res.height, "pressure_pa": res.pressure})
        viz.creep_figure({"new model": (res.time, res.strain)}).savefig(out / "strain.png", dpi=120)
        rows = [("strain at the end of the ramp [%]", 100 * float(np.interp(1.0, res.time, res.strain))),
                ("strain at the end [%]", 100 * res.strain[-1])]
    else:
        res = CompactionFlowTest(mix, args.temperature,
                                 travel=None if args.travel is None else args.travel * 1e-3,
                                 **{k: val for k, val in common.items()}).run()
        io.write_csv(out / "cft.csv", {"time_s": res.time, "displacement_m": res.displacement,
                                       "pressure_pa": res.pressure, "uplift_m": res.uplift})
        viz.cft_figure({"new model": (res.displacement, res.pressure, res.uplift)}).savefig(
            out / "pressure_uplift.png", dpi=120)
        rows = [("strip travel [mm]", 1e3 * res.displacement[-1]),
                ("final strip pressure [kPa]", res.pressure[-1] / 1e3),
                ("max uplift [mm]", 1e3 * res.uplift.max()), ("min uplift [mm]", 1e3 * res.uplift.min())]
    smp = res.sample
    st = smp.sim.state
    io.write_vtk(out / "final.vtk", st.x, st.radius, stone_radius=st.stone_radius, velocity=st.v,
                 fields={"fractured": smp.sim.fracture_state.count})
    viz.sample_figure(st.x, st.radius, color=st.x[:, 2] * 1e3, clabel="z [mm]",
                      title=f"{args.scene}: final state").savefig(out / "sample.png", dpi=120)
    rows += [("stones", st.n), ("film thickness t [mm]", smp.film_thickness * 1e3),
             ("mass scaling S", res.parameters["mass_scaling"]), ("time step dt [s]", smp.sim.dt),
             *((f"check: {k}", val) for k, val in res.checks.items()),
             ("wall time [s]", res.wall_time)]
    return rows, res.parameters


def print_table(rows) -> None:
    width = max(len(k) for k, _ in rows)
    for k, val in rows:
        text = f"{val:.4g}" if isinstance(val, float) else str(val)
        print(f"  {k:<{width}}  {text}")
