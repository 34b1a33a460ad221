"""The ``ocp`` command. Each subcommand lives in :mod:`ocp.commands` as a module with
``add_parser(subparsers)``; it sets ``func`` to a handler ``run(args) -> int``.

User errors print one line ``ocp: error: ...`` and exit with status 2; computations that fail
(an infeasible trim, a failed solve) exit with 1.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from .errors import OcpError

COMMAND_MODULES = ("models", "simulate", "trim", "linearize", "sweep", "solve", "codegen", "run")


class OneLineParser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2), like every other user error of the CLI."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(prog="ocp", description="Aircraft trim, linearization, optimal maneuvers, C code.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(f"ocp.commands.{name}").add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except OcpError as exc:
        print(f"ocp: error: {exc}", file=sys.stderr)
        return exc.exit_status
    except KeyboardInterrupt:
        print("ocp: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
