"""The kinematic guess of attitude-changing phases, and the smooth F-16 engine law against the book's."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from ocp.models.f16 import F16

from ocp.maneuvers.guess_arc import QUATERNION, arc_guess, far_from_final_attitude


class _Model:
    state_names = ("u", "v", "w", "p", "q", "r", "q0", "q1", "q2", "q3", "north", "east", "h", "power")


class _Phase:
    model = _Model()

    def __init__(self, final):
        self.final_conditions = final


START = {"u": 250.0, "v": 0.0, "w": 0.0, "p": 0.0, "q": 0.0, "r": 0.0, "q0": 1.0, "q1": 0.0, "q2": 0.0,
         "q3": 0.0, "north": 0.0, "east": 0.0, "h": 3000.0, "power": 30.0}  # fmt: skip


def test_quarter_loop_arc_is_a_pitch_rotation_on_a_circle():
    half = math.sqrt(0.5)
    phase = _Phase({"q0": (half, half), "q1": (0.0, 0.0), "q3": (0.0, 0.0), "q2": (0.0, 1.0)})
    T = 4.0
    t = np.linspace(0.0, T, 81)
    X = arc_guess(phase, T, START, dict.fromkeys(_Model.state_names), t)
    s = dict(zip(_Model.state_names, X, strict=True))
    assert s["q0"][-1] == pytest.approx(half) and s["q2"][-1] == pytest.approx(half)
    assert np.allclose(s["q1"], 0) and np.allclose(s["q3"], 0) and np.allclose(s["east"], 0)
    assert np.allclose(s["q"], math.pi / 2 / T) and np.allclose(s["p"], 0) and np.allclose(s["r"], 0)
    radius = 250.0 / (math.pi / 2 / T)
    assert s["north"][-1] == pytest.approx(radius, rel=1e-4) and s["h"][-1] == pytest.approx(
        3000 + radius, rel=1e-4
    )
    norm = np.sqrt(sum(s[n] ** 2 for n in QUATERNION))
    assert np.allclose(norm, 1.0) and np.allclose(s["power"], 30.0)
    level = np.vstack([np.full(t.size, START[n]) for n in _Model.state_names])
    assert far_from_final_attitude(phase, START, level) and not far_from_final_attitude(phase, START, X)


def test_ranges_complete_the_final_quaternion_to_a_full_turn():
    # from nose down (q0 = -0.7071, q2 = 0.7071): level again with q0 in [-1, -0.95] ends at q0 = -1
    start = {**START, "q0": -math.sqrt(0.5), "q2": math.sqrt(0.5)}
    phase = _Phase({"q0": (-1.0, -0.95), "q1": (0.0, 0.0), "q3": (0.0, 0.0)})
    X = arc_guess(phase, 4.0, start, dict.fromkeys(_Model.state_names), np.linspace(0, 4, 9))
    q = X[6:10, -1]
    assert q == pytest.approx([-1.0, 0.0, 0.0, 0.0], abs=1e-9)


# the smooth engine's accuracy as stated in ocp.models.f16_engine
@pytest.fixture(scope="module")
def engines():
    return F16(), F16(engine="smooth")


def test_smooth_thrust_within_its_stated_accuracy(engines):
    book, smooth = engines
    p, h, m = ca.SX.sym("p"), ca.SX.sym("h"), ca.SX.sym("m")
    f = ca.Function("d", [p, h, m], [smooth.thrust(p, h, m) - book.thrust(p, h, m)])
    P, H, M = np.meshgrid(np.linspace(0, 100, 201), np.linspace(0, 15000, 16), np.linspace(0, 1, 11))
    diff = np.abs(np.array(f(P.ravel(), H.ravel(), M.ravel())).ravel())
    assert diff.max() <= 270.0
    assert np.all(diff[np.abs(P.ravel() - 50) >= 10] < 1e-6)


def test_smooth_power_rate_within_its_stated_accuracy(engines):
    book, smooth = engines
    p, c = ca.SX.sym("p"), ca.SX.sym("c")
    f = ca.Function("d", [p, c], [smooth.power_rate(p, c) - book.power_rate(p, c)])
    P, C = (a.ravel() for a in np.meshgrid(np.linspace(0, 100, 501), np.linspace(0, 100, 501)))
    diff = np.abs(np.array(f(P, C)).ravel())
    outside = (np.abs(P - 50) >= 10) & (np.abs(C - 50) >= 10)
    assert diff[outside].max() <= 1.35
    assert diff.max() <= 120.0 + 1e-9
    dp = C - P
    far = outside & (np.abs(dp - 25) >= 10) & (np.abs(dp - 50) >= 10) & (np.abs(60 - P - 25) >= 10)
    far &= (np.abs(60 - P - 50) >= 10) & (np.abs(40 - P - 25) >= 10)
    assert diff[far].max() < 1e-9
