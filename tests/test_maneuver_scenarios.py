"""The maneuver scenario files: each solves, re-simulates closely, and flies the maneuver it names
(checked with physics and geometry computed here, not with the solver's own numbers)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import solve_once

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

SCENARIOS = Path(__file__).parent.parent / "scenarios"
G = 9.80665
DEG = math.pi / 180


def solved(stem: str):
    task = tomllib.loads((SCENARIOS / f"{stem}.toml").read_text())["task"][0]
    model, solution, trims = solve_once(task)
    assert solution.success and solution.status == "Solve_Succeeded", solution.violations
    assert solution.resimulation is not None and solution.resimulation.failure is None
    return model, solution, trims


@pytest.fixture(scope="session")
def reversal():
    return solved("f16_heading_reversal")


@pytest.fixture(scope="session")
def turn_entry():
    return solved("beaver_turn_entry")


@pytest.fixture(scope="session")
def loop():
    return solved("f16_loop")


# --- F-16 heading reversal --------------------------------------------------------------------------
def test_reversal_ends_on_the_opposite_heading_wings_level_and_level(reversal):
    _, sol, trims = reversal
    start = trims["cruise"].state
    end = sol.final_state()
    assert end["psi"] - start["psi"] == pytest.approx(math.pi, abs=1e-6)
    assert end["phi"] == pytest.approx(0.0, abs=1e-6)
    assert end["p"] == pytest.approx(0.0, abs=1e-6) and end["r"] == pytest.approx(0.0, abs=1e-6)
    assert sol.final_outputs()["flight_path_angle"] == pytest.approx(0.0, abs=1e-6)
    # the heading really turned: the velocity at the end points back along the start's track
    north_rate = end["V"] * math.cos(end["psi"]) * math.cos(sol.final_outputs()["flight_path_angle"])
    assert north_rate < -0.9 * end["V"]


def test_reversal_respects_its_limits_at_every_node(reversal):
    _, sol, trims = reversal
    h0 = trims["cruise"].state["h"]
    tol = 1e-5
    assert np.all(np.abs(sol.states["h"] - h0) <= 300 + 1e-2)  # IPOPT relaxes bounds by ~1e-8 relative
    n = sol.outputs["load_factor"]
    assert np.all(n <= 9 + tol) and np.all(n >= -3 - tol)
    assert np.all(sol.states["alpha"] <= 25 * DEG + tol)
    assert np.all(sol.controls["throttle"] <= 1 + tol)
    # the rate limits hold on the whole control polynomial, not only at nodes: differentiate the
    # solved polynomials by central differences on a dense grid inside every interval
    ph = sol.phases[0]
    tr = ph.transcription
    local = np.linspace(0.02, 0.98, 25)
    s = np.concatenate([tr.starts[k] + tr.fractions[k] * local for k in range(tr.intervals)])
    t = ph.t0 + ph.duration * s
    dt = 1e-6 * ph.duration
    for name, limit in (("elevator", 60), ("aileron", 80), ("rudder", 120)):
        rate = (ph.interpolate(name, t + dt) - ph.interpolate(name, t - dt)) / (2 * dt)
        assert np.max(np.abs(rate)) <= limit * DEG * (1 + 1e-4), name
    checks = {c["control"]: c for c in sol.rate_check()}
    assert set(checks) == {"elevator", "aileron", "rudder", "throttle"}
    assert all(c["holds"] and c["worst_violation"] <= 1e-6 for c in checks.values()), checks


def test_reversal_time_is_physically_bounded(reversal):
    _, sol, trims = reversal
    tf = sol.final_time
    V0 = trims["cruise"].state["V"]
    # slower than a steady 2 g (60 deg bank) level half turn at the trim speed it cannot be ...
    assert 0 < tf < math.pi * V0 / (G * math.sqrt(3.0))
    # ... and faster than the heading rate the load factor limit allows, |psi_dot| <= n g / (V cos gamma),
    # it cannot be either: the bound integrated along the flown path must reach the half turn
    t = np.linspace(0, tf, 600)
    V = sol.interpolate("V", t)
    gamma = sol.interpolate("flight_path_angle", t)
    bound = 9 * G / (V * np.cos(gamma))
    assert np.trapezoid(bound, t) >= math.pi


def test_reversal_lights_the_afterburner_and_beats_military_power(reversal):
    _, sol, _ = reversal
    assert np.max(sol.controls["throttle"]) > 0.77 + 0.05  # the afterburner is used
    assert np.max(sol.states["power"]) > 60.0
    assert sol.final_time < 10.78 - 0.5  # 10.78 s with the throttle held at military power (0.77)


def test_reversal_resimulates_closely(reversal):
    _, sol, _ = reversal
    err = sol.resimulation.max_error
    assert max(err[n] for n in ("phi", "theta", "psi", "alpha", "beta")) < 3 * DEG
    assert err["V"] < 2.0 and err["h"] < 20.0 and max(err["north"], err["east"]) < 20.0
    assert max(sol.resimulation.relative_error.values()) < 0.3


# --- Beaver turn entry ------------------------------------------------------------------------------
def test_turn_entry_arrives_in_the_30_degree_turn_trim(turn_entry):
    model, sol, trims = turn_entry
    turn = trims["turn"]
    end = sol.final_state()
    assert sol.final_time == pytest.approx(8.0)
    for name, value in turn.state.items():
        if name not in ("psi", "north", "east"):
            assert end[name] == pytest.approx(value, abs=1e-6 * model.states[name].nominal), name
    assert end["phi"] == pytest.approx(30 * DEG, abs=1e-9)
    # the end is a steady coordinated turn: everything but heading and position holds still, and
    # the heading turns at g tan(phi) / V
    x = model.state_array(end)
    u = model.control_array(sol.final_controls())
    xdot = model.states.to_dict(np.asarray(model.dynamics(x, u, model.parameter_array())).reshape(-1))
    for name in ("V", "alpha", "beta", "p", "q", "r", "phi", "theta", "h"):
        assert abs(xdot[name]) < 1e-4 * model.states[name].nominal, name
    # (about: FDC's gravity falls with altitude, and the trim balances sideslip and thrust)
    assert xdot["psi"] == pytest.approx(G * math.tan(30 * DEG) / end["V"], rel=0.02)
    start = sol.states
    assert start["phi"][0] == pytest.approx(0.0, abs=1e-9)


def test_turn_entry_resimulates_closely(turn_entry):
    _, sol, _ = turn_entry
    err = sol.resimulation.max_error
    assert max(err[n] for n in ("phi", "theta", "psi", "alpha", "beta")) < 0.2 * DEG
    assert err["V"] < 0.05 and err["h"] < 0.1
    assert max(sol.resimulation.relative_error.values()) < 0.05


# --- F-16 loop --------------------------------------------------------------------------------------
def body_axes(states):
    """Body x and y axes in north-east-down axes from the attitude quaternion (normalised)."""
    q0, q1, q2, q3 = (states[k] for k in ("q0", "q1", "q2", "q3"))
    n2 = q0**2 + q1**2 + q2**2 + q3**2
    x_axis = np.array([q0**2 + q1**2 - q2**2 - q3**2, 2 * (q1 * q2 + q0 * q3), 2 * (q1 * q3 - q0 * q2)]) / n2
    y_axis = np.array([2 * (q1 * q2 - q0 * q3), q0**2 - q1**2 + q2**2 - q3**2, 2 * (q2 * q3 + q0 * q1)]) / n2
    return x_axis, y_axis


def test_loop_has_no_hand_written_guess():
    task = tomllib.loads((SCENARIOS / "f16_loop.toml").read_text())["task"][0]
    assert all("guess" not in phase for phase in task["phases"])


def test_loop_goes_over_the_top_and_returns_level_on_its_heading(loop):
    _, sol, trims = loop
    start = trims["cruise"].state
    t = np.linspace(0, sol.final_time, 800)
    states = {k: sol.interpolate(k, t) for k in ("q0", "q1", "q2", "q3", "h")}
    x_axis, _ = body_axes(states)
    elevation = np.arcsin(np.clip(-x_axis[2], -1, 1))
    assert np.max(elevation) > 80 * DEG and np.min(elevation) < -80 * DEG  # nose up, then nose down
    k_up = int(np.argmax(elevation))
    assert np.any(x_axis[0][k_up:] < -0.9)  # after the vertical the nose points back (over the top)
    h = states["h"]
    k_top = int(np.argmax(h))
    assert 0 < k_top < h.size - 1 and h[k_top] > start["h"] + 300  # h rises, then falls back
    end = sol.final_state()
    assert abs(end["h"] - start["h"]) <= 150 + 1e-6
    x_end, y_end = body_axes({k: np.array([end[k]]) for k in ("q0", "q1", "q2", "q3")})
    assert x_end[0, 0] > math.cos(30 * DEG) and abs(x_end[1, 0]) < 1e-6  # original heading (north)
    assert abs(y_end[2, 0]) < 1e-6  # wings level
    assert sol.final_outputs()["flight_path_angle"] == pytest.approx(0.0, abs=1e-6)
    assert end["q0"] < 0 < start["q0"]  # the quaternion has turned through one full rotation


def test_loop_keeps_the_quaternion_unit_and_its_limits(loop):
    _, sol, _ = loop
    norm = np.sqrt(sum(sol.states[k] ** 2 for k in ("q0", "q1", "q2", "q3")))
    assert np.max(np.abs(norm - 1)) < 2e-3  # the dynamics conserve it; nothing constrains it
    resim = sol.resimulation.states
    norm_resim = np.sqrt(sum(resim[k] ** 2 for k in ("q0", "q1", "q2", "q3")))
    assert np.max(np.abs(norm_resim - 1)) < 2e-3  # each phase re-simulated from its collocation start
    tol = 1e-5
    n = sol.outputs["load_factor"]
    assert np.all(n <= 9 + tol) and np.all(n >= -3 - tol)
    assert np.all(sol.outputs["alpha"] <= 25 * DEG + tol)
    assert np.all(np.abs(sol.states["east"]) <= 50 + tol)


def test_loop_resimulates_closely(loop):
    _, sol, _ = loop
    err = sol.resimulation.max_error
    assert max(err[n] for n in ("u", "v", "w")) < 3.0
    assert max(err[n] for n in ("q0", "q1", "q2", "q3")) < 0.02
    assert max(err["north"], err["east"], err["h"]) < 10.0
    assert max(sol.resimulation.relative_error.values()) < 0.3
