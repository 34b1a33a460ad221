"""The Newton path of trim: a square trim (as many free unknowns as conditions) solved by damped
Newton iterations on the exact Jacobian, from the same physics guess as the NLP.

The unknowns free in a condition are those whose lower and upper bounds differ; fixed ones keep
their value. An iteration solves ``J_free dz = -g`` and halves the step until the residual norm
decreases. The answer is accepted only when every steady residual is below the trim tolerance and
every unknown lies strictly inside its bounds (no limit active); otherwise the caller falls back to
the IPOPT NLP, which also handles limits and non-square conditions.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ocp.core.cache import cached
from ocp.core.fastcall import BufferedFunction

MAX_ITERATIONS = 20
MAX_HALVINGS = 10
TARGET = 1e-11  # largest scaled residual at which the iteration stops (below the trim tolerance)


def _evaluator(problem) -> BufferedFunction:
    return cached(
        problem, "newton_evaluator", lambda: BufferedFunction(problem.newton_function), per_thread=True
    )


def newton_solve(problem, z0: np.ndarray, lbx: np.ndarray, ubx: np.ndarray, pars: np.ndarray):
    """``(z, iterations, converged, seconds)`` in scaled variables: Newton from ``z0`` with the
    unknowns where ``lbx == ubx`` held; ``converged`` only when the residual reached ``TARGET``
    and ``z`` lies strictly inside the bounds."""
    start = time.perf_counter()
    free = lbx != ubx
    evaluate = _evaluator(problem)
    z = z0.copy()
    g, J = evaluate(z, pars)
    norm = float(np.max(np.abs(g))) if g.size else 0.0
    iterations = 0
    if int(free.sum()) != g.size:
        return z, 0, False, time.perf_counter() - start
    while norm > TARGET and iterations < MAX_ITERATIONS:
        iterations += 1
        try:
            step = np.linalg.solve(J[:, free], -g)
        except np.linalg.LinAlgError:
            return z, iterations, False, time.perf_counter() - start
        if not np.all(np.isfinite(step)):
            return z, iterations, False, time.perf_counter() - start
        scale = 1.0
        for _ in range(MAX_HALVINGS):
            trial = z.copy()
            trial[free] += scale * step
            g, J = evaluate(trial, pars)
            trial_norm = float(np.max(np.abs(g)))
            if np.isfinite(trial_norm) and trial_norm < norm:
                break
            scale *= 0.5
        else:
            return z, iterations, False, time.perf_counter() - start
        z, norm = trial, trial_norm
    inside = bool(np.all(z[free] > lbx[free]) and np.all(z[free] < ubx[free]))
    return z, iterations, bool(norm <= TARGET and inside), time.perf_counter() - start


def newton_steps(step, z0: np.ndarray, lbx: np.ndarray, ubx: np.ndarray, pars: np.ndarray):
    """:func:`newton_solve` with the step computed by ``step(z, pars) -> (norm, dz)`` (the
    compiled one of :mod:`ocp.steady.compiled_trim`, for the free unknowns of ``lbx != ubx``):
    the same iteration, halvings and acceptance, one call per trial point."""
    start = time.perf_counter()
    free = lbx != ubx
    z = z0.copy()
    norm, dz = step(z, pars)
    norm, dz = float(norm[0]), dz.copy()
    iterations = 0
    while norm > TARGET and iterations < MAX_ITERATIONS:
        iterations += 1
        if not all(map(math.isfinite, dz.tolist())):
            return z, iterations, False, time.perf_counter() - start
        scale = 1.0
        for _ in range(MAX_HALVINGS):
            trial = z.copy()
            trial[free] += scale * dz
            trial_norm, trial_dz = step(trial, pars)
            trial_norm = float(trial_norm[0])
            if math.isfinite(trial_norm) and trial_norm < norm:
                break
            scale *= 0.5
        else:
            return z, iterations, False, time.perf_counter() - start
        z, norm, dz = trial, trial_norm, trial_dz.copy()
    inside = bool(((z[free] > lbx[free]) & (z[free] < ubx[free])).all())
    return z, iterations, bool(norm <= TARGET and inside), time.perf_counter() - start
