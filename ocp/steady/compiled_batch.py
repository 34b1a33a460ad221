"""A block of sweep conditions on the compiled trim (:mod:`ocp.steady.compiled_trim`), side by side.

The conditions of one compiled kind share mapped calls: one of the physics guess for the block,
one of the Newton step per iteration (each point still follows exactly its own iteration, halvings
and stop, as :func:`ocp.steady.newton.newton_steps` would take it alone), one of the steady
residuals (CasADi, as for a single trim) and one of the outputs. Each point is then judged as a
single trim is; a point the compiled path does not solve comes back as None, for the Python path.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Sequence

import numpy as np

from ocp.core.cache import cached
from ocp.core.envelope import inside_envelope
from ocp.core.errors import TrimError
from ocp.core.fastcall import BufferedFunction
from ocp.core.model import Model
from ocp.steady.compiled_trim import CompiledTrim, compiled_trim, condition_vector, covered_kind
from ocp.steady.newton import MAX_HALVINGS, MAX_ITERATIONS, TARGET
from ocp.steady.result import TrimPoint
from ocp.steady.solver import Prepared, _trim_point, compiled_setups

BLOCK = 32  # points per mapped call


def _mapped(owner, key: str, function) -> BufferedFunction:
    """``function()`` (built on the first call only) mapped over BLOCK points, buffered, per thread."""
    return cached(
        owner, ("mapped", key, BLOCK), lambda: BufferedFunction(function().map(BLOCK)), per_thread=True
    )


def compiled_block(
    model: Model, conditions: Sequence
) -> Iterator[tuple[TrimPoint | None, np.ndarray | None]]:
    """For each condition in order (at most BLOCK of them): (its TrimPoint by the compiled path or
    None, the physics guess the compiled Newton started from or None where it did not run), as
    :func:`ocp.steady.solver.compiled_attempt`."""
    kinds = [covered_kind(model, cond) for cond in conditions]
    results: dict[int, tuple] = {}
    for kind in set(kinds) - {None}:
        fast = compiled_trim(model, kind)
        if fast is None:
            continue
        members = [k for k, kk in enumerate(kinds) if kk == kind]
        results.update(zip(members, _solve(model, kind, fast, [conditions[k] for k in members]), strict=True))
    for k, cond in enumerate(conditions):
        if k not in results:
            yield None, None
            continue
        solved, start = results[k]
        yield (None, start) if solved is None else (assemble(model, cond, *solved), start)


def assemble(model: Model, cond, kind, fast, setup, z, iterations, elapsed, residuals, outputs, outside=None):
    """The judged TrimPoint of one solved point (None when the judgement fails: the Python path
    then explains); ``outside``: its envelope violations, when found for the block."""
    problem, lbx, ubx, p, pars = setup
    prepared = Prepared(cond, problem, z, p, pars, lbx, ubx, False)
    stats = {"return_status": "Newton_Converged", "iter_count": iterations}
    try:
        point = _trim_point(
            model, prepared, z, stats, elapsed, "newton", (kind, fast), residuals, outputs, outside
        )
    except TrimError:
        return None
    point.compiled = True
    return point


def _solve(model: Model, kind: str, fast: CompiledTrim, conditions: list) -> list[tuple | None]:
    start = time.perf_counter()
    n = len(conditions)
    padded = list(conditions) + [conditions[-1]] * (BLOCK - n)
    problem, LB, UB, P = compiled_setups(model, kind, padded)
    scale = problem.scale
    C = np.column_stack([condition_vector(c) for c in padded])
    PARS = np.vstack([P, np.ones((1, BLOCK))])
    free = LB[:, 0] != UB[:, 0]
    guess = _mapped(fast, f"guess_{kind}", lambda: fast.external("guess", kind))
    step = _mapped(fast, f"step_{kind}", lambda: fast.external("step", kind))
    starts = np.clip(guess(C, P)[0].reshape(-1, BLOCK, order="F"), LB, UB)
    Z = starts / scale[:, None]

    def evaluate(Zk):
        norm, dz = step(Zk, PARS)
        return np.asarray(norm).reshape(-1).copy(), dz.reshape(-1, BLOCK, order="F").copy()

    N, DZ = evaluate(Z)
    iterations = np.zeros(BLOCK, dtype=int)
    failed = np.zeros(BLOCK, dtype=bool)
    failed[n:] = True  # padding
    active = (N > TARGET) & ~failed
    for _ in range(MAX_ITERATIONS):
        if not active.any():
            break
        iterations[active] += 1
        failed |= active & ~np.all(np.isfinite(DZ), axis=0)
        pending = active & ~failed
        factor = np.ones(BLOCK)
        for _ in range(MAX_HALVINGS):
            if not pending.any():
                break
            trial = Z.copy()
            trial[np.ix_(free, pending)] += factor[pending] * DZ[:, pending]
            Nt, DZt = evaluate(trial)
            with np.errstate(invalid="ignore"):
                better = pending & np.isfinite(Nt) & (Nt < N)
            Z[:, better], N[better], DZ[:, better] = trial[:, better], Nt[better], DZt[:, better]
            pending &= ~better
            factor[pending] *= 0.5
        failed |= pending  # no halving reduced the residual
        active = (N > TARGET) & ~failed
    lbs, ubs = LB / scale[:, None], UB / scale[:, None]
    inside = np.all((Z[free] > lbs[free]) & (Z[free] < ubs[free]), axis=0)
    converged = ~failed & (N <= TARGET) & inside
    Zsi = Z * scale[:, None]
    residual = _mapped(problem, "residuals", lambda: problem.residual_function)
    with np.errstate(all="ignore"):
        R = residual(Z, PARS)[0].reshape(-1, BLOCK, order="F").copy()
    nx, nu = problem.nx, problem.nu
    outputs = _mapped(fast, "outputs", lambda: fast.external("outputs"))
    Y = outputs(Zsi[:nx], Zsi[nx : nx + nu], P)[0].reshape(-1, BLOCK, order="F").copy()
    outside = _envelope(model, Zsi[: nx + nu, :n], Y[:, :n], P[:, :n], converged[:n])
    elapsed = (time.perf_counter() - start) / n
    return [
        ((kind, fast, (problem, LB[:, b], UB[:, b], P[:, b], PARS[:, b]), Zsi[:, b].copy(), int(iterations[b]),
          elapsed, R[:, b].copy(), Y[:, b].copy(), outside[b])
         if converged[b] else None, starts[:, b].copy())
        for b in range(n)
    ]  # fmt: skip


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
