"""Side by side on the peers' Hertz-Mindlin pour scene: this engine (1 and 2 threads), LIGGGHTS
(1 and 2 MPI ranks, x-split as in the deck) and YADE, in one run, for N = 1000, 8000, 64000.

    python benchmarks/peers_pour.py [--sizes 1000 8000] [--steps 20000] [--peers /path/to/shared/peers]

Peers come from Debian packages (apt-get install -y liggghts yade openmpi-bin); a peer that is not
installed is reported as missing, not silently left out. Throughput = N x steps / loop time;
the physical check is the mean final height of the particle centres.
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
    for cand in ([arg] if arg else []) + [HERE.parent.parent / "shared" / "peers", HERE.parent / "peers"]:
        if cand and (Path(cand) / "pour.liggghts").is_file():
            return Path(cand)
    raise SystemExit("the peers' decks were not found: pass --peers DIR (the folder with pour.liggghts)")


def ours(scene, steps, threads):
    out = subprocess.run([sys.executable, "-m", "dem_asphalt.benchmarks.pour", "--scene", str(scene),
                          "--steps", str(steps), "--threads", str(threads)],
                         capture_output=True, text=True, check=True, env=os.environ.copy())
    r = json.loads(out.stdout.strip().splitlines()[-1])
    return r["wall_time_s"], r["mean_height_m"]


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
    p.add_argument("--steps", type=int, default=20000)
    p.add_argument("--peers", default=None)
    a = p.parse_args(argv)
    peers = find_peers(a.peers)
    rows, missing = [], []
    for n in a.sizes:
        with tempfile.TemporaryDirectory() as tmp:
            work = Path(tmp)
            scene = work / "scene.txt"
            subprocess.run([sys.executable, str(peers / "make_scene.py"), str(n), str(scene)], check=True,
                           capture_output=True)
            runs = [("dem_asphalt", 1, ours, (scene, a.steps, 1)),
                    ("dem_asphalt", 2, ours, (scene, a.steps, 2))]
            if shutil.which("liggghts"):
                runs += [("LIGGGHTS", 1, liggghts, (peers, scene, work, a.steps, 1))]
                if shutil.which("mpirun"):
                    runs += [("LIGGGHTS", 2, liggghts, (peers, scene, work, a.steps, 2))]
            else:
                missing.append("LIGGGHTS")
            if shutil.which("yade"):
                runs += [("YADE", 1, yade, (peers, scene, a.steps))]
            else:
                missing.append("YADE")
            for code, par, fn, args in runs:
                wall, height = fn(*args)
                rows.append(dict(N=n, code=code, parallel=par, loop_time_s=wall,
                                 particle_steps_per_s=n * a.steps / wall, mean_height_m=height))
                print(rows[-1], flush=True)
    lines = ["# Hertz-Mindlin pour: this engine against the peers", "",
             f"{a.steps} steps of 1e-5 s; environment: {_common.environment()}. Parallel = threads "
             "(dem_asphalt) or MPI ranks (LIGGGHTS).",
             f"Not installed: {', '.join(sorted(set(missing)))}." if missing else "", "",
             "| N | code | parallel | particle-steps / s | x LIGGGHTS best | mean final height [mm] | "
             "vs LIGGGHTS 1 rank |", "|---|---|---|---|---|---|---|"]
    for n in a.sizes:
        sub = [r for r in rows if r["N"] == n]
        lg = [r for r in sub if r["code"] == "LIGGGHTS"]
        best = max((r["particle_steps_per_s"] for r in lg), default=None)
        ref_h = next((r["mean_height_m"] for r in lg if r["parallel"] == 1), None)
        for r in sub:
            ratio = f"{r['particle_steps_per_s'] / best:.2f}" if best else "-"
            dh = f"{100 * (r['mean_height_m'] / ref_h - 1):+.2f} %" if ref_h else "-"
            lines.append(f"| {n} | {r['code']} | {r['parallel']} | {r['particle_steps_per_s']:.3g} | "
                         f"{ratio} | {1e3 * r['mean_height_m']:.2f} | {dh} |")
    _common.write("peers_pour", rows, "\n".join(lines))


if __name__ == "__main__":
    main()
