"""The accelerations that JSBSim's flight controls read, as lag states.

JSBSim runs its flight controls before its forces in each frame, so a component that reads an
acceleration (``accelerations/n-pilot-z-norm`` in a g-command loop) reads the previous frame's:
the loop through the forces is broken by one time step. The translation keeps it broken the same
way, with a first-order lag of JSBSim's default time step (:data:`LAG_TIME_S`, 1/120 s) per
acceleration read: a state whose derivative is ``(value - state) / LAG_TIME_S``, ``value`` being
the acceleration the current forces and moments give. At a steady state (every trim) the state is
the acceleration itself, exactly; in motion it trails it by about a frame, as JSBSim's does.

FGAuxiliary's definitions (body axes, JSBSim units): the specific force ``F/m`` (aerodynamic and
propulsive forces over the mass), the pilot's acceleration ``F/m + dpqr/dt x r + pqr x (pqr x r)``
with ``r`` the eye point from the c.g., ``n-pilot-*-norm`` that over g0, ``Nx = (F/m)_x / g0``,
``Ny = (F/m)_y / g0``, ``Nz = -(F/m)_z / g0`` (the inertial rates are the body rates: the Earth
is flat and still).
"""

from __future__ import annotations

import casadi as ca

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
}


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
        "default": -nominal if name in ("n_pilot_z", "a_pilot_z") else (nominal if name == "n_z" else 0.0),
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
