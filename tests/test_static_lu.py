"""The written-out elimination of the generated trim's Newton steps (``ocp.steady.static_lu``)
against numpy's LAPACK solve: on random sparse systems, with the pivot order of another sample of
the same pattern, and on the F-16 and Beaver trim Jacobians away from the reference condition the
order was chosen at."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from jsbsim_checks import needs_jsbsim

import ocp
from ocp.steady import static_lu
from ocp.steady.static_lu import lu_solve, pivot_order, solve
from ocp.steady.symbolic_trim import guess_function, square_problem, step_function, trim_function


def _solver(pattern: np.ndarray, order):
    """``lu(a, b)``: the elimination in ``order`` of the matrix with the nonzeros of ``pattern``
    (structurally sparse: the other entries are no expressions at all) taken from ``a``."""
    rows, cols = (list(map(int, v)) for v in np.nonzero(pattern))
    sparsity = ca.Sparsity.triplet(*pattern.shape, rows, cols)
    assert sparsity.nnz() == int(np.count_nonzero(pattern)) < pattern.size
    a = ca.SX.sym("a", ca.Sparsity.dense(*pattern.shape))
    sparse = ca.SX(sparsity, a[sparsity.find()])  # column-major, as both index
    b = ca.SX.sym("b", pattern.shape[0])
    return ca.Function("lu", [a, b], [lu_solve(sparse, b, order)])


def test_pivot_order_is_complete_pivoting():
    a = np.array([[1.0, 0.0, 5.0], [0.0, 2.0, 0.0], [4.0, 0.0, 1.0]])
    # 5 first; then, of what is left after eliminating column 2 (4 - 4 / 5 in row 2, 2 in row 1),
    # row 2's 3.2 in column 0
    assert pivot_order(a) == ((0, 2), (2, 0), (1, 1))


@pytest.mark.parametrize(
    "matrix",
    [np.zeros((3, 3)), np.array([[1.0, 2.0], [2.0, 4.0]]), np.array([[1.0, math.nan], [0.0, 1.0]])],
    ids=["zero", "singular", "not finite"],
)
def test_no_order_for_an_unusable_sample(matrix):
    assert pivot_order(matrix) is None


def test_no_sample_falls_back_to_casadi_solve():
    a, b = ca.SX.sym("a", 2, 2), ca.SX.sym("b", 2)
    f = ca.Function("f", [a, b], [solve(a, b, [np.zeros((2, 2))])])  # no order from this sample
    m, r = np.array([[3.0, 1.0], [1.0, 2.0]]), np.array([1.0, -1.0])
    assert np.allclose(np.asarray(f(m, r)).ravel(), np.linalg.solve(m, r), rtol=1e-14)


def test_random_sparse_systems_solve_as_lapack_does():
    rng = np.random.default_rng(3)
    for _ in range(20):
        n = int(rng.integers(3, 14))
        pattern = (rng.random((n, n)) < 0.5).astype(float)
        np.fill_diagonal(pattern, 1.0)
        pattern[0, 1:] = 0.0  # at least one structural zero
        pattern[0, -1] = 1.0
        sample = pattern * rng.normal(size=(n, n)) + np.diag(3.0 + rng.random(n))
        order = pivot_order(sample)
        f = _solver(pattern, order)
        for _ in range(5):  # other values of the same pattern, solved in the sample's order
            m = pattern * rng.normal(size=(n, n)) + np.diag(3.0 + rng.random(n))
            b = rng.normal(size=n)
            x = np.asarray(f(m, b)).ravel()
            assert np.linalg.norm(m @ x - b) <= 1e-12 * (np.linalg.norm(m) * np.linalg.norm(x) + 1.0)


@pytest.mark.parametrize("straight", [False, True], ids=["coordinated", "straight"])
@pytest.mark.parametrize("name", ["f16", "beaver", pytest.param("jsbsim:c172x", marks=needs_jsbsim)])
def test_the_trim_steps_have_a_pivot_order(name, straight, monkeypatch):
    """Both steps (the generated trim's and the compiled Newton loop's) are eliminations in an
    order from a sample, not CasADi's QR; the c172x, without a reference speed, from a slower
    sample than 100 m/s (where its guess is at full throttle, the throttle column zero)."""
    used = []
    monkeypatch.setattr(static_lu, "lu_solve", lambda *a: used.append(a[2]) or lu_solve(*a))
    model = ocp.load_model(name)
    step_function(model, "step", straight)
    trim_function(model, "trim", straight)
    assert len(used) == 2 and used[0] == used[1]


@pytest.mark.parametrize("name", ["f16", "beaver"])
def test_trim_steps_match_lapack_across_the_envelope(name):
    model = ocp.load_model(name)
    problem, _, lbx, ubx = square_problem(model)
    free = lbx != ubx
    step = step_function(model, "step")
    generated = trim_function(model, "trim").find_function("trim_step")
    guess = guess_function(model, "guess")
    p = np.asarray(model.parameter_array(), dtype=float).ravel()
    pars = np.concatenate([p, [1.0]])
    V = model.reference_speed
    compared = 0
    for speed in (0.5 * V, 1.6 * V):
        for altitude, climb, turn in ((0.0, 0.0, 0.0), (4000.0, 0.1, 0.0), (1000.0, -0.05, 0.07)):
            condition = [speed, altitude, climb, turn, 0.4]
            z = np.asarray(guess(condition, p)).ravel()  # the condition's own V, h, heading, ...
            z[free] = np.clip(z[free], lbx[free], ubx[free])  # (the bounds are the reference's)
            z = z / problem.scale
            for _ in range(2):
                g, J = (np.asarray(v) for v in problem.newton_function(z, pars))
                if not np.all(np.isfinite(J)):
                    break
                expected = np.linalg.solve(J[:, free], -g.ravel())
                dz = np.asarray(step(z, pars)[1]).ravel()
                assert np.allclose(dz, expected, rtol=1e-9, atol=1e-12 * np.max(np.abs(expected)))
                # the generated trim's step: the free unknowns, the condition and p its inputs
                z_next = np.asarray(generated(z[free], np.concatenate([condition, p]))).ravel()
                assert np.allclose(
                    z_next - z[free], expected, rtol=1e-9, atol=1e-12 * np.max(np.abs(expected))
                )
                compared += 1
                z[free] += dz
    assert compared >= 10
