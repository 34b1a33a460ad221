"""The ``ocp`` command. Each subcommand is a module ``ocp.cli.<name>_command`` with
``add_parser(subparsers)``; it sets ``func`` to a handler ``run(args) -> int``.

Exit statuses: 0 success; 1 a computation that failed (an infeasible trim, a failed solve); 2 a
user error, printed as one line ``ocp: error: ...``; 130 an interrupt (Ctrl-C or SIGTERM, printed as
``ocp: interrupted``, and what was kept: a sweep's finished points, a refinement's best mesh, the
tasks ``ocp run`` finished; a second signal stops at once); 141 the reader of the output went away
(``ocp ... | head``), quietly.

Only light modules are imported before :func:`main` runs, so that a Ctrl-C while CasADi and NumPy
load is an interrupt like any other. During a command, output that C libraries (IPOPT, CasADi)
write to file descriptor 1 goes to stderr, so that stdout holds only what the command prints
(clean JSON with ``--json``).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
from collections.abc import Iterator

COMMAND_MODULES = ("models", "simulate", "trim", "linearize", "sweep", "solve", "codegen", "run")
INTERRUPTED_STATUS = 130
BROKEN_PIPE_STATUS = 141
TRACEBACK_VARIABLE = "OCP_TRACEBACK"  # set to 1 to see the traceback of an internal error


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The ``ocp`` parser with every command, or with ``only`` that one (a command line that names
    its command needs no other command's modules: a tenth of a second less to start)."""
    import importlib

    from ocp.cli.parser import OneLineParser

    parser = OneLineParser(prog="ocp", description="Aircraft trim, linearization, optimal maneuvers, C code.")
    parser.add_argument("--version", action="version", version=f"ocp {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    sub.required = True
    for name in (only,) if only in COMMAND_MODULES else COMMAND_MODULES:
        importlib.import_module(f"ocp.cli.{name}_command").add_parser(sub)
    for command in sub.choices.values():
        command.add_argument(
            "--jsbsim-root",
            metavar="DIR",
            help="JSBSim root folder (with aircraft/, engine/, systems/) for jsbsim:AIRCRAFT models "
            "(default: $JSBSIM_ROOT, else the jsbsim package's own)",
        )
        command.add_argument(
            "--units",
            metavar="SYSTEM",
            help="display units of printed reports, tables and plots: si (default), imperial or "
            "aviation (JSON stays SI)",
        )
    return parser


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("ocp-flight")
    except PackageNotFoundError:
        return "(not installed)"


def main(argv: list[str] | None = None) -> int:
    from ocp.core import interrupts
    from ocp.core.casadi_messages import INTERRUPTED, filtered_stderr

    try:
        with (
            interrupts.recording((signal.SIGINT, signal.SIGTERM)),
            _c_output_to_stderr(),
            filtered_stderr((INTERRUPTED,)),  # the command says it was interrupted
        ):
            try:
                return _run(argv)
            finally:
                interrupts.clear()
    except KeyboardInterrupt:
        _say("ocp: interrupted")
        return INTERRUPTED_STATUS
    except BrokenPipeError:
        # the reader went away (``ocp ... | head``): stop quietly, as other command-line tools do
        with contextlib.suppress(OSError, ValueError):
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        return BROKEN_PIPE_STATUS


def _run(argv: list[str] | None) -> int:
    from ocp.core.errors import OcpError, shorten

    words = sys.argv[1:] if argv is None else argv
    parser = build_parser(only=words[0] if words else None)  # a command line that starts with its command
    args = parser.parse_args(argv)
    try:
        if args.jsbsim_root is not None:
            _use_jsbsim_root(args.jsbsim_root)
        if args.units is not None:
            from ocp.core.display import set_display_units

            set_display_units(args.units)
        return int(args.func(args) or 0)
    except OcpError as exc:
        from ocp.core import interrupts

        if interrupts.pending():  # a failure that an interrupt caused
            raise KeyboardInterrupt from None
        _say(f"ocp: error: {_one_line(str(exc))}")
        return exc.exit_status
    except MemoryError:
        _say("ocp: error: out of memory; give a smaller problem (a shorter duration, fewer points)")
        return 1
    except (KeyboardInterrupt, BrokenPipeError):
        raise
    except Exception as exc:  # a bug: one line, the traceback on request
        from ocp.core import interrupts

        if interrupts.pending():  # a Ctrl-C that cut a C extension's call short
            raise KeyboardInterrupt from None
        if os.environ.get(TRACEBACK_VARIABLE):
            raise
        _say(
            f"ocp: internal error: {type(exc).__name__}: {shorten(_one_line(str(exc)), 300)} "
            f"(set {TRACEBACK_VARIABLE}=1 to see where)"
        )
        return 1


def _use_jsbsim_root(folder: str) -> None:
    """``--jsbsim-root DIR``: the folder jsbsim:AIRCRAFT models are read from (as ``JSBSIM_ROOT``)."""
    from pathlib import Path

    from ocp.core.errors import InputError, shorten

    if not Path(folder).is_dir():
        raise InputError(f"--jsbsim-root: '{shorten(folder)}' is not a folder")
    os.environ["JSBSIM_ROOT"] = str(Path(folder).resolve())


def _one_line(text: str) -> str:
    return " ".join(text.split())


def _say(line: str) -> None:
    with contextlib.suppress(OSError, ValueError):
        sys.stderr.write(line + "\n")
        sys.stderr.flush()


@contextlib.contextmanager
def _c_output_to_stderr() -> Iterator[None]:
    """Point file descriptor 1 at stderr while ``sys.stdout`` writes to a duplicate of the real
    stdout (only when ``sys.stdout`` is the process's own stdout, not a test's capture)."""
    stdout = sys.stdout
    try:
        usable = stdout is sys.__stdout__ and stdout is not None and stdout.fileno() == 1
    except (AttributeError, OSError, ValueError):
        usable = False
    if not usable:
        yield
        return
    try:
        stdout.flush()
        saved = os.dup(1)
        os.dup2(2, 1)
    except OSError:
        yield
        return
    stream = open(  # noqa: SIM115 - closed in the finally below
        saved, "w", encoding=stdout.encoding, errors=stdout.errors, closefd=False,
        buffering=1 if stdout.line_buffering else -1,
    )  # fmt: skip
    sys.stdout = stream
    try:
        yield
    finally:
        with contextlib.suppress(OSError, ValueError):
            stream.flush()
        sys.stdout = stdout
        with contextlib.suppress(OSError, ValueError):
            stream.close()
        with contextlib.suppress(OSError):
            os.dup2(saved, 1)
        os.close(saved)


if __name__ == "__main__":
    sys.exit(main())
