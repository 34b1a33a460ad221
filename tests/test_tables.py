"""The table interpolation of ocp.physics.tables against independent computations.

Piecewise-linear lookups are checked against numpy.interp inside the grid and against a hand-written
end-segment extrapolation (and bilinear formula) outside it; the cubic splines against SciPy's
CubicSpline (natural end conditions) and Akima1DInterpolator, with the linear continuation beyond the
end breakpoints written out by hand. Points are random, on non-uniform grids, partly outside the grid.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from ocp.core.errors import ModelError
from ocp.physics.tables import (
    Axis,
    PiecewiseCubic,
    TensorSpline,
    akima_coefficients,
    lookup1,
    lookup2,
    odd_extension,
)

GRID_X = np.array([-10.0, -5.0, 0.0, 5.0, 12.0, 20.0, 30.0, 45.0])
GRID_Y = np.array([-24.0, -12.0, 0.0, 12.0, 25.0])


@pytest.fixture(scope="module")
def rng():
    return np.random.default_rng(20240611)


def sx_function(builder, n_args: int) -> ca.Function:
    """builder(*symbols) as an SXFunction of scalars (the interpolants must stay pure SX)."""
    symbols = [ca.SX.sym(f"a{i}") for i in range(n_args)]
    return ca.Function("table", symbols, [builder(*symbols)])


def evaluate(fn: ca.Function, *columns) -> np.ndarray:
    return np.array([float(fn(*point)) for point in zip(*columns, strict=True)])


def points(rng, grid, n: int, margin: float = 0.3) -> np.ndarray:
    """Random points over the grid widened by ``margin`` of its span each side, plus the breakpoints."""
    span = grid[-1] - grid[0]
    inside_and_out = rng.uniform(grid[0] - margin * span, grid[-1] + margin * span, n)
    return np.concatenate([inside_and_out, grid])


def linear_reference(x: np.ndarray, grid: np.ndarray, values: np.ndarray) -> np.ndarray:
    """numpy.interp inside the grid, the end segments' lines outside it."""
    out = np.interp(x, grid, values)
    below, above = x < grid[0], x > grid[-1]
    slope_lo = (values[1] - values[0]) / (grid[1] - grid[0])
    slope_hi = (values[-1] - values[-2]) / (grid[-1] - grid[-2])
    out[below] = values[0] + slope_lo * (x[below] - grid[0])
    out[above] = values[-1] + slope_hi * (x[above] - grid[-1])
    return out


def bilinear_reference(x: float, y: float, gx, gy, data) -> float:
    """The bilinear formula on the cell holding (x, y); the end cells extended beyond the grid.
    ``data[i][j]`` lies at (gx[j], gy[i])."""
    j = int(np.clip(np.searchsorted(gx, x) - 1, 0, len(gx) - 2))
    i = int(np.clip(np.searchsorted(gy, y) - 1, 0, len(gy) - 2))
    s = (x - gx[j]) / (gx[j + 1] - gx[j])
    t = (y - gy[i]) / (gy[i + 1] - gy[i])
    return (
        (1 - s) * (1 - t) * data[i][j]
        + s * (1 - t) * data[i][j + 1]
        + (1 - s) * t * data[i + 1][j]
        + s * t * data[i + 1][j + 1]
    )


def continued_linearly(x, grid, inside, end_values, end_slopes) -> np.ndarray:
    """``inside(x)`` within the grid, the tangent lines at the end breakpoints outside it."""
    x = np.asarray(x, dtype=float)
    out = inside(np.clip(x, grid[0], grid[-1]))
    below, above = x < grid[0], x > grid[-1]
    out[below] = end_values[0] + end_slopes[0] * (x[below] - grid[0])
    out[above] = end_values[1] + end_slopes[1] * (x[above] - grid[-1])
    return out


# --- piecewise-linear (hinge basis) ----------------------------------------------------------------
def test_linear_1d_matches_numpy_interp_and_extrapolates_the_end_segments(rng):
    values = rng.normal(size=GRID_X.size)
    axis = Axis(GRID_X, "linear")
    fn = sx_function(lambda x: lookup1(axis.basis(x), values), 1)
    x = points(rng, GRID_X, 200)
    np.testing.assert_allclose(evaluate(fn, x), linear_reference(x, GRID_X, values), rtol=1e-13, atol=1e-13)


def test_linear_1d_accepts_plain_numbers(rng):
    values = rng.normal(size=GRID_X.size)
    axis = Axis(GRID_X, "linear")
    for x in (-17.0, -10.0, 3.3, 45.0, 60.0):
        expected = linear_reference(np.array([x]), GRID_X, values)[0]
        assert float(lookup1(axis.basis(x), values)) == pytest.approx(expected, rel=1e-13, abs=1e-13)


def test_linear_2d_matches_the_bilinear_formula_inside_and_outside(rng):
    data = rng.normal(size=(GRID_Y.size, GRID_X.size))
    data[1, 3] = 0.0  # zero entries are skipped in the expression; the value must not change
    ax, ay = Axis(GRID_X, "linear"), Axis(GRID_Y, "linear")
    fn = sx_function(lambda x, y: lookup2(ax.basis(x), ay.basis(y), data), 2)
    x, y = points(rng, GRID_X, 150), rng.uniform(-40.0, 40.0, 150 + GRID_X.size)
    expected = [bilinear_reference(a, b, GRID_X, GRID_Y, data) for a, b in zip(x, y, strict=True)]
    np.testing.assert_allclose(evaluate(fn, x, y), expected, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("kind", ["linear", "spline"])
def test_a_symbolic_lookup_is_the_sum_of_its_terms_to_the_bit(rng, kind):
    """SX lookups are built as sparse products: at any point exactly the sum of the terms
    ``value * basis`` with zero entries (and a zero row) left out, built term by term."""
    data = rng.normal(size=(GRID_Y.size, GRID_X.size))
    data[1, 3] = 0.0
    data[2, :] = 0.0
    ax, ay = Axis(GRID_X, kind), Axis(GRID_Y, kind)

    def terms1(basis, values):
        return sum(v * b for v, b in zip(values, basis, strict=True) if v != 0.0)

    def terms2(bx, by):
        return sum(b * terms1(bx, row) for b, row in zip(by, data, strict=True) if any(row != 0.0))

    got = sx_function(
        lambda x, y: ca.vertcat(lookup2(ax.basis(x), ay.basis(y), data), lookup1(ax.basis(x), data[0])), 2
    )
    want = sx_function(
        lambda x, y: ca.vertcat(terms2(ax.basis(x), ay.basis(y)), terms1(ax.basis(x), data[0])), 2
    )
    for x, y in zip(points(rng, GRID_X, 40), rng.uniform(-40.0, 40.0, 40 + GRID_X.size), strict=True):
        assert np.array_equal(np.asarray(got(x, y)), np.asarray(want(x, y)))


def test_a_lookup_of_a_vector_argument_is_entry_by_entry_and_a_zero_table_is_zero(rng):
    values = rng.normal(size=GRID_X.size)
    axis = Axis(GRID_X, "linear")
    x = ca.SX.sym("x", 3)
    f = ca.Function("f", [x], [lookup1(axis.basis(x), values)])
    points = np.array([-12.0, 3.3, 40.0])
    expected = [float(lookup1(axis.basis(float(p)), values)) for p in points]
    np.testing.assert_allclose(np.asarray(f(points)).ravel(), expected, rtol=1e-13, atol=1e-13)
    y = ca.SX.sym("y")
    assert lookup1(axis.basis(y), np.zeros(GRID_X.size)) == 0
    assert lookup2(axis.basis(y), Axis(GRID_Y).basis(y), np.zeros((GRID_Y.size, GRID_X.size))) == 0
    with pytest.raises(ValueError):
        lookup1(axis.basis(y), values[:-1])


def test_linear_slope_on_a_breakpoint_is_the_mean_of_the_two_segments(rng):
    values = rng.normal(size=GRID_X.size)
    axis = Axis(GRID_X, "linear")
    x = ca.SX.sym("x")
    slope = ca.Function("slope", [x], [ca.jacobian(lookup1(axis.basis(x), values), x)])
    k = 3
    left = (values[k] - values[k - 1]) / (GRID_X[k] - GRID_X[k - 1])
    right = (values[k + 1] - values[k]) / (GRID_X[k + 1] - GRID_X[k])
    assert float(slope(GRID_X[k])) == pytest.approx(0.5 * (left + right), rel=1e-13)
    assert float(slope(GRID_X[k] + 0.1)) == pytest.approx(right, rel=1e-13)


def test_odd_extension_is_sign_times_the_table_over_the_magnitude(rng):
    grid_abs = [0.0, 5.0, 10.0, 20.0, 30.0]
    rows = [[0.0, 0.0, 0.0]] + [list(rng.normal(size=3)) for _ in grid_abs[1:]]
    grid, signed = odd_extension(grid_abs, rows)
    assert grid == [-30.0, -20.0, -10.0, -5.0, 0.0, 5.0, 10.0, 20.0, 30.0]
    column = 1
    axis = Axis(grid, "linear")
    fn = sx_function(lambda b: lookup1(axis.basis(b), [row[column] for row in signed]), 1)
    beta = rng.uniform(-40.0, 40.0, 100)
    magnitude = linear_reference(np.abs(beta), np.array(grid_abs), np.array([r[column] for r in rows]))
    np.testing.assert_allclose(evaluate(fn, beta), np.sign(beta) * magnitude, rtol=1e-12, atol=1e-13)


def test_odd_extension_needs_a_zero_row_at_zero():
    with pytest.raises(ValueError, match="zero row"):
        odd_extension([0.0, 5.0], [[0.1, 0.0], [1.0, 2.0]])
    with pytest.raises(ValueError, match="zero row"):
        odd_extension([1.0, 5.0], [[0.0, 0.0], [1.0, 2.0]])


def test_unknown_axis_kind_is_refused():
    with pytest.raises(ModelError, match="kind"):
        Axis(GRID_X, "akima")


# --- natural cubic splines ------------------------------------------------------------------------
def test_spline_axis_is_the_natural_cubic_spline_continued_linearly(rng):
    interpolate = pytest.importorskip("scipy.interpolate")
    values = rng.normal(size=GRID_X.size)
    axis = Axis(GRID_X, "spline")
    fn = sx_function(lambda x: lookup1(axis.basis(x), values), 1)
    spline = interpolate.CubicSpline(GRID_X, values, bc_type="natural")
    slopes = spline(GRID_X[[0, -1]], 1)
    x = points(rng, GRID_X, 200)
    expected = continued_linearly(x, GRID_X, spline, values[[0, -1]], slopes)
    np.testing.assert_allclose(evaluate(fn, x), expected, rtol=1e-10, atol=1e-11)


def test_spline_2d_is_the_tensor_product_of_natural_splines(rng):
    interpolate = pytest.importorskip("scipy.interpolate")
    data = rng.normal(size=(GRID_Y.size, GRID_X.size))
    ax, ay = Axis(GRID_X, "spline"), Axis(GRID_Y, "spline")
    fn = sx_function(lambda x, y: lookup2(ax.basis(x), ay.basis(y), data), 2)
    x = rng.uniform(GRID_X[0], GRID_X[-1], 60)
    y = rng.uniform(GRID_Y[0], GRID_Y[-1], 60)
    along_x = interpolate.CubicSpline(GRID_X, data, axis=1, bc_type="natural")
    expected = [
        interpolate.CubicSpline(GRID_Y, along_x(a), bc_type="natural")(b) for a, b in zip(x, y, strict=True)
    ]
    np.testing.assert_allclose(evaluate(fn, x, y), expected, rtol=1e-10, atol=1e-11)


def test_tensor_spline_matches_scipy_inside_and_continues_the_end_cubics(rng):
    interpolate = pytest.importorskip("scipy.interpolate")
    hx = np.array([0.0, 5000.0, 10000.0, 20000.0, 30000.0, 45000.0])
    my = np.array([0.0, 0.2, 0.5, 0.9, 1.2, 1.8])
    values = rng.normal(size=(hx.size, my.size))
    spline = TensorSpline(hx, my, values)
    fn = sx_function(spline, 2)
    x = points(rng, hx, 80, margin=0.2)
    y = rng.uniform(-0.3, 2.2, x.size)
    # CubicSpline(extrapolate=True) continues the end cubics, as the truncated-power basis does
    along_x = interpolate.CubicSpline(hx, values, axis=0, bc_type="natural")
    expected = [
        interpolate.CubicSpline(my, along_x(a), bc_type="natural")(b) for a, b in zip(x, y, strict=True)
    ]
    np.testing.assert_allclose(evaluate(fn, x, y), expected, rtol=1e-9, atol=1e-9)


def test_tensor_spline_refuses_a_table_of_the_wrong_shape():
    with pytest.raises(ModelError, match="shape"):
        TensorSpline([0.0, 1.0, 2.0], [0.0, 1.0], np.zeros((2, 3)))


# --- Akima spline -----------------------------------------------------------------------------------
def test_akima_matches_scipy_inside_and_continues_linearly(rng):
    interpolate = pytest.importorskip("scipy.interpolate")
    values = {"a": rng.normal(size=GRID_X.size), "b": np.cumsum(rng.uniform(0.1, 1.0, GRID_X.size))}
    table = PiecewiseCubic(GRID_X, {k: akima_coefficients(GRID_X, v) for k, v in values.items()})
    x = points(rng, GRID_X, 200)
    for name, y in values.items():
        fn = sx_function(lambda s, name=name: table(s)[name], 1)
        akima = interpolate.Akima1DInterpolator(GRID_X, y)
        expected = continued_linearly(x, GRID_X, akima, y[[0, -1]], akima(GRID_X[[0, -1]], 1))
        np.testing.assert_allclose(evaluate(fn, x), expected, rtol=1e-11, atol=1e-11, err_msg=name)


def test_akima_window_keeps_the_values_inside_it(rng):
    grid = np.linspace(0.0, 100.0, 21)
    y = np.sin(grid / 15.0)
    full = PiecewiseCubic(grid, {"y": akima_coefficients(grid, y)})
    window = full.window(20.0, 60.0)
    assert window.x[0] == 20.0 and window.x[-1] == 60.0
    f_full = sx_function(lambda s: full(s)["y"], 1)
    f_window = sx_function(lambda s: window(s)["y"], 1)
    # inside the window and within the interval adjacent to each end, the cubics are the same
    x = rng.uniform(15.0, 65.0, 100)
    np.testing.assert_allclose(evaluate(f_window, x), evaluate(f_full, x), rtol=1e-13, atol=1e-14)
