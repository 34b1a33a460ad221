"""The trim solver as one CasADi Function: ``trim(condition, p) -> (x, u, status, residual)``.

It is the Python trim of a level, climbing or turning flight (``ocp.trim(model, speed, altitude=,
climb_angle=, turn_rate=, heading=)``) written out symbolically: the same deterministic physics
guess (:mod:`ocp.steady.guess`: the scans of the load factor over alpha, of q_dot over the pitch
control and of V_dot over the climb control, their first roots), then Newton iterations on the same
scaled equations with the exact Jacobian: the first FIRST_STEPS written out as straight-line code
(the Jacobian and its elimination as expressions, :mod:`ocp.steady.static_lu`; no loop and no test:
from the physics guess they usually converge), then the check of their point; only where its largest
scaled residual is above the Python trim's Newton target (:data:`ocp.steady.newton.TARGET`), one
more step and its check, and only where that is still above it, CasADi's ``fast_newton`` from there
(or, should the steps have left the finite numbers, from the guess) and its check. The check gives
``status`` 0 when every steady residual is below the trim tolerance (``residual``, the largest, SI),
every unknown inside its limits, the bank within +/-90 deg, and the condition inside the ranges
``ocp.trim`` accepts (a positive speed, an altitude of the atmosphere model, ...), else 1 (no trim
there: a wrong answer is never reported as one); the same evaluation gives the scaled residual each
test reads.

Two kinds: the coordinated trim (the turn rate given, also zero: the slip ball centred), which
``ocp codegen --trim`` generates as ``<model>_trim``, and with ``straight=True`` the straight
wings-level trim of ``ocp.trim`` without a turn rate (bank held at zero, no slip-ball condition),
which :mod:`ocp.steady.compiled_trim` also compiles.

Inputs: ``condition`` = (speed m/s, altitude m, climb angle rad, turn rate rad/s, heading rad; the
turn rate is ignored by the straight kind), ``p`` the model's parameters.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from ocp.core.cache import cached
from ocp.core.errors import ModelError
from ocp.core.model import Model
from ocp.physics.atmosphere import G0
from ocp.steady import static_lu
from ocp.steady.condition import inside_range, make_condition
from ocp.steady.guess import SCAN_POINTS, pitch_control, scan_range
from ocp.steady.newton import TARGET as NEWTON_TARGET
from ocp.steady.newton import all_finite
from ocp.steady.problem import AUX, RESIDUAL_TOLERANCE, Structure, bounds, problem_for

CONDITION = ("speed", "altitude", "climb_angle", "turn_rate", "heading")
CONDITION_UNITS = ("m/s", "m", "rad", "rad/s", "rad")
NEWTON_ITERATIONS = 30
#: Newton steps of the trim solver written out before any test (module docstring)
FIRST_STEPS = 2
NEWTON_TOLERANCE = 1e-13  # the root-finder's: the largest scaled residual


def trim_function(model: Model, name: str, straight: bool = False) -> ca.Function:
    """The trim solver Function ``name`` of ``model`` (see the module docstring); ModelError when
    the trim of that kind is not a square system."""
    states, controls = model.states, model.controls
    nx, nu = len(states), len(controls)
    ix = states.index
    problem, fixed, lbx, ubx = square_problem(model, straight)
    free = lbx != ubx
    c = ca.SX.sym("condition", len(CONDITION))
    p = ca.SX.sym("p", len(model.parameters))
    V, h, gamma, omega, psi = (c[i] for i in range(len(CONDITION)))

    # the values the condition fixes (SI), then the physics guess of the free ones
    z_fixed = [ca.SX(float(v)) if np.isfinite(v) else ca.SX(0.0) for v in lbx]
    aux = {n: nx + nu + i for i, n in enumerate(AUX)}
    if straight:
        omega = ca.SX(0.0)  # held at zero with the bank, as lbx says
    for index, value in (
        (ix("V"), V),
        (ix("h"), h),
        (ix("psi"), psi),
        (aux["gamma"], gamma),
        (aux["omega"], omega),
    ):
        z_fixed[index] = value
    x0, u0 = _guess(model, V, h, psi, gamma, omega, p, fixed)
    z0 = ca.vertcat(x0, u0, omega, gamma, 0, 0)
    scale = problem.scale
    free_index = np.flatnonzero(free)
    zf0 = ca.vertcat(*[ca.fmin(ca.fmax(z0[i], lbx[i]), ubx[i]) / scale[i] for i in free_index])

    zf = ca.SX.sym("z_free", len(free_index))
    q = ca.SX.sym("q", len(CONDITION) + len(model.parameters))
    zq = _assemble(
        zf, free_index, [z / s for z, s in zip(_fixed_values(z_fixed, q, c), scale, strict=True)], free
    )
    pars_q = ca.vertcat(q[len(CONDITION) :], 1.0)
    g = problem.newton_function(zq, pars_q)[0]
    residuals = ca.Function(f"{name}_equations", [zf, q], [g])
    newton = ca.rootfinder(f"{name}_newton", "fast_newton", residuals,
                           {"max_iter": NEWTON_ITERATIONS, "abstol": NEWTON_TOLERANCE, "abstolStep": 1e-15,
                            "error_on_fail": False})  # fmt: skip  # the check says so (status 1), as in C
    guess = ca.Function(f"{name}_guess", [c, p], [zf0], {"cse": True})
    # one step function, called FIRST_STEPS times (its code generated once)
    jacobian = ca.jacobian(g, zf)
    samples = _reference_samples(jacobian, [zf, q], model, guess)
    step = ca.Function(f"{name}_step", [zf, q], [zf - static_lu.solve(jacobian, g, samples)], {"cse": True})
    zm, qm_ = ca.MX.sym("z", zf.numel()), ca.MX.sym("q", q.numel())
    zk = zm
    for _ in range(FIRST_STEPS):
        zk = step(zk, qm_)
    first = ca.Function(f"{name}_first_steps", [zm, qm_], [zk])

    # the check of a point: its state, controls, status and largest SI residual, and the largest
    # scaled residual (the Newton target's measure) from the same evaluation
    solved = ca.SX.sym("solved", len(free_index))
    z_scaled = _assemble(solved, free_index, [z / s for z, s in zip(z_fixed, scale, strict=True)], free)
    z = z_scaled * scale
    r = problem.residual_function(z_scaled, ca.vertcat(p, 1.0))
    largest = ca.mmax(ca.fabs(r))
    inside = 1
    for i in free_index:
        if np.isfinite(lbx[i]):
            inside = ca.logic_and(inside, z[i] > lbx[i])
        if np.isfinite(ubx[i]):
            inside = ca.logic_and(inside, z[i] < ubx[i])
    if "phi" in model.state_names:  # upright, as ocp.steady.judged.upright requires
        inside = ca.logic_and(inside, ca.fabs(z[ix("phi")]) <= math.pi / 2)
    ok = ca.logic_and(ca.logic_and(inside, largest <= RESIDUAL_TOLERANCE), largest == largest)
    status = ca.if_else(ca.logic_and(ok, _valid_condition(c, straight)), 0, 1)
    norm = ca.mmax(ca.fabs(r / problem.constraint_scales))
    check = ca.Function(
        f"{name}_check", [solved, c, p], [z[:nx], z[nx : nx + nu], status, largest, norm], {"cse": True}
    )

    return _steps_and_checks(name, guess, first, step, check, newton)


def _steps_and_checks(name, guess, first, step, check, newton) -> ca.Function:
    """``name(condition, p) -> (x, u, status, residual)``: the guess, the FIRST_STEPS steps and
    their ``check``; where the check's scaled residual is above the Python trim's Newton target, one
    more step and its check, and where that is still above it, the root-finder ``newton`` from there
    (from the guess should a point not be finite) and its check. Branches in the C code, each side
    taking what the check before it gave (computing nothing of what comes before it)."""
    nc, npar, nz = check.size1_in(1), check.size1_in(2), check.size1_in(0)

    def branch(label, outputs_of) -> ca.Function:
        """``label(x, u, status, residual, norm, z, z_guess, condition, p)``: the checked point
        ``z``, its scaled residual ``norm``, the guess; ``outputs_of`` gives (x, u, status, residual)."""
        checked = [
            ca.MX.sym(n, check.sparsity_out(k)) for k, n in enumerate(("x", "u", "status", "residual"))
        ]
        norm, z, z_guess = ca.MX.sym("norm"), ca.MX.sym("z", nz), ca.MX.sym("z_guess", nz)
        c, p = ca.MX.sym("condition", nc), ca.MX.sym("p", npar)
        start = ca.if_else(all_finite(norm), z, z_guess)
        return ca.Function(
            label, [*checked, norm, z, z_guess, c, p], outputs_of(checked, start, z_guess, c, p)
        )

    keep = branch(f"{name}_converged", lambda checked, *_: checked)
    root = branch(
        f"{name}_root", lambda _, start, z_guess, c, p: check(newton(start, ca.vertcat(c, p)), c, p)[:4]
    )
    after_third = ca.Function.if_else(f"{name}_after_third", keep, root)

    def third_step(_, start, z_guess, c, p):
        z3 = step(start, ca.vertcat(c, p))
        *checked, norm = check(z3, c, p)
        return after_third(norm <= NEWTON_TARGET, *checked, norm, z3, z_guess, c, p)

    after_first = ca.Function.if_else(f"{name}_branch", keep, branch(f"{name}_third_step", third_step))
    c, p = ca.MX.sym("condition", nc), ca.MX.sym("p", npar)
    z_guess = guess(c, p)
    z = first(z_guess, ca.vertcat(c, p))
    *checked, norm = check(z, c, p)
    return ca.Function(name, [c, p], after_first(norm <= NEWTON_TARGET, *checked, norm, z, z_guess, c, p),
                       ["condition", "p"], ["x", "u", "status", "residual"])  # fmt: skip


def square_problem(model: Model, straight: bool = False):
    """(trim NLP, fixed controls, lbx, ubx) of a covered condition of the kind, as
    :mod:`ocp.steady.solver` builds them (the bounds of the model's reference speed; the condition's
    own numbers replace those it gives); ModelError when it is not a square system."""
    nx = len(model.states)
    fixed = {
        n: model.controls[n].default for n in model.control_names if n not in model.default_trim_controls
    }
    reference = make_condition(
        model, speed=model.reference_speed or 100.0, turn_rate=None if straight else 0.0
    )
    lbx, ubx = bounds(model, reference, fixed)
    free = lbx != ubx
    # steady rates, model states, Euler rates, climb, and the slip ball of a coordinated trim
    equations = 6 + (nx - 12) + 3 + 1 + (0 if straight else 1)
    problem = problem_for(model, Structure("euler", not straight, False, bool(free.sum() > equations)))
    if int(free.sum()) != len(problem.constraint_names):
        kind = "straight" if straight else "coordinated"
        raise ModelError(f"model '{model.name}': its {kind} trim is not a square system; no trim solver")
    return problem, fixed, lbx, ubx


def step_function(model: Model, name: str, straight: bool = False) -> ca.Function:
    """``name(z_scaled, pars) -> (norm, dz)``: the largest scaled residual of the trim NLP at
    ``z_scaled`` and the Newton step of its free unknowns, ``J_free dz = -g``
    (:mod:`ocp.steady.static_lu`); ModelError when the kind's trim is not a square system."""
    problem, _, lbx, ubx = square_problem(model, straight)
    free = lbx != ubx
    zs = ca.SX.sym("z", int(free.size))
    pars = ca.SX.sym("pars", len(model.parameters) + 1)
    g, J = problem.newton_function(zs, pars)
    J_free = J[:, [int(i) for i in np.flatnonzero(free)]]
    # at the guess of a sample condition (its own V, h, ...), the free unknowns clipped to their
    # limits and all scaled, as the trim starts from it
    reference = guess_function(model, "reference_guess", straight)
    c, p = reference.sx_in()
    lower, upper = np.where(free, lbx, -np.inf), np.where(free, ubx, np.inf)
    z_of = ca.Function(
        "scaled_guess", [c, p], [ca.fmin(ca.fmax(reference(c, p), lower), upper) / problem.scale]
    )
    samples = _reference_samples(J_free, [zs, pars], model, z_of, extra=1.0)
    # the elimination written out (SX): faster in C than a call of the sparse solver or a QR
    dz = static_lu.solve(J_free, -g, samples)
    return ca.Function(
        name, [zs, pars], [ca.mmax(ca.fabs(g)), dz], ["z", "pars"], ["norm", "dz"], {"cse": True}
    )


def guess_function(model: Model, name: str, straight: bool = False) -> ca.Function:
    """``name(condition, p) -> z0``: the physics guess of (x, u, aux) in SI for the conditions of
    the kind, the same as :func:`ocp.steady.guess.initial_guess` (before clipping to the bounds);
    ModelError when the kind's trim is not a square system."""
    _, fixed, _, _ = square_problem(model, straight)
    c = ca.SX.sym("condition", len(CONDITION))
    p = ca.SX.sym("p", len(model.parameters))
    V, h, gamma, omega, psi = (c[i] for i in range(len(CONDITION)))
    if straight:
        omega = ca.SX(0.0)
    x0, u0 = _guess(model, V, h, psi, gamma, omega, p, fixed)
    z0 = ca.vertcat(x0, u0, omega, gamma, 0, 0)
    return ca.Function(name, [c, p], [z0], ["condition", "p"], ["z0"], {"cse": True})


def nlp_derivative_functions(model: Model, name: str, straight: bool = False) -> list[ca.Function]:
    """The IPOPT derivatives of the kind's trim NLP, as ``nlpsol`` takes them (options
    ``grad_f``, ``jac_g``, ``hess_lag``): ``name_nlp_grad_f(x, p) -> (f, grad f)``,
    ``name_nlp_jac_g(x, p) -> (g, jac g)``, ``name_nlp_hess_l(x, p, lam_f, lam_g) -> triu(hess L)``
    (scaled variables, as :class:`ocp.steady.problem.TrimProblem` states the NLP)."""
    nlp = square_problem(model, straight)[0]._nlp
    x, p, f, g = nlp["x"], nlp["p"], ca.SX(nlp["f"]), nlp["g"]
    lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", g.numel())
    lagrangian = lam_f * f + ca.dot(lam_g, g)
    return [
        ca.Function(f"{name}_nlp_grad_f", [x, p], [f, ca.densify(ca.gradient(f, x))], {"cse": True}),
        ca.Function(f"{name}_nlp_jac_g", [x, p], [g, ca.jacobian(g, x)], {"cse": True}),
        ca.Function(f"{name}_nlp_hess_l", [x, p, lam_f, lam_g], [ca.triu(ca.hessian(lagrangian, x)[0])],
                    {"cse": True}),
    ]  # fmt: skip


#: speeds (times the model's reference speed, or 100 m/s without one) of the level sea-level
#: conditions whose Jacobian gives the pivot order of the Newton steps: the first usable one
SAMPLE_SPEEDS = (1.0, 0.7, 0.5, 1.4, 0.35)


def _reference_samples(expression, inputs, model: Model, start: ca.Function, extra: float | None = None):
    """The values of ``expression`` (of ``inputs`` = (z, q)) in level flight at sea level at
    SAMPLE_SPEEDS, default parameters, ``z`` from ``start(condition, p)``, yielded one by one;
    ``q`` is the condition and the parameters (with ``extra`` instead of the condition, when
    given, after the parameters)."""
    p = np.asarray(model.parameter_array(), dtype=float).reshape(-1)
    sample = ca.Function("sample", inputs, [expression])
    for factor in SAMPLE_SPEEDS:
        condition = np.array([factor * (model.reference_speed or 100.0), 0.0, 0.0, 0.0, 0.0])
        z = np.asarray(start(condition, p), dtype=float).reshape(-1)
        q = np.concatenate([p, [extra]]) if extra is not None else np.concatenate([condition, p])
        yield np.asarray(sample(z, q), dtype=float)


def _valid_condition(c, straight: bool):
    """1 where each number of the condition ``c`` lies in its field's range, as
    :func:`ocp.steady.condition.make_condition` accepts it (0 for NaN; the straight kind ignores the
    turn rate)."""
    valid = 1
    for k, name in enumerate(CONDITION):
        if not (straight and name == "turn_rate"):
            valid = ca.logic_and(valid, inside_range(name, c[k]))
    return valid


def _fixed_values(z_fixed, q, c):
    """The fixed entries as expressions of the rootfinder's parameter vector ``q`` (condition first)."""
    return [ca.substitute(v, c, q[: c.numel()]) if isinstance(v, ca.SX) else v for v in z_fixed]


def _assemble(zf, free_index, fixed_scaled, free):
    out, k = [], 0
    for i, is_free in enumerate(free):
        if is_free:
            out.append(zf[k])
            k += 1
        else:
            out.append(fixed_scaled[i])
    return ca.vertcat(*out)


def _guess(model: Model, V, h, psi, gamma, omega, p, fixed: dict):
    """The physics guess of :func:`ocp.steady.guess.initial_guess` for this condition kind, as SX."""
    states, controls = model.states, model.controls
    ix = states.index
    phi = ca.atan(omega * V / G0)
    n_required = 1.0 / ca.fmax(ca.cos(phi), 0.2)
    u = ca.SX(controls.to_array(fixed))
    x = [ca.SX(v) for v in states.to_array({})]
    x[ix("V")], x[ix("h")], x[ix("psi")], x[ix("phi")] = V, h, psi, phi
    x = _settle(model, ca.vertcat(*x), u)
    alphas = np.radians(np.linspace(-4.0, 25.0, SCAN_POINTS))
    lift_excess = []
    iy = model.outputs.index("load_factor")
    for a in alphas:
        xa = ca.SX(x)
        xa[ix("alpha")] = a
        xa[ix("theta")] = a + gamma
        lift_excess.append(model.output_function(xa, u, p)[iy] - n_required)
    alpha = first_root(alphas, lift_excess, math.radians(4.0))
    x[ix("alpha")] = alpha
    theta = alpha * ca.cos(phi) + gamma
    x[ix("theta")] = theta
    x[ix("p")] = -omega * ca.sin(theta)
    x[ix("q")] = omega * ca.sin(phi) * ca.cos(theta)
    x[ix("r")] = omega * ca.cos(phi) * ca.cos(theta)
    pitch = pitch_control(model)
    pitch = pitch if pitch not in fixed else None
    x, u = _trim_pitch(model, x, u, p, pitch)
    climb = model.climb_control
    if climb is not None and climb not in fixed:
        values = np.linspace(*scan_range(controls[climb]), SCAN_POINTS)
        v_dot = _scan(model, x, u, p, climb, values, "V")
        u[controls.index(climb)] = first_root(values, v_dot, values[SCAN_POINTS // 3])
        x = _settle(model, x, u)
        x, u = _trim_pitch(model, x, u, p, pitch)  # again, at the thrust found
    return x, u


def _trim_pitch(model: Model, x, u, p, pitch: str | None):
    """``pitch`` (None: nothing) where q_dot changes sign, as :func:`ocp.steady.guess._trim_pitch`."""
    if pitch is None:
        return x, u
    values = np.linspace(*scan_range(model.controls[pitch]), SCAN_POINTS)
    q_dot = _scan(model, x, u, p, pitch, values, "q")
    u[model.controls.index(pitch)] = first_root(values, q_dot, u[model.controls.index(pitch)], nearest=False)
    return _settle(model, x, u), u


def _scan(model: Model, x, u, p, control: str, values, state: str) -> list:
    """The rate of ``state`` with ``control`` at each of ``values`` (model states settled), as SX:
    the dynamics' one row, a Function called per value (its graph pruned to that row)."""

    def build() -> ca.Function:
        xs, us = ca.SX.sym("x", len(model.states)), ca.SX.sym("u", len(model.controls))
        ps = ca.SX.sym("p", len(model.parameters))
        rate = model.dynamics(_settle(model, xs, us), us, ps)[model.states.index(state)]
        return ca.Function(f"{state}_dot", [xs, us, ps], [rate])

    row = cached(model, ("trim_guess_row", state), build)
    out = []
    for value in values:
        uk = ca.SX(u)
        uk[model.controls.index(control)] = value
        out.append(row(x, uk, p))
    return out


def _settle(model: Model, x, u):
    values = model.steady_model_states(model.states.symbols_by_index(x), model.controls.symbols_by_index(u))
    if not values:
        return x
    return ca.vertcat(*[values.get(n, x[i]) for i, n in enumerate(model.state_names)])


def first_root(grid: np.ndarray, values: list, default, nearest: bool = True):
    """The first sign change of ``values`` along ``grid`` (linear interpolation), else the grid
    point of the smallest |value| (the first of equals; with ``nearest``) or ``default``, as in
    :func:`ocp.steady.guess._first_root`."""
    if nearest:
        best, best_abs = ca.SX(float(grid[0])), ca.fabs(values[0])
        for k in range(1, len(grid)):
            smaller = ca.fabs(values[k]) < best_abs
            best = ca.if_else(smaller, float(grid[k]), best)
            best_abs = ca.if_else(smaller, ca.fabs(values[k]), best_abs)
    else:
        best = ca.SX(default)
    root = best
    for k in range(len(grid) - 2, -1, -1):
        a, b = values[k], values[k + 1]
        change = ca.logic_and(a * b <= 0, a != b)
        crossing = grid[k] - a * (grid[k + 1] - grid[k]) / (b - a + ca.if_else(a == b, 1.0, 0.0))
        root = ca.if_else(change, crossing, root)
    return root
