"""Units of JSBSim files: the ``unit="..."`` attributes converted to JSBSim's internal units (ft, in
for locations, lbs, slug ft^2, rad), and the exact factors between those units and SI."""

from __future__ import annotations

import math

from ocp.jsbsim.files import Node

FT = 0.3048  # m
IN = 0.0254  # m
LBM = 0.45359237  # kg
G_FT = 9.80665 / FT  # ft/s^2, the standard gravity that defines the pound-force
SLUG = LBM * G_FT  # kg
LBF = LBM * 9.80665  # N
SLUG_FT2 = SLUG * FT**2  # kg m^2
SLUG_FT3 = SLUG / FT**3  # kg/m^3
PSF = LBF / FT**2  # Pa
RANKINE = 5.0 / 9.0  # K
KT = 1852.0 / 3600.0  # m/s

# unit -> (dimension, factor to the JSBSim internal unit of that dimension); these are JSBSim's
# own factors (FGXMLElement), so that numbers read from a file are what JSBSim computes with
_UNITS = {
    "FT": ("length", 1.0),
    "M": ("length", 3.2808399),
    "CM": ("length", 0.032808399),
    "KM": ("length", 3280.8399),
    "IN": ("length", 1.0 / 12.0),
    "FT2": ("area", 1.0),
    "M2": ("area", 3.2808399**2),
    "IN2": ("area", 1.0 / 144.0),
    "CM2": ("area", 0.032808399**2),
    "LBS": ("mass", 1.0),
    "KG": ("mass", 1.0 / 0.45359237),
    "SLUG*FT2": ("inertia", 1.0),
    "KG*M2": ("inertia", 1.0 / 1.35594),
    "RAD": ("angle", 1.0),
    "DEG": ("angle", math.pi / 180.0),
    "LBS/GAL": ("density", 1.0),
    "KG/L": ("density", 8.3454045),
}
_INTERNAL = {"length": "FT", "area": "FT2", "mass": "LBS", "inertia": "SLUG*FT2", "angle": "RAD",
             "density": "LBS/GAL"}  # fmt: skip


def value(node: Node, target: str) -> float:
    """The number in ``node`` converted from its ``unit`` attribute (default: ``target``) to
    ``target`` (one of the keys of the unit table, e.g. "IN", "FT2", "LBS", "SLUG*FT2", "RAD")."""
    number = node.number()
    unit = node.attrib.get("unit", target).strip().upper()
    if unit == target:
        return number
    if unit not in _UNITS or target not in _UNITS:
        raise node.error(f"unknown unit '{unit}' (known: {', '.join(sorted(_UNITS))})")
    dim, factor = _UNITS[unit]
    tdim, tfactor = _UNITS[target]
    if dim != tdim:
        raise node.error(f"unit '{unit}' is not a {tdim} unit (expected e.g. {target})")
    return number * factor / tfactor


def optional_number(node: Node, tag: str, default, units: dict[str, float] | None = None, note: str = ""):
    """The number in ``node``'s child ``<tag>``, ``default`` without one: how the engine files'
    parameters are read. ``units`` maps each unit attribute accepted to its factor into the unit
    used here, and another unit is an error (``note`` says why, after the accepted ones); with
    ``units`` None the attribute is ignored, as the engine model reads a plain number."""
    el = node.find(tag)
    if el is None:
        return default
    unit = el.attrib.get("unit", "").strip().upper()
    if not unit or units is None:
        return el.number()
    if unit not in units:
        raise el.error(f"unit '{unit}' is not supported here (accepted: {', '.join(units) or 'none'}){note}")
    return el.number() * units[unit]


def triplet(node: Node, target: str = "IN") -> tuple[float, float, float]:
    """The ``<x>``, ``<y>``, ``<z>`` of a ``<location>`` (unit from its attribute) in ``target``."""
    unit = node.attrib.get("unit", target)
    out = []
    for axis in ("x", "y", "z"):
        child = node.find(axis)
        if child is None:
            out.append(0.0)
            continue
        proxy = Node(child.tag, {"unit": unit}, child.file, child.line, text=child.text)
        out.append(value(proxy, target))
    return out[0], out[1], out[2]
