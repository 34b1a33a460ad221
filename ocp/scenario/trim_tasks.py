"""Scenario task kinds ``trim``, ``sweep`` and ``simulate``: each a check (every key and value, nothing
run) and a runner."""

from __future__ import annotations

import math
from pathlib import Path

from ocp.core import interrupts
from ocp.core.errors import ScenarioError, TrimError, UnknownNameError, shorten
from ocp.scenario.values import (
    COMMON_KEYS,
    TRIM_KEYS,
    TRIM_OTHER,
    TaskInterrupted,
    TaskResult,
    check_keys,
    figures_kept,
    flag,
    model_for,
    named_values,
    quantity,
    text,
    trim_kwargs,
    write_json,
)

TRIM_TASK_KEYS = COMMON_KEYS | set(TRIM_KEYS) | TRIM_OTHER | {"verify", "plot"}
SWEEP_TASK_KEYS = COMMON_KEYS | set(TRIM_KEYS) | TRIM_OTHER | {"grid", "plot"}
SIMULATE_TASK_KEYS = COMMON_KEYS | {
    "duration",
    "state",
    "controls",
    "parameters",
    "method",
    "dt",
    "plot",
    "inputs",
}


def check_trim_task(task: dict, name: str):
    """``(model, trim keywords, verification seconds or None, plot)`` of a trim task, checked."""
    from ocp.core.limits import check_time_grid
    from ocp.steady.condition import make_condition
    from ocp.steady.result import VERIFY_DT

    where = f"task '{name}'"
    check_keys(task, TRIM_TASK_KEYS, where)
    model = model_for(task)
    kwargs = trim_kwargs(task, model, where)
    make_condition(model, **{"speed": model.reference_speed, **kwargs})
    verify = None
    if "verify" in task:
        verify = quantity(task["verify"], "s", f"{where}.verify")
        check_time_grid(verify, VERIFY_DT, f"{where}.verify", None)
    return model, kwargs, verify, flag(task, "plot", True, where)


def run_trim_task(task: dict, out: Path, name: str) -> TaskResult:
    from ocp.steady.solver import trim

    model, kwargs, duration, plot = check_trim_task(task, name)
    try:
        point = trim(model, **kwargs)
    except TrimError as exc:
        point = exc.trim_point
    files = []
    if point.success and duration is not None:
        point.verify(duration)
        if plot:
            from ocp.simulation.integration import simulate

            sim = simulate(model, duration, point.state, point.controls, point.parameters, dt=0.05)
            names = ["V", "alpha", "beta", "p", "q", "r", "phi", "theta", "h"]
            spans = {n: 0.02 * model.states[n].nominal for n in names}
            title = f"{model.label}: simulation from the trim '{name}' (flat lines: the trim holds)"
            files.append(str(sim.plot(out / f"{name}_verification.png", names, min_span=spans, title=title)))
    files.insert(0, write_json(out / f"{name}.json", point.to_dict()))
    summary = (
        f"trim {model.label}: {'ok' if point.success else 'FAILED'}, alpha {math.degrees(point.state['alpha']):.4g} deg, "
        + ", ".join(
            _shown(c, point.controls[c], point.units.get(c, "-")) for c in model.default_trim_controls
        )
        + (f", max residual {point.max_residual:.1e}")
        + (f", largest verification drift {_largest(point.verification)}" if point.verification else "")
    )
    if not point.success:
        summary += f"\n    {point.message}"
    if point.envelope_warning:
        summary += f"\n    {point.envelope_warning}"
    return TaskResult(
        name, "trim", point.success, summary, files, point.to_dict(), point.within_envelope is not False
    )


def check_sweep_task(task: dict, name: str):
    """``(model, grid, trim keywords, plot)`` of a sweep task, with every grid point checked."""
    from ocp.core.units import parse_grid_values
    from ocp.steady.sweeping import sweep_conditions

    where = f"task '{name}'"
    check_keys(task, SWEEP_TASK_KEYS, where)
    model = model_for(task)
    grid_table = task.get("grid")
    if not isinstance(grid_table, dict) or not grid_table:
        raise ScenarioError(f"{where}: a sweep needs grid = {{ name = values, ... }}")
    grid = {}
    for key, values in grid_table.items():
        unit = TRIM_KEYS.get(key)
        if key not in TRIM_KEYS:
            try:
                var = model.parameters[key] if key in model.parameters else model.controls[key]
            except UnknownNameError:
                raise ScenarioError(
                    f"{where}.grid: unknown name '{shorten(key)}'; allowed: condition names, parameters "
                    f"({', '.join(model.parameter_names)}) or controls ({', '.join(model.control_names)})"
                ) from None
            unit = var.unit
        if isinstance(values, str):
            grid[key] = parse_grid_values(values, unit, f"{where}.grid.{key}")
        elif isinstance(values, list):
            grid[key] = [quantity(v, unit, f"{where}.grid.{key}") for v in values]
        else:
            raise ScenarioError(f"{where}.grid.{key}: give a list or 'start:stop:count'")
    kwargs = trim_kwargs(task, model, where)
    if "speed" not in kwargs and "speed" not in grid:
        kwargs["speed"] = model.reference_speed
    sweep_conditions(model, grid, **kwargs)
    return model, grid, kwargs, flag(task, "plot", True, where)


def run_sweep_task(task: dict, out: Path, name: str) -> TaskResult:
    from ocp.steady.sweeping import SweepInterrupted, sweep

    model, grid, kwargs, plot = check_sweep_task(task, name)
    stopped = None
    try:
        result = sweep(model, grid, **kwargs)
    except SweepInterrupted as exc:  # keep the points finished, marked incomplete, then stop
        if not exc.result.points:
            raise
        result, stopped = exc.result, exc
    with interrupts.deferred(second_passes=True):  # a signal waits until the files are whole
        files = [write_json(out / f"{name}.json", result.to_dict()), str(result.to_csv(out / f"{name}.csv"))]
    drawn = None
    if plot and stopped is None:  # a figure takes seconds: not after an interrupt
        drawn = figures_kept(files, lambda: [str(result.plot(out / f"{name}.png"))])
    ok = result.succeeded == len(result.points) and stopped is None
    summary = f"sweep {model.label}: {result.succeeded}/{len(result.points)} points trimmed"
    if stopped is not None:
        summary += f" (interrupted: {len(result.points)} of {result.planned} points computed)"
    if drawn is not None:
        summary += " (interrupted while drawing its figure, not written)"
    stopped = stopped or drawn
    if result.points_outside_envelope:
        summary += f"\n    WARNING: {result.points_outside_envelope} trimmed points lie outside the model's data envelope"
    data = {
        "succeeded": result.succeeded,
        "points": len(result.points),
        "points_outside_envelope": result.points_outside_envelope,
    }
    task_result = TaskResult(name, "sweep", ok, summary, files, data, result.points_outside_envelope == 0)
    if stopped is not None:
        raise TaskInterrupted(task_result, stopped.signum)
    return task_result


def check_simulate_task(task: dict, name: str):
    """``(model, duration, state, controls, parameters, method, dt, plot)`` of a simulate task."""
    from ocp.core.limits import check_time_grid
    from ocp.simulation.integration import METHODS, check_initial_altitude

    where = f"task '{name}'"
    check_keys(task, SIMULATE_TASK_KEYS, where)
    model = model_for(task)
    duration = quantity(task.get("duration", 10.0), "s", f"{where}.duration")
    dt = quantity(task.get("dt", 0.01), "s", f"{where}.dt")
    check_time_grid(duration, dt, f"{where}.duration", f"{where}.dt")
    state = named_values(task.get("state", {}), model.states, f"{where}.state")
    controls = named_values(task.get("controls", {}), model.controls, f"{where}.controls")
    controls = _with_inputs(model, controls, task.get("inputs", {}), f"{where}.inputs")
    params = named_values(task.get("parameters", {}), model.parameters, f"{where}.parameters")
    check_initial_altitude(model, model.state_array(state))
    model.parameter_array(params)
    method = text(task, "method", where, "cvodes")
    if method not in METHODS:
        raise ScenarioError(f"{where}.method: '{shorten(method)}' is not one of {', '.join(METHODS)}")
    return model, duration, state, controls, params, method, dt, flag(task, "plot", True, where)


def _with_inputs(model, controls: dict, table, where: str) -> dict:
    """``inputs = { elevator = "doublet:2deg:1s:1s" }``: test inputs (:mod:`ocp.simulation.inputs`)
    added to the task's controls (or to the controls' defaults)."""
    from ocp.core.errors import InputError
    from ocp.simulation.inputs import parse_input

    if not isinstance(table, dict):
        raise ScenarioError(f'{where} must be a table of control = "kind:args", got {type(table).__name__}')
    out = dict(controls)
    for name, spec in table.items():
        var = model.controls[name]  # an unknown name is an error naming the controls
        if not isinstance(spec, str):
            raise ScenarioError(
                f'{where}.{name}: expected a text such as "doublet:2deg:1s:1s", got {shorten(spec)}'
            )
        try:
            signal = parse_input(spec, var.unit, f"{where}.{name}")
        except InputError as exc:
            raise ScenarioError(str(exc)) from None
        out[name] = signal.on(out.get(name, var.default))
    return out


def run_simulate_task(task: dict, out: Path, name: str) -> TaskResult:
    from ocp.simulation.integration import simulate

    model, duration, state, controls, params, method, dt, plot = check_simulate_task(task, name)
    sim = simulate(model, duration, state, controls, params, method=method, dt=dt)
    files = [str(sim.to_csv(out / f"{name}.csv"))]
    if plot:
        files.append(str(sim.plot(out / f"{name}.png")))
    final = sim.final_state()
    return TaskResult(
        name,
        "simulate",
        True,
        f"simulate {model.label}: {duration:g} s, final h {final.get('h', float('nan')):.1f} m",
        files,
    )


def _largest(verification: dict) -> str:
    from ocp.core.display import difference_to_display

    w = verification["largest"]
    value, unit = difference_to_display(w["value"], w["unit"], w["name"])
    return f"{w['name']} {value:.2e} {unit}"


def _shown(name: str, value: float, si_unit: str) -> str:
    """``"elevator -5.48 deg"``: a value in the display units in force."""
    from ocp.core.display import to_display

    shown, unit = to_display(value, si_unit, name)
    return f"{name} {shown:.5g}" + ("" if unit in ("-", "") else f" {unit}")
