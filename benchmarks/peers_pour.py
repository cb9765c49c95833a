"""Side by side on the peers' Hertz-Mindlin pour scene: this engine (1 and 2 threads; and the
binder-film law on the same spheres, 2 threads), LIGGGHTS (1 and 2 MPI ranks, x-split as in the
deck) and YADE, in one run, for N = 1000, 8000, 64000.

    python benchmarks/peers_pour.py [--sizes 1000 8000 64000] [--steps 20000 20000 10000]
                                    [--repeat 3] [--peers DIR] [--chaos 4]

The decks are benchmarks/peers/ (README.md there: the scene, the physics, how each peer runs).

Peers come from Debian packages (apt-get install -y liggghts yade openmpi-bin); a peer that is not
installed is reported as missing, not silently left out. Throughput = N x steps / loop time,
the best of --repeat runs for this engine and LIGGGHTS, taken in turns (timings on a shared
2-core machine move by 10-30 % from run to run), once for YADE (10x slower). The physical check
is the mean final height of the particle centres. Cost per particle-step is compared across N
for each code: in this scene it is not a pure function of N (the taller columns of larger N
are still falling after a fixed number of steps, with fewer contacts), so the peers' own
variation is the yardstick; benchmarks/engine_scaling.py measures it in one phase of motion.

The pour is chaotic: its final heights are compared against a chaos floor, this engine's own
spread when every coordinate of the scene moves by k nm (k = 1 .. --chaos, one thread each).
"""

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import _common

HERE = Path(__file__).resolve().parent


def find_peers(arg):
    for cand in ([arg] if arg else []) + [HERE / "peers"]:
        if cand and (Path(cand) / "pour.liggghts").is_file():
            return Path(cand)
    raise SystemExit("the peers' decks were not found: pass --peers DIR (the folder with pour.liggghts)")


def ours(scene, steps, threads, law="hertz_mindlin"):
    out = subprocess.run([sys.executable, "-m", "dem_asphalt.benchmarks.pour", "--scene", str(scene),
                          "--steps", str(steps), "--threads", str(threads), "--law", law],
                         capture_output=True, text=True, check=True, env=os.environ.copy())
    r = json.loads(out.stdout.strip().splitlines()[-1])
    return r["wall_time_s"], r["mean_height_m"]


def shifted_scene(scene, work, nm):
    """The scene with every coordinate moved by ``nm`` nanometres (radii unchanged)."""
    import numpy as np

    head = scene.read_text().splitlines()[0]
    data = np.loadtxt(scene, comments="#", ndmin=2)
    data[:, :3] += nm * 1e-9
    out = work / f"scene_shift{nm}.txt"
    with open(out, "w") as f:
        f.write(head + "\n")
        np.savetxt(f, data, fmt="%.12f")
    return out


def liggghts(peers, scene, work, steps, ranks):
    data = work / "scene.data"
    subprocess.run([sys.executable, str(peers / "liggghts_data.py"), str(scene), str(data)], check=True)
    w = re.search(r"W=([0-9.eE+-]+)", scene.read_text().splitlines()[0]).group(1)
    dump = work / f"end{ranks}.dump"
    cmd = ["liggghts", "-in", str(peers / "pour.liggghts"), "-var", "data", str(data), "-var", "W", w,
           "-var", "steps", str(steps), "-var", "dumpfile", str(dump), "-var", "px", str(ranks),
           "-echo", "none", "-log", "none"]
    if ranks > 1:
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(ranks)] + cmd
    out = subprocess.run(cmd, capture_output=True, text=True, check=True, cwd=work)
    loop = float(re.search(r"Loop time of ([0-9.eE+-]+)", out.stdout).group(1))
    atoms = dump.read_text().split("ITEM: ATOMS")[1].strip().splitlines()[1:]
    z = [float(line.split()[3]) for line in atoms]
    return loop, sum(z) / len(z)


def yade(peers, scene, steps):
    env = dict(os.environ, SCENE=str(scene), STEPS=str(steps))
    out = subprocess.run(["yade", "-n", "-x", "-j1", str(peers / "pour_yade.py")], capture_output=True,
                         text=True, env=env, check=True)
    m = re.search(r"YADE_RESULT .*wall=([0-9.eE+-]+).*zmean=([0-9.eE+-]+)", out.stdout)
    return float(m.group(1)), float(m.group(2))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", type=int, nargs="+", default=[1000, 8000, 64000])
    p.add_argument("--steps", type=int, nargs="+", default=[20000, 20000, 10000],
                   help="steps for each size (one value: the same for all)")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--peers", default=None)
    p.add_argument("--chaos", type=int, default=4,
                   help="runs of this engine on the scene shifted by 1..K nm: the height's chaos floor")
    a = p.parse_args(argv)
    steps = a.steps * len(a.sizes) if len(a.steps) == 1 else a.steps
    if len(steps) != len(a.sizes):
        raise SystemExit("--steps: give one value or one per size")
    peers = find_peers(a.peers)
    rows, missing, floors = [], [], {}
    for n, n_steps in zip(a.sizes, steps, strict=True):
        with tempfile.TemporaryDirectory() as tmp:
            work = Path(tmp)
            scene = work / "scene.txt"
            subprocess.run([sys.executable, str(peers / "make_scene.py"), str(n), str(scene)], check=True,
                           capture_output=True)
            runs = [("dem_asphalt", 1, ours, (scene, n_steps, 1)),
                    ("dem_asphalt", 2, ours, (scene, n_steps, 2)),
                    ("dem_asphalt binder film", 2, ours, (scene, n_steps, 2, "binder_film"))]
            if shutil.which("liggghts"):
                runs += [("LIGGGHTS", 1, liggghts, (peers, scene, work, n_steps, 1))]
                if shutil.which("mpirun"):
                    runs += [("LIGGGHTS", 2, liggghts, (peers, scene, work, n_steps, 2))]
            else:
                missing.append("LIGGGHTS")
            best = {}
            for _ in range(a.repeat):
                for code, par, fn, args in runs:
                    wall, height = fn(*args)
                    if (code, par) not in best or wall < best[(code, par)][0]:
                        best[(code, par)] = (wall, height)
            if shutil.which("yade"):
                best[("YADE", 1)] = yade(peers, scene, n_steps)
            else:
                missing.append("YADE")
            shifted = [ours(shifted_scene(scene, work, k), n_steps, 1)[1] for k in range(1, a.chaos + 1)]
            if shifted:
                h0 = best[("dem_asphalt", 1)][1]
                heights = [h0] + shifted
                floors[n] = (100 * (max(heights) - min(heights)) / h0, heights)
            for (code, par), (wall, height) in best.items():
                rows.append(dict(N=n, steps=n_steps, code=code, parallel=par, loop_time_s=wall,
                                 particle_steps_per_s=n * n_steps / wall, mean_height_m=height))
                print(rows[-1], flush=True)
    lines = ["# Hertz-Mindlin pour: this engine against the peers", "",
             f"steps of 1e-5 s per N: {dict(zip(a.sizes, steps, strict=True))}; best of {a.repeat} "
             f"runs taken in turns (YADE: one run); environment: {_common.environment()}. Parallel = threads "
             "(dem_asphalt) or MPI ranks (LIGGGHTS). 'binder film' runs the paper's contact law on the "
             "same spheres (not the peers' physics: its height is not compared).",
             f"Not installed: {', '.join(sorted(set(missing)))}." if missing else "", "",
             "| N | code | parallel | particle-steps / s | x LIGGGHTS best | cost per particle-step vs "
             "N = smallest | mean final height [mm] | vs LIGGGHTS 1 rank |",
             "|---|---|---|---|---|---|---|---|"]
    first = {}
    for r in rows:
        first.setdefault((r["code"], r["parallel"]), r["particle_steps_per_s"])
    for n in a.sizes:
        sub = [r for r in rows if r["N"] == n]
        lg = [r for r in sub if r["code"] == "LIGGGHTS"]
        best_lg = max((r["particle_steps_per_s"] for r in lg), default=None)
        ref_h = next((r["mean_height_m"] for r in lg if r["parallel"] == 1), None)
        for r in sub:
            ratio = f"{r['particle_steps_per_s'] / best_lg:.2f}" if best_lg else "-"
            same = ref_h and "binder" not in r["code"]
            dh = f"{100 * (r['mean_height_m'] / ref_h - 1):+.2f} %" if same else "-"
            flat = first[(r["code"], r["parallel"])] / r["particle_steps_per_s"]
            lines.append(f"| {n} | {r['code']} | {r['parallel']} | {r['particle_steps_per_s']:.3g} | "
                         f"{ratio} | {flat:.2f} | {1e3 * r['mean_height_m']:.2f} | {dh} |")
    if floors:
        lines += ["", "Chaos floor: this engine's mean final height on the scene and on its copies with "
                  f"every coordinate moved by 1..{a.chaos} nm (1 thread):"]
        for n, (spread, heights) in floors.items():
            lines.append(f"- N = {n}: {', '.join(f'{1e3 * h:.2f}' for h in heights)} mm; spread "
                         f"{spread:.2f} % of the unshifted height")
    _common.write("peers_pour", rows, "\n".join(lines))


if __name__ == "__main__":
    main()
