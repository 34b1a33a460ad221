"""IPOPT's iterations as they happen: the ``iteration_callback`` of a maneuver's NLP solver.

:class:`IterationMonitor` is a ``casadi.Callback`` that IPOPT calls once per iteration. It takes
only the objective from the solver (its other inputs are declared empty, so no iterate is copied)
and reads IPOPT's own primal and dual infeasibility and barrier parameter from the solver's
statistics, then hands a dict to the ``progress`` callable.

Whatever the callable raises (and a Ctrl-C that Python delivers inside the callback) stops IPOPT
at once, by returning nonzero, and is raised again by :meth:`IterationMonitor.raise_stored` once
the solver has returned, so that nothing is lost inside CasADi (see :mod:`ocp.core.interrupts`).
"""

from __future__ import annotations

import time
from collections.abc import Callable

import casadi as ca


def _last(values) -> float | None:
    try:
        return float(values[-1])
    except (IndexError, KeyError, TypeError, ValueError):
        return None


class IterationMonitor(ca.Callback):
    """Reports each IPOPT iteration to ``progress`` as a dict.

    ``{"event": "iteration", "iteration": k (0 first), "objective": the objective in its own units
    (the NLP's scaled objective times ``objective_scale``), "primal_infeasibility",
    "dual_infeasibility", "barrier": IPOPT's inf_pr, inf_du and mu (None if unavailable),
    "elapsed_s": s since the solve began, **fields}``.
    """

    def __init__(self, name: str, progress: Callable[[dict], None], objective_scale: float, fields: dict):
        ca.Callback.__init__(self)
        self.progress = progress
        self.objective_scale = float(objective_scale)
        self.fields = dict(fields)
        self.solver: ca.Function | None = None  # set once the solver exists (for its statistics)
        self.count = 0
        self.start = time.perf_counter()
        self.stored: BaseException | None = None
        self.construct(name, {})

    # --- the callback's signature: the NLP solver's outputs, only f taken -----------------------
    def get_n_in(self) -> int:
        return ca.nlpsol_n_out()

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return ca.nlpsol_out(i)

    def get_name_out(self, i: int) -> str:
        return "stop"

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(1) if ca.nlpsol_out(i) == "f" else ca.Sparsity(0, 0)

    # --- per solve -----------------------------------------------------------------------------
    def begin(self) -> None:
        """Reset the count and the clock before a solve."""
        self.count, self.stored = 0, None
        self.start = time.perf_counter()

    def eval(self, arg):
        try:
            stats = self.solver.stats().get("iterations", {}) if self.solver is not None else {}
            event = {
                "event": "iteration",
                **self.fields,
                "iteration": self.count,
                "objective": float(arg[ca.nlpsol_out().index("f")]) * self.objective_scale,
                "primal_infeasibility": _last(stats.get("inf_pr")),
                "dual_infeasibility": _last(stats.get("inf_du")),
                "barrier": _last(stats.get("mu")),
                "elapsed_s": time.perf_counter() - self.start,
            }
            self.count += 1
            self.progress(event)
        except BaseException as exc:  # a Ctrl-C or the callable's own error: stop IPOPT, raise later
            self.stored = exc
            return [1]
        return [0]

    def raise_stored(self) -> None:
        """Raise what stopped the solve from inside the callback, if anything did."""
        if self.stored is not None:
            exc, self.stored = self.stored, None
            raise exc
