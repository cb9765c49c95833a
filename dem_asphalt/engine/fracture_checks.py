"""Stone fracture inside a run (§6.2, §6.3): every ``fracture_every`` steps the engine asks the
law for each contact's stone force (``law.fracture_terms``), fractures the stones whose stone
contacts exceed sigma_F R0s^2 (Eq 8) and have a fracture direction, and sets each new plane's
first state; the kernel stops a call at the step a stone reaches that state, opens and closes the
planes of fractured stones at every step, and applies psi = max(cos^p theta, psi_min) to the
contacts of a stone whose plane is open (``frac_normal`` non-zero)."""

from __future__ import annotations

import numpy as np

from ..fracture import particle_stress

__all__ = ["check_fracture", "stone_contacts", "RECHECK_MARGIN"]

#: a stone over strength without a fracture direction stops the kernel again at 1 % more load
RECHECK_MARGIN = 1.01


def stone_contacts(sim):
    """Every contact as rows: stone, the other body (-1: a wall), offset to its contact point (3),
    force on the stone (3), F_stone, R0s -- pairs from both sides and walls (stone radii; the
    contact point at the stone surface along the contact normal)."""
    s = sim.state
    rs = s.stone_radius
    i, j = sim.pairs[:, 0], sim.pairs[:, 1]
    f = sim.contacts["out"][:, :3]
    d = s.x[i] - s.x[j]
    n = d / np.maximum(np.linalg.norm(d, axis=1), 1e-300)[:, None]
    # the normals the forces were computed with, where the law kept them (after a kernel stop
    # the particles may already have drifted into the next step): the check then sees the same
    # geometry however a run is chunked
    n = _stored_normals(sim.contacts, n) if sim.tangential else _force_normals(sim.contacts, n)
    r0 = rs[i] * rs[j] / (rs[i] + rs[j])
    fs, wf, _ = sim.law.fracture_terms(sim)
    nw = len(sim.walls)
    pp = sim.walls.pp.reshape(s.n * nw, 3)
    k = np.flatnonzero(np.any(pp != 0.0, axis=1))
    wi = k // max(nw, 1)
    nrm = sim.walls.geometry(s.x, s.radius)[1].reshape(s.n * nw, 3)[k]
    if "normal_prev" in sim.wall_rows:
        nrm = _stored_normals({"normal_prev": sim.wall_rows["normal_prev"][k]}, nrm)
    stone = np.concatenate([i, j, wi])
    other = np.concatenate([j, i, np.full(wi.size, -1)])
    offset = np.concatenate([-n * rs[i, None], n * rs[j, None], -nrm * rs[wi, None]])
    force = np.concatenate([f, -f, pp[k]])
    return (stone, other, offset, force, np.concatenate([fs, fs, wf[k]]),
            np.concatenate([r0, r0, rs[wi]]))


def _stored_normals(rows, n):
    """The rows' ``normal_prev`` where the law stored one (non-zero), else n."""
    if "normal_prev" not in rows:
        return n
    kept = rows["normal_prev"]
    return np.where(np.any(kept != 0.0, axis=1)[:, None], kept, n)


def _force_normals(rows, n):
    """Without tangential forces a pair's force is along its normal: out / F_n where F_n != 0."""
    if "forces" not in rows:
        return n
    fn = rows["forces"][:, 0]
    ok = fn != 0.0
    return np.where(ok[:, None], rows["out"][:, :3] / np.where(ok, fn, 1.0)[:, None], n)


def kernel_sees_direction(sigma, eps: float) -> bool:
    """The kernel's test of a fracture direction (_binder_engine.has_fracture_direction): that
    of fracture.fracture_plane, loosened by 1e-12 of the principal values' size."""
    w = np.linalg.eigvalsh(0.5 * (sigma + sigma.T))
    if not np.any(w != 0.0):
        return False
    return bool(w[-1] >= -eps * abs(w[0]) - 1e-12 * (abs(w[-1]) + abs(w[0])))


def _closing_gain(sim, q, other, offset):
    """E*_closed / E*_open of stone q's contacts (rows: the other body, offset to the contact)
    if its plane closed now: (c/psi + c_o/psi_o) / (c + c_o/psi_o) (StoneFracture.may_close)."""
    fr = sim.fracture
    c_s, c_p, c_w = sim.law.fracture_terms(sim)[2]

    def psi(stone, d):
        nf = sim.fracture_normals[stone]
        c = np.abs(np.sum(d * nf, axis=1)) / np.linalg.norm(d, axis=1)
        return np.where(np.any(nf != 0.0, axis=1), np.maximum(c**fr.p, fr.psi_min), 1.0)

    wall = other < 0
    psi_q = psi(np.full(other.size, q), offset)
    psi_o = np.where(wall, 1.0, psi(np.where(wall, 0, other), offset))
    c_o = np.where(wall, c_w, c_p)
    return (c_s / psi_q + c_o / psi_o) / (c_s + c_o / psi_o)


def check_fracture(sim) -> None:
    """Fracture stones whose stone contacts exceed sigma_F R0s^2 (Eq 8) and that have a
    fracture direction (§6.3), appending (step, stone) to sim.fracture_events, and set each new
    plane's first state: open if n_f . sigma n_f >= 0, else closed (psi = 1) if closing keeps its
    stone contacts within sigma_F R0s^2 (StoneFracture.may_close). From the next step on the
    kernel opens and closes the planes at every step by the same rule
    (_binder_engine.plane_update), so how often this check runs changes nothing.

    A stone over its strength without a fracture direction (no tensile principal stress, §6.3)
    does not fracture. The kernel stops only for a stone over strength with a fracture direction
    by its own test (``kernel_sees_direction``); where that test and numpy's differ (a 1e-12
    band), it stops for the stone again only once its load ratio F_stone / (sigma_F R0s^2)
    exceeds this check's peak by RECHECK_MARGIN (``sim.fracture_recheck``; without it every
    step would stop while the stone stays loaded)."""
    st = sim.fracture_state
    strength = sim.state.strength
    stone, other, offset, force, fs, r0 = stone_contacts(sim)
    ratio = np.where(fs > 0.0, fs / (strength[stone] * r0**2), 0.0)
    over = np.unique(stone[fs > strength[stone] * r0**2])     # as the kernel's test, bit for bit
    cand = over[st.count[over] < sim.fracture.max_fractures]
    count_before = st.count.copy()
    kernel_stops = np.zeros(sim.state.n, dtype=bool)
    for q in (int(c) for c in cand):
        rows = stone == q
        sigma = particle_stress(offset[rows], force[rows], float(sim.state.stone_radius[q]))
        if not sim.fracture.check(st, q, sigma, fs[rows], r0[rows], float(strength[q])):
            kernel_stops[q] = kernel_sees_direction(sigma, sim.fracture.eps)
            continue
        sim.fracture_events.append((sim.step_count, q))
        # the new plane's first state (the kernel opens and closes it from the next step on)
        nf = st.normal[q]
        if float(nf @ sigma @ nf) >= 0.0:
            sim.fracture_normals[q] = nf                 # open: psi = max(cos^p, psi_min)
        elif sim.fracture.may_close(fs[rows], _closing_gain(sim, q, other[rows], offset[rows]),
                                    r0[rows], float(strength[q])):
            sim.fracture_normals[q] = 0.0                # closed: psi = 1
    peak = np.zeros(sim.state.n)
    np.maximum.at(peak, stone, ratio)
    recheck = np.ones(sim.state.n)
    held = np.zeros(sim.state.n, dtype=bool)
    held[cand] = st.count[cand] == count_before[cand]           # over strength, not fractured
    held &= kernel_stops        # ... yet the kernel would stop for it: only where the two tests differ
    recheck[held] = RECHECK_MARGIN * peak[held]
    sim.fracture_recheck = recheck
