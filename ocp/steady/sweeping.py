"""Envelope sweeps: trims over a grid of conditions or parameters, on any
``concurrent.futures.Executor`` (threads, processes, Dask distributed's ``client.get_executor()``).

Every point is solved from the deterministic physics guess, as a single ``ocp.trim`` would solve it,
so a point's answer never depends on the executor, the order of the grid or its neighbours (a warm
start from a neighbour can converge to another, sometimes absurd, trim of the same condition).
Failed points stay in the table with their message, points outside the model's data envelope are
marked; none is dropped.

A grid has at most :data:`~ocp.core.limits.MAX_SWEEP_POINTS` points, checked (with every value)
before anything is solved. Ctrl-C stops a sweep at once and keeps what it finished: the
:class:`SweepInterrupted` raised (a ``KeyboardInterrupt``) carries the points done so far as a
:class:`SweepResult` with ``complete`` False."""

from __future__ import annotations

import csv
import itertools
import os
import signal
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ocp.core import interrupts
from ocp.core.errors import InputError, shorten
from ocp.core.files import atomic_path
from ocp.core.model import Model
from ocp.core.registry import as_model
from ocp.steady.batch import BLOCK, solve_conditions
from ocp.steady.compiled_trim import prepare_for_many
from ocp.steady.condition import CONDITION_UNITS
from ocp.steady.result import TrimPoint
from ocp.steady.sweep_grid import grid_points, sweep_conditions
from ocp.steady.sweep_parallel import run_pieces, stop_requested

#: the message of a grid point an interrupted sweep did not reach (its CSV row)
NOT_COMPUTED = "not computed: the sweep was interrupted before this point"


@dataclass
class SweepResult:
    """Trim points over a grid; ``points[k]`` belongs to ``grid_values[k]`` ({name: value})."""

    model: str
    grid: dict[str, list[float]]
    grid_values: list[dict[str, float]]
    points: list[TrimPoint]
    complete: bool = True  # False: interrupted, the points finished before it only
    interrupted: bool = False
    planned: int | None = None  # grid points of the whole sweep (None: as many as ``points``)

    def __repr__(self) -> str:
        names = ", ".join(f"{k} ({len(v)})" for k, v in self.grid.items())
        state = "" if self.complete else ", interrupted"
        return (
            f"<SweepResult {self.model} over {names}: {self.succeeded} of {len(self.points)} trimmed{state}>"
        )

    @property
    def succeeded(self) -> int:
        return sum(p.success for p in self.points)

    @property
    def points_outside_envelope(self) -> int:
        """How many successful points lie outside the model's data envelope."""
        return sum(p.success and not p.within_envelope for p in self.points)

    def rows(self) -> list[dict]:
        """One flat row per point: grid values, success, message, states, controls, outputs."""
        out = []
        for values, point in zip(self.grid_values, self.points, strict=True):
            row = {**values, "success": point.success, "status": point.status, "iterations": point.iterations,
                   "solve_time_s": point.solve_time_s, "max_residual": point.max_residual,
                   "within_envelope": point.within_envelope,
                   "outside_envelope": "; ".join(m.message for m in point.outside_envelope)}  # fmt: skip
            row.update({f"state.{k}": v for k, v in point.state.items()})
            row.update({f"controls.{k}": v for k, v in point.controls.items()})
            row.update({f"outputs.{k}": v for k, v in point.outputs.items()})
            row["message"] = point.message
            out.append(row)
        return out

    def not_computed(self) -> list[dict[str, float]]:
        """The grid values of the points an interruption left unsolved (grid order; none for a
        complete sweep)."""
        if self.complete:
            return []
        done = {tuple(v[n] for n in self.grid) for v in self.grid_values}
        return [v for v in grid_points(self.grid) if tuple(v[n] for n in self.grid) not in done]

    def to_dict(self) -> dict:
        return {
            "model": self.model,
            "grid": self.grid,
            "complete": self.complete,
            "interrupted": self.interrupted,
            "planned_points": len(self.points) if self.planned is None else self.planned,
            "points": len(self.points),
            "succeeded": self.succeeded,
            "points_outside_envelope": self.points_outside_envelope,
            "results": [
                {"grid": v, **p.to_dict()} for v, p in zip(self.grid_values, self.points, strict=True)
            ],
        }

    def to_csv(self, path: str | Path) -> Path:
        """Write :meth:`rows` to ``path`` (header: column names with their SI units); an interrupted
        sweep's file also has a row for each grid point it did not reach (status ``not_computed``,
        the grid values and the message only)."""
        path = Path(path)
        rows = self.rows()
        if not rows:
            raise InputError(f"the sweep has no finished point to write to '{shorten(str(path))}'")
        keys = list(rows[0])
        # an interrupted sweep's file has a row for every grid point: those it did not reach say so
        missing = [{**values, "success": False, "status": "not_computed", "message": NOT_COMPUTED}
                   for values in self.not_computed()]  # fmt: skip
        with atomic_path(path, "CSV file") as temporary, temporary.open("w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=keys, restval="")
            writer.writerow(dict(zip(keys, self._csv_header(keys), strict=True)))
            writer.writerows(rows)
            writer.writerows(missing)
        return path

    def _csv_header(self, keys: list[str]) -> list[str]:
        """The CSV's column names: the row keys with their SI unit (``speed [m/s]``,
        ``state.alpha [rad]``), a dimensionless value without one."""
        first = next((p for p in self.points if p.success), self.points[0])
        units = {**first.units, **CONDITION_UNITS}

        def header(key: str) -> str:
            name = key.split(".", 1)[1] if key.split(".", 1)[0] in ("state", "controls", "outputs") else key
            unit = units.get(name, "")
            return key if unit in ("", "-") else f"{key} [{unit}]"

        return [header(key) for key in keys]

    def report(self, units: str | None = None) -> str:
        """The table of points, grid values and controls in the display units ``units`` (``si``,
        ``imperial``, ``aviation``; default the current system)."""
        from ocp.core.display import check_system, to_display

        system = check_system(units)
        names = list(self.grid)
        controls = list(self.points[0].controls) if self.points else []
        known = {**CONDITION_UNITS, **(self.points[0].units if self.points else {})}

        def shown(name: str, value: float) -> float:
            return to_display(value, known.get(name, "-"), name, system)[0]

        def head(name: str) -> str:
            unit = to_display(0.0, known.get(name, "-"), name, system)[1]
            return name if unit in ("-", "") else f"{name}[{unit}]"

        header = [head(n) for n in names] + ["ok", "envelope", head("alpha")] + [head(c) for c in controls]
        outside = (
            f", {self.points_outside_envelope} outside the data envelope"
            if self.points_outside_envelope
            else ""
        )
        lines = (
            [f"WARNING: {self.points_outside_envelope} trimmed points lie outside the model's data envelope"]
            if outside
            else []
        )
        lines += [
            f"{self.model} sweep: {self.succeeded}/{len(self.points)} trimmed{outside}{self._interrupted()}",
            "  ".join(f"{h:>{max(12, len(h))}}" for h in header),
        ]
        for values, p in zip(self.grid_values, self.points, strict=True):
            cells = [f"{shown(n, values[n]):>12.6g}" for n in names]
            cells.append(f"{'yes' if p.success else 'NO':>12}")
            cells.append(f"{('inside' if p.within_envelope else 'OUTSIDE') if p.success else '-':>12}")
            cells.append(f"{shown('alpha', p.state['alpha']):>12.5g}" if p.success else f"{'-':>12}")
            cells += [f"{shown(c, p.controls[c]):>12.5g}" if p.success else f"{'-':>12}" for c in controls]
            lines.append("  ".join(f"{c:>{max(12, len(h))}}" for c, h in zip(cells, header, strict=True)))
            if not p.success:
                lines.append(f"    {p.message}")
            elif not p.within_envelope:
                lines.append("    outside: " + "; ".join(m.message for m in p.outside_envelope))
        return "\n".join(lines)

    __str__ = report

    def _interrupted(self) -> str:
        return "" if self.complete else f" (interrupted after {len(self.points)} of {self.planned} points)"

    def plot(self, path: str | Path, controls: Sequence[str] | None = None) -> Path:
        from ocp.steady.sweep_plots import plot_sweep

        return plot_sweep(self, path, controls)


class SweepInterrupted(interrupts.Interrupted):
    """Ctrl-C (or SIGTERM) during :func:`sweep`; ``result`` holds the points finished before it."""

    def __init__(self, result: SweepResult, signum: int = signal.SIGINT):
        super().__init__(signum)
        self.result = result


def _solve_chunk(model: Model, conditions: list, submitted: float | None = None) -> list[TrimPoint]:
    """Solve conditions in order, each from the physics guess (see the module docstring); a piece
    of an interrupted sweep (see :mod:`ocp.steady.sweep_parallel`) returns the points it finished."""
    return solve_conditions(model, conditions, stop=lambda: stop_requested(submitted))


def sweep(
    model: Model,
    grid: Mapping[str, Sequence[float]],
    executor: Executor | None = None,
    progress: Callable[[int, int], None] | None = None,
    chunks: int | None = None,
    **condition,
) -> SweepResult:
    """Trim ``model`` at every point of ``grid``; failed points stay in the result with their message.

    Each point is solved from the physics guess, so its answer is the one ``ocp.trim`` gives for
    that condition whatever the executor and the order of the grid.

    Parameters
    ----------
    model : Model or str
    grid : dict of name to a sequence of values (SI)
        names may be trim conditions (speed, altitude, ...), model parameters, or controls (held
        fixed); the last name varies fastest
    executor : concurrent.futures.Executor, optional
        threads, processes or Dask (``client.get_executor()``); the grid is cut into ``chunks``
        contiguous pieces solved in parallel
    progress : callable ``(done, total)``, optional
        called as points finish
    chunks : int, optional
        pieces of the grid for an executor (default twice the CPU count)
    **condition
        the keywords of :func:`ocp.trim`, applied to every point
    """
    model = as_model(model)
    if chunks is not None and (
        isinstance(chunks, bool) or not isinstance(chunks, int | np.integer) or chunks < 1
    ):
        raise InputError(
            f"sweep: chunks must be a whole number of at least 1 (or None: automatic), got {chunks!r}"
        )
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise InputError(
            f"sweep: executor must be a concurrent.futures executor (with submit) or None, got {shorten(repr(executor))}"
        )
    if progress is not None and not callable(progress):
        raise InputError(
            f"sweep: progress must be a function of (done, total) or None, got {shorten(repr(progress))}"
        )
    grid, grid_values, conditions = sweep_conditions(model, grid, **condition)
    total = len(conditions)
    with interrupts.recording():
        if executor is None:
            prepare_for_many(model, total)
            points: list[TrimPoint] = []
            try:
                for start in range(0, total, BLOCK):
                    solve_conditions(model, conditions[start : start + BLOCK], out=points)
                    if progress:
                        progress(len(points), total)
            except BaseException as exc:  # an interrupt, possibly disguised by a C extension
                if not interrupts.is_interrupt(exc):
                    raise
                partial = SweepResult(
                    model.label, grid, grid_values[: len(points)], points, False, True, total
                )
                raise SweepInterrupted(partial, interrupts.signal_of(exc)) from None
        else:
            points, grid_values = _run_parallel(
                model, conditions, grid, grid_values, executor, progress, chunks
            )
    return SweepResult(model=model.label, grid=grid, grid_values=grid_values, points=points)


def _run_parallel(model, conditions, grid, grid_values, executor, progress, chunks):
    """Solve contiguous pieces of the grid on ``executor``; on an interrupt, raise SweepInterrupted
    with every point the pieces finished."""
    total = len(conditions)
    n = chunks or 2 * (os.cpu_count() or 1)
    bounds = np.linspace(0, total, min(n, total) + 1).astype(int)
    spans = [(a, b) for a, b in itertools.pairwise(bounds) if b > a]
    finished, interrupt = run_pieces(executor, _solve_chunk, model, conditions, spans, progress, total)
    points, values = [], []
    for k in sorted(finished):
        a, _ = spans[k]
        for point in finished[k]:
            point._model = model
        points += finished[k]
        values += grid_values[a : a + len(finished[k])]
    if interrupt is not None:
        partial = SweepResult(model.label, grid, values, points, False, True, total)
        raise SweepInterrupted(partial, interrupts.signal_of(interrupt)) from None
    return points, values
