"""The NLP of a maneuver: decision variables, named constraint blocks, objective, IPOPT.

Per phase the decision variables are the scaled state nodes ``X / s_x`` (states x nodes), the scaled
control nodes ``U / s_u`` and the scaled duration ``T / s_T``. The dynamics, outputs and path
expressions are evaluated once per node with ``Function.map``; the transcription's sparse matrices
(:mod:`ocp.maneuvers.collocation`) turn them into defects, integrals and rates. Bounds on states and controls,
and boundary conditions on them, are variable bounds; everything else is a named block of
constraints whose rows carry names and whose columns carry times, so that a failed solve can report
the constraints most violated at the last iterate in SI units.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from ocp.core import interrupts
from ocp.core.errors import InputError, SolveError
from ocp.core.limits import MANEUVER_WALL_TIME_S
from ocp.core.linear_algebra import MUMPS_OPTIONS, single_blas_thread
from ocp.maneuvers.constraints import ConstraintSet
from ocp.maneuvers.guess import duration_guess, phase_guess
from ocp.maneuvers.iterations import IterationMonitor
from ocp.maneuvers.node_derivatives import NodeBlock, NodeDerivatives
from ocp.maneuvers.regularization import DEFAULT_WEIGHT, rate_penalty
from ocp.maneuvers.solution import ManeuverSolution
from ocp.maneuvers.trajectory import PhaseTrajectory

#: IPOPT options of a warm start: begin at the given primal and dual values, barely pushed inside
#: their bounds, with a small barrier parameter (the start is already near the optimum)
WARM_START_OPTIONS = {
    "warm_start_init_point": "yes",
    "warm_start_bound_push": 1e-9,
    "warm_start_bound_frac": 1e-9,
    "warm_start_slack_bound_push": 1e-9,
    "warm_start_slack_bound_frac": 1e-9,
    "warm_start_mult_bound_push": 1e-9,
    "mu_init": 1e-6,
}


def variable_scale(maneuver, var) -> float:
    """The scale of a state, control or output in ``maneuver``: its ``scales`` entry, else the
    variable's nominal magnitude (1 where that is 0)."""
    s = maneuver.scales.get(var.name, abs(var.nominal))
    return s if s > 0 else 1.0


class PhaseLayout:
    """The symbols, scales and bounds of one phase."""

    def __init__(self, nlp: ManeuverNLP, index: int, phase, mesh, t0):
        model = nlp.model
        self.phase, self.index = phase, index
        self.tr = tr = mesh.transcription(phase.transcription)
        nx, nu, M, Mu = len(model.states), len(model.controls), tr.num_nodes, tr.num_controls
        self.sx = np.array([nlp.scale(v) for v in model.states])
        self.su = np.array([nlp.scale(v) for v in model.controls])
        self.T_guess = duration_guess(phase)
        self.sT = nlp.maneuver.scales.get("time", self.T_guess)
        self.Xs = ca.MX.sym(f"{phase.name}_X", nx, M)
        self.Us = ca.MX.sym(f"{phase.name}_U", nu, Mu)
        self.Ts = ca.MX.sym(f"{phase.name}_T")
        self.X = ca.mtimes(ca.diag(ca.DM(self.sx)), self.Xs)
        self.U = ca.mtimes(ca.diag(ca.DM(self.su)), self.Us) if nu else ca.MX(0, Mu)
        self.T = self.Ts * self.sT
        self.t0 = t0
        self.Ue = ca.mtimes(self.U, tr.E) if nu else ca.MX(0, M)
        self.P = ca.repmat(nlp.P, 1, M)
        self.t = t0 + self.T * ca.DM(tr.nodes).T
        if nlp.derivatives == "nodes":
            # a symbol stands for the node outputs (duration x derivatives over outputs); the NLP's
            # derivatives are assembled from one node's (ocp.maneuvers.node_derivatives)
            self.node_symbol = ca.MX.sym(f"{phase.name}_O", nx + len(model.outputs), M)
            self.TF, self._Y = self.node_symbol[:nx, :], self.node_symbol[nx:, :]
            self.node_inputs = ca.vertcat(self.X, self.Ue, ca.repmat(self.T, 1, M))
        else:
            # one mapped call gives the derivatives and the outputs: the two share their
            # expressions (air data, forces), which are then evaluated once per node
            F, self._Y = model.dynamics_and_outputs.map(M)(self.X, self.Ue, self.P)
            self.TF = self.T * F
        self.x_lo, self.x_hi = nlp.path_bounds(phase, model.states, M)
        self.u_lo, self.u_hi = nlp.path_bounds(phase, model.controls, Mu)
        self.model_u_lo, self.model_u_hi = self.u_lo[:, 0].copy(), self.u_hi[:, 0].copy()

    def Y(self, model):
        """The outputs at every node (built once)."""
        if self._Y is None:
            self._Y = model.output_function.map(self.tr.num_nodes)(self.X, self.Ue, self.P)
        return self._Y

    def outputs_at(self, model, cols):
        """The outputs at node columns ``cols`` (a slice or a list); one node is evaluated alone."""
        if isinstance(cols, list) and len(cols) == 1 and self._Y is None:
            c = cols[0]
            return model.output_function(self.X[:, c], self.Ue[:, c], self.P[:, c])
        return self.Y(model)[:, cols]


class ManeuverNLP:
    """Transcribe a :class:`ocp.maneuvers.problem.Maneuver` on the given meshes (one per phase) and solve it."""

    def __init__(self, maneuver, meshes: dict, options: dict, progress=None, mesh_index: int = 0):
        """``progress``, a callable, receives a dict per IPOPT iteration
        (:class:`~ocp.maneuvers.iterations.IterationMonitor`, with ``"mesh": mesh_index``)."""
        start = time.perf_counter()
        self.mesh_index = mesh_index
        self.maneuver = maneuver
        self.model = model = maneuver.model
        self.options = options
        self.p_value = model.parameter_array(maneuver.parameters)
        self.P = ca.MX.sym("p", len(model.parameters))
        self.derivatives = self._derivative_mode()
        self.constraints = ConstraintSet(model, maneuver, self.scale)
        self.layouts: list[PhaseLayout] = []
        t0 = maneuver.t0
        for i, phase in enumerate(maneuver.phases):
            layout = PhaseLayout(self, i, phase, meshes[phase.name], t0)
            self._boundary_bounds(layout)
            self.layouts.append(layout)
            t0 = layout.t0 + layout.T
        for layout in self.layouts:
            self.constraints.add_phase(layout)
        for prev, cur in zip(self.layouts, self.layouts[1:], strict=False):
            self.constraints.link(prev, cur)
        self.J, J_ref = self.constraints.objective(self.layouts)
        self.regularization_weight = getattr(maneuver, "regularization", DEFAULT_WEIGHT)
        J_reg = rate_penalty(self.layouts, self.regularization_weight, J_ref)
        w = [ca.vertcat(ca.vec(L.Xs), ca.vec(L.Us), L.Ts) for L in self.layouts]
        w, g, f = ca.vertcat(*w), self.constraints.g, (self.J + J_reg) / J_ref
        self._derivative_options = {}
        if self.derivatives == "nodes":
            blocks = [NodeBlock(L.node_inputs, L.node_symbol, L.P) for L in self.layouts]
            exact = self.options.get("hessian", "exact") == "exact"
            nodes = NodeDerivatives(model, w, self.P, blocks, [f, g, self.J, J_reg], hessian=exact)
            f, g, self.J, J_reg = nodes.outputs
            self._derivative_options = nodes.options()
        nlp = {"x": w, "p": self.P, "f": f, "g": g}
        self.J_function = ca.Function("objective", [w, self.P], [self.J, J_reg])
        self.monitor = None
        if progress is not None:
            self.monitor = IterationMonitor("iterations", progress, J_ref, {"mesh": mesh_index})
        self.solver = self._solver(nlp)
        self._nlp = nlp
        self._warm_solver = None
        if self.monitor is not None:
            self.monitor.solver = self.solver
        self.build_time_s = time.perf_counter() - start

    # --- scales and bounds ----------------------------------------------------------------------
    def scale(self, var) -> float:
        return variable_scale(self.maneuver, var)

    def path_bounds(self, phase, schema, columns: int) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = schema.lower.copy(), schema.upper.copy()
        for i, n in enumerate(schema.names):
            if n in phase.path_bounds:
                blo, bhi = phase.path_bounds[n]
                lo[i], hi[i] = max(lo[i], blo), min(hi[i], bhi)
                if lo[i] > hi[i]:
                    raise InputError(
                        f"phase '{phase.name}': the bounds on {n} [{blo:g}, {bhi:g}] do not "
                        f"overlap the model's limits [{schema[n].lower:g}, {schema[n].upper:g}]"
                    )
        return np.repeat(lo.reshape(-1, 1), columns, 1), np.repeat(hi.reshape(-1, 1), columns, 1)

    def _boundary_bounds(self, L: PhaseLayout) -> None:
        """Boundary conditions on states (first/last node) and initial controls become variable bounds."""
        ph, model = L.phase, self.model
        items = [
            (ph.initial_conditions, L.x_lo, L.x_hi, 0, "initial", model.states),
            (ph.final_conditions, L.x_lo, L.x_hi, -1, "final", model.states),
            (ph.initial_conditions, L.u_lo, L.u_hi, 0, "initial", model.controls),
        ]
        if L.tr.name == "trapezoidal":
            items.append((ph.final_conditions, L.u_lo, L.u_hi, -1, "final", model.controls))
        for conditions, lo, hi, col, where, schema in items:
            for n, (clo, chi) in conditions.items():
                if n not in schema:
                    continue
                i = schema.index(n)
                new_lo, new_hi = max(lo[i, col], clo), min(hi[i, col], chi)
                if new_lo > new_hi:
                    raise InputError(
                        f"phase '{ph.name}': {where} {n} in [{clo:g}, {chi:g}] is outside its "
                        f"bounds [{lo[i, col]:g}, {hi[i, col]:g}]"
                    )
                lo[i, col], hi[i, col] = new_lo, new_hi

    def refresh_bounds(self) -> None:
        """Recompute the variable bounds from the phases as they are now (a re-plan changes the
        initial state); the constraint structure stays."""
        for L in self.layouts:
            L.x_lo, L.x_hi = self.path_bounds(L.phase, self.model.states, L.tr.num_nodes)
            L.u_lo, L.u_hi = self.path_bounds(L.phase, self.model.controls, L.tr.num_controls)
            self._boundary_bounds(L)

    # --- solver ---------------------------------------------------------------------------------
    def warm_solver(self):
        """The same NLP with IPOPT set to start from given primal and dual values (built once)."""
        if self._warm_solver is None:
            self._warm_solver = self._solver(self._nlp, WARM_START_OPTIONS)
        return self._warm_solver

    def _solver(self, nlp, extra: dict | None = None):
        o = self.options
        ipopt = {
            "print_level": 0,
            "sb": "yes",
            "max_iter": int(o["max_iterations"]),
            "tol": o["tolerance"],
            "hessian_approximation": o["hessian"],
            "mu_strategy": "adaptive",
            "max_wall_time": MANEUVER_WALL_TIME_S,  # documented limit; ipopt= may override it
            **MUMPS_OPTIONS,
        }
        ipopt.update(extra or {})
        ipopt.update(o["ipopt"])
        opts = {
            "ipopt": ipopt,
            "print_time": False,
            "expand": self.derivatives == "expand",
            "error_on_fail": False,
            "calc_lam_p": False,  # the parameters' multipliers are not used: do not build them
            **self._derivative_options,
        }
        if self.monitor is not None:
            opts["iteration_callback"] = self.monitor
        try:
            solver = ca.nlpsol("maneuver", "ipopt", nlp, opts)
        except RuntimeError as exc:
            raise InputError(f"cannot build the IPOPT solver: {str(exc).splitlines()[-1]}") from None
        single_blas_thread()
        return solver

    def _derivative_mode(self) -> str:
        """How the NLP's derivatives are built: ``"nodes"`` (assembled from one node's symbolic
        derivatives, mapped: fast to build and to evaluate; the default for SX models),
        ``"expand"`` (the whole NLP expanded to one SX graph and differentiated; ``expand=True``)
        or ``"mx"`` (CasADi's MX derivatives; ``expand=False``, and models that are not SX)."""
        m = self.model
        possible = all(f.is_a("SXFunction") for f in (m.dynamics, m.output_function, m.dynamics_and_outputs))
        choice = self.options.get("expand")
        if not possible or choice is False:
            return "mx"
        return "expand" if choice else "nodes"

    def _bounds(self):
        lbx, ubx = [], []
        for L in self.layouts:
            lo_T, hi_T = L.phase.duration
            lbx += [(L.x_lo / L.sx[:, None]).ravel("F"), (L.u_lo / L.su[:, None]).ravel("F"), [lo_T / L.sT]]
            ubx += [(L.x_hi / L.sx[:, None]).ravel("F"), (L.u_hi / L.su[:, None]).ravel("F"), [hi_T / L.sT]]
        lbg = [(b.lower / b.scale[:, None]).ravel("F") for b in self.constraints.blocks]
        ubg = [(b.upper / b.scale[:, None]).ravel("F") for b in self.constraints.blocks]
        cat = lambda parts: np.concatenate(parts) if parts else np.zeros(0)  # noqa: E731
        return cat(lbx), cat(ubx), cat(lbg), cat(ubg)

    def initial_guess(self, previous=None) -> np.ndarray:
        parts, end = [], None
        names = [p.name for p in previous.phases] if previous is not None else []
        for L in self.layouts:
            if L.phase.name in names:
                prev = previous.phases[names.index(L.phase.name)]
                T = float(np.clip(prev.duration, *L.phase.duration))
                x, _, _ = prev.evaluate(prev.t0 + prev.duration * L.tr.nodes)
                _, _, u = prev.evaluate(prev.t0 + prev.duration * L.tr.control_nodes)
                X = np.clip(x, L.x_lo, L.x_hi)
                U = np.clip(u, L.u_lo, L.u_hi)
            else:
                T = L.T_guess
                X, U = phase_guess(
                    L.phase, L.tr, T, (L.x_lo, L.x_hi), (L.u_lo, L.u_hi), self.maneuver.parameters, end
                )
            end = dict(zip(self.model.state_names, X[:, -1], strict=True))
            parts += [(X / L.sx[:, None]).ravel("F"), (U / L.su[:, None]).ravel("F"), [T / L.sT]]
        return np.concatenate(parts)

    def solve(
        self, previous=None, *, on_failure: str = "raise", callback=None, warm: dict | None = None
    ) -> ManeuverSolution:
        """Solve from ``previous`` (a solution, as a primal guess) or the phases' guesses; with
        ``warm`` (``{"w", "lam_x", "lam_g"}`` of an earlier solve of this NLP) from those primal and
        dual values, with IPOPT's warm-start options."""
        lbx, ubx, lbg, ubg = self._bounds()
        if warm is not None:
            solver = self.warm_solver()
            start_values = {
                "x0": np.clip(warm["w"], lbx, ubx),
                "lam_x0": warm["lam_x"],
                "lam_g0": warm["lam_g"],
            }
        else:
            solver = self.solver
            start_values = {"x0": self.initial_guess(previous)}
        if self.monitor is not None:
            self.monitor.begin()
        start = time.perf_counter()
        res = solver(**start_values, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, p=self.p_value)
        wall = time.perf_counter() - start
        interrupts.raise_if_interrupted()  # a Ctrl-C that CasADi turned into a failed status
        if self.monitor is not None:
            self.monitor.raise_stored()  # what stopped IPOPT from inside the iteration callback
        stats = solver.stats()
        status = str(stats.get("return_status", "unknown"))
        if status == "Invalid_Option":
            raise InputError("IPOPT rejected an option; check the names and values given in ipopt=")
        # Solved_To_Acceptable_Level is a candidate, reported as such: the accuracy check decides
        success = bool(stats.get("success")) and status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
        w = np.asarray(res["x"]).reshape(-1)
        g = np.asarray(res["g"]).reshape(-1)
        solution = self._solution(w, g, status, success, int(stats.get("iter_count", 0)), wall)
        solution._nlp = self  # what a warm start of the same problem reuses
        solution._warm = {"w": w, "lam_x": np.asarray(res["lam_x"]).reshape(-1),
                          "lam_g": np.asarray(res["lam_g"]).reshape(-1)}  # fmt: skip
        if callback is not None:
            callback(
                {
                    "event": "solve",
                    "mesh": self.mesh_index,
                    "status": status,
                    "success": success,
                    "iterations": solution.iterations,
                    "objective": solution.objective,
                    "solve_time_s": wall,
                    "build_time_s": self.build_time_s,
                }
            )
        if not success and on_failure == "raise":
            raise failure_error(solution)
        return solution

    def _solution(self, w, g, status, success, iterations, wall) -> ManeuverSolution:
        phases, offset = [], 0
        durations = []
        t0 = self.maneuver.t0
        for L in self.layouts:
            nx, M = L.Xs.shape
            nu, Mu = L.Us.shape
            X = w[offset : offset + nx * M].reshape((nx, M), order="F") * L.sx[:, None]
            offset += nx * M
            U = w[offset : offset + nu * Mu].reshape((nu, Mu), order="F") * L.su[:, None]
            offset += nu * Mu
            T = float(w[offset] * L.sT)
            offset += 1
            durations.append(T)
            phases.append(PhaseTrajectory(L.phase.name, self.model, L.tr, self.p_value, t0, T, X, U, L.sx))
            t0 += T
        objective, penalty = (float(v) for v in self.J_function(w, self.p_value))
        defects = [
            np.abs(g[b.start : b.start + b.size])
            for b in self.constraints.blocks
            if b.name == "dynamics defect"
        ]
        max_defect = float(max(np.max(d) for d in defects if d.size)) if defects else 0.0
        return ManeuverSolution(
            model=self.model,
            phases=phases,
            success=success,
            status=status,
            objective=objective,
            iterations=iterations,
            solve_time_s=wall,
            build_time_s=self.build_time_s,
            max_defect=max_defect,
            violations=[] if success else self.constraints.violations(g, durations),
            constraint_series=self.constraints.series(g, phases, self.layouts),
            rate_limits={ph.name: dict(ph.rates) for ph in self.maneuver.phases},
            phase_bounds={ph.name: dict(ph.path_bounds) for ph in self.maneuver.phases},
            regularization=penalty,
            regularization_weight=self.regularization_weight,
        )


def failure_error(solution: ManeuverSolution) -> SolveError:
    """The SolveError of a failed or inaccurate solution (with ``.solution`` attached)."""
    if solution.status in ("inaccurate", "singular"):
        err = SolveError(f"maneuver solve {solution.message}")
        err.status, err.violations, err.solution = solution.status, [], solution
        return err
    lines = [
        f"maneuver solve failed: IPOPT status '{solution.status}' after {solution.iterations} iterations"
    ]
    if solution.violations:
        lines.append("most violated constraints at the last iterate:")
        for v in solution.violations:
            lines.append(
                f"  {v['constraint']} (phase '{v['phase']}', t = {v['time']:.4g} s): value {v['value']:.6g}, "
                f"bounds [{v['lower']:.6g}, {v['upper']:.6g}]"
            )
    lines.append("try a longer or free duration, looser bounds, or a better initial guess")
    err = SolveError("\n".join(lines))
    err.status = solution.status
    err.violations = solution.violations
    err.solution = solution
    return err
