"""``JSBSimAircraft``: a JSBSim aircraft file as an ocp rigid-body model.

``ocp.load_model("jsbsim", aircraft="c172x")`` or the model name ``"jsbsim:c172x"``; ``aircraft`` is a
name in the JSBSim root folder (``jsbsim_root=``, ``$JSBSIM_ROOT``, or the installed ``jsbsim``
package's folder) or the path of an aircraft XML file. The file is read with the Python standard
library; JSBSim itself is not used.

States: ocp's wind layout (or quaternion), SI. Controls: the JSBSim pilot commands that the
aerodynamics depend on, normalized as ``fcs/*-cmd-norm`` (``elevator``, ``aileron``, ``rudder`` -1..1;
``flaps``, ``speedbrake``, ``spoiler``, ``gear`` 0..1), plus ``thrust`` (N): the engines are not
translated yet; the thrust, shared equally by the engines, acts along each thruster's axis at its
location. Parameters: mass, inertia and c.g. position of the aircraft as loaded (point masses and
full tanks as the file gives them). Atmosphere: ocp's ISA 1976 with the altitude taken as geometric
(as JSBSim's). Out of scope: ground reactions (the aircraft is airborne, weight-on-wheels 0), the
Earth's rotation and oblate gravity (flat Earth, g0), propulsion models, fuel burn.
"""

from __future__ import annotations

import os

import casadi as ca

from ocp.core.errors import InputError
from ocp.core.model import ReferenceGeometry, positive
from ocp.core.variables import Variable
from ocp.jsbsim.aircraft import COMMANDS, JSBSimData
from ocp.jsbsim.properties import AirData
from ocp.jsbsim.units import FT, IN, LBF, LBM, PSF, SLUG_FT2, SLUG_FT3
from ocp.physics.aircraft import FlightState, MassProperties, RigidBodyAircraft
from ocp.physics.atmosphere import AirState, isa
from ocp.physics.rigid_body import inertia_tensor

FCS_DYNAMICS = ("steady", "error")


def air_data(fs: FlightState) -> AirData:
    """The flight state in JSBSim units (ground at sea level: height above ground = altitude)."""
    a = fs.attitude
    return AirData(
        vt=fs.V / FT, alpha=fs.alpha, beta=fs.beta, p=fs.p, q=fs.q, r=fs.r,
        alphadot=fs.alpha_dot, betadot=fs.beta_dot, h_sl=fs.h / FT, h_agl=fs.h / FT,
        phi=a["phi"], theta=a["theta"], psi=a["psi"], rho=fs.air.density / SLUG_FT3,
        sound_speed=fs.air.speed_of_sound / FT, pressure=fs.air.pressure / PSF,
        temperature=fs.air.temperature * 1.8,
    )  # fmt: skip


class JSBSimAircraft(RigidBodyAircraft):
    """A conventional fixed-wing aircraft from a JSBSim XML file (see the module docstring)."""

    name = "jsbsim"
    name_option = "aircraft"
    description = (
        "JSBSim aircraft file translated to CasADi (aerodynamics, flight controls at steady state, "
        "mass; thrust as a control; no ground reactions, flat non-rotating Earth)"
    )
    source = "JSBSim aircraft XML (JSBSim-Team/jsbsim data), read by ocp.jsbsim"

    def __init__(self, layout: str = "wind", aircraft: str | os.PathLike = "c172x",
                 jsbsim_root: str | os.PathLike | None = None, fcs_dynamics: str = "steady",
                 **parameter_overrides: float):  # fmt: skip
        if fcs_dynamics not in FCS_DYNAMICS:
            raise InputError(f"fcs_dynamics must be one of {', '.join(FCS_DYNAMICS)}, not '{fcs_dynamics}'")
        self.data = JSBSimData(aircraft, jsbsim_root, fcs_dynamics)
        self.aircraft = str(aircraft)
        self.source = f"JSBSim aircraft '{self.data.title}' ({self.data.files.xml})"
        self.commands = self._used_commands()
        super().__init__(layout, **parameter_overrides)

    @property
    def default_trim_controls(self) -> tuple[str, ...]:
        """thrust, elevator, aileron, rudder (those the aircraft has); flaps etc. stay as set."""
        names = self._control_names()
        return tuple(c for c in ("thrust", "elevator", "aileron", "rudder") if c in names)

    @property
    def climb_control(self) -> str | None:
        return "thrust" if self.data.thrusters else None

    # --- declaration ---------------------------------------------------------------------------
    def _used_commands(self) -> list[str]:
        """The pilot commands the aerodynamics depend on (found by building them once)."""
        names = ["vt", "alpha", "beta", "p", "q", "r", "alphadot", "betadot", "h_sl", "h_agl", "phi",
                 "theta", "psi", "rho", "sound_speed", "pressure", "temperature"]  # fmt: skip
        air = AirData(**{n: ca.SX.sym(n) for n in names})
        symbols = {k: ca.SX.sym(k) for k in COMMANDS}
        force, moment, _ = self.data.forces(
            air, {COMMANDS[k][0]: symbols[k] for k in COMMANDS}, self.data.mass.cg
        )
        both = ca.vertcat(force, moment)
        return [k for k in COMMANDS if ca.depends_on(both, symbols[k])]

    def _control_names(self) -> list[str]:
        return [*(["thrust"] if self.data.thrusters else []), *self.commands]

    def control_variables(self) -> list[Variable]:
        out = []
        weight_n = self.data.mass.weight * LBM * 9.80665
        if self.data.thrusters:
            out.append(Variable("thrust", "N", f"total thrust of the {len(self.data.thrusters)} engine(s), "
                                "shared equally, along each thruster axis", lower=0.0, upper=weight_n,
                                nominal=0.1 * weight_n, default=0.05 * weight_n))  # fmt: skip
        for name in self.commands:
            prop, lo, hi, default, text = COMMANDS[name]
            out.append(
                Variable(name, "-", f"{text} ({prop})", lower=lo, upper=hi, nominal=0.5, default=default)
            )
        return out

    def parameter_variables(self) -> list[Variable]:
        mb = self.data.mass
        J = mb.inertia * SLUG_FT2
        cg = mb.cg * IN  # structural frame, m
        scale = max(J[0, 0], J[2, 2]) * 0.01
        return [
            positive("mass", "kg", "aircraft mass as loaded (empty, point masses, tank contents)", mb.weight * LBM),
            positive("Ixx", "kg m^2", "roll moment of inertia about the c.g., body axes", J[0, 0]),
            positive("Iyy", "kg m^2", "pitch moment of inertia about the c.g., body axes", J[1, 1]),
            positive("Izz", "kg m^2", "yaw moment of inertia about the c.g., body axes", J[2, 2]),
            Variable("Ixy", "kg m^2", "product of inertia integral(x y dm), body axes", default=-J[0, 1], nominal=scale),
            Variable("Ixz", "kg m^2", "product of inertia integral(x z dm), body axes", default=-J[0, 2], nominal=scale),
            Variable("Iyz", "kg m^2", "product of inertia integral(y z dm), body axes", default=-J[1, 2], nominal=scale),
            Variable("x_cg", "m", "c.g. ahead of the JSBSim structural origin (body x)", default=-cg[0], nominal=1.0),
            Variable("y_cg", "m", "c.g. right of the JSBSim structural origin (body y)", default=cg[1], nominal=1.0),
            Variable("z_cg", "m", "c.g. below the JSBSim structural origin (body z)", default=-cg[2], nominal=1.0),
        ]  # fmt: skip

    def reference_geometry(self) -> ReferenceGeometry:
        m = self.data.metrics
        return ReferenceGeometry(S=m.wingarea * FT**2, b=m.wingspan * FT, cbar=m.chord * FT)

    def atmosphere(self, h) -> AirState:
        return isa(h, geometric=True)

    # --- equations ------------------------------------------------------------------------------
    def cg_structural_in(self, parameters: dict) -> list:
        """The c.g. in JSBSim's structural frame (in) from the body-axis parameters (m)."""
        return [-parameters["x_cg"] / IN, parameters["y_cg"] / IN, -parameters["z_cg"] / IN]

    def mass_properties(self, fs: FlightState) -> MassProperties:
        p = fs.parameters
        J = inertia_tensor(p["Ixx"], p["Iyy"], p["Izz"], Ixy=p["Ixy"], Ixz=p["Ixz"], Iyz=p["Iyz"])
        return MassProperties(p["mass"], J)

    def jsbsim_forces(self, fs: FlightState, overrides: dict | None = None):
        """Aerodynamic force (lbf) and moment about the c.g. (lbf ft), body axes, and the property
        resolver: the translation in JSBSim units, for checks against JSBSim."""
        commands = {COMMANDS[k][0]: fs.controls[k] for k in self.commands}
        return self.data.forces(air_data(fs), commands, self.cg_structural_in(fs.parameters), overrides)

    def forces_and_moments(self, fs: FlightState):
        force_lbf, moment_lbfft, _ = self.jsbsim_forces(fs)
        force = force_lbf * LBF
        moment = moment_lbfft * (LBF * FT)
        if self.data.thrusters:
            cg_in = self.cg_structural_in(fs.parameters)
            share = fs.controls["thrust"] / len(self.data.thrusters)
            for thruster in self.data.thrusters:
                loc = thruster.location_in
                arm = ca.vertcat((cg_in[0] - loc[0]) * IN, (loc[1] - cg_in[1]) * IN, (cg_in[2] - loc[2]) * IN)
                f = share * ca.DM(thruster.direction)
                force = force + f
                moment = moment + ca.cross(arm, f)
        return force, moment

    def summary(self) -> dict:
        out = super().summary()
        out["aircraft"] = self.aircraft
        out["fcs_dynamics"] = self.data.fcs_dynamics
        return out
