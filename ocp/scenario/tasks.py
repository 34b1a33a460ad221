"""The table of scenario task kinds: ``kind`` in a ``[[task]]`` -> the function that runs it.

Each runner takes ``(task, output_folder, name)`` and returns a :class:`~ocp.scenario.values.TaskResult`;
each check takes ``(task, name)`` and raises for any key or value the runner would refuse, without
running anything (a scenario is checked whole before its first task runs).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from pathlib import Path

from ocp.scenario.values import TaskResult

TaskRunner = Callable[[dict, Path, str], TaskResult]
TaskCheck = Callable[[dict, str], object]

#: kind -> (module, runner, check); a module is imported when a task of its kind is met, so that
#: a scenario of maneuvers does not import the linear analysis, nor a trim scenario the maneuvers
_TASKS: dict[str, tuple[str, str, str]] = {
    "trim": ("ocp.scenario.trim_tasks", "run_trim_task", "check_trim_task"),
    "sweep": ("ocp.scenario.trim_tasks", "run_sweep_task", "check_sweep_task"),
    "simulate": ("ocp.scenario.trim_tasks", "run_simulate_task", "check_simulate_task"),
    "linearize": ("ocp.scenario.linear_task", "run_linearize_task", "check_linearize_task"),
    "solve": ("ocp.scenario.maneuver_task", "run_solve_task", "check_solve_task"),
}
TASK_KINDS: tuple[str, ...] = tuple(_TASKS)


def task_runner(kind: str) -> TaskRunner:
    """The function that runs a task of ``kind`` (one of TASK_KINDS)."""
    module, runner, _ = _TASKS[kind]
    return getattr(importlib.import_module(module), runner)


def task_check(kind: str) -> TaskCheck:
    """The function that checks a task of ``kind`` without running it (one of TASK_KINDS)."""
    module, _, check = _TASKS[kind]
    return getattr(importlib.import_module(module), check)
