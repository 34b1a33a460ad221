"""Many trims at once: the conditions of one kind share batched Newton iterations.

A sweep's conditions usually have the same kind (the same equations and the same unknowns free),
differing only in the numbers they fix. Their Newton iterations (:mod:`ocp.steady.newton`) then run
side by side: one evaluation of the mapped residual-and-Jacobian function per iteration for a
block of points, and one stacked linear solve, instead of one call per point. Each point still
follows exactly its own iteration (its own step, its own halvings, its own stop), so its answer is
the one :func:`ocp.steady.solver.solve_condition` gives alone; points that do not converge, or
whose condition is not square, go on to the IPOPT NLP one by one, as a single trim would. Points
the compiled trim covers are solved by it first, batched the same way
(:mod:`ocp.steady.compiled_batch`), as a single trim would be.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from ocp.core.cache import cached
from ocp.core.errors import TrimError
from ocp.core.fastcall import BufferedFunction
from ocp.core.model import Model
from ocp.steady.compiled_batch import compiled_block
from ocp.steady.compiled_trim import prepare_for_many
from ocp.steady.newton import MAX_HALVINGS, MAX_ITERATIONS, TARGET
from ocp.steady.result import TrimPoint
from ocp.steady.solver import finish, prepare

BLOCK = 64
"""Points per block at most (mapped evaluations, progress, checks for a stop): a sweep of 41 points
costs a seventh less per point in one block than in blocks of 32 and 9; beyond 64, nothing changes."""


def _mapped(problem, n: int) -> BufferedFunction:
    return cached(problem, ("newton_block", n), lambda: BufferedFunction(problem.newton_function.map(n)),
                  per_thread=True)  # fmt: skip


def solve_conditions(
    model: Model, conditions: Sequence, stop=None, out: list | None = None
) -> list[TrimPoint]:
    """Trim each condition from the physics guess (a failed point keeps its TrimPoint with the
    message); ``stop()`` returning True ends the work early. Points are appended to ``out`` (a new
    list by default) as each finishes, so an interrupt leaves the caller every finished point."""
    out = [] if out is None else out
    prepare_for_many(model, len(conditions))  # many points: build the compiled trim now if not cached
    for start in range(0, len(conditions), BLOCK):
        if stop is not None and stop():
            break
        _block(model, conditions[start : start + BLOCK], out)
    return out


def _block(model: Model, conditions, out: list) -> None:
    """Trim a block of conditions, appending each TrimPoint to ``out`` in order: those the compiled
    trim covers and solves one by one (appended as they finish while no point before them waits),
    the others by batched Newton, then IPOPT."""
    held: list = []  # after the first condition the compiled trim leaves: points in order, None to solve
    for cond, (point, start) in zip(conditions, compiled_block(model, conditions), strict=True):
        if point is not None and not held:
            out.append(point)
        else:
            held.append((cond, point, start))
    if not held:
        return
    position = 0

    def emit(solved: TrimPoint) -> None:  # the Python path's points come in order
        nonlocal position
        while position < len(held):
            point = held[position][1]
            position += 1
            out.append(point if point is not None else solved)
            if point is None:
                break

    _python_block(model, [(cond, start) for cond, point, start in held if point is None], emit)
    out.extend(point for _, point, _ in held[position:])


def _python_block(model: Model, conditions, emit) -> None:
    """Batched Newton, then IPOPT, for ``conditions`` = [(condition, the physics guess the compiled
    Newton started from, or None where it did not run)]: IPOPT at once from that guess where it
    ran, as a single trim does; ``emit(point)`` for each, in order."""
    prepared = [prepare(model, cond, start=start) for cond, start in conditions]
    newton: list = [None] * len(prepared)
    groups: dict = {}
    for k, (pr, (_, start)) in enumerate(zip(prepared, conditions, strict=True)):
        if not pr.invalid and pr.square and start is None:
            groups.setdefault((id(pr.problem), pr.free.tobytes()), []).append(k)
    for members in groups.values():
        for k, result in zip(members, _newton_block([prepared[k] for k in members]), strict=True):
            newton[k] = result
    for pr, result in zip(prepared, newton, strict=True):
        try:
            emit(pr.invalid_point(model) if pr.invalid else finish(model, pr, result))
        except TrimError as exc:
            emit(exc.trim_point)


def _newton_block(prepared: list) -> list[tuple]:
    """:func:`ocp.steady.newton.newton_solve` for every point of ``prepared`` (one kind), side by side."""
    start = time.perf_counter()
    problem = prepared[0].problem
    free = prepared[0].free
    n = len(prepared)
    Z = np.column_stack([pr.z0 / problem.scale for pr in prepared])
    P = np.column_stack([pr.pars for pr in prepared])
    evaluate = _mapped(problem, n)
    nz = Z.shape[0]

    def residuals(Zk):
        g, J = evaluate(Zk, P)
        g = g.reshape(-1, n, order="F")
        J = J.reshape(g.shape[0], nz, n, order="F")
        return g.copy(), J[:, free, :].transpose(2, 0, 1).copy()

    G, J = residuals(Z)
    norm = np.max(np.abs(G), axis=0)
    iterations = np.zeros(n, dtype=int)
    failed = np.zeros(n, dtype=bool)
    active = norm > TARGET
    for _ in range(MAX_ITERATIONS):
        if not active.any():
            break
        iterations[active] += 1
        step = np.zeros((n, int(free.sum())))
        for b in np.flatnonzero(active):
            try:
                step[b] = np.linalg.solve(J[b], -G[:, b])
            except np.linalg.LinAlgError:
                failed[b] = True
        failed |= active & ~np.all(np.isfinite(step), axis=1)
        pending = active & ~failed
        scale = np.ones(n)
        for _ in range(MAX_HALVINGS):
            if not pending.any():
                break
            trial = Z.copy()
            trial[np.ix_(free, pending)] += scale[pending] * step[pending].T
            Gt, Jt = residuals(trial)
            with np.errstate(invalid="ignore"):
                trial_norm = np.max(np.abs(Gt), axis=0)
                better = pending & np.isfinite(trial_norm) & (trial_norm < norm)
            Z[:, better], G[:, better], J[better], norm[better] = (
                trial[:, better],
                Gt[:, better],
                Jt[better],
                trial_norm[better],
            )
            pending &= ~better
            scale[pending] *= 0.5
        failed |= pending  # no halving reduced the residual
        active = (norm > TARGET) & ~failed
    elapsed = (time.perf_counter() - start) / n
    results = []
    for b, pr in enumerate(prepared):
        inside = bool(np.all(Z[free, b] > pr.lbs[free]) and np.all(Z[free, b] < pr.ubs[free]))
        converged = bool(not failed[b] and norm[b] <= TARGET and inside)
        results.append((Z[:, b].copy(), int(iterations[b]), converged, elapsed))
    return results
