"""Rigid-body aircraft: the contract a 6-DOF model fulfils, and the assembly of ``f(x, u, p)``.

A model subclasses :class:`RigidBodyAircraft` and supplies ``control_variables()``,
``parameter_variables()``, ``mass_properties(fs)`` and ``forces_and_moments(fs)``; the optional
hooks (``RIGID_BODY_HOOKS``: extra states and outputs, atmosphere, gravity, own moment equations,
envelope) have defaults. Each hook's docstring gives its units; ``docs/models.md`` has an example.

From this one description the engine builds two state layouts:

* ``"wind"``: ``V, alpha, beta, p, q, r, phi, theta, psi, north, east, h`` (FDC / Stevens & Lewis);
* ``"quaternion"``: ``u, v, w, p, q, r, q0, q1, q2, q3, north, east, h`` (through the vertical).

``h`` is altitude (m, positive up); north and east in m; angles in rad; rates in rad/s.
"""

from __future__ import annotations

import math
from abc import abstractmethod
from dataclasses import dataclass, field
from typing import ClassVar

import casadi as ca
import numpy as np

from ocp.core.errors import ModelError
from ocp.core.model import Model
from ocp.core.variables import Schema, Variable, as_column, describe
from ocp.physics import kinematics as kin
from ocp.physics.atmosphere import G0, AirState, isa
from ocp.physics.layouts import (
    COMMON_OUTPUTS,
    EULER_MARGIN,
    LAYOUTS,
    QUATERNION_EXTRA_OUTPUTS,
    WIND_EXTRA_OUTPUTS,
)
from ocp.physics.rigid_body import angular_acceleration, translational_acceleration

DEG = math.pi / 180.0

#: the optional hooks of :class:`RigidBodyAircraft` (beyond those of :class:`~ocp.core.model.Model`)
RIGID_BODY_HOOKS = (
    "extra_state_variables", "extra_state_derivatives", "extra_output_variables", "extra_outputs",
    "atmosphere", "gravity", "angular_acceleration", "envelope",
)  # fmt: skip


@dataclass
class MassProperties:
    """Mass (kg), inertia tensor (3x3, kg m^2, body axes) and rotor angular momentum (kg m^2/s)."""

    mass: object
    inertia: object
    h_rotor: object = None


@dataclass
class FlightState:
    """Everything a model's force and moment routine may use; all entries are CasADi expressions.

    Velocities in m/s (body axes u, v, w), angles in rad, rates in rad/s, altitude in m.
    ``alpha_dot`` and ``beta_dot`` are symbols solved exactly by the assembly when a model uses them.
    """

    V: object
    alpha: object
    beta: object
    u: object
    v: object
    w: object
    p: object
    q: object
    r: object
    h: object
    alpha_dot: object
    beta_dot: object
    air: AirState
    mach: object
    dynamic_pressure: object
    controls: dict
    parameters: dict
    extra_states: dict
    g: object = G0
    attitude: dict = field(default_factory=dict)


class RigidBodyAircraft(Model):
    """A 6-DOF aircraft assembled from forces and moments (see the module docstring)."""

    envelope: ClassVar[dict] = {}
    """``{state or output name: (lower, upper)}`` in SI: the range where the model's data is valid.
    Trim and maneuver results flag values outside it (``envelope_excess``); it bounds nothing."""

    def __init__(self, layout: str = "wind", **parameter_overrides: float):
        if layout not in LAYOUTS:
            from ocp.core.errors import UnknownNameError

            raise UnknownNameError("state layout", layout, list(LAYOUTS))
        self.layout = layout
        super().__init__(**parameter_overrides)
        self._make_schemas()

    # --- hooks a model implements -------------------------------------------------------------
    @abstractmethod
    def control_variables(self) -> list[Variable]:
        """The controls (surface deflections in rad, throttle 0..1, ...) with their limits."""

    @abstractmethod
    def parameter_variables(self) -> list[Variable]:
        """The parameters (mass kg, inertias kg m^2, cg position, ...) with published defaults."""

    def extra_state_variables(self) -> list[Variable]:
        """The model's own states (engine power, ...), appended after the rigid-body states; their
        derivatives come from :meth:`extra_state_derivatives`. Default: none."""
        return []

    @abstractmethod
    def mass_properties(self, fs: FlightState) -> MassProperties:
        """Mass (kg), 3x3 inertia tensor (kg m^2, body axes) and optional rotor angular momentum
        (3 components, kg m^2/s), from ``fs.parameters`` (and states, if they depend on them)."""

    @abstractmethod
    def forces_and_moments(self, fs: FlightState):
        """``(force, moment)``: aerodynamic plus propulsive force (N) and moment about the c.g.
        (N m), each 3 body-axis components (a 3x1 column or a list of 3 scalars), gravity excluded.
        They may use ``fs.alpha_dot``/``fs.beta_dot`` linearly (solved exactly by the assembly)."""

    def atmosphere(self, h) -> AirState:
        """Air at altitude ``h`` (m): temperature K, pressure Pa, density kg/m^3, speed of sound
        m/s. Default: ISA 1976."""
        return isa(h)

    def gravity(self, h, fs: FlightState):
        """Gravitational acceleration (m/s^2) at altitude ``h`` (m). Default: g0 = 9.80665."""
        return G0

    def extra_state_derivatives(self, fs: FlightState) -> dict:
        """``{extra state name: time derivative}`` (unit of the state per s), one per
        :meth:`extra_state_variables`; ``fs.extra_states`` holds their values. Default: none."""
        return {}

    def angular_acceleration(self, fs: FlightState, moment, mass_properties: MassProperties):
        """Body angular acceleration (3 components, rad/s^2) from the moment (N m), for a model that
        uses its own moment equations (the F-16 book's c1..c9 constants); None (default) uses the
        exact inertia algebra."""
        return None

    def extra_outputs(self, fs: FlightState) -> dict:
        """``{name: expression}`` of the outputs declared in :meth:`extra_output_variables`."""
        return {}

    # --- schemas ------------------------------------------------------------------------------
    def parameter_schema_base(self) -> Schema:
        return Schema("parameter", tuple(self.parameter_variables()))

    @property
    def rigid_body_state_names(self) -> list[str]:
        return [v.name for v in LAYOUTS[self.layout]]

    @property
    def extra_state_names(self) -> list[str]:
        return [v.name for v in self.extra_state_variables()]

    def _apply_envelope(self, variables):
        out = []
        for var in variables:
            if var.name in self.envelope:
                lo, hi = self.envelope[var.name]
                var = var.with_(valid_lower=lo, valid_upper=hi)
            out.append(var)
        return tuple(out)

    def singularity(self, X: np.ndarray) -> tuple[int, str] | None:
        """The wind-axis layout's Euler angles are singular at theta = +/-90 deg (psi_dot and phi_dot
        divide by cos(theta)); a state within ``EULER_MARGIN`` of it is refused, pointing to the
        quaternion layout. The quaternion layout has no singularity."""
        if self.layout != "wind":
            return None
        theta = np.asarray(X, dtype=float)[self.states.index("theta")].reshape(-1)
        if theta.size == 1 and abs(math.cos(theta[0])) > math.sin(EULER_MARGIN):
            return None  # one state, clear of the singularity (the common case, without array work)
        near = np.flatnonzero(~(np.abs(np.cos(theta)) > math.sin(EULER_MARGIN)))
        if near.size == 0:
            return None
        k = int(near[0])
        return k, (
            f"theta = {math.degrees(theta[k]):.4g} deg is within {math.degrees(EULER_MARGIN):g} deg of the "
            f"Euler-angle singularity (theta = +/-90 deg) of the wind-axis layout, where the attitude "
            f"rates are undefined; use the quaternion layout (ocp.load_model('{self.name}', "
            "layout='quaternion'); in a scenario model_options = { layout = \"quaternion\" })"
        )

    def _make_schemas(self):
        self._states = Schema(
            "state", self._apply_envelope(LAYOUTS[self.layout] + tuple(self.extra_state_variables()))
        )
        self._controls = Schema("control", tuple(self.control_variables()))
        layout_outputs = WIND_EXTRA_OUTPUTS if self.layout == "wind" else QUATERNION_EXTRA_OUTPUTS
        extra = tuple(self.extra_output_variables())
        self._outputs = Schema("output", self._apply_envelope(COMMON_OUTPUTS + layout_outputs + extra))

    def extra_output_variables(self) -> list[Variable]:
        """Names and units of the outputs :meth:`extra_outputs` returns (after the common air-data,
        load-factor and layout outputs). Default: none."""
        return []

    # --- assembly -----------------------------------------------------------------------------
    def flight_state(self, x, u, p, alpha_dot, beta_dot) -> tuple[FlightState, object]:
        """The flight state every force and moment model sees, and the body-from-NED rotation, for
        state, control and parameter vectors (symbols or numbers) in this model's layout;
        ``alpha_dot``/``beta_dot`` (rad/s) are the symbols that the implicit terms solve for. The one
        builder of a :class:`FlightState`: the assembly and the stability derivatives both use it."""
        xs = {n: x[i] for i, n in enumerate(self.state_names)}
        if self.layout == "wind":
            V, alpha, beta = xs["V"], xs["alpha"], xs["beta"]
            u_b, v_b, w_b = kin.body_velocity_from_wind(V, alpha, beta)
            phi, theta, psi = xs["phi"], xs["theta"], xs["psi"]
            dcm = kin.dcm_body_from_ned_euler(phi, theta, psi)
            attitude = {"phi": phi, "theta": theta, "psi": psi}
        else:
            u_b, v_b, w_b = xs["u"], xs["v"], xs["w"]
            V, alpha, beta = kin.wind_from_body_velocity(u_b, v_b, w_b)
            quat = [xs[k] for k in ("q0", "q1", "q2", "q3")]
            norm2 = quat[0] ** 2 + quat[1] ** 2 + quat[2] ** 2 + quat[3] ** 2
            dcm = kin.dcm_body_from_ned_quaternion(*quat) / norm2
            phi, theta, psi = kin.euler_from_quaternion(*quat)
            attitude = {"phi": phi, "theta": theta, "psi": psi, "quaternion_norm": ca.sqrt(norm2)}
        h = xs["h"]
        air = self.atmosphere(h)
        fs = FlightState(
            V=V, alpha=alpha, beta=beta, u=u_b, v=v_b, w=w_b, p=xs["p"], q=xs["q"], r=xs["r"], h=h,
            alpha_dot=alpha_dot, beta_dot=beta_dot, air=air, mach=V / air.speed_of_sound,
            dynamic_pressure=0.5 * air.density * V**2,
            controls={n: u[i] for i, n in enumerate(self.control_names)},
            parameters={n: p[i] for i, n in enumerate(self.parameter_names)},
            extra_states={n: xs[n] for n in self.extra_state_names}, attitude=attitude,
        )  # fmt: skip
        fs.g = self.gravity(h, fs)
        return fs, dcm

    def build(self, x, u, p):
        sym = self.symbol_type
        xs = {n: x[i] for i, n in enumerate(self.state_names)}
        pqr = ca.vertcat(xs["p"], xs["q"], xs["r"])
        alpha_dot = sym.sym("alpha_dot")
        beta_dot = sym.sym("beta_dot")
        fs, dcm = self.flight_state(x, u, p, alpha_dot, beta_dot)
        V, alpha, beta, u_b, v_b, w_b = fs.V, fs.alpha, fs.beta, fs.u, fs.v, fs.w
        phi, theta = fs.attitude["phi"], fs.attitude["theta"]
        mp = checked_mass_properties(self, fs)
        force, moment = checked_forces_and_moments(self, fs)

        velocity_body = ca.vertcat(u_b, v_b, w_b)
        gravity_body = mp.mass * ca.mtimes(dcm, ca.vertcat(0, 0, fs.g))
        uvw_dot = translational_acceleration(force + gravity_body, mp.mass, velocity_body, pqr)
        pqr_dot = self.angular_acceleration(fs, moment, mp)
        if pqr_dot is None:
            pqr_dot = angular_acceleration(moment, mp.inertia, pqr, mp.h_rotor)
        else:
            pqr_dot = as_column(pqr_dot, 3, f"model '{self.name}': angular_acceleration returns", sym)
        ned_dot = ca.mtimes(dcm.T, velocity_body)
        where = f"model '{self.name}': extra_state_derivatives"
        extra_dot = self.states.subset(self.extra_state_names).scalars(
            self.extra_state_derivatives(fs), where, sym
        )

        V_dot, alpha_dot_out, beta_dot_out = kin.wind_rates_from_body_accelerations(
            u_b, v_b, w_b, uvw_dot[0], uvw_dot[1], uvw_dot[2]
        )
        if self.layout == "wind":
            phi_dot, theta_dot, psi_dot = kin.euler_rates(phi, theta, xs["p"], xs["q"], xs["r"])
            rigid = [V_dot, alpha_dot_out, beta_dot_out, pqr_dot, phi_dot, theta_dot, psi_dot]
        else:
            quat = [xs[k] for k in ("q0", "q1", "q2", "q3")]
            quat_dot = kin.quaternion_rates(*quat, xs["p"], xs["q"], xs["r"])
            rigid = [uvw_dot, pqr_dot, *quat_dot]
        rigid += [ned_dot[0], ned_dot[1], -ned_dot[2]]
        xdot = ca.vertcat(*rigid, *[extra_dot[n] for n in self.extra_state_names])

        specific_force = force / (mp.mass * G0)
        climb_rate = -ned_dot[2]
        outputs = {
            "mach": fs.mach,
            "dynamic_pressure": fs.dynamic_pressure,
            "flight_path_angle": ca.asin(ca.fmin(ca.fmax(climb_rate / V, -1), 1)),
            "climb_rate": climb_rate,
            "load_factor": -specific_force[2],
            "lateral_load_factor": specific_force[1],
            "axial_load_factor": specific_force[0],
            "bank": phi,
            "density": fs.air.density,
            "speed_of_sound": fs.air.speed_of_sound,
            "u": u_b, "v": v_b, "w": w_b, "V": V, "alpha": alpha, "beta": beta,
        }  # fmt: skip
        outputs.update(fs.attitude)
        extra_names = [v.name for v in self.extra_output_variables()]
        where = f"model '{self.name}': extra_outputs"
        outputs.update(self.model_outputs.subset(extra_names).scalars(self.extra_outputs(fs), where, sym))

        # Implicit alpha_dot / beta_dot terms: the model's forces may depend on them; solve
        # z = g(z) exactly. They enter affinely, so one linear solve is exact.
        z = ca.vertcat(alpha_dot, beta_dot)
        z_out = ca.vertcat(alpha_dot_out, beta_dot_out)
        model_output_names = self.model_outputs.names
        y = ca.vertcat(*[outputs[n] for n in model_output_names])
        if ca.depends_on(ca.vertcat(xdot, y), z):
            jac = ca.jacobian(z_out, z)
            if ca.depends_on(jac, z):
                raise ModelError(
                    f"model '{self.name}': alpha_dot/beta_dot terms must enter the forces and moments "
                    "linearly (as in C_L_alphadot * alpha_dot * c / 2V)"
                )
            z0 = ca.substitute(z_out, z, ca.DM.zeros(2))
            z_solved = ca.solve(ca.DM.eye(2) - jac, z0) if sym is ca.MX else _solve2(ca.DM.eye(2) - jac, z0)
            xdot = ca.substitute(xdot, z, z_solved)
            y = ca.substitute(y, z, z_solved)
        outputs = {n: y[i] for i, n in enumerate(model_output_names)}
        return xdot, outputs


def _solve2(A, b):
    """Solve a 2x2 linear system symbolically (Cramer's rule)."""
    det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
    return ca.vertcat((b[0] * A[1, 1] - A[0, 1] * b[1]) / det, (A[0, 0] * b[1] - b[0] * A[1, 0]) / det)


def checked_mass_properties(model: RigidBodyAircraft, fs: FlightState) -> MassProperties:
    """``model.mass_properties(fs)`` with mass a scalar, inertia 3x3 and ``h_rotor`` None or a 3x1
    column; a :class:`ModelError` naming the model and the item otherwise."""
    mp = model.mass_properties(fs)
    where = f"model '{model.name}': mass_properties"
    if not isinstance(mp, MassProperties):
        raise ModelError(f"{where} must return MassProperties(mass, inertia, h_rotor), got {describe(mp)}")
    sym = model.symbol_type
    mass = as_column(mp.mass, 1, f"{where} returns the mass", sym, " (kg)")
    inertia = mp.inertia
    inertia = ca.DM(np.asarray(inertia, dtype=float)) if isinstance(inertia, np.ndarray) else inertia
    if not (isinstance(inertia, ca.SX | ca.MX | ca.DM) and inertia.shape == (3, 3)):
        raise ModelError(
            f"{where} returns the inertia as {describe(inertia)}; expected a 3x3 tensor (kg m^2)"
        )
    h_rotor = mp.h_rotor
    if h_rotor is not None:
        h_rotor = as_column(h_rotor, 3, f"{where} returns h_rotor", sym, " (kg m^2/s, body axes)")
    return MassProperties(mass, inertia, h_rotor)


def checked_forces_and_moments(model: RigidBodyAircraft, fs: FlightState) -> tuple:
    """``model.forces_and_moments(fs)`` as two 3x1 columns (force N, moment N m, body axes); a
    :class:`ModelError` naming the model and the item for any other shape."""
    result = model.forces_and_moments(fs)
    where = f"model '{model.name}': forces_and_moments"
    if not (isinstance(result, tuple | list) and len(result) == 2):
        raise ModelError(
            f"{where} must return (force, moment), each 3 body-axis components (N, N m); got {describe(result)}"
        )
    sym = model.symbol_type
    force = as_column(result[0], 3, f"{where} returns the force", sym, " (X, Y, Z in N, body axes)")
    moment = as_column(result[1], 3, f"{where} returns the moment", sym, " (L, M, N in N m, body axes)")
    return force, moment
