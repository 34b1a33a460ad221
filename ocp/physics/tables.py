"""Table interpolation written as CasADi expressions: the one place the built-in models look up tables.

Every interpolant here is a closed-form expression of its argument (sums of hinges ``max(x - x_k, 0)``,
powers, ``|x|^3`` and comparisons), so it accepts numbers, ``SX`` and ``MX`` alike, keeps a model an
SXFunction and can be generated as C. The coefficients are computed once with NumPy from the table;
only their evaluation is symbolic. Arguments and values are in the table's own units (whatever the
breakpoints and entries are in); nothing is converted here.

Two families, each with its own rule outside the breakpoints (none of them clamps):

* **Cardinal bases on one axis** (:class:`Axis`, :func:`lookup1`, :func:`lookup2`), used by the F-16:

  - ``"linear"``: piecewise-linear interpolation written in the hinge basis
    ``[1, x - x_0, max(x - x_1, 0), ..., max(x - x_{n-2}, 0)]`` (:func:`linear_map`); the end segments
    are extrapolated linearly. Exactly on a breakpoint, CasADi's derivative of ``max`` is 1/2, so the
    slope there is the mean of the two adjacent slopes.
  - ``"spline"``: the natural cubic interpolating spline written as ``a + b t + sum c_k |t - t_k|^3``
    (:func:`spline_map`); linear beyond the end breakpoints, C2 everywhere.

  Either gives, per axis, one basis function per breakpoint, so a 2-D table is the tensor product.
  For an ``MX`` argument a linear axis is looked up by index instead (:mod:`ocp.physics.table_index`:
  the same function and derivatives, O(1) per lookup), which is how generated C looks tables up.

* **The climb vehicle's interpolants** (as OpenMDAO computes them, which Dymos uses):

  - :class:`TensorSpline`: tensor-product natural cubic spline in the truncated-power basis
    (:func:`natural_spline_matrix`, :func:`truncated_power_basis`); outside the grid the end cubics
    continue (OpenMDAO's ``'cubic'`` with extrapolation).
  - :func:`akima_coefficients` and :class:`PiecewiseCubic`: OpenMDAO's ``'1D-akima'`` spline (C1),
    continued linearly beyond the end breakpoints, evaluated by selecting the interval's cubic with
    comparisons.
"""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np

from ocp.core.errors import ModelError
from ocp.physics.table_index import IndexedAxis, indexed_lookup1, indexed_lookup2

AXIS_KINDS = ("linear", "spline")


# --- cardinal bases: piecewise-linear (hinge) and natural cubic (|t|^3) ---------------------------
def linear_map(grid: Sequence[float]) -> np.ndarray:
    """M such that [1, x - x0, max(x - x1, 0), ..., max(x - x_{n-2}, 0)] @ M @ y is the piecewise-linear
    interpolant of y, extrapolating the end segments."""
    grid = np.asarray(grid, dtype=float)
    n = len(grid)
    eye = np.eye(n)
    h = np.diff(grid)
    slopes = [(eye[k + 1] - eye[k]) / h[k] for k in range(n - 1)]
    rows = [eye[0], slopes[0]] + [slopes[k] - slopes[k - 1] for k in range(1, n - 1)]
    return np.array(rows)


def spline_map(grid: Sequence[float]) -> np.ndarray:
    """M such that [1, t, |t - t_0|^3, ..., |t - t_{n-1}|^3] @ M @ y is the natural cubic interpolating
    spline of y (t the grid coordinate scaled to 0..1); it is linear outside the grid."""
    grid = np.asarray(grid, dtype=float)
    n = len(grid)
    t = (grid - grid[0]) / (grid[-1] - grid[0])
    A = np.zeros((n + 2, n + 2))
    A[:n, 0] = 1.0
    A[:n, 1] = t
    A[:n, 2:] = np.abs(t[:, None] - t[None, :]) ** 3
    A[n, 2:] = 1.0
    A[n + 1, 2:] = t
    rhs = np.vstack([np.eye(n), np.zeros((2, n))])
    return np.linalg.solve(A, rhs)


class Axis:
    """One table argument: its breakpoints (increasing) and the interpolation ``kind`` ("linear" or
    "spline", see the module docstring)."""

    def __init__(self, grid: Sequence[float], kind: str = "linear"):
        if kind not in AXIS_KINDS:
            raise ModelError(f"table axis kind {kind!r} not understood; expected one of {AXIS_KINDS}")
        self.grid = np.asarray(grid, dtype=float)
        self.kind = kind
        self.map = spline_map(self.grid) if kind == "spline" else linear_map(self.grid)

    def basis(self, x) -> list | IndexedAxis:
        """The cardinal basis functions at x (a list of expressions, one per breakpoint): the
        interpolant of values y is ``sum_j y_j basis_j``. For an MX ``x`` on a linear axis, the
        interval of x instead (:class:`~ocp.physics.table_index.IndexedAxis`), which
        :func:`lookup1` and :func:`lookup2` look up by index."""
        g = self.grid
        if self.kind == "linear" and isinstance(x, ca.MX):
            return IndexedAxis(g, x, hinge=lambda: self._cardinal_basis(x))
        return self._cardinal_basis(x)

    def _cardinal_basis(self, x) -> list:
        g = self.grid
        if self.kind == "spline":
            t = (x - g[0]) / (g[-1] - g[0])
            tg = (g - g[0]) / (g[-1] - g[0])
            features = [1.0, t] + [ca.fabs(t - tk) ** 3 for tk in tg]
        else:
            features = [1.0, x - g[0]] + [ca.fmax(x - gk, 0.0) for gk in g[1:-1]]
        # zero entries of the map are skipped: they would only add nodes to the expression graph
        return [sum(f * self.map[k, j] for k, f in enumerate(features) if self.map[k, j] != 0.0)
                for j in range(len(g))]  # fmt: skip


def lookup1(basis: Sequence, values: Sequence[float]):
    """1-D lookup: ``values`` (one per breakpoint) combined with the basis of :meth:`Axis.basis`."""
    if isinstance(basis, IndexedAxis):
        return indexed_lookup1(basis, values)
    if _symbolic(basis):
        if len(values) != len(basis):
            raise ValueError(f"{len(values)} table values for {len(basis)} breakpoints")
        return _product(_sparse([values]), ca.vertcat(*basis))
    return sum(v * b for v, b in zip(values, basis, strict=True) if v != 0.0)


def lookup2(basis_first: Sequence, basis_second: Sequence, data: Sequence[Sequence[float]]):
    """Tensor-product lookup: ``data[i][j]`` with i along the second argument, j along the first."""
    if isinstance(basis_first, IndexedAxis) and isinstance(basis_second, IndexedAxis):
        return indexed_lookup2(basis_first, basis_second, data)
    # an MX argument beside a number: both as hinge sums (an index needs both symbolic)
    if isinstance(basis_first, IndexedAxis):
        basis_first = basis_first.hinge()
    if isinstance(basis_second, IndexedAxis):
        basis_second = basis_second.hinge()
    if _symbolic(basis_first) and _symbolic(basis_second):
        table = _sparse(data)
        if table.shape != (len(basis_second), len(basis_first)):
            raise ValueError(
                f"a {table.shape[0]} x {table.shape[1]} table for {len(basis_second)} x {len(basis_first)} breakpoints"
            )
        return _product(ca.vertcat(*basis_second).T, ca.mtimes(table, ca.vertcat(*basis_first)))
    return sum(bs * lookup1(basis_first, row) for bs, row in zip(basis_second, data, strict=True)
               if any(v != 0.0 for v in row))  # fmt: skip


def _symbolic(basis: Sequence) -> bool:
    """A basis of scalar SX expressions (numbers among them): its lookups are built as sparse
    products (the same expression, the terms of zero entries left out as in the sums, built in
    CasADi rather than term by term in Python). Vector arguments keep the sums, entry by entry."""
    scalar = all(isinstance(b, int | float) or (isinstance(b, ca.SX) and b.shape == (1, 1)) for b in basis)
    return scalar and any(isinstance(b, ca.SX) for b in basis)


def _product(row, column):
    """``row @ column`` (1 x 1), or the number 0 where no term is left (as the sums give)."""
    value = ca.mtimes(row, column)
    return value if value.nnz() else 0


def _sparse(rows: Sequence[Sequence[float]]) -> ca.DM:
    return ca.sparsify(ca.DM(np.asarray(rows, dtype=float)))


def odd_extension(grid_abs: Sequence[float], rows: Sequence[Sequence[float]]) -> tuple[list, list]:
    """Breakpoints and rows of a table over |x| (``rows[i]`` at ``grid_abs[i]``, starting with a zero row
    at 0) extended to signed x as an odd function: the row at -x is minus the row at x."""
    if grid_abs[0] != 0 or any(v != 0.0 for v in rows[0]):
        raise ValueError("odd extension needs a zero row at 0")
    grid = [-b for b in reversed(grid_abs[1:])] + list(grid_abs)
    signed = [[-v for v in row] for row in reversed(rows[1:])] + [list(r) for r in rows]
    return grid, signed


# --- natural cubic spline in the truncated-power basis (cubic continuation outside) ---------------
def natural_spline_matrix(x: Sequence[float]) -> np.ndarray:
    """Matrix P ((n+2) x n) such that the natural cubic spline through (x, y) is
    ``sum_k (P @ y)_k phi_k(x)`` in the truncated-power basis ``phi`` of :func:`truncated_power_basis`."""
    x = np.asarray(x, dtype=float)
    n = x.size
    step = np.diff(x)
    A = np.zeros((n, n))
    B = np.zeros((n, n))
    A[0, 0] = A[-1, -1] = 1.0  # natural: zero second derivative at both ends
    for i in range(1, n - 1):
        A[i, i - 1 : i + 2] = step[i - 1], 2.0 * (step[i - 1] + step[i]), step[i]
        B[i, i - 1 : i + 2] = 6.0 / step[i - 1], -6.0 / step[i - 1] - 6.0 / step[i], 6.0 / step[i]
    K = np.linalg.solve(A, B)  # second derivatives at the knots = K @ y
    eye = np.eye(n)
    P = np.zeros((n + 2, n))
    P[0] = eye[0]
    P[1] = (eye[1] - eye[0]) / step[0] - step[0] * (2.0 * K[0] + K[1]) / 6.0
    P[2] = K[0] / 2.0
    P[3] = (K[1] - K[0]) / (6.0 * step[0])
    for i in range(1, n - 1):  # jumps of the third derivative / 6 at the interior knots
        P[3 + i] = ((K[i + 1] - K[i]) / step[i] - (K[i] - K[i - 1]) / step[i - 1]) / 6.0
    return P


def truncated_power_basis(x, knots: Sequence[float]) -> list:
    """1, t, t^2, t^3, (t - t_1)_+^3, ..., (t - t_{n-2})_+^3 with t = x - knots[0]."""
    t = x - knots[0]
    return [1.0, t, t**2, t**3] + [ca.fmax(x - k, 0.0) ** 3 for k in knots[1:-1]]


class TensorSpline:
    """Tensor-product natural cubic spline through ``values[i, j]`` at ``(x[i], y[j])``; C2, and outside
    the grid the end cubics continue (as OpenMDAO's 'cubic' with ``extrapolate=True``)."""

    def __init__(self, x: Sequence[float], y: Sequence[float], values):
        self.x = np.asarray(x, dtype=float)
        self.y = np.asarray(y, dtype=float)
        values = np.asarray(values, dtype=float)
        if values.shape != (self.x.size, self.y.size):
            raise ModelError(f"spline table has shape {values.shape}, axes {self.x.size} x {self.y.size}")
        self.coefficients = natural_spline_matrix(self.x) @ values @ natural_spline_matrix(self.y).T

    def __call__(self, x, y):
        bx = ca.vertcat(*truncated_power_basis(x, self.x))
        by = ca.vertcat(*truncated_power_basis(y, self.y))
        return ca.dot(bx, ca.mtimes(ca.DM(self.coefficients), by))


# --- Akima spline as piecewise cubics selected by comparisons ---------------------------------------
def akima_coefficients(x: Sequence[float], y: Sequence[float]) -> np.ndarray:
    """Cubic coefficients (a, b, c, d) of OpenMDAO's '1D-akima' spline: row 0 is the linear
    extrapolation below x[0] (about x[0]), rows 1..n-1 the intervals (about their left end), row n the
    linear extrapolation above x[-1] (about x[-1])."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    n = x.size
    step = np.diff(x)
    m = np.diff(y) / step
    # Akima's extended slopes m_{-2}, m_{-1}, m_0..m_{n-2}, m_{n-1}, m_n
    lo1 = 2.0 * m[0] - m[1]
    lo2 = 2.0 * lo1 - m[0]
    hi1 = 2.0 * m[-1] - m[-2]
    hi2 = 2.0 * hi1 - m[-1]
    me = np.concatenate(([lo2, lo1], m, [hi1, hi2]))
    slope = np.empty(n)
    for i in range(n):  # point i: me[i + 2] is m_i
        w_right = abs(me[i + 3] - me[i + 2])
        w_left = abs(me[i + 1] - me[i])
        if w_right + w_left >= 1e-30:
            slope[i] = (me[i + 1] * w_right + me[i + 2] * w_left) / (w_right + w_left)
        else:
            slope[i] = 0.5 * (me[i + 1] + me[i + 2])
    coef = np.zeros((n + 1, 4))
    coef[0, :2] = y[0], slope[0]
    coef[1:n, 0] = y[:-1]
    coef[1:n, 1] = slope[:-1]
    coef[1:n, 2] = (3.0 * m - 2.0 * slope[:-1] - slope[1:]) / step
    coef[1:n, 3] = (slope[:-1] + slope[1:] - 2.0 * m) / step**2
    coef[n, :2] = y[-1], slope[-1]
    return coef


class PiecewiseCubic:
    """Cubics on the intervals of ``x`` (plus one below and one above), several columns sharing them.

    ``columns[name]`` holds (n+1) rows of (a, b, c, d) as :func:`akima_coefficients` returns them. The
    interval is selected by comparisons whose one-hot weights pick the coefficients, so derivatives flow
    only through the local coordinate and stay as cheap as one cubic. An argument on a breakpoint uses
    the interval to its left, as Dymos' look-up (``searchsorted(side='left')``) does. The argument must
    be a CasADi expression or DM (comparisons of plain floats give booleans).
    """

    def __init__(self, x: Sequence[float], columns: dict, bases: Sequence[float] | None = None):
        self.x = np.asarray(x, dtype=float)
        self.columns = {k: np.asarray(v, dtype=float) for k, v in columns.items()}
        if bases is None:
            bases = np.concatenate(([self.x[0]], self.x[:-1], [self.x[-1]]))
        self.bases = np.asarray(bases, dtype=float)

    def window(self, lo: float, hi: float) -> PiecewiseCubic:
        """The same cubics on the breakpoints within [lo, hi] only; outside it the cubic of the
        adjacent interval continues. Values inside the window are unchanged (the coefficients were
        made from the whole table), and the expression is shorter by the intervals left out."""
        keep = np.flatnonzero((self.x >= lo) & (self.x <= hi))
        first, last = int(keep[0]), int(keep[-1])
        # row r of the full table is the interval starting at x[r - 1]; rows first..last+1 cover
        # the window's intervals plus one each side, which then extend beyond it
        rows = np.arange(first, last + 2)
        return PiecewiseCubic(
            self.x[keep], {k: v[rows] for k, v in self.columns.items()}, bases=self.bases[rows]
        )

    def __call__(self, s) -> dict:
        """``{column name: value}`` at ``s``."""
        above = [s > xi for xi in self.x]
        onehot = [1 - above[0], *(above[i - 1] - above[i] for i in range(1, len(above))), above[-1]]

        def pick(values):
            terms = [w * float(v) for w, v in zip(onehot, values, strict=True) if v != 0.0]
            return ca.sum1(ca.vertcat(*terms)) if terms else 0.0

        t = s - pick(self.bases)
        out = {}
        for name, coef in self.columns.items():
            a, b, c, d = (pick(coef[:, k]) for k in range(4))
            out[name] = a + t * (b + t * (c + t * d))
        return out
