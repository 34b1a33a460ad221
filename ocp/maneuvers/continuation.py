"""Continuation: when a maneuver does not solve from the automatic guess, solve an easier problem
first and start the real one from its answer.

The easier problems, tried in order until one of them solves and the real problem then solves
from it:

1. the same maneuver on a coarse mesh (a third of each phase's intervals, at least 3): fewer
   unknowns and a smoother landscape, and a guess that already satisfies the dynamics;
2. that coarse mesh with the final conditions relaxed: each fixed final state or output may miss
   its value by :data:`RELAXATION` of its scale (its nominal magnitude), which removes the hardest
   equality constraints while the guess is poor.

Each attempt is a solve like any other (it shows in the progress); the answer of the real problem, once found, is judged as any other, and ``solution.continuation``
names the easier problem it started from (None for a direct solve). A maneuver with a guess
given, a warm start or ``continuation=False`` is solved directly only.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from ocp.maneuvers.mesh import Mesh
from ocp.maneuvers.nlp import variable_scale

RELAXATION = 0.05  # of each relaxed final condition's scale
COARSE_FRACTION = 3  # the coarse mesh has 1/COARSE_FRACTION of the intervals
MIN_INTERVALS = 3


def coarse_meshes(meshes: dict[str, Mesh]) -> dict[str, Mesh] | None:
    """A third of each phase's intervals (uniform, the first interval's degree), or None when
    that is not coarser."""
    out, coarser = {}, False
    for name, mesh in meshes.items():
        n = max(MIN_INTERVALS, len(mesh.fractions) // COARSE_FRACTION)
        coarser |= n < len(mesh.fractions)
        out[name] = Mesh((1.0 / n,) * n, (mesh.degrees[0],) * n)
    return out if coarser else None


def relaxed_finals(maneuver) -> list[tuple]:
    """Widen every fixed final condition of every phase by RELAXATION of its scale; returns what
    to restore (phase, name, old range)."""
    saved = []
    model = maneuver.model
    for phase in maneuver.phases:
        for name, (lo, hi) in list(phase.final_conditions.items()):
            if lo != hi or not math.isfinite(lo):
                continue
            schema = next((s for s in (model.states, model.controls, model.outputs) if name in s), None)
            if schema is None:
                continue
            scale = variable_scale(maneuver, schema[name])
            saved.append((phase, name, (lo, hi)))
            phase.final_conditions[name] = (lo - RELAXATION * scale, hi + RELAXATION * scale)
    return saved


def solve_with_continuation(maneuver, solve: Callable, meshes: dict[str, Mesh], notify=None):
    """``solve(meshes, guess) -> solution`` directly; when that fails, through the easier problems
    of the module docstring. Returns the real problem's last solution (the direct one when no
    continuation got through)."""
    direct = solve(meshes, None)
    direct.continuation = None
    if direct.success:
        return direct
    coarse = coarse_meshes(meshes)
    attempts = []
    if coarse is not None:
        attempts.append(("a coarse mesh", False))
    attempts.append(
        ("a coarse mesh with relaxed final conditions" if coarse else "relaxed final conditions", True)
    )
    for label, relax in attempts:
        saved = relaxed_finals(maneuver) if relax else []
        try:
            if notify is not None:
                notify(f"no solution from the automatic guess ({direct.status}): solving on {label} first")
            easier = solve(coarse or meshes, None)
        finally:
            for phase, name, old in saved:
                phase.final_conditions[name] = old
        if not easier.success:
            continue
        solution = solve(meshes, easier)
        solution.continuation = label
        if solution.success:
            return solution
    return direct
