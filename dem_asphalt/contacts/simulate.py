"""Drive ONE contact through a prescribed history: the building block of notebooks 01-02.

``simulate_contact(law, times, penetration, stone_radii=(r_i, r_j))`` steps the law from
times[0] to times[-1] with the prescribed film overlap h(t) [m] (and optionally a tangential
displacement s(t) and a contact-normal history), and records every force. No engine is built.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _validate as v

__all__ = ["ContactResult", "simulate_contact", "simulate_contact_under_load"]


@dataclass
class ContactResult:
    """Per-time records of a single-contact simulation (arrays of length n, SI units).

    normal_force = binder_force + stone_force [N]; tangential_force (n, 3) [N] (zeros when no
    tangential history was given); bonded, stones_touching: bool (n,); work (n,) [J] is the work
    done on the contact so far, W = integral F dh + integral T . ds (trapezoidal rule).
    """

    times: np.ndarray
    penetration: np.ndarray
    normal_force: np.ndarray
    binder_force: np.ndarray
    stone_force: np.ndarray
    tangential_force: np.ndarray
    tangential_displacement: np.ndarray
    bonded: np.ndarray
    stones_touching: np.ndarray
    work: np.ndarray
    recoverable_energy: float

    @property
    def dissipated_energy(self) -> float:
        """Work done on the contact minus what its elastic parts would give back [J].

        The recoverable part counts the stone Hertz spring, (2/5) F_stone delta, the stone
        tangential spring |T_s|^2 / (2 k_ts), and the binder's equilibrium branch,
        (2/5) C sqrt(R0b) G_inf h^{5/2}. Energy still held in unrelaxed Maxwell branches is counted
        as dissipated: exact once the history ends out of contact or relaxed, an upper bound
        otherwise.
        """
        return float(self.work[-1] - self.recoverable_energy)

    @property
    def tangential_magnitude(self) -> np.ndarray:
        return np.linalg.norm(self.tangential_force, axis=1)


def simulate_contact(law, times, penetration, *, stone_radii, tangential=None, normals=None,
                     psi=None, wall: bool = False, backend: str = "cython",
                     effective_mass: float | None = None) -> ContactResult:
    """Step ``law`` through the prescribed film overlap h(times) of one contact.

    Parameters
    ----------
    law : any contact law (contacts/protocol.py: ``new_history`` and ``contact_step``):
        BinderFilmContact; BurgersContact (stone_radii are then the particles' radii, whose mean
        is the contact's length Rbar, and the whole force is reported as binder_force);
        HertzMindlin (the whole force as stone_force; R* from stone_radii); a law of your own.
    times : (n,) strictly increasing [s]; the state at times[0] is the virgin contact.
    penetration : (n,) film overlap h [m] (h <= 0: out of contact).
    stone_radii : (r_i, r_j) [m], or (r, None) with ``wall=True``.
    tangential : None, (n,) or (n, 3) tangential displacement s [m]. A 1-D history acts along the
        first tangent direction of the initial frame. The law uses the part of each increment
        ds = s_{k+1} - s_k that lies in the current tangent plane (its normal part is geometry,
        not shear).
    normals : None or (n, 3) unit contact normals (default: fixed e_z). Rotating the normal while
        s is held turns the stored tangential forces with the frame.
    psi : None or (psi_i, psi_j) fracture stiffness factors of the two stones, in (0, 1].
    wall : the contact is particle-wall (one film, rigid wall unless the law says otherwise).
    effective_mass : m* [kg] for a law with velocity damping (HertzMindlin); None: undamped.
    """
    v.contact_law("law", law)
    times = v.finite_array("times", times, ndim=1)
    n = times.size
    if n < 2:
        raise ValueError(f"times must hold at least 2 samples, got {n}")
    dts = np.diff(times)
    if np.any(dts <= 0):
        k = int(np.argmax(dts <= 0))
        raise ValueError(f"times must be strictly increasing; times[{k + 1}] <= times[{k}]")
    h = v.finite_array("penetration", penetration, ndim=1)
    if h.shape != (n,):
        raise ValueError(f"penetration has length {h.size}, times has length {n}: they must match")

    if np.ndim(stone_radii) != 1 or len(stone_radii) != 2:
        raise ValueError(f"stone_radii must be a pair (r_i, r_j) [m] (r_j None at a wall), got "
                         f"{stone_radii!r}")
    r_i, r_j = stone_radii
    r_i = v.positive("stone_radii[0]", r_i)
    if wall:
        if r_j is not None:
            raise ValueError(f"stone_radii[1] must be None for a wall contact, got {r_j!r}")
        radii = np.array([[r_i, 0.0]])
    else:
        if r_j is None:
            raise ValueError("stone_radii[1] is None: a pair contact needs two radii (or wall=True)")
        radii = np.array([[r_i, v.positive("stone_radii[1]", r_j)]])
    psi_arr = np.ones((1, 2)) if psi is None else np.asarray(psi, dtype=float).reshape(1, 2)

    if normals is None:
        nrm = np.tile([0.0, 0.0, 1.0], (n, 1))
    else:
        nrm = v.finite_array("normals", normals, shape=(n, 3))
        lengths = np.linalg.norm(nrm, axis=1)
        if np.any(np.abs(lengths - 1.0) > 1e-9):
            k = int(np.argmax(np.abs(lengths - 1.0)))
            raise ValueError(f"normals[{k}] has length {lengths[k]:.12g}; valid: unit vectors")

    use_tang = tangential is not None or normals is not None
    if tangential is None:
        s = np.zeros((n, 3))
    else:
        s_in = v.finite_array("tangential", tangential)
        if s_in.shape == (n,):
            e1 = np.cross([0.0, 1.0, 0.0], nrm[0])
            if np.linalg.norm(e1) < 1e-6:
                e1 = np.cross([1.0, 0.0, 0.0], nrm[0])
            e1 /= np.linalg.norm(e1)
            s = s_in[:, None] * e1[None, :]
        elif s_in.shape == (n, 3):
            s = s_in
        else:
            raise ValueError(f"tangential has shape {s_in.shape}; valid shapes ({n},) or ({n}, 3)")

    if psi is not None and (np.any(psi_arr <= 0) or np.any(psi_arr > 1)):
        raise ValueError(f"psi = {psi!r} is outside the valid range (0, 1]")
    v.choice("backend", backend, ("cython", "numpy"))
    ds = np.ascontiguousarray(np.diff(s, axis=0))
    empty = np.zeros((0, 3))
    hist = law.new_history(1, tangential=use_tang)
    fn = np.zeros(n)
    fb = np.zeros(n)
    fs = np.zeros(n)
    ft = np.zeros((n, 3))
    bonded = np.ones(n, dtype=bool)
    touching = np.zeros(n, dtype=bool)
    work = np.zeros(n)
    # the virgin state at times[0]: h[0] > 0 is a jump onto the instantaneous response, taken in
    # the first step; the record at times[0] is the contact before loading.
    for k in range(1, n):
        out = law.contact_step(hist, h[k:k + 1], dts[k - 1], radii, psi_arr,
                           ds[k - 1:k] if use_tang else empty, nrm[k:k + 1] if use_tang else empty,
                           wall, backend, 1, effective_mass=effective_mass)
        fn[k], fb[k], fs[k] = out.normal[0], out.binder[0], out.stone[0]
        ft[k] = out.tangential[0]
        bonded[k] = bool(hist.bonded[0])
        touching[k] = bool(hist.touching[0])
        if not (np.isfinite(fn[k]) and np.all(np.isfinite(ft[k]))):
            raise FloatingPointError(
                f"contact force became non-finite at step {k} (t = {times[k]:g} s, h = {h[k]:g} m, "
                f"dt = {dts[k - 1]:g} s)")
        dh = h[k] - h[k - 1]         # (no force at h <= 0 but in a neck, D19)
        work[k] = work[k - 1] + 0.5 * (fn[k] + fn[k - 1]) * dh + 0.5 * np.dot(ft[k] + ft[k - 1],
                                                                             ds[k - 1])
    recoverable = law.recoverable_energy(hist, h[-1], radii[0], psi_arr[0], fs[-1], wall)
    return ContactResult(times, h, fn, fb, fs, ft, s, bonded, touching, work, recoverable)


def simulate_contact_under_load(law, times, force, *, stone_radii, wall: bool = False,
                                backend: str = "cython", h_tolerance: float = 1e-15) -> ContactResult:
    """Force control: find the film overlap h(t) at which the contact carries ``force`` (n,) [N].

    Each step solves F(h_{n+1}; history_n) = F_{n+1} by Brent's method on a copy of the history
    (F is increasing in h at fixed history), to |dh| <= h_tolerance [m], then commits the step.
    The creep test of §11.3 uses this with a constant force. Forces must be >= 0.
    """
    v.contact_law("law", law)
    times = v.finite_array("times", times, ndim=1)
    force = v.finite_array("force", force, shape=times.shape)
    if np.any(force < 0):
        raise ValueError("force must be >= 0 (valid range [0, inf)) under force control")
    h_tolerance = v.positive("h_tolerance", h_tolerance)
    from scipy.optimize import brentq

    r_i, r_j = stone_radii
    r_j = 0.0 if wall else v.positive("stone_radii[1]", r_j)
    radii = np.array([[v.positive("stone_radii[0]", r_i), r_j]])
    psi = np.ones((1, 2))
    empty = np.zeros((0, 3))
    n = times.size
    hist = law.new_history(1, tangential=False)
    h = np.zeros(n)
    rec = {k: np.zeros(n) for k in ("fn", "fb", "fs")}
    bonded = np.ones(n, dtype=bool)
    touching = np.zeros(n, dtype=bool)
    work = np.zeros(n)

    def trial(hk, dt):
        tmp = hist.copy()
        return law.contact_step(tmp, np.array([hk]), dt, radii, psi, empty, empty, wall, backend, 1)

    for k in range(1, n):
        dt = times[k] - times[k - 1]
        if dt <= 0:
            raise ValueError(f"times must be strictly increasing; times[{k}] <= times[{k - 1}]")
        target = force[k]
        if target == 0.0:
            hk = 0.0
        else:
            lo, hi = 0.0, max(h[k - 1], 1e-9)
            while trial(hi, dt).normal[0] < target:
                lo, hi = hi, 2.0 * hi
                if hi > 1.0:
                    raise ValueError(f"force[{k}] = {target:g} N cannot be carried by h < 1 m")
            hk = brentq(lambda x, dt=dt, f=target: trial(x, dt).normal[0] - f, lo, hi, xtol=h_tolerance,
                        rtol=4 * np.finfo(float).eps)
        out = law.contact_step(hist, np.array([hk]), dt, radii, psi, empty, empty, wall, backend, 1)
        h[k] = hk
        rec["fn"][k], rec["fb"][k], rec["fs"][k] = out.normal[0], out.binder[0], out.stone[0]
        bonded[k], touching[k] = bool(hist.bonded[0]), bool(hist.touching[0])
        work[k] = work[k - 1] + 0.5 * (rec["fn"][k] + rec["fn"][k - 1]) * (h[k] - h[k - 1])
    recoverable = law.recoverable_energy(hist, h[-1], radii[0], psi[0], rec["fs"][-1], wall)
    return ContactResult(times, h, rec["fn"], rec["fb"], rec["fs"], np.zeros((n, 3)), np.zeros((n, 3)),
                         bonded, touching, work, recoverable)
