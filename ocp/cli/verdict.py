"""The exit status of a result: 0 when it succeeded (and, with ``--strict``, lies inside the model's
data envelope), 1 otherwise."""

from __future__ import annotations

import contextlib
import sys


def add_strict_flag(p) -> None:
    p.add_argument(
        "--strict",
        action="store_true",
        help="a result outside the model's data envelope is a failure (exit 1)",
    )


def exit_status(
    success: bool, within_envelope: bool, strict: bool, what: str = "result", failure: str = ""
) -> int:
    """0 or 1; a failed result says so on stderr in one line (``failure``: why, else that the
    ``what`` failed), as the report on stdout does; with ``strict``, a successful result outside
    the envelope fails with a line on stderr."""
    if not success:
        say(f"ocp: {failure or f'the {what} failed'}")
        return 1
    if strict and not within_envelope:
        say(f"ocp: --strict: the {what} lies outside the model's data envelope")
        return 1
    return 0


def say(line: str) -> None:
    """``line`` (made one line) on stderr; nothing when stderr is closed or absent (the exit
    status still tells)."""
    stream = sys.stderr
    if stream is None:
        return
    with contextlib.suppress(OSError, ValueError, AttributeError):
        stream.write(" ".join(line.split()) + "\n")
        stream.flush()
