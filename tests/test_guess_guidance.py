"""The guidance-law guess (ocp.maneuvers.guess_guidance): an unstable model that the open-loop
simulation loses is guessed by a simulation under LQR feedback toward the final conditions, and
the Riccati solution is checked against its equation."""

from __future__ import annotations

import logging

import casadi as ca
import numpy as np
import pytest

from ocp.core.model import Model
from ocp.core.variables import Schema, Variable
from ocp.maneuvers.guess_guidance import lqr_gain, riccati
from ocp.maneuvers.nlp import ManeuverNLP
from ocp.maneuvers.problem import Maneuver


class InvertedPendulum(Model):
    """x'' = x + u (linearized inverted pendulum), |u| <= 3: open loop, x grows as cosh(t)."""

    name = "inverted_pendulum"

    def parameter_schema_base(self):
        return Schema("parameter", ())

    @property
    def states(self):
        return Schema("state", (Variable("x", "m", lower=-1.0, upper=1.0, nominal=1.0),
                                Variable("v", "m/s", lower=-3.0, upper=3.0, nominal=1.0)))  # fmt: skip

    @property
    def controls(self):
        return Schema("control", (Variable("u", "m/s^2", lower=-3.0, upper=3.0, nominal=1.0),))

    @property
    def model_outputs(self):
        return Schema("output", ())

    def build(self, x, u, p):
        return ca.vertcat(x[1], x[0] + u[0]), {}


def test_lqr_gain_solves_the_riccati_equation():
    rng = np.random.default_rng(2)
    A, B = rng.normal(size=(4, 4)), rng.normal(size=(4, 2))
    Q, R = np.diag([1.0, 2.0, 3.0, 4.0]), np.diag([0.5, 2.0])
    P = riccati(A, B, Q, R)
    residual = A.T @ P + P @ A - P @ B @ np.linalg.solve(R, B.T) @ P + Q
    assert np.max(np.abs(residual)) < 1e-9 * np.max(np.abs(P))
    assert np.all(np.linalg.eigvalsh(P) > 0)  # stabilizing: positive definite
    K = lqr_gain(A, B, Q, R)
    assert np.all(np.linalg.eigvals(A - B @ K).real < 0)  # the closed loop is stable
    assert lqr_gain(np.eye(2), np.zeros((2, 1)), np.eye(2), np.eye(1)) is None  # unstabilizable


def test_an_unstable_model_gets_a_guided_guess(caplog):
    m = Maneuver(InvertedPendulum())
    ph = m.add_phase("recover", duration=6.0, intervals=12)
    ph.initial(x=0.3, v=0.0, u=0.0).final(x=0.0, v=0.0)
    m.minimize_control_effort()
    nlp = ManeuverNLP(m, {"recover": ph.mesh}, {"hessian": "exact", "max_iterations": 100,
                      "tolerance": 1e-8, "ipopt": {}, "expand": None})  # fmt: skip
    with caplog.at_level(logging.INFO, logger="ocp.maneuvers"):
        w = nlp.initial_guess()
    assert "guidance law" in caplog.text  # open loop, x = 0.3 cosh(t) leaves |x| <= 1 at 2 s
    M = nlp.layouts[0].tr.num_nodes
    X = w[: 2 * M].reshape((2, M), order="F")
    assert np.all(np.abs(X[0]) <= 1.0) and X[0, 0] == pytest.approx(0.3) and abs(X[0, -1]) < 1e-9
    # the guess is a flown trajectory: its velocity is the derivative of its position
    t = nlp.layouts[0].tr.nodes * 6.0
    assert np.max(np.abs(np.gradient(X[0], t) - X[1])) < 0.15
    solution = m.solve()
    assert solution.success and abs(solution.final_state()["x"]) < 1e-8
