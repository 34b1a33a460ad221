"""Unit conversions, used only at the boundary (CLI flags, TOML files, printed tables).

Inside the workbench everything is SI and radians. A quantity given as text may carry a unit suffix,
e.g. ``"502ft/s"``, ``"250kt"``, ``"3deg"``, ``"2000ft"``, ``"10deg/s"``.
"""

from __future__ import annotations

import math
import re

import numpy as np

from ocp.core.errors import InputError, shorten
from ocp.core.limits import MAX_SWEEP_POINTS

FT = 0.3048  # m per ft
KT = 1852.0 / 3600.0  # m/s per knot
DEG = math.pi / 180.0  # rad per deg
LBF = 4.4482216152605  # N per lbf
SLUG = 14.593902937206364  # kg per slug
G0 = 9.80665  # standard gravity, m/s^2

LB = 0.45359237  # kg per lb
BTU = 1055.05585262  # J per BTU (International Table)
HP = 745.69987158227022  # W per mechanical horsepower
NMI = 1852.0  # m per nautical mile
MI = 1609.344  # m per statute mile

# unit -> (factor to SI, dimension): SI value = factor * value (+ OFFSETS[unit] for temperatures)
UNITS: dict[str, tuple[float, str]] = {
    "m": (1.0, "length"),
    "km": (1000.0, "length"),
    "ft": (FT, "length"),
    "in": (0.0254, "length"),
    "mi": (MI, "length"),
    "nmi": (NMI, "length"),
    "m/s": (1.0, "speed"),
    "km/h": (1000.0 / 3600.0, "speed"),
    "ft/s": (FT, "speed"),
    "fps": (FT, "speed"),
    "ft/min": (FT / 60.0, "speed"),
    "fpm": (FT / 60.0, "speed"),
    "kt": (KT, "speed"),
    "kts": (KT, "speed"),
    "knots": (KT, "speed"),
    "mph": (MI / 3600.0, "speed"),
    "rad": (1.0, "angle"),
    "deg": (DEG, "angle"),
    "rad/s": (1.0, "rate"),
    "deg/s": (DEG, "rate"),
    "s": (1.0, "time"),
    "ms": (1e-3, "time"),
    "min": (60.0, "time"),
    "h": (3600.0, "time"),
    "kg": (1.0, "mass"),
    "slug": (SLUG, "mass"),
    "lb": (LB, "mass"),
    "N": (1.0, "force"),
    "kN": (1000.0, "force"),
    "lbf": (LBF, "force"),
    "g": (G0, "acceleration"),
    "m/s^2": (1.0, "acceleration"),
    "ft/s^2": (FT, "acceleration"),
    "%": (0.01, "fraction"),
    "m^2": (1.0, "area"),
    "ft^2": (FT**2, "area"),
    "ft²": (FT**2, "area"),
    "N m": (1.0, "moment"),
    "lbf ft": (LBF * FT, "moment"),
    "kg m^2": (1.0, "inertia"),
    "slug ft^2": (SLUG * FT**2, "inertia"),
    "kg m^2/s": (1.0, "angular momentum"),
    "slug ft^2/s": (SLUG * FT**2, "angular momentum"),
    "Pa": (1.0, "pressure"),
    "kPa": (1000.0, "pressure"),
    "psf": (LBF / FT**2, "pressure"),
    "lbf/ft^2": (LBF / FT**2, "pressure"),
    "psi": (LBF / 0.0254**2, "pressure"),
    "kg/m^3": (1.0, "density"),
    "slug/ft^3": (SLUG / FT**3, "density"),
    "kg/s": (1.0, "mass flow"),
    "lb/s": (LB, "mass flow"),
    "lb/h": (LB / 3600.0, "mass flow"),
    "J": (1.0, "energy"),
    "BTU": (BTU, "energy"),
    "W": (1.0, "power"),
    "kW": (1000.0, "power"),
    "hp": (HP, "power"),
    "W/m^2": (1.0, "heat flux"),
    "BTU/(h ft^2)": (BTU / 3600.0 / FT**2, "heat flux"),
    "K": (1.0, "temperature"),
    "degC": (1.0, "temperature"),
    "degF": (5.0 / 9.0, "temperature"),
    "degR": (5.0 / 9.0, "temperature"),
}

# unit -> SI value at a value of zero in it (temperatures only)
OFFSETS: dict[str, float] = {"degC": 273.15, "degF": 273.15 - 32.0 * 5.0 / 9.0}

# the SI unit string of each variable unit, to accept suffixes of the right dimension
DIMENSION_OF_SI_UNIT = {
    "m": "length",
    "m/s": "speed",
    "rad": "angle",
    "rad/s": "rate",
    "s": "time",
    "kg": "mass",
    "N": "force",
    "m/s^2": "acceleration",
    "-": "fraction",
    "m^2": "area",
    "N m": "moment",
    "kg m^2": "inertia",
    "kg m^2/s": "angular momentum",
    "Pa": "pressure",
    "kg/m^3": "density",
    "kg/s": "mass flow",
    "J": "energy",
    "W": "power",
    "W/m^2": "heat flux",
    "K": "temperature",
}


def register_unit(name: str, factor: float, dimension: str, offset: float = 0.0) -> None:
    """Add a unit: a value ``x`` in it is ``factor * x + offset`` in the SI unit of ``dimension``
    (one of the dimensions of :data:`UNITS`, or a new one with ``name`` as its SI unit when
    ``factor`` is 1). Registered units are accepted as suffixes on input and can be display units
    (:func:`ocp.core.display.register_display_unit`)."""
    if not isinstance(name, str) or not name.strip() or name != name.strip():
        raise InputError(f"a unit's name must be a non-empty text without surrounding spaces, got {name!r}")
    if not (isinstance(factor, int | float) and math.isfinite(factor) and factor > 0):
        raise InputError(f"unit '{name}': the factor to SI must be a positive finite number, got {factor!r}")
    if not (isinstance(offset, int | float) and math.isfinite(offset)):
        raise InputError(f"unit '{name}': the offset must be a finite number, got {offset!r}")
    if name in UNITS and UNITS[name] != (float(factor), dimension):
        raise InputError(
            f"unit '{name}' is already defined as a {UNITS[name][1]} with factor {UNITS[name][0]:g}"
        )
    if dimension not in DIMENSION_OF_SI_UNIT.values():
        if factor != 1 or offset:
            raise InputError(
                f"unit '{name}': '{dimension}' is a new dimension; register its SI unit first (factor 1)"
            )
        DIMENSION_OF_SI_UNIT[name] = dimension
    UNITS[name] = (float(factor), dimension)
    if offset:
        OFFSETS[name] = float(offset)


def convert_from_si(value, unit: str):
    """A value (number or array) in SI converted to ``unit`` (a key of :data:`UNITS`)."""
    factor, _ = UNITS[unit]
    return (value - OFFSETS.get(unit, 0.0)) / factor


def convert_to_si(value, unit: str):
    """A value (number or array) in ``unit`` converted to SI."""
    factor, _ = UNITS[unit]
    return value * factor + OFFSETS.get(unit, 0.0)


_NUMBER = re.compile(
    r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?(?i:inf(?:inity)?|nan))\s*(\S.*?)?\s*$"
)


def parse_quantity(text: str | float, si_unit: str | None = None, what: str = "value") -> float:
    """Parse a number with an optional unit suffix and return it in the variable's unit (SI, rad).

    ``si_unit`` is the variable's own unit (e.g. ``"m/s"``, ``"RPM"``, ``"kg m^2"``, ``"-"``; None
    for a pure number). The one rule: a suffix is accepted only when its dimension is the variable's
    own (``250kt`` for a speed, ``3deg`` for an angle, ``50%`` for a fraction), or when it is the
    variable's unit itself; anything else is refused with the variable's unit named. Non-finite
    numbers are refused.
    """
    if isinstance(text, int | float) and not isinstance(text, bool):
        value = float(text)
        suffix = ""
    else:
        match = _NUMBER.match(str(text)) if isinstance(text, str) and len(text) <= 100 else None
        if not match:
            shown = shorten(text if isinstance(text, str) else str(text), 40)
            raise InputError(f"{what}: '{shown}' is not a number (e.g. 45, 502ft/s, 3deg)")
        value = float(match.group(1))
        suffix = match.group(2) or ""
    if not math.isfinite(value):
        raise InputError(f"{what}: '{shorten(str(text))}' is not a finite number")
    if not suffix or suffix == si_unit:
        return value
    own = f"its unit is {si_unit}" if si_unit not in (None, "", "-") else "it is a pure number"
    expected = DIMENSION_OF_SI_UNIT.get(si_unit or "-")
    if suffix not in UNITS:
        raise InputError(
            f"{what}: unknown unit '{shorten(suffix, 20)}' in '{shorten(str(text))}' ({own}); known units: "
            f"{', '.join(UNITS)}"
        )
    _, dimension = UNITS[suffix]
    if dimension != expected:
        article = "an" if dimension[:1] in "aeiou" else "a"
        raise InputError(f"{what}: unit '{suffix}' is {article} {dimension}, but {own}")
    result = convert_to_si(value, suffix)
    if not math.isfinite(result):
        raise InputError(f"{what}: '{shorten(str(text))}' is not a finite number in {si_unit}")
    return result


def parse_grid_values(text: str, unit: str | None, what: str) -> list[float]:
    """``"40:60:21"`` -> 21 values from 40 to 60; ``"0,1000"`` -> [0, 1000]; units allowed on each.
    At most :data:`~ocp.core.limits.MAX_SWEEP_POINTS` values."""
    if not isinstance(text, str):
        raise InputError(f"{what}: expected 'start:stop:count' or 'a,b,c', got {shorten(text)}")
    shown = shorten(text)
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise InputError(f"{what}: a range is start:stop:count, got '{shown}'")
        start, stop = (parse_quantity(t, unit, what=what) for t in parts[:2])
        try:
            count = int(parts[2])
        except ValueError:
            raise InputError(f"{what}: the count in '{shown}' must be a whole number") from None
        if count < 1:
            raise InputError(f"{what}: the count in '{shown}' must be at least 1")
        if count > MAX_SWEEP_POINTS:
            raise InputError(
                f"{what}: the count {count:,} in '{shown}' is more than the {MAX_SWEEP_POINTS:,} grid "
                "points a sweep may have (MAX_SWEEP_POINTS)"
            )
        return [float(v) for v in np.linspace(start, stop, count)]
    items = text.split(",")
    if len(items) > MAX_SWEEP_POINTS:
        raise InputError(
            f"{what}: more than the {MAX_SWEEP_POINTS:,} values a sweep may have (MAX_SWEEP_POINTS)"
        )
    return [parse_quantity(t, unit, what=what) for t in items]


def quantity_text(value: float, unit: str) -> str:
    """``"0.523599 rad (30 deg)"``: a value in its SI unit for a message, an angle (rad, rad/s)
    also in degrees."""
    text = f"{value:g} {unit}"
    if unit.startswith("rad") and math.isfinite(value):
        text += f" ({math.degrees(value):.4g} {unit.replace('rad', 'deg')})"
    return text


def limits_text(lower: float, upper: float, unit: str) -> str:
    """``"[-0.436332, 0.436332] rad ([-25, 25] deg)"``: a range for a message, an angle's also in
    degrees."""
    text = f"[{lower:g}, {upper:g}] {unit}"
    if unit.startswith("rad"):
        text += f" ([{math.degrees(lower):.4g}, {math.degrees(upper):.4g}] {unit.replace('rad', 'deg')})"
    return text
