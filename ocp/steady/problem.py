"""The trim NLP: the states and controls at which an aircraft flies steadily, as one IPOPT problem.

Decision variables: every state and control of the wind-axis layout, plus four auxiliaries: the
turn rate ``omega``, the flight-path angle ``gamma``, the pull-up rate and the roll rate (rad, rad/s). Given numbers (speed, altitude, heading, fixed controls, a given turn rate or bank) enter
as equal lower and upper bounds, so one solver per condition *kind* serves every value. Equality
constraints:

* the steady derivatives: ``V_dot = alpha_dot = beta_dot = p_dot = q_dot = r_dot = 0`` and every
  model state's derivative (engine power) zero;
* the rotation: either Euler rates ``phi_dot = 0``, ``theta_dot = pull_up_rate``,
  ``psi_dot = omega`` (level flight, climbs, turns, pull-ups), or, for a steady roll, the body rates
  along the stability (or body) x axis: ``p = P cos(alpha)``, ``q = 0``, ``r = P sin(alpha)``;
* the climb: ``h_dot = V sin(gamma)``;
* the lateral condition: ``phi`` given (wings level), or zero lateral specific force (coordinated
  turn: the slip ball centred, the Stevens & Lewis and FDC definition), or ``beta`` given;
* a turn given by load factor: ``load_factor = n``.

These make a square system; the objective is zero then. Where a user frees more than the conditions
fix, the objective ``sum(((u - u_default) / u_nominal)^2) + (beta / 0.1)^2`` picks the trim nearest
the controls' default settings with the least sideslip. Variables are scaled by their nominal values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np

from ocp.core.cache import cached
from ocp.core.limits import TRIM_WALL_TIME_S
from ocp.core.model import Model
from ocp.steady.condition import TrimCondition

RESIDUAL_TOLERANCE = 1e-8  # largest steady residual (SI: m/s^2, rad/s^2, rad/s, ...) called a trim

AUX = ("omega", "gamma", "pitch_rate", "roll_rate")
DYNAMIC_STATES = ("V", "alpha", "beta", "p", "q", "r")
IPOPT_OPTIONS = {
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    # The constraints are scaled (rates by 0.01 rad/s^2): 1e-9 on them is about 1e-11 in SI, above the
    # round-off of smooth table interpolants and far below the residual tolerance that decides success (ocp.steady.solver).
    "ipopt.tol": 1e-10,
    "ipopt.constr_viol_tol": 1e-9,
    "ipopt.max_iter": 150,
    "ipopt.max_cpu_time": 10.0,
    "ipopt.max_wall_time": TRIM_WALL_TIME_S,
    "ipopt.mu_strategy": "adaptive",
    "print_time": False,
    "show_eval_warnings": False,  # a NaN met on the way is IPOPT's to handle; the result says it
}


@dataclass(frozen=True)
class Structure:
    rotation: str  # "euler", "roll_stability" or "roll_body"
    coordinated: bool  # zero lateral specific force
    load_factor: bool  # load factor given
    regularize: bool  # more freedoms than conditions: objective picks one


class TrimProblem:
    """The NLP of one condition kind for one model; it solves any values of that kind."""

    def __init__(self, model: Model, structure: Structure):
        self.model = model
        self.structure = structure
        states, controls = model.states, model.controls
        nx, nu = len(states), len(controls)
        self.nx, self.nu = nx, nu
        self.scale = np.concatenate([states.nominal, controls.nominal, np.full(len(AUX), 0.1)])
        zs = ca.SX.sym("z", nx + nu + len(AUX))
        z = zs * self.scale
        x, u, aux = z[:nx], z[nx : nx + nu], z[nx + nu :]
        omega, gamma, pitch_rate, roll_rate = (aux[i] for i in range(len(AUX)))
        p = ca.SX.sym("p", len(model.parameters))
        n_given = ca.SX.sym("load_factor")
        xdot = model.dynamics(x, u, p)
        y = model.output_function(x, u, p)
        ix = {n: i for i, n in enumerate(states.names)}
        iy = {n: i for i, n in enumerate(model.outputs.names)}

        names, g, scales = [], [], []

        def add(name, expr, scale):
            names.append(name)
            g.append(expr / scale)
            scales.append(scale)

        for n in DYNAMIC_STATES:
            add(f"{n}_dot", xdot[ix[n]], 0.1 if n == "V" else 0.01)
        for n in states.names[12:]:
            add(f"{n}_dot", xdot[ix[n]], 0.01 * states[n].nominal)
        if structure.rotation == "euler":
            add("phi_dot", xdot[ix["phi"]], 0.01)
            add("theta_dot - pull_up_rate", xdot[ix["theta"]] - pitch_rate, 0.01)
            add("psi_dot - turn_rate", xdot[ix["psi"]] - omega, 0.01)
        else:
            alpha = x[ix["alpha"]]
            c, s = (ca.cos(alpha), ca.sin(alpha)) if structure.rotation == "roll_stability" else (1.0, 0.0)
            add("p - roll_rate", x[ix["p"]] - roll_rate * c, 0.01)
            add("q", x[ix["q"]], 0.01)
            add("r - roll_rate", x[ix["r"]] - roll_rate * s, 0.01)
        add("h_dot - V sin(gamma)", xdot[ix["h"]] - x[ix["V"]] * ca.sin(gamma), 0.1)
        if structure.coordinated:
            add("lateral_load_factor", y[iy["lateral_load_factor"]], 0.01)
        if structure.load_factor:
            add("load_factor - n", y[iy["load_factor"]] - n_given, 0.01)

        self.constraint_names = names
        self.constraint_scales = np.array(scales)
        objective = 0
        if structure.regularize:
            objective = ca.sumsqr((u - controls.defaults) / controls.nominal) + (x[ix["beta"]] / 0.1) ** 2
        pars = ca.vertcat(p, n_given)
        g_all = ca.vertcat(*g)
        self._nlp = {"x": zs, "p": pars, "f": objective, "g": g_all}
        self.residual_function = ca.Function("trim_residuals", [zs, pars], [g_all * self.constraint_scales])
        self._equations = (zs, pars, g_all)

    @cached_property
    def solver(self) -> ca.Function:
        """The IPOPT NLP; built when a condition first needs it (a square trim that Newton solves
        never does, and building it costs seconds on a large model)."""
        return ca.nlpsol("trim", "ipopt", self._nlp, IPOPT_OPTIONS)

    @cached_property
    def newton_function(self) -> ca.Function:
        """(scaled residuals, their Jacobian in the scaled variables) for the Newton path; built
        when a square condition first needs it."""
        zs, pars, g_all = self._equations
        return ca.Function("trim_newton", [zs, pars], [g_all, ca.jacobian(g_all, zs)])


def problem_for(model: Model, structure: Structure) -> TrimProblem:
    return cached(model, ("trim_problem", structure), lambda: TrimProblem(model, structure), per_thread=True)


def bounds(model: Model, cond: TrimCondition, fixed_controls: dict[str, float]):
    """Lower/upper bounds of (x, u, aux) in SI: conditions given as numbers become equal bounds."""
    states, controls = model.states, model.controls
    lbx = np.concatenate(
        [states.lower, controls.lower if cond.enforce_limits else -np.inf * np.ones(len(controls))]
    )
    ubx = np.concatenate(
        [states.upper, controls.upper if cond.enforce_limits else np.inf * np.ones(len(controls))]
    )
    lbx = np.concatenate([lbx, [-np.inf, -math.pi / 2, -np.inf, -np.inf]])
    ubx = np.concatenate([ubx, [np.inf, math.pi / 2, np.inf, np.inf]])
    nx, nu = len(states), len(controls)

    def fix(index, value):
        lbx[index] = ubx[index] = value

    ix = states.index
    fix(ix("V"), cond.speed)
    fix(ix("h"), cond.altitude)
    fix(ix("psi"), cond.heading)
    fix(ix("north"), 0.0)
    fix(ix("east"), 0.0)
    for name, value in fixed_controls.items():
        fix(nx + controls.index(name), value)
    aux = {n: nx + nu + i for i, n in enumerate(AUX)}
    if cond.climb_angle != "free":
        fix(aux["gamma"], cond.climb_angle)
    fix(aux["pitch_rate"], cond.pull_up_rate or 0.0)
    fix(aux["roll_rate"], cond.roll_rate or 0.0)
    if cond.roll_rate is not None:
        fix(aux["omega"], 0.0)
        fix(ix("phi"), cond.bank or 0.0)
    elif cond.turn_rate is not None:
        fix(aux["omega"], cond.turn_rate)
    elif cond.bank is not None:
        fix(ix("phi"), cond.bank)
    elif cond.load_factor is None:
        fix(aux["omega"], 0.0)
        if cond.sideslip is None and not _lateral_control_fixed(model, fixed_controls):
            fix(ix("phi"), 0.0)
    if cond.sideslip is not None:
        fix(ix("beta"), cond.sideslip)
    return lbx, ubx


def _lateral_control_fixed(model: Model, fixed_controls) -> bool:
    lateral = [c for c in model.default_trim_controls if c in ("aileron", "rudder")]
    return any(c in fixed_controls for c in lateral)
