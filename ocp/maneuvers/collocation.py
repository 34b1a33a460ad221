"""Transcriptions of a phase's dynamics: Legendre-Gauss-Radau collocation and trapezoidal collocation.

Time within a phase is normalised, ``s = (t - t0) / (tf - t0)`` in [0, 1]; the mesh divides [0, 1]
into intervals of fractions ``f_k`` (summing to 1), each of its own degree ``d_k``.

**LGR** (Legendre-Gauss-Radau, as in GPOPS-II): on interval k the state is the Lagrange polynomial of
degree d_k through the d_k Radau points (the interval start included) and the interval end; the
dynamics are collocated at the Radau points. The control is the Lagrange polynomial of degree
d_k - 1 through its values at the Radau points (its value at the interval end is that polynomial's
extrapolation). Neighbouring intervals share the state node at their boundary, so the state is
continuous; the control may jump there unless continuity is asked for.

**Trapezoidal**: states and controls at the mesh points; the defect is
``x_{k+1} - x_k - h_k/2 (f_k + f_{k+1})``. Between mesh points the control is linear and the state is
the quadratic with slopes f_k and f_{k+1} at its ends (the interpolant Betts gives for the method in
*Practical Methods for Optimal Control*), which meets both node values wherever the defect is zero.

Both put the state nodes at the points where dynamics, outputs and path constraints are evaluated,
and both express every linear operation (defects, quadrature, control rates, continuity) as a sparse
constant matrix, so the NLP evaluates the model once per node through ``Function.map``:

    defect    = X A^T - T F B^T           (F: dynamics at the nodes, T: phase duration)
    U_nodes   = U E                       (controls at the nodes)
    integral  = T L w                     (L: integrand at the nodes)
    rate      = U R^T / T           (LGR: Bernstein coefficients of the control's derivative)
    jump      = U C^T                     (control continuity between intervals)
"""

from __future__ import annotations

import math
from functools import cache

import casadi as ca
import numpy as np

from ocp.core.errors import InputError

TRANSCRIPTIONS = ("lgr", "trapezoidal")
MAX_DEGREE = 20


def lgr_points(degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Legendre-Gauss-Radau points and quadrature weights on [0, 1), the start point included.

    The points are the roots of P_{d-1}(x) + P_d(x) on [-1, 1) mapped to [0, 1); the quadrature
    integrates polynomials of degree 2d - 2 exactly.
    """
    tau, w = _lgr_points(check_degree(degree))
    return tau.copy(), w.copy()


@cache
def _lgr_points(d: int) -> tuple[np.ndarray, np.ndarray]:
    if d == 1:
        return np.array([0.0]), np.array([1.0])
    leg = np.polynomial.legendre.Legendre
    poly = leg.basis(d - 1) + leg.basis(d)
    x = np.sort(np.real(poly.roots()))
    x[0] = -1.0
    for _ in range(3):  # Newton polish of the interior roots
        dp = poly.deriv()
        x[1:] -= poly(x[1:]) / dp(x[1:])
    p_prev = leg.basis(d - 1)(x)
    w = (1.0 - x) / (d**2 * p_prev**2)
    w[0] = 2.0 / d**2
    return (x + 1.0) / 2.0, w / 2.0


def lagrange_basis(nodes: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``L[i, j] = l_j(t_i)``: the Lagrange basis polynomials through ``nodes`` evaluated at ``t``."""
    nodes = np.asarray(nodes, dtype=float)
    t = np.atleast_1d(np.asarray(t, dtype=float))
    n = nodes.size
    out = np.ones((t.size, n))
    for j in range(n):
        for k in range(n):
            if k != j:
                out[:, j] *= (t - nodes[k]) / (nodes[j] - nodes[k])
    return out


def lagrange_derivative(nodes: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``D[i, j] = l_j'(t_i)``: derivatives of the Lagrange basis through ``nodes`` at ``t``."""
    nodes = np.asarray(nodes, dtype=float)
    t = np.atleast_1d(np.asarray(t, dtype=float))
    n = nodes.size
    out = np.zeros((t.size, n))
    for j in range(n):
        for m in range(n):
            if m == j:
                continue
            term = np.full(t.size, 1.0 / (nodes[j] - nodes[m]))
            for k in range(n):
                if k not in (j, m):
                    term *= (t - nodes[k]) / (nodes[j] - nodes[k])
            out[:, j] += term
    return out


def bernstein_derivative_matrix(nodes: np.ndarray) -> np.ndarray:
    """``W`` with ``W @ u`` the Bernstein coefficients (on [0, 1]) of the derivative of the
    polynomial through the values ``u`` at ``nodes``: ``len(nodes) - 1`` rows (none for a constant).

    A polynomial lies within the range of its Bernstein coefficients on the whole interval, so
    bounds on these coefficients bound the derivative everywhere, not only at the nodes; for a
    derivative of degree one (LGR degree 3) the coefficients are its end values and the bound is exact.
    """
    nodes = np.asarray(nodes, dtype=float)
    n = nodes.size
    if n < 2:
        return np.zeros((0, n))
    monomial = np.linalg.inv(np.vander(nodes, n, increasing=True))  # row k: coefficient of t^k
    m = n - 2  # degree of the derivative
    derivative = np.array([(k + 1) * monomial[k + 1] for k in range(m + 1)])
    to_bernstein = np.array(
        [[math.comb(i, k) / math.comb(m, k) if k <= i else 0.0 for k in range(m + 1)] for i in range(m + 1)]
    )
    return to_bernstein @ derivative


def lgr_differentiation_matrix(degree: int) -> np.ndarray:
    """The (d x d+1) matrix mapping state values at the d Radau points and the interval end to the
    state's derivative (with respect to the normalised interval time in [0, 1]) at the Radau points."""
    tau, _ = lgr_points(degree)
    return lagrange_derivative(np.append(tau, 1.0), tau)


def check_degree(degree) -> int:
    if isinstance(degree, bool) or not isinstance(degree, int | np.integer):
        raise InputError(f"collocation degree must be an integer, got {degree!r}")
    if not 1 <= degree <= MAX_DEGREE:
        raise InputError(f"collocation degree must be between 1 and {MAX_DEGREE}, got {degree}")
    return int(degree)


def _sparse(rows, cols, vals, shape) -> ca.DM:
    """A sparse constant matrix from triplets (duplicates summed)."""
    acc: dict[tuple[int, int], float] = {}
    for i, j, v in zip(rows, cols, vals, strict=True):
        acc[(int(i), int(j))] = acc.get((int(i), int(j)), 0.0) + float(v)
    keys = list(acc)
    return ca.DM.triplet([k[0] for k in keys], [k[1] for k in keys], [acc[k] for k in keys], *shape)


class Transcription:
    """The matrices and interpolation of one transcription on one mesh (see the module docstring).

    ``fractions``: interval lengths as fractions of the phase (sum 1); ``degrees``: per interval
    (LGR), ignored for trapezoidal collocation.
    """

    def __init__(self, name: str, fractions, degrees):
        if name not in TRANSCRIPTIONS:
            raise InputError(f"unknown transcription '{name}'; allowed: {', '.join(TRANSCRIPTIONS)}")
        f = np.asarray(fractions, dtype=float).reshape(-1)
        if f.size == 0 or np.any(f <= 0) or abs(f.sum() - 1.0) > 1e-9:
            raise InputError("mesh fractions must be positive and sum to 1")
        self.name = name
        self.fractions = f / f.sum()
        self.starts = np.concatenate([[0.0], np.cumsum(self.fractions)[:-1]])
        n = f.size
        if name == "trapezoidal":
            self.degrees = np.ones(n, dtype=int)
        else:
            d = np.broadcast_to(np.asarray(degrees), (n,))
            self.degrees = np.array(
                [check_degree(k.item() if isinstance(k, np.generic) else k) for k in d], dtype=int
            )
        self.intervals = n
        self._build()

    # --- layout ---------------------------------------------------------------------------------
    def _build(self) -> None:
        f, s0 = self.fractions, self.starts
        if self.name == "lgr":
            self.offsets = np.concatenate([[0], np.cumsum(self.degrees)])
            pts = [s0[k] + f[k] * lgr_points(int(d))[0] for k, d in enumerate(self.degrees)]
            self.nodes = np.append(np.concatenate(pts), 1.0)
            self.control_nodes = self.nodes[:-1]
        else:
            self.offsets = np.arange(self.intervals + 1)
            self.nodes = np.append(s0, 1.0)
            self.control_nodes = self.nodes.copy()
        self.num_nodes = self.nodes.size
        self.num_controls = self.control_nodes.size
        self.node_interval = np.minimum(
            np.searchsorted(self.offsets, np.arange(self.num_nodes), "right") - 1, self.intervals - 1
        )
        self._make_matrices()

    def _make_matrices(self) -> None:
        M, Mu, n = self.num_nodes, self.num_controls, self.intervals
        A, B, E, R, C, w = ([], [], []), ([], [], []), ([], [], []), ([], [], []), ([], [], []), np.zeros(M)
        defect_s = []
        rate_s = []
        if self.name == "lgr":
            for k, d in enumerate(self.degrees):
                o, fk = self.offsets[k], self.fractions[k]
                tau, wq = lgr_points(int(d))
                D = lagrange_derivative(np.append(tau, 1.0), tau)
                for i in range(d):
                    for j in range(d + 1):
                        _push(A, o + i, o + j, D[i, j])
                    _push(B, o + i, o + i, fk)
                    w[o + i] = fk * wq[i]
                # rates: the Bernstein coefficients of the control polynomial's derivative bound it
                # on the whole interval (convex hull), so limits on them hold between the nodes too
                W = bernstein_derivative_matrix(tau) / fk
                for i in range(W.shape[0]):
                    for j in range(d):
                        _push(R, len(rate_s), o + j, W[i, j])
                    rate_s.append(self.starts[k] + fk * (i / (W.shape[0] - 1) if W.shape[0] > 1 else 0.5))
                defect_s.extend(self.nodes[o : o + d])
                if k < n - 1:
                    ext = lagrange_basis(tau, [1.0])[0]
                    for j in range(d):
                        _push(C, k, o + j, ext[j])
                    _push(C, k, o + d, -1.0)
            for i in range(Mu):
                _push(E, i, i, 1.0)
            o, d = self.offsets[-2], self.degrees[-1]
            ext = lagrange_basis(lgr_points(int(d))[0], [1.0])[0]
            for j in range(d):
                _push(E, o + j, M - 1, ext[j])
            self.defect_nodes = np.asarray(defect_s)
        else:
            for k in range(n):
                fk = self.fractions[k]
                _push(A, k, k, -1.0)
                _push(A, k, k + 1, 1.0)
                _push(B, k, k, fk / 2)
                _push(B, k, k + 1, fk / 2)
                _push(R, k, k, -1.0 / fk)
                _push(R, k, k + 1, 1.0 / fk)
                w[k] += fk / 2
                w[k + 1] += fk / 2
            for i in range(M):
                _push(E, i, i, 1.0)
            self.defect_nodes = self.starts.copy()
            rate_s = list(self.starts)
        self.A = _sparse(*A, (M - 1, M))
        self.B = _sparse(*B, (M - 1, M))
        self.E = _sparse(*E, (Mu, M))
        self.R = _sparse(*R, (len(rate_s), Mu))
        self.C = _sparse(*C, (n - 1, Mu)) if self.name == "lgr" and n > 1 else None
        self.weights = w
        self.rate_nodes = np.asarray(rate_s)

    # --- interpolation --------------------------------------------------------------------------
    def locate(self, s) -> tuple[np.ndarray, np.ndarray]:
        """Interval index and local time in [0, 1] of each normalised time ``s`` (clipped to [0, 1])."""
        s = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, 1.0)
        k = np.clip(np.searchsorted(self.starts, s, side="right") - 1, 0, self.intervals - 1)
        tau = (s - self.starts[k]) / self.fractions[k]
        return k, tau

    def interpolate(self, X, U, F, s, duration: float):
        """States, their time derivatives and controls at normalised times ``s``.

        ``X`` (nx x nodes), ``F`` (nx x nodes, the dynamics at the nodes, used by the trapezoidal
        interpolant), ``U`` (nu x control nodes), ``duration`` in s. Returns (x, xdot, u) arrays of
        shape (n, len(s)).
        """
        X, U, F = (np.asarray(a, dtype=float) for a in (X, U, F))
        k_all, tau_all = self.locate(s)
        ns = tau_all.size
        x = np.zeros((X.shape[0], ns))
        xdot = np.zeros((X.shape[0], ns))
        u = np.zeros((U.shape[0], ns))
        for k in np.unique(k_all):
            sel = k_all == k
            tau = tau_all[sel]
            o, d, h = self.offsets[k], self.degrees[k], self.fractions[k] * duration
            if self.name == "lgr":
                rad = lgr_points(int(d))[0]
                nodes = np.append(rad, 1.0)
                x[:, sel] = X[:, o : o + d + 1] @ lagrange_basis(nodes, tau).T
                xdot[:, sel] = X[:, o : o + d + 1] @ lagrange_derivative(nodes, tau).T / h
                u[:, sel] = U[:, o : o + d] @ lagrange_basis(rad, tau).T
            else:
                f0, f1 = F[:, k : k + 1], F[:, k + 1 : k + 2]
                x[:, sel] = X[:, k : k + 1] + h * (f0 * tau + (f1 - f0) * tau**2 / 2)
                xdot[:, sel] = f0 + (f1 - f0) * tau
                u[:, sel] = U[:, k : k + 1] * (1 - tau) + U[:, k + 1 : k + 2] * tau
        return x, xdot, u

    def control_polynomial(self, k: int):
        """The local times (in [0, 1]) whose control values define interval k's control, and the
        column indices of those values in ``U``."""
        o, d = self.offsets[k], self.degrees[k]
        if self.name == "lgr":
            return lgr_points(int(d))[0], np.arange(o, o + d)
        return np.array([0.0, 1.0]), np.array([k, k + 1])

    def interval_nodes(self, k: int) -> np.ndarray:
        """Indices of the state nodes of interval k (both ends included)."""
        o = self.offsets[k]
        return np.arange(o, self.offsets[k + 1] + 1)

    def summary(self) -> dict:
        return {
            "transcription": self.name,
            "intervals": int(self.intervals),
            "degrees": [int(d) for d in self.degrees],
            "nodes": int(self.num_nodes),
            "fractions": [float(f) for f in self.fractions],
        }


def _push(triplets, i, j, v) -> None:
    triplets[0].append(i)
    triplets[1].append(j)
    triplets[2].append(float(v))
