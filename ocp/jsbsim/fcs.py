"""Flight-control and system components (``<flight_control>``, ``<autopilot>``, ``<system>``) as
property definitions, following JSBSim's FGFCSComponent and its subclasses.

Static components are exact: ``summer``, ``pure_gain``, ``scheduled_gain``, ``aerosurface_scale``,
``switch``, ``fcs_function``, ``deadband``, each with ``clipto``. A component's value is written to
``fcs/<name>`` (its name lower-cased, spaces as '-', unless the name is a property path) and to every
``<output>``.

Dynamic components enter at their steady state for a constant input (``fcs_dynamics="steady"``,
the default), which is also what JSBSim computes on its first frame: ``actuator`` (lag, rate limit
and hysteresis have no effect; deadband, bias and clipto apply), ``kinematic`` (the commanded
detent position), ``lag_filter`` (gain 1), ``lead_lag_filter`` (C2/C4), ``second_order_filter``
(C3/C6), ``washout_filter`` (0), ``sensor`` without noise, drift or quantization (input plus bias).
An ``integrator`` or ``pid`` integrates only while its ``trigger`` is zero (JSBSim's anti-windup):
with the trigger nonzero, or nothing to integrate, its integral stays at its reset value 0 and the
proportional path remains; while it integrates a nonzero input it has no steady state (a
ModelError, or NaN where a state-dependent trigger lets it integrate). With ``fcs_dynamics="error"`` every
dynamic component that the forces need is a ModelError. Components of other types are a ModelError
when (and only when) the forces depend on them; each error names the element, file and line.
"""

from __future__ import annotations

import math

import casadi as ca

from ocp.jsbsim.fcs_inputs import component_property, inputs, one_input, parameter
from ocp.jsbsim.files import Node
from ocp.jsbsim.functions import constant, if_else, translate
from ocp.jsbsim.properties import Resolver, normalize
from ocp.jsbsim.tables import Table

STATIC = ("summer", "pure_gain", "scheduled_gain", "aerosurface_scale", "switch", "fcs_function", "deadband")
STEADY = ("actuator", "kinematic", "lag_filter", "lead_lag_filter", "second_order_filter", "washout_filter",
          "sensor", "integrator", "pid")  # fmt: skip
OTHER = ("accelerometer", "gyro", "magnetometer", "waypoint_heading", "waypoint_distance", "angle",
         "distributor", "linear_actuator")  # fmt: skip
_COMPONENT_CHILDREN_IGNORED = ("description",)


def _clip(node: Node, resolver: Resolver, x):
    clip = node.find("clipto")
    if clip is None:
        return x
    lo, hi = clip.find("min"), clip.find("max")
    if lo is None or hi is None:
        return x  # JSBSim ignores an incomplete <clipto>
    if clip.attrib.get("type") == "cyclic":
        raise clip.error("cyclic clipping is not supported")
    return ca.fmin(ca.fmax(x, parameter(lo, resolver, 0.0)), parameter(hi, resolver, 0.0))


def _condition(node: Node, resolver: Resolver):
    """A <test> (or nested condition) as 1/0: data lines 'prop OP value', logic AND (default) or OR."""
    logic = node.attrib.get("logic", "AND")
    if logic not in ("AND", "OR"):
        raise node.error(f"unknown logic '{logic}' (AND or OR)")
    terms = [_comparison(line, node, resolver) for line in node.lines()]
    terms += [_condition(child, resolver) for child in node.children if child.tag == node.tag]
    if not terms:
        raise node.error("empty condition")
    out = None
    for t in terms:
        c = constant(t)
        if c is not None:
            if logic == "AND" and c == 0.0:
                return 0.0
            if logic == "OR" and c != 0.0:
                return 1.0
            continue
        out = t if out is None else (ca.fmin(out, t) if logic == "AND" else ca.fmax(out, t))
    if out is None:
        return 1.0 if logic == "AND" else 0.0
    return out


_OPS = {"==": "eq", "eq": "eq", "!=": "ne", "ne": "ne", ">": "gt", "gt": "gt", ">=": "ge", "ge": "ge",
        "<": "lt", "lt": "lt", "<=": "le", "le": "le"}  # fmt: skip


def _comparison(line: str, node: Node, resolver: Resolver):
    parts = line.split()
    if len(parts) != 3 or parts[1].lower() not in _OPS:
        raise node.error(f"a condition reads 'property OP value', not '{line}'")
    a, b = resolver.value(parts[0], node), resolver.value(parts[2], node)
    op = _OPS[parts[1].lower()]
    ca_, cb_ = constant(a), constant(b)
    if ca_ is not None and cb_ is not None:
        return float({"eq": ca_ == cb_, "ne": ca_ != cb_, "gt": ca_ > cb_, "ge": ca_ >= cb_,
                      "lt": ca_ < cb_, "le": ca_ <= cb_}[op])  # fmt: skip
    expr = {"eq": a == b, "ne": a != b, "gt": a > b, "ge": a >= b, "lt": a < b, "le": a <= b}[op]
    return ca.if_else(expr, 1.0, 0.0)


def _switch(node: Node, resolver: Resolver):
    default = 0.0
    default_node = node.find("default")
    tests = []
    for child in node.children:
        if child.tag == "test":
            tests.append(child)
        elif child.tag not in ("default", "clipto", "output", "description", "delay"):
            raise child.error("unknown element of a <switch>")
    if default_node is not None:
        default = lambda: resolver.value(default_node.attrib.get("value", "0"), default_node)  # noqa: E731
    else:
        default = lambda: 0.0  # noqa: E731

    def chain(i):
        if i == len(tests):
            return default()
        test = tests[i]
        return if_else(
            _condition(test, resolver),
            lambda: resolver.value(test.attrib.get("value", "0"), test),
            lambda: chain(i + 1),
        )

    return chain(0)


def _aerosurface_scale(node: Node, resolver: Resolver):
    x = one_input(node, resolver)
    domain, rng = node.find("domain"), node.find("range")
    if rng is None or rng.find("min") is None or rng.find("max") is None:
        raise node.error("an aerosurface_scale needs <range> with <min> and <max>")
    in_min, in_max = -1.0, 1.0
    if domain is not None and domain.find("min") is not None and domain.find("max") is not None:
        in_min, in_max = domain.find("min").number(), domain.find("max").number()
    out_min, out_max = rng.find("min").number(), rng.find("max").number()
    zero = node.find("zero_centered")
    zero_centered = zero is None or zero.text.strip() not in ("0", "false")
    if zero_centered:
        # JSBSim: 0 at 0, else scaled by the side's ratio; written so that the derivative at 0 is
        # the positive side's (not the zero of a separate x == 0 branch)
        pos = x / in_max * out_max if in_max != 0 else 0.0 * x
        neg = x / in_min * out_min if in_min != 0 else 0.0 * x
        y = ca.if_else(x >= 0, pos, neg)
    else:
        y = out_min + (x - in_min) / (in_max - in_min) * (out_max - out_min)
    return y * parameter(node.find("gain"), resolver, 1.0)


def _static(node: Node, resolver: Resolver):
    tag = node.tag
    if tag == "summer":
        total = sum(inputs(node, resolver), 0.0)
        bias = node.find("bias")
        return total + (bias.number() if bias is not None else 0.0)
    if tag == "pure_gain":
        return parameter(node.find("gain"), resolver, 1.0) * one_input(node, resolver)
    if tag == "scheduled_gain":
        table = Table(node.require("table")).expression(lambda text, n: resolver.value(text, n))
        return parameter(node.find("gain"), resolver, 1.0) * table * one_input(node, resolver)
    if tag == "aerosurface_scale":
        return _aerosurface_scale(node, resolver)
    if tag == "switch":
        return _switch(node, resolver)
    if tag == "fcs_function":
        return translate(node.require("function"), resolver)
    if tag == "deadband":
        x = one_input(node, resolver)
        half = 0.5 * parameter(node.find("width"), resolver, 0.0)
        y = ca.if_else(x < -half, x + half, ca.if_else(x > half, x - half, 0.0))
        return y * parameter(node.find("gain"), resolver, 1.0)
    raise node.error("internal: not a static component")


def _filter_constant(node: Node, resolver: Resolver, name: str, default: float):
    return parameter(node.find(name), resolver, default)


def _steady(node: Node, resolver: Resolver, mode: str):
    tag = node.tag
    if mode == "states":
        from ocp.jsbsim import fcs_states

        if tag in fcs_states.DYNAMIC:
            return fcs_states.translate(node, resolver)
    elif mode != "steady":
        raise node.error(
            f"the dynamic component <{tag}> is not translated (fcs_dynamics='error'); with "
            "fcs_dynamics='steady' it enters at its steady state, with 'states' as states"
        )
    if tag == "actuator":
        x = one_input(node, resolver)
        width = parameter(node.find("deadband_width"), resolver, 0.0)
        if constant(width) != 0.0:
            half = 0.5 * width
            x = ca.if_else(x < -half, x + half, ca.if_else(x > half, x - half, 0.0))
        return x + parameter(node.find("bias"), resolver, 0.0)
    if tag == "kinematic":
        detents = [s.require("position").number() for s in node.require("traverse").findall("setting")]
        if len(detents) < 2:
            raise node.error("a kinematic component needs at least two <setting> elements")
        x = one_input(node, resolver)
        if node.find("noscale") is None:
            x = x * detents[-1]
        return ca.fmin(ca.fmax(x, detents[0]), detents[-1])
    if tag == "lag_filter":
        return one_input(node, resolver)
    if tag == "washout_filter":
        return 0.0 * one_input(node, resolver)
    if tag == "lead_lag_filter":
        c2, c4 = (_filter_constant(node, resolver, k, 0.0) for k in ("c2", "c4"))
        return c2 / c4 * one_input(node, resolver)
    if tag == "second_order_filter":
        c3, c6 = (_filter_constant(node, resolver, k, 0.0) for k in ("c3", "c6"))
        return c3 / c6 * one_input(node, resolver)
    if tag == "sensor":
        for unsupported in ("noise", "drift_rate", "quantization", "gain"):
            if node.find(unsupported) is not None:
                raise node.find(unsupported).error(f"sensor <{unsupported}> is not supported")
        return one_input(node, resolver) + parameter(node.find("bias"), resolver, 0.0)
    return _pid_steady(node, resolver)


def _pid_steady(node: Node, resolver: Resolver):
    """A ``pid`` (or an ``integrator``, JSBSim's pid with ki = c1) for a constant input, from a
    reset (``run_ic``: the integral 0). JSBSim integrates only while the ``trigger`` property is
    zero; otherwise the integral holds its value, 0, and the output is the proportional path (the
    derivative of a constant input is 0, or ``pvdot`` where given). While it integrates a nonzero
    input there is no steady state: a ModelError when that is so everywhere, NaN (the state
    derivative then says so) where a state-dependent trigger lets it integrate."""
    tag = node.tag
    x = one_input(node, resolver)
    ki = parameter(node.find("c1" if tag == "integrator" else "ki"), resolver, 0.0)
    kp = 0.0 if tag == "integrator" else parameter(node.find("kp"), resolver, 0.0)
    kd = 0.0 if tag == "integrator" else parameter(node.find("kd"), resolver, 0.0)
    pvdot = node.find("pvdot")
    rate = resolver.value(pvdot.text, pvdot) if pvdot is not None else 0.0
    standard = node.attrib.get("type") == "standard"
    frozen = kp * (x + kd * rate) if standard else kp * x + kd * rate
    if constant(ki) == 0.0 or constant(x) == 0.0:
        return frozen  # nothing is integrated (the trigger is not read: it may read the output)
    trigger_node = node.find("trigger")
    trigger = resolver.value(trigger_node.text, trigger_node) if trigger_node is not None else 0.0
    held = constant(trigger)
    if held is not None and abs(held) >= 1e-6:
        return frozen  # the integral is held at 0
    if held is not None:
        raise node.error(
            f"<{tag}> integrates its input, which is not zero here: it has no steady state; "
            "disengage the loop (set the property that switches it off) or remove the component"
        )
    integrating = ca.fabs(trigger) < 1e-6
    return ca.if_else(ca.logic_and(integrating, ki * x != 0), math.nan, frozen)


def _builder(node: Node, mode: str):
    def build(resolver: Resolver):
        if node.tag in STATIC:
            y = _static(node, resolver)
        elif node.tag in STEADY:
            y = _steady(node, resolver, mode)
        else:
            raise node.error(f"the component <{node.tag}> is not supported by the translator")
        y = _clip(node, resolver, y)
        c = constant(y)
        return c if c is not None else y

    return build


def register_system(node: Node, resolver: Resolver, mode: str):
    """Register the properties that a ``<flight_control>``, ``<autopilot>`` or ``<system>`` writes:
    ``<property value=...>`` constants and every component's outputs."""
    for child in node.children:
        if child.tag == "property":
            resolver.constants[normalize(child.text)] = float(child.attrib.get("value", 0.0))
        elif child.tag == "channel":
            for comp in child.children:
                if comp.tag in ("description", "property"):
                    if comp.tag == "property":
                        resolver.constants[normalize(comp.text)] = float(comp.attrib.get("value", 0.0))
                    continue
                _register_component(comp, resolver, mode)
        elif child.tag in STATIC + STEADY + OTHER:
            _register_component(child, resolver, mode)


def _register_component(comp: Node, resolver: Resolver, mode: str):
    name = comp.attrib.get("name")
    targets = [component_property(name)] if name else []
    targets += [normalize(out.text) for out in comp.findall("output")]
    build = _builder(comp, mode)
    cache = {}
    order = len(resolver.component_order)  # JSBSim runs the components in the order they load
    resolver.component_order.append(comp)

    def shared(resolver, build=build):  # one translation for all the component's outputs
        if "value" not in cache:
            with resolver.building(order):
                cache["value"] = build(resolver)
        return cache["value"]

    for target in dict.fromkeys(targets):
        resolver.define(target, shared, comp, f"<{comp.tag} name='{name}'>", order)
