"""Meshes, the per-interval error estimate and the refinement loop.

A :class:`Mesh` divides a phase's normalised time [0, 1] into intervals (fractions summing to 1),
each with its own collocation degree (LGR; trapezoidal collocation ignores the degree).

**Error estimate** (:func:`estimate_errors`): on each interval the collocation polynomials are
differentiated and compared with the dynamics evaluated on them, between the collocation points,
at Gauss-Legendre points. The estimate of interval k is

    e_k = max_i  int_{interval k} |xdot_poly_i(t) - f_i(x_poly(t), u_poly(t), p)| dt / scale_i,

the state error (in units of each state's scale, its nominal magnitude) that the residual of the
dynamics accumulates across the interval. It vanishes when the polynomials solve the equations.

**Refinement** (:func:`refine_mesh`, the hp rule of Patterson, Hager & Rao, 2015): an LGR interval
with e_k above the tolerance raises its degree by ``ceil(log(e_k / tol) / log(d_k))``; when that
would pass ``max_degree`` it is split into ``max(2, ceil(d_new / min_degree))`` equal intervals of
the initial degree. A trapezoidal interval is split into ``ceil(sqrt(e_k / tol))`` (2 to 8) parts.
:func:`refine_loop` re-solves from the previous solution until every interval meets the tolerance,
the iteration cap is reached, or the interval cap stops further refinement, and records each
iteration in the mesh history.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ocp.core import interrupts
from ocp.core.errors import InputError
from ocp.maneuvers.collocation import MAX_DEGREE, Transcription, check_degree

log = logging.getLogger("ocp.maneuvers")

ERROR_POINTS_EXTRA = 4  # Gauss-Legendre points per interval beyond its degree


@dataclass(frozen=True)
class Mesh:
    """Interval fractions of a phase (sum 1) and the collocation degree of each interval."""

    fractions: tuple[float, ...]
    degrees: tuple[int, ...]

    def __post_init__(self):
        f = tuple(float(x) for x in self.fractions)
        d = tuple(check_degree(x) for x in self.degrees)
        if not f or len(f) != len(d):
            raise InputError("a mesh needs one degree per interval and at least one interval")
        if any(not (x > 0 and math.isfinite(x)) for x in f):
            raise InputError("mesh interval fractions must be positive")
        total = sum(f)
        object.__setattr__(self, "fractions", tuple(x / total for x in f))
        object.__setattr__(self, "degrees", d)

    @classmethod
    def uniform(cls, intervals: int = 10, degree: int = 3) -> Mesh:
        if isinstance(intervals, bool) or not isinstance(intervals, int | np.integer) or intervals < 1:
            raise InputError(f"intervals must be a positive integer, got {intervals!r}")
        return cls((1.0 / intervals,) * int(intervals), (check_degree(degree),) * int(intervals))

    @property
    def intervals(self) -> int:
        return len(self.fractions)

    def transcription(self, name: str) -> Transcription:
        return Transcription(name, self.fractions, self.degrees)

    def nodes(self, transcription: str) -> int:
        return self.intervals + 1 if transcription == "trapezoidal" else sum(self.degrees) + 1


def estimate_errors(phase) -> np.ndarray:
    """Per-interval error estimate of a solved phase (see the module docstring).

    ``phase`` is a :class:`ocp.maneuvers.trajectory.PhaseTrajectory`."""
    tr: Transcription = phase.transcription
    s_all, w_all, k_all = [], [], []
    for k in range(tr.intervals):
        n = int(tr.degrees[k]) + ERROR_POINTS_EXTRA
        g, gw = np.polynomial.legendre.leggauss(n)
        s_all.append(tr.starts[k] + tr.fractions[k] * (g + 1) / 2)
        w_all.append(tr.fractions[k] * phase.duration * gw / 2)
        k_all.append(np.full(n, k))
    s = np.concatenate(s_all)
    w = np.concatenate(w_all)
    ks = np.concatenate(k_all)
    x, xdot, u = tr.interpolate(phase.X, phase.U, phase.F, s, phase.duration)
    f = np.asarray(phase.model.dynamics.map(s.size)(x, u, np.repeat(phase.p.reshape(-1, 1), s.size, 1)))
    residual = np.abs(xdot - f) * w / phase.state_scale.reshape(-1, 1)
    errors = np.zeros(tr.intervals)
    for k in range(tr.intervals):
        errors[k] = float(np.max(residual[:, ks == k].sum(axis=1)))
    return errors


def refine_mesh(
    mesh: Mesh,
    errors: np.ndarray,
    tolerance: float,
    transcription: str,
    *,
    min_degree: int,
    max_degree: int,
    max_intervals: int,
) -> Mesh | None:
    """The refined mesh, or None when every interval meets the tolerance or the interval cap is hit."""
    fractions: list[float] = []
    degrees: list[int] = []
    changed = False
    for f, d, e in zip(mesh.fractions, mesh.degrees, errors, strict=True):
        if not e > tolerance:
            fractions.append(f)
            degrees.append(d)
            continue
        changed = True
        ratio = e / tolerance
        if transcription == "trapezoidal":
            parts = int(min(8, max(2, math.ceil(math.sqrt(ratio)))))
            fractions += [f / parts] * parts
            degrees += [d] * parts
            continue
        raise_by = max(1, math.ceil(math.log(ratio) / math.log(max(d, 2))))
        if d + raise_by <= max_degree:
            fractions.append(f)
            degrees.append(d + raise_by)
        else:
            parts = max(2, math.ceil((d + raise_by) / min_degree))
            fractions += [f / parts] * parts
            degrees += [min_degree] * parts
    if not changed:
        return None
    if len(fractions) > max_intervals:
        log.info(
            "mesh refinement stopped: %d intervals would exceed the cap of %d", len(fractions), max_intervals
        )
        return None
    return Mesh(tuple(fractions), tuple(degrees))


@dataclass(frozen=True)
class RefinementSettings:
    """Settings of the refinement loop (see :meth:`ocp.maneuvers.problem.Maneuver.solve`)."""

    tolerance: float = 1e-6
    max_iterations: int = 5
    max_degree: int = 8
    max_intervals: int = 300

    def __post_init__(self):
        if not (self.tolerance > 0 and math.isfinite(self.tolerance)):
            raise InputError(f"mesh tolerance must be a positive number, got {self.tolerance!r}")
        if not isinstance(self.max_iterations, int) or self.max_iterations < 0:
            raise InputError(f"max_refinements must be a non-negative integer, got {self.max_iterations!r}")
        check_degree(self.max_degree)
        if self.max_degree > MAX_DEGREE:
            raise InputError(f"max_degree must be at most {MAX_DEGREE}")
        if not isinstance(self.max_intervals, int) or self.max_intervals < 1:
            raise InputError(f"max_intervals must be a positive integer, got {self.max_intervals!r}")


class SolveInterrupted(interrupts.Interrupted):
    """Ctrl-C (or SIGTERM) during a mesh refinement after a mesh was solved: ``solution`` is the
    most accurate successful mesh's, its ``refinement_note`` saying so (judged, as a finished
    solve's is, by the time :meth:`ocp.maneuvers.problem.Maneuver.solve` raises it)."""

    def __init__(self, solution, signum: int, kept: str):
        super().__init__(signum)
        self.solution = solution
        self.kept = kept  # which mesh it is, in words


def unverified(solution, exc: BaseException) -> BaseException:
    """What to raise for ``exc`` met while ``solution`` (a finished solve) was being checked: a
    SolveInterrupted keeping it, marked not verified (failed), when ``exc`` is an interrupt;
    else ``exc`` itself."""
    if not interrupts.is_interrupt(exc):
        return exc
    signum = interrupts.signal_of(exc)
    interrupts.clear()
    solution.success = False
    solution.message = "interrupted while its re-simulation checked it: the solution is not verified"
    return SolveInterrupted(
        solution, signum, "the last mesh's solution, not verified (its check was interrupted)"
    )


def refine_loop(
    solve: Callable,
    meshes: dict[str, Mesh],
    transcriptions: dict[str, str],
    settings: RefinementSettings | None,
    guess=None,
    callback: Callable[[dict], None] | None = None,
    deadline: float | None = None,
):
    """Solve on ``meshes`` and, with ``settings``, refine until the error estimate meets the
    tolerance. ``solve(meshes, guess) -> ManeuverSolution``. Returns the last solution with its
    ``mesh_history`` (one entry per solve) and ``mesh_converged`` set; when a later mesh fails, or
    the ``deadline`` (a ``time.perf_counter()`` value) passes, the most accurate successful mesh so
    far is returned instead, with ``refinement_note`` saying so; an interrupt raises
    :class:`SolveInterrupted` with it (a plain interrupt before any mesh succeeded)."""
    history: list[dict] = []
    best, note = None, None
    min_degree = {name: min(m.degrees) for name, m in meshes.items()}
    iteration = 0
    try:  # an interrupt anywhere in the loop keeps the best mesh so far
        while True:
            start = time.perf_counter()
            solution = solve(meshes, guess)
            errors = {ph.name: estimate_errors(ph) for ph in solution.phases}
            max_error = max(float(np.max(e)) for e in errors.values())
            entry = {
                "iteration": iteration,
                "intervals": sum(m.intervals for m in meshes.values()),
                "nodes": sum(meshes[n].nodes(transcriptions[n]) for n in meshes),
                "max_degree": max(max(m.degrees) for m in meshes.values()),
                "max_error": max_error,
                "phases": {
                    n: {
                        "intervals": meshes[n].intervals,
                        "degrees": list(meshes[n].degrees),
                        "max_error": float(np.max(errors[n])),
                    }
                    for n in meshes
                },
                "objective": solution.objective,
                "status": solution.status,
                "iterations": solution.iterations,
                "solve_time_s": solution.solve_time_s,
                "wall_time_s": time.perf_counter() - start,
            }
            history.append(entry)
            log.info(
                "mesh iteration %d: %d intervals, max error %.3g", iteration, entry["intervals"], max_error
            )
            if callback is not None:
                limits = {
                    "tolerance": None if settings is None else settings.tolerance,
                    "refinements_left": 0 if settings is None else settings.max_iterations - iteration,
                }
                callback({"event": "mesh_iteration", **entry, **limits})
            for ph in solution.phases:
                ph.interval_errors = errors[ph.name]
            solution.mesh_history = list(history)
            solution.mesh_converged = bool(settings is not None and max_error <= settings.tolerance)
            if solution.success and (best is None or _better(solution, max_error, best)):
                best = (solution, max_error, iteration)
            converged = settings is None or max_error <= settings.tolerance
            late = deadline is not None and time.perf_counter() > deadline
            if not solution.success or (late and not converged):
                note = _fallback_note(solution, iteration, best, late)
                break
            if converged or settings is None or iteration >= settings.max_iterations:
                break
            refined = {
                name: refine_mesh(
                    mesh,
                    errors[name],
                    settings.tolerance,
                    transcriptions[name],
                    min_degree=min_degree[name],
                    max_degree=settings.max_degree,
                    max_intervals=settings.max_intervals,
                )
                for name, mesh in meshes.items()
            }
            if all(m is None for m in refined.values()):
                break
            next_meshes = {name: (refined[name] or mesh) for name, mesh in meshes.items()}
            if deadline is not None:
                # a mesh's build and solve grow at least linearly with its nodes: do not start one that
                # cannot finish within the budget (IPOPT's own wall-time limit cannot stop the build)
                nodes = sum(next_meshes[n].nodes(transcriptions[n]) for n in next_meshes)
                expected = entry["wall_time_s"] * nodes / max(entry["nodes"], 1)
                if time.perf_counter() + expected > deadline:
                    note = (
                        f"refinement stopped before mesh iteration {iteration + 1} ({nodes} nodes, about "
                        f"{expected:.0f} s by the last mesh's time) would pass the time budget (max_time); "
                        f"returning mesh iteration {best[2]}, the most accurate successful mesh "
                        f"(error estimate {best[1]:.3g})"
                    )
                    break
            meshes = next_meshes
            guess = solution
            iteration += 1
    except BaseException as exc:
        if best is None or not interrupts.is_interrupt(exc):
            raise
        signum = interrupts.signal_of(exc)
        interrupts.clear()  # handled here: the solution below is what it keeps
        kept = f"mesh iteration {best[2]}, the most accurate successful mesh (error estimate {best[1]:.3g})"
        note = f"interrupted at mesh iteration {iteration}; returning {kept}"
        raise SolveInterrupted(_finished(best[0], history, note, settings), signum, kept) from None
    if note is not None and best is not None and best[0] is not solution:
        solution = best[0]
    return _finished(solution, history, note, settings)


def _finished(solution, history: list[dict], note: str | None, settings):
    solution.mesh_history = history
    solution.refinement_note = note
    solution.mesh_tolerance = None if settings is None else settings.tolerance
    return solution


def _better(solution, max_error: float, best) -> bool:
    """A Solve_Succeeded mesh beats an acceptable-level one; then the smaller error estimate wins."""
    rank = solution.status == "Solve_Succeeded"
    best_rank = best[0].status == "Solve_Succeeded"
    return rank > best_rank or (rank == best_rank and max_error <= best[1])


def _fallback_note(solution, iteration: int, best, late: bool) -> str:
    why = "exceeded the time budget (max_time)" if late else f"failed ({solution.status})"
    if best is not None and best[0] is solution:
        return (
            f"mesh iteration {iteration} reached the time budget (max_time) before the mesh tolerance was "
            f"met; returning it (error estimate {best[1]:.3g})"
        )
    if best is None:
        return f"mesh iteration {iteration} {why}; no earlier mesh succeeded"
    return (
        f"mesh iteration {iteration} {why}; returning mesh iteration {best[2]}, the most accurate "
        f"successful mesh (error estimate {best[1]:.3g})"
    )
