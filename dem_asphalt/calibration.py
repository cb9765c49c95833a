"""Fitting the Burgers comparison law to a macro response of the binder-film model.

The paper compares its binder-film model with a Burgers contact law whose four constants come from
a study that is not available (PHYSICS D10, D16): any values here are PLACEHOLDERs. Users of
empirical contact laws calibrate them to a macroscopic response, and so does ``calibrate_burgers``:
it finds the constants p = (E_m, eta_m, E_k, eta_k) (or a chosen subset, the rest held) that make
a Burgers run's response y(p) closest to a target curve y*,

    min over log10 p of  rms(p) = sqrt(mean((y(p) - y*)^2)),

by Nelder-Mead (scipy.optimize.minimize; no gradients: each evaluation is a DEM run, and the
response of a small sample is noisy). ``gyratory_response`` makes y for the usual choice: the
air-void change per gyration of the gyratory test over its first gyrations, on the bare stones
(D16), the same seeded sample as the binder-film run that gives y*.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import _validate as v

__all__ = ["BURGERS_NAMES", "BurgersCalibration", "calibrate_burgers", "gyratory_response"]

#: the four constants of BurgersContact, in the order of the fit
BURGERS_NAMES = ("maxwell_modulus", "maxwell_viscosity", "kelvin_modulus", "kelvin_viscosity")


@dataclass(frozen=True)
class BurgersCalibration:
    """The fitted constants (all four, the held ones included), the rms misfit of their response,
    the number of evaluations, every evaluation's (constants, rms) and the two curves."""

    parameters: dict
    rms: float
    evaluations: int
    target: np.ndarray
    fitted: np.ndarray
    history: list = field(default_factory=list, repr=False)


def calibrate_burgers(target, response, start: dict, *, fit=BURGERS_NAMES, max_evaluations: int = 40,
                      tolerance: float = 0.02) -> BurgersCalibration:
    """Fit the Burgers constants named in ``fit`` so that ``response(constants)`` matches ``target``.

    target : the curve to match (1-D, finite), e.g. the binder-film run's air-void change per gyration.
    response : constants (dict of the four BURGERS_NAMES) -> a curve of target's shape.
    start : the four constants to start from (Pa, Pa s; > 0); those not in ``fit`` are held.
    max_evaluations : calls of ``response`` at most (each is a DEM run).
    tolerance : the fit stops when the simplex spans less than this in log10 of every constant
        (0.02: 5 %) and its rms values differ by less than tolerance x rms(target).
    """
    target = v.finite_array("target", target, ndim=1)
    if target.size == 0:
        raise ValueError("target must hold at least one value")
    if not isinstance(start, dict) or set(start) != set(BURGERS_NAMES):
        raise ValueError(f"start must give the four constants {BURGERS_NAMES}, got {start!r}")
    start = {k: v.positive(f"start[{k!r}]", start[k]) for k in BURGERS_NAMES}
    fit = tuple(fit)
    bad = [k for k in fit if k not in BURGERS_NAMES]
    if bad or not fit or len(set(fit)) != len(fit):
        raise ValueError(f"fit = {fit!r} is not valid: a non-empty subset of {BURGERS_NAMES} without repeats")
    if isinstance(max_evaluations, bool) or int(max_evaluations) != max_evaluations or max_evaluations < 1:
        raise ValueError(f"max_evaluations = {max_evaluations!r} is outside the valid range: integers >= 1")
    tolerance = v.positive("tolerance", tolerance)
    from scipy.optimize import minimize

    history = []
    cache = {}

    def constants(z):
        p = dict(start)
        p.update({k: 10.0 ** float(zk) for k, zk in zip(fit, z, strict=True)})
        return p

    def misfit(z):
        key = tuple(np.round(z, 12))
        if key in cache:
            return cache[key]
        p = constants(z)
        y = np.asarray(response(p), dtype=float)
        if y.shape != target.shape:
            raise ValueError(f"response returned shape {y.shape}; target has shape {target.shape}")
        rms = float(np.sqrt(np.mean((y - target) ** 2))) if np.all(np.isfinite(y)) else math.inf
        history.append((p, rms, y))
        cache[key] = rms
        return rms

    z0 = np.array([math.log10(start[k]) for k in fit])
    # a first simplex a factor 2 (0.3 in log10) away along each constant
    simplex = np.vstack([z0] + [z0 + 0.3 * np.eye(len(fit))[i] for i in range(len(fit))])
    minimize(misfit, z0, method="Nelder-Mead",
             options={"maxfev": int(max_evaluations), "xatol": tolerance,
                      "fatol": tolerance * float(np.sqrt(np.mean(target**2))),
                      "initial_simplex": simplex})
    p, rms, y = min(history, key=lambda h: h[1])
    return BurgersCalibration(p, rms, len(history), target, y, [(h[0], h[1]) for h in history])


def gyratory_response(mix, temperature_c: float = 150.0, *, gyrations: int = 2, seed: int = 2019,
                      **scene_options):
    """response(constants) for calibrate_burgers: the air-void change per gyration (gyration 0
    the end of the ramp, as the paper plots it) of ``GyratoryCompaction(mix, temperature_c,
    gyrations=, seed=, **scene_options)`` run with BurgersContact(**constants) on the bare
    stones (D16; the same seeded stones and gas as the binder-film run of that seed)."""
    from .contacts import BurgersContact
    from .scenes import GyratoryCompaction

    def response(constants: dict) -> np.ndarray:
        r = GyratoryCompaction(mix, temperature_c, gyrations=gyrations, seed=seed,
                               law=BurgersContact(**constants), **scene_options).run(progress=False)
        return np.asarray(r.air_void_change)

    return response
