"""Indexed table lookups (MX) against the hinge sums (SX) they replace in generated C: the same
values and the same derivatives everywhere, also exactly on the breakpoints (where the slope is the
mean of the two adjacent ones) and outside the grid; and the F-16's generated form against its own
Functions."""

from __future__ import annotations

import contextlib

import casadi as ca
import numpy as np
import pytest

import ocp
from ocp.core.generated_form import generated_form
from ocp.physics.table_index import IndexedAxis, values_only
from ocp.physics.tables import Axis, lookup1, lookup2

GRIDS = {
    "uniform": np.arange(-10.0, 50.0, 5.0),
    "uniform, fractional": np.array([0.0, 0.2, 0.4, 0.6, 0.8, 1.0]),
    "non-uniform": np.array([-30.0, -20.0, -12.5, -10.0, 0.0, 4.0, 15.0, 30.0]),
    "two points": np.array([1.0, 3.0]),
}


def _points(grid: np.ndarray, rng) -> np.ndarray:
    """Every breakpoint exactly, random points inside, and points beyond both ends."""
    span = grid[-1] - grid[0]
    inside = rng.uniform(grid[0], grid[-1], 40)
    outside = np.array([grid[0] - 0.3 * span, grid[0] - 1e-3, grid[-1] + 1e-3, grid[-1] + 0.4 * span])
    return np.concatenate([grid, inside, outside])


def _pair_1d(grid, values):
    """(value, derivative) Functions of the SX hinge form and of the MX indexed form."""
    axis = Axis(grid)
    out = []
    for sym in (ca.SX, ca.MX):
        x = sym.sym("x")
        y = lookup1(axis.basis(x), values)
        out.append(ca.Function("f", [x], [y, ca.jacobian(y, x)]))
    return out


@pytest.mark.parametrize("name", list(GRIDS))
def test_a_1d_lookup_by_index_is_the_hinge_sum_with_its_derivative(name):
    rng = np.random.default_rng(3)
    grid = GRIDS[name]
    values = rng.standard_normal(grid.size)
    hinge, indexed = _pair_1d(grid, values)
    for x in _points(grid, rng):
        (v_h, d_h), (v_i, d_i) = hinge(x), indexed(x)
        assert float(v_i) == pytest.approx(float(v_h), rel=1e-12, abs=1e-12), x
        assert float(d_i) == pytest.approx(float(d_h), rel=1e-12, abs=1e-12), x


def test_on_an_interior_breakpoint_the_slope_is_the_mean_of_the_two_slopes():
    grid = GRIDS["non-uniform"]
    values = np.sin(grid)
    _, indexed = _pair_1d(grid, values)
    slopes = np.diff(values) / np.diff(grid)
    for k in range(1, grid.size - 1):
        assert float(indexed(grid[k])[1]) == pytest.approx(0.5 * (slopes[k - 1] + slopes[k]), rel=1e-12)
    # the ends: the end segments extend (one-sided slopes)
    assert float(indexed(grid[0])[1]) == pytest.approx(slopes[0], rel=1e-12)
    assert float(indexed(grid[-1])[1]) == pytest.approx(slopes[-1], rel=1e-12)


@pytest.mark.parametrize(
    ("first", "second"), [("uniform", "uniform, fractional"), ("non-uniform", "uniform")]
)
def test_a_2d_lookup_by_index_is_the_tensor_hinge_sum_with_its_gradient(first, second):
    rng = np.random.default_rng(5)
    g1, g2 = GRIDS[first], GRIDS[second]
    data = rng.standard_normal((g2.size, g1.size))
    a1, a2 = Axis(g1), Axis(g2)
    functions = []
    for sym in (ca.SX, ca.MX):
        x = sym.sym("x", 2)
        y = lookup2(a1.basis(x[0]), a2.basis(x[1]), data)
        functions.append(ca.Function("f", [x], [y, ca.jacobian(y, x)]))
    hinge, indexed = functions
    xs, ys = _points(g1, rng), _points(g2, rng)
    # the grid nodes (both on breakpoints), one axis on a breakpoint, and random pairs
    pairs = [(a, b) for a in g1 for b in g2] + [(a, b) for a in g1 for b in ys[g2.size : g2.size + 3]]
    pairs += [(a, b) for a in xs[g1.size :] for b in g2] + list(
        zip(rng.choice(xs, 60), rng.choice(ys, 60), strict=True)
    )
    for point in pairs:
        (v_h, d_h), (v_i, d_i) = hinge(point), indexed(point)
        assert float(v_i) == pytest.approx(float(v_h), rel=1e-12, abs=1e-12), point
        np.testing.assert_allclose(
            np.asarray(d_i), np.asarray(d_h), rtol=1e-11, atol=1e-12, err_msg=str(point)
        )


def test_an_indexed_axis_needs_two_breakpoints_and_a_table_its_shape():
    with pytest.raises(ValueError, match="two breakpoints"):
        IndexedAxis(np.array([1.0]), ca.MX.sym("x"))
    x = ca.MX.sym("x")
    a = Axis(GRIDS["uniform"]).basis(x)
    with pytest.raises(ValueError, match="shape"):
        lookup2(a, a, np.zeros((3, 3)))


def test_the_f16_generated_form_is_its_own_functions_with_their_jacobians():
    f16 = ocp.load_model("f16")
    form = generated_form(f16)
    assert form.indexed and form.symbol_type is ca.MX
    nx, nu, n_p = len(f16.states), len(f16.controls), len(f16.parameters)
    # the SX and MX Jacobians of the dynamics and the outputs, in x and u
    functions = []
    for sym, dynamics, outputs in (
        (ca.SX, f16.dynamics, f16.output_function),
        (ca.MX, form.dynamics, form.outputs),
    ):
        x, u, p = sym.sym("x", nx), sym.sym("u", nu), sym.sym("p", n_p)
        xdot, y = dynamics(x, u, p), outputs(x, u, p)
        xu = ca.vertcat(x, u)
        functions.append(ca.Function("f", [x, u, p], [xdot, y, ca.jacobian(xdot, xu), ca.jacobian(y, xu)]))
    own, generated = functions
    trim = ocp.trim(f16, 150.0, altitude=1000.0)  # beta = 0 and the lateral controls 0: on breakpoints
    x0, u0 = f16.states.to_array(trim.state), f16.controls.to_array(trim.controls)
    p0 = f16.parameter_array()
    rng = np.random.default_rng(11)
    points = [(x0, u0)] + [
        (
            x0 * (1 + 0.3 * rng.standard_normal(nx)) + 0.05 * rng.standard_normal(nx),
            u0 + 0.2 * rng.standard_normal(nu),
        )
        for _ in range(40)
    ]
    for x, u in points:
        for got, want in zip(generated(x, u, p0), own(x, u, p0), strict=True):
            got, want = np.asarray(got), np.asarray(want)
            scale = 1.0 + np.abs(want)
            assert np.max(np.abs(got - want) / scale) < 1e-12


def test_a_model_without_indexed_lookups_keeps_its_own_functions():
    beaver = ocp.load_model("beaver")
    form = generated_form(beaver)
    assert not form.indexed and form.dynamics is beaver.dynamics
    spline = ocp.load_model("f16", interpolation="bspline")
    assert not generated_form(spline).indexed


def test_a_lookup_with_one_argument_a_number_is_the_hinge_sum():
    rng = np.random.default_rng(8)
    g1, g2 = GRIDS["uniform"], GRIDS["non-uniform"]
    data = rng.standard_normal((g2.size, g1.size))
    a1, a2 = Axis(g1), Axis(g2)
    x_sx, x_mx = ca.SX.sym("x"), ca.MX.sym("x")
    for second in (-12.5, 3.3):  # on a breakpoint and between
        want = ca.Function("w", [x_sx], [lookup2(a1.basis(x_sx), a2.basis(second), data)])
        got = ca.Function("g", [x_mx], [lookup2(a1.basis(x_mx), a2.basis(second), data)])
        for x in _points(g1, rng):
            assert float(got(x)) == pytest.approx(float(want(x)), rel=1e-12, abs=1e-12)
    f16 = ocp.load_model("f16")  # its public engine law takes numbers or expressions
    power, h = ca.MX.sym("power"), ca.MX.sym("h")
    thrust = ca.Function("t", [power, h], [f16.thrust(power, h, 0.5)])
    assert float(thrust(80.0, 3000.0)) == pytest.approx(float(f16.thrust(80.0, 3000.0, 0.5)), rel=1e-12)


def test_building_the_generated_form_leaves_the_model_as_it_is():
    import threading

    f16 = ocp.load_model("f16")
    built = threading.Thread(target=generated_form, args=(f16,))
    built.start()
    dynamics = f16.dynamics  # built meanwhile in this thread: SX, as the model declares
    built.join()
    assert dynamics.is_a("SXFunction") and f16.output_function.is_a("SXFunction")
    assert "symbol_type" not in vars(f16) and f16.symbol_type is ca.SX
    assert generated_form(f16).dynamics.is_a("MXFunction")


@pytest.mark.parametrize("name", list(GRIDS))
def test_a_values_only_lookup_has_the_values_of_the_full_one(name):
    rng = np.random.default_rng(13)
    grid = GRIDS[name]
    values = rng.standard_normal(grid.size)
    data = rng.standard_normal((grid.size, grid.size))
    axis, x = Axis(grid), ca.MX.sym("x", 2)
    functions = []
    for only in (False, True):
        with values_only() if only else contextlib.nullcontext():
            first, second = axis.basis(x[0]), axis.basis(x[1])
            functions.append(ca.Function("f", [x], [lookup1(first, values), lookup2(first, second, data)]))
    full, values_form = functions
    assert values_form.n_instructions() < full.n_instructions()
    xs = _points(grid, rng)
    for point in [(a, b) for a in grid for b in grid] + list(zip(xs, rng.permutation(xs), strict=True)):
        for got, want in zip(values_form(point), full(point), strict=True):
            assert float(got) == pytest.approx(float(want), rel=1e-14, abs=1e-14), point
    # made outside the context again, an axis weighs three breakpoints
    assert len(axis.basis(x[0]).weights) == 3


def test_the_f16_generated_values_are_its_own_with_a_third_fewer_instructions():
    f16 = ocp.load_model("f16")
    form = generated_form(f16)
    assert form.value_dynamics.n_instructions() < 0.75 * form.dynamics.n_instructions()
    trim = ocp.trim(f16, 150.0, altitude=1000.0)  # on breakpoints (beta, lateral controls 0)
    x0, u0 = f16.states.to_array(trim.state), f16.controls.to_array(trim.controls)
    p0 = f16.parameter_array()
    rng = np.random.default_rng(17)
    for k in range(40):
        x = (
            x0
            if k == 0
            else x0 * (1 + 0.3 * rng.standard_normal(x0.size)) + 0.05 * rng.standard_normal(x0.size)
        )
        u = u0 if k == 0 else u0 + 0.2 * rng.standard_normal(u0.size)
        for got, want in (
            (form.value_dynamics(x, u, p0), f16.dynamics(x, u, p0)),
            (form.value_outputs(x, u, p0), f16.output_function(x, u, p0)),
        ):
            got, want = np.asarray(got), np.asarray(want)
            assert np.max(np.abs(got - want) / (1.0 + np.abs(want))) < 1e-12
