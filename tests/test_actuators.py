"""Controls with actuator models (ocp.maneuvers.actuators): a first-order lag with a rate limit in
the dynamics, checked against its analytic responses; a maneuver that starts from a trim of the
model without them; the TOML table; and its errors."""

from __future__ import annotations

import math
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
import tomllib

import ocp
from ocp.core.errors import InputError, ScenarioError
from ocp.core.variables import Schema, Variable
from ocp.maneuvers.actuators import Actuator, with_actuators
from ocp.maneuvers.from_dict import actuated_model
from ocp.maneuvers.problem import Maneuver
from ocp.simulation.integration import simulate

TAU = 0.1


@pytest.fixture(scope="module")
def beaver():
    return ocp.load_model("beaver")


@pytest.fixture(scope="module")
def trimmed(beaver):
    return ocp.trim(beaver, speed=45.0, altitude=600.0)


def _step(model, trimmed, command_offset: float, duration: float):
    point = model.adapt_point(trimmed)
    state = dict(point.state)
    controls = dict(point.controls)
    controls["aileron_command"] += command_offset
    return simulate(model, duration, state, controls, dt=0.001)


def test_small_step_follows_the_lag(beaver, trimmed):
    """A step far below the rate limit: delta(t) = delta0 + step (1 - exp(-t / tau)), within the
    tanh's departure from the line (below 1e-3 of the step at a tenth of the limit)."""
    model = with_actuators(beaver, {"aileron": Actuator(TAU, rate_limit=1.0)})
    step = 0.01  # rad: initial rate 0.1 rad/s, a tenth of the limit
    result = _step(model, trimmed, step, 0.5)
    t = np.asarray(result.time)
    delta = np.asarray(result.states["aileron"])
    expected = trimmed.controls["aileron"] + step * (1 - np.exp(-t / TAU))
    assert np.max(np.abs(delta - expected)) < 1e-3 * step * 4


def test_large_step_moves_at_the_rate_limit(beaver, trimmed):
    rate = math.radians(20)
    model = with_actuators(beaver, {"aileron": Actuator(TAU, rate_limit=rate)})
    result = _step(model, trimmed, 0.2, 0.3)  # a lag would start at 2 rad/s, ten times the limit
    rates = np.asarray(result.outputs["aileron_rate"])
    assert np.max(np.abs(rates)) <= rate * (1 + 1e-12)
    slope = np.diff(np.asarray(result.states["aileron"])) / np.diff(np.asarray(result.time))
    assert slope[: len(slope) // 4].min() > 0.97 * rate  # saturated while the error is large


def test_the_actuated_model_keeps_names_limits_and_parameters(beaver):
    model = with_actuators(beaver, {"elevator": {"time_constant": 0.05, "rate_limit": 0.5}})
    assert model.state_names == [*beaver.state_names, "elevator"]
    assert "elevator_command" in model.control_names and "elevator" not in model.control_names
    assert model.states["elevator"].lower == beaver.controls["elevator"].lower
    assert model.controls["elevator_command"].upper == beaver.controls["elevator"].upper
    assert "elevator_rate" in model.output_names and model.parameter_names == beaver.parameter_names
    x = np.concatenate([beaver.state_array({"V": 45.0, "h": 600.0}), [0.02]])
    u = model.control_array({"elevator_command": 0.03})
    xdot = model.dynamics(x, u, model.parameter_array())
    assert float(xdot[-1]) == pytest.approx(0.5 * math.tanh((0.03 - 0.02) / 0.05 / 0.5), rel=1e-12)


def test_a_maneuver_starts_from_a_trim_of_the_model_without_actuators(beaver, trimmed):
    rate = math.radians(20)
    model = with_actuators(beaver, {"aileron": Actuator(TAU, rate), "rudder": Actuator(TAU, rate)})
    m = Maneuver(model)
    ph = m.add_phase("roll_in", duration=6.0, intervals=12, start=trimmed)
    ph.final(phi=math.radians(20)).bounds(flaps=(0.0, 0.0), rpm=(1800.0, 1800.0))
    m.minimize_control_effort(reference=dict(model.adapt_point(trimmed).controls))
    sol = m.solve()
    assert sol.success, sol.message
    assert 0 < sol.regularization < 1e-3 * sol.objective  # the commands carry the rate penalty
    assert sol.final_state()["phi"] == pytest.approx(math.radians(20), abs=1e-6)
    x0 = sol.phases[0].X[:, 0]
    assert x0[model.states.index("aileron")] == pytest.approx(trimmed.controls["aileron"], abs=1e-9)
    t = np.linspace(0.0, 6.0, 2001)
    for name in ("aileron", "rudder"):  # the surface rate holds its limit everywhere
        rates = sol.phases[0].interpolate(f"{name}_rate", t)
        assert np.max(np.abs(rates)) <= rate * (1 + 1e-9)


def test_toml_table_and_errors(beaver):
    model = actuated_model(beaver, {"aileron": {"time_constant": "50ms", "rate_limit": "20deg/s"}})
    a = model.actuators["aileron"]
    assert a.time_constant == pytest.approx(0.05) and a.rate_limit == pytest.approx(math.radians(20))
    assert actuated_model(beaver, None) is beaver
    with pytest.raises(ScenarioError, match=r"unknown key 'flap'.*allowed"):
        actuated_model(beaver, {"flap": {"time_constant": 0.1}})
    with pytest.raises(ScenarioError, match="needs a time_constant"):
        actuated_model(beaver, {"aileron": {"rate_limit": 1.0}})
    with pytest.raises(ScenarioError, match="time_constant must be a positive"):
        actuated_model(beaver, {"aileron": {"time_constant": 0}})
    with pytest.raises(InputError, match="not a control of"):
        with_actuators(beaver, {"V": Actuator(0.1)})
    with pytest.raises(InputError, match="rate_limit must be a positive"):
        Actuator(0.1, rate_limit=-1.0)
    m = Maneuver(with_actuators(beaver, {"aileron": Actuator(0.1, 0.3)}))
    with pytest.raises(InputError, match="aileron is driven through an actuator"):
        m.add_phase("p", duration=1.0).rate_limits(aileron=0.5)


def test_a_scenario_with_actuators_solves(tmp_path):
    """The Beaver turn entry with its surfaces behind 0.1 s actuators at its 20 deg/s instead of
    rate limits on the controls: solved (on a mesh fine enough for the lag; the shipped 10
    intervals are reported inaccurate), and the surfaces' rates within the limit everywhere."""
    from ocp.scenario.maneuver_task import solve_task

    path = Path(__file__).resolve().parents[1] / "scenarios" / "beaver_turn_entry.toml"
    task = tomllib.loads(path.read_text())["task"][0]
    rate = "20deg/s"
    task["actuators"] = {
        n: {"time_constant": "100ms", "rate_limit": rate} for n in ("elevator", "aileron", "rudder")
    }
    task["phases"][0]["rate_limits"] = {"manifold_pressure": 5}
    task["mesh"]["intervals"] = 30  # the lag's 0.1 s needs intervals of a few time constants
    _, sol, _ = solve_task(task)
    assert sol.success, sol.message
    t = np.linspace(0.0, 8.0, 4001)
    for n in ("elevator", "aileron", "rudder"):
        assert np.max(np.abs(sol.phases[0].interpolate(f"{n}_rate", t))) <= math.radians(20) * (1 + 1e-9)
    # the end is the turn trim: the surfaces (states now) at its controls
    assert abs(sol.final_state()["phi"] - math.radians(30)) < 1e-6


def test_the_actuated_model_trims_pickles_and_frees_controls_on_request(beaver, trimmed):
    import pickle

    model = with_actuators(beaver, {"aileron": Actuator(TAU, 0.3)})
    assert model.default_trim_controls == tuple(
        "aileron_command" if n == "aileron" else n for n in beaver.default_trim_controls
    )
    assert model.reference_geometry() == beaver.reference_geometry()
    own = ocp.trim(model, speed=45.0, altitude=600.0)  # the actuator's steady state: the same trim
    for n, v in trimmed.controls.items():
        assert own.controls["aileron_command" if n == "aileron" else n] == pytest.approx(v, abs=1e-9)
    assert own.state["aileron"] == pytest.approx(trimmed.controls["aileron"], abs=1e-9)
    copy = pickle.loads(pickle.dumps(model))  # after its functions were built
    assert copy.state_names == model.state_names and copy.dynamics.n_out() == 1
    m = Maneuver(model)
    ph = m.add_phase("p", duration=2.0, start=trimmed)
    ph.final(trimmed, controls=False)
    assert "aileron" not in ph.final_conditions and "aileron_command" not in ph.final_conditions
    ph.final(trimmed)
    assert ph.final_conditions["aileron"] == pytest.approx((trimmed.controls["aileron"],) * 2)


def test_names_the_actuator_would_take_must_be_free():
    from test_maneuver import DoubleIntegrator

    class WithRate(DoubleIntegrator):
        name = "with_rate"

        @property
        def model_outputs(self):
            return Schema("output", (Variable("u_rate", "m/s^3"),))

        def build(self, x, u, p):
            return ca.vertcat(x[1], u[0]), {"u_rate": 0 * u[0]}

    with pytest.raises(InputError, match="with_rate already has a variable named 'u_rate'"):
        with_actuators(WithRate(), {"u": Actuator(TAU)})
