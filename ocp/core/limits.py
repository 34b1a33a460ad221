"""The documented limits of the workbench: sizes of time grids, sweep grids and collocation meshes,
the wall-clock limit of each IPOPT solve, and the largest speed a condition may give.

Inputs beyond them are refused before anything is built, with a one-line
:class:`~ocp.core.errors.InputError` that names the limit, so that a typing slip
(``--duration 1e7``, ``--intervals 10000000``) costs a message instead of minutes or gigabytes. The
altitude range of the atmosphere is in :mod:`ocp.physics.atmosphere` (``ALTITUDE_MIN`` ..
``ALTITUDE_MAX``).
"""

from __future__ import annotations

import math

from ocp.core.errors import InputError, shorten
from ocp.core.numbers import as_real

MAX_TIME_SAMPLES = 1_000_000
"""Most output samples of one simulation (``duration / dt``, also a trim verification and a
generated example program): a million samples of a 13-state model are about 100 MB of results."""

MAX_SWEEP_POINTS = 100_000
"""Most grid points of one sweep (the product of the swept values' counts): at about 0.1 s per trim,
some three hours of serial work."""

MAX_INTERVALS_PER_PHASE = 10_000
"""Most collocation intervals in one maneuver phase (given, or reached by mesh refinement)."""

MAX_PHASE_DURATION_S = 1e6
"""Longest finite duration bound of a maneuver phase, s (about 11.6 days; an open upper bound,
``inf``, stays allowed): beyond it the guess's arithmetic overflows, and no flight phase lasts so."""

TRIM_WALL_TIME_S = 30.0
"""Wall-clock limit of one trim solve (IPOPT's ``max_wall_time``), s; a trim takes a fraction of a
second. A solve that reaches it fails with the status ``Maximum_WallTime_Exceeded``."""

MANEUVER_WALL_TIME_S = 1800.0
"""Wall-clock limit of one IPOPT solve of a maneuver (each mesh of a refinement), s; the option
``ipopt={"max_wall_time": ...}`` of :meth:`~ocp.maneuvers.problem.Maneuver.solve` overrides it."""

SPEED_MAX = 10_000.0
"""Largest true airspeed a trim condition or sweep may give, m/s (above orbital speed: no aircraft
model holds there)."""

RATE_MAX = 10.0
"""Largest turn, pull-up or roll rate a trim condition may give, rad/s (573 deg/s)."""

LOAD_FACTOR_MAX = 100.0
"""Largest load factor of a steady turn a trim condition may give."""

PLAUSIBLE_FACTOR = 1e6
"""A strictly positive model parameter (mass, inertia, area) must lie within this factor of its
nominal magnitude either way (e.g. a Beaver's mass between 2.3 g and 2 300 000 t): values beyond
it are typing slips that would send the solvers into overflow."""


def check_time_grid(
    duration: float, dt: float, duration_name: str = "duration", dt_name: str | None = "dt"
) -> int:
    """The number of output steps of ``duration`` s sampled every ``dt`` s; InputError (naming the
    inputs by ``duration_name`` and ``dt_name``, None for a fixed step) unless both are positive
    and finite and the grid has at most :data:`MAX_TIME_SAMPLES` samples."""
    for name, value in ((duration_name, duration), (dt_name or "the output step", dt)):
        number = as_real(value)
        if number is None:
            raise InputError(f"{name} must be a positive number of seconds, got {type(value).__name__}")
        if not (math.isfinite(number) and number > 0):
            raise InputError(
                f"{name} must be a positive finite number of seconds, got {shorten(repr(value))}"
            )
    duration, dt = float(duration), float(dt)
    if dt_name is not None and dt > duration:
        raise InputError(
            f"{dt_name} {dt:g} s is longer than {duration_name} {duration:g} s; give a step of at most the duration"
        )
    samples = duration / dt
    if not samples <= MAX_TIME_SAMPLES:
        step = f"{dt_name} {dt:g} s" if dt_name else f"the output step {dt:g} s"
        advice = f"shorten {duration_name}" + (f" or raise {dt_name}" if dt_name else "")
        raise InputError(
            f"{duration_name} {duration:g} s at {step} needs {samples:.3g} samples; at most "
            f"{MAX_TIME_SAMPLES:,} are allowed (MAX_TIME_SAMPLES): {advice}"
        )
    return max(1, round(samples))


def check_count(count: int, limit: int, what: str, name: str) -> None:
    """InputError when ``count`` exceeds ``limit`` (the named constant ``name``)."""
    if count > limit:
        raise InputError(f"{what}: {count:,} is more than the {limit:,} allowed ({name})")


def check_start_time(t0: float) -> float:
    """A maneuver's start time ``t0`` (s): finite and at most MAX_PHASE_DURATION_S in magnitude (a
    larger one leaves the phases' times without the digits their durations need); InputError else."""
    if not abs(t0) <= MAX_PHASE_DURATION_S:
        raise InputError(
            f"t0 = {t0:g} s: a start time is finite and at most {MAX_PHASE_DURATION_S:g} s in magnitude "
            "(MAX_PHASE_DURATION_S)"
        )
    return float(t0)
