"""calibrate_burgers: the fit recovers known constants of a response whose minimum is known, holds
the constants it is not asked to fit, and refuses bad input. (The DEM response itself,
gyratory_response, is a scene run: exercised by one short run below.)"""

import math

import numpy as np
import pytest

from dem_asphalt.calibration import BURGERS_NAMES, calibrate_burgers, gyratory_response
from dem_asphalt.mix import Gradation, MixDesign

TRUE = {"maxwell_modulus": 3.0e7, "maxwell_viscosity": 8.0e8, "kelvin_modulus": 2e7,
        "kelvin_viscosity": 2e7}
START = {"maxwell_modulus": 1.0e7, "maxwell_viscosity": 2.0e9, "kelvin_modulus": 2e7,
         "kelvin_viscosity": 2e7}
G = np.arange(6.0)


def model(p):
    """A compaction-like curve of two of the constants, written here: the change saturates at
    -A = -(1e7 / E_m)^(1/2) over B = 3 eta_m / 1e9 gyrations (a smooth, one-minimum misfit)."""
    a = math.sqrt(1e7 / p["maxwell_modulus"])
    b = 3.0 * p["maxwell_viscosity"] / 1e9
    return -a * (1.0 - np.exp(-G / b))


def test_the_fit_recovers_the_constants_of_a_known_response():
    calls = []
    cal = calibrate_burgers(model(TRUE), lambda p: calls.append(p) or model(p), START,
                            fit=("maxwell_modulus", "maxwell_viscosity"), max_evaluations=200,
                            tolerance=1e-3)
    # started a factor 3 and 2.5 away; the simplex tolerance 1e-3 in log10 is 0.23 %
    assert cal.parameters["maxwell_modulus"] == pytest.approx(TRUE["maxwell_modulus"], rel=0.01)
    assert cal.parameters["maxwell_viscosity"] == pytest.approx(TRUE["maxwell_viscosity"], rel=0.01)
    assert cal.rms < 1e-3 * np.sqrt(np.mean(model(TRUE) ** 2))
    # the constants not fitted are held at their start values in every evaluation
    assert all(p["kelvin_modulus"] == START["kelvin_modulus"] for p in calls)
    assert cal.evaluations == len(calls) <= 200
    np.testing.assert_allclose(cal.fitted, model(cal.parameters))


def test_the_fit_stops_at_its_evaluation_budget():
    start = {**TRUE, "maxwell_modulus": 1e7}          # only E_m wrong, a factor 3 low
    cal = calibrate_burgers(model(TRUE), model, start, fit=("maxwell_modulus",), max_evaluations=5)
    assert cal.evaluations <= 5
    # even five evaluations improve on the start (its misfit computed here, not by the fit)
    start_rms = float(np.sqrt(np.mean((model(start) - model(TRUE)) ** 2)))
    assert cal.rms < start_rms
    np.testing.assert_allclose(cal.fitted, model(cal.parameters))


@pytest.mark.parametrize("kwargs, name", [
    ({"target": [np.nan, 1.0]}, "target"),
    ({"start": {"maxwell_modulus": 1.0}}, "start"),
    ({"start": {**START, "kelvin_viscosity": -1.0}}, "kelvin_viscosity"),
    ({"fit": ("maxwell_modulus", "friction")}, "fit"),
    ({"fit": ()}, "fit"),
    ({"max_evaluations": 0}, "max_evaluations"),
    ({"tolerance": 0.0}, "tolerance"),
])
def test_bad_input_is_refused(kwargs, name):
    args = {"target": model(TRUE), "response": model, "start": START, **kwargs}
    with pytest.raises(ValueError, match=name):
        calibrate_burgers(args.pop("target"), args.pop("response"), args.pop("start"), **args)


def test_a_response_of_the_wrong_shape_is_refused():
    with pytest.raises(ValueError, match="shape"):
        calibrate_burgers(model(TRUE), lambda p: model(p)[:3], START)


def test_the_gyratory_response_is_the_burgers_runs_air_void_change():
    mix = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=4e-3)
    resp = gyratory_response(mix, gyrations=1, n_stones=60, diameter=0.035)
    y = resp(dict(zip(BURGERS_NAMES, (5e7, 5e8, 2e7, 2e7), strict=True)))
    assert y.shape == (2,) and y[0] == 0.0 and y[1] < 0.0     # gyration 0 is the reference
