"""The written-out elimination of the generated trim's Newton steps (``ocp.steady.static_lu``)
against numpy's LAPACK solve: on random sparse systems, with the pivot order of another sample of
the same pattern, and on the F-16 and Beaver trim Jacobians away from the reference condition the
order was chosen at."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

import ocp
from ocp.steady.static_lu import lu_solve, pivot_order, solve
from ocp.steady.symbolic_trim import guess_function, square_problem, step_function


def _solver(pattern: np.ndarray, order):
    a = ca.SX.sym("a", ca.Sparsity.dense(*pattern.shape))
    sparse = ca.SX(ca.DM(pattern != 0).sparsity(), 0)
    for i, j in zip(*np.nonzero(pattern), strict=True):
        sparse[int(i), int(j)] = a[int(i), int(j)]
    b = ca.SX.sym("b", pattern.shape[0])
    return ca.Function("lu", [a, b], [lu_solve(sparse, b, order)])


def test_pivot_order_is_complete_pivoting():
    a = np.array([[1.0, 0.0, 5.0], [0.0, 2.0, 0.0], [4.0, 0.0, 1.0]])
    order = pivot_order(a)
    assert order[0] == (0, 2)  # the largest entry first
    assert sorted(r for r, _ in order) == [0, 1, 2] and sorted(c for _, c in order) == [0, 1, 2]


@pytest.mark.parametrize(
    "matrix",
    [np.zeros((3, 3)), np.array([[1.0, 2.0], [2.0, 4.0]]), np.array([[1.0, math.nan], [0.0, 1.0]])],
    ids=["zero", "singular", "not finite"],
)
def test_no_order_for_an_unusable_sample(matrix):
    assert pivot_order(matrix) is None


def test_no_sample_falls_back_to_casadi_solve():
    a, b = ca.SX.sym("a", 2, 2), ca.SX.sym("b", 2)
    f = ca.Function("f", [a, b], [solve(a, b, None)])
    m, r = np.array([[3.0, 1.0], [1.0, 2.0]]), np.array([1.0, -1.0])
    assert np.allclose(np.asarray(f(m, r)).ravel(), np.linalg.solve(m, r), rtol=1e-14)


def test_random_sparse_systems_solve_as_lapack_does():
    rng = np.random.default_rng(3)
    for _ in range(20):
        n = int(rng.integers(2, 14))
        pattern = (rng.random((n, n)) < 0.5).astype(float)
        np.fill_diagonal(pattern, 1.0)
        sample = pattern * rng.normal(size=(n, n)) + np.diag(3.0 + rng.random(n))
        order = pivot_order(sample)
        f = _solver(pattern, order)
        for _ in range(5):  # other values of the same pattern, solved in the sample's order
            m = pattern * rng.normal(size=(n, n)) + np.diag(3.0 + rng.random(n))
            b = rng.normal(size=n)
            x = np.asarray(f(m, b)).ravel()
            assert np.linalg.norm(m @ x - b) <= 1e-12 * (np.linalg.norm(m) * np.linalg.norm(x) + 1.0)


@pytest.mark.parametrize("name", ["f16", "beaver"])
def test_trim_steps_match_lapack_across_the_envelope(name):
    model = ocp.load_model(name)
    problem, _, lbx, ubx = square_problem(model)
    free = lbx != ubx
    step = step_function(model, "step")
    guess = guess_function(model, "guess")
    p = np.asarray(model.parameter_array(), dtype=float).ravel()
    pars = np.concatenate([p, [1.0]])
    V = model.reference_speed
    compared = 0
    for speed in (0.5 * V, 1.6 * V):
        for altitude, climb, turn in ((0.0, 0.0, 0.0), (4000.0, 0.1, 0.0), (1000.0, -0.05, 0.07)):
            condition = [speed, altitude, climb, turn, 0.4]
            z = np.clip(np.asarray(guess(condition, p)).ravel(), lbx, ubx) / problem.scale
            for _ in range(2):
                g, J = (np.asarray(v) for v in problem.newton_function(z, pars))
                if not np.all(np.isfinite(J)):
                    break
                expected = np.linalg.solve(J[:, free], -g.ravel())
                dz = np.asarray(step(z, pars)[1]).ravel()
                assert np.allclose(dz, expected, rtol=1e-9, atol=1e-12 * np.max(np.abs(expected)))
                compared += 1
                z[free] += dz
    assert compared >= 10
