"""The engine properties that systems and aerodynamics read, as the translated model gives them.

States: ``propulsion/engine[i]/n2`` (a turbine's spool speed), ``propeller-rpm`` and
``engine-rpm`` (a piston engine's propeller and crankshaft speeds), and ``reverser-angle-rad``,
0: thrust reversers are out of scope (stowed). Outputs: JSBSim runs its propulsion before its
aerodynamics in a frame, so aerodynamics that read an engine's ``thrust-lbs``,
``thrust-coefficient``, ``prop-induced-velocity_fps`` (momentum theory, FGPropeller),
``advance-ratio`` or the totals ``forces/fb{x,y,z}-prop-lbs`` and ``moments/{l,m,n}-prop-lbsft``
read this frame's values: the model then evaluates the engines first (:mod:`ocp.jsbsim.model`).
"""

from __future__ import annotations

import casadi as ca

from ocp.jsbsim.propulsion import PROPELLER_ENGINES

#: engine outputs that aerodynamics may read: property under propulsion/engine[i]/ -> record key
ENGINE_OUTPUTS = {"thrust-lbs": "thrust", "thrust-coefficient": "thrust_coefficient",
                  "prop-induced-velocity_fps": "induced_velocity", "advance-ratio": "advance_ratio"}  # fmt: skip
#: the propulsion totals (body axes, lbf and lbf ft about the c.g.) -> (key, component)
PROPULSION_TOTALS = {**{f"forces/fb{c}-prop-lbs": ("force", i) for i, c in enumerate("xyz")},
                     **{f"moments/{c}-prop-lbsft": ("moment", i) for i, c in enumerate("lmn")}}  # fmt: skip


def state_properties(engines, states: dict) -> dict:
    """The engine properties that are states, from the model's ``states`` (by state name); with
    ``states`` empty, their names (values None). ``engines``: the model's Propulsion, or None."""
    out = {}
    for e in engines.engines if engines is not None else []:
        x = states.get(engines.state_name(e)) if states else None
        base = f"propulsion/engine[{e.index}]"
        out[f"{base}/reverser-angle-rad"] = 0.0
        if e.engine.kind in PROPELLER_ENGINES:
            out[f"{base}/propeller-rpm"] = x
            out[f"{base}/engine-rpm"] = None if x is None else x * e.thruster.gear_ratio
            if engines.spool_name(e):
                out[f"{base}/n1"] = states.get(engines.spool_name(e)) if states else None
        else:
            out[f"{base}/n2"] = x
    return out


def output_symbols(engines) -> dict:
    """A symbol for every engine output and total, to find which the aerodynamics read."""
    if engines is None:
        return {}
    out = {
        f"propulsion/engine[{e.index}]/{name}": ca.SX.sym(name)
        for e in engines.engines
        for name in ENGINE_OUTPUTS
    }
    out.update({prop: ca.SX.sym(prop) for prop in PROPULSION_TOTALS})
    return out


def output_properties(engines, propulsion: dict) -> dict:
    """The engine outputs and totals of an evaluated propulsion (``Propulsion.evaluate``'s result)."""
    out = {}
    for e, record in zip(engines.engines, propulsion["engines"], strict=True):
        for name, key in ENGINE_OUTPUTS.items():
            if key in record:
                out[f"propulsion/engine[{e.index}]/{name}"] = record[key]
    for name, (key, i) in PROPULSION_TOTALS.items():
        out[name] = propulsion[key][i]
    return out
