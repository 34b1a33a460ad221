"""TOML scenario files: one or more tasks (trim, sweep, simulate, linearize, solve), run with ``ocp run FILE``; results and plots go to an output folder.

Schema::

    title = "..."                 # optional
    output = "out/name"           # optional output folder (default out/<file stem>)
    units = "aviation"            # optional display units of reports and plots: si | imperial | aviation

    [[task]]
    kind = "trim"                 # trim | sweep | simulate | linearize | solve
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

A scenario is checked whole before its first task runs: the file (UTF-8 TOML of at most
``MAX_SCENARIO_BYTES``), every task's keys and values, and the task names, which name the output
files and so must be distinct and free of path separators (nothing is written outside the output
folder). The ``output`` folder a file names must be relative and stay below the working folder;
``--out`` (``out_dir``) may be anywhere.

``--report FILE.html`` (``report``) writes one self-contained HTML page of every task's tables,
verdicts and figures (:mod:`ocp.report`).
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable
from importlib import resources
from pathlib import Path

from ocp.core.errors import OcpError, ScenarioError, shorten
from ocp.core.files import check_path_name
from ocp.scenario.tasks import TASK_KINDS, task_check, task_runner
from ocp.scenario.values import TaskResult, check_task_name, shared_models, variable_units

MAX_SCENARIO_BYTES = 10_000_000
"""Largest scenario file read, bytes (the shipped ones are a few kB)."""

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


def load_scenario(path: str | Path) -> dict:
    """Parse a scenario file and check its shape (not yet the tasks' values: see
    :func:`check_scenario`); ScenarioError for a file that cannot be read or is malformed."""
    path = Path(path)
    shown = shorten(str(path))
    if not path.exists():
        builtin = resources.files("ocp.scenarios").joinpath(f"{path.stem}.toml")
        if path.suffix in ("", ".toml") and len(path.parts) == 1 and builtin.is_file():
            path = Path(str(builtin))
        else:
            raise ScenarioError(f"scenario file '{shown}' does not exist")
    if path.is_dir():
        raise ScenarioError(f"scenario '{shown}' is a folder; give a TOML file")
    try:
        with path.open("rb") as fh:
            raw = fh.read(MAX_SCENARIO_BYTES + 1)
    except OSError as exc:
        raise ScenarioError(f"cannot read scenario file '{shown}': {exc.strerror or exc}") from None
    if len(raw) > MAX_SCENARIO_BYTES:
        raise ScenarioError(f"scenario file '{shown}' is larger than {MAX_SCENARIO_BYTES:,} bytes")
    try:
        source = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(
            f"{shown}: not UTF-8 text (byte 0x{raw[exc.start]:02x} at position {exc.start}); save it as UTF-8"
        ) from None
    try:
        data = tomllib.loads(source)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{shown}: malformed TOML: {shorten(str(exc), 200)}") from None
    except RecursionError:
        raise ScenarioError(f"{shown}: arrays or tables nest too deeply to be a scenario") from None
    allowed = {"title", "output", "task", "description", "units"}
    for key in data:
        if key not in allowed:
            raise ScenarioError(
                f"{shown}: unknown top-level key '{shorten(key)}'; allowed: {', '.join(sorted(allowed))}"
            )
    for key in ("title", "output", "description", "units"):
        if key in data and not isinstance(data[key], str):
            raise ScenarioError(f"{shown}: '{key}' must be a text, got {type(data[key]).__name__}")
    tasks = data.get("task")
    if not isinstance(tasks, list) or not tasks:
        raise ScenarioError(f"{shown}: no [[task]] tables; a scenario needs at least one task")
    names: dict[str, int] = {}
    for k, task in enumerate(tasks):
        if not isinstance(task, dict):
            raise ScenarioError(
                f"{shown}: task {k + 1} is not a table (it is {type(task).__name__}); write each task as [[task]]"
            )
        kind = task.get("kind")
        if not isinstance(kind, str) or kind not in TASK_KINDS:
            raise ScenarioError(
                f"{shown}: task {k + 1}: unknown kind {shorten(repr(kind))}; allowed: {', '.join(sorted(TASK_KINDS))}"
            )
        if "model" not in task:
            raise ScenarioError(f"{shown}: task {k + 1} ({kind}) needs a 'model'")
        name = task_name(task, k)
        check_task_name(name, f"{shown}: task {k + 1} ({kind})")
        if name in names:
            raise ScenarioError(
                f"{shown}: tasks {names[name] + 1} and {k + 1} are both named '{name}'; their files "
                "would overwrite each other: give each task its own name"
            )
        names[name] = k
    for name, k in names.items():  # 'a' writes a_states.png; a simulate task 'a_states' writes it too
        for stem in FIGURE_STEMS:
            other = names.get(name + stem)
            if other is not None and tasks[other].get("kind") in PLAIN_FIGURE_KINDS:
                first, second = sorted((k, other))
                raise ScenarioError(
                    f"{shown}: tasks {first + 1} and {second + 1} ('{name}' and '{name + stem}') can write the same "
                    f"file ({name + stem}.png): rename one of them"
                )
    if "units" in data:
        from ocp.core.display import check_system

        try:
            check_system(data["units"])
        except OcpError as exc:
            raise ScenarioError(f"{shown}: units: {exc}") from None
    data["_path"] = str(path)
    return data


def task_name(task: dict, index: int) -> str:
    """A task's name (``name``, default ``01_trim``...): the stem of its result files."""
    name = task.get("name")
    return f"{index + 1:02d}_{task['kind']}" if name is None else name


def check_scenario(data: dict) -> None:
    """Check every task's keys and values without running anything (ScenarioError or InputError
    naming the task), so that an error in a late task does not wait for the early ones."""
    for k, task in enumerate(data["task"]):
        name = task_name(task, k)
        try:
            task_check(task["kind"])(task, name)
        except ScenarioError:
            raise
        except OcpError as exc:  # name the task where the message does not
            message = str(exc)
            if message.startswith(f"task '{name}'"):
                raise
            raise ScenarioError(f"task '{name}' ({task['kind']}): {message}") from None


#: what a trim, solve or linearize task's figure files add to its name (before .png)
FIGURE_STEMS = ("_verification", "_states", "_constraints", "_path", "_s_plane", "_doublets")
#: the task kinds whose figure is <name>.png, which one of those can be too
PLAIN_FIGURE_KINDS = ("sweep", "simulate")


def output_folder(data: dict, out_dir: str | Path | None) -> Path:
    """``out_dir``, else the file's ``output`` (relative, below the working folder), else
    out/<file name>."""
    if out_dir is not None:
        return check_path_name(out_dir, "--out (out_dir)", "folder", "give a folder such as 'out/run' or '.'",
                               ScenarioError)  # fmt: skip
    given = data.get("output")
    if given is None:
        return Path("out") / Path(data["_path"]).stem
    if not given.strip():
        raise ScenarioError(
            f"{shorten(data['_path'])}: output = {given!r} names no folder; give a relative folder such as "
            "'out/run' or '.', or leave it out for out/<file name>"
        )
    if given.startswith("~"):
        raise ScenarioError(
            f"{shorten(data['_path'])}: output = '{shorten(given)}': '~' is not expanded in a scenario file; give a "
            "folder below the working folder, or --out with the path"
        )
    folder = Path(given)
    if folder.is_absolute() or ".." in folder.parts or "\x00" in given:
        raise ScenarioError(
            f"{shorten(data['_path'])}: output = '{shorten(given)}' must be a relative folder below the "
            "working folder (no '..'); give --out to write elsewhere"
        )
    return folder


def run_scenario(
    path: str | Path,
    out_dir: str | Path | None = None,
    progress: Callable[[str], None] | None = None,
    units: str | None = None,
    report: str | Path | None = None,
) -> list[TaskResult]:
    """Run every task of a scenario file; returns their results (failed tasks included).

    ``units`` (``si``, ``imperial``, ``aviation``) chooses the display units of the summaries,
    plots and report; it overrides the file's ``units``, which overrides the current system.

    ``report``: a file to write one self-contained HTML page of every task's tables, verdicts and
    figures to (:mod:`ocp.report`). It is checked writable before the first task runs and written
    atomically when the tasks are done; also when a task failed, or stopped the scenario with an
    error (that task shown with its error, the ones after it as not run; the error is raised after
    the report is written). An interrupt raises :class:`~ocp.scenario.values.ScenarioInterrupted`
    with the results kept (the finished tasks, and the best mesh of a refinement it stopped), after
    writing the report of them."""
    from ocp.core.display import check_system, display_units
    from ocp.core.files import check_writable

    data = load_scenario(path)
    system = check_system(units if units is not None else data.get("units"))
    if report is not None:
        report = check_writable(report, "--report")
        if _same_file(report, data["_path"]):
            raise ScenarioError(
                f"--report '{shorten(str(report))}' is the scenario file itself; give another file for the report"
            )
    with display_units(system):
        return _run_tasks(data, out_dir, progress, report)


def _run_tasks(data: dict, out_dir, progress, report: Path | None = None) -> list[TaskResult]:
    with shared_models():
        return _run_checked_tasks(data, out_dir, progress, report)


def _run_checked_tasks(data: dict, out_dir, progress, report: Path | None) -> list[TaskResult]:
    check_scenario(data)
    out = output_folder(data, out_dir)
    if report is not None:  # a name a task's files take, in the output folder: refused before any runs
        names = [task_name(task, k) for k, task in enumerate(data["task"])]
        here = Path(report).name
        if _same_file(Path(report).parent, out) and any(here.startswith((f"{n}.", f"{n}_")) for n in names):
            raise ScenarioError(
                f"--report '{shorten(str(report))}' takes the name of a task's files in the output folder; "
                "give the report another name"
            )
    try:
        if out.exists() and not out.is_dir():
            raise ScenarioError(f"output folder '{shorten(str(out))}' is a file; give a folder")
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:  # a name too long, a dangling link, no permission
        raise ScenarioError(f"cannot create output folder '{shorten(str(out))}': {exc.strerror}") from None
    results: list[TaskResult] = []
    for k, task in enumerate(data["task"]):
        name = task_name(task, k)
        if progress:
            progress(f"[{k + 1}/{len(data['task'])}] {task['kind']} {name}")
        try:
            result = task_runner(task["kind"])(task, out, name)
        except KeyboardInterrupt as exc:
            _interrupted(data, results, report, progress, k, exc)
        except OcpError as exc:
            from ocp.core import interrupts

            if interrupts.pending():  # a failure an interrupt caused
                _interrupted(
                    data, results, report, progress, k, interrupts.Interrupted(interrupts.signal_of(exc))
                )
            if report is not None:
                later = [(task_name(t, j), t["kind"]) for j, t in enumerate(data["task"]) if j > k]
                with contextlib.suppress(OcpError):  # the task's error is the one to report
                    _write_report(data, results, report, progress, (name, task["kind"], str(exc)), later)
            raise
        if not result.units:
            result.units = variable_units(task)
        results.append(result)
    if report is not None:
        _write_report(data, results, report, progress)
    return results


def _interrupted(data: dict, results: list, report: Path | None, progress, k: int, exc: KeyboardInterrupt):
    """Raise ScenarioInterrupted for an interrupt during task ``k``: with the tasks finished before
    it and what that task kept (a TaskInterrupted), after writing the report of them (the task
    shown as interrupted where it kept nothing, the later ones as not run)."""
    from ocp.core import interrupts
    from ocp.scenario.values import ScenarioInterrupted, TaskInterrupted

    signum = interrupts.signal_of(exc)
    interrupts.clear()
    tasks = data["task"]
    kept = list(results)
    if isinstance(exc, TaskInterrupted):
        exc.result.units = exc.result.units or variable_units(tasks[k])
        kept.append(exc.result)
    if report is not None:
        name, kind = task_name(tasks[k], k), tasks[k]["kind"]
        error = None if isinstance(exc, TaskInterrupted) else (name, kind, "interrupted before it finished")
        later = [(task_name(t, j), t["kind"]) for j, t in enumerate(tasks) if j > k]
        with interrupts.deferred(second_passes=True), contextlib.suppress(OcpError):
            _write_report(data, kept, report, progress, error, later)
    raise ScenarioInterrupted(kept, len(tasks), signum) from None


def _write_report(data: dict, results, path: Path, progress, error=None, not_run=()) -> None:
    from ocp.report import write_report

    for result in results:  # a task's own file is never replaced by the report
        if any(_same_file(path, written) for written in result.files):
            raise ScenarioError(
                f"--report '{shorten(str(path))}' is a file task '{result.name}' wrote; the report is not "
                "written (the task's file is kept): give another file for the report"
            )
    title = data.get("title") or Path(data["_path"]).stem
    description, source = data.get("description"), data["_path"]
    write_report(results, path, title, description=description, source=source, error=error, not_run=not_run)
    if progress:
        progress(f"wrote report {shorten(str(path))}")


def _same_file(a: str | Path, b: str | Path) -> bool:
    """Whether two paths name the same file (through links and relative parts); False when
    either cannot be resolved."""
    try:
        return Path(a).resolve() == Path(b).resolve()
    except (OSError, RuntimeError, ValueError):
        return False
