"""The scenario task kind ``solve``: an optimal maneuver declared in TOML.

Keys of a ``[[task]]`` with ``kind = "solve"``: ``name``, ``model``, ``model_options``, ``trims``
(a table of named trim conditions, each with the keys of a trim task, computed first and usable as
``start``/``end``/``reference`` by name), ``plot`` (default true), and the maneuver keys of
:func:`ocp.maneuvers.from_dict.maneuver_from_dict` (``parameters``, ``scales``, ``t0``, ``objective``,
``mesh``, ``solve``, ``phases``), and ``actuators`` (controls driven through actuator models,
:mod:`ocp.maneuvers.actuators`: ``{ elevator = { time_constant = "0.0495s", rate_limit = "60deg/s" }
}``; the trims are of the model without them). Overrides from ``ocp solve``: ``intervals``,
``degree``, ``refine``.
"""

from __future__ import annotations

import contextlib
import copy
from pathlib import Path

from ocp.core import interrupts
from ocp.core.errors import InputError, ScenarioError, TrimError
from ocp.core.files import atomic_path
from ocp.core.progress import current as current_reporter
from ocp.maneuvers.from_dict import TOP_KEYS, actuated_model, maneuver_from_dict
from ocp.scenario.values import (
    COMMON_KEYS,
    TaskInterrupted,
    TaskResult,
    check_keys,
    figures_kept,
    flag,
    model_for,
    trim_kwargs,
    write_json,
)
from ocp.steady.condition import CONDITION_NAMES

SOLVE_TASK_KEYS = COMMON_KEYS | set(TOP_KEYS) | {"trims", "plot", "actuators"}


def apply_overrides(
    task: dict,
    intervals: int | None = None,
    degree: int | None = None,
    refine: bool | None = None,
    accuracy: float | None = None,
    max_time: float | None = None,
) -> dict:
    """A copy of a solve task with the mesh of every phase, the refinement switch, the accuracy
    tolerance and the time budget overridden (None keeps the file's). A table of the wrong shape
    is left as it is, for the task's check to name."""
    task = copy.deepcopy(task)
    phases = task.get("phases", [])
    for phase in phases if isinstance(phases, list) else []:
        for key, value in (("intervals", intervals), ("degree", degree)):
            if value is not None and isinstance(phase, dict):
                phase[key] = value
    for table, key, value in (("mesh", "intervals", intervals), ("mesh", "degree", degree), ("solve", "refine", refine),
                              ("solve", "accuracy", accuracy), ("solve", "max_time", max_time)):  # fmt: skip
        if value is not None and isinstance(task.setdefault(table, {}), dict):
            task[table][key] = value
    return task


class _StandIn:
    """A trim point's place in a check of the maneuver table (the model's default state and
    controls), so that the table is checked without solving the trims."""

    def __init__(self, model):
        self.state = model.states.default_dict()
        self.controls = model.controls.default_dict()
        self.parameters = model.parameters.default_dict()


def check_solve_task(task: dict, name: str | None = None) -> None:
    """Check a solve task's keys and values (its trim conditions, the maneuver table, the solve
    options) without trimming or solving anything."""
    from ocp.maneuvers.problem import check_solve_options
    from ocp.steady.condition import make_condition

    where = f"task '{name or task.get('name', 'solve')}'"
    check_keys(task, SOLVE_TASK_KEYS, where)
    flag(task, "plot", True, where)
    model = model_for(task)
    wind_model, requests = _trim_requests(task, model, f"{where}.trims")
    for _, _, kwargs in requests:
        make_condition(wind_model, **{"speed": wind_model.reference_speed, **kwargs})
    stand_ins = {trim_name: _StandIn(model) for trim_name, _, _ in requests}
    model = actuated_model(model, task.get("actuators"))
    problem = maneuver_from_dict(model, {k: v for k, v in task.items() if k in TOP_KEYS}, stand_ins)
    options = {k: v for k, v in problem.solve_options.items() if k != "on_failure"}
    try:
        check_solve_options(**options, on_failure=problem.solve_options.get("on_failure", "return"))
    except InputError as exc:
        raise ScenarioError(f"{where}: [solve] {exc}") from None


def solve_task(task: dict, progress=None):
    """Trim the named trim points, build the maneuver and solve it; returns (model, solution,
    trims). ``progress`` receives the solve's events (:mod:`ocp.maneuvers.progress`)."""
    from ocp.steady.solver import trim

    check_keys(task, SOLVE_TASK_KEYS, f"task '{task.get('name', 'solve')}'")
    model = model_for(task)
    trims = {}
    wind_model, requests = _trim_requests(task, model, "trims")
    for trim_name, where, kwargs in requests:
        try:
            point = trim(wind_model, **kwargs)
        except TrimError as exc:
            raise ScenarioError(f"{where}: {exc}") from None
        trims[trim_name] = point if model.layout == "wind" else point.in_layout(model.layout)
    problem_table = {k: v for k, v in task.items() if k in TOP_KEYS}
    model = actuated_model(model, task.get("actuators"))
    problem = maneuver_from_dict(model, problem_table, trims)
    options = dict(problem.solve_options)
    options.setdefault("on_failure", "return")
    solution = problem.solve(**options, progress=progress)
    return model, solution, trims


def _trim_requests(task: dict, model, where: str):
    """``(wind-axis model, [(trim name, where it is, trim keywords)])``: the task's named trim
    conditions, their keys and values checked (``where`` names the trims table in messages)."""
    trim_tables = task.get("trims", {})
    if not isinstance(trim_tables, dict):
        raise ScenarioError(f"{where} must be a table of named trim conditions")
    wind_model = _wind_model(model, task) if trim_tables else None
    requests = []
    for trim_name, table in trim_tables.items():
        at = f"{where}.{trim_name}"
        check_keys(table, set(CONDITION_NAMES), at)
        requests.append((trim_name, at, trim_kwargs(table, wind_model, at)))
    return wind_model, requests


def _wind_model(model, task: dict):
    """Trims need the wind-axis layout; a quaternion-layout maneuver trims its wind-axis twin and
    takes the trim state converted to its own layout."""
    if model.layout == "wind":
        return model
    options = dict(task.get("model_options", {}))
    options["layout"] = "wind"
    return model_for({"model": task["model"], "model_options": options})


def write_solution_plots(solution, folder: Path, name: str) -> list[str]:
    """States and controls, path constraints with their bounds, and the flight path (where the
    model has positions); returns the files written."""
    files = [str(solution.plot(folder / f"{name}_states.png"))]
    for suffix, plot in (("constraints", solution.plot_constraints), ("path", solution.plot_flight_path)):
        with contextlib.suppress(InputError):  # no path constraints, or no position states to draw
            files.append(str(plot(folder / f"{name}_{suffix}.png")))
    return files


def write_solution_csv(solution, path: Path) -> str:
    """The solution's time series as CSV, written atomically."""
    with atomic_path(path, "CSV file") as temporary:
        solution.to_csv(temporary)
    return str(path)


def run_solve_task(task: dict, out: Path, name: str) -> TaskResult:
    from ocp.maneuvers.mesh import SolveInterrupted

    check_solve_task(task, name)
    stopped = None
    try:
        model, solution, _ = solve_task(task, current_reporter())  # ``ocp run`` may set one
    except SolveInterrupted as exc:  # during a refinement: its best mesh is kept
        model, solution, stopped = exc.solution.model, exc.solution, exc
    data = solution.to_dict(series=False)
    with interrupts.deferred(second_passes=True):  # a signal waits until the files are whole
        files = [write_json(out / f"{name}.json", data), write_solution_csv(solution, out / f"{name}.csv")]
    if stopped is None and flag(task, "plot", True, f"task '{name}'"):  # figures take seconds
        stopped = figures_kept(files, lambda: write_solution_plots(solution, out, name))
    accuracy = solution.accuracy
    worst = accuracy.deviations and max(accuracy.deviations, key=lambda d: d["relative"])
    deviation = (
        f", largest re-simulation deviation {worst['name']} {worst['value']:.3g} {worst['unit']}"
        if worst
        else ""
    )
    summary = (
        f"solve {model.label}: {'ok' if solution.success else 'FAILED'} ({solution.status}), "
        f"final time {solution.final_time:.6g} s, objective {solution.objective:.6g}, "
        f"max defect {data.get('max_defect', float('nan')):.2e}{deviation}"
    )
    if solution.message:
        summary += f"\n    {solution.message}"
    if not solution.within_envelope:
        summary += "\n    WARNING: outside the model's data envelope: " + "; ".join(
            m.message for m in solution.outside_envelope
        )
    result = TaskResult(name, "solve", bool(solution.success), summary, files, data, solution.within_envelope)
    if stopped is not None:
        kept = getattr(stopped, "kept", "the solution; its figures not drawn")
        result.summary += f"\n    interrupted: kept {kept}"
        result.success = False  # an interrupted task, as an interrupted sweep is
        raise TaskInterrupted(result, stopped.signum)
    return result
