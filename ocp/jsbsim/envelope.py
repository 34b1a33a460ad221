"""The data envelope of a JSBSim aircraft: where the tables its forces use hold data.

JSBSim's tables (FGTable) clamp their keys at the first and last breakpoint, so beyond them a
coefficient is held at its end value: an extrapolation the file's data do not support. The envelope
is the intersection, per state or output, of the breakpoint ranges of every table that the
aerodynamics and the engine functions actually translate (a table in a branch that is never taken,
or in a system that does not reach the forces, does not count), over the keys that are the flight
state itself:

| JSBSim key | ocp variable (SI) |
|---|---|
| ``aero/alpha-rad``, ``-deg``, ``aero/alpha-wing-rad`` (less the incidence) | ``alpha`` (rad) |
| ``aero/beta-rad``, ``-deg``; ``aero/mag-beta-rad``, ``-deg`` (symmetric: ``-hi..hi``) | ``beta`` (rad) |
| ``velocities/vt-fps``, ``vtrue-kts`` | ``V`` (m/s) |
| ``velocities/mach`` | ``mach`` (output) |
| ``aero/qbar-psf`` | ``dynamic_pressure`` (output, Pa) |
| ``position/h-sl-ft``, ``h-agl-ft``, ``atmosphere/density-altitude``, ``pressure-altitude`` | ``h`` (m) |
| ``aero/h_b-mac-ft``, ``h_b-cg-ft`` (ground effect: lower end only, times the span) | ``h`` (m) |
| ``velocities/{p,q,r}-rad_sec``, ``{p,q,r}-aero-rad_sec`` | ``p``, ``q``, ``r`` (rad/s) |

A ground-effect table ends where the ground's effect has faded, so holding its last value above it
is the data's own statement, not an extrapolation; only its lower end counts. Other keys (surface
positions, which the controls' travel bounds, ``aero/stall-hyst-norm``, the propeller's advance
ratio) give no state range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ocp.jsbsim.properties import KTSTOFPS, RADTODEG, normalize
from ocp.jsbsim.units import FT, PSF

#: JSBSim key -> (ocp variable, scale to SI, kind: "range", "magnitude" or "lower")
_KEYS = {
    "aero/alpha-rad": ("alpha", 1.0, "range"),
    "aero/alpha-deg": ("alpha", 1.0 / RADTODEG, "range"),
    "aero/alpha-wing-rad": ("alpha", 1.0, "range"),  # shifted by the incidence below
    "aero/beta-rad": ("beta", 1.0, "range"),
    "aero/beta-deg": ("beta", 1.0 / RADTODEG, "range"),
    "aero/mag-beta-rad": ("beta", 1.0, "magnitude"),
    "aero/mag-beta-deg": ("beta", 1.0 / RADTODEG, "magnitude"),
    "velocities/vt-fps": ("V", FT, "range"),
    "velocities/vtrue-kts": ("V", KTSTOFPS * FT, "range"),
    "velocities/mach": ("mach", 1.0, "range"),
    "aero/qbar-psf": ("dynamic_pressure", PSF, "range"),
    "position/h-sl-ft": ("h", FT, "range"),
    "position/h-agl-ft": ("h", FT, "range"),
    "atmosphere/density-altitude": ("h", FT, "range"),
    "atmosphere/pressure-altitude": ("h", FT, "range"),
    "aero/h_b-mac-ft": ("h", FT, "lower"),  # times the span below
    "aero/h_b-cg-ft": ("h", FT, "lower"),
    **{f"velocities/{a}-rad_sec": (a, 1.0, "range") for a in "pqr"},
    **{f"velocities/{a}-aero-rad_sec": (a, 1.0, "range") for a in "pqr"},
}


@dataclass
class Bound:
    """The valid range of one ocp variable (SI) and the table that sets each end (file:line, key)."""

    name: str
    lower: float = -math.inf
    upper: float = math.inf
    lower_source: str = ""
    upper_source: str = ""

    def to_dict(self) -> dict:
        return {"lower": self.lower if math.isfinite(self.lower) else None,
                "upper": self.upper if math.isfinite(self.upper) else None,
                "lower_from": self.lower_source or None, "upper_from": self.upper_source or None}  # fmt: skip


def data_envelope(tables, allowed: set[int], incidence: float, span_ft: float) -> dict[str, Bound]:
    """``{ocp name: Bound}`` from the translated ``tables`` (:class:`ocp.jsbsim.tables.Table`) whose
    node id is in ``allowed`` (the aerodynamics' and engines' own tables); ``incidence`` is the
    wing incidence (rad), ``span_ft`` the wing span (ft)."""
    bounds: dict[str, Bound] = {}
    for table in tables:
        if id(table.node) not in allowed:
            continue
        for var, lo, hi in table.key_ranges():
            key = normalize(var.text)
            if key not in _KEYS:
                continue
            name, scale, kind = _KEYS[key]
            lo, hi = lo * scale, hi * scale
            if key == "aero/alpha-wing-rad":
                lo, hi = lo - incidence, hi - incidence
            if kind == "magnitude":
                lo, hi = -hi, hi
            elif kind == "lower":
                lo, hi = lo * span_ft, math.inf
            where = f"{var.text.strip()} {_fmt(var, table)} at {table.node.where()}"
            bound = bounds.setdefault(name, Bound(name))
            if lo > bound.lower:
                bound.lower, bound.lower_source = lo, where
            if hi < bound.upper:
                bound.upper, bound.upper_source = hi, where
    return {n: b for n, b in bounds.items() if math.isfinite(b.lower) or math.isfinite(b.upper)}


def _fmt(var, table) -> str:
    for v, lo, hi in table.key_ranges():
        if v is var:
            return f"{lo:g}..{hi:g}"
    return ""


def table_nodes(*roots) -> set[int]:
    """The ids of every ``<table>`` element under the given nodes."""
    found, stack = set(), [r for r in roots if r is not None]
    while stack:
        node = stack.pop()
        if node.tag in ("table", "t"):
            found.add(id(node))
        stack.extend(node.children)
    return found
