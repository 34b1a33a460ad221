"""Stability and control derivatives at a trim, by automatic differentiation of the model's forces.

The model's own ``forces_and_moments`` (aerodynamic plus propulsive, body axes, gravity excluded) is
evaluated on symbols and differentiated exactly. Conventions:

* force coefficients ``C_D``, ``C_Y``, ``C_L`` in wind-stability axes: ``C_L = -Z_s/(qbar S)``,
  ``C_D = -X_s/(qbar S)`` with ``X_s, Z_s`` the body force turned by the current angle of attack
  (lift is normal to the current airflow), ``C_Y = Y/(qbar S)``;
* moment coefficients ``C_l``, ``C_m``, ``C_n`` about stability axes fixed at the trim angle of
  attack, referred to ``b`` (roll, yaw) and ``cbar`` (pitch);
* variables: ``u`` (V/V0), ``alpha``, ``beta`` (rad), the stability-axis rates
  ``p = p_s b/(2 V0)``, ``q = q cbar/(2 V0)``, ``r = r_s b/(2 V0)``, ``alphadot = alpha_dot
  cbar/(2 V0)``, ``betadot = beta_dot b/(2 V0)``, and each control in its own unit;
* dimensional derivatives in the style of Roskam, as accelerations: ``X_*, Y_*, Z_*`` are
  ``(1/m) dF_s/d(variable)`` (stability-axis force, ``u`` in m/s), ``L_*, M_*, N_*`` are
  ``(1/I_s) dM_s/d(variable)`` with the stability-axis inertias; rates in rad/s.

The model states its reference geometry through its ``reference_geometry()`` hook.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ocp.core.cache import cached
from ocp.core.errors import ModelError
from ocp.core.model import ReferenceGeometry
from ocp.physics.atmosphere import G0

COEFFICIENTS = ("C_D", "C_Y", "C_L", "C_l", "C_m", "C_n")
DIMENSIONAL_AXES = ("X", "Y", "Z", "L", "M", "N")
MOTION = ("u", "alpha", "beta", "p", "q", "r", "alphadot", "betadot")


def reference_geometry(model) -> dict[str, float]:
    """``{"S": m^2, "b": m, "cbar": m}`` from the model's ``reference_geometry()`` hook (a
    :class:`~ocp.core.model.ReferenceGeometry`, or a mapping with those keys); a model without one,
    or with a missing or non-positive entry, raises :class:`ModelError` naming the hook."""
    geo = model.reference_geometry()
    if geo is None:
        raise ModelError(
            f"model '{model.name}' states no reference geometry; stability derivatives need one: "
            "implement reference_geometry() -> ReferenceGeometry(S=m^2, b=m, cbar=m)"
        )
    if isinstance(geo, ReferenceGeometry):
        geo = geo.to_dict()
    elif not isinstance(geo, Mapping):
        raise ModelError(
            f"model '{model.name}': reference_geometry() returned a {type(geo).__name__}; "
            "expected ReferenceGeometry(S=m^2, b=m, cbar=m)"
        )
    out = {}
    for key, unit in (("S", "m^2"), ("b", "m"), ("cbar", "m")):
        value = geo.get(key)
        if not (isinstance(value, int | float) and 0 < value < math.inf):
            raise ModelError(
                f"model '{model.name}': reference geometry '{key}' = {value!r}; stability derivatives "
                f"need a positive {key} in {unit}"
            )
        out[key] = float(value)
    return out


def force_moment_function(model) -> ca.Function:
    """``(x, u, p, alpha_dot, beta_dot) -> (force_body N, moment_body N m, qbar Pa, mass kg, J kg m^2)``
    of a wind-layout rigid-body model, from its ``forces_and_moments`` and ``mass_properties``."""
    return cached(model, "force_moment_function", lambda: _force_moment_function(model))


def _force_moment_function(model) -> ca.Function:
    from ocp.physics.aircraft import (
        RigidBodyAircraft,
        checked_forces_and_moments,
        checked_mass_properties,
    )

    if not isinstance(model, RigidBodyAircraft) or model.layout != "wind":
        raise ModelError(
            f"stability derivatives need a rigid-body aircraft in the wind layout; '{model.name}' is not"
        )
    sym = model.symbol_type
    x = sym.sym("x", len(model.states))
    u = sym.sym("u", len(model.controls))
    p = sym.sym("p", len(model.parameters))
    ad = sym.sym("alpha_dot")
    bd = sym.sym("beta_dot")
    fs, _ = model.flight_state(x, u, p, ad, bd)
    qbar = fs.dynamic_pressure
    mp = checked_mass_properties(model, fs)
    force, moment = checked_forces_and_moments(model, fs)
    J = mp.inertia
    return ca.Function(
        f"{model.name}_forces_moments",
        [x, u, p, ad, bd],
        [force, moment, qbar, mp.mass, J],
        ["x", "u", "p", "alpha_dot", "beta_dot"],
        ["force", "moment", "qbar", "mass", "inertia"],
    )


def _derivative_function(model, geo: dict) -> ca.Function:
    """``(x, u, p, alpha0, alpha_dot, beta_dot) -> (coefficients 6, their Jacobian wrt [x, u, ad, bd], the stability-axis
    force and moment 6, their Jacobian)``."""
    base = force_moment_function(model)
    sym = model.symbol_type
    x = sym.sym("x", len(model.states))
    u = sym.sym("u", len(model.controls))
    p = sym.sym("p", len(model.parameters))
    ad = sym.sym("alpha_dot")
    bd = sym.sym("beta_dot")
    a0 = sym.sym("alpha0")
    F, Mo, qbar, _, _ = base(x, u, p, ad, bd)
    alpha = x[model.state_names.index("alpha")]
    ca_, sa = ca.cos(alpha), ca.sin(alpha)
    c0, s0 = ca.cos(a0), ca.sin(a0)
    qS = qbar * geo["S"]
    coeff = ca.vertcat(
        -(F[0] * ca_ + F[2] * sa) / qS,
        F[1] / qS,
        -(-F[0] * sa + F[2] * ca_) / qS,
        (Mo[0] * c0 + Mo[2] * s0) / (qS * geo["b"]),
        Mo[1] / (qS * geo["cbar"]),
        (-Mo[0] * s0 + Mo[2] * c0) / (qS * geo["b"]),
    )
    stab = ca.vertcat(
        F[0] * c0 + F[2] * s0, F[1], -F[0] * s0 + F[2] * c0,
        Mo[0] * c0 + Mo[2] * s0, Mo[1], -Mo[0] * s0 + Mo[2] * c0,
    )  # fmt: skip
    z = ca.vertcat(x, u, ad, bd)
    return ca.Function(
        f"{model.name}_stability_derivatives",
        [x, u, p, a0, ad, bd],
        [coeff, ca.jacobian(coeff, z), stab, ca.jacobian(stab, z)],
    )


@dataclass
class StabilityDerivatives:
    """Non-dimensional (per rad, per unit of each control) and dimensional derivatives at a trim."""

    model: str
    reference: dict[str, float]
    trim: dict[str, float]
    coefficients: dict[str, float]
    nondimensional: dict[str, float]
    dimensional: dict[str, float]
    units: dict[str, str] = field(default_factory=dict)

    def __getitem__(self, name: str) -> float:
        if name in self.nondimensional:
            return self.nondimensional[name]
        if name in self.dimensional:
            return self.dimensional[name]
        if name in self.coefficients:
            return self.coefficients[name]
        from ocp.core.errors import UnknownNameError

        raise UnknownNameError(
            "derivative", name, list(self.coefficients) + list(self.nondimensional) + list(self.dimensional)
        )

    @property
    def static_margin(self) -> float:
        """-C_m_alpha / C_L_alpha, fraction of cbar (positive: statically stable)."""
        return -self.nondimensional["C_m_alpha"] / self.nondimensional["C_L_alpha"]

    @property
    def n_alpha(self) -> float:
        """Normal load factor per radian of angle of attack, qbar S C_L_alpha / (m g0)."""
        return (
            self.trim["qbar"]
            * self.reference["S"]
            * self.nondimensional["C_L_alpha"]
            / (self.trim["mass"] * G0)
        )

    def criteria(self) -> list[dict]:
        return static_criteria(self)

    def to_dict(self) -> dict:
        return {
            "model": self.model,
            "reference": self.reference,
            "trim": self.trim,
            "coefficients": self.coefficients,
            "nondimensional": self.nondimensional,
            "dimensional": self.dimensional,
            "units": self.units,
            "static_margin": self.static_margin,
            "n_alpha": self.n_alpha,
            "conventions": (
                "stability axes at the trim alpha; rates non-dimensional with b/(2V0) or cbar/(2V0); "
                "u = V/V0; dimensional derivatives are (1/m) dF or (1/I) dM per SI unit"
            ),
        }


def stability_derivatives(model, linear) -> StabilityDerivatives:
    """Derivatives of ``model`` at the trim of ``linear`` (a :class:`~ocp.linear.linearization.LinearModel`)."""
    geo = reference_geometry(model)
    x = model.state_array(linear.x0)
    u = model.control_array(linear.u0)
    p = model.parameter_array(linear.parameters)
    alpha0 = float(linear.x0["alpha"])
    V0 = float(linear.x0["V"])
    fn = cached(model, "stability_derivative_function", lambda: _derivative_function(model, geo))
    coeff, jc, _, js = (np.asarray(v, dtype=float) for v in fn(x, u, p, alpha0, 0.0, 0.0))
    coeff = coeff.reshape(-1)
    _, _, qbar, mass, J = force_moment_function(model)(x, u, p, 0.0, 0.0)
    qbar, mass, J = float(qbar), float(mass), np.asarray(J, dtype=float)
    rot = np.array(
        [[math.cos(alpha0), 0, math.sin(alpha0)], [0, 1, 0], [-math.sin(alpha0), 0, math.cos(alpha0)]]
    )
    Js = rot @ J @ rot.T

    names = model.state_names
    nx, nu = len(names), len(model.controls)

    def col(name):
        return names.index(name)

    c0, s0 = math.cos(alpha0), math.sin(alpha0)

    def motion_columns(jac):
        """Derivatives wrt the motion variables in physical units (per m/s, rad, rad/s)."""
        d = {
            "u": jac[:, col("V")],
            "alpha": jac[:, col("alpha")],
            "beta": jac[:, col("beta")],
            "p": jac[:, col("p")] * c0 + jac[:, col("r")] * s0,
            "q": jac[:, col("q")],
            "r": -jac[:, col("p")] * s0 + jac[:, col("r")] * c0,
            "alphadot": jac[:, nx + nu],
            "betadot": jac[:, nx + nu + 1],
        }
        for j, c in enumerate(model.control_names):
            d[c] = jac[:, nx + j]
        return d

    b, cbar = geo["b"], geo["cbar"]
    hat = {"u": V0, "alpha": 1.0, "beta": 1.0, "p": 2 * V0 / b, "q": 2 * V0 / cbar, "r": 2 * V0 / b,
           "alphadot": 2 * V0 / cbar, "betadot": 2 * V0 / b}  # fmt: skip
    nondim, units = {}, {}
    control_units = {v.name: v.unit for v in model.controls}
    for var, column in motion_columns(jc).items():
        factor = hat.get(var, 1.0)
        for k, cname in enumerate(COEFFICIENTS):
            key = f"{cname}_{var}"
            nondim[key] = float(column[k] * factor)
            if var in ("alpha", "beta"):
                units[key] = "1/rad"
            elif var in hat:
                units[key] = "-"
            else:
                units[key] = f"1/{control_units[var]}" if control_units[var] not in ("-", "") else "-"
    divisors = [mass, mass, mass, Js[0, 0], Js[1, 1], Js[2, 2]]
    dim = {}
    phys_units = {"u": "m/s", "alpha": "rad", "beta": "rad", "p": "rad/s", "q": "rad/s", "r": "rad/s",
                  "alphadot": "rad/s", "betadot": "rad/s"}  # fmt: skip
    for var, column in motion_columns(js).items():
        for k, axis in enumerate(DIMENSIONAL_AXES):
            key = f"{axis}_{var}"
            dim[key] = float(column[k] / divisors[k])
            per = phys_units.get(var, control_units.get(var, "-"))
            units[key] = f"{'m/s^2' if k < 3 else 'rad/s^2'} per {per}"
    coefficients = {n: float(v) for n, v in zip(COEFFICIENTS, coeff, strict=True)}
    return StabilityDerivatives(
        model=model.label,
        reference=geo,
        trim={"V": V0, "alpha": alpha0, "qbar": qbar, "mass": mass,
              "Ixx_s": float(Js[0, 0]), "Iyy_s": float(Js[1, 1]), "Izz_s": float(Js[2, 2])},
        coefficients=coefficients,
        nondimensional=nondim,
        dimensional=dim,
        units=units,
    )  # fmt: skip


def trim_coefficients(model, linear) -> dict[str, float]:
    """The six stability-axis coefficients at the trim of ``linear``."""
    return dict(stability_derivatives(model, linear).coefficients)


# (derivative, required sign, meaning)
STATIC_CRITERIA = (
    ("C_L_alpha", +1, "lift-curve slope positive"),
    ("C_m_alpha", -1, "static longitudinal stability (pitch stiffness)"),
    ("C_m_q", -1, "pitch damping"),
    ("C_n_beta", +1, "directional (weathercock) stability"),
    ("C_l_beta", -1, "lateral stability (dihedral effect)"),
    ("C_l_p", -1, "roll damping"),
    ("C_n_r", -1, "yaw damping"),
    ("C_Y_beta", -1, "side force opposes sideslip"),
)


def static_criteria(derivatives: StabilityDerivatives | dict) -> list[dict]:
    """Pass/fail of the classical static-stability sign criteria (plus the static margin)."""
    values = derivatives.nondimensional if isinstance(derivatives, StabilityDerivatives) else derivatives
    rows = []
    for name, sign, meaning in STATIC_CRITERIA:
        if name not in values:
            continue
        v = float(values[name])
        rows.append({
            "criterion": f"{name} {'>' if sign > 0 else '<'} 0",
            "derivative": name,
            "value": v,
            "unit": "-" if name.endswith(("_p", "_q", "_r")) else "1/rad",
            "pass": bool(v * sign > 0),
            "meaning": meaning,
        })  # fmt: skip
    if "C_m_alpha" in values and "C_L_alpha" in values and values["C_L_alpha"] != 0:
        sm = -values["C_m_alpha"] / values["C_L_alpha"]
        rows.append({"criterion": "static margin -C_m_alpha/C_L_alpha > 0", "derivative": "static_margin",
                     "value": sm, "unit": "fraction of cbar", "pass": bool(sm > 0),
                     "meaning": "neutral point aft of the centre of gravity"})  # fmt: skip
    return rows
