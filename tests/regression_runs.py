"""The stored regression tier: one small seeded run per law whose states are committed under
tests/data/ and compared by test_regression.py.

A regression run is not a physics test (the physics tests hold the references); it guards a
refactor: the same inputs through the same arithmetic must give the same bits. Bits are only
comparable on the platform that wrote them (another CPU can take other SIMD paths in numpy and
libm: last-bit differences, which a pour amplifies to O(1) over its 40 000 steps; two machines
that both call themselves "AMD EPYC" but differ in numpy's SIMD level, AVX2 against AVX512, end
the pour and the binder compression in other bits), so each file holds two kinds of state:
- ``end``: the run's end state on each platform that has stored one (``platforms``; the k-th's
  fields ``end{k}_*``), compared bit for bit where the fingerprint matches one of them;
- ``early``: the same run stopped after EARLY steps (contacts carry force by then), short enough
  that a last-bit perturbation of every position grows to at most 1.2e-9 of a field's largest
  value (measured on x, v, force: hertz_pour 1.2e-11 after 2000 steps, binder_compression 2.6e-12
  after 5000, burgers_creep 1.2e-9 after 9000, its first impacts), compared on any platform to
  1e-6 of it (a refactor's mistake moves them by far more).
When a change alters the arithmetic on purpose, regenerate the files and say in the commit which
run changed and why:

    python tests/regression_runs.py [NAME ...]   # rewrites tests/data/regression_*.npz

and, to add (or replace) this platform's end state in files whose arithmetic has not changed:

    python tests/regression_runs.py --add-platform [NAME ...]   # first checks the early state
"""

from __future__ import annotations

import platform
from pathlib import Path

import numpy as np

from dem_asphalt.contacts import BinderFilmContact, BurgersContact
from dem_asphalt.contacts.hertz_mindlin import HertzMindlin
from dem_asphalt.engine import ParticleState, PlaneWall, Simulation, open_box
from dem_asphalt.fracture import StoneFracture
from dem_asphalt.materials import Binder, Stone

DATA = Path(__file__).parent / "data"


def _lattice(seed, side, pitch, r_lo, r_hi, jitter):
    rng = np.random.default_rng(seed)
    n = side**3
    grid = np.stack(np.meshgrid(*[np.arange(side)] * 3, indexing="ij"), -1).reshape(-1, 3)
    x = (grid + 0.5) * pitch + rng.uniform(-jitter, jitter, (n, 3))
    return x, rng.uniform(r_lo, r_hi, n)


def hertz_pour(steps: int = 40_000) -> Simulation:
    """125 spheres of the peers' material poured into an open box (friction, rebuilds)."""
    x, r = _lattice(11, 5, 2.4e-3, 0.8e-3, 1.1e-3, 2e-4)
    st = ParticleState(x, r, density=2500.0)
    sim = Simulation(st, HertzMindlin(), dt=2e-6, walls=open_box(5 * 2.4e-3), skin=2e-4)
    sim.advance(steps)
    return sim


def binder_compression(steps: int = 14_000, fracture_every: int = 20) -> Simulation:
    """64 binder-coated stones under a force-controlled lid; four weak stones fracture."""
    t = 0.5e-3
    law = BinderFilmContact(Stone(), Binder.at_temperature(150).scaled(0.43), t, surface_energy=20.0)
    x, r = _lattice(6, 4, 9.5e-3, 2.5e-3, 3.5e-3, 2e-4)
    st = ParticleState.from_stones(x, r, t, density=2650, mass_scaling=100)
    w = 4 * 9.5e-3
    lid = PlaneWall((0, 0, w), (0, 0, -1), mass=0.05, force=(0, 0, -20.0))
    strength = np.full(x.shape[0], 1e12)
    strength[[0, 4, 8, 12]] = 5e6
    sim = Simulation(st, law, dt=4e-6, walls=open_box(w) + [lid], skin=1e-3,
                     fracture=StoneFracture(), strength=strength, fracture_every=fracture_every)
    sim.advance(steps)
    return sim


def burgers_creep(steps: int = 60_000) -> Simulation:
    """27 particles under a force-controlled plate with the Burgers law (creep, with slider)."""
    law = BurgersContact(maxwell_modulus=5e7, maxwell_viscosity=5e8, kelvin_modulus=2e7,
                         kelvin_viscosity=2e7, friction=0.5)
    x, r = _lattice(3, 3, 6e-3, 2.6e-3, 2.9e-3, 1e-4)
    st = ParticleState(x, r, density=2650, mass_scaling=10)
    w = 3 * 6e-3
    plate = PlaneWall((0, 0, w), (0, 0, -1), mass=0.02, force=(0, 0, -5.0))
    sim = Simulation(st, law, dt=2e-6, walls=open_box(w) + [plate], skin=5e-4)
    sim.advance(steps)
    return sim


RUNS = {"hertz_pour": hertz_pour, "binder_compression": binder_compression,
        "burgers_creep": burgers_creep}
#: steps of each run's ``early`` state (the cross-platform comparison, module docstring)
EARLY = {"hertz_pour": 2000, "binder_compression": 5000, "burgers_creep": 9000}


#: numpy's SIMD dispatch targets on x86, lowest first (the highest one present picks its loops)
_SIMD_LEVELS = ("SSE2", "SSE3", "SSSE3", "SSE41", "SSE42", "AVX", "F16C", "FMA3", "AVX2",
                "AVX512F", "AVX512CD", "AVX512_SKX", "AVX512_CLX", "AVX512_CNL", "AVX512_ICL",
                "AVX512_SPR")


def simd_level() -> str:
    """The highest of numpy's SIMD dispatch targets this CPU has ("" where numpy does not say)."""
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as feats
    except ImportError:                  # numpy < 2
        try:
            from numpy.core._multiarray_umath import __cpu_features__ as feats
        except ImportError:
            return ""
    have = [k for k in _SIMD_LEVELS if feats.get(k)]
    return have[-1] if have else ""


def fingerprint() -> str:
    """The platform whose bits a file holds: CPU model, machine, numpy's SIMD level and version."""
    model = platform.processor()
    try:
        with open("/proc/cpuinfo") as f:
            model = next((ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")),
                         model)
    except OSError:
        pass
    return f"{model} | {platform.machine()} | {simd_level()} | numpy {np.__version__}"


def stored(name: str):
    """(early state, {platform: end state}) of a stored run."""
    f = np.load(DATA / f"regression_{name}.npz")
    early = {k[len("early_"):]: f[k] for k in f.files if k.startswith("early_")}
    ends = {}
    for k, where in enumerate(f["platforms"]):
        pre = f"end{k}_"
        ends[str(where)] = {key[len(pre):]: f[key] for key in f.files if key.startswith(pre)}
    return early, ends


def _save(name, early, ends):
    state = {"early_" + k: a for k, a in early.items()}
    for k, end in enumerate(ends.values()):
        state.update({f"end{k}_" + key: a for key, a in end.items()})
    np.savez_compressed(DATA / f"regression_{name}.npz", platforms=np.array(list(ends)), **state)


def end_state(sim: Simulation) -> dict:
    """What a run ends with: particles, walls, the contact list and every history row."""
    s = sim.state
    out = {"x": s.x, "v": s.v, "omega": s.omega, "force": sim.force, "torque": sim.torque,
           "pairs": sim.pairs, "rebuilds": np.array(sim.rebuilds),
           "wall_point": np.array([sim.wall_position(k) for k in range(len(sim.walls))]),
           "wall_velocity": np.array([sim.wall_velocity(k) for k in range(len(sim.walls))]),
           "wall_force": np.array([sim.wall_force(k) for k in range(len(sim.walls))]),
           "work_walls": np.array(sim.energy()["work_walls"]),
           "fracture_count": sim.fracture_state.count,
           "fracture_events": np.array(sim.fracture_events, dtype=np.int64).reshape(-1, 2)}
    out.update({"pair_" + k: a for k, a in sim.contacts.arrays.items()})
    return {k: np.asarray(a) for k, a in out.items()}


def main(names=(), add_platform=False):
    DATA.mkdir(exist_ok=True)
    for name, run in RUNS.items():
        if names and name not in names:
            continue
        if add_platform:
            early, ends = stored(name)
            got = end_state(run(EARLY[name]))
            for key, want in early.items():      # the test's cross-platform check, first
                atol = 1e-6 * float(np.abs(want).max(initial=0.0)) if want.dtype.kind == "f" else 0
                if not np.allclose(got[key], want, rtol=0, atol=atol):
                    raise SystemExit(f"{name}: early {key} differs beyond the tolerance: the "
                                     "arithmetic changed, regenerate the file instead")
        else:
            early, ends = end_state(run(EARLY[name])), {}
        ends[fingerprint()] = end_state(run())
        _save(name, early, ends)
        print("wrote", DATA / f"regression_{name}.npz", "for", " / ".join(ends))


if __name__ == "__main__":
    import sys

    args = sys.argv[1:]
    main([a for a in args if a != "--add-platform"], add_platform="--add-platform" in args)
