"""FMI unit definitions of the workbench's unit strings: each unit as powers of the SI base units
(with a factor where it is not coherent SI) and the display units an engineer reads it in."""

from __future__ import annotations

import math

from ocp.core.errors import CodegenError
from ocp.core.units import DEG, FT, KT, LBF, SLUG

INCH_HG = 3386.389  # Pa per inch of mercury (0 degC)

# unit -> (base-unit exponents, factor to coherent SI); FMI's base units are kg, m, s, A, K, mol,
# cd and rad
BASE_UNITS: dict[str, tuple[dict[str, int], float]] = {
    "m": ({"m": 1}, 1.0),
    "m^2": ({"m": 2}, 1.0),
    "m/s": ({"m": 1, "s": -1}, 1.0),
    "m/s^2": ({"m": 1, "s": -2}, 1.0),
    "s": ({"s": 1}, 1.0),
    "kg": ({"kg": 1}, 1.0),
    "kg/s": ({"kg": 1, "s": -1}, 1.0),
    "kg/m^3": ({"kg": 1, "m": -3}, 1.0),
    "kg m^2": ({"kg": 1, "m": 2}, 1.0),
    "kg m^2/s": ({"kg": 1, "m": 2, "s": -1}, 1.0),
    "N": ({"kg": 1, "m": 1, "s": -2}, 1.0),
    "Pa": ({"kg": 1, "m": -1, "s": -2}, 1.0),
    "K": ({"K": 1}, 1.0),
    "rad": ({"rad": 1}, 1.0),
    "rad/s": ({"rad": 1, "s": -1}, 1.0),
    "1/rad": ({"rad": -1}, 1.0),
    "RPM": ({"rad": 1, "s": -1}, 2.0 * math.pi / 60.0),
    "inch Hg": ({"kg": 1, "m": -1, "s": -2}, INCH_HG),
    "%": ({}, 0.01),
}

DIMENSIONLESS = ("-", "", "1")
"""Unit strings of dimensionless quantities: written without a unit attribute."""

# unit -> (display unit, its factor: display = factor * value + offset, offset)
DISPLAY_UNITS: dict[str, list[tuple[str, float, float]]] = {
    "m": [("ft", 1.0 / FT, 0.0), ("km", 1e-3, 0.0)],
    "m/s": [("kt", 1.0 / KT, 0.0), ("ft/s", 1.0 / FT, 0.0), ("km/h", 3.6, 0.0)],
    "rad": [("deg", 1.0 / DEG, 0.0)],
    "rad/s": [("deg/s", 1.0 / DEG, 0.0)],
    "N": [("lbf", 1.0 / LBF, 0.0)],
    "kg": [("lb", 1.0 / 0.45359237, 0.0), ("slug", 1.0 / SLUG, 0.0)],
    "kg m^2": [("slug ft^2", 1.0 / (SLUG * FT**2), 0.0)],
    "K": [("degC", 1.0, -273.15)],
    "m/s^2": [("g", 1.0 / 9.80665, 0.0)],
}


def fmi_unit(unit: str) -> str | None:
    """The FMI unit name of a variable's unit (``None`` for a dimensionless one); a unit the table
    does not know is a CodegenError naming it."""
    if unit in DIMENSIONLESS:
        return None
    if unit not in BASE_UNITS:
        known = ", ".join(sorted(BASE_UNITS))
        raise CodegenError(f"unit '{unit}' has no FMI definition; units with one: {known}")
    return unit


def derivative_unit(unit: str | None) -> str:
    """The unit of the time derivative of a quantity in ``unit`` (``None``: dimensionless)."""
    if unit is None:
        return "1/s"
    if unit.endswith("/s"):
        return unit[:-2] + "/s^2"
    if unit.endswith("/s^2"):
        return unit[:-4] + "/s^3"
    return unit + "/s"


def _definition(unit: str) -> tuple[dict[str, int], float]:
    """Base-unit exponents and factor of a table unit or of a time derivative of one."""
    if unit in BASE_UNITS:
        return BASE_UNITS[unit]
    if unit == "1/s":
        return {"s": -1}, 1.0
    for suffix, previous in (("/s^3", "/s^2"), ("/s^2", "/s"), ("/s", "")):
        if unit.endswith(suffix) and len(unit) > len(suffix):
            exponents, factor = _definition(unit[: -len(suffix)] + previous)
            exponents = {**exponents, "s": exponents.get("s", 0) - 1}
            return {k: p for k, p in exponents.items() if p}, factor
    raise CodegenError(
        f"unit '{unit}' has no FMI definition; units with one: {', '.join(sorted(BASE_UNITS))}"
    )


def unit_definition(unit: str) -> tuple[dict[str, str], list[dict[str, str]]]:
    """(``BaseUnit`` attributes, ``DisplayUnit`` attribute sets) of an FMI unit name."""
    exponents, factor = _definition(unit)
    base = {name: str(power) for name, power in exponents.items()}
    if factor != 1.0:
        base["factor"] = repr(factor)
    displays = []
    for name, scale, offset in DISPLAY_UNITS.get(unit, []):
        entry = {"name": name, "factor": repr(scale)}
        if offset:
            entry["offset"] = repr(offset * 1.0)
        displays.append(entry)
    return base, displays
