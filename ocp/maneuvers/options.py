"""The options of :meth:`ocp.maneuvers.problem.Maneuver.solve`, checked (types and ranges) before
anything is built, so that IPOPT never meets a value it would refuse."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ocp.core.errors import InputError, UnknownNameError, shorten
from ocp.core.limits import MAX_INTERVALS_PER_PHASE
from ocp.maneuvers.accuracy import RESIMULATION_TOLERANCE, check_tolerance

FAILURE_MODES = ("raise", "return")
HESSIANS = ("exact", "limited-memory")


def _integer(value, what: str, lowest: int, highest: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise InputError(f"{what} must be a whole number, got {shorten(repr(value))}")
    if value < lowest or (highest is not None and value > highest):
        top = f" and at most {highest:,}" if highest is not None else ""
        raise InputError(f"{what} must be at least {lowest}{top}, got {value:,}")
    return int(value)


def positive_number(value, what: str, unit: str | None = None) -> float:
    """``value`` as a float; InputError naming ``what`` (and its ``unit``) unless it is a finite
    number above zero."""
    of = f" ({unit})" if unit else ""
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise InputError(f"{what} must be a positive number{of}, got {shorten(repr(value))}")
    if not (math.isfinite(value) and value > 0):
        raise InputError(f"{what} must be a positive finite number{of}, got {value!r}")
    return float(value)


def _flag(value, what: str) -> bool:
    if not isinstance(value, bool | np.bool_):
        raise InputError(f"{what} must be true or false, got {shorten(repr(value))}")
    return bool(value)


def check_solve_options(
    refine=False,
    tolerance=1e-6,
    max_refinements=5,
    max_degree=8,
    max_intervals=300,
    on_failure="raise",
    resimulate=True,
    hessian="exact",
    max_iterations=3000,
    solver_tolerance=1e-8,
    expand=None,
    ipopt=None,
    accuracy=RESIMULATION_TOLERANCE,
    max_time=None,
    continuation=True,
) -> None:
    """Check the options of :meth:`Maneuver.solve` (types and ranges) before anything is built, so
    that IPOPT never meets a value it would refuse by printing its option help."""
    check_tolerance(accuracy, "accuracy")
    if max_time is not None:
        check_tolerance(max_time, "max_time", " of seconds")
    _flag(refine, "refine")
    _flag(continuation, "continuation")
    positive_number(tolerance, "tolerance")
    _integer(max_refinements, "max_refinements", 0)
    _integer(max_degree, "max_degree", 1)
    _integer(max_intervals, "max_intervals", 1, MAX_INTERVALS_PER_PHASE)
    if on_failure not in FAILURE_MODES:
        raise UnknownNameError("on_failure mode", shorten(on_failure), list(FAILURE_MODES))
    _flag(resimulate, "resimulate")
    if hessian not in HESSIANS:
        raise UnknownNameError("hessian option", shorten(hessian), list(HESSIANS))
    _integer(max_iterations, "max_iterations", 0)
    positive_number(solver_tolerance, "solver_tolerance")
    if expand is not None:
        _flag(expand, "expand")
    if ipopt is not None and not isinstance(ipopt, Mapping):
        raise InputError(f"ipopt must be a dict of IPOPT option names to values, got {type(ipopt).__name__}")
