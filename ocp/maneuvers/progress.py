"""Progress of a maneuver solve: the events :meth:`Maneuver.solve` reports, and a printer of them.

``Maneuver.solve(progress=f)`` calls ``f(event)`` with a dict whose ``"event"`` is one of

* ``"mesh_start"``: ``mesh`` (0 first), ``intervals``, ``nodes``, ``refine``, before the NLP of a
  mesh is built;
* ``"iteration"``: ``mesh``, ``iteration`` (0 first), ``objective`` (in its own units),
  ``primal_infeasibility``, ``dual_infeasibility``, ``barrier`` (IPOPT's inf_pr, inf_du, mu) and
  ``elapsed_s`` (s since IPOPT started on this mesh), once per IPOPT iteration
  (:mod:`ocp.maneuvers.iterations`);
* ``"solve"``: ``mesh``, ``status``, ``success``, ``iterations``, ``objective``, ``solve_time_s``,
  ``build_time_s``, when IPOPT returns;
* ``"mesh_iteration"``: the mesh's entry of the solution's ``mesh_history`` (``iteration`` is the
  mesh, ``max_error`` its error estimate) with ``tolerance`` (None without refinement) and
  ``refinements_left``;
* ``"verify"``: ``resimulate``, before the accuracy check; ``"done"``: ``success``, ``status``,
  ``meshes``, ``iterations``, ``elapsed_s`` (s since the solve began), ``note`` (why the
  refinement stopped early, or None); ``"stopped"``: ``error``
  (the exception's type), when an exception (an interrupt, an error) ends the solve.

The ``callback`` of ``solve`` receives the ``"solve"`` and ``"mesh_iteration"`` events only.
:class:`SolveProgress` prints the events as a status line (:class:`ocp.core.progress.StatusLine`)
and one line per mesh; ``progress=True`` uses it on stderr.
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Iterator

from ocp.core.errors import InputError
from ocp.core.progress import StatusLine, duration_text

CALLBACK_EVENTS = ("solve", "mesh_iteration")


class Notifier:
    """Sends a solve's events to ``callback`` (mesh events) and ``progress`` (all of them)."""

    def __init__(self, callback, progress, transcriptions: dict[str, str], settings):
        if progress is True:
            progress = SolveProgress()
        elif progress is False:
            progress = None
        if progress is not None and not callable(progress):
            raise InputError(
                f"progress must be a function of one dict, True or None, got {type(progress).__name__}"
            )
        if callback is not None and not callable(callback):
            raise InputError(f"callback must be a function of one dict, got {type(callback).__name__}")
        self.callback, self.progress = callback, progress
        self.transcriptions, self.settings = transcriptions, settings
        self.meshes = self.iterations = 0
        self.start = time.perf_counter()

    def __call__(self, event: dict) -> None:
        if event.get("event") == "solve":
            self.iterations += int(event.get("iterations", 0))
        if self.callback is not None and event.get("event") in CALLBACK_EVENTS:
            self.callback(event)
        if self.progress is not None:
            self.progress(event)

    def mesh_start(self, meshes: dict) -> int:
        """Announce the next mesh; returns its index."""
        index, self.meshes = self.meshes, self.meshes + 1
        if self.progress is not None:
            self.progress(
                {
                    "event": "mesh_start",
                    "mesh": index,
                    "intervals": sum(m.intervals for m in meshes.values()),
                    "nodes": sum(m.nodes(self.transcriptions[n]) for n, m in meshes.items()),
                    "refine": self.settings is not None,
                }
            )
        return index

    def continuation(self, text: str) -> None:
        """Say that an easier problem is solved first (:mod:`ocp.maneuvers.continuation`)."""
        self({"event": "continuation", "text": text})

    def verifying(self, resimulate: bool) -> None:
        self({"event": "verify", "resimulate": bool(resimulate)})

    def done(self, solution):
        self(
            {
                "event": "done",
                "success": bool(solution.success),
                "status": solution.status,
                "meshes": self.meshes,
                "iterations": self.iterations,
                "elapsed_s": time.perf_counter() - self.start,
                "note": getattr(solution, "refinement_note", None),
            }
        )
        return solution

    @contextlib.contextmanager
    def solving(self) -> Iterator[None]:
        """Report ``"stopped"`` when an exception leaves the block."""
        try:
            yield
        except BaseException as exc:
            if self.progress is not None:
                with contextlib.suppress(Exception):
                    self.progress({"event": "stopped", "error": type(exc).__name__})
            raise


def passes_expected(history: list[dict], tolerance: float, left: int) -> str:
    """What is left of a refinement after the last mesh of ``history`` (entries with
    ``max_error``): the further passes the error's decrease rate predicts, at most ``left``."""
    error = history[-1]["max_error"]
    if error <= tolerance:
        return "tolerance met"
    if left <= 0:
        return "refinement limit reached (max_refinements)"
    cap = f"at most {left} left"
    previous = history[-2]["max_error"] if len(history) > 1 else None
    if previous is None or not (0 < error < previous):
        word = "first mesh" if previous is None else "the error did not decrease"
        return f"at least 1 more pass expected ({word}; {cap})"
    passes = math.ceil(math.log(tolerance / error) / math.log(error / previous) - 1e-9)
    if passes > left:
        return f"about {passes} more passes needed at this rate, more than the {left} left"
    return f"about {passes} more pass{'es' if passes > 1 else ''} expected ({cap})"


def _number(value, fmt: str = ".3g") -> str:
    return "-" if value is None else format(value, fmt)


class SolveProgress:
    """Print a solve's progress: a status line that follows IPOPT's iterations (redrawn on a
    terminal, a plain line now and then otherwise) and one line per mesh with its size, IPOPT's
    result, the error estimate against the tolerance and the passes expected.

    ``prefix`` starts every line (a task's name and a colon, an indent); ``status`` is the
    :class:`StatusLine` to write on (default stderr)."""

    def __init__(self, prefix: str = "", status: StatusLine | None = None):
        self.prefix = prefix
        self.status = status if status is not None else StatusLine()
        self.history: list[dict] = []
        self.last_mesh: dict | None = None  # nodes and wall time of the last finished mesh
        self.solve: dict = {}
        self.start: float | None = None

    def __call__(self, event: dict) -> None:
        kind = event.get("event")
        if self.start is None or (kind == "mesh_start" and event.get("mesh") == 0):  # a new solve
            self.start, self.history, self.last_mesh = time.perf_counter(), [], None
        handler = getattr(self, f"_on_{kind}", None)
        if handler is not None:
            handler(event)

    def close(self, keep: bool = False) -> None:
        """End the status line: keep it (after an interrupt) or clear it."""
        self.status.end() if keep else self.status.clear()

    # --- events --------------------------------------------------------------------------------
    def _on_mesh_start(self, e: dict) -> None:
        guess = ""
        if self.last_mesh is not None:
            expected = self.last_mesh["wall_time_s"] * e["nodes"] / max(self.last_mesh["nodes"], 1)
            guess = f"; about {duration_text(expected)} expected for this mesh"
        self.status.update(
            f"{self.prefix}mesh {e['mesh']}: {e['intervals']} intervals, {e['nodes']} nodes: "
            f"building the NLP{guess}",
            force=True,
        )

    def _on_iteration(self, e: dict) -> None:
        self.status.update(
            f"{self.prefix}mesh {e['mesh']}: iteration {e['iteration']}  objective {e['objective']:.8g}  "
            f"inf_pr {_number(e['primal_infeasibility'], '.2e')}  "
            f"inf_du {_number(e['dual_infeasibility'], '.2e')}  elapsed {self._elapsed()}",
            force=e["iteration"] == 0,  # on a terminal the start of IPOPT shows at once
        )

    def _on_solve(self, e: dict) -> None:
        self.solve = e
        self.status.update(f"{self.prefix}mesh {e['mesh']}: estimating the error", force=True)

    def _on_mesh_iteration(self, e: dict) -> None:
        self.history.append(e)
        self.last_mesh = {"nodes": e["nodes"], "wall_time_s": e["wall_time_s"]}
        build = self.solve.get("build_time_s")
        times = f"{duration_text(e['solve_time_s'])}" + (
            f" (build {duration_text(build)})" if build is not None else ""
        )
        text = (
            f"{self.prefix}mesh {e['iteration']}: {e['intervals']} intervals, {e['nodes']} nodes: "
            f"{e['status']}, {e['iterations']} iterations in {times}, objective {e['objective']:.8g}; "
            f"error estimate {e['max_error']:.3g}"
        )
        tolerance = e.get("tolerance")
        if tolerance is not None:
            mark = "<=" if e["max_error"] <= tolerance else ">"
            text += f" {mark} tolerance {tolerance:.3g}; "
            text += passes_expected(self.history, tolerance, e.get("refinements_left", 0))
        self.status.record(text)

    def _on_continuation(self, e: dict) -> None:
        self.status.record(f"{self.prefix}{e['text']}")

    def _on_verify(self, e: dict) -> None:
        what = "re-simulating the solution to check it" if e["resimulate"] else "checking the solution"
        self.status.update(f"{self.prefix}{what}", force=True)

    def _on_done(self, e: dict) -> None:
        meshes = f"{e['meshes']} mesh{'es' if e['meshes'] != 1 else ''}"
        verdict = "solved" if e["success"] else f"not solved ({e['status']})"
        if e.get("note"):
            self.status.record(f"{self.prefix}{e['note']}")
        self.status.record(
            f"{self.prefix}{verdict} in {duration_text(e['elapsed_s'])}: {meshes}, "
            f"{e['iterations']} IPOPT iterations"
        )

    def _on_stopped(self, e: dict) -> None:
        self.close(keep=True)

    def _elapsed(self) -> str:
        return duration_text(time.perf_counter() - self.start) if self.start is not None else ""
