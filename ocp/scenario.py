"""TOML scenario files: one or more tasks (trim, sweep, simulate, and the kinds other modules
register), run with ``ocp run FILE``; results and plots go to an output folder.

Schema::

    title = "..."                 # optional
    output = "out/name"           # optional output folder (default out/<file stem>)

    [[task]]
    kind = "trim"                 # trim | sweep | simulate | (linearize, solve where available)
    name = "cruise"               # optional; names the result files
    model = "beaver"
    # the keywords of ocp.trim; numbers are SI or strings with a unit ("2000ft", "3deg")
    speed = "45m/s"
    altitude = "2000ft"
    verify = 20.0                 # trim: simulate and plot the drift over this many seconds
    fix = { flaps = 0.0 }
    parameters = { mass = 2288.0 }

    [[task]]
    kind = "sweep"
    model = "beaver"
    grid = { speed = "35:55:11", altitude = [0, 1000] }   # lists or "start:stop:count"

Unknown keys are errors naming the allowed ones. Relative paths are relative to the working folder.
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from .errors import OcpError, ScenarioError, TrimError, UnknownNameError
from .units import parse_quantity

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

TRIM_KEYS = {
    "speed": "m/s", "altitude": "m", "climb_angle": "rad", "turn_rate": "rad/s", "bank": "rad",
    "load_factor": None, "pull_up_rate": "rad/s", "roll_rate": "rad/s", "sideslip": "rad", "heading": "rad",
}  # fmt: skip
TRIM_OTHER = {"roll_axis", "fix", "parameters", "enforce_limits"}
COMMON_KEYS = {"kind", "name", "model", "model_options"}


@dataclass
class TaskResult:
    """What one task produced: a summary line, files written, and its JSON-ready result."""

    name: str
    kind: str
    success: bool
    summary: str
    files: list[str] = field(default_factory=list)
    data: dict = field(default_factory=dict)


TaskRunner = Callable[[dict, Path, str], TaskResult]
TASK_KINDS: dict[str, TaskRunner] = {}


def register_task(kind: str):
    def wrap(fn: TaskRunner) -> TaskRunner:
        TASK_KINDS[kind] = fn
        return fn

    return wrap


def load_scenario(path: str | Path) -> dict:
    """Parse a scenario file; malformed TOML or a wrong shape raises ScenarioError."""
    _register_optional_kinds()
    path = Path(path)
    if not path.exists():
        builtin = Path(__file__).resolve().parent.parent / "scenarios" / f"{path.stem}.toml"
        if path.suffix in ("", ".toml") and builtin.exists() and len(path.parts) == 1:
            path = builtin
        else:
            raise ScenarioError(f"scenario file '{path}' does not exist")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: malformed TOML: {exc}") from None
    allowed = {"title", "output", "task", "description"}
    for key in data:
        if key not in allowed:
            raise ScenarioError(
                f"{path}: unknown top-level key '{key}'; allowed: {', '.join(sorted(allowed))}"
            )
    tasks = data.get("task")
    if not isinstance(tasks, list) or not tasks:
        raise ScenarioError(f"{path}: no [[task]] tables; a scenario needs at least one task")
    for k, task in enumerate(tasks):
        kind = task.get("kind")
        if kind not in TASK_KINDS:
            raise ScenarioError(
                f"{path}: task {k + 1}: unknown kind '{kind}'; allowed: {', '.join(sorted(TASK_KINDS))}"
            )
        if "model" not in task:
            raise ScenarioError(f"{path}: task {k + 1} ({kind}) needs a 'model'")
    data["_path"] = str(path)
    return data


def check_keys(task: dict, allowed: set[str], where: str) -> None:
    for key in task:
        if key not in allowed:
            raise ScenarioError(f"{where}: unknown key '{key}'; allowed: {', '.join(sorted(allowed))}")


def quantity(value, unit: str | None, what: str) -> float:
    if isinstance(value, bool):
        raise ScenarioError(f"{what}: expected a number, got {value!r}")
    try:
        return parse_quantity(value, unit, what=what)
    except OcpError as exc:
        raise ScenarioError(str(exc)) from None


def named_values(table, schema, what: str) -> dict[str, float]:
    if not isinstance(table, dict):
        raise ScenarioError(f"{what}: expected a table of NAME = VALUE")
    out = {}
    for name, value in table.items():
        unit = schema[name].unit  # UnknownNameError lists the allowed names
        out[name] = quantity(
            value, unit if unit in {"m", "m/s", "rad", "rad/s", "kg", "s"} else None, f"{what}.{name}"
        )
    return out


def model_for(task: dict):
    from . import load_model

    options = task.get("model_options", {})
    if not isinstance(options, dict):
        raise ScenarioError("model_options must be a table")
    return load_model(task["model"], **options)


def trim_kwargs(task: dict, model, where: str) -> dict:
    kwargs = {}
    for key, unit in TRIM_KEYS.items():
        if key in task:
            if key == "climb_angle" and task[key] == "free":
                kwargs[key] = "free"
            else:
                kwargs[key] = quantity(task[key], unit, f"{where}.{key}")
    if "roll_axis" in task:
        kwargs["roll_axis"] = task["roll_axis"]
    if "fix" in task:
        kwargs["fix"] = named_values(task["fix"], model.controls, f"{where}.fix")
    if "parameters" in task:
        kwargs["parameters"] = named_values(task["parameters"], model.parameters, f"{where}.parameters")
    if "enforce_limits" in task:
        kwargs["enforce_limits"] = bool(task["enforce_limits"])
    return kwargs


def write_json(path: Path, data) -> str:
    path.write_text(json.dumps(data, indent=2, allow_nan=True))
    return str(path)


@register_task("trim")
def run_trim_task(task: dict, out: Path, name: str) -> TaskResult:
    from .trim import trim

    where = f"task '{name}'"
    check_keys(task, COMMON_KEYS | set(TRIM_KEYS) | TRIM_OTHER | {"verify", "plot"}, where)
    model = model_for(task)
    kwargs = trim_kwargs(task, model, where)
    try:
        point = trim(model, **kwargs)
    except TrimError as exc:
        point = exc.trim_point
    files = []
    if point.success and "verify" in task:
        duration = quantity(task["verify"], "s", f"{where}.verify")
        point.verify(duration)
        if task.get("plot", True):
            from .simulate import simulate

            sim = simulate(model, duration, point.state, point.controls, point.parameters, dt=0.05)
            names = ["V", "alpha", "beta", "p", "q", "r", "phi", "theta", "h"]
            spans = {n: 0.02 * model.states[n].nominal for n in names}
            title = f"{model.name}: simulation from the trim '{name}' (flat lines: the trim holds)"
            files.append(str(sim.plot(out / f"{name}_verification.png", names, min_span=spans, title=title)))
    files.insert(0, write_json(out / f"{name}.json", point.to_dict()))
    summary = (
        f"trim {model.name}: {'ok' if point.success else 'FAILED'}, alpha {math.degrees(point.state['alpha']):.4g} deg, "
        + ", ".join(f"{c} {point.controls[c]:.5g}" for c in getattr(model, "default_trim_controls", ()))
        + (f", max residual {point.max_residual:.1e}")
        + (f", verification drift {point.verification['max_drift']:.2e}" if point.verification else "")
    )
    if not point.success:
        summary += f"\n    {point.message}"
    return TaskResult(name, "trim", point.success, summary, files, point.to_dict())


@register_task("sweep")
def run_sweep_task(task: dict, out: Path, name: str) -> TaskResult:
    from .commands.trim_args import parse_grid_values
    from .sweep import sweep

    where = f"task '{name}'"
    check_keys(task, COMMON_KEYS | set(TRIM_KEYS) | TRIM_OTHER | {"grid", "plot"}, where)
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
                    f"{where}.grid: unknown name '{key}'; allowed: condition names, parameters "
                    f"({', '.join(model.parameter_names)}) or controls ({', '.join(model.control_names)})"
                ) from None
            unit = var.unit if var.unit in {"m", "m/s", "rad", "rad/s", "kg"} else None
        if isinstance(values, str):
            grid[key] = parse_grid_values(values, unit, f"{where}.grid.{key}")
        elif isinstance(values, list):
            grid[key] = [quantity(v, unit, f"{where}.grid.{key}") for v in values]
        else:
            raise ScenarioError(f"{where}.grid.{key}: give a list or 'start:stop:count'")
    kwargs = trim_kwargs(task, model, where)
    result = sweep(model, grid, **kwargs)
    files = [write_json(out / f"{name}.json", result.to_dict()), str(result.to_csv(out / f"{name}.csv"))]
    if task.get("plot", True):
        files.append(str(result.plot(out / f"{name}.png")))
    ok = result.succeeded == len(result.points)
    summary = f"sweep {model.name}: {result.succeeded}/{len(result.points)} points trimmed"
    return TaskResult(
        name, "sweep", ok, summary, files, {"succeeded": result.succeeded, "points": len(result.points)}
    )


@register_task("simulate")
def run_simulate_task(task: dict, out: Path, name: str) -> TaskResult:
    from .simulate import simulate

    where = f"task '{name}'"
    check_keys(
        task, COMMON_KEYS | {"duration", "state", "controls", "parameters", "method", "dt", "plot"}, where
    )
    model = model_for(task)
    duration = quantity(task.get("duration", 10.0), "s", f"{where}.duration")
    state = named_values(task.get("state", {}), model.states, f"{where}.state")
    controls = named_values(task.get("controls", {}), model.controls, f"{where}.controls")
    params = named_values(task.get("parameters", {}), model.parameters, f"{where}.parameters")
    dt = quantity(task.get("dt", 0.01), "s", f"{where}.dt")
    sim = simulate(model, duration, state, controls, params, method=task.get("method", "cvodes"), dt=dt)
    files = [str(sim.to_csv(out / f"{name}.csv"))]
    if task.get("plot", True):
        files.append(str(sim.plot(out / f"{name}.png")))
    final = sim.final_state()
    return TaskResult(
        name,
        "simulate",
        True,
        f"simulate {model.name}: {duration:g} s, final h {final.get('h', float('nan')):.1f} m",
        files,
    )


def run_scenario(
    path: str | Path, out_dir: str | Path | None = None, progress: Callable[[str], None] | None = None
) -> list[TaskResult]:
    """Run every task of a scenario file; returns their results (failed tasks included)."""
    data = load_scenario(path)
    out = Path(out_dir or data.get("output") or Path("out") / Path(data["_path"]).stem)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ScenarioError(f"cannot create output folder '{out}': {exc.strerror}") from None
    results = []
    for k, task in enumerate(data["task"]):
        name = str(task.get("name") or f"{k + 1:02d}_{task['kind']}")
        if progress:
            progress(f"[{k + 1}/{len(data['task'])}] {task['kind']} {name}")
        results.append(TASK_KINDS[task["kind"]](task, out, name))
    return results


def _register_optional_kinds() -> None:
    """Modules that add task kinds register them on import."""
    import importlib

    for module in ("ocp.linear_scenario", "ocp.maneuver_scenario"):
        try:
            importlib.import_module(module)
        except ModuleNotFoundError as exc:
            if exc.name != module:
                raise
