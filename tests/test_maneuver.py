"""Optimal maneuvers: named conditions and bounds, errors, scaling invariance, failure reporting,
re-simulation of a Beaver climb, mesh refinement, phases, and problems with analytic answers."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import pytest

import ocp
from ocp.core.errors import InputError, ScenarioError, SolveError, UnknownNameError
from ocp.core.model import Model
from ocp.core.variables import Schema, Variable
from ocp.maneuvers.from_dict import maneuver_from_dict
from ocp.maneuvers.nlp import ManeuverNLP
from ocp.maneuvers.problem import Maneuver
from ocp.simulation.integration import simulate

G = 9.80665


@dataclass
class TrimPoint:
    """What a maneuver needs of a trim point: states and controls by name (SI)."""

    state: dict = field(default_factory=dict)
    controls: dict = field(default_factory=dict)


class DoubleIntegrator(Model):
    """x'' = u, |u| <= 1. Rest to rest over a distance of 1 in minimum time: u = +1 then -1,
    switching at t = 1, t_f = 2. With |v| <= v_max < 1: t_f = v_max + 1 / v_max."""

    name = "double_integrator"

    def parameter_schema_base(self):
        return Schema("parameter", ())

    @property
    def states(self):
        return Schema("state", (Variable("x", "m", nominal=1.0), Variable("v", "m/s", nominal=1.0)))

    @property
    def controls(self):
        return Schema("control", (Variable("u", "m/s^2", lower=-1.0, upper=1.0, nominal=1.0),))

    @property
    def model_outputs(self):
        return Schema("output", (Variable("speed", "m/s"), Variable("energy", "J/kg")))

    def build(self, x, u, p):
        return ca.vertcat(x[1], u[0]), {"speed": x[1], "energy": 0.5 * x[1] ** 2}


class Brachistochrone(Model):
    """A bead sliding without friction (y positive down); theta from the vertical."""

    name = "brachistochrone"

    def parameter_schema_base(self):
        return Schema("parameter", (Variable("g", "m/s^2", lower=0.1, default=G, nominal=10.0),))

    @property
    def states(self):
        return Schema(
            "state",
            (
                Variable("x", "m", nominal=10.0),
                Variable("y", "m", nominal=10.0),
                Variable("v", "m/s", lower=0.0, nominal=10.0),
            ),
        )

    @property
    def controls(self):
        return Schema("control", (Variable("theta", "rad", lower=0.0, upper=math.pi, default=1.0),))

    @property
    def model_outputs(self):
        return Schema("output", ())

    def build(self, x, u, p):
        v, th = x[2], u[0]
        return ca.vertcat(v * ca.sin(th), v * ca.cos(th), p[0] * ca.cos(th)), {}


def cycloid_time(xf: float, yf: float, g: float = G) -> float:
    """Brachistochrone time from rest at the origin to (xf, yf): the cycloid x = a (phi - sin phi),
    y = a (1 - cos phi) through the end point; t_f = phi_f sqrt(a / g). Bisection on phi_f."""
    lo, hi = 1e-9, 2 * math.pi - 1e-9
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if (mid - math.sin(mid)) / (1 - math.cos(mid)) < xf / yf else (lo, mid)
    phi = 0.5 * (lo + hi)
    a = yf / (1 - math.cos(phi))
    return phi * math.sqrt(a / g)


def rest_to_rest(**phase_options) -> tuple[Maneuver, object]:
    m = Maneuver(DoubleIntegrator())
    ph = m.add_phase("move", duration=(0.5, 10.0), **{"intervals": 10, **phase_options})
    ph.initial(x=0.0, v=0.0).final(x=1.0, v=0.0)
    m.minimize_time()
    return m, ph


# --- analytic answers ---------------------------------------------------------------------------
def test_minimum_time_double_integrator_is_bang_bang_with_final_time_2():
    m, _ = rest_to_rest()
    sol = m.solve()
    assert sol.success and sol.status == "Solve_Succeeded"
    assert sol.final_time == pytest.approx(2.0, abs=1e-6)
    t = np.array([0.3, 0.8, 1.2, 1.7])
    assert np.allclose(sol.interpolate("u", t), [1, 1, -1, -1], atol=1e-5)
    assert np.allclose(sol.interpolate("x", t), np.where(t < 1, t**2 / 2, 1 - (2 - t) ** 2 / 2), atol=1e-6)
    assert max(sol.resimulation.max_error.values()) < 1e-6


@pytest.mark.parametrize("how", ["state bound", "output bound", "expression"])
def test_speed_limit_gives_the_analytic_time(how):
    m, ph = rest_to_rest()
    if how == "state bound":
        ph.bounds(v=(None, 0.5))
    elif how == "output bound":
        ph.bounds(speed=(-0.5, 0.5))
    else:
        ph.subject_to(lambda s: s["v"] * (1 + 0 * s["time"]), upper=0.5, name="speed_limit")
    sol = m.solve()
    assert sol.final_time == pytest.approx(0.5 + 1 / 0.5, abs=1e-5)
    assert np.max(sol.states["v"]) <= 0.5 + 1e-7
    names = {s["name"] for s in sol.constraint_series}
    assert {"state bound": "v", "output bound": "speed", "expression": "speed_limit"}[how] in names


def test_final_condition_on_an_output_and_ranges():
    m = Maneuver(DoubleIntegrator())
    ph = m.add_phase("move", duration=(0.5, 10.0), intervals=10)
    ph.initial(x=0.0, v=0.0).final(x=(1.0, 2.0), speed=0.0)
    m.minimize_time()
    sol = m.solve()
    assert sol.final_state()["x"] == pytest.approx(1.0, abs=1e-7)
    assert sol.final_outputs()["speed"] == pytest.approx(0.0, abs=1e-7)
    assert sol.final_time == pytest.approx(2.0, abs=1e-5)


def test_mayer_objective_and_general_final_condition():
    # in a fixed 2 s, ending at rest, the farthest reachable point is x = 1 (u = +1 then -1)
    m = Maneuver(DoubleIntegrator())
    ph = m.add_phase("move", duration=2.0, intervals=10).initial(x=0.0, v=0.0)
    ph.at_tf(lambda s: s["v"] * s["v"] + s["v"], lower=0.0, upper=0.0, name="at rest")
    ph.bounds(v=(0.0, None))
    m.maximize_final("x")
    sol = m.solve()
    assert sol.objective == pytest.approx(-1.0, abs=1e-6)
    assert sol.final_state()["x"] == pytest.approx(1.0, abs=1e-6)
    assert sol.final_state()["v"] == pytest.approx(0.0, abs=1e-7)


class Rocket(Model):
    """Vertical flight with thrust T (N) against gravity: h' = v, v' = T/m - g, m' = -T/(g Isp)."""

    name = "rocket"

    def parameter_schema_base(self):
        return Schema("parameter", (Variable("Isp", "s", lower=1.0, default=300.0, nominal=300.0),))

    @property
    def states(self):
        return Schema(
            "state",
            (
                Variable("h", "m", nominal=100.0),
                Variable("v", "m/s", nominal=10.0),
                Variable("mass", "kg", lower=1.0, nominal=100.0, default=100.0),
            ),
        )

    @property
    def controls(self):
        return Schema("control", (Variable("thrust", "N", lower=0.0, upper=3000.0, nominal=1000.0),))

    @property
    def model_outputs(self):
        return Schema("output", ())

    def build(self, x, u, p):
        return ca.vertcat(x[1], u[0] / x[2] - G, -u[0] / (G * p[0])), {}


def test_weighted_fuel_and_effort_objective_equals_its_terms():
    m = Maneuver(Rocket())
    ph = m.add_phase("hop", duration=(2.0, 20.0), intervals=10)
    ph.initial(h=0.0, v=0.0, mass=100.0).final(h=100.0, v=0.0)
    m.minimize_fuel("mass").minimize_control_effort(weight=0.01).minimize_time(0.5)
    sol = m.solve()
    p = sol.phases[0]
    t = np.linspace(p.t0, p.tf, 4001)
    u = p.interpolate("thrust", t) / 1000.0
    effort = np.sum((u[1:] ** 2 + u[:-1] ** 2) / 2 * np.diff(t))  # trapezoidal rule, independent of LGR
    fuel = 100.0 - sol.final_state()["mass"]
    assert fuel > 0 and sol.objective == pytest.approx(fuel + 0.01 * effort + 0.5 * sol.final_time, rel=1e-3)
    assert sol.max_defect < 1e-8


def test_brachistochrone_matches_the_cycloid_and_is_invariant_to_scaling():
    exact = cycloid_time(10.0, 5.0)

    def solve(scales=None):
        m = Maneuver(Brachistochrone(), scales=scales)
        m.add_phase("slide", duration=(0.5, 10.0), intervals=6).initial(x=0, y=0, v=0).final(x=10.0, y=5.0)
        m.minimize_time()
        return m.solve()

    base = solve()
    scaled = solve({"x": 1000.0, "y": 0.01, "v": 200.0, "theta": 30.0, "time": 60.0})
    assert base.final_time == pytest.approx(exact, rel=1e-5)
    assert scaled.final_time == pytest.approx(base.final_time, rel=1e-7)
    t = (np.arange(24) + 0.5) / 24 * base.final_time  # off the mesh points, where the control may jump
    for name in ("x", "y", "v"):
        assert np.allclose(scaled.interpolate(name, t), base.interpolate(name, t), atol=1e-6)
    # the start, where v = 0, determines theta only weakly (cos theta is flat at 0); elsewhere it is sharp
    late = t > base.final_time / 6
    assert np.allclose(scaled.interpolate("theta", t[late]), base.interpolate("theta", t[late]), atol=1e-6)


# --- names, bounds and errors -----------------------------------------------------------------
def test_unknown_names_are_rejected_with_the_allowed_names():
    m = Maneuver(DoubleIntegrator())
    ph = m.add_phase("move", duration=2.0)
    with pytest.raises(UnknownNameError, match=r"unknown state, control or output 'xx'.*\bx\b.*\bv\b.*\bu\b"):
        ph.initial(xx=1.0)
    with pytest.raises(UnknownNameError, match="'acceleration'"):
        ph.bounds(acceleration=(0, 1))
    with pytest.raises(UnknownNameError, match="control"):
        ph.rate_limits(x=1.0)
    with pytest.raises(UnknownNameError, match="scale name 'q'"):
        Maneuver(DoubleIntegrator(), scales={"q": 1.0})
    with pytest.raises(UnknownNameError, match="phase 'climb'"):
        m.phase("climb")
    with pytest.raises(UnknownNameError, match="'zz'"):
        m.minimize_final("zz")
    with pytest.raises(UnknownNameError, match="guess method"):
        ph.guess(method="magic")
    with pytest.raises(UnknownNameError, match="transcription"):
        m.add_phase("other", duration=1.0, transcription="euler")
    m.minimize_time()
    with pytest.raises(UnknownNameError, match="on_failure"):
        m.solve(on_failure="ignore")
    with pytest.raises(TypeError):
        m.add_phase("third", duration=1.0, intervalz=4)


def test_contradictory_conditions_are_input_errors_naming_the_variable():
    m = Maneuver(DoubleIntegrator())
    m.add_phase("move", duration=2.0).initial(x=0.0, v=0.0, u=2.0).final(x=1.0)
    m.minimize_time()
    with pytest.raises(InputError, match=r"initial u .* outside its bounds \[-1, 1\]"):
        m.solve()
    with pytest.raises(InputError, match="lower bound"):
        m.phases[0].bounds(x=(2.0, 1.0))


def test_infeasible_problem_raises_solve_error_naming_the_violated_constraint():
    m = Maneuver(DoubleIntegrator())
    m.add_phase("move", duration=1.0, intervals=8).initial(x=0.0, v=0.0).final(x=1.0, v=0.0)  # needs T >= 2
    m.minimize_control_effort()
    with pytest.raises(
        SolveError, match=r"(?s)IPOPT status .*dynamics defect (x|v) \(phase 'move', t = "
    ) as info:
        m.solve()
    err = info.value
    assert err.status != "Solve_Succeeded"
    worst = err.violations[0]
    assert worst["constraint"].startswith("dynamics defect") and 0.0 <= worst["time"] <= 1.0
    assert worst["lower"] == worst["upper"] == 0.0 and abs(worst["value"]) > 1e-3

    last = m.solve(on_failure="return")
    assert not last.success and last.status == err.status
    assert last.violations and last.phases[0].X.shape == (2, 8 * 3 + 1)
    assert last.resimulation is None
    assert json.dumps(last.to_dict(series=False))


def test_iteration_limit_is_not_success():
    m, _ = rest_to_rest()
    with pytest.raises(SolveError, match="Maximum_Iterations_Exceeded"):
        m.solve(max_iterations=2)


def test_trim_point_fixes_initial_states_and_controls():
    point = TrimPoint(state={"x": 0.0, "v": 0.0}, controls={"u": 0.25})
    m = Maneuver(DoubleIntegrator())
    m.add_phase("move", duration=(0.5, 10.0), intervals=10, start=point).final(x=1.0, v=0.0)
    m.minimize_time()
    sol = m.solve()
    assert sol.controls["u"][0] == pytest.approx(0.25, abs=1e-9)
    assert sol.final_time > 2.0  # the initial control is held back, so it is slower than bang-bang


def test_trim_points_leave_positions_free_where_a_trim_does_not_fix_them():
    # x does not enter the dynamics (a position, like north or east): a final trim point leaves it free
    rest = TrimPoint(state={"x": 0.0, "v": 0.0}, controls={})
    m = Maneuver(DoubleIntegrator())
    ph = m.add_phase("move", duration=(0.5, 10.0), intervals=10, start=rest, end=rest)
    assert ph.initial_conditions["x"] == (0.0, 0.0) and "x" not in ph.final_conditions
    ph.final(x=1.0)
    second = m.add_phase("stay", duration=1.0, intervals=2, start=rest)
    assert "x" not in second.initial_conditions and second.initial_conditions["v"] == (0.0, 0.0)
    m.minimize_time()
    assert m.solve().phase("move").tf == pytest.approx(2.0, abs=1e-6)


def test_trim_point_parameters_must_match_the_maneuver():
    point = TrimPoint(state={"x": 0.0, "y": 0.0, "v": 0.0}, controls={})
    point.parameters = {"g": 9.0}
    m = Maneuver(Brachistochrone())
    with pytest.raises(InputError, match=r"trim point has g = 9 but the maneuver uses 9\.80665"):
        m.add_phase("slide", duration=1.0, start=point)


def test_rate_limits_hold_and_make_the_control_continuous():
    m, ph = rest_to_rest(intervals=16)
    ph.rate_limits(u=4.0)
    sol = m.solve()
    p = sol.phases[0]
    t = np.linspace(0, sol.final_time, 801)
    u = p.interpolate("u", t)
    assert np.max(np.abs(np.diff(u) / np.diff(t))) <= 4.0 * 1.02
    assert sol.final_time > 2.0


# --- phases, guesses, refinement ----------------------------------------------------------------
def test_two_phases_linked_by_continuity():
    m = Maneuver(DoubleIntegrator())
    m.add_phase("accelerate", duration=(0.1, 5.0), intervals=4).initial(x=0.0, v=0.0).final(x=0.5)
    # bang-bang: the optimal control switches from +1 to -1 at the boundary, so it may jump there
    m.add_phase(
        "brake", duration=(0.1, 5.0), intervals=6, transcription="trapezoidal", link_controls="none"
    ).final(x=1.0, v=0.0)
    m.minimize_time()
    sol = m.solve()
    a, b = sol.phase("accelerate"), sol.phase("brake")
    assert a.tf == pytest.approx(1.0, abs=1e-6) and b.t0 == a.tf
    assert sol.final_time == pytest.approx(2.0, abs=1e-6)
    assert a.states["v"][-1] == pytest.approx(b.states["v"][0], abs=1e-9)
    assert a.states["v"][-1] == pytest.approx(1.0, abs=1e-6)
    assert sol.at(1.5)["u"] == pytest.approx(-1.0, abs=1e-6)
    d = sol.to_dict()
    assert [p["name"] for p in d["mesh"]["phases"]] == ["accelerate", "brake"]
    assert d["mesh"]["nodes"] == 4 * 3 + 1 + 6 + 1


def test_controls_are_continuous_across_phases_by_default():
    """The same problem with the default link_controls: the control may not jump at the boundary,
    so the bang-bang optimum (2 s) is out of reach and the control passes through the boundary."""
    m = Maneuver(DoubleIntegrator())
    m.add_phase("accelerate", duration=(0.1, 5.0), intervals=8).initial(x=0.0, v=0.0).final(x=0.5)
    m.add_phase("brake", duration=(0.1, 5.0), intervals=8).final(x=1.0, v=0.0)
    m.minimize_time()
    sol = m.solve()
    a, b = sol.phase("accelerate"), sol.phase("brake")
    assert a.interpolate("u", [a.tf])[0] == pytest.approx(b.controls["u"][0], abs=1e-8)
    assert sol.final_time > 2.0 + 1e-5  # the jump is smoothed over one interval: slightly slower
    with pytest.raises(InputError, match="control u must be continuous"):
        m2 = Maneuver(DoubleIntegrator())
        m2.add_phase("one", duration=1.0, intervals=2).initial(x=0.0, v=0.0).final(u=1.0)
        m2.add_phase("two", duration=1.0, intervals=2).initial(u=-1.0)
        m2.minimize_time()
        m2.solve()


def test_initial_guess_from_simulation_and_linear_interpolation():
    m = Maneuver(DoubleIntegrator())
    ph = m.add_phase("move", duration=2.0, intervals=4, degree=2).initial(x=0.0, v=0.0)
    m.minimize_control_effort()
    options = {"hessian": "exact", "max_iterations": 10, "tolerance": 1e-8, "ipopt": {}, "expand": None}

    def guess():
        nlp = ManeuverNLP(m, {"move": ph.mesh}, options)
        M = nlp.layouts[0].tr.num_nodes
        return nlp.layouts[0].tr.nodes * 2.0, nlp.initial_guess()[: 2 * M].reshape((2, M), order="F")

    ph.guess(method="simulate", controls={"u": 1.0})  # x'' = 1 from rest: x = t^2/2, v = t
    t, X = guess()  # sampled from the simulation's 200 steps (linear between them)
    assert np.allclose(X[0], t**2 / 2, atol=1e-4) and np.allclose(X[1], t)
    ph.final(x=1.0)
    ph.guess(controls={"u": 1.0})  # "auto": the simulation, corrected linearly to the final x
    t, X = guess()
    assert np.allclose(X[0], t**2 / 2 + (1.0 - 2.0) * t / 2, atol=1e-4) and np.allclose(X[1], t)
    ph.guess(method="linear")  # between the boundary conditions; v is known only at the start
    t, X = guess()
    assert np.allclose(X[0], t / 2) and np.allclose(X[1], 0.0)


def test_guesses_from_a_simulation_result_and_a_previous_solution():
    m, ph = rest_to_rest()
    first = m.solve()
    sim = simulate(DoubleIntegrator(), 3.0, {"x": 0, "v": 0}, {"u": 0.2}, dt=0.01)
    ph.guess(trajectory=sim)
    assert m.solve().final_time == pytest.approx(2.0, abs=1e-6)
    warm = m.solve(guess=first)
    assert warm.final_time == pytest.approx(2.0, abs=1e-6)
    assert warm.iterations < first.iterations


def test_mesh_refinement_reduces_the_error_and_records_history():
    m = Maneuver(Brachistochrone())
    m.add_phase("slide", duration=(0.5, 10.0), intervals=3, degree=3).initial(x=0, y=0, v=0).final(
        x=10.0, y=5.0
    )
    m.minimize_time()
    events = []
    sol = m.solve(refine=True, tolerance=1e-6, max_refinements=4, callback=events.append)
    history = sol.mesh_history
    assert len(history) >= 2
    assert history[-1]["max_error"] < history[0]["max_error"]
    assert sol.mesh_converged and history[-1]["max_error"] <= 1e-6
    assert history[-1]["intervals"] >= history[0]["intervals"]
    assert history[-1]["nodes"] > history[0]["nodes"]
    assert [e["iteration"] for e in events if e["event"] == "mesh_iteration"] == list(range(len(history)))
    assert sol.to_dict()["mesh"]["history"] == history
    assert (
        abs(sol.final_time - cycloid_time(10.0, 5.0))
        < abs(history[0]["objective"] - cycloid_time(10.0, 5.0)) + 1e-9
    )


def test_an_interrupt_between_meshes_keeps_the_best_one_and_one_before_any_keeps_nothing():
    from ocp.maneuvers.mesh import SolveInterrupted

    def slide():
        m = Maneuver(Brachistochrone())
        m.add_phase("slide", duration=(0.5, 10.0), intervals=3, degree=3).initial(x=0, y=0, v=0).final(
            x=10.0, y=5.0
        )
        return m.minimize_time()

    def stop_at(k):
        def callback(event):
            if event["event"] == "mesh_iteration" and event["iteration"] == k:
                raise KeyboardInterrupt  # after mesh k was solved, before the next one

        return callback

    with pytest.raises(SolveInterrupted) as info:
        slide().solve(refine=True, tolerance=1e-9, max_refinements=4, callback=stop_at(1))
    kept = info.value.solution
    assert (
        info.value.kept.startswith("mesh iteration ")
        and "the most accurate successful mesh" in kept.refinement_note
    )
    assert kept.refinement_note.startswith("interrupted at mesh iteration 1; returning mesh iteration ")
    assert len(kept.mesh_history) == 2 and kept.resimulation is not None  # judged as any answer
    assert kept.final_time == pytest.approx(cycloid_time(10.0, 5.0), rel=1e-3)
    with pytest.raises(KeyboardInterrupt) as info:  # no mesh solved yet: nothing to keep
        slide().solve(refine=True, callback=lambda e: (_ for _ in ()).throw(KeyboardInterrupt()))
    assert not isinstance(info.value, SolveInterrupted)


# --- the solution object --------------------------------------------------------------------------
def test_solution_interpolation_dict_and_csv(tmp_path):
    m, _ = rest_to_rest(intervals=4, degree=4)
    sol = m.solve()
    p = sol.phases[0]
    assert np.allclose(p.interpolate("x", p.time), p.states["x"], atol=1e-12)  # Lagrange through the nodes
    assert sol.at(0.5)["energy"] == pytest.approx(0.5 * sol.at(0.5)["v"] ** 2)
    d = sol.to_dict()
    for key in (
        "success",
        "status",
        "objective",
        "final_time",
        "iterations",
        "solve_time_s",
        "mesh",
        "max_defect",
        "resimulation_max_error",
        "final_state",
        "final_controls",
    ):
        assert key in d
    assert set(d["mesh"]) >= {"intervals", "degree", "nodes", "history"}
    assert d["mesh"]["intervals"] == 4 and d["mesh"]["degree"] == 4 and d["mesh"]["nodes"] == 17
    assert set(d["resimulation_max_error"]) == {"x", "v"} and d["final_state"]["x"] == pytest.approx(1.0)
    json.dumps(d)
    path = sol.to_csv(tmp_path / "move.csv")
    rows = list(csv.reader(path.open()))
    assert rows[0][:4] == ["phase", "time [s]", "x [m]", "v [m/s]"] and len(rows) == 1 + 17
    assert "solved" in sol.report()


# --- the Beaver ------------------------------------------------------------------------------------
BEAVER_STATE = {
    "V": 45.0,
    "alpha": 0.12918523004861693,
    "beta": -0.06630287247506839,
    "theta": 0.10945781333249512,
    "h": 609.6,
}
BEAVER_CONTROLS = {
    "elevator": -0.024793283218577412,
    "aileron": 0.03881540990149861,
    "rudder": -0.047816052364643605,
    "flaps": 0.0,
    "rpm": 1800.0,
    "manifold_pressure": 20.0,
}


@pytest.fixture(scope="module")
def beaver_climb():
    model = ocp.load_model("beaver")
    trim = TrimPoint(model.states.to_dict(model.state_array(BEAVER_STATE)), dict(BEAVER_CONTROLS))
    m = Maneuver(model)
    climb = m.add_phase("climb", duration=10.0, intervals=12, start=trim)
    climb.final(h=615.0).bounds(flaps=(0.0, 0.0), rpm=(1800.0, 1800.0), V=(40.0, 50.0))
    m.minimize_control_effort(reference=BEAVER_CONTROLS)
    return m.solve()


def test_beaver_climb_resimulates_closely(beaver_climb):
    sol = beaver_climb
    assert sol.success
    assert sol.final_state()["h"] == pytest.approx(615.0, abs=1e-6)
    assert sol.states["V"][0] == 45.0 and sol.controls["elevator"][0] == pytest.approx(
        BEAVER_CONTROLS["elevator"]
    )
    err = sol.resimulation.max_error
    assert set(err) == set(sol.model.state_names)
    assert err["h"] < 0.05 and err["V"] < 0.02 and err["north"] < 0.05
    assert max(sol.resimulation.relative_error.values()) < 0.02
    # the check itself is independent: a plain simulation with the same controls agrees
    t_check = 4.0
    x_nodes = {n: sol.interpolate(n, [t_check])[0] for n in sol.model.state_names}
    assert x_nodes["h"] == pytest.approx(
        np.interp(t_check, sol.resimulation.time, sol.resimulation.states["h"]), abs=0.05
    )


def test_beaver_plots(beaver_climb, tmp_path):
    for method in ("plot", "plot_flight_path", "plot_constraints"):
        path = getattr(beaver_climb, method)(tmp_path / f"{method}.png")
        assert path.stat().st_size > 10_000


def test_flight_path_needs_position_states():
    m, _ = rest_to_rest(intervals=4)
    with pytest.raises(InputError, match="north/east/h or range/h"):
        m.solve().plot_flight_path("/tmp/never_written.png")


# --- scenarios as dicts -------------------------------------------------------------------------------
def test_maneuver_from_dict_with_units_and_objectives():
    table = {
        "mesh": {"intervals": 10},
        "phases": [
            {
                "name": "move",
                "duration": ["0.5s", "10s"],
                "initial": {"x": "0m", "v": 0},
                "final": {"x": "1m", "v": 0},
                "bounds": {"v": ["-inf", "0.5m/s"]},
            }
        ],
        "objective": [{"kind": "time"}],
        "solve": {"resimulate": False},
    }
    m = maneuver_from_dict(DoubleIntegrator(), table)
    sol = m.solve(**m.solve_options)
    assert sol.final_time == pytest.approx(2.5, abs=1e-5) and sol.resimulation is None


def test_toml_inf_is_an_open_side_as_the_text_inf():
    import tomllib

    from ocp.maneuvers.from_dict import _quantity

    table = tomllib.loads("a = [-inf, 3.0]\nb = inf")
    assert [_quantity(v, "m/s", "bounds.v") for v in table["a"]] == [-math.inf, 3.0]
    assert _quantity(table["b"], "m", "x") == _quantity("inf", "m", "x") == math.inf
    with pytest.raises(ocp.InputError, match="not a finite number"):
        _quantity(float("nan"), "m", "x")


def test_maneuver_from_dict_with_trim_points_and_guess():
    # minimum energy x'' = u from rest to rest over d = 1 m in T = 3 s: u = 2/3 - 4 t / 9,
    # int u^2 dt = 12 d^2 / T^3 = 4/9; the start point's control equals the optimum's u(0)
    points = {"start": TrimPoint({"x": 0.0, "v": 0.0}, {"u": 2 / 3}), "zero": TrimPoint({}, {"u": 0.0})}
    table = {
        "phases": [
            {
                "name": "move",
                "duration": "3s",
                "start": "start",
                "final": {"x": "1m", "v": 0},
                "guess": {"method": "linear", "controls": {"u": 0.0}},
            },
        ],
        "objective": {"kind": "control_effort", "reference": "zero"},
        "mesh": {"intervals": 8, "degree": 3},
    }
    m = maneuver_from_dict(DoubleIntegrator(), table, points)
    sol = m.solve(**m.solve_options)
    assert sol.objective == pytest.approx(4 / 9, rel=1e-8)
    assert np.allclose(sol.interpolate("u", [0.0, 1.5, 2.25]), [2 / 3, 0.0, -1 / 3], atol=1e-6)


@pytest.mark.parametrize(
    ("table", "error", "match"),
    [
        (
            {"phases": [{"duration": 1, "intervalz": 3}], "objective": "time"},
            ScenarioError,
            "'intervalz'.*allowed: name",
        ),
        ({"phases": [{"duration": 1}], "objective": "tim"}, UnknownNameError, "objective kind 'tim'"),
        ({"phases": [{"duration": 1, "final": {"xx": 1}}], "objective": "time"}, UnknownNameError, "'xx'"),
        ({"phase": [], "objective": "time"}, ScenarioError, "unknown key 'phase'.*phases"),
        (
            {"phases": [{"duration": 1, "start": "cruise"}], "objective": "time"},
            UnknownNameError,
            "trim point",
        ),
        ({"phases": [{"duration": "3deg"}], "objective": "time"}, InputError, "angle"),
        (
            {"phases": [{"duration": 1}], "objective": {"kind": "time", "name": "x"}},
            ScenarioError,
            "no key 'name'",
        ),
        ({"phases": [{"duration": 1}]}, ScenarioError, "objective"),
    ],
)
def test_maneuver_from_dict_rejects_bad_tables(table, error, match):
    with pytest.raises(error, match=match):
        maneuver_from_dict(DoubleIntegrator(), table)


def test_minimum_time_to_climb_matches_dymos():
    """Bryson's minimum time to climb as Dymos sets it up: its test asserts t_f = 321.0 s within 2 %
    and a final Mach number of 1 within 1 %."""
    model = ocp.load_model("f4_climb")
    deg = math.pi / 180
    m = Maneuver(model)
    climb = m.add_phase("climb", duration=(50.0, 400.0), duration_guess=350.0, intervals=20)
    climb.initial(range=0.0, h=100.0, V=135.964, gamma=0.0, mass=19030.468)
    climb.final(h=20000.0, mach=1.0, gamma=0.0)
    climb.bounds(range=(0, 1e6), h=(0, 20000), V=(10, None), gamma=(-1.5, 1.5), mass=(10, 1e5))
    climb.bounds(alpha=(-8 * deg, 8 * deg), mach=(0.1, 1.8))
    m.minimize_time()
    sol = m.solve()
    assert sol.final_time == pytest.approx(321.0, rel=0.02)
    assert sol.final_outputs()["mach"] == pytest.approx(1.0, rel=0.01)
    assert sol.final_state()["h"] == pytest.approx(20000.0)
    assert max(sol.resimulation.relative_error.values()) < 0.05
