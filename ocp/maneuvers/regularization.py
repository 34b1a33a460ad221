"""The small penalty on control rates that keeps optimal controls from chattering.

Minimum-time and minimum-fuel maneuvers often leave some controls with no influence on the
objective over part of the flight (the aileron on a straight segment, the rudder in a coordinated
turn); the optimum is then not unique and the solver returns whatever zig-zag satisfies the
constraints. A penalty on the squared rate of every rate-limited control (an actuator: a surface,
a throttle) makes it unique and smooth:

    J_reg = weight * J_ref * sum over rate-limited controls of  integral (du/dt / r)^2 dt  /  T_ref

where ``r`` is the control's rate limit (its largest magnitude), ``J_ref`` the objective's reference
scale and ``T_ref`` the sum of the phases' duration guesses. The command of a control behind an
actuator model (:mod:`ocp.maneuvers.actuators`) counts as rate-limited, with the actuator's rate
limit (or its travel's nominal magnitude over its time constant) as ``r``. Controls without a rate
limit are left alone: such a control is a mathematical one, whose optimum may well be bang-bang.
The integral is taken over the control nodes as first differences. With the default weight (:data:`DEFAULT_WEIGHT`) the objective changes in about its sixth digit; the solution
reports the objective without the penalty and the penalty's value beside it, so the change is
never hidden. ``weight = 0`` turns it off.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from ocp.core.errors import InputError

DEFAULT_WEIGHT = 1e-4


def check_weight(weight) -> float:
    """A non-negative, finite regularization weight."""
    if (
        isinstance(weight, bool)
        or not isinstance(weight, int | float)
        or not math.isfinite(weight)
        or weight < 0
    ):
        raise InputError(f"regularization weight must be a non-negative number, got {weight!r}")
    return float(weight)


def rate_scale(phase, name: str, control_scale: float) -> float:
    """The rate a control's penalty is measured against (its unit per s)."""
    limits = phase.rates.get(name)
    if limits:
        finite = [abs(v) for v in limits if math.isfinite(v) and v != 0]
        if finite:
            return max(finite)
    return control_scale


def rate_penalty(layouts, weight: float, reference: float):
    """``J_reg`` over the phase layouts of a :class:`~ocp.maneuvers.nlp.ManeuverNLP` (an MX
    expression; 0 when ``weight`` is 0)."""
    if weight == 0:
        return ca.MX(0)
    total = 0
    t_ref = sum(L.T_guess for L in layouts) or 1.0
    for L in layouts:
        nodes = np.asarray(L.tr.control_nodes, dtype=float)
        if nodes.size < 2 or L.U.shape[0] == 0:
            continue
        ds = np.diff(nodes)
        commands = L.phase.model.command_rate_scales  # actuator commands
        for i, name in enumerate(L.phase.model.control_names):
            if name in L.phase.rates:
                r = rate_scale(L.phase, name, float(L.su[i]))
            elif name in commands:
                r = commands[name]
            else:
                continue
            du = (L.U[i, 1:] - L.U[i, :-1]) / r
            total += ca.sum2(du**2 / ca.DM(ds).T) / L.T
    return weight * reference * total / t_ref
