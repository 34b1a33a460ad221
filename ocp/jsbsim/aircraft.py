"""One JSBSim aircraft read from its files: metrics, mass balance, systems, flight controls,
aerodynamics, thruster locations and engines; :meth:`JSBSimData.forces` builds the aerodynamic force and
moment for a flight state, in JSBSim units, from symbols or numbers."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from ocp.jsbsim.aero import Aerodynamics
from ocp.jsbsim.fcs import register_system
from ocp.jsbsim.files import AircraftFiles, Node, load_section, locate_aircraft, parse
from ocp.jsbsim.mass import MassBalance, Metrics, read_mass_balance, read_metrics, structural_to_body
from ocp.jsbsim.properties import AirData, Resolver, normalize, state_properties
from ocp.jsbsim.propulsion import Propulsion
from ocp.jsbsim.units import triplet, value

#: ocp control name -> (JSBSim property, lower, upper, default, description)
COMMANDS = {
    "elevator": ("fcs/elevator-cmd-norm", -1.0, 1.0, 0.0, "elevator command, -1..1 (positive: trailing edge down)"),
    "aileron": ("fcs/aileron-cmd-norm", -1.0, 1.0, 0.0, "aileron command, -1..1 (positive: roll right)"),
    "rudder": ("fcs/rudder-cmd-norm", -1.0, 1.0, 0.0, "rudder command, -1..1 (positive: trailing edge left)"),
    "flaps": ("fcs/flap-cmd-norm", 0.0, 1.0, 0.0, "flap command, 0..1"),
    "speedbrake": ("fcs/speedbrake-cmd-norm", 0.0, 1.0, 0.0, "speed-brake command, 0..1"),
    "spoiler": ("fcs/spoiler-cmd-norm", 0.0, 1.0, 0.0, "spoiler command, 0..1"),
    "gear": ("gear/gear-cmd-norm", 0.0, 1.0, 0.0, "landing-gear command, 0 up .. 1 down"),
}  # fmt: skip

#: FGFCS command properties that no control sets: JSBSim's defaults (trim commands 0, gear down)
FCS_DEFAULTS = {
    **{COMMANDS[k][0]: 0.0 for k in COMMANDS},
    "gear/gear-cmd-norm": 1.0,
    "fcs/pitch-trim-cmd-norm": 0.0, "fcs/roll-trim-cmd-norm": 0.0, "fcs/yaw-trim-cmd-norm": 0.0,
    "fcs/left-brake-cmd-norm": 0.0, "fcs/right-brake-cmd-norm": 0.0, "fcs/center-brake-cmd-norm": 0.0,
    "gear/tailhook-pos-norm": 0.0, "fcs/wing-fold-pos-norm": 0.0,
}  # fmt: skip

#: the sections of an aircraft file and what this translator does with them
_SECTIONS_USED = ("metrics", "mass_balance", "aerodynamics", "flight_control", "autopilot", "system",
                  "propulsion")  # fmt: skip
_SECTIONS_OUT_OF_SCOPE = ("fileheader", "ground_reactions", "output", "input", "external_reactions",
                          "buoyant_forces", "child")  # fmt: skip


@dataclass
class Thruster:
    location_in: tuple  # structural frame, in
    direction: np.ndarray  # unit vector, body axes
    node: Node


def _thruster(engine: Node) -> Thruster:
    thruster = engine.find("thruster")
    if thruster is None:
        raise engine.error("an <engine> without a <thruster>")
    location = triplet(thruster.require("location"), "IN")
    orient = thruster.find("orient")
    pitch = yaw = 0.0
    if orient is not None:
        unit = orient.attrib.get("unit", "RAD")
        angles = []
        for axis in ("pitch", "yaw"):
            el = orient.find(axis)
            angles.append(
                0.0
                if el is None
                else value(Node(el.tag, {"unit": unit}, el.file, el.line, text=el.text), "RAD")
            )
        pitch, yaw = angles
    direction = np.array([math.cos(pitch) * math.cos(yaw), math.cos(pitch) * math.sin(yaw), -math.sin(pitch)])
    return Thruster(location, direction, thruster)


class JSBSimData:
    """Everything read from one aircraft's files (JSBSim units)."""

    def __init__(self, aircraft: str | os.PathLike, jsbsim_root=None, fcs_dynamics: str = "steady",
                 propulsion: str = "engines", engine_controls: str = "ganged"):  # fmt: skip
        self.files: AircraftFiles = locate_aircraft(aircraft, jsbsim_root)
        self.fcs_dynamics = fcs_dynamics
        doc = parse(self.files.xml)
        if doc.tag != "fdm_config":
            raise doc.error("a JSBSim aircraft file has the root element <fdm_config>")
        self.document = doc
        self.title = doc.attrib.get("name", self.files.xml.stem)
        self.sections: dict[str, list[Node]] = {}
        for child in doc.children:
            if child.tag not in _SECTIONS_USED + _SECTIONS_OUT_OF_SCOPE:
                raise child.error("this section of an aircraft file is not supported by the translator")
            self.sections.setdefault(child.tag, []).append(child)
        self.metrics: Metrics = read_metrics(self._one("metrics"))
        self.propulsion = self._optional("propulsion")
        self.mass: MassBalance = read_mass_balance(self._one("mass_balance"), self.propulsion)
        self.thrusters = [_thruster(e) for e in self.propulsion.findall("engine")] if self.propulsion else []
        # the engines themselves (propulsion="engines"), or a thrust control (propulsion="thrust")
        self.engines = None
        if propulsion == "engines" and self.thrusters:
            self.engines = Propulsion(self.propulsion, self.files, engine_controls)
        self.aero_node = self._one("aerodynamics")
        # in flight no contact touches the ground (ground reactions are out of scope)
        contacts = self._optional("ground_reactions")
        count = len(contacts.findall("contact")) if contacts is not None else 0
        self.airborne = {"gear/wow": 0.0, **{f"gear/unit[{i}]/WOW": 0.0 for i in range(count)}}
        self.systems = []
        for tag in ("system", "autopilot", "flight_control"):  # JSBSim's loading order
            for node in self.sections.get(tag, []):
                self.systems.append(load_section(node, self.files, "system"))

    def _one(self, tag: str) -> Node:
        nodes = self.sections.get(tag, [])
        if len(nodes) != 1:
            raise self.document.error(f"expected one <{tag}> section, found {len(nodes)}")
        return load_section(nodes[0], self.files)

    def _optional(self, tag: str) -> Node | None:
        nodes = self.sections.get(tag, [])
        return load_section(nodes[0], self.files) if nodes else None

    def resolver(self, air: AirData, commands: dict, cg_in, overrides: dict | None = None,
                 fcs_values: dict | None = None) -> Resolver:  # fmt: skip
        """A property resolver for one flight state; ``commands`` maps JSBSim command properties to
        values, ``cg_in`` is the c.g. (structural frame, in), ``overrides`` replaces properties,
        ``fcs_values`` gives the flight-control states (``fcs_dynamics="states"``)."""
        rp = self.rp_body_ft(cg_in)
        base = state_properties(air, self.metrics.as_dict(), rp)
        base.update({
            "inertia/weight-lbs": self.mass.weight, "inertia/mass-slugs": self.mass.mass,
            "inertia/cg-x-in": cg_in[0], "inertia/cg-y-in": cg_in[1], "inertia/cg-z-in": cg_in[2],
        })  # fmt: skip
        base.update(commands)
        base.update(overrides or {})
        resolver = Resolver(base, {**FCS_DEFAULTS, **self.airborne})
        resolver.fcs_values = fcs_values
        for system in self.systems:
            register_system(system, resolver, self.fcs_dynamics)
        for section in (self.aero_node, self.propulsion):  # their <property> declarations, as JSBSim's
            for declared in section.findall("property") if section is not None else []:  # models load them
                name = normalize(declared.text)
                resolver.constants.setdefault(name, float(declared.attrib.get("value", 0.0)))
        if self.engines is not None:
            self.engines.register(resolver)
        if "gear/gear-pos-norm" not in resolver.definitions and "gear/gear-pos-norm" not in base:
            # a gear without a retraction system sits where it is commanded
            resolver.define("gear/gear-pos-norm", lambda r: r.get("gear/gear-cmd-norm", self.document),
                            self.document, "the gear command")  # fmt: skip
        self.aero = Aerodynamics(self.aero_node, resolver, self.metrics.chord)
        return resolver

    def rp_body_ft(self, cg_in):
        """The aerodynamic reference point from the c.g., body axes, ft (symbols allowed)."""
        rp = self.metrics.aerorp
        return [(cg_in[0] - rp[0]) / 12.0, (rp[1] - cg_in[1]) / 12.0, (cg_in[2] - rp[2]) / 12.0]

    def forces(self, air: AirData, commands: dict, cg_in, overrides: dict | None = None,
               fcs_values: dict | None = None):  # fmt: skip
        """(aerodynamic force lbf, moment about the c.g. lbf ft, resolver), body axes."""
        resolver = self.resolver(air, commands, cg_in, overrides, fcs_values)
        force, moment = self.aero.forces_and_moments(self.rp_body_ft(cg_in))
        return force, moment, resolver

    def thruster_arms_ft(self, cg_in) -> list:
        return [structural_to_body(t.location_in, cg_in) for t in self.thrusters]
