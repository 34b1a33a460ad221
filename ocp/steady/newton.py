"""The Newton path of trim: a square trim (as many free unknowns as conditions) solved by damped
Newton iterations on the exact Jacobian, from the same physics guess as the NLP.

The unknowns free in a condition are those whose lower and upper bounds differ; fixed ones keep
their value. An iteration solves ``J_free dz = -g`` and halves the step until the residual norm
decreases. The answer is accepted only when every steady residual is below the trim tolerance and
every unknown lies strictly inside its bounds (no limit active); otherwise the caller falls back to
the IPOPT NLP, which also handles limits and non-square conditions.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from ocp.core.cache import cached
from ocp.core.fastcall import BufferedFunction

MAX_ITERATIONS = 20
MAX_HALVINGS = 10
#: largest scaled residual at which the iteration stops (1e-12 to 1e-11 in SI; the trim tolerance is 1e-8)
TARGET = 1e-10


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


def compiled_newton(newton, z0: np.ndarray, lbx: np.ndarray, ubx: np.ndarray, pars: np.ndarray):
    """:func:`newton_solve`'s ``(z, iterations, converged, seconds)`` by the generated loop
    ``newton(z0, pars) -> (z, norm, iterations, failed)`` (:func:`newton_function`, buffered)."""
    start = time.perf_counter()
    z, norm, iterations, failed = newton(z0, pars)
    free = lbx != ubx
    z = z.copy()
    inside = bool(((z[free] > lbx[free]) & (z[free] < ubx[free])).all())
    converged = not failed[0] and bool(norm[0] <= TARGET) and inside
    return z, int(iterations[0]), converged, time.perf_counter() - start


def newton_function(step: ca.Function, free: np.ndarray, name: str) -> ca.Function:
    """``name(z0, pars) -> (z, norm, iterations, failed)``: the loop of :func:`newton_solve` on
    ``step(z, pars) -> (norm, dz)`` (the Newton step of the free unknowns ``free``) as one
    Function, for generated code: the same iterations, halvings and stops. ``failed`` is 1 where
    the loop stops early (a step not finite, or no halving reducing the residual); converged is
    ``not failed and norm <= TARGET`` with ``z`` inside the bounds (:func:`compiled_newton`).

    Written out as nested branches, each taken only as far as the loop goes: level k (k
    iterations made) stops or searches along its step and hands the accepted point to level k + 1;
    halving k tries the scale 0.5**k and, unless the residual fell, halving k + 1. No iteration or
    halving is evaluated that the loop would not make, and nothing is copied for those it skips."""
    nz, nf, npar = free.size, int(free.sum()), step.size1_in(1)

    def inputs():
        return ca.MX.sym("z", nz), ca.MX.sym("norm"), ca.MX.sym("dz", nf), ca.MX.sym("pars", npar)

    def branch(label, condition, when_true, when_false, args):
        """``when_true(*args)`` if ``condition`` else ``when_false(*args)``, only the one taken."""
        return ca.Function.if_else(label, when_true, when_false)(condition, *args)

    search = _halving_search(step, free, name, inputs)
    z, norm, dz, pars = inputs()
    level = ca.Function(f"{name}_level{MAX_ITERATIONS}", [z, norm, dz, pars], [z, norm, MAX_ITERATIONS, 0])
    for k in reversed(range(MAX_ITERATIONS)):
        z, norm, dz, pars = inputs()
        found, tz, tn, tdz = search(z, norm, dz, pars)
        a = [ca.MX.sym("found"), ca.MX.sym("tz", nz), ca.MX.sym("tn"), ca.MX.sym("tdz", nf), *inputs()]
        onward = ca.Function(f"{name}_onward{k}", a, level(a[1], a[2], a[3], a[7]))
        stuck = ca.Function(f"{name}_stuck{k}", a, [a[4], a[5], k + 1, 1])  # no halving helped
        searched = ca.Function(f"{name}_searched{k}", [z, norm, dz, pars],
                               branch(f"{name}_after{k}", found, onward, stuck, [found, tz, tn, tdz, z, norm, dz, pars]))  # fmt: skip
        args = inputs()
        not_finite = ca.Function(f"{name}_not_finite{k}", list(args), [args[0], args[1], k + 1, 1])
        args = inputs()
        go = ca.Function(f"{name}_go{k}", list(args),
                         branch(f"{name}_finite{k}", all_finite(args[2]), searched, not_finite, args))  # fmt: skip
        args = inputs()
        stop = ca.Function(f"{name}_stop{k}", list(args), [args[0], args[1], k, 0])
        args = inputs()
        level = ca.Function(f"{name}_level{k}", list(args),
                            branch(f"{name}_on{k}", args[1] > TARGET, go, stop, args))  # fmt: skip
    z0, pars = ca.MX.sym("z0", nz), ca.MX.sym("pars", npar)
    norm0, dz0 = step(z0, pars)
    return ca.Function(
        name, [z0, pars], level(z0, norm0, dz0, pars), ["z0", "pars"], ["z", "norm", "iterations", "failed"]
    )


def _halving_search(step, free, name, inputs) -> ca.Function:
    """``(z, norm, dz, pars) -> (found, trial z, its norm, its dz)``: the first of ``z + dz``,
    ``z + dz / 2``, ... (MAX_HALVINGS of them) whose norm is finite and below ``norm``."""
    nz, nf = free.size, int(free.sum())
    z, norm, dz, pars = inputs()
    search = ca.Function(f"{name}_search{MAX_HALVINGS}", [z, norm, dz, pars], [0, z, norm, dz])  # none
    for k in reversed(range(MAX_HALVINGS)):
        z, norm, dz, pars = inputs()
        entries = ca.vertsplit(z)
        for j, i in enumerate(np.flatnonzero(free)):
            entries[i] = entries[i] + 0.5**k * dz[j]  # z[free] += scale * dz, scale = 0.5**k exactly
        trial = ca.vertcat(*entries)
        trial_norm, trial_dz = step(trial, pars)
        better = ca.logic_and(all_finite(trial_norm), trial_norm < norm)
        a = [ca.MX.sym("trial", nz), ca.MX.sym("trial_norm"), ca.MX.sym("trial_dz", nf), *inputs()]
        accept = ca.Function(f"{name}_accept{k}", a, [1, a[0], a[1], a[2]])
        further = ca.Function(f"{name}_further{k}", a, search(*a[3:]))
        halving = ca.Function.if_else(f"{name}_halving{k}", accept, further)
        search = ca.Function(f"{name}_search{k}", [z, norm, dz, pars],
                             halving(better, trial, trial_norm, trial_dz, z, norm, dz, pars))  # fmt: skip
    return search


def all_finite(v):
    """(CasADi) 1 where every entry of ``v`` is a finite number (not NaN, not infinite)."""
    if v.numel() == 0:
        return ca.MX(1)
    return ca.logic_and(ca.mmin(v == v), ca.mmax(ca.fabs(v)) < ca.inf)
