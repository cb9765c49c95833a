"""Sample generation (§9.1): a random non-overlapping "gas" of the mix's particles at a
given packing fraction (paper: 30 %) in a box, then gravity settling until the kinetic energy
falls below a threshold.

* ``random_gas``: random sequential insertion, largest particles first, into a box whose height
  is chosen so that sum (4 pi/3) R^3 / V_box = packing_fraction; each try is checked against
  the particles already placed with a cell grid; refused after ``max_tries`` per particle.
* ``settle``: runs a Simulation with local damping (a settling aid only, PLACEHOLDER 0.2) until
  E_kin < threshold * sum m g z (true masses; PLACEHOLDER 1e-6, §9.1), then switches
  damping off.

Containers: a box [0, width] x [0, depth] x [0, H], or (``cylinder=True``) a cylinder of
diameter ``width`` with its axis on the z axis (x^2 + y^2 <= (D/2)^2), 0 <= z <= H.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validate as v
from ..mix import _rng

__all__ = ["random_gas", "settle", "SettleResult"]


def random_gas(radii, width: float, depth: float | None = None, *, packing_fraction: float = 0.3,
               rng, max_tries: int = 10_000, cylinder: bool = False):
    """Centres (n, 3) [m] of non-overlapping spheres of ``radii`` in a box width x depth x H (or a
    cylinder of diameter ``width``), and H, with H set by the packing fraction
    sum (4 pi/3) R^3 / V = packing_fraction. Returns (x, height). A gas no higher than the largest
    particle's diameter (too few particles for the container) is refused."""
    r = v.finite_array("radii", radii, ndim=1)
    if r.size == 0 or np.any(r <= 0):
        raise ValueError("radii must be a non-empty array of values > 0 (valid range (0, inf))")
    w = v.positive("width", width)
    d = w if depth is None or cylinder else v.positive("depth", depth)
    phi = v.in_range("packing_fraction", packing_fraction, 0.0, 0.5, lo_open=True)
    if 2 * r.max() >= min(w, d):
        raise ValueError(f"the largest particle (diameter {2 * r.max():g} m) does not fit the "
                         f"container ({w:g} x {d:g} m)")
    gen = _rng(rng)
    volume = 4.0 / 3.0 * math.pi * float(np.sum(r**3))
    height = volume / (phi * (math.pi / 4 * w * w if cylinder else w * d))
    if height <= 2 * r.max():
        raise ValueError(f"packing_fraction = {phi:g} of these {r.size} particles gives a gas "
                         f"{height:.3g} m high in this container, not above the largest particle's "
                         f"diameter {2 * r.max():.3g} m (valid: a gas at least one largest particle "
                         f"high): more particles, a narrower container or a lower packing_fraction")
    shift = np.array([0.5 * w, 0.5 * w, 0.0]) if cylinder else np.zeros(3)
    cell = 2.0 * r.max()
    dims = np.maximum(1, np.floor(np.array([w, d, height]) / cell).astype(int))
    grid: dict = {}
    x = np.zeros((r.size, 3))
    order = np.argsort(-r, kind="stable")
    lo = r[:, None]
    for k in order:
        rk = r[k]
        for _ in range(int(max_tries)):
            p = gen.uniform(lo[k], [w - rk, d - rk, height - rk])
            if cylinder and (p[0] - 0.5 * w) ** 2 + (p[1] - 0.5 * w) ** 2 > (0.5 * w - rk) ** 2:
                continue
            c = np.minimum((p / cell).astype(int), dims - 1)
            ok = True
            for a in range(c[0] - 1, c[0] + 2):
                for b in range(c[1] - 1, c[1] + 2):
                    for e in range(c[2] - 1, c[2] + 2):
                        for q in grid.get((a, b, e), ()):
                            if np.sum((x[q] - p) ** 2) < (r[q] + rk) ** 2:
                                ok = False
                                break
                        if not ok:
                            break
                    if not ok:
                        break
                if not ok:
                    break
            if ok:
                x[k] = p
                grid.setdefault(tuple(c), []).append(k)
                break
        else:
            raise ValueError(f"could not place particle {k} (radius {rk:g} m) in {max_tries} tries: "
                             f"packing_fraction = {phi:g} is too high for random insertion here")
    return x - shift, height


def floating_particles(sim) -> int:
    """How many particles touch nothing: no list pair and no wall with overlap h > 0."""
    n = sim.state.n
    touching = np.zeros(n, dtype=bool)
    if sim.pairs.shape[0]:
        hit = sim.pair_overlaps() > 0.0
        touching[sim.pairs[hit, 0]] = True
        touching[sim.pairs[hit, 1]] = True
    if sim.walls.point.shape[0]:
        touching |= np.any(sim.wall_overlaps() > 0.0, axis=1)
    return int(n - np.count_nonzero(touching))


@dataclass
class SettleResult:
    steps: int
    time: float
    kinetic_energy: float
    threshold: float
    settled: bool
    floating: int = 0        # particles touching nothing at the last check


def settle(sim, *, threshold: float = 1e-6, damping: float = 0.2, check_every: int = 1000,
           max_steps: int = 2_000_000, max_mean_speed: float | None = None,
           max_floating: float = 0.01, progress: bool = True, start: tuple | None = None,
           on_check=None) -> SettleResult:
    """Run ``sim`` with local damping until E_kin < threshold * sum m g z (z above the floor),
    at most max(1, floor(max_floating n)) of the n particles touch no neighbour and no wall
    (h > 0; none with max_floating = 0), and, if ``max_mean_speed`` [m/s] is
    given, the mean particle speed is below it too (a sample with a viscoelastic binder still
    creeps under its own weight when its kinetic energy is tiny).

    The contact condition is there because the weight is not mass-scaled (D12): under mass
    scaling S a free particle falls at g / S, so the last stones of a tall gas are still raining
    down slowly when the kinetic energy of the whole sample is already far below its threshold
    (seen: 2000 stones in the 100 mm mould, the highest stone 27 mm above the 99th percentile of
    the bed when the energy test alone passed). A few small stones caged in the pores of the
    skeleton (the smallest fall slowest under graded scaling, D21) may touch nothing for a long
    time, so 1 % are let be (seen on the quick gyratory sample of 300 stones, 2 mm cut-off:
    246 000 steps instead of the energy test's 183 000, the 99th percentile of the stone tops
    0.6 mm lower; waiting for the last stone took 345 000 steps and lowered it 0.4 mm more).

    The criterion is applied only after the time a particle needs to fall from the top of the
    gas to the floor, slowed by the damping: sqrt(2 z_max / ((1 - damping) g)) (a gas released
    at rest has no kinetic energy at the start).

    A settling can be stopped and continued (scene checkpoints): ``on_check(steps, min_steps)``
    is called after every check that did not end it (the simulation then stands between two
    checks), and ``start=(steps, min_steps)`` continues a settling from that point — on the
    simulation as it was then — to the same end, bit for bit."""
    threshold = v.positive("threshold", threshold)
    v.in_range("max_floating", max_floating, 0.0, 1.0)
    if max_mean_speed is not None:
        v.positive("max_mean_speed", max_mean_speed)
    sim.damping = v.in_range("damping", damping, 0.0, 1.0, hi_open=True)
    s = sim.state
    g = float(np.linalg.norm(sim.gravity))
    if g == 0.0:
        raise ValueError("settling needs gravity (|gravity| = 0)")
    from ..progress import progress_bar

    bar = progress_bar(None, "settling", enabled=progress)      # no total: it waits for E_kin
    floating_allowed = max(1, int(max_floating * s.n)) if max_floating > 0 else 0
    if start is None:
        steps = 0
        t_fall = math.sqrt(2.0 * float(s.x[:, 2].max()) / ((1.0 - sim.damping) * g))
        min_steps = int(math.ceil(t_fall / sim.dt))
    else:
        steps, min_steps = (int(q) for q in start)
        bar.update(steps)
    try:
        while steps < max_steps:
            sim.advance(check_every)
            steps += check_every
            bar.update(check_every)
            kin = 0.5 * float(np.sum(s.mass * np.sum(s.v**2, axis=1)))   # true masses
            scale = float(np.sum(s.mass * g * s.x[:, 2]))
            slow = max_mean_speed is None or float(np.mean(np.linalg.norm(s.v, axis=1))) < max_mean_speed
            floating = floating_particles(sim)
            bar.set_postfix_str(f"E_kin = {kin / (threshold * scale):.3g} x its threshold, "
                                f"{floating} touching nothing")
            if steps >= min_steps and kin < threshold * scale and slow and floating <= floating_allowed:
                return SettleResult(steps, sim.time, kin, threshold * scale, True, floating)
            if on_check is not None:
                on_check(steps, min_steps)
        return SettleResult(steps, sim.time, kin, threshold * scale, False, floating)
    finally:
        sim.damping = 0.0
        bar.close()
