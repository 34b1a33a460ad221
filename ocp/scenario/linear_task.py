"""Scenario task kind ``linearize``: trim, linearize, modes, derivatives, handling qualities.

Keys: those of the trim task, plus ``outputs`` (list of output names), ``plot`` (bool, default
true), ``aircraft_class`` and ``category`` (MIL-F-8785C; default the model's own).
"""

from __future__ import annotations

from pathlib import Path

from ocp.core.errors import ScenarioError, TrimError
from ocp.linear.analysis import analyse
from ocp.scenario.values import (
    COMMON_KEYS,
    TRIM_KEYS,
    TRIM_OTHER,
    TaskResult,
    check_keys,
    flag,
    model_for,
    text,
    trim_kwargs,
    write_json,
)

LINEARIZE_TASK_KEYS = (
    COMMON_KEYS | set(TRIM_KEYS) | TRIM_OTHER | {"outputs", "plot", "aircraft_class", "category"}
)


def check_linearize_task(task: dict, name: str):
    """``(model, trim keywords, outputs, aircraft class, category, plot)`` of a linearize task."""
    from ocp.linear.handling import check_class_and_category
    from ocp.steady.condition import make_condition

    where = f"task '{name}'"
    check_keys(task, LINEARIZE_TASK_KEYS, where)
    model = model_for(task)
    outputs = task.get("outputs", [])
    if not isinstance(outputs, list) or not all(isinstance(o, str) for o in outputs):
        raise ScenarioError(f"{where}.outputs: give a list of output names")
    model.outputs.check_names(outputs)
    kwargs = trim_kwargs(task, model, where)
    make_condition(model, **{"speed": model.reference_speed, **kwargs})
    aircraft_class = text(task, "aircraft_class", where)
    category = text(task, "category", where)
    check_class_and_category(aircraft_class, category)
    return model, kwargs, outputs, aircraft_class, category, flag(task, "plot", True, where)


def run_linearize_task(task: dict, out: Path, name: str) -> TaskResult:
    from ocp.steady.solver import trim

    model, kwargs, outputs, aircraft_class, category, plot = check_linearize_task(task, name)
    try:
        point = trim(model, **kwargs)
    except TrimError as exc:
        point = exc.trim_point
        files = [write_json(out / f"{name}.json", {"trim": point.to_dict()})]
        return TaskResult(
            name, "linearize", False, f"linearize {model.label}: trim FAILED\n    {point.message}", files
        )
    result = analyse(model, point, outputs, aircraft_class, category)
    data = result.to_dict()
    files = [write_json(out / f"{name}.json", data)]
    if plot:
        from ocp.linear.plots import write_plots

        files += write_plots(result.linear, result.modes, out, stem=name)
    summary = f"linearize {model.label}: " + ", ".join(
        f"{m.name} {m.eigenvalue.real:.3g}{m.eigenvalue.imag:+.3g}j" for m in result.modes.modes
    )
    if result.derivatives is None:
        summary += f"\n    stability derivatives not computed: {result.derivatives_unavailable}"
    if not result.within_envelope:
        summary += f"\n    {point.envelope_warning}"
    return TaskResult(name, "linearize", result.success, summary, files, data, result.within_envelope)
