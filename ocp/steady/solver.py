"""Trim: solve a steady flight condition, warm or cold, and judge the answer.

The NLP is in :mod:`ocp.steady.problem`, the cold-start guess in :mod:`ocp.steady.guess`, the
condition in :mod:`ocp.steady.condition`, the judgement of an answer in :mod:`ocp.steady.judged`,
the result in :mod:`ocp.steady.result`.
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import dataclass

import numpy as np

from ocp.core import interrupts
from ocp.core.cache import cached
from ocp.core.casadi_messages import OVERCONSTRAINED, without_warning
from ocp.core.errors import TrimError
from ocp.core.model import Model
from ocp.core.registry import as_model
from ocp.steady.compiled_trim import compiled_trim, condition_matrix, condition_vector, covered_kind
from ocp.steady.condition import TrimCondition, make_condition, parameters_section
from ocp.steady.guess import initial_guess
from ocp.steady.judged import buffered, judged_point
from ocp.steady.newton import compiled_newton, newton_solve
from ocp.steady.problem import Structure, bounds, problem_for
from ocp.steady.result import TrimPoint
from ocp.steady.symbolic_trim import square_problem

#: largest scaled residual at the starting point that IPOPT is given: beyond it the squares IPOPT
#: forms overflow (its step computation can then loop without end), so the trim fails at once
START_RESIDUAL_LIMIT = 1e150


METHODS = ("auto", "newton", "ipopt")


def trim(
    model: Model,
    speed: float | None = None,
    *,
    guess: TrimPoint | None = None,
    method: str = "auto",
    **condition,
) -> TrimPoint:
    """Trim ``model`` (a model or a registered name) at a steady flight condition.

        Returns a :class:`~ocp.steady.result.TrimPoint` with ``success``; raises
        :class:`~ocp.core.errors.TrimError` (with the failed point as ``.trim_point``) when the condition
        cannot be trimmed: IPOPT failed or a steady residual exceeds ``RESIDUAL_TOLERANCE``. In a turn,
        ``sideslip`` replaces coordination; in straight flight it gives a steady sideslip with bank free.
        Controls that are neither fixed nor the model's trim controls stay at their defaults.

        Parameters
        ----------
        model : Model or str
        guess : TrimPoint, optional
            a trim to start from (warm start) instead of the physics guess
        method : {{"auto", "newton", "ipopt"}}
            "auto" solves a square trim (as many free unknowns as conditions) by Newton's method on
            the exact Jacobian and falls back to the IPOPT NLP when the system is not square, a
            limit would be active or Newton does not converge; "newton" or "ipopt" force one path.
            The result's ``method`` says which ran.
    {condition_parameters}
    """
    model = as_model(model)
    if speed is None:
        speed = model.reference_speed
    if method not in METHODS:
        from ocp.core.errors import UnknownNameError

        raise UnknownNameError("trim method", str(method), list(METHODS))
    cond = make_condition(model, speed=speed, **condition)
    return solve_condition(model, cond, guess, method)


trim.__doc__ = trim.__doc__.format(condition_parameters=parameters_section())


def solve_condition(
    model: Model, cond: TrimCondition, guess: TrimPoint | None = None, method: str = "auto"
) -> TrimPoint:
    """Solve a validated :class:`TrimCondition` (optionally warm-started from ``guess``) by Newton
    (square systems) or IPOPT; see :func:`trim` for ``method``."""
    # where the compiled Newton ran and did not trim it, the same Newton would not either: IPOPT
    # starts at once, from the physics guess the compiled Newton started from
    start = None
    if method != "ipopt" and guess is None:
        point, start = compiled_attempt(model, cond)
        if point is not None:
            return point
    tried = start is not None
    prepared = prepare(model, cond, guess, start)
    if prepared.invalid:
        return prepared.invalid_point(model)
    if method == "newton" and not prepared.square:
        raise TrimError(prepared.not_square_message(model))
    newton = None
    if prepared.square and (method == "newton" or (method == "auto" and not tried)):
        newton = newton_solve(prepared.problem, prepared.z0 / prepared.problem.scale, prepared.lbs, prepared.ubs,
                              prepared.pars)  # fmt: skip
    return finish(model, prepared, newton, method)


@dataclass
class Prepared:
    """A condition made ready to solve: its NLP, start (physics guess or warm start) and bounds (SI;
    ``lbs``/``ubs`` scaled), and whether it is a square system."""

    cond: TrimCondition
    problem: object
    z0: np.ndarray
    p: np.ndarray
    pars: np.ndarray
    lbx: np.ndarray
    ubx: np.ndarray
    invalid: bool

    @property
    def lbs(self) -> np.ndarray:
        return self.lbx / self.problem.scale

    @property
    def ubs(self) -> np.ndarray:
        return self.ubx / self.problem.scale

    @property
    def free(self) -> np.ndarray:
        return self.lbx != self.ubx

    @property
    def square(self) -> bool:
        return int(np.sum(self.free)) == len(self.problem.constraint_names)

    @property
    def overdetermined(self) -> bool:
        """More conditions than free unknowns: solvable only where the conditions agree."""
        return int(np.sum(self.free)) < len(self.problem.constraint_names)

    def invalid_point(self, model: Model) -> TrimPoint:
        stats = {"return_status": "Invalid_Starting_Point", "iter_count": 0}
        return judged_point(model, self, self.z0, stats, 0.0, "none")

    def not_square_message(self, model: Model) -> str:
        return (
            f"cannot trim {model.label} at {self.cond.describe()} by Newton's method: {int(np.sum(self.free))} "
            f"unknowns are free for {len(self.problem.constraint_names)} conditions (not a square system); use "
            "method='auto' or 'ipopt'"
        )


def _setup(model: Model, cond: TrimCondition):
    """What a condition fixes and frees: (fixed controls, the climb control if free, the NLP, the
    parameters, bounds, NLP parameters)."""
    trim_controls = list(model.default_trim_controls)
    fixed = dict(cond.fix)
    climb_control = model.climb_control
    if cond.climb_angle == "free" and climb_control not in fixed:
        fixed[climb_control] = model.controls[climb_control].default
    for name in model.control_names:
        if name not in trim_controls and name not in fixed:
            fixed[name] = model.controls[name].default
    free_controls = [c for c in model.control_names if c not in fixed]

    coordinated = (cond.turn_rate is not None or cond.bank is not None or cond.load_factor is not None) and (
        cond.sideslip is None and cond.roll_rate is None
    )
    if cond.roll_rate is not None:
        rotation = "roll_stability" if cond.roll_axis == "stability" else "roll_body"
    else:
        rotation = "euler"
    p = model.parameter_array(dict(cond.parameters))
    lbx, ubx = bounds(model, cond, fixed)
    nx = len(model.states)
    n_free = int(np.sum(lbx != ubx))
    n_constraints = 6 + (nx - 12) + 3 + 1 + int(coordinated) + int(cond.load_factor is not None)
    structure = Structure(
        rotation, coordinated, cond.load_factor is not None, regularize=n_free > n_constraints
    )
    problem = problem_for(model, structure)
    pars = np.concatenate([p, [cond.load_factor or 1.0]])
    return fixed, climb_control if climb_control in free_controls else None, problem, p, lbx, ubx, pars


def prepare(
    model: Model, cond: TrimCondition, guess: TrimPoint | None = None, start: np.ndarray | None = None
) -> Prepared:
    """The NLP, start and bounds of a condition (see :class:`Prepared`): from the warm start
    ``guess``, else from ``start`` (the physics guess as the compiled trim computed it, SI), else
    from the physics guess computed here."""
    fixed, climb_control, problem, p, lbx, ubx, pars = _setup(model, cond)
    nx, nu = len(model.states), len(model.controls)
    if guess is not None and guess.model in (model.label, model.name):
        x0 = model.states.to_array(guess.state)
        u0 = model.controls.to_array(guess.controls)
        aux0 = np.array(
            [guess.outputs.get("turn_rate", 0.0), guess.outputs["flight_path_angle"], cond.pull_up_rate or 0.0,
             cond.roll_rate or 0.0]
        )  # fmt: skip
        z_guess = np.concatenate([x0, u0, aux0])
        fixed_now = lbx == ubx  # the new condition's given values replace the guess's
        z_guess[fixed_now] = lbx[fixed_now]
        x0, u0, aux0 = z_guess[:nx], z_guess[nx : nx + nu], z_guess[nx + nu :]
    elif start is not None:
        x0, u0, aux0 = start[:nx], start[nx : nx + nu], start[nx + nu :]
    else:
        x0, u0, aux0 = initial_guess(model, cond, fixed, p, climb_control)
    z0 = np.clip(np.concatenate([x0, u0, aux0]), lbx, ubx)
    with np.errstate(all="ignore"):
        g0 = buffered(problem, "residuals", problem.residual_function)(z0 / problem.scale, pars)[0]
        g0 = g0 / problem.constraint_scales
    invalid = not (np.all(np.isfinite(z0)) and np.all(np.abs(g0) <= START_RESIDUAL_LIMIT))
    return Prepared(cond, problem, z0, p, pars, lbx, ubx, bool(invalid))


def finish(model: Model, prepared: Prepared, newton, method: str = "auto") -> TrimPoint:
    """The trim point of a prepared condition: Newton's answer ``newton`` = (scaled z, iterations,
    converged, seconds) when it converged (or ``method`` is "newton"), else the IPOPT NLP's."""
    if newton is not None:
        zs, iterations, converged, elapsed = newton
        if converged or method == "newton":
            stats = {
                "return_status": "Newton_Converged" if converged else "Newton_Failed",
                "iter_count": iterations,
            }
            return judged_point(model, prepared, zs * prepared.problem.scale, stats, elapsed, "newton")
    problem = prepared.problem
    solver = _ipopt_solver(model, prepared)
    quiet = without_warning(OVERCONSTRAINED) if prepared.overdetermined else contextlib.nullcontext()
    start = time.perf_counter()
    with quiet:  # the failure message names the counts (_failure_message)
        sol = solver(
            x0=prepared.z0 / problem.scale, lbx=prepared.lbs, ubx=prepared.ubs, lbg=0, ubg=0, p=prepared.pars
        )
    elapsed = time.perf_counter() - start
    interrupts.raise_if_interrupted()  # a Ctrl-C that CasADi turned into a failed status
    stats = solver.stats()
    z = np.asarray(sol["x"]).reshape(-1) * problem.scale
    return judged_point(model, prepared, z, stats, elapsed, "ipopt")


def _ipopt_solver(model: Model, prepared: Prepared):
    """The IPOPT solver of a prepared condition: for a kind the compiled trim covers (when its
    library is loaded or cached), the same NLP with the library's compiled derivatives; else the
    NLP's own (CasADi's virtual machine)."""
    kind = covered_kind(model, prepared.cond)
    fast = compiled_trim(model, kind, build=False) if kind is not None else None
    if fast is None:
        return prepared.problem.solver
    kind_problem = cached(model, ("square_problem", kind), lambda: square_problem(model, kind == "straight")[0],
                          per_thread=True)  # fmt: skip
    if kind_problem is prepared.problem:
        return fast.ipopt(kind, prepared.problem)
    return prepared.problem.solver


def compiled_setup(model: Model, kind: str, cond: TrimCondition):
    """(NLP, lbx, ubx, p, NLP parameters) of a condition of a compiled kind (SI)."""
    problem, LB, UB, P = compiled_setups(model, kind, [cond])
    return problem, LB[:, 0], UB[:, 0], P[:, 0], np.concatenate([P[:, 0], (1.0,)])


def compiled_setups(model: Model, kind: str, conditions) -> tuple:
    """(NLP, lbx, ubx, p) of conditions of a compiled kind, one column each (SI)."""
    problem, lbx, ubx, given = cached(model, ("compiled_trim_setup", kind), lambda: _template(model, kind),
                                      per_thread=True)  # fmt: skip
    n = len(conditions)
    LB, UB = np.repeat(lbx[:, None], n, axis=1), np.repeat(ubx[:, None], n, axis=1)
    # the given unknowns (V, h, psi, gamma[, omega]) are rows (speed, altitude, heading, climb
    # angle[, turn rate]) of the condition matrix
    LB[given] = UB[given] = condition_matrix(conditions)[[0, 1, 4, 2, 3][: len(given)]]
    arrays = cached(model, "parameter_arrays", dict, per_thread=True)  # conditions mostly share theirs
    keys = [c.parameters for c in conditions]
    wanted = set(keys)
    if len(arrays.keys() | wanted) > 64:  # a sweep over a parameter: keep few
        arrays.clear()
    for key in wanted - arrays.keys():
        arrays[key] = model.parameter_array(dict(key))
    if keys.count(keys[0]) == n:
        P = np.repeat(arrays[keys[0]][:, None], n, axis=1)
    else:
        P = np.column_stack([arrays[key] for key in keys])
    return problem, LB, UB, P


def _template(model: Model, kind: str):
    """The NLP and bounds of the conditions of a compiled kind, and the indices of what each
    condition gives (speed, altitude, heading, climb angle, and the turn rate of a coordinated one)."""
    cond = make_condition(
        model, speed=model.reference_speed or 100.0, turn_rate=None if kind == "straight" else 0.0
    )
    _, _, problem, _, lbx, ubx, _ = _setup(model, cond)
    ix, nx, nu = model.states.index, len(model.states), len(model.controls)
    given = [ix("V"), ix("h"), ix("psi"), nx + nu + 1]
    if kind == "coordinated":
        given.append(nx + nu)
    return problem, lbx, ubx, given


def compiled_attempt(model: Model, cond: TrimCondition) -> tuple[TrimPoint | None, np.ndarray | None]:
    """(the trim by the compiled Newton, the physics guess it started from (SI) or None where it
    did not run): the TrimPoint when the compiled path
    (:mod:`ocp.steady.compiled_trim`) covers ``cond`` and its answer passes the same checks as any
    other (residuals evaluated here, with CasADi); else None, for the Python path, which diagnoses
    what the compiled Newton did not trim (with IPOPT at once when it ran: Newton's iterations from
    the same guess would not trim it either)."""
    kind = covered_kind(model, cond)
    fast = compiled_trim(model, kind) if kind is not None else None
    if fast is None:
        return None, None
    problem, lbx, ubx, p, pars = compiled_setup(model, kind, cond)
    z0 = np.clip(fast.guess(kind, condition_vector(cond), p), lbx, ubx)
    prepared = Prepared(cond, problem, z0, p, pars, lbx, ubx, False)  # square: its kind was built so
    try:
        zs, iterations, converged, elapsed = compiled_newton(
            fast.newton[kind], z0 / problem.scale, prepared.lbs, prepared.ubs, pars
        )
    except RuntimeError:  # the compiled step failed: the Python path decides
        return None, z0
    if not converged:
        return None, z0
    z = zs * problem.scale
    stats = {"return_status": "Newton_Converged", "iter_count": iterations}
    try:
        point = judged_point(model, prepared, z, stats, elapsed, "newton", (kind, fast))
    except TrimError:
        return None, z0
    point.compiled = True
    return point, z0
