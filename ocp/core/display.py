"""Display units: the units printed reports, tables and plots show values in.

Computation, Python results and JSON are always SI and radians; a *unit system* only changes what
people read. Three systems are built in:

- ``si``: SI units, angles also in degrees (the default);
- ``imperial``: ft, ft/s, slug, lbf, slug ft^2, ft^2, psf, degrees;
- ``aviation``: altitude and lengths in ft, speeds in kt, climb rate in ft/min, mass in lb, forces
  in lbf, degrees.

Choose one with ``--units`` on the command line, ``units = "aviation"`` at the top of a scenario
file, ``report(units="aviation")`` on a result, or for a block of Python code::

    with ocp.display_units("aviation"):
        print(point.report())

The tables are open: :func:`ocp.core.units.register_unit` adds a unit (for input suffixes and for
display), :func:`register_display_unit` makes a system show a quantity in it, and
:func:`register_system` adds a whole system.
"""

from __future__ import annotations

import contextlib
import contextvars
import math
from collections.abc import Iterator

import numpy as np

from ocp.core.errors import InputError, UnknownNameError
from ocp.core.units import UNITS, convert_from_si

_IMPERIAL = {
    "rad": "deg",
    "rad/s": "deg/s",
    "m": "ft",
    "m/s": "ft/s",
    "m/s^2": "ft/s^2",
    "kg": "slug",
    "N": "lbf",
    "N m": "lbf ft",
    "kg m^2": "slug ft^2",
    "kg m^2/s": "slug ft^2/s",
    "m^2": "ft^2",
    "Pa": "psf",
    "kg/m^3": "slug/ft^3",
    "kg/s": "lb/s",
    "W": "hp",
    "J": "BTU",
    "W/m^2": "BTU/(h ft^2)",
}

#: system -> {SI unit: display unit}; a unit not listed is shown as it is. Aviation is imperial
#: with speeds in knots, masses in pounds and fuel flow per hour.
SYSTEMS: dict[str, dict[str, str]] = {
    "si": {"rad": "deg", "rad/s": "deg/s"},
    "imperial": dict(_IMPERIAL),
    "aviation": {**_IMPERIAL, "m/s": "kt", "kg": "lb", "kg/s": "lb/h"},
}

#: system -> {variable name: display unit}, where a quantity's name says more than its unit
#: (a climb rate is a speed in m/s, but pilots read it in ft/min)
NAMED: dict[str, dict[str, str]] = {
    "si": {},
    "imperial": {},
    "aviation": {"climb_rate": "ft/min", "vertical_speed": "ft/min", "hdot": "ft/min"},
}

DEFAULT_SYSTEM = "si"
_current: contextvars.ContextVar[str] = contextvars.ContextVar("ocp_display_units", default=DEFAULT_SYSTEM)


def check_system(system: str | None) -> str:
    """``system`` itself when it is a known unit system (None: the current one); else InputError
    listing the known ones."""
    if system is None:
        return _current.get()
    if not isinstance(system, str) or system not in SYSTEMS:
        raise UnknownNameError("unit system", str(system), sorted(SYSTEMS))
    return system


def current_system() -> str:
    """The unit system in force (``si`` unless changed by :func:`display_units` or
    :func:`set_display_units`)."""
    return _current.get()


def set_display_units(system: str) -> None:
    """Make ``system`` the unit system of every report and plot from now on (in this thread)."""
    _current.set(check_system(system))


@contextlib.contextmanager
def display_units(system: str) -> Iterator[str]:
    """Show reports and plots in ``system`` inside a ``with`` block."""
    token = _current.set(check_system(system))
    try:
        yield system
    finally:
        _current.reset(token)


def display_unit(si_unit: str, name: str | None = None, system: str | None = None) -> str:
    """The unit a value of SI unit ``si_unit`` (and variable name ``name``) is shown in."""
    system = check_system(system)
    if name is not None and name in NAMED.get(system, {}):
        return NAMED[system][name]
    return SYSTEMS[system].get(si_unit, si_unit)


def to_display(values, si_unit: str, name: str | None = None, system: str | None = None):
    """``(values in the display unit, that unit)`` for SI ``values`` (a number or an array)."""
    unit = display_unit(si_unit, name, system)
    if unit == si_unit:
        return values, unit
    if isinstance(values, int | float):
        return convert_from_si(float(values), unit), unit
    return convert_from_si(np.asarray(values, dtype=float), unit), unit


def format_value(value: float, si_unit: str, name: str | None = None, system: str | None = None) -> str:
    """``"2000 ft"``: one value in its display unit, 8 significant digits. In the ``si`` system an
    angle keeps its SI value with degrees beside it, ``"0.0523599 rad (3 deg)"``."""
    system = check_system(system)
    shown, unit = to_display(value, si_unit, name, system)
    if system == "si" and unit != si_unit:
        return f"{value:.8g} {si_unit} ({shown:.6g} {unit})"
    return f"{shown:.8g} {unit}" if unit not in ("", "-") else f"{shown:.8g}"


def register_display_unit(system: str, si_unit: str, unit: str, name: str | None = None) -> None:
    """Show values of SI unit ``si_unit`` (or only the variable ``name``) in ``unit`` in
    ``system``; ``unit`` must be a known unit of the same dimension (see
    :func:`ocp.core.units.register_unit`)."""
    system = check_system(system)
    _check_same_dimension(si_unit, unit)
    if name is None:
        SYSTEMS[system][si_unit] = unit
    else:
        NAMED.setdefault(system, {})[name] = unit


def register_system(system: str, units: dict[str, str], named: dict[str, str] | None = None) -> None:
    """Add (or replace) a unit system: ``units`` maps SI units to display units, ``named`` maps
    variable names to display units."""
    if not isinstance(system, str) or not system.isidentifier():
        raise InputError(f"a unit system's name must be a word, got {system!r}")
    for si_unit, unit in units.items():
        _check_same_dimension(si_unit, unit)
    SYSTEMS[system] = dict(units)
    NAMED[system] = dict(named or {})


def _check_same_dimension(si_unit: str, unit: str) -> None:
    if unit not in UNITS:
        raise InputError(
            f"unknown display unit '{unit}'; register it first with ocp.core.units.register_unit"
        )
    if si_unit in UNITS and UNITS[si_unit][1] != UNITS[unit][1]:
        raise InputError(
            f"display unit '{unit}' is a {UNITS[unit][1]}, but '{si_unit}' is a {UNITS[si_unit][1]}"
        )
    if not math.isfinite(UNITS[unit][0]) or UNITS[unit][0] == 0:
        raise InputError(f"unit '{unit}' has no usable factor")


def value_row(name: str, value: float, si_unit: str, system: str | None = None, width: int = 22) -> str:
    """One aligned table row ``"  name   value unit"`` in the display units: in the ``si`` system the
    SI value with degrees beside angles, in the others the converted value alone."""
    system = check_system(system)
    shown, unit = to_display(value, si_unit, name, system)
    if system == "si":
        extra = f"  ({shown:.6g} {unit})" if unit != si_unit else ""
        return f"  {name:<{width}} {value:>16.8g} {si_unit:<8}{extra}"
    return f"  {name:<{width}} {shown:>16.8g} {unit}"


def difference_to_display(value, si_unit: str, name: str | None = None, system: str | None = None):
    """A difference or drift (no zero offset: 1 K of drift is 1.8 degF) in the display unit."""
    unit = display_unit(si_unit, name, system)
    if unit == si_unit:
        return value, unit
    factor = UNITS[unit][0]
    if isinstance(value, int | float):
        return float(value) / factor, unit
    return np.asarray(value, dtype=float) / factor, unit
