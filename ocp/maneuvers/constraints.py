"""Constraint blocks and the objective of a maneuver's NLP, and the report of violated constraints.

Every constraint other than a variable bound is a named :class:`Block`: rows named after the
variables or expressions they constrain, columns at normalised phase times, bounds in SI units and a
scale per row (the NLP sees ``value / scale``). The same bookkeeping turns a last iterate back into
named violations and path-constraint series for plots.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ocp.core.errors import InputError
from ocp.maneuvers.phase import Expression

INF = math.inf
REPORTED_VIOLATIONS = 5
VIOLATION_FLOOR = 1e-6  # scaled violations below this are not reported


@dataclass
class Block:
    """Rows (names) x columns (normalised phase times) of constraints, SI bounds, row scales."""

    name: str
    phase: int
    rows: list[str]
    s: np.ndarray
    scale: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    start: int
    path: bool = False

    @property
    def size(self) -> int:
        return len(self.rows) * self.s.size


class ConstraintSet:
    """The named constraint blocks of one maneuver NLP, its user expressions and its objective.

    ``scale(variable)`` gives the scale of a state, control or output (the NLP's own rule). Phases
    are added with :meth:`add_phase` and linked with :meth:`link`; ``g`` is then the stacked scaled
    constraint vector and ``blocks`` its named rows.
    """

    def __init__(self, model, maneuver, scale: Callable[[object], float]):
        self.model = model
        self.maneuver = maneuver
        self.scale = scale
        self.blocks: list[Block] = []
        self._g: list = []
        self._ng = 0

    @property
    def g(self):
        """The scaled constraint expressions, stacked (an empty column when there are none)."""
        return ca.vertcat(*self._g) if self._g else ca.MX(0, 1)

    # --- constraint blocks ----------------------------------------------------------------------
    def _add(self, name, L, rows, expr, lower, upper, scale, s, path=False) -> None:
        s = np.atleast_1d(np.asarray(s, dtype=float))
        shape = (len(rows), s.size)
        scale = np.asarray(scale, dtype=float).reshape(-1)
        lower = np.broadcast_to(
            np.asarray(lower, dtype=float).reshape(-1, 1) if np.ndim(lower) == 1 else lower, shape
        )
        upper = np.broadcast_to(
            np.asarray(upper, dtype=float).reshape(-1, 1) if np.ndim(upper) == 1 else upper, shape
        )
        self.blocks.append(
            Block(name, L.index, list(rows), s, scale, np.array(lower), np.array(upper), self._ng, path)
        )
        self._g.append(ca.vec(ca.mtimes(ca.diag(ca.DM(1.0 / scale)), expr)))
        self._ng += shape[0] * shape[1]

    def _symbols(self):
        """SX symbols by name for user expressions: states, controls, parameters, outputs, time."""
        m = self.model
        x, u = ca.SX.sym("x", len(m.states)), ca.SX.sym("u", len(m.controls))
        p, y, t = ca.SX.sym("p", len(m.parameters)), ca.SX.sym("y", len(m.outputs)), ca.SX.sym("time")
        named = {}
        for vec, names in (
            (y, m.output_names),
            (p, m.parameter_names),
            (u, m.control_names),
            (x, m.state_names),
        ):
            named.update({n: vec[i] for i, n in enumerate(names)})
        named.setdefault("time", t)
        return x, u, p, y, t, named

    def _expression(self, expr, what: str):
        """A ca.Function (x, u, p, y, t) -> column for a user expression, and whether it uses outputs."""
        x, u, p, y, t, named = self._symbols()
        try:
            value = expr.fn(named)
        except (KeyError, TypeError, RuntimeError, NotImplementedError) as exc:
            raise InputError(f"{what} '{expr.name}' could not be built: {exc}") from None
        value = ca.SX(value) if isinstance(value, int | float) else value
        if not isinstance(value, ca.SX) or value.numel() == 0:
            raise InputError(f"{what} '{expr.name}' must return a CasADi expression of the named symbols")
        value = ca.vec(value)
        fn = ca.Function("expression_" + re.sub(r"\W", "_", expr.name), [x, u, p, y, t], [value])
        return fn, ca.depends_on(value, y)

    def _evaluate(self, L, fn, uses_y, cols):
        """Evaluate a (x, u, p, y, t) function at node columns ``cols`` (a slice or list)."""
        n = len(range(L.tr.num_nodes)[cols]) if isinstance(cols, slice) else len(cols)
        Y = L.outputs_at(self.model, cols) if uses_y else ca.DM.zeros(len(self.model.outputs), n)
        return fn.map(n)(L.X[:, cols], L.Ue[:, cols], L.P[:, cols], Y, L.t[:, cols])

    def add_phase(self, L) -> None:
        """The blocks of one phase (a :class:`ocp.maneuvers.nlp.PhaseLayout`)."""
        m, ph, tr = self.model, L.phase, L.tr
        defect = ca.mtimes(L.X, tr.A.T) - ca.mtimes(L.TF, tr.B.T)  # TF: duration x derivatives
        self._add("dynamics defect", L, m.state_names, defect, 0.0, 0.0, L.sx, tr.defect_nodes)
        outs = [n for n in ph.path_bounds if ph.kind_of(n) == "output"]
        if outs:
            idx = m.outputs.indices(outs)
            rng = np.array([ph.path_bounds[n] for n in outs])
            self._add(
                "path",
                L,
                outs,
                L.Y(m)[idx, :],
                rng[:, 0],
                rng[:, 1],
                [self.scale(m.outputs[n]) for n in outs],
                tr.nodes,
                path=True,
            )
        for expr in ph.constraints:
            fn, uses_y = self._expression(expr, "path constraint")
            values = self._evaluate(L, fn, uses_y, slice(None))
            rows = (
                [expr.name] if values.shape[0] == 1 else [f"{expr.name}[{i}]" for i in range(values.shape[0])]
            )
            self._add(
                "path",
                L,
                rows,
                values,
                expr.lower,
                expr.upper,
                [_expr_scale(expr)] * len(rows),
                tr.nodes,
                path=True,
            )
        for where, col, s in (("initial", 0, 0.0), ("final", -1, 1.0)):
            conditions = ph.initial_conditions if where == "initial" else ph.final_conditions
            outs = [n for n in conditions if n in m.outputs and n not in m.states and n not in m.controls]
            if outs:
                idx = m.outputs.indices(outs)
                y = L.outputs_at(m, [col])
                rng = np.array([conditions[n] for n in outs])
                self._add(
                    where, L, outs, y[idx], rng[:, 0], rng[:, 1], [self.scale(m.outputs[n]) for n in outs], s
                )
            for kind, expr in ph.boundary_constraints:
                if kind == where:
                    fn, uses_y = self._expression(expr, f"{where} condition")
                    values = self._evaluate(L, fn, uses_y, [L.tr.num_nodes - 1 if col == -1 else 0])
                    rows = (
                        [expr.name]
                        if values.shape[0] == 1
                        else [f"{expr.name}[{i}]" for i in range(values.shape[0])]
                    )
                    self._add(
                        where, L, rows, values, expr.lower, expr.upper, [_expr_scale(expr)] * len(rows), s
                    )
        if tr.name == "lgr":  # final controls are extrapolated: condition them and keep them in bounds
            rows, lo, hi = [], [], []
            for i, n in enumerate(m.control_names):
                clo, chi = ph.final_conditions.get(n, (-INF, INF))
                a, b = max(clo, L.model_u_lo[i]), min(chi, L.model_u_hi[i])
                if a > b:
                    raise InputError(
                        f"phase '{ph.name}': final {n} in [{clo:g}, {chi:g}] is outside its bounds"
                    )
                if math.isfinite(a) or math.isfinite(b):
                    rows.append(n)
                    lo.append(a)
                    hi.append(b)
            if rows:
                idx = m.controls.indices(rows)
                self._add("final", L, rows, L.Ue[idx, -1], lo, hi, L.su[idx], 1.0)
        if ph.rates:
            names = list(ph.rates)
            idx = m.controls.indices(names)
            rng = np.array([ph.rates[n] for n in names])
            scale = [
                max((abs(v) for v in ph.rates[n] if math.isfinite(v)), default=1.0) or 1.0 for n in names
            ]
            self._add(
                "rate",
                L,
                names,
                ca.mtimes(L.U[idx, :], tr.R.T) / L.T,
                rng[:, 0],
                rng[:, 1],
                scale,
                tr.rate_nodes,
            )
        continuous = m.control_names if ph.control_continuity else list(ph.rates)
        if continuous and tr.C is not None:
            idx = m.controls.indices(continuous)
            self._add(
                "control continuity",
                L,
                continuous,
                ca.mtimes(L.U[idx, :], tr.C.T),
                0.0,
                0.0,
                L.su[idx],
                tr.starts[1:],
            )

    def link(self, prev, cur) -> None:
        """Continuity of the linked states from phase layout ``prev`` into ``cur``."""
        m = self.model
        rows = []
        for n in cur.phase.link:
            i = m.states.index(n)
            a_lo, a_hi = prev.x_lo[i, -1], prev.x_hi[i, -1]
            b_lo, b_hi = cur.x_lo[i, 0], cur.x_hi[i, 0]
            if max(a_lo, b_lo) > min(a_hi, b_hi):
                raise InputError(
                    f"phases '{prev.phase.name}' and '{cur.phase.name}': {n} must be continuous, but "
                    f"ends in [{a_lo:g}, {a_hi:g}] and starts in [{b_lo:g}, {b_hi:g}]"
                )
            if not (a_lo == a_hi == b_lo == b_hi):  # both ends fixed to one value: nothing to link
                rows.append(n)
        if rows:
            idx = m.states.indices(rows)
            expr = cur.X[idx, 0] - prev.X[idx, -1]
            self._add(
                f"link {prev.phase.name}->{cur.phase.name}", cur, rows, expr, 0.0, 0.0, cur.sx[idx], 0.0
            )
        self._link_controls(prev, cur)

    def _link_controls(self, prev, cur) -> None:
        """Controls continuous across the boundary: the previous phase's end value (for LGR its
        polynomial's extrapolation) equals this phase's first. Linked: the phase's
        ``link_controls`` and every control rate-limited in either phase (a jump is an infinite rate)."""
        m = self.model
        wanted = set(cur.phase.link_controls) | set(cur.phase.rates) | set(prev.phase.rates)
        rows = []
        for n in m.control_names:
            if n not in wanted:
                continue
            i = m.controls.index(n)
            end_lo, end_hi = prev.phase.final_conditions.get(n, (-INF, INF))
            a_lo, a_hi = max(prev.u_lo[i, -1], end_lo), min(prev.u_hi[i, -1], end_hi)
            b_lo, b_hi = cur.u_lo[i, 0], cur.u_hi[i, 0]
            if max(a_lo, b_lo) > min(a_hi, b_hi):
                raise InputError(
                    f"phases '{prev.phase.name}' and '{cur.phase.name}': control {n} must be continuous, "
                    f"but ends in [{a_lo:g}, {a_hi:g}] and starts in [{b_lo:g}, {b_hi:g}]; give "
                    f"link_controls without {n} to let it jump"
                )
            if not (a_lo == a_hi == b_lo == b_hi):
                rows.append(n)
        if rows:
            idx = m.controls.indices(rows)
            expr = cur.U[idx, 0] - prev.Ue[idx, -1]
            self._add(
                f"control link {prev.phase.name}->{cur.phase.name}",
                cur,
                rows,
                expr,
                0.0,
                0.0,
                cur.su[idx],
                0.0,
            )

    # --- objective ------------------------------------------------------------------------------
    def objective(self, layouts):
        """(objective expression, its reference scale) over the phase layouts."""
        m, J, ref = self.model, 0, 0.0
        by_name = {L.phase.name: L for L in layouts}
        for term in self.maneuver.objective:
            w = term.weight
            if term.kind == "time":
                J += w * sum(L.T for L in layouts)
                ref += abs(w) * sum(L.sT for L in layouts)
            elif term.kind == "fuel":
                i = m.states.index(term.target)
                J += w * (layouts[0].X[i, 0] - layouts[-1].X[i, -1])
                ref += abs(w) * layouts[0].sx[i]
            elif term.kind == "final":
                L = by_name[term.phase] if term.phase else layouts[-1]
                value, scale = self._value(L, term.target, [L.tr.num_nodes - 1])
                J += w * value
                ref += abs(w) * scale
            else:
                for L in [by_name[term.phase]] if term.phase else layouts:
                    if term.kind == "effort":
                        integrand = 0
                        for n, cw, ref_value in term.weights:
                            i = m.controls.index(n)
                            integrand += (
                                cw * ((L.Ue[i, :] - ref_value) / self.scale_of_model(m.controls[n])) ** 2
                            )
                        scale = sum(abs(cw) for _, cw, _ in term.weights)
                    else:
                        integrand, scale = self._value(L, term.target, slice(None))
                    J += w * L.T * ca.mtimes(integrand, ca.DM(L.tr.weights))
                    ref += abs(w) * scale * L.sT
        return J, (self.maneuver.objective_scale or ref or 1.0)

    @staticmethod
    def scale_of_model(var) -> float:
        return abs(var.nominal) or 1.0

    def _value(self, L, target, cols):
        """A name or expression at node columns ``cols``: (row expression, scale)."""
        m = self.model
        if isinstance(target, str):
            kind = L.phase.kind_of(target)
            if kind == "state":
                i = m.states.index(target)
                return L.X[i, cols], L.sx[i]
            if kind == "control":
                i = m.controls.index(target)
                return L.Ue[i, cols], L.su[i]
            return L.outputs_at(m, cols)[m.outputs.index(target), :], self.scale(m.outputs[target])
        fn, uses_y = self._expression(Expression(target, -INF, INF, "objective"), "objective")
        values = self._evaluate(L, fn, uses_y, cols)
        if values.shape[0] != 1:
            raise InputError("an objective expression must be scalar")
        return values, 1.0

    def _times(self, b: Block, durations, phases) -> np.ndarray:
        ph = phases[b.phase] if phases else None
        t0 = ph.t0 if ph else self.maneuver.t0 + sum(durations[: b.phase])
        return t0 + durations[b.phase] * b.s

    def violations(self, g, durations, count: int = REPORTED_VIOLATIONS) -> list[dict]:
        """The ``count`` constraints most violated at ``g`` (scaled values), largest first, in SI; one
        entry (its worst node) per named constraint."""
        worst: dict[tuple, dict] = {}
        for b in self.blocks:
            vals = (
                g[b.start : b.start + b.size].reshape((len(b.rows), b.s.size), order="F") * b.scale[:, None]
            )
            viol = np.maximum(b.lower - vals, vals - b.upper)
            viol = np.maximum(viol, 0.0) / b.scale[:, None]
            t = self._times(b, durations, None)
            for i in range(len(b.rows)):
                j = int(np.argmax(viol[i]))
                key = (b.name, b.rows[i], b.phase)
                if viol[i, j] > VIOLATION_FLOOR and (
                    key not in worst or viol[i, j] > worst[key]["scaled_violation"]
                ):
                    worst[key] = {
                        "constraint": f"{b.name} {b.rows[i]}",
                        "phase": self.maneuver.phases[b.phase].name,
                        "time": float(t[j]),
                        "value": float(vals[i, j]),
                        "lower": float(b.lower[i, j]),
                        "upper": float(b.upper[i, j]),
                        "scaled_violation": float(viol[i, j]),
                    }
        return sorted(worst.values(), key=lambda r: -r["scaled_violation"])[:count]

    def series(self, g, phases, layouts) -> list[dict]:
        """Path constraints with their bounds, for plots: output and expression blocks, and the
        states and controls with user bounds."""
        out, durations = [], [p.duration for p in phases]
        for b in self.blocks:
            if not b.path:
                continue
            vals = (
                g[b.start : b.start + b.size].reshape((len(b.rows), b.s.size), order="F") * b.scale[:, None]
            )
            t = self._times(b, durations, phases)
            for i, r in enumerate(b.rows):
                out.append(
                    {
                        "name": r,
                        "phase": phases[b.phase].name,
                        "time": t,
                        "value": vals[i],
                        "lower": float(b.lower[i, 0]),
                        "upper": float(b.upper[i, 0]),
                    }
                )
        for ph, L in zip(phases, layouts, strict=True):
            for n, (lo, hi) in L.phase.path_bounds.items():
                if n in self.model.states or n in self.model.controls:
                    series = ph.states.get(n, ph.controls.get(n))
                    out.append(
                        {
                            "name": n,
                            "phase": ph.name,
                            "time": ph.time,
                            "value": series,
                            "lower": lo,
                            "upper": hi,
                        }
                    )
        return out


def _expr_scale(expr) -> float:
    if expr.scale:
        return expr.scale
    finite = [abs(v) for v in (expr.lower, expr.upper) if math.isfinite(v) and v != 0]
    return max(finite) if finite else 1.0
