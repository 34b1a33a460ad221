"""``ocp run FILE``: run the tasks of a TOML scenario file and write results and plots (and, with
``--report``, one HTML page of them all)."""

from __future__ import annotations

import sys

from ocp.cli.common import print_json, print_text, writable_path
from ocp.cli.verdict import add_strict_flag, exit_status
from ocp.core.errors import shorten


def add_parser(sub) -> None:
    p = sub.add_parser("run", help="run the tasks of a TOML scenario file")
    p.add_argument("file", help="scenario file (e.g. scenarios/quickstart.toml), or a built-in scenario name")
    p.add_argument("--out", help="output folder (default: the file's 'output', else out/<file name>)")
    p.add_argument("--json", action="store_true", help="print the task results as JSON")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.add_argument(
        "--report",
        metavar="FILE.html",
        help="also write one self-contained HTML page of every task's tables, verdicts and figures "
        "(in the --units display units); written when a task fails too",
    )
    add_strict_flag(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from ocp.core import interrupts
    from ocp.core.progress import reporting
    from ocp.maneuvers.progress import SolveProgress
    from ocp.scenario.loader import run_scenario
    from ocp.scenario.values import ScenarioInterrupted

    report = writable_path(args.report, "--report")  # before any task runs
    quiet = args.json or args.quiet

    def progress(line: str) -> None:
        if not quiet:
            print(line, file=sys.stderr)

    stopped = None
    try:
        with reporting(None if quiet else SolveProgress(prefix="    ")):  # the solve tasks' progress
            results = run_scenario(args.file, args.out, progress=progress, units=args.units, report=report)
    except ScenarioInterrupted as exc:  # the tasks finished before it are printed, then exit 130
        results, stopped = exc.results, exc
    # a signal now waits until the output is whole (a second one, should stdout's reader not read,
    # interrupts at once)
    with interrupts.deferred(second_passes=True):
        _print(args, results)
    if stopped is not None:
        written = f"; report {args.report}" if report is not None else ""
        sys.stderr.write(
            f"ocp: interrupted; kept the results of {len(results)} of {stopped.planned} tasks{written}\n"
        )
        return 130  # as for any interrupt
    success = all(r.success for r in results)
    within = all(r.within_envelope for r in results)
    failed = [r.name for r in results if not r.success]
    failure = (
        f"{len(failed)} of {len(results)} tasks failed: {shorten(', '.join(failed), 200)}" if failed else ""
    )
    return exit_status(success, within, args.strict, "result of a task", failure)


def _print(args, results) -> None:
    if args.json:
        print_json(
            [
                {
                    "name": r.name,
                    "kind": r.kind,
                    "success": r.success,
                    "within_envelope": r.within_envelope,
                    "files": r.files,
                    "result": r.data,
                }
                for r in results
            ]
        )
    else:
        print_text(
            *(
                line
                for r in results
                for line in (f"{r.name}: {r.summary}", *(f"    wrote {f}" for f in r.files))
            )
        )
