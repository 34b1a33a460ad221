"""JSBSim properties: the names that aircraft files read, in JSBSim's own units (ft, slug, lbf, psf,
Rankine, rad or deg as named).

:func:`state_properties` derives the properties JSBSim's C++ models publish (FGAuxiliary,
FGAerodynamics, FGAtmosphere, FGPropagate) from a flight state; :class:`Resolver` answers a property
name from those, from the definitions the aircraft files make (functions, flight-control components)
and from constants, each translated once and only when asked for. A property nobody defines is a
ModelError naming it and where it is read; a definition that depends on itself is one too.
"""

from __future__ import annotations

import contextlib
import math
import re
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca

from ocp.jsbsim.files import Node

RADTODEG = 180.0 / math.pi
KTSTOFPS = 1852.0 / (3600 * 0.3048)
# JSBSim's standard-day sea-level density (FGAtmosphere): p / (R T), R from R* and the molar mass
_RENG = 8.31432 / 28.9645e-3 / (0.3048**2 * 1.8)  # ft^2/(s^2 R)
STD_SL_DENSITY = 2116.228 / (_RENG * 518.67)  # slug/ft^3
STD_SL_PRESSURE = 2116.228  # psf
STD_SL_SOUND_SPEED = math.sqrt(1.4 * _RENG * 518.67)  # ft/s
SUTHERLAND_BETA, SUTHERLAND_CONSTANT = 2.269690e-08, 198.72  # slug/(s ft R^0.5), R (FGAtmosphere)

#: surfaces whose position JSBSim's FCS publishes in rad, deg, norm and magnitude
SURFACES = ("elevator", "left-aileron", "right-aileron", "rudder", "flap", "speedbrake", "spoiler")

_INDEX_ZERO = re.compile(r"\[0\](?=/|$)")


def normalize(name: str) -> str:
    """A property name as JSBSim's property tree compares it: stripped, ``x[0]`` written ``x``."""
    return _INDEX_ZERO.sub("", name.strip())


@dataclass
class Definition:
    """A property that an aircraft file defines: ``build(resolver)`` gives its expression."""

    build: Callable
    node: Node
    what: str
    order: int | None = None  # a flight-control component's place in JSBSim's execution order


class Resolver:
    """Property name -> CasADi expression (JSBSim units), each built once, on demand."""

    def __init__(self, base: dict, constants: dict | None = None):
        self.base = {normalize(k): v for k, v in base.items()}
        self.constants = {normalize(k): float(v) for k, v in (constants or {}).items()}
        self.definitions: dict[str, Definition] = {}
        self.conflicts: dict[str, list[Definition]] = {}
        self.cache: dict[str, object] = {}
        self._active: list = []
        self._reading: list[int | None] = []  # the order of the component being built, innermost last
        self.component_order: list = []  # the flight-control components, in JSBSim's order of execution
        # fcs_dynamics="states" (ocp.jsbsim.fcs_states): the states' values (the model's, or new
        # symbols while the model finds its states), their declarations, rates and steady values
        self.fcs_values: dict | None = None
        self.fcs_declared: dict[str, tuple] = {}
        self.fcs_rates: dict[str, object] = {}
        self.fcs_steady: dict[str, object] = {}
        self.fcs_symbols: dict[str, object] = {}
        self.tables: list = []  # every <table> translated, in order (for the data envelope)

    def define(self, name: str, build: Callable, node: Node, what: str, order: int | None = None):
        """``name`` is written by ``build``; a flight-control component gives its ``order`` of
        execution, which decides what each reader of a property written by several components sees."""
        name = normalize(name)
        definition = Definition(build, node, what, order)
        if name in self.definitions:
            self.conflicts.setdefault(name, [self.definitions[name]]).append(definition)
            return
        self.definitions[name] = definition

    def fcs_state(self, name: str, node: Node, description: str, nominal: float):
        """The value of the flight-control state ``name`` (declared on first use)."""
        self.fcs_declared.setdefault(name, (description, nominal))
        if self.fcs_values is None:
            return self.fcs_symbols.setdefault(name, ca.SX.sym(name))
        if name not in self.fcs_values:
            raise node.error(f"the flight-control state '{name}' was not found when the model was built")
        return self.fcs_values[name]

    @contextlib.contextmanager
    def building(self, order: int | None):
        """Context of the component of ``order`` being built (its reads are in its place in the frame)."""
        self._reading.append(order)
        try:
            yield
        finally:
            self._reading.pop()

    def _writer(self, name: str, node: Node) -> int:
        """Which of the components writing ``name`` a reader sees: in JSBSim's frame, the last one
        executed before the reader; before all of them (or outside the flight controls: forces,
        engines), the last one, as the previous frame left it (the same value in a steady state)."""
        writers = self.conflicts[name]
        if any(d.order is None for d in writers):
            listed = "; ".join(f"{d.what} at {d.node.where()}" for d in writers)
            raise node.error(
                f"property '{name}' is written by several definitions ({listed}) that are not all "
                "flight-control components; which value a reader sees is not defined"
            )
        reader = self._reading[-1] if self._reading else None
        earlier = [k for k, d in enumerate(writers) if reader is not None and d.order < reader]
        return (
            max(earlier, key=lambda k: writers[k].order)
            if earlier
            else max(range(len(writers)), key=lambda k: writers[k].order)
        )

    def defines(self, name: str) -> bool:
        name = normalize(name)
        return name in self.base or name in self.definitions or name in self.constants

    def value(self, text: str, node: Node):
        """A property reference as written in a file (``name`` or ``-name``), or a number."""
        text = text.strip()
        try:
            return float(text)
        except ValueError:
            pass
        if text.startswith("-"):
            return -self.get(text[1:], node)
        return self.get(text, node)

    def get(self, name: str, node: Node):
        name = normalize(name)
        key = name
        if name in self.conflicts and name not in self.base:
            key = (name, self._writer(name, node))
        if key in self.cache:
            return self.cache[key]
        if key in self._active:
            names = [k if isinstance(k, str) else k[0] for k in self._active[self._active.index(key) :]]
            loop = " -> ".join([*names, name])
            raise node.error(f"property '{name}' depends on itself ({loop}); such loops are not supported")
        self._active.append(key)
        try:
            if isinstance(key, tuple):
                result = self.conflicts[name][key[1]].build(self)
            else:
                result = self._build(name, node)
        finally:
            self._active.pop()
        self.cache[key] = result
        return result

    def _build(self, name: str, node: Node):
        if name in self.base and name in self.definitions:
            writers = self.conflicts.get(name, [self.definitions.get(name)])
            listed = "; ".join(f"{d.what} at {d.node.where()}" for d in writers if d is not None)
            raise node.error(
                f"property '{name}' is written by a component ({listed}) and is also an input of the "
                "translated model (the flight state, or a pilot's command that the model's controls set): "
                "it cannot be both; such an aircraft is not translated"
            )
        if name in self.base:
            return self.base[name]
        if name in self.definitions:
            definition = self.definitions[name]
            if definition.order is not None:  # a component: it sets its own place in the frame
                return definition.build(self)
            # a function outside the flight controls (aerodynamics, engines) runs after them: it
            # sees the last writer of a property, whichever component first asked for it
            with self.building(None):
                return definition.build(self)
        surface = _surface_form(name)
        if surface is not None:
            return self._surface(*surface, node)
        if name in self.constants:
            return self.constants[name]
        raise node.error(
            f"property '{name}' is neither derived from the flight state by this translator nor "
            "defined by the aircraft's files (functions, flight-control or system components, "
            "<property> declarations)"
        )

    def _surface(self, surface: str, form: str, node: Node):
        """JSBSim's FCS keeps rad and deg of a surface together (writing one sets the other), the
        magnitude from rad, the normalized position on its own; unwritten positions are 0."""
        rad, deg = f"fcs/{surface}-pos-rad", f"fcs/{surface}-pos-deg"
        if form == "norm":
            return self.constants.get(f"fcs/{surface}-pos-norm", 0.0)
        if form == "mag":
            return ca.fabs(self.get(rad, node))
        if form == "rad" and deg in self.definitions:
            return self.get(deg, node) / RADTODEG
        if form == "deg" and rad in self.definitions:
            return self.get(rad, node) * RADTODEG
        return self.constants.get(f"fcs/{surface}-pos-{form}", 0.0)


def _surface_form(name: str):
    match = re.fullmatch(r"fcs/(mag-)?([a-z-]+)-pos-(rad|deg|norm)", name)
    if not match or match.group(2) not in SURFACES:
        return None
    if match.group(1):
        return (match.group(2), "mag") if match.group(3) == "rad" else None
    return match.group(2), match.group(3)


@dataclass
class AirData:
    """The inputs of :func:`state_properties`, JSBSim units: speeds ft/s, angles rad, rates rad/s,
    altitudes ft, density slug/ft^3, pressure psf, temperature R."""

    vt: object
    alpha: object
    beta: object
    p: object
    q: object
    r: object
    alphadot: object
    betadot: object
    h_sl: object
    h_agl: object
    phi: object
    theta: object
    psi: object
    rho: object
    sound_speed: object
    pressure: object
    temperature: object


def pitot_total_pressure(pressure, mach):
    """FGAuxiliary's pitot total pressure: isentropic below Mach 1, Rayleigh's pitot formula above."""
    gamma = 1.4
    a, b = (gamma - 1) / 2, gamma / (gamma - 1)
    c, d = 2 * b, 1 / (gamma - 1)
    coeff = (0.5 * (gamma + 1)) ** b * ((gamma + 1) / (gamma - 1)) ** d
    subsonic = pressure * (1 + a * mach**2) ** b
    supersonic = pressure * coeff * ca.fmax(mach, 1.0) ** c / ca.fmax(c * mach**2 - 1, 1e-9) ** d
    return ca.if_else(mach < 1, subsonic, supersonic)


def mach_from_impact_pressure(qc, pressure):
    """FGAuxiliary's Mach number from the impact pressure ``qc`` (AFFTC-TIH-99-01, eq. 4.12,
    and above Mach 1 the ten fixed-point steps of eq. 4.17 that JSBSim takes)."""
    gamma = 1.4
    a, b = 2 / (gamma - 1), (gamma - 1) / gamma
    c, d = 2 / b, 1 / (gamma - 1)
    coeff = (0.5 * (gamma + 1)) ** (-0.25 * c) * (0.5 * (gamma + 1) / gamma) ** (-0.5 * d)
    A = qc / pressure + 1
    subsonic = ca.sqrt(a * (A**b - 1.0))
    M = ca.fmax(subsonic, 1.0)
    for _ in range(10):
        M = coeff * ca.sqrt(A * (1 - 1.0 / (c * M * M)) ** d)
    return ca.if_else(subsonic > 1.0, M, subsonic)


def calibrated_airspeed(pressure, mach):
    """FGAuxiliary's calibrated airspeed (ft/s): the sea-level speed of the same impact pressure."""
    qc = pitot_total_pressure(pressure, mach) - pressure
    return STD_SL_SOUND_SPEED * mach_from_impact_pressure(qc, STD_SL_PRESSURE)


def state_properties(s: AirData, metrics: dict, rp_body_ft) -> dict:
    """The state-derived properties JSBSim publishes; ``metrics`` holds ``wingarea`` (ft^2),
    ``wingspan`` and ``chord`` (ft), ``incidence`` (rad) and the ``metrics/...`` properties;
    ``rp_body_ft`` is the aerodynamic reference point from the c.g., body axes, ft."""
    ca_, sa, cb, sb = ca.cos(s.alpha), ca.sin(s.alpha), ca.cos(s.beta), ca.sin(s.beta)
    u, v, w = s.vt * ca_ * cb, s.vt * sb, s.vt * sa * cb
    cphi, sphi, cth, sth = ca.cos(s.phi), ca.sin(s.phi), ca.cos(s.theta), ca.sin(s.theta)
    cpsi, spsi = ca.cos(s.psi), ca.sin(s.psi)
    qbar = 0.5 * s.rho * s.vt**2
    S, b, c = metrics["wingarea"], metrics["wingspan"], metrics["chord"]
    # height of the reference point above the c.g.: minus the down component of the offset
    rx, ry, rz = rp_body_ft
    rp_down = -sth * rx + sphi * cth * ry + cphi * cth * rz
    mach = s.vt / s.sound_speed
    vc = calibrated_airspeed(s.pressure, mach)
    h_dot = u * sth - v * sphi * cth - w * cphi * cth
    ground_speed = ca.sqrt(ca.fmax(s.vt**2 - h_dot**2, 0.0))  # no wind: the airspeed's horizontal part
    viscosity = SUTHERLAND_BETA * s.temperature**1.5 / (SUTHERLAND_CONSTANT + s.temperature)
    out = {
        "velocities/vt-fps": s.vt,
        "velocities/vc-fps": vc,
        "velocities/vc-kts": vc / KTSTOFPS,
        "velocities/vg-fps": ground_speed,
        "aero/Re": s.vt * c / (viscosity / s.rho),
        "velocities/vtrue-kts": s.vt / KTSTOFPS,
        "velocities/mach": mach,
        "velocities/u-aero-fps": u, "velocities/v-aero-fps": v, "velocities/w-aero-fps": w,
        "velocities/u-fps": u, "velocities/v-fps": v, "velocities/w-fps": w,
        "velocities/p-aero-rad_sec": s.p, "velocities/q-aero-rad_sec": s.q, "velocities/r-aero-rad_sec": s.r,
        "velocities/p-rad_sec": s.p, "velocities/q-rad_sec": s.q, "velocities/r-rad_sec": s.r,
        "velocities/ve-fps": ca.sqrt(2 * qbar / STD_SL_DENSITY),
        "velocities/ve-kts": ca.sqrt(2 * qbar / STD_SL_DENSITY) / KTSTOFPS,
        "velocities/h-dot-fps": h_dot,
        # the local (north, east, down) velocity: no wind, so the air velocity turned by the attitude
        "velocities/v-north-fps": u * cth * cpsi + v * (sphi * sth * cpsi - cphi * spsi) + w * (cphi * sth * cpsi + sphi * spsi),
        "velocities/v-east-fps": u * cth * spsi + v * (sphi * sth * spsi + cphi * cpsi) + w * (cphi * sth * spsi - sphi * cpsi),
        "velocities/v-down-fps": -h_dot,
        # FGAuxiliary's flight-path angle, atan2(climb rate, ground speed), with no wind
        "flight-path/gamma-rad": ca.atan2(h_dot, ground_speed),
        "flight-path/gamma-deg": ca.atan2(h_dot, ground_speed) * RADTODEG,
        "aero/alpha-rad": s.alpha, "aero/beta-rad": s.beta,
        "aero/alpha-deg": s.alpha * RADTODEG, "aero/beta-deg": s.beta * RADTODEG,
        "aero/mag-beta-rad": ca.fabs(s.beta), "aero/mag-beta-deg": ca.fabs(s.beta) * RADTODEG,
        "aero/alphadot-rad_sec": s.alphadot, "aero/betadot-rad_sec": s.betadot,
        "aero/alphadot-deg_sec": s.alphadot * RADTODEG, "aero/betadot-deg_sec": s.betadot * RADTODEG,
        "aero/alpha-wing-rad": s.alpha + metrics["incidence"],
        "aero/qbar-psf": qbar,
        "aero/qbarUW-psf": 0.5 * s.rho * (u**2 + w**2),
        "aero/qbarUV-psf": 0.5 * s.rho * (u**2 + v**2),
        "aero/qbar-area": qbar * S,
        "aero/bi2vel": b / (2 * s.vt),
        "aero/ci2vel": c / (2 * s.vt),
        "aero/h_b-cg-ft": s.h_agl / b,
        "aero/h_b-mac-ft": (s.h_agl - rp_down) / b,
        "position/h-sl-ft": s.h_sl, "position/h-agl-ft": s.h_agl,
        "attitude/phi-rad": s.phi, "attitude/theta-rad": s.theta, "attitude/psi-rad": s.psi,
        "attitude/roll-rad": s.phi, "attitude/pitch-rad": s.theta, "attitude/heading-true-rad": s.psi,
        "attitude/phi-deg": s.phi * RADTODEG, "attitude/theta-deg": s.theta * RADTODEG,
        "attitude/psi-deg": s.psi * RADTODEG,
        "atmosphere/rho-slugs_ft3": s.rho, "atmosphere/a-fps": s.sound_speed,
        "atmosphere/P-psf": s.pressure, "atmosphere/T-R": s.temperature,
        # the standard atmosphere: density and pressure altitude are the (geometric) altitude
        "atmosphere/density-altitude": s.h_sl, "atmosphere/pressure-altitude": s.h_sl,
        "atmosphere/rho-sl-slugs_ft3": STD_SL_DENSITY, "atmosphere/sigma": s.rho / STD_SL_DENSITY,
    }  # fmt: skip
    out.update(metrics["properties"])
    return out
