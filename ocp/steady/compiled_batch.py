"""A block of sweep conditions on the compiled trim (:mod:`ocp.steady.compiled_trim`), side by side.

The conditions of one compiled kind share mapped calls: one of the physics guess for the block,
one of the generated Newton iterations (:func:`ocp.steady.newton.newton_function`: each point
follows its own iterations, halvings and stop, as in its single trim), one of the steady residuals
(CasADi, as for a single trim) and one of the outputs. Each point is then judged as a
single trim is (:func:`ocp.steady.solver.compiled_attempt`), the block's numbers at once; a point
the compiled path does not solve comes back as None, for the Python path.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Sequence
from itertools import repeat

import numpy as np

from ocp.core.cache import cached
from ocp.core.envelope import inside_envelope
from ocp.core.errors import TrimError
from ocp.core.fastcall import BufferedFunction
from ocp.core.model import Model
from ocp.steady.compiled_trim import CompiledTrim, compiled_trim, condition_matrix, covered_kind
from ocp.steady.judged import judged_point, trim_units, upright
from ocp.steady.newton import TARGET
from ocp.steady.problem import RESIDUAL_TOLERANCE
from ocp.steady.result import TrimPoint
from ocp.steady.solver import Prepared, compiled_setups


def _mapped(owner, key: str, function, n: int) -> BufferedFunction:
    """``function()`` (built on the first call only) mapped over ``n`` points, buffered, per thread."""
    return cached(owner, ("mapped", key, n), lambda: BufferedFunction(function().map(n)), per_thread=True)


def compiled_block(
    model: Model, conditions: Sequence
) -> Iterator[tuple[TrimPoint | None, np.ndarray | None]]:
    """For each condition in order (a block of :data:`ocp.steady.batch.BLOCK` at most): (its
    TrimPoint by the compiled path or None, the physics guess the compiled Newton started from or
    None where it did not run), as :func:`ocp.steady.solver.compiled_attempt`."""
    kinds = [covered_kind(model, cond) for cond in conditions]
    results: dict[int, tuple] = {}
    for kind in set(kinds) - {None}:
        fast = compiled_trim(model, kind)
        if fast is None:
            continue
        members = [k for k, kk in enumerate(kinds) if kk == kind]
        results.update(zip(members, _solve(model, kind, fast, [conditions[k] for k in members]), strict=True))
    for k in range(len(conditions)):
        yield results.get(k, (None, None))


def assemble(model: Model, cond, kind, fast, setup, z, iterations, elapsed, residuals, outputs, outside=None):
    """The judged TrimPoint of one solved point (None when the judgement fails: the Python path
    then explains); ``outside``: its envelope violations, when found for the block."""
    problem, lbx, ubx, p, pars = setup
    prepared = Prepared(cond, problem, z, p, pars, lbx, ubx, False)
    stats = {"return_status": "Newton_Converged", "iter_count": iterations}
    try:
        point = judged_point(
            model, prepared, z, stats, elapsed, "newton", (kind, fast), residuals, outputs, outside
        )
    except TrimError:
        return None
    point.compiled = True
    return point


def _solve(model: Model, kind: str, fast: CompiledTrim, conditions: list) -> list[tuple]:
    start = time.perf_counter()
    n = len(conditions)
    problem, LB, UB, P = compiled_setups(model, kind, conditions)
    scale = problem.scale
    C = condition_matrix(conditions)
    PARS = np.vstack([P, np.ones((1, n))])
    free = LB[:, 0] != UB[:, 0]
    guess = _mapped(fast, f"guess_{kind}", lambda: fast.external("guess", kind), n)
    newton = _mapped(fast, f"newton_{kind}", lambda: fast.external("newton", kind), n)
    starts = np.clip(guess(C, P)[0].reshape(-1, n, order="F"), LB, UB)
    Z, N, iterations, failed = newton(starts / scale[:, None], PARS)
    Z, N = Z.reshape(-1, n, order="F").copy(), N.ravel().copy()
    iterations, failed = iterations.ravel().astype(int), failed.ravel() != 0
    lbs, ubs = LB / scale[:, None], UB / scale[:, None]
    inside = np.all((Z[free] > lbs[free]) & (Z[free] < ubs[free]), axis=0)
    converged = ~failed & (N <= TARGET) & inside
    Zsi = Z * scale[:, None]
    residual = _mapped(problem, "residuals", lambda: problem.residual_function, n)
    with np.errstate(all="ignore"):
        R = residual(Z, PARS)[0].reshape(-1, n, order="F").copy()
    nx, nu = problem.nx, problem.nu
    outputs = _mapped(fast, "outputs", lambda: fast.external("outputs"), n)
    Y = outputs(Zsi[:nx], Zsi[nx : nx + nu], P)[0].reshape(-1, n, order="F").copy()
    outside = _envelope(model, Zsi[: nx + nu], Y, P, converged)
    elapsed = (time.perf_counter() - start) / n
    setups = (problem, LB, UB, P, PARS)
    points = _judged(
        model, kind, fast, conditions, setups, Zsi, iterations, elapsed, R, Y, outside, converged
    )
    return list(zip(points, starts.T.copy(), strict=True))


def _judged(model, kind, fast, conditions, setups, Z, iterations, elapsed, R, Y, outside, converged) -> list:
    """The TrimPoint of each converged point of a block whose answer passes the checks of a single
    trim (:func:`ocp.steady.judged.judged_point`: every number finite, every steady residual within
    RESIDUAL_TOLERANCE, clear of the Euler singularity, upright), None for the others; the block's numbers
    judged at once, the points then made from lists."""
    problem, LB, UB, P, PARS = setups
    nx, nu = problem.nx, problem.nu
    with np.errstate(invalid="ignore"):
        worst = np.max(np.abs(R), axis=0) if R.shape[0] else np.zeros(Z.shape[1])
        passed = (
            converged
            & np.all(np.isfinite(Z), axis=0)
            & (worst <= RESIDUAL_TOLERANCE)
            & upright(model, Z[:nx])
        )
    if model.singularity(Z[:nx, passed]) is not None:  # some point near it: each judged alone
        return [
            assemble(model, cond, kind, fast, (problem, LB[:, b], UB[:, b], P[:, b], PARS[:, b]), Z[:, b],
                     int(iterations[b]), elapsed, R[:, b], Y[:, b], outside[b]) if converged[b] else None
            for b, cond in enumerate(conditions)
        ]  # fmt: skip
    units = trim_units(model)
    residual_names = tuple(problem.constraint_names)
    same = {**TrimPoint.plain_defaults(), "model": model.label, "success": True, "status": "Newton_Converged",
            "solve_time_s": elapsed, "method": "newton", "compiled": True, "_model": model}  # fmt: skip
    states, controls = _named(model.states.names, Z[:nx]), _named(model.controls.names, Z[nx : nx + nu])
    outputs, residuals = _named(model.outputs.names, Y), _named(residual_names, R)
    turn, worst_l, counts = Z[nx + nu].tolist(), worst.tolist(), iterations.tolist()
    parameters: dict = {}  # a sweep's points mostly share their parameters: each its copy of one dict
    points: list = []
    for b, (cond, ok) in enumerate(zip(conditions, passed.tolist(), strict=True)):
        if not ok:
            points.append(None)  # the Python path explains
            continue
        outputs[b]["turn_rate"] = turn[b]
        key = cond.parameters
        if key not in parameters:
            parameters[key] = dict(zip(model.parameters.names, P[:, b].tolist(), strict=True))
        point = TrimPoint.made({
            **same, "condition": cond, "iterations": counts[b], "state": states[b], "controls": controls[b],
            "parameters": parameters[key].copy(), "outputs": outputs[b], "residuals": residuals[b],
            "max_residual": worst_l[b] if residual_names else 0.0, "outside_envelope": outside[b],
            "units": units.copy(),
        })  # fmt: skip
        points.append(point)
    return points


def _named(names, values: np.ndarray) -> list[dict]:
    """Per column of ``values`` (one row per name): the dict of name to value."""
    if len(names) != values.shape[0]:
        raise ValueError(f"{len(names)} names for {values.shape[0]} rows")
    return list(map(dict, map(zip, repeat(tuple(names)), values.T.tolist())))


def _envelope(model: Model, XU, Y, P, wanted) -> list:
    """Each wanted point's envelope violations (None for the others): one test for the block, the
    messages only for the points outside (as :meth:`~ocp.core.model.Model.envelope_violations`
    gives them)."""
    inside = inside_envelope(model, XU, Y)
    nx = len(model.states)
    return [
        None if not wanted[b]
        else [] if inside[b]
        else model.envelope_violations(XU[:nx, b], XU[nx:, b], P[:, b], Y[:, b])
        for b in range(XU.shape[1])
    ]  # fmt: skip
