"""The accelerations that JSBSim's flight controls read, as lag states.

JSBSim runs its flight controls before its forces in each frame, so a component that reads an
acceleration (``accelerations/n-pilot-z-norm`` in a g-command loop) reads the previous frame's:
the loop through the forces is broken by one time step. The translation keeps it broken the same
way, with a first-order lag of JSBSim's default time step (:data:`LAG_TIME_S`, 1/120 s) per
acceleration read: a state whose derivative is ``(value - state) / LAG_TIME_S``, ``value`` being
the acceleration the current forces and moments give. At a steady state (every trim) the state is
the acceleration itself, exactly; in motion it trails it by about a frame, as JSBSim's does. The
same holds for ``aero/cl-squared`` (JSBSim's previous-frame lift coefficient squared) and
``forces/load-factor`` (its previous-frame lift over the weight) where the lift depends on
alpha-dot (or beta-dot): the target is the current one; the lag keeps alpha-dot
out of the forces non-linearly, as the model's alpha-dot equations need.

FGAuxiliary's definitions (body axes, JSBSim units): the specific force ``F/m`` (aerodynamic and
propulsive forces over the mass), the pilot's acceleration ``F/m + dpqr/dt x r + pqr x (pqr x r)``
with ``r`` the eye point from the c.g., ``n-pilot-*-norm`` that over g0, ``Nx = (F/m)_x / g0``,
``Ny = (F/m)_y / g0``, ``Nz = -(F/m)_z / g0`` (the inertial rates are the body rates: the Earth
is flat and still).
"""

from __future__ import annotations

import casadi as ca

from ocp.jsbsim.aero import LIFT_LAGGED
from ocp.jsbsim.units import FT

G0 = 9.80665  # m/s^2
LAG_TIME_S = 1.0 / 120.0  # JSBSim's default time step

#: property -> (state name, unit, JSBSim units per SI unit of the state)
LAGGED = {
    "accelerations/n-pilot-x-norm": ("n_pilot_x", "-", 1.0),
    "accelerations/n-pilot-y-norm": ("n_pilot_y", "-", 1.0),
    "accelerations/n-pilot-z-norm": ("n_pilot_z", "-", 1.0),
    "accelerations/a-pilot-x-ft_sec2": ("a_pilot_x", "m/s^2", 1.0 / FT),
    "accelerations/a-pilot-y-ft_sec2": ("a_pilot_y", "m/s^2", 1.0 / FT),
    "accelerations/a-pilot-z-ft_sec2": ("a_pilot_z", "m/s^2", 1.0 / FT),
    "accelerations/Nx": ("n_x", "-", 1.0),
    "accelerations/Ny": ("n_y", "-", 1.0),
    "accelerations/Nz": ("n_z", "-", 1.0),
    # the previous frame's lift coefficient squared, lagged only where the lift depends on alpha-dot
    # (a current one would put alpha-dot non-linearly into the forces)
    "aero/cl-squared": ("cl_squared", "-", 1.0),
    # and the previous frame's lift over the weight (FGAuxiliary's forces/load-factor), likewise
    "forces/load-factor": ("load_factor", "-", 1.0),
}
FROM_FORCES = tuple(p for p in LAGGED if p.startswith("accelerations/"))


def state_variable_fields(prop: str) -> dict:
    """The keyword arguments of the lag state of ``prop`` (a :class:`~ocp.core.variables.Variable`)."""
    name, unit, _ = LAGGED[prop]
    nominal = 1.0 if unit == "-" else G0
    return {
        "name": name,
        "unit": unit,
        "description": f"JSBSim's {prop} as its flight controls read it: the previous frame's value, a "
        f"first-order lag of {LAG_TIME_S:.6g} s",
        "nominal": nominal,
        "default": -nominal
        if name in ("n_pilot_z", "a_pilot_z")
        else (nominal if name in ("n_z", "load_factor") else 0.0),
        **({"lower": 0.0} if name == "cl_squared" else {}),
    }


def values(specific_force, pqr, pqr_dot, eye_arm) -> dict:
    """Every lagged property's value in the state's SI unit, from the specific force (m/s^2), body
    rates (rad/s), their derivative (rad/s^2) and the eye point from the c.g. (m), body axes."""
    f, w, r = ca.vertcat(*specific_force), ca.vertcat(*pqr), ca.vertcat(*eye_arm)
    pilot = f + ca.cross(ca.vertcat(*pqr_dot), r) + ca.cross(w, ca.cross(w, r))
    out = {}
    for i, axis in enumerate("xyz"):
        out[f"accelerations/a-pilot-{axis}-ft_sec2"] = pilot[i]
        out[f"accelerations/n-pilot-{axis}-norm"] = pilot[i] / G0
    out["accelerations/Nx"] = f[0] / G0
    out["accelerations/Ny"] = f[1] / G0
    out["accelerations/Nz"] = -f[2] / G0
    return out


def steady_specific_force(uvw, pqr, phi, theta) -> list:
    """The specific force (m/s^2, body axes) that holds the body velocity ``uvw`` (m/s) steady at
    the rates ``pqr``: ``pqr x uvw`` minus gravity."""
    g_body = G0 * ca.vertcat(-ca.sin(theta), ca.sin(phi) * ca.cos(theta), ca.cos(phi) * ca.cos(theta))
    f = ca.cross(ca.vertcat(*pqr), ca.vertcat(*uvw)) - g_body
    return [f[0], f[1], f[2]]


def steady_values(model, state, controls) -> dict:
    """The acceleration lag states of ``model`` (a JSBSimAircraft) at the steady state of ``state``
    (symbols or expressions), from the kinematic specific force. For the trim's guess."""
    out = {}
    V, a, b = state["V"], state["alpha"], state["beta"]
    uvw = [V * ca.cos(a) * ca.cos(b), V * ca.sin(b), V * ca.sin(a) * ca.cos(b)]
    pqr = [state["p"], state["q"], state["r"]]
    force = steady_specific_force(uvw, pqr, state["phi"], state["theta"])
    arm = model._eye_arm(model.parameters.to_dict(model.parameters.to_array({})))
    now = values(force, pqr, [0.0, 0.0, 0.0], arm)
    out.update({LAGGED[prop][0]: now[prop] for prop in model.lagged if prop in now})
    return out


def steady_lift_lags(model, state, controls, settled: dict) -> dict:
    """The lift coefficient squared and the load factor of the steady state (alpha-dot 0) with the
    other model states ``settled`` (engines, flight controls): the guesses of the ``cl_squared``
    and ``load_factor`` lag states the model has."""
    x = ca.vertcat(*[settled.get(n, state[n]) for n in model.state_names])
    u = ca.vertcat(*[controls[n] for n in model.control_names])
    fs, _ = model.flight_state(x, u, ca.DM(model.parameters.to_array({})), 0.0, 0.0)
    found = model._evaluate(fs)[3]
    return {LAGGED[prop][0]: found.get(now, model.data.document)
            for prop, now in LIFT_LAGGED.items() if prop in model.lagged}  # fmt: skip
