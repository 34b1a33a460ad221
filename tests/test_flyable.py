"""Flyable answers: rate limits that hold between the nodes, a chattering measure, the control-rate
regularization with its effect reported, and controls continuous across phases."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_maneuver import DoubleIntegrator

from ocp.core.errors import InputError, ScenarioError
from ocp.maneuvers.collocation import bernstein_derivative_matrix, lgr_points
from ocp.maneuvers.from_dict import maneuver_from_dict
from ocp.maneuvers.problem import Maneuver
from ocp.maneuvers.smoothness import CHATTER_RATIO


@pytest.mark.parametrize("degree", [2, 3, 4, 6])
def test_bernstein_coefficients_bound_the_derivative_everywhere(degree):
    """Convex hull: the derivative of the polynomial through the nodes lies within its Bernstein
    coefficients on all of [0, 1], and they equal its end values (exact bound for degree 3)."""
    tau, _ = lgr_points(degree)
    W = bernstein_derivative_matrix(tau)
    rng = np.random.default_rng(degree)
    t = np.linspace(0.0, 1.0, 4001)
    for _ in range(20):
        u = rng.normal(size=degree)
        derivative = np.polyval(np.polyder(np.polyfit(tau, u, degree - 1)), t)
        b = W @ u
        assert derivative.min() >= b.min() - 1e-9 and derivative.max() <= b.max() + 1e-9
        assert b[0] == pytest.approx(derivative[0], abs=1e-9) and b[-1] == pytest.approx(
            derivative[-1], abs=1e-9
        )
        if degree == 3:
            assert max(abs(b.max() - derivative.max()), abs(b.min() - derivative.min())) < 1e-9


def _rest_to_rest(rate=4.0, weight=None, intervals=12):
    m = Maneuver(DoubleIntegrator())
    ph = m.add_phase("move", duration=(0.5, 10.0), intervals=intervals)
    ph.initial(x=0.0, v=0.0).final(x=1.0, v=0.0)
    ph.rate_limits(u=rate)
    m.minimize_time()
    if weight is not None:
        m.regularization = weight
    return m


@pytest.fixture(scope="module")
def limited():
    return _rest_to_rest().solve()


def test_rate_limits_hold_on_a_dense_grid(limited):
    check = limited.rate_check()
    assert [c["control"] for c in check] == ["u"]
    assert check[0]["holds"] and check[0]["worst_violation"] <= 1e-6
    assert check[0]["min_rate"] == pytest.approx(-4.0, rel=1e-6)  # the limit binds as u swings from +1 to -1
    # independent: central differences of the solved polynomial inside every interval
    ph = limited.phases[0]
    tr = ph.transcription
    s = np.concatenate(
        [tr.starts[k] + tr.fractions[k] * np.linspace(0.01, 0.99, 50) for k in range(tr.intervals)]
    )
    t = ph.t0 + ph.duration * s
    h = 1e-7
    rate = (ph.interpolate("u", t + h) - ph.interpolate("u", t - h)) / (2 * h)
    assert np.max(np.abs(rate)) <= 4.0 * (1 + 1e-5)


def test_the_rate_check_finds_a_violation(limited):
    """The same answer against a tighter limit than it was solved for fails the check."""
    limited.rate_limits = {"move": {"u": (-3.0, 3.0)}}
    try:
        check = limited.rate_check()[0]
    finally:
        limited.rate_limits = {"move": {"u": (-4.0, 4.0)}}
    assert not check["holds"] and check["worst_violation"] == pytest.approx(1 / 3, rel=1e-3)


def test_chattering_measure_flags_a_zig_zag(limited):
    smooth = limited.chattering()["u"]
    assert smooth["ratio"] < CHATTER_RATIO and not smooth["chattering"]
    ph = limited.phases[0]
    saved = ph.U.copy()
    ph.U = saved + 0.3 * (-1.0) ** np.arange(saved.shape[1])  # node-to-node zig-zag
    try:
        zigzag = limited.chattering()["u"]
    finally:
        ph.U = saved
    assert zigzag["chattering"] and zigzag["ratio"] > CHATTER_RATIO
    assert zigzag["largest_jump"] > smooth["largest_jump"] + 0.5


def test_a_quick_smooth_swing_is_not_chattering():
    """A control that swings fast but smoothly (a sine of three mesh intervals' period on a mesh of
    40, as a roll reversal's aileron) keeps its variation under the two-node average: not
    chattering; a node-to-node zig-zag on the same mesh is."""
    solution = _rest_to_rest(intervals=40).solve()
    ph = solution.phases[0]
    tr = ph.transcription
    saved = ph.U.copy()
    s = np.asarray(tr.control_nodes, dtype=float)
    try:
        ph.U = 0.8 * np.sin(2 * np.pi * s * tr.intervals / 3)[None, :]
        swing = solution.chattering()["u"]
        ph.U = saved + 0.05 * (-1.0) ** np.arange(saved.shape[1])
        zigzag = solution.chattering()["u"]
    finally:
        ph.U = saved
    assert not swing["chattering"] and swing["ratio"] < 1.3, swing
    assert zigzag["chattering"], zigzag


def test_a_ripple_too_small_to_matter_is_not_chattering():
    """A node-to-node zig-zag of 1e-5 (as an interior-point solver leaves on a lever held at its
    stop) has a ratio well above the threshold but moves the control by far less than a hundredth
    of its nominal magnitude over the whole maneuver: not chattering."""
    solution = _rest_to_rest(intervals=40).solve()
    ph = solution.phases[0]
    saved = ph.U.copy()
    try:
        ph.U = np.full_like(saved, 0.5) + 1e-5 * (-1.0) ** np.arange(saved.shape[1])
        ripple = solution.chattering()["u"]
    finally:
        ph.U = saved
    assert ripple["ratio"] > CHATTER_RATIO and not ripple["chattering"], ripple


def test_regularization_is_small_reported_and_can_be_turned_off(limited):
    plain = _rest_to_rest(weight=0.0).solve()
    assert plain.regularization == 0.0 and plain.regularization_weight == 0.0
    assert limited.regularization_weight == pytest.approx(1e-4)
    assert 0 < limited.regularization < 1e-3 * limited.objective
    # it changes the optimum of this problem by less than its own size
    assert abs(limited.objective - plain.objective) <= limited.regularization + 1e-9
    d = limited.to_dict(series=False)
    assert d["regularization"] == limited.regularization and d["rate_check"][0]["holds"]
    assert "rate regularization" in limited.report() and "rate limits on a dense grid" in limited.report()
    with pytest.raises(ScenarioError, match="regularization"):
        maneuver_from_dict(DoubleIntegrator(), {**_TOML, "solve": {"regularization": -1}})


_TOML = {
    "objective": "time",
    "phases": [
        {"name": "a", "duration": [0.1, 5], "intervals": 4, "initial": {"x": 0, "v": 0}, "final": {"x": 0.5}},
        {"name": "b", "duration": [0.1, 5], "intervals": 4, "final": {"x": 1, "v": 0}},
    ],
}


def test_link_controls_in_a_scenario_table():
    linked = maneuver_from_dict(DoubleIntegrator(), _TOML)
    assert linked.phases[1].link_controls == ["u"]
    free = maneuver_from_dict(
        DoubleIntegrator(),
        {**_TOML, "phases": [_TOML["phases"][0], {**_TOML["phases"][1], "link_controls": "none"}]},
    )
    assert free.phases[1].link_controls == []
    sol_linked, sol_free = linked.solve(), free.solve()
    a = sol_linked.phases[0]
    assert a.interpolate("u", [a.tf])[0] == pytest.approx(sol_linked.phases[1].controls["u"][0], abs=1e-8)
    assert sol_free.final_time == pytest.approx(2.0, abs=1e-6)
    assert sol_linked.final_time > sol_free.final_time
    with pytest.raises(ScenarioError, match="link_controls"):
        maneuver_from_dict(
            DoubleIntegrator(),
            {**_TOML, "phases": [_TOML["phases"][0], {**_TOML["phases"][1], "link_controls": 3}]},
        )
    with pytest.raises(InputError, match="unknown control"):
        Maneuver(DoubleIntegrator()).add_phase("p", duration=1.0, link_controls=["rudder"])


def test_rate_limited_controls_are_linked_even_when_not_asked():
    m = Maneuver(DoubleIntegrator())
    m.add_phase("a", duration=(0.1, 5), intervals=4).initial(x=0.0, v=0.0).final(x=0.5).rate_limits(u=5.0)
    m.add_phase("b", duration=(0.1, 5), intervals=4, link_controls="none").final(x=1.0, v=0.0)
    m.minimize_time()
    sol = m.solve()
    a, b = sol.phases
    assert a.interpolate("u", [a.tf])[0] == pytest.approx(b.controls["u"][0], abs=1e-8)
    assert math.isfinite(sol.objective)


def test_replan_passes_on_every_solve_option():
    import inspect

    from ocp.maneuvers.replan import SOLVE_OPTIONS

    names = [n for n in inspect.signature(Maneuver.solve).parameters if n not in ("self", "warm_start")]
    assert list(SOLVE_OPTIONS) == names


def test_replan_warm_starts_and_matches_a_cold_solve():
    """A perturbed initial state: the warm re-plan reuses the NLP, needs fewer iterations than a
    cold solve of the same problem and finds the same optimum."""
    m = _rest_to_rest()
    first = m.solve()
    replanned = first.replan(initial={"x": 0.05, "v": 0.1})
    assert replanned.success and replanned._nlp is first._nlp  # nothing rebuilt
    cold = _rest_to_rest()
    cold.phases[0].initial(x=0.05, v=0.1)
    reference = cold.solve()
    assert replanned.objective == pytest.approx(reference.objective, abs=1e-7)
    assert replanned.iterations < reference.iterations
    assert replanned.phases[0].states["x"][0] == pytest.approx(0.05)
    shifted = replanned.replan(shift=0.3)  # receding horizon: from its own state 0.3 s in
    assert shifted.success
    assert shifted.phases[0].states["x"][0] == pytest.approx(replanned.at(0.3)["x"], abs=1e-9)
    # a solution of another problem is a primal guess, not a warm start
    other = _rest_to_rest(rate=5.0)
    guessed = other.solve(warm_start=first)
    assert guessed.success and guessed._nlp is not first._nlp
    with pytest.raises(InputError, match="shift must lie inside"):
        first.replan(shift=100.0)
    with pytest.raises(InputError, match="give initial"):
        first.replan()
    with pytest.raises(InputError, match="warm_start must be a ManeuverSolution"):
        m.solve(warm_start=3)
