"""Argument parsing shared by the subcommands: NAME=VALUE lists with units, durations, output paths,
JSON on stdout."""

from __future__ import annotations

import math
import sys
from pathlib import Path

from ocp.core.errors import InputError, OcpError, shorten
from ocp.core.files import check_writable, json_text
from ocp.core.units import parse_quantity, quantity_text
from ocp.core.variables import Schema


def parse_assignments(items: list[str] | None, schema: Schema, flag: str) -> dict[str, float]:
    """``["V=45", "h=2000ft"]`` -> ``{"V": 45.0, "h": 609.6}`` (SI; names checked against ``schema``)."""
    out: dict[str, float] = {}
    for item in items or []:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise InputError(f"{flag} expects NAME=VALUE, got '{shorten(item)}'")
        unit = schema[name].unit  # raises UnknownNameError listing the allowed names
        if name in out:
            raise InputError(
                f"{flag} gives {name} twice ({name}={shorten(text)} after {quantity_text(out[name], unit)}); "
                "give it once"
            )
        out[name] = parse_quantity(text, unit, what=f"{flag} {name}")
    return out


def positive_seconds(text: str, flag: str = "--duration") -> float:
    """A positive, finite number of seconds (a unit such as ``2min`` allowed), from flag ``flag``."""
    value = parse_quantity(text, "s", what=flag)
    if not (math.isfinite(value) and value > 0):
        raise InputError(f"{flag} must be a positive number of seconds, got '{shorten(text)}'")
    return value


def checked_plot_path(text: str | None, what: str = "--plot") -> Path | None:
    """:func:`writable_path` for a plot file, whose image format (from the suffix) is checked too,
    before the work that it plots."""
    from ocp.core.figures import image_format

    path = writable_path(text, what)
    if path is not None:
        image_format(path)
    return path


def writable_path(text: str | None, what: str) -> Path | None:
    """Check up front that an output file can be written, so that a long run does not fail at the
    end; the file is not created (outputs are written atomically when the work is done)."""
    if text is None:
        return None
    return check_writable(text, what)


def print_text(*lines: str) -> None:
    """A command's text report on stdout, written whole as :func:`print_json` writes JSON."""
    _write_whole("".join(line + "\n" for line in lines))


def print_json(obj) -> None:
    """``obj`` as strict JSON on stdout (non-finite numbers become null, listed under
    ``non_finite``), written whole: a signal meanwhile waits until it is (a second one, should
    stdout's reader not read, interrupts at once)."""
    _write_whole(json_text(obj) + "\n")


def _write_whole(text: str) -> None:
    """``text`` on stdout with a signal held until it is out (a second one interrupts at once)."""
    from ocp.core import interrupts

    with interrupts.deferred(second_passes=True):
        try:
            sys.stdout.write(text)
            sys.stdout.flush()
        except BrokenPipeError:
            raise  # the reader went away: the command stops quietly
        except OSError as exc:  # a full disk, a closed descriptor, ...
            raise OcpError(f"cannot write to standard output: {exc.strerror or exc}") from None
