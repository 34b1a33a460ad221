"""Dynamic flight-control components as states (``fcs_dynamics="states"``).

Each dynamic component the forces reach becomes one or two states of the model, named after the
component (``fcs/elevator-actuator`` -> ``fcs_elevator_actuator``), with the continuous-time law
whose Tustin discretization JSBSim runs (FGFilter, FGPID, FGActuator, FGKinemat):

* ``lag_filter`` C1/(s + C1): ``y' = C1 (x - y)``;
* ``lead_lag_filter`` (C1 s + C2)/(C3 s + C4): ``y = C1/C3 x + w``, ``w' = (C2/C3 - C1 C4/C3^2) x - C4/C3 w``;
* ``washout_filter`` s/(s + C1): ``y = x - w``, ``w' = C1 (x - w)``;
* ``second_order_filter`` (C1 s^2 + C2 s + C3)/(C4 s^2 + C5 s + C6), in controllable canonical
  form (two states);
* ``integrator`` C1/s and the integral of a ``pid``: ``z' = ki x``; with a nonzero constant
  ``trigger`` (JSBSim's anti-windup hold) the integral stays 0 and has no state, and a trigger that
  depends on the flight state is a ModelError (where it holds, every integral is an equilibrium:
  a trim could not tell which one); the pid's output ``kp x + z`` (``type="standard"``:
  ``kp (x + z)``), plus ``kd`` times the ``pvdot`` property or else the input's derivative, which
  JSBSim takes as the difference over one frame: ``(x - x_1) / dt`` with ``x_1`` the input
  lagged by one frame (a second state, ``x_1' = (x - x_1) / dt``, dt = 1/120 s);
* ``actuator`` as FGActuator runs it: with ``lag`` a first-order lag of the input,
  ``l' = lag (x - l)``; with a ``rate_limit`` (both ways, or ``sense="incr"``/``"decr"``) a second
  state that follows the lag's output (or the input) within a frame but at most at the limit,
  ``y' = sat((l - y) / dt)``, ``sat`` a smooth saturation ``v / (1 + (v/r)^8)^(1/8)``, dt = 1/120
  s; deadband and bias apply to the output; a perfect actuator has no state;
  hysteresis, failures and delay are a ModelError;
* ``kinematic``: the position moves towards the commanded detent at the rate of the segment it is
  in (the distance between detents over its ``time``), smoothed the same way: ``y' = sat((target -
  y) / dt)`` limited to that rate.

A state's derivative is its rate; its steady value for a constant input (the trim's guess) is
that of ``fcs_dynamics="steady"``. The saturated rates are smoothed so that the model stays
differentiable for Newton, IPOPT and collocation; away from the limit's knee the rate is JSBSim's.
Checked against JSBSim's own step responses (``tests/test_jsbsim_fcs_states.py``): the linear
components to JSBSim's discretization error (it shrinks with JSBSim's time step), the rate-limited
ones to the smoothing (about 0.3 % of the step).
"""

from __future__ import annotations

import re

import casadi as ca

from ocp.jsbsim.fcs_inputs import component_property, one_input, parameter
from ocp.jsbsim.files import Node
from ocp.jsbsim.functions import constant
from ocp.jsbsim.properties import Resolver

DYNAMIC = ("lag_filter", "lead_lag_filter", "washout_filter", "second_order_filter", "integrator", "pid",
           "actuator", "kinematic")  # fmt: skip
SHARPNESS = 8  # of the smoothed rate limit of an actuator
FRAME_S = 1.0 / 120.0  # JSBSim's default time step (a pid's derivative differences over one)


def state_name(node: Node, k: int = 0) -> str:
    """The state of a component (``k``: its second state)."""
    prop = component_property(node.attrib.get("name", node.tag))
    base = "fcs_" + re.sub(r"[^0-9a-zA-Z]+", "_", prop.removeprefix("fcs/")).strip("_").lower()
    return base if k == 0 else f"{base}_{k + 1}"


def _states(node: Node, resolver: Resolver, count: int, nominal: float, what: str) -> list:
    names = [state_name(node, k) for k in range(count)]
    return [resolver.fcs_state(name, node, f"{what} of <{node.tag} name='{node.attrib.get('name', '')}'> "
                               f"({node.where()})", nominal) for name in names]  # fmt: skip


def _rate(resolver: Resolver, node: Node, k: int, rate, steady) -> None:
    resolver.fcs_rates[state_name(node, k)] = rate
    resolver.fcs_steady[state_name(node, k)] = steady


def _smooth_limit(v, up, down):
    """``v`` limited to [-down, up], smoothly: ``v / (1 + (v/limit)^8)^(1/8)``, slope 1 at 0,
    0.92 of the limit at the limit, the limit far out."""
    limit = ca.if_else(v >= 0, up, down)
    return v / (1 + (v / limit) ** SHARPNESS) ** (1.0 / SHARPNESS)


def translate(node: Node, resolver: Resolver):
    """The output of the dynamic component ``node`` (a function of its states), its states'
    rates and steady values recorded in ``resolver``."""
    tag = node.tag
    x = one_input(node, resolver)

    def c(name, default=0.0):
        return parameter(node.find(name), resolver, default)

    if tag == "lag_filter":
        (y,) = _states(node, resolver, 1, 1.0, "output")
        _rate(resolver, node, 0, c("c1") * (x - y), x)
        return y
    if tag == "washout_filter":
        (w,) = _states(node, resolver, 1, 1.0, "low-passed input")
        _rate(resolver, node, 0, c("c1") * (x - w), x)
        return x - w
    if tag == "lead_lag_filter":
        c1, c2, c3, c4 = c("c1"), c("c2"), c("c3"), c("c4")
        if constant(c3) == 0.0:
            raise node.error("a lead_lag_filter with c3 = 0 differentiates its input: not a state")
        (w,) = _states(node, resolver, 1, 1.0, "state")
        _rate(resolver, node, 0, (c2 / c3 - c1 * c4 / c3**2) * x - c4 / c3 * w, (c2 / c4 - c1 / c3) * x)
        return c1 / c3 * x + w
    if tag == "second_order_filter":
        c1, c2, c3, c4, c5, c6 = (c(f"c{i}") for i in range(1, 7))
        if constant(c4) == 0.0:
            raise node.error("a second_order_filter with c4 = 0 is not translated as states")
        b2, b1, b0, a1, a0 = c1 / c4, c2 / c4, c3 / c4, c5 / c4, c6 / c4
        z1, z2 = _states(node, resolver, 2, 1.0, "state")
        _rate(resolver, node, 0, z2, x / a0)
        _rate(resolver, node, 1, -a0 * z1 - a1 * z2 + x, 0.0 * x)
        return b2 * x + (b1 - b2 * a1) * z2 + (b0 - b2 * a0) * z1
    if tag in ("integrator", "pid"):
        return _integrating(node, resolver, x, c)
    if tag == "actuator":
        return _actuator(node, resolver, x, c)
    return _kinematic(node, resolver, x)


def _integrating(node: Node, resolver: Resolver, x, c):
    tag = node.tag
    ki = c("c1" if tag == "integrator" else "ki")
    kp, kd = (0.0, 0.0) if tag == "integrator" else (c("kp"), c("kd"))
    pvdot = node.find("pvdot")
    if constant(x) == 0.0:  # nothing to integrate or difference (a disengaged autopilot loop)
        rate = resolver.value(pvdot.text, pvdot) if pvdot is not None else 0.0
        return kp * kd * rate if node.attrib.get("type") == "standard" else kd * rate
    trigger_node = node.find("trigger")
    trigger = resolver.value(trigger_node.text, trigger_node) if trigger_node is not None else 0.0
    held = constant(trigger)
    if held is None:
        # held or not by the flight state (the F-16's "airborne" switches): where held, any
        # integral is an equilibrium, so a trim could not say which one JSBSim's reset leaves
        raise trigger_node.error(
            f"the <{tag}>'s trigger depends on the flight state: not translated with "
            "fcs_dynamics='states' (fcs_dynamics='steady' holds the integral at its reset value 0)"
        )
    if abs(held) >= 1e-6 or constant(ki) == 0.0:
        z = 0.0  # the integral never moves from its reset value
    else:
        (z,) = _states(node, resolver, 1, 1.0, "integral")
        _rate(resolver, node, 0, ki * x, 0.0 * x)
    if pvdot is not None:
        rate = resolver.value(pvdot.text, pvdot)
    elif constant(kd) != 0.0:
        # JSBSim differences the input over one frame: the input lagged by a frame, as a state
        lagged = resolver.fcs_state(state_name(node, 1), node, f"input of <pid name='{node.attrib.get('name', '')}'> "
                                    f"a frame ago ({node.where()})", 1.0)  # fmt: skip
        rate = (x - lagged) / FRAME_S
        _rate(resolver, node, 1, rate, x)
    else:
        rate = 0.0
    if node.attrib.get("type") == "standard":
        return kp * (x + z + kd * rate)
    return kp * x + z + kd * rate


def _actuator(node: Node, resolver: Resolver, x, c):
    for unsupported in ("hysteresis_width", "delay", "fail_zero", "fail_hardover", "fail_stuck"):
        el = node.find(unsupported)
        if el is not None and constant(parameter(el, resolver, 0.0)) != 0.0:
            raise el.error(f"actuator <{unsupported}> is not translated with fcs_dynamics='states'")
    lag = c("lag")
    lag_value = constant(lag)
    up = down = None
    for limit in node.findall("rate_limit"):
        value = parameter(limit, resolver, 0.0)
        sense = limit.attrib.get("sense", "")
        if sense.startswith("incr"):
            up = value
        elif sense.startswith("decr"):
            down = value
        else:
            up = down = value
    limited = up is not None or down is not None
    up, down = (up if up is not None else 1e30), (down if down is not None else 1e30)
    out = x
    if lag_value is None or lag_value != 0.0:  # FGActuator's Lag(): its own state, never limited
        (lagged,) = _states(node, resolver, 1, 1.0, "lagged position")
        _rate(resolver, node, 0, lag * (x - lagged), x)
        out = lagged
    if limited:  # RateLimit(): the output follows at most at the rate limit, else within a frame
        y = resolver.fcs_state(state_name(node, 1), node, f"rate-limited position of <actuator name="
                               f"'{node.attrib.get('name', '')}'> ({node.where()})", 1.0)  # fmt: skip
        _rate(resolver, node, 1, _smooth_limit((out - y) / FRAME_S, up, down), out)
        out = y
    deadband = parameter(node.find("deadband_width"), resolver, 0.0)
    if constant(deadband) != 0.0:
        half = 0.5 * deadband
        out = ca.if_else(out < -half, out + half, ca.if_else(out > half, out - half, 0.0))
    return out + parameter(node.find("bias"), resolver, 0.0)


def _kinematic(node: Node, resolver: Resolver, x):
    settings = node.require("traverse").findall("setting")
    detents = [s.require("position").number() for s in settings]
    times = [s.find("time").number() if s.find("time") is not None else 0.0 for s in settings]
    if len(detents) < 2:
        raise node.error("a kinematic component needs at least two <setting> elements")
    target = x if node.find("noscale") is not None else x * detents[-1]
    target = ca.fmin(ca.fmax(target, detents[0]), detents[-1])
    if all(t == 0.0 for t in times[1:]):
        return target  # instantaneous: no state
    (y,) = _states(node, resolver, 1, max(abs(detents[0]), abs(detents[-1]), 1e-3), "position")
    # the rate of the segment the position is in (JSBSim: the distance between its detents over its time)
    rate = None
    for i in range(len(detents) - 1, 0, -1):
        seg = (detents[i] - detents[i - 1]) / times[i] if times[i] > 0 else 1e3
        rate = seg if rate is None else ca.if_else(y < detents[i], seg, rate)
    _rate(resolver, node, 0, _smooth_limit((target - y) / FRAME_S, rate, rate), target)
    return y


def steady_values(model, state, controls, known: dict) -> dict:
    """The flight-control states of ``model`` (a JSBSimAircraft) at their steady value for the
    state and controls (symbols or expressions): each component's steady output for its input,
    composed through the chain of components. ``known``: model states already settled (the lag
    states). For the trim's guess."""
    names = list(model.fcs_declared)
    symbols = [ca.SX.sym(n) for n in names]  # the states may come as expressions: substitute symbols
    values = dict(zip(names, symbols, strict=True))
    x = ca.vertcat(*[values.get(n, known.get(n, state[n])) for n in model.state_names])
    u = ca.vertcat(*[controls[n] for n in model.control_names])
    fs, _ = model.flight_state(x, u, ca.DM(model.parameters.to_array({})), 0.0, 0.0)
    steady = model._evaluate(fs)[3].fcs_steady  # the engines' components too
    expressions = [steady[n] for n in names]
    settled = list(symbols)
    for _ in names:  # a chain of n components settles in n passes
        settled = ca.substitute(expressions, symbols, settled)
    settled = ca.substitute(settled, symbols, [state[n] for n in names])
    return dict(zip(names, settled, strict=True))
