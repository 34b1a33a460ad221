"""``ocp solve FILE.toml [--intervals N] [--degree D] [--refine] [--json] [--quiet] [--plot DIR] [--csv FILE]``:
solve the optimal maneuvers (``kind = "solve"`` tasks) of a scenario file.

Progress goes to stderr (:class:`ocp.maneuvers.progress.SolveProgress`): IPOPT's iterations on a
status line, one line per mesh (its size, IPOPT's result, the error estimate against the tolerance,
the passes expected), with ``--json`` too; ``--quiet`` turns it off."""

from __future__ import annotations

import sys
from pathlib import Path

from ocp.cli.common import print_json, print_text, writable_path
from ocp.cli.verdict import add_strict_flag, exit_status
from ocp.core import interrupts
from ocp.core.errors import InputError, ScenarioError, shorten
from ocp.core.files import check_path_name
from ocp.core.units import parse_quantity


def add_parser(sub) -> None:
    p = sub.add_parser("solve", help="solve the optimal maneuver of a TOML scenario file")
    p.add_argument(
        "file", help="scenario file with a kind = 'solve' task (e.g. scenarios/min_time_climb.toml)"
    )
    p.add_argument("--intervals", type=int, help="intervals per phase (overrides the file)")
    p.add_argument("--degree", type=int, help="collocation degree (overrides the file)")
    p.add_argument("--refine", action="store_true", help="refine the mesh until the error estimate is met")
    p.add_argument(
        "--json", action="store_true", help="print one JSON object (a list with several solve tasks)"
    )
    p.add_argument(
        "--plot", metavar="DIR", help="write states, constraint and flight-path plots to this folder"
    )
    p.add_argument("--csv", help="write the solution's time series to this CSV file")
    p.add_argument(
        "--tolerance",
        type=float,
        help="accuracy a solution must reach to count as solved: the largest re-simulation deviation of "
        "each state in units of its nominal scale (default 0.1; the mesh error estimate may reach ten times it)",
    )
    p.add_argument(
        "--max-time",
        metavar="SECONDS",
        help="wall-clock budget of the solve with refinement; past it the most accurate mesh so far is kept",
    )
    p.add_argument(
        "--quiet", action="store_true", help="no progress on stderr (IPOPT's iterations, the mesh history)"
    )
    add_strict_flag(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from ocp.core.limits import MAX_INTERVALS_PER_PHASE
    from ocp.maneuvers.collocation import MAX_DEGREE
    from ocp.maneuvers.mesh import SolveInterrupted
    from ocp.maneuvers.progress import SolveProgress
    from ocp.scenario.loader import load_scenario
    from ocp.scenario.maneuver_task import (
        apply_overrides,
        check_solve_task,
        solve_task,
        write_solution_csv,
        write_solution_plots,
    )
    from ocp.scenario.values import shared_models

    for flag, top, name in (("intervals", MAX_INTERVALS_PER_PHASE, "MAX_INTERVALS_PER_PHASE"),
                            ("degree", MAX_DEGREE, "the highest collocation degree")):  # fmt: skip
        value = getattr(args, flag)
        if value is not None and not 1 <= value <= top:
            raise InputError(f"--{flag} must be at least 1 and at most {top:,} ({name}), got {value:,}")
    if args.tolerance is not None and not (0 < args.tolerance < float("inf")):
        raise InputError(f"--tolerance must be a positive number, got {args.tolerance}")
    max_time = None
    if args.max_time is not None:
        max_time = parse_quantity(args.max_time, "s", what="--max-time")
        if not (0 < max_time < float("inf")):
            raise InputError(f"--max-time must be a positive duration, got '{args.max_time}'")
    csv_path = writable_path(args.csv, "--csv")
    if args.plot is not None:
        check_path_name(args.plot, "--plot", "folder", "give a folder, e.g. --plot figures")
    plot_dir = Path(args.plot) if args.plot is not None else None
    if plot_dir is not None:
        try:
            plot_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"--plot folder '{plot_dir}' cannot be created: {exc.strerror}") from None
    data = load_scenario(args.file)
    solve_tasks = [t for t in data["task"] if t.get("kind") == "solve"]
    tasks = [
        (
            t.get("name") or f"solve_{k + 1}",
            apply_overrides(
                t, args.intervals, args.degree, True if args.refine else None, args.tolerance, max_time
            ),
        )
        for k, t in enumerate(solve_tasks)
    ]
    if not tasks:
        raise ScenarioError(f"{shorten(args.file)}: no task with kind = 'solve'")
    with shared_models():  # each model built once, for the checks and the solves
        for name, task in tasks:  # every task checked before the first is solved
            check_solve_task(task, name)
        results, status, written = [], 0, []
        kept = None  # after an interrupt: what was kept, in words
        for name, task in tasks:
            progress = None if args.quiet else SolveProgress(prefix=f"{name}: " if len(tasks) > 1 else "")
            try:
                _, solution, _ = solve_task(task, progress)
            except SolveInterrupted as exc:  # during a refinement: its best mesh is kept
                solution, kept = exc.solution, exc.kept
            except KeyboardInterrupt:  # nothing of this task to keep: the ones before it
                if not results:
                    raise
                interrupts.clear()
                kept = f"the {len(results)} of {len(tasks)} tasks finished"
                break
            results.append(solution.to_dict(series=False))
            # a signal now waits until this task's outputs are whole (a second one interrupts at once)
            with interrupts.deferred(second_passes=True):
                if csv_path:
                    target = (
                        csv_path
                        if len(tasks) == 1
                        else csv_path.with_name(f"{csv_path.stem}_{name}{csv_path.suffix}")
                    )
                    written.append(write_solution_csv(solution, target))
                if plot_dir and kept is None:  # figures take seconds: not after an interrupt
                    write_solution_plots(solution, plot_dir, name)
                if not args.json:
                    print_text(solution.report())
            if kept is not None:
                break  # exits 130, with the line that says what was kept
            # after its report: a failed task's reason, one line on stderr
            why = f"{name}: {solution.message or 'the maneuver failed'}"
            status = max(
                status,
                exit_status(solution.success, solution.within_envelope, args.strict, f"maneuver {name}", why),
            )
    with interrupts.deferred(second_passes=True):
        if args.json:
            print_json(results[0] if len(tasks) == 1 else results)
    if kept is not None:
        files = f" ({', '.join(written)})" if written else ""
        sys.stderr.write(f"ocp: interrupted; kept {kept}{files}\n")
        return 130  # as for any interrupt
    return status
