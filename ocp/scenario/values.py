"""What every scenario task shares: its result record and the checked reading of its values
(numbers with units, NAME = VALUE tables, the trim keys, the model)."""

from __future__ import annotations

import contextlib
import os
from dataclasses import dataclass, field
from pathlib import Path

from ocp.core import files, interrupts
from ocp.core.errors import OcpError, ScenarioError, shorten
from ocp.core.registry import load_model
from ocp.core.units import parse_quantity
from ocp.steady.condition import CONDITION_FIELDS, CONDITION_NAMES, CONDITION_UNITS

#: the trim condition's numeric keys and their SI units, and its other keys (ocp.steady.condition)
TRIM_KEYS = dict(CONDITION_UNITS)
TRIM_OTHER = set(CONDITION_NAMES) - set(TRIM_KEYS)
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
    within_envelope: bool = True  # False when a result lies outside the model's data envelope
    units: dict[str, str] = field(default_factory=dict)  # SI unit of each variable of the model (reports)


class TaskInterrupted(interrupts.Interrupted):
    """Ctrl-C (or SIGTERM) that stopped a task after part of its work was kept: ``result`` is the
    TaskResult of that part (its files written)."""

    def __init__(self, result: TaskResult, signum: int):
        super().__init__(signum)
        self.result = result


class ScenarioInterrupted(interrupts.Interrupted):
    """Ctrl-C (or SIGTERM) during :func:`ocp.scenario.loader.run_scenario`: ``results`` are the
    tasks finished before it (and what the interrupted task kept, if anything), ``planned`` the
    number of tasks of the file."""

    def __init__(self, results: list[TaskResult], planned: int, signum: int):
        super().__init__(signum)
        self.results = results
        self.planned = planned


def figures_kept(files: list[str], draw) -> interrupts.Interrupted | None:
    """Add the files ``draw()`` writes (figures, after a task's results) to ``files``; an interrupt
    while drawing is returned (the figure it stopped is not written, the results stay) for the
    task to raise as TaskInterrupted with its result."""
    try:
        files += draw()
    except KeyboardInterrupt as exc:
        signum = interrupts.signal_of(exc)
        interrupts.clear()
        return interrupts.Interrupted(signum)
    return None


def check_keys(task: dict, allowed: set[str], where: str) -> None:
    if not isinstance(task, dict):
        raise ScenarioError(f"{where}: expected a table of key = value, got {type(task).__name__}")
    for key in task:
        if key not in allowed:
            raise ScenarioError(
                f"{where}: unknown key '{shorten(key)}'; allowed: {', '.join(sorted(allowed))}"
            )


def flag(task: dict, key: str, default: bool, where: str) -> bool:
    """A boolean key of a task: a TOML ``true``/``false`` (a text such as "no" is refused)."""
    value = task.get(key, default)
    if not isinstance(value, bool):
        raise ScenarioError(
            f"{where}.{key}: expected true or false (a TOML boolean, no quotes), got {shorten(repr(value))}"
        )
    return value


def text(task: dict, key: str, where: str, default: str | None = None) -> str | None:
    """A text key of a task (None when absent and no default)."""
    value = task.get(key, default)
    if value is not None and not isinstance(value, str):
        raise ScenarioError(f"{where}.{key}: expected a text, got {shorten(repr(value))}")
    return value


def quantity(value, unit: str | None, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise ScenarioError(
            f"{what}: expected a number or a quantity text (e.g. 45, '2000ft'), got {shorten(repr(value))}"
        )
    try:
        return parse_quantity(value, unit, what=what)
    except OcpError as exc:
        raise ScenarioError(str(exc)) from None


TASK_NAME_LIMIT = 100  # characters


def check_task_name(name, where: str) -> str:
    """A task name becomes the stem of its output files: a non-empty text of at most
    TASK_NAME_LIMIT characters without path separators, NUL or other control characters, not
    ``.`` or ``..``; so that nothing a task writes leaves the output folder."""
    if not isinstance(name, str) or not name.strip():
        raise ScenarioError(f"{where}: name must be a non-empty text, got {shorten(repr(name))}")
    bad = [c for c in name if c in "/\\" or ord(c) < 32 or ord(c) == 127]
    # the limit in bytes too: 100 characters of another script can pass a file system's 255 bytes
    if (
        bad
        or name in (".", "..")
        or len(name) > TASK_NAME_LIMIT
        or len(name.encode("utf-8")) > TASK_NAME_LIMIT
    ):
        raise ScenarioError(
            f"{where}: name {shorten(repr(name))} cannot name output files; use letters, digits, '_', "
            f"'-' or '.', without '/', '\\' or control characters, not '.' or '..', at most "
            f"{TASK_NAME_LIMIT} characters (and bytes, in UTF-8)"
        )
    return name


def named_values(table, schema, what: str) -> dict[str, float]:
    if not isinstance(table, dict):
        raise ScenarioError(f"{what}: expected a table of NAME = VALUE, got {shorten(repr(table))}")
    out = {}
    for name, value in table.items():
        unit = schema[name].unit  # UnknownNameError lists the allowed names
        out[name] = quantity(value, unit, f"{what}.{name}")
    return out


_shared_models: dict | None = None


@contextlib.contextmanager
def shared_models():
    """Within it, :func:`model_for` builds one model per name and options and hands the same one to
    every task that asks (checking and running a scenario's tasks load each model once)."""
    global _shared_models
    outer = _shared_models
    _shared_models = {} if outer is None else outer
    try:
        yield
    finally:
        _shared_models = outer


def model_for(task: dict):
    options = task.get("model_options", {})
    if not isinstance(options, dict):
        raise ScenarioError("model_options must be a table")
    if not isinstance(task.get("model"), str):
        raise ScenarioError(f"model must be a model name (text), got {shorten(repr(task.get('model')))}")
    if _shared_models is None:
        return load_model(task["model"], **options)
    # the JSBSim root folder may come from the environment (--jsbsim-root sets it)
    key = (task["model"], repr(sorted(options.items(), key=repr)), os.environ.get("JSBSIM_ROOT"))
    if key not in _shared_models:
        _shared_models[key] = load_model(task["model"], **options)
    return _shared_models[key]


def variable_units(task: dict) -> dict[str, str]:
    """The SI unit of every state, control, parameter and output of a task's model (empty when the
    model cannot be loaded): what a report needs to show a result's named values."""
    try:
        model = model_for(task)
    except OcpError:
        return {}
    units: dict[str, str] = {}
    for schema in (model.states, model.controls, model.parameters, model.outputs):
        units.update({v.name: v.unit for v in schema})
    return units


def trim_kwargs(task: dict, model, where: str) -> dict:
    """The keywords of :func:`ocp.trim` from a task's trim keys (numbers may carry units)."""
    kwargs: dict = {}
    for f in CONDITION_FIELDS:
        if f.name not in task:
            continue
        value, what, kind = task[f.name], f"{where}.{f.name}", f.metadata["kind"]
        if kind == "number":
            words = f.metadata["words"]
            kwargs[f.name] = (
                value
                if isinstance(value, str) and value in words
                else quantity(value, f.metadata["unit"], what)
            )
        elif kind == "choice":
            if not isinstance(value, str) or value not in f.metadata["choices"]:
                raise ScenarioError(
                    f"{what}: {shorten(repr(value))} is not one of {', '.join(f.metadata['choices'])}"
                )
            kwargs[f.name] = value
        elif kind == "bool":
            if not isinstance(value, bool):
                raise ScenarioError(
                    f"{what}: expected true or false (a TOML boolean, no quotes), got {shorten(repr(value))}"
                )
            kwargs[f.name] = value
        else:
            schema = model.controls if kind == "controls" else model.parameters
            kwargs[f.name] = named_values(value, schema, what)
    return kwargs


def write_json(path: Path, data) -> str:
    """Write a task's result as strict JSON, atomically; returns the path as text."""
    return str(files.write_json(path, data, "result file"))
