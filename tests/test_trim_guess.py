"""The physics guess a cold trim starts from: the compiled trim's (CasADi expressions) equals the
Python path's (NumPy), and its pitch control scan leaves the pitch acceleration near zero."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ocp
from ocp.steady.compiled_trim import condition_vector
from ocp.steady.condition import make_condition
from ocp.steady.guess import initial_guess, pitch_control
from ocp.steady.solver import _setup
from ocp.steady.symbolic_trim import guess_function

DEG = math.pi / 180
MODELS = {"f16": {}, "beaver": {}, "c172x": {"aircraft": "c172x"}}


@pytest.fixture(scope="module", params=list(MODELS))
def model(request):
    name = request.param
    return ocp.load_model("jsbsim" if name == "c172x" else name, **MODELS[name])


def _conditions(model):
    V = model.reference_speed or 50.0  # a JSBSim aircraft states none; the c172x cruises near it
    for speed in (0.8 * V, V, 1.3 * V):
        for altitude in (0.0, 2500.0):
            yield {"speed": speed, "altitude": altitude}
            yield {"speed": speed, "altitude": altitude, "climb_angle": 3 * DEG, "heading": 1.0}
            yield {"speed": speed, "altitude": altitude, "turn_rate": 4 * DEG}


def test_the_compiled_guess_is_the_python_guess(model):
    functions = {straight: guess_function(model, "guess", straight) for straight in (True, False)}
    for values in _conditions(model):
        cond = make_condition(model, **values)
        straight = cond.turn_rate is None
        fixed, climb_control, _, p, _, _, _ = _setup(model, cond)
        x0, u0, aux0 = initial_guess(model, cond, fixed, p, climb_control)
        want = np.concatenate([x0, u0, aux0])
        got = np.asarray(functions[straight](condition_vector(cond), p)).ravel()
        assert got == pytest.approx(want, rel=1e-12, abs=1e-12), values


def test_the_guess_trims_the_pitch_control_to_no_pitch_acceleration(model):
    """With the scanned pitch control, q_dot at the guess is a small part of what it is with that
    control at its default (the scan's linear interpolation leaves a little)."""
    pitch = pitch_control(model)
    assert pitch == "elevator"
    ix = model.states.index("q")
    for values in _conditions(model):
        cond = make_condition(model, **values)
        fixed, climb_control, _, p, _, _, _ = _setup(model, cond)
        x0, u0, _ = initial_guess(model, cond, fixed, p, climb_control)
        default = u0.copy()
        default[model.controls.index(pitch)] = model.controls[pitch].default
        q_dot = abs(float(np.asarray(model.dynamics(x0, u0, p)).ravel()[ix]))
        untrimmed = abs(float(np.asarray(model.dynamics(x0, default, p)).ravel()[ix]))
        assert q_dot <= 0.2 * untrimmed or q_dot < 1e-3, (values, q_dot, untrimmed)
