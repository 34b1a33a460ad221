"""The ``<aerodynamics>`` section: force and moment functions summed per axis, turned into body axes
and carried from the aerodynamic reference point to the c.g. (FGAerodynamics).

Force axes: ``DRAG SIDE LIFT`` (wind axes; drag and lift positive aft and up), ``X Y Z`` (body, or
stability axes with ``frame="STABILITY"``), ``AXIAL SIDE NORMAL`` (body, axial positive aft, normal
positive up). Moment axes: ``ROLL PITCH YAW`` about body axes (or ``frame="STABILITY"``/``"WIND"``),
about the AERORP; a function with ``apply_at_cg="true"`` acts at the c.g. The moments about the c.g.
are M = M_rp + r x F with r the AERORP from the c.g. (body axes, ft). Everything in lbf and lbf ft.

``aero/cl-squared`` is the square of the lift coefficient of the same state and ``forces/load-factor``
the lift over the weight (FGAuxiliary's, ``lift / (mass g0)``; JSBSim uses the previous time step's
lift for both, equal to it at steady state); ``aero/stall-hyst-norm`` is 1 above the hysteresis
limit's maximum and 0 below it (the unstalled branch between the limits, as when alpha increases
from the attached flow); ``aero_ref_pt_shift_x`` is supported.
"""

from __future__ import annotations

import casadi as ca

from ocp.jsbsim.files import Node
from ocp.jsbsim.functions import translate
from ocp.jsbsim.properties import Resolver
from ocp.jsbsim.units import value

FORCE_AXES = {"DRAG": 0, "SIDE": 1, "LIFT": 2, "X": 0, "Y": 1, "Z": 2, "AXIAL": 0, "NORMAL": 2}
MOMENT_AXES = {"ROLL": 0, "PITCH": 1, "YAW": 2}
_SKIP = ("description", "alphalimits", "hysteresis_limits", "property", "documentation")


def wind_to_body(alpha, beta):
    ca_, sa, cb, sb = ca.cos(alpha), ca.sin(alpha), ca.cos(beta), ca.sin(beta)
    return ca.blockcat([[ca_ * cb, -ca_ * sb, -sa], [sb, cb, 0], [sa * cb, -sa * sb, ca_]])


def stability_to_body(alpha):
    ca_, sa = ca.cos(alpha), ca.sin(alpha)
    return ca.blockcat([[ca_, 0, -sa], [0, 1, 0], [sa, 0, ca_]])


CL_SQUARED_NOW = "ocp/cl-squared-now"
"""The current state's lift coefficient squared (the target of the ``aero/cl-squared`` lag state)."""
LOAD_FACTOR_NOW = "ocp/load-factor-now"
"""The current state's lift over the weight (the target of the ``forces/load-factor`` lag state)."""
#: the properties of the previous frame's lift -> the current state's value (their lag states' target)
LIFT_LAGGED = {"aero/cl-squared": CL_SQUARED_NOW, "forces/load-factor": LOAD_FACTOR_NOW}


class Aerodynamics:
    """The aerodynamic functions of one aircraft, registered as properties of ``resolver``."""

    def __init__(self, node: Node, resolver: Resolver, chord_ft: float):
        self.node = node
        self.resolver = resolver
        self.chord = chord_ft
        self.force_terms: list[list] = [[], [], []]  # (property name, at_cg)
        self.moment_terms: list[list] = [[], [], []]
        self.force_frame = None
        self.moment_frame = None
        self.shift = None
        for child in node.children:
            if child.tag == "function":
                self._define(child, None)
            elif child.tag == "axis":
                self._axis(child)
            elif child.tag == "aero_ref_pt_shift_x":
                self.shift = child.require("function")
            elif child.tag not in _SKIP:
                raise child.error("this element of <aerodynamics> is not supported by the translator")
        self.force_frame = self.force_frame or "WIND"
        self.moment_frame = self.moment_frame or "BODY"
        self._hysteresis()
        # the lift coefficient squared and the load factor of this state; JSBSim's are the previous
        # frame's, which the model makes lag states when the lift depends on alpha-dot
        builds = {"aero/cl-squared": self._cl_squared, "forces/load-factor": self._load_factor}
        for prop, now in LIFT_LAGGED.items():
            resolver.define(now, builds[prop], node, "the lift of the same state")
            if prop not in resolver.base:
                resolver.define(prop, builds[prop], node, "the lift of the same state")

    def _define(self, fn: Node, axis: str | None) -> str:
        name = fn.attrib.get("name") or f"aero/{axis or 'function'}@{fn.file}:{fn.line}"
        self.resolver.define(name, lambda r, fn=fn: translate(fn, r), fn, f"<function> at {fn.where()}")
        return name

    def _frame(self, kind: str, frame: str, node: Node):
        current = getattr(self, kind)
        if current is not None and current != frame:
            raise node.error(f"mixed aerodynamic axis systems ({current} and {frame}) are not supported")
        setattr(self, kind, frame)

    def _axis(self, axis: Node):
        name = axis.attrib.get("name", "")
        frame = axis.attrib.get("frame", "")
        if name in ("X", "Y", "Z"):
            frames = {"": "BODY", "BODY": "BODY", "STABILITY": "STABILITY"}
            if frame not in frames:
                raise axis.error(f"unknown force axis frame '{frame}' (BODY or STABILITY)")
            self._frame("force_frame", frames[frame], axis)
        elif name in ("LIFT", "DRAG"):
            self._frame("force_frame", "WIND", axis)
        elif name in ("AXIAL", "NORMAL"):
            self._frame("force_frame", "BODY_AXIAL", axis)
        elif name in MOMENT_AXES:
            if frame not in ("", "BODY", "STABILITY", "WIND"):
                raise axis.error(f"unknown moment axis frame '{frame}' (BODY, STABILITY or WIND)")
            self._frame("moment_frame", frame or "BODY", axis)
        elif name != "SIDE":
            raise axis.error(f"unknown axis '{name}'")
        for fn in axis.children:
            if fn.tag in ("description", "documentation"):
                continue
            if fn.tag != "function":
                raise fn.error(f"an <axis> holds <function> elements, not <{fn.tag}>")
            prop = self._define(fn, name)
            at_cg = fn.attrib.get("apply_at_cg") == "true"
            if name in MOMENT_AXES:
                if at_cg:
                    raise fn.error("apply_at_cg is for force functions")
                self.moment_terms[MOMENT_AXES[name]].append(prop)
            else:
                self.force_terms[FORCE_AXES[name]].append((prop, at_cg))

    def _hysteresis(self):
        limits = self.node.find("hysteresis_limits")
        if limits is None:
            self.resolver.constants.setdefault("aero/stall-hyst-norm", 0.0)
            return
        unit = limits.attrib.get("unit", "RAD")
        hi = limits.require("max")
        hi = value(type(hi)(hi.tag, {"unit": unit}, hi.file, hi.line, text=hi.text), "RAD")
        self.resolver.define(
            "aero/stall-hyst-norm",
            lambda r: ca.if_else(r.get("aero/alpha-rad", limits) > hi, 1.0, 0.0),
            limits,
            "<hysteresis_limits>",
        )

    def _native(self, at_cg: bool):
        out = []
        for terms in self.force_terms:
            total = 0.0
            for prop, flag in terms:
                if flag == at_cg:
                    total = total + self.resolver.get(prop, self.node)
            out.append(total)
        return ca.vertcat(*out)

    def _to_body(self, native):
        r = self.resolver
        alpha, beta = r.get("aero/alpha-rad", self.node), r.get("aero/beta-rad", self.node)
        if self.force_frame == "BODY":
            return native
        flip = ca.vertcat(-native[0], native[1], -native[2])
        if self.force_frame == "BODY_AXIAL":
            return flip
        if self.force_frame == "STABILITY":
            return ca.mtimes(stability_to_body(alpha), flip)
        return ca.mtimes(wind_to_body(alpha, beta), flip)

    def forces_and_moments(self, rp_body_ft):
        """Body-axis force (lbf) and moment about the c.g. (lbf ft); ``rp_body_ft`` is the AERORP
        from the c.g. in body axes (ft)."""
        r = self.resolver
        force = self._to_body(self._native(False))
        force_cg = self._to_body(self._native(True))
        moment_native = ca.vertcat(
            *[sum((r.get(p, self.node) for p in terms), 0.0) for terms in self.moment_terms]
        )
        alpha, beta = r.get("aero/alpha-rad", self.node), r.get("aero/beta-rad", self.node)
        if self.moment_frame == "STABILITY":
            moment_native = ca.mtimes(stability_to_body(alpha), moment_native)
        elif self.moment_frame == "WIND":
            moment_native = ca.mtimes(wind_to_body(alpha, beta), moment_native)
        arm = ca.vertcat(*rp_body_ft)
        if self.shift is not None:  # shift aft along the structural x axis, in chords
            arm = arm - ca.vertcat(translate(self.shift, r) * self.chord, 0, 0)
        moment = moment_native + ca.cross(arm, force)
        return force + force_cg, moment

    def _cl_squared(self, r: Resolver):
        return (self._lift(r) / r.get("aero/qbar-area", self.node)) ** 2

    def _load_factor(self, r: Resolver):
        return self._lift(r) / r.get("inertia/weight-lbs", self.node)

    def _lift(self, r: Resolver):
        """The aerodynamic lift (lbf, wind axes, positive up)."""
        if self.force_frame == "WIND":  # the lift is the LIFT axis itself
            lift = sum((r.get(p, self.node) for p, _ in self.force_terms[2]), 0.0)
        else:
            force = self._to_body(self._native(False)) + self._to_body(self._native(True))
            alpha, beta = r.get("aero/alpha-rad", self.node), r.get("aero/beta-rad", self.node)
            lift = -ca.mtimes(wind_to_body(alpha, beta).T, force)[2]
        return lift
