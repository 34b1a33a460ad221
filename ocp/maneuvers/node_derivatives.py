"""The derivatives of a maneuver NLP assembled from one node's derivatives of the model.

All the NLP's costly nonlinearity is the model evaluated at every collocation node:
``o_j = phi(v_j, p) = (T f(x_j, u_j, p), y(x_j, u_j, p))``, the state derivatives scaled by the
phase duration over the outputs, with the node's inputs ``v_j = (x_j, u_j, T)`` a linear function
``v = A w`` of the decision variables. The rest (defects, path expressions, objective, rate
penalty) is a small outer function ``psi(w, p, z)`` of ``w`` and the stacked node outputs ``z``.
With ``D = dz/dw = blockdiag(dphi/dv) A`` and ``mu = dL/dz``:

    grad f = f_w + D' f_z
    jac g  = g_w + g_z D
    hess L = L_ww + L_wz D + D' L_zw + D' L_zz D + A' blockdiag(hess_v(mu_j' phi)) A

The defects are linear in ``z`` (the duration is inside ``phi``), so for most maneuvers
``L_wz`` and ``L_zz`` vanish and the Hessian needs no Jacobian. Only one node's Jacobian and
Lagrangian Hessian are differentiated symbolically (then mapped over the nodes), and the outer
function once: building costs about what one node costs, where expanding the whole NLP to one SX
graph differentiates every node anew (seconds for the F-16's tables). The values are the same exact
derivatives.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ocp.core.cache import cached
from ocp.maneuvers.compiled_nodes import evaluator, plan

#: threads that evaluate the nodes of one phase (the node functions are pure SX, safe to share)
NODE_THREADS = max(1, min(os.cpu_count() or 1, 4))


def _mapped(fn: ca.Function, nodes: int) -> ca.Function:
    return fn.map(nodes, "thread", NODE_THREADS) if NODE_THREADS > 1 else fn.map(nodes)


@dataclass
class NodeBlock:
    """One phase's node evaluations: ``inputs`` (nv x M MX, linear in w: states, controls and the
    duration at each node), ``symbol`` (no x M MX symbol standing for the node outputs in the outer
    expressions) and ``params`` (np x M)."""

    inputs: ca.MX
    symbol: ca.MX
    params: ca.MX


def node_function(model) -> ca.Function:
    """``phi(v, p) -> o``: at one node, ``v = (x, u, T)``, ``o = (T f, y)``: the state derivatives
    times the phase duration T (s) over the outputs (an SX Function, built once per model)."""

    def build() -> ca.Function:
        x = ca.SX.sym("x", len(model.states))
        u = ca.SX.sym("u", len(model.controls))
        T = ca.SX.sym("T")
        p = ca.SX.sym("p", len(model.parameters))
        f, y = model.dynamics_and_outputs(x, u, p)
        return ca.Function("node", [ca.vertcat(x, u, T), p], [ca.vertcat(T * f, y)])

    return cached(model, "node_function", build)


def node_evaluators(model, rows: list[int], hessian: bool = True) -> tuple[ca.Function, ca.Function | None]:
    """The node's Jacobian and (with ``hessian``) Lagrangian Hessian for the outputs ``rows`` as
    they are evaluated: compiled where the cache holds them (:mod:`ocp.maneuvers.compiled_nodes`)."""

    key = tuple(rows)
    jac_sx, hess_sx = cached(
        model, ("node_derivatives", key), lambda: _node_derivatives(node_function(model), rows)
    )
    jac = evaluator(jac_sx, cached(model, ("node_jacobian_build", key), lambda: plan(jac_sx)))
    if not hessian:
        return jac, None
    return jac, evaluator(hess_sx, cached(model, ("node_hessian_build", key), lambda: plan(hess_sx)))


class NodeDerivatives:
    """``grad_f``, ``jac_g`` and ``hess_lag`` for ``nlpsol`` (:meth:`options`), and ``outputs``:
    the outer expressions (objective, constraints, then any others) as MX expressions of ``w`` and
    ``p`` with the node outputs evaluated.

    ``outer_outputs`` are MX expressions of ``w``, ``p`` and the blocks' symbols; the first two
    are the NLP's objective and constraints.
    """

    def __init__(
        self, model, w: ca.MX, p: ca.MX, blocks: list[NodeBlock], outer_outputs: list, hessian: bool = True
    ):
        self.phi = phi = node_function(model)
        self.w, self.p, self.blocks = w, p, blocks
        no = phi.size1_out(0)
        z = ca.vertcat(*[ca.vec(b.symbol) for b in blocks])
        outer = ca.Function("outer", [w, p, z], outer_outputs).expand()
        # the NLP's own f and g stay differentiable (nlpsol builds derivatives of them), so they
        # evaluate the symbolic node function; the derivative functions may use compiled ones
        self.z_real = ca.vertcat(
            *[ca.vec(_mapped(phi, b.inputs.shape[1])(b.inputs, b.params)) for b in blocks]
        )
        # each output on its own, so that one that does not read the nodes (a minimum-time
        # objective) does not evaluate them
        ws, ps, zs = ca.SX.sym("w", w.numel()), ca.SX.sym("p", p.numel()), ca.SX.sym("z", z.numel())
        self._zs = zs
        sx_outputs = outer(ws, ps, zs)
        self.outputs = [
            self._outer(f"outer_{i}", [ws, ps, zs], [o], [w, p])[0] for i, o in enumerate(sx_outputs)
        ]
        ng = self.outputs[1].numel()

        fo, go = sx_outputs[:2]
        # the node outputs the outer expressions read; nodes that read the same rows (for LGR: all
        # but the last node, whose derivatives are not collocated) are evaluated together, and a
        # row a node does not read is not differentiated there (its multiplier is not 0 x inf)
        used = np.zeros(z.numel(), dtype=bool)
        for expr in (fo, go):
            used[np.asarray(ca.jacobian_sparsity(expr, zs).get_col(), dtype=int)] = True
        nv = phi.size1_in(0)
        self.groups, iz, offset = [], [], 0
        for k, b in enumerate(blocks):
            M = b.symbol.shape[1]
            by_rows: dict[tuple, list[int]] = {}
            for j, row_used in enumerate(used[offset : offset + no * M].reshape(M, no)):
                by_rows.setdefault(tuple(int(r) for r in np.flatnonzero(row_used)), []).append(j)
            A = _constant_jacobian(ca.vec(b.inputs), w, p)
            for rows, cols in by_rows.items():
                if not rows:
                    continue
                A_g = A[[j * nv + i for j in cols for i in range(nv)], :]
                jac, hess = node_evaluators(model, list(rows), hessian)
                self.groups.append(_Group(k, cols, list(rows), A_g, jac, hess))
                iz += [offset + j * no + r for j in cols for r in rows]
            offset += no * M

        lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", ng)
        lag = lam_f * fo + ca.dot(lam_g, go)
        grad_w, grad_z_all = ca.gradient(lag, ws), ca.gradient(lag, zs)
        grad_z = _rows(grad_z_all, iz)
        outer_grad = [fo, ca.jacobian(fo, ws).T, _rows(ca.jacobian(fo, zs).T, iz)]  # sparse
        outer_jac = [go, ca.jacobian(go, ws), _cols(ca.jacobian(go, zs), iz)]
        lf, lg = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", ng)

        z_jac, D = self._jacobian()  # one expression, evaluated by each derivative function
        fv, fw, fz = self._outer("outer_grad", [ws, ps, zs], outer_grad, [w, p])
        grad = fw + ca.mtimes(D.T, fz) if fz.nnz() else fw
        # dense: the solver reads the gradient as a full vector
        self.grad_f = ca.Function("nlp_grad_f", [w, p], [fv, ca.densify(grad)])

        gv, gw, gz = self._outer("outer_jac", [ws, ps, zs], outer_jac, [w, p], z_jac)
        self.jac_g = ca.Function("nlp_jac_g", [w, p], [gv, gw + ca.mtimes(gz, D)])

        self.hess_lag = None
        if not hessian:  # a quasi-Newton solve: IPOPT approximates the Hessian itself
            return
        # the gradients once (ca.hessian would take grad_w anew): the symmetric colouring of a
        # Hessian, as the duration couples every node
        outer_hess = [
            ca.jacobian(grad_w, ws, {"symmetric": True}),
            _cols(ca.jacobian(grad_w, zs), iz),
            _cols(_rows(ca.jacobian(grad_z_all, zs), iz), iz),
            grad_z,
        ]
        Hww, Hwz, Hzz, mu = self._outer("outer_hess", [ws, ps, zs, lam_f, lam_g], outer_hess, [w, p, lf, lg])
        H = Hww + self._node_hessians(mu)
        if Hwz.nnz() or Hzz.nnz():
            cross = ca.mtimes(Hwz, D)
            H = H + cross + cross.T + ca.mtimes([D.T, Hzz, D])
        self.hess_lag = ca.Function("nlp_hess_l", [w, p, lf, lg], [ca.triu(H)])

    def options(self) -> dict:
        """The ``nlpsol`` options that hand these derivatives to the solver."""
        given = {"grad_f": self.grad_f, "jac_g": self.jac_g, "hess_lag": self.hess_lag}
        return {k: v for k, v in given.items() if v is not None}

    # --- pieces ---------------------------------------------------------------------------------
    def _outer(self, name, sx_inputs, sx_outputs, mx_inputs, z_value=None):
        """Evaluate outer derivatives at the real node outputs, or at zero where they do not
        depend on them (the node outputs are then not evaluated at all for this function)."""
        fn = ca.Function(name, sx_inputs, sx_outputs)
        depends = any(ca.depends_on(o, self._zs) for o in sx_outputs if o.numel())
        if z_value is None:
            z_value = self.z_real if depends else ca.DM.zeros(self._zs.numel())
        return fn.call([mx_inputs[0], mx_inputs[1], z_value, *mx_inputs[2:]])

    def _jacobian(self):
        """The node outputs (zero where no expression reads them) and ``D = dz_used/dw``, from one
        mapped call of the node Jacobian per group of nodes."""
        nv, no = self.phi.size1_in(0), self.phi.size1_out(0)
        outputs = [ca.MX(no, b.symbol.shape[1]) for b in self.blocks]
        parts = []
        for g in self.groups:
            b = self.blocks[g.block]
            o, J = _mapped(g.jac, len(g.cols))(b.inputs[:, g.cols], b.params[:, g.cols])
            outputs[g.block] = outputs[g.block] + ca.mtimes(o, _selector(g.cols, b.symbol.shape[1]))
            parts.append(ca.mtimes(_block_diagonal(J, nv), g.A))
        D = ca.vertcat(*parts) if parts else ca.MX(0, self.w.numel())
        return ca.vertcat(*[ca.vec(o) for o in outputs]), D

    def _node_hessians(self, mu) -> ca.MX:
        """``sum_g A_g' blockdiag(hess_v(mu_j' phi_rows)) A_g`` over the groups of nodes."""
        nv, total, offset = self.phi.size1_in(0), ca.MX(self.w.numel(), self.w.numel()), 0
        for g in self.groups:
            b, n, nr = self.blocks[g.block], len(g.cols), len(g.rows)
            mu_g = ca.reshape(mu[offset : offset + nr * n], nr, n)
            offset += nr * n
            H = _mapped(g.hess, n)(b.inputs[:, g.cols], b.params[:, g.cols], mu_g)
            total = total + ca.mtimes([g.A.T, _block_diagonal(H, nv), g.A])
        return total


@dataclass
class _Group:
    """Nodes ``cols`` of phase block ``block`` that read the node outputs ``rows``: their input map
    ``A`` (rows of d vec(V)/dw) and the node Jacobian and Hessian of those rows."""

    block: int
    cols: list[int]
    rows: list[int]
    A: ca.DM
    jac: ca.Function
    hess: ca.Function | None


def _selector(cols: list[int], M: int) -> ca.DM:
    """The constant (len(cols) x M) matrix that places columns ``cols`` among M."""
    S = np.zeros((len(cols), M))
    S[np.arange(len(cols)), cols] = 1.0
    return ca.sparsify(ca.DM(S))


def _node_derivatives(phi: ca.Function, rows: list[int]) -> tuple[ca.Function, ca.Function]:
    """One node's ``(v, p) -> (o, do_rows/dv)`` and Lagrangian Hessian ``(v, p, mu) ->
    hess_v(mu' o_rows)``."""
    v = ca.SX.sym("v", phi.size1_in(0))
    q = ca.SX.sym("q", phi.size1_in(1))
    mu = ca.SX.sym("mu", len(rows))
    o = phi(v, q)
    used = o[rows] if rows else ca.SX(0, 1)
    jac = ca.Function("node_jac", [v, q], [o, ca.jacobian(used, v)])
    hess = ca.Function("node_hess", [v, q, mu], [ca.hessian(ca.dot(mu, used), v)[0]])
    return jac, hess


def _rows(m, idx):
    return m[idx, :] if idx else ca.SX(0, m.shape[1])


def _cols(m, idx):
    return m[:, idx] if idx else ca.SX(m.shape[0], 0)


def _constant_jacobian(expr: ca.MX, w: ca.MX, p: ca.MX) -> ca.DM:
    """d expr / dw of an expression linear in w (evaluated at w = 0), as a sparse constant."""
    jac = ca.Function("node_inputs", [w, p], [ca.jacobian(expr, w)])
    return ca.sparsify(jac(np.zeros(w.numel()), np.zeros(p.numel())))


def _block_diagonal(blocks: ca.MX, width: int) -> ca.MX:
    """The block-diagonal matrix of the blocks side by side in ``blocks`` (each ``width`` wide)."""
    return ca.diagcat(*ca.horzsplit(blocks, width))
