"""Indexed piecewise-linear lookups for MX expressions: the interval found by index, two or three
table entries fetched, instead of the sum over every breakpoint that the hinge basis of
:mod:`ocp.physics.tables` writes.

A table of n breakpoints costs O(1) this way rather than O(n) (O(n m) for two arguments), which is
what generated C spends its time on: the F-16's dynamics have half the instructions. CasADi can
express a lookup by index only in MX (``MX[index]`` with a symbolic index, generated as an array
access), so :meth:`ocp.physics.tables.Axis.basis` returns an :class:`IndexedAxis` for an MX argument
of a linear axis, and :func:`~ocp.physics.tables.lookup1` and :func:`~ocp.physics.tables.lookup2`
then fetch. SX arguments (and numbers) keep the hinge sums.

The two forms are the same function with the same derivatives: linear extrapolation of the end
segments outside the breakpoints, and exactly on an interior breakpoint the slope is the mean of the
two adjacent slopes (the derivative CasADi gives ``max(x - x_k, 0)`` at ``x = x_k``). The interval
is found with the breakpoints' own comparisons (``x >= x_k``), so "on a breakpoint" means the same
in both. At an argument that is not finite both forms give a value that is not finite (not
always the same one).

Generated functions that give values only (the dynamics, the outputs, the RK4 step) are built
inside :func:`values_only`: each axis then weighs two breakpoints, not three (a 2-D lookup fetches
four entries instead of nine). The breakpoint term adds nothing to a value, so the values are the
same; only a derivative taken of such a form would differ (exactly on an interior breakpoint it
would be the right-hand slope), and none is taken: Jacobians are built from the full form.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from contextvars import ContextVar

import casadi as ca
import numpy as np

_VALUES_ONLY: ContextVar[bool] = ContextVar("values_only", default=False)


@contextmanager
def values_only() -> Iterator[None]:
    """Indexed axes made inside (in this thread) weigh two breakpoints: expressions for their values
    only, never to be differentiated (see the module docstring)."""
    token = _VALUES_ONLY.set(True)
    try:
        yield
    finally:
        _VALUES_ONLY.reset(token)


class IndexedAxis:
    """The interval of ``x`` (MX) on an increasing grid: the index ``i`` of its left breakpoint
    (0..n-2, held there outside the grid, whose end segments then extend) and the weights of the
    breakpoints i-1, i and i+1 in the interpolant (:attr:`weights`).

    With ``f = (x - x_i) / (x_{i+1} - x_i)`` the interpolant is ``y_i + f (y_{i+1} - y_i)``. Exactly
    on an interior breakpoint (``f = 0``) its value is ``y_i`` whatever the slope, and the slope
    must be the mean of the two adjacent ones: the term ``f c (r (y_i - y_{i-1}) - (y_{i+1} - y_i))``
    with ``c`` = 1/2 there (0 elsewhere) and ``r = h_i / h_{i-1}`` adds nothing to the value and
    half the difference of the slopes to the derivative. Made inside :func:`values_only`, the axis
    has the weights of the breakpoints i and i+1 only (``1 - f`` and ``f``)."""

    def __init__(self, grid: np.ndarray, x, hinge=None):
        #: ``hinge()``: the hinge basis at the same argument, for a lookup whose other argument is
        #: not MX (a number), which cannot be looked up by index
        self.hinge = hinge
        grid = np.asarray(grid, dtype=float)
        n = len(grid)
        if n < 2:
            raise ValueError("an indexed axis needs at least two breakpoints")
        nodes = ca.MX(ca.DM(grid))
        steps = np.diff(grid)
        uniform = bool(np.allclose(steps, steps[0], rtol=1e-12, atol=0.0))
        if uniform:
            # the index from the spacing, corrected by the breakpoints' own comparisons where
            # rounding put it one interval off
            guess = ca.fmin(ca.fmax(ca.floor((x - grid[0]) * (1.0 / steps[0])), 0), n - 2)
            below = ca.logic_and(x < nodes[guess], guess > 0)
            above = ca.logic_and(x >= nodes[guess + 1], guess < n - 2)
            i = guess - below + above
        else:
            i = sum(x >= float(g) for g in grid[1:-1]) if n > 2 else ca.MX(0)
        # 1 / h_i: one number on a uniform grid (not an array to fetch from in every call)
        f = (x - nodes[i]) * (1.0 / steps[0] if uniform else ca.MX(ca.DM(1.0 / steps))[i])
        self.i = i
        self.n = n
        self._values_only = _VALUES_ONLY.get()
        if self._values_only:
            #: weights of the breakpoints that :meth:`indices` gives (they sum to 1)
            self.weights = (1 - f, f)
            return
        c = ca.if_else(ca.logic_and(x == nodes[i], i >= 1), 0.5, 0.0)
        # h_i / h_{i-1} (1 on the first interval, where c is 0)
        ratios = np.concatenate([[1.0], steps[1:] / steps[:-1]])
        r = 1.0 if uniform else ca.MX(ca.DM(ratios))[i]
        fc = f * c
        self.weights = (-fc * r, 1 - f + fc * (1 + r), f - fc)

    def indices(self, offset=0):
        """The fetch indices of breakpoints i-1 (held at 0 on the first interval), i and i+1; of
        i and i+1 only for an axis made inside :func:`values_only`."""
        if self._values_only:
            return self.i + offset, self.i + 1 + offset
        return ca.fmax(self.i - 1, 0) + offset, self.i + offset, self.i + 1 + offset


def indexed_lookup1(axis: IndexedAxis, values: Sequence[float]):
    """1-D lookup of ``values`` (one per breakpoint) on the indexed ``axis``."""
    table = ca.MX(ca.DM(np.asarray(values, dtype=float)))
    return sum(w * table[k] for w, k in zip(axis.weights, axis.indices(), strict=True))


def indexed_lookup2(first: IndexedAxis, second: IndexedAxis, data: Sequence[Sequence[float]]):
    """Tensor-product lookup of ``data[i][j]`` (i along the second argument, j along the first):
    the nine entries about the point (four for axes made inside :func:`values_only`), each
    weighted by the product of its two axes' weights."""
    values = np.asarray(data, dtype=float)
    if values.shape != (second.n, first.n):
        raise ValueError(f"table of shape {values.shape} for axes of {first.n} and {second.n} breakpoints")
    table = ca.MX(ca.DM(values.reshape(-1)))
    columns = first.n
    total = 0
    for w_row, row in zip(second.weights, second.indices(), strict=True):
        for w_col, k in zip(first.weights, first.indices(row * columns), strict=True):
            total = total + (w_row * w_col) * table[k]
    return total
