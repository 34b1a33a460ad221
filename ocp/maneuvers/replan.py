"""Fast re-planning: solve a maneuver again after a small change, warm-started from a solution.

:meth:`ManeuverSolution.replan` changes the first phase's initial state (given, or the solution's
own state ``shift`` seconds in, for a receding horizon) and calls
``Maneuver.solve(warm_start=solution)``, which reuses the solution's NLP (nothing is rebuilt: only
the bounds change) and starts IPOPT from its primal and dual values with the warm-start options of
:data:`ocp.maneuvers.nlp.WARM_START_OPTIONS`. The answer is checked like any other (accuracy,
re-simulation, envelope).
"""

from __future__ import annotations

from collections.abc import Mapping

from ocp.core.errors import InputError, UnknownNameError

#: the keyword arguments of Maneuver.solve that a re-plan passes on (a test keeps them in step)
SOLVE_OPTIONS = (
    "guess", "refine", "tolerance", "max_refinements", "max_degree", "max_intervals", "on_failure",
    "resimulate", "callback", "progress", "hessian", "max_iterations", "solver_tolerance", "expand",
    "ipopt", "accuracy", "max_time", "continuation",
)  # fmt: skip


def reusable_nlp(maneuver, warm_start, refine: bool):
    """The NLP of ``warm_start`` when it can be re-solved for ``maneuver`` as it is now (same
    maneuver, same phases and meshes, no refinement), else None."""
    if warm_start is None:
        return None
    if not hasattr(warm_start, "phases"):
        raise InputError(f"warm_start must be a ManeuverSolution, got {type(warm_start).__name__}")
    nlp = getattr(warm_start, "_nlp", None)
    if nlp is None or refine or nlp.maneuver is not maneuver:
        return None
    if [L.phase for L in nlp.layouts] != list(maneuver.phases):
        return None
    if any(
        L.tr.summary() != L.phase.mesh.transcription(L.phase.transcription).summary() for L in nlp.layouts
    ):
        return None
    return nlp


def replan(solution, initial: Mapping[str, float] | None = None, shift: float = 0.0, **options):
    """Solve the solution's maneuver again from a new initial state, warm-started from it.

    ``shift`` (s): start from the solution's own state that long after its start (a receding
    horizon; the rest of the initial conditions as before); ``initial``: states set to these values
    (SI), over the shifted ones. The maneuver's first phase keeps the new initial conditions.
    Other keyword arguments go to :meth:`Maneuver.solve`."""
    for name in options:
        if name not in SOLVE_OPTIONS:
            raise UnknownNameError("solve option", name, list(SOLVE_OPTIONS))
    nlp = getattr(solution, "_nlp", None)
    if nlp is None:
        raise InputError("replan needs a solution returned by Maneuver.solve")
    maneuver = nlp.maneuver
    model = maneuver.model
    state: dict[str, float] = {}
    if shift:
        if not (0 < float(shift) < solution.final_time - solution.initial_time):
            raise InputError(
                f"replan: shift must lie inside the solution's {solution.final_time - solution.initial_time:g} s, "
                f"got {shift!r}"
            )
        at = solution.at(solution.initial_time + float(shift))
        state = {n: at[n] for n in [*model.state_names, *model.control_names]}
    for name, value in (initial or {}).items():
        if name not in model.states and name not in model.controls:
            model.states.check_names([name])  # the error lists the states
        state[name] = float(value)
    if not state:
        raise InputError("replan: give initial={state: value, ...} or shift=SECONDS")
    first = maneuver.phases[0]
    fixed = {n for n, (lo, hi) in first.initial_conditions.items() if lo == hi}
    first.initial(**{n: v for n, v in state.items() if n in fixed or n in (initial or {})}, controls=False)
    return maneuver.solve(warm_start=solution, **options)
