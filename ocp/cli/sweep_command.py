"""``ocp sweep MODEL --speed 40:60:21 --altitude 0,1000 [...] [--workers N] [--executor ...]``.

Every value is checked before any worker starts. Ctrl-C (or SIGTERM) stops the sweep at once,
cancels the work not started, writes the points finished so far (CSV, with a ``not_computed`` row
for each grid point not reached; plot; JSON marked ``"complete": false, "interrupted": true``) and
exits with status 130.
"""

from __future__ import annotations

import math
import os
import sys
import time

from ocp.cli.common import checked_plot_path, print_json, print_text, writable_path
from ocp.cli.condition_args import add_condition_arguments, condition_from_args
from ocp.cli.verdict import add_strict_flag, say
from ocp.core import interrupts
from ocp.core.errors import InputError, shorten

MAX_WORKERS_PER_CPU = 4

EXECUTORS = ("process", "thread", "dask")
DASK_CONNECT_TIMEOUT_S = 3.0  # how long to try to reach a Dask scheduler given with --scheduler


def add_parser(sub) -> None:
    p = sub.add_parser("sweep", help="trim over a grid of conditions or parameters")
    p.add_argument("model", help="model name (see 'ocp models')")
    add_condition_arguments(p, grid=True)
    p.add_argument(
        "--workers",
        type=int,
        default=1,
        help=f"parallel workers (default 1: in this process; at most {MAX_WORKERS_PER_CPU} per CPU, unless on a Dask scheduler)",
    )
    p.add_argument("--executor", choices=EXECUTORS, default="process", help="kind of parallel workers")
    p.add_argument(
        "--scheduler", help="Dask scheduler address (with --executor dask; default a local cluster)"
    )
    p.add_argument(
        "--csv",
        help="write one row per grid point to this CSV file (SI, each column named with its unit: 'state.alpha [rad]')",
    )
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--plot", help="plot alpha and the trim controls against the first swept variable (PNG)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_strict_flag(p)
    p.set_defaults(func=run)


class ProgressBar:
    """``[####......] 12/200 trims, 3.1 s, about 48 s left`` on stderr: redrawn in place on a
    terminal, a plain line now and then otherwise (:class:`ocp.core.progress.StatusLine`), the
    last one always; with ``--json`` too (stdout holds the JSON only)."""

    width = 30

    def __init__(self, status=None) -> None:
        from ocp.core.progress import StatusLine

        self.status = status if status is not None else StatusLine()
        self.start = time.perf_counter()

    def __call__(self, done: int, total: int) -> None:
        from ocp.core.progress import duration_text

        elapsed = time.perf_counter() - self.start
        filled = int(self.width * done / total)
        text = f"[{'#' * filled}{'.' * (self.width - filled)}] {done}/{total} trims, {duration_text(elapsed)}"
        if done == total:
            self.status.record(text)
            return
        if done:
            text += f", about {duration_text(elapsed * (total - done) / done)} left"
        self.status.update(text)

    def finish(self) -> None:
        """End a line left open by an interrupted sweep."""
        self.status.end()


def make_executor(kind: str, workers: int, scheduler: str | None):
    """A concurrent.futures executor and ``close(cancel)``: ``cancel`` True (after an interrupt)
    drops the work not started and stops worker processes instead of waiting for them."""
    if workers < 1:
        raise InputError(f"--workers must be at least 1, got {workers}")
    most = MAX_WORKERS_PER_CPU * (os.cpu_count() or 1)
    if workers > most and not scheduler:  # a remote Dask cluster's workers are its own
        raise InputError(
            f"--workers {workers} is more than {most} ({MAX_WORKERS_PER_CPU} per CPU of this machine): more "
            "workers than cores only add processes and memory"
        )
    if scheduler and kind != "dask":
        raise InputError("--scheduler goes with --executor dask")
    if kind == "dask":
        return _dask_executor(workers, scheduler)
    if workers == 1:
        return None, lambda cancel=False: None
    from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

    from ocp.steady.sweep_parallel import worker_initializer

    if kind == "process":  # workers take Ctrl-C as "stop after this point", not with a traceback
        executor = ProcessPoolExecutor(workers, initializer=worker_initializer)
    else:
        executor = ThreadPoolExecutor(workers)

    def close(cancel: bool = False) -> None:
        if not cancel:
            executor.shutdown()
            return
        executor.shutdown(wait=False, cancel_futures=True)
        for process in list((getattr(executor, "_processes", None) or {}).values()):
            process.terminate()

    return executor, close


def _dask_executor(workers: int, scheduler: str | None):
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise InputError("--executor dask needs Dask: pip install 'ocp-flight[dask]'") from None
    cluster = None
    try:
        if scheduler:
            client = Client(scheduler, timeout=f"{DASK_CONNECT_TIMEOUT_S}s")
        else:
            cluster = LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
            )
            client = Client(cluster)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        if cluster is not None:
            cluster.close()
        where = f"the Dask scheduler at '{shorten(scheduler)}'" if scheduler else "a local Dask cluster"
        reason = " ".join(str(exc).split()) or type(exc).__name__
        raise InputError(
            f"cannot reach {where} within {DASK_CONNECT_TIMEOUT_S:g} s: {shorten(reason, 120)}; "
            "check the address (tcp://host:port) and that the scheduler runs"
        ) from None

    def close(cancel: bool = False) -> None:
        client.close()
        if cluster is not None:
            cluster.close()

    return client.get_executor(), close


def run(args) -> int:
    from ocp.core.registry import load_model
    from ocp.steady.compiled_trim import builds_first
    from ocp.steady.sweeping import SweepInterrupted, sweep, sweep_conditions

    model = load_model(args.model)
    kwargs, grid = condition_from_args(args, model, grid=True)
    if not grid:
        raise InputError(
            "ocp sweep needs at least one swept flag, e.g. --speed 40:60:21 or --altitude 0,1000"
        )
    csv_path = writable_path(args.csv, "--csv")
    plot_path = checked_plot_path(args.plot)
    parallel = args.workers > 1 or args.executor == "dask" or args.scheduler
    progress = None if args.quiet else ProgressBar()
    note = progress is not None and builds_first(model, math.prod(len(v) for v in grid.values()))
    if parallel or note:  # every value checked before workers start, or before the note
        sweep_conditions(model, grid, **kwargs)
    executor, close = make_executor(args.executor, args.workers, args.scheduler)
    if note:
        sys.stderr.write(
            f"building the compiled trim of {model.label} first (once for this model and version of ocp; "
            "a few seconds)\n"
        )
    interrupted = None
    try:
        result = sweep(model, grid, executor=executor, progress=progress, **kwargs)
    except SweepInterrupted as exc:
        result, interrupted = exc.result, exc
    except BaseException:
        close(cancel=True)
        raise
    close(cancel=interrupted is not None)
    if progress:
        progress.finish()
    written = []
    # a signal now waits until the outputs are whole (a second one, should stdout's reader not
    # read, interrupts at once)
    with interrupts.deferred(second_passes=True):
        if result.points:
            for label, path, write in (("csv", csv_path, result.to_csv), ("plot", plot_path, result.plot)):
                if path:
                    write(path)
                    written.append((label, path))
        if args.json:
            print_json(result.to_dict())
        else:
            print_text(result.report(), *(f"{label}: {path}" for label, path in written))
    if interrupted is not None:
        kept = f"kept the {len(result.points)} of {result.planned} points finished"
        files = ", ".join(str(path) for _, path in written)
        sys.stderr.write(f"ocp: interrupted; {kept}" + (f" ({files})" if files else "") + "\n")
        return 130
    if result.succeeded < len(result.points):
        failed = len(result.points) - result.succeeded
        say(
            f"ocp: {failed} of {len(result.points)} grid points did not trim (the report gives each one's reason)"
        )
        return 1
    if args.strict and result.points_outside_envelope:
        say(f"ocp: --strict: {result.points_outside_envelope} points lie outside the model's data envelope")
        return 1
    return 0
