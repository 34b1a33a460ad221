"""``JSBSimAircraft``: a JSBSim aircraft file as an ocp rigid-body model.

``ocp.load_model("jsbsim", aircraft="c172x")`` or the model name ``"jsbsim:c172x"``; ``aircraft`` is a
name in the JSBSim root folder (``jsbsim_root=``, ``$JSBSIM_ROOT``, or the installed ``jsbsim``
package's folder) or the path of an aircraft XML file. The file is read with the Python standard
library; JSBSim itself is not used.

States: ocp's wind layout (or quaternion), SI, then one state per engine: the propeller speed
``rpm`` (RPM) of a piston engine, the spool speed ``n2`` (%) of a turbine (``rpm_1``, ``n2_2``, ...
with several engines), then one lag state per acceleration the flight controls read
(:mod:`ocp.jsbsim.accelerations`, e.g. the F-16's ``n_pilot_z``). Controls: the JSBSim pilot
commands that the aerodynamics depend on, normalized as ``fcs/*-cmd-norm`` (``elevator``, ``aileron``, ``rudder`` -1..1; ``flaps``,
``speedbrake``, ``spoiler``, ``gear`` 0..1), and the engine commands ``throttle`` (0..1) and, for a
piston engine whose mixture no system sets, ``mixture`` (0..1), ganged or per engine
(``engine_controls="separate"``: ``throttle_1``, ...). With ``propulsion="thrust"`` the engines are
replaced by one control ``thrust`` (N), shared equally along each thruster's axis. Parameters:
mass, inertia and c.g. position of the aircraft as loaded (point masses and full tanks as the file
gives them). Atmosphere: ocp's ISA 1976 with the altitude taken as geometric (as JSBSim's). Out of
scope: ground reactions (the aircraft is airborne, weight-on-wheels 0), the Earth's rotation and
oblate gravity (flat Earth, g0), fuel burn. Data envelope: the breakpoint ranges of the tables the
forces use (:mod:`ocp.jsbsim.envelope`), as the states' and outputs' ``valid_lower``/``valid_upper``.
With ``fcs_dynamics="states"`` the dynamic flight-control components the forces reach are states
too (:mod:`ocp.jsbsim.fcs_states`).
"""

from __future__ import annotations

import os
from pathlib import Path

import casadi as ca

from ocp.core.errors import InputError
from ocp.core.model import ReferenceGeometry, positive
from ocp.core.variables import Variable
from ocp.jsbsim import accelerations, engine_properties, fcs_states
from ocp.jsbsim.aero import LIFT_LAGGED
from ocp.jsbsim.aircraft import COMMANDS, JSBSimData
from ocp.jsbsim.envelope import Bound, data_envelope, table_nodes
from ocp.jsbsim.mass import SLUGTOLB
from ocp.jsbsim.properties import AirData
from ocp.jsbsim.propulsion import ENGINE_CONTROLS, EngineInputs, total_pressure
from ocp.jsbsim.units import FT, IN, LBF, LBM, PSF, SLUG_FT2, SLUG_FT3
from ocp.physics.aircraft import FlightState, MassProperties, RigidBodyAircraft
from ocp.physics.atmosphere import AirState, isa
from ocp.physics.rigid_body import inertia_tensor

FCS_DYNAMICS = ("steady", "states", "error")
PROPULSION = ("engines", "thrust")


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
        "mass, piston (also supercharged), turboprop and turbine engines with their propellers; no ground "
        "reactions, flat non-rotating Earth)"
    )
    source = "JSBSim aircraft XML (JSBSim-Team/jsbsim data), read by ocp.jsbsim"

    def __init__(self, layout: str = "wind", aircraft: str | os.PathLike = "c172x",
                 jsbsim_root: str | os.PathLike | None = None, fcs_dynamics: str = "steady",
                 propulsion: str = "engines", engine_controls: str = "ganged",
                 **parameter_overrides: float):  # fmt: skip
        for option, given, allowed in (("fcs_dynamics", fcs_dynamics, FCS_DYNAMICS),
                                       ("propulsion", propulsion, PROPULSION),
                                       ("engine_controls", engine_controls, ENGINE_CONTROLS)):  # fmt: skip
            if given not in allowed:
                raise InputError(f"{option} must be one of {', '.join(allowed)}, not '{given}'")
        self.data = JSBSimData(aircraft, jsbsim_root, fcs_dynamics, propulsion, engine_controls)
        self.engines = self.data.engines
        self._cache = None
        self._first_pass = None  # (flight state, propulsion, resolver) when the engines ran first
        self.aircraft = str(aircraft)
        self.source = f"JSBSim aircraft '{self.data.title}' ({self.data.files.xml})"
        self.commands = self._used_commands()
        super().__init__(layout, **parameter_overrides)

    @property
    def default_trim_controls(self) -> tuple[str, ...]:
        """The throttle(s) (or thrust), elevator, aileron, rudder (those the aircraft has); flaps,
        mixture etc. stay as set."""
        names = self._control_names()
        throttles = [n for n in names if n == "thrust" or n.startswith("throttle")]
        return tuple(throttles + [c for c in ("elevator", "aileron", "rudder") if c in names])

    @property
    def climb_control(self) -> str | None:
        names = self._control_names()
        return next((n for n in names if n == "thrust" or n.startswith("throttle")), None)

    # --- declaration ---------------------------------------------------------------------------
    def _used_commands(self) -> list[str]:
        """The pilot commands the aerodynamics depend on (found by building them once)."""
        names = ["vt", "alpha", "beta", "p", "q", "r", "alphadot", "betadot", "h_sl", "h_agl", "phi",
                 "theta", "psi", "rho", "sound_speed", "pressure", "temperature"]  # fmt: skip
        air = AirData(**{n: ca.SX.sym(n) for n in names})
        symbols = {k: ca.SX.sym(k) for k in COMMANDS}
        lag = {prop: ca.SX.sym(prop) for prop in accelerations.FROM_FORCES}
        engine_states = {
            prop: ca.SX.sym(prop) for prop in engine_properties.state_properties(self.engines, {})
        }
        outputs = engine_properties.output_symbols(self.engines)
        commands = {COMMANDS[k][0]: symbols[k] for k in COMMANDS}
        engines = self.engines.engines if self.engines is not None else []
        probe = self.data.resolver(air, commands, self.data.mass.cg, {})
        self.computed_mixture = {e.index for e in engines if self.engines.mixture_is_computed(probe, e)}
        if self.engines is not None:  # the engine commands, which the aerodynamics may read too
            engine_controls = {v.name: ca.SX.sym(v.name) for v in self._engine_controls()}
            commands.update(self.engines.commands(engine_controls, self.computed_mixture))
        force, moment, found = self.data.forces(
            air, commands, self.data.mass.cg, {**lag, **engine_states, **outputs}
        )
        rates = ca.vertcat(air.alphadot, air.betadot)
        lift_lagged = [prop for prop, now in LIFT_LAGGED.items()
                       if prop in found.cache and ca.depends_on(found.get(now, self.data.document), rates)]  # fmt: skip
        if lift_lagged:
            lag.update({prop: ca.SX.sym(prop) for prop in lift_lagged})  # the previous frame's, as lag states
            force, moment, found = self.data.forces(
                air, commands, self.data.mass.cg, {**lag, **engine_states, **outputs}
            )
        self.fcs_declared = dict(found.fcs_declared)  # fcs_dynamics="states": the states the forces reach
        # with fcs_dynamics="states" a command may act through a flight-control state's rate only
        both = ca.vertcat(force, moment, *found.fcs_rates.values())
        #: engine outputs the aerodynamics read (the engines are then evaluated first)
        self.engine_outputs_used = [prop for prop, sym in outputs.items() if ca.depends_on(both, sym)]
        used = [k for k in COMMANDS if ca.depends_on(both, symbols[k])]
        #: the accelerations the flight controls read (each a lag state, ocp.jsbsim.accelerations)
        self.lagged = [prop for prop in lag if ca.depends_on(both, lag[prop])]
        self._lag_symbols = {prop: lag[prop] for prop in self.lagged} | engine_states | outputs
        self._find_envelope(air, commands)
        return used

    def _find_envelope(self, air: AirData, commands: dict):
        """The data envelope (:mod:`ocp.jsbsim.envelope`) from the tables that the forces and the
        engines translate, built once with symbolic inputs (``commands``: the pilot's and the
        engines' command properties as symbols)."""
        roots = [self.data.aero_node]
        for e in self.engines.engines if self.engines is not None else []:
            roots.extend(getattr(e.engine, "functions", {}).values())
        _, _, resolver = self.data.forces(air, commands, self.data.mass.cg, self._lag_symbols)
        if self.engines is not None:
            v = ca.SX.sym("v", 3)
            env = EngineInputs(uvw=v, pqr=v, pqr_inertial=v, rho=air.rho, pressure=air.pressure,
                               total_pressure=air.pressure, temperature=air.temperature,
                               sound_speed=air.sound_speed, cg_in=list(self.data.mass.cg))  # fmt: skip
            states = {n: ca.SX.sym(n) for e in self.engines.engines for n in self.engines.state_names(e)}
            self.engines.evaluate(resolver, env, states)
            for name, declared in resolver.fcs_declared.items():  # states the engines reach too
                self.fcs_declared.setdefault(name, declared)
        m = self.data.metrics
        self.envelope_bounds = data_envelope(resolver.tables, table_nodes(*roots), m.incidence, m.wingspan)
        for e in self.engines.engines if self.engines is not None else []:
            if e.engine.kind == "turboprop" and e.engine.ielu_max_torque > 0:  # the IELU, not translated
                name = self.engines.torque_name(e)
                self.envelope_bounds[name] = Bound(name, upper=e.engine.ielu_max_torque * LBF * FT,
                                                   upper_source=f"ielumaxtorque at {e.engine.ielu_where}: JSBSim's "
                                                   "IELU lowers the throttle above it (not translated)")  # fmt: skip
        self.envelope = {name: (b.lower, b.upper) for name, b in self.envelope_bounds.items()}

    def _engine_controls(self) -> list[Variable]:
        """The throttle and mixture commands (JSBSim fcs/throttle-cmd-norm[i], mixture-cmd-norm[i])."""
        if self.engines is None:
            return []
        out = {}
        for e in self.engines.engines:
            name = self.engines.control_name("throttle", e)
            which = "every engine" if self.engines.engine_controls == "ganged" else f"engine {e.index}"
            out.setdefault(name, Variable(name, "-", f"throttle command of {which}, 0..1 (fcs/throttle-cmd-norm)",
                                          lower=0.0, upper=1.0, nominal=0.5, default=0.7))  # fmt: skip
        for e in self.engines.engines:
            if "mixture" in e.engine.COMMANDS and e.index not in self.computed_mixture:
                name = self.engines.control_name("mixture", e)
                out.setdefault(name, Variable(name, "-", "mixture command, 0..1 (fcs/mixture-cmd-norm; 1 as "
                                              "JSBSim sets it for a running engine)", lower=0.0, upper=1.0,
                                              nominal=0.5, default=1.0))  # fmt: skip
        for e in self.engines.engines:
            if self.engines.governed(e):
                prop, name = e.thruster, self.engines.control_name("propeller", e)
                out.setdefault(name, Variable(name, "-", "propeller (governor) control, 0..1 (fcs/advance-cmd-norm): "
                                              f"RPM command {prop.min_rpm:g} + {prop.max_rpm - prop.min_rpm:g} x "
                                              "control (1, maximum RPM, by default; JSBSim's default is 0)",
                                              lower=0.0, upper=1.0, nominal=0.5, default=1.0))  # fmt: skip
        return list(out.values())

    def _control_names(self) -> list[str]:
        thrust = ["thrust"] if self.data.thrusters and self.engines is None else []
        return [*thrust, *(v.name for v in self._engine_controls()), *self.commands]

    def control_variables(self) -> list[Variable]:
        out = []
        weight_n = self.data.mass.weight * LBM * 9.80665
        out.extend(self._engine_controls())
        if self.data.thrusters and self.engines is None:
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

    def _commands(self, controls: dict) -> dict:
        commands = {COMMANDS[k][0]: controls[k] for k in self.commands}
        if self.engines is not None:
            commands.update(self.engines.commands(controls, self.computed_mixture))
        return commands

    def jsbsim_forces(self, fs: FlightState, overrides: dict | None = None):
        """Aerodynamic force (lbf) and moment about the c.g. (lbf ft), body axes, and the property
        resolver: the translation in JSBSim units, for checks against JSBSim."""
        commands = self._commands(fs.controls)
        lagged = {prop: fs.extra_states[accelerations.LAGGED[prop][0]] * accelerations.LAGGED[prop][2]
                  for prop in self.lagged}  # fmt: skip
        fcs = {name: fs.extra_states[name] for name in self.fcs_declared} if self.fcs_declared else None
        given = {**engine_properties.state_properties(self.engines, fs.extra_states), **lagged}
        mass_lb = fs.parameters["mass"] / LBM  # the mass as loaded, a parameter
        given.update({"inertia/weight-lbs": mass_lb, "inertia/mass-slugs": mass_lb / SLUGTOLB})
        cg = self.cg_structural_in(fs.parameters)
        if self.engine_outputs_used:  # the engines first, with their own resolver, as JSBSim runs them
            first = self.data.resolver(air_data(fs), commands, cg, {**given, **(overrides or {})}, fcs)
            prop = self.engines.evaluate(first, self.engine_inputs(fs), fs.extra_states)
            given.update(engine_properties.output_properties(self.engines, prop))
            self._first_pass = (fs, prop, first)
        return self.data.forces(air_data(fs), commands, cg, {**given, **(overrides or {})}, fcs)

    def engine_inputs(self, fs: FlightState) -> EngineInputs:
        """The engines' inputs from a flight state (JSBSim units; the inertial rates are the body
        rates, the Earth being flat and at rest)."""
        air = air_data(fs)
        pqr = ca.vertcat(fs.p, fs.q, fs.r)
        return EngineInputs(
            uvw=ca.vertcat(fs.u, fs.v, fs.w) / FT, pqr=pqr, pqr_inertial=pqr, rho=air.rho,
            pressure=air.pressure, total_pressure=total_pressure(air.pressure, fs.mach),
            temperature=air.temperature, sound_speed=air.sound_speed, cg_in=self.cg_structural_in(fs.parameters),
        )  # fmt: skip

    def jsbsim_propulsion(self, fs: FlightState, resolver=None) -> dict:
        """The engines' force (lbf), moment (lbf ft), state derivatives and records (JSBSim units)."""
        if resolver is None:
            resolver = self.jsbsim_forces(fs)[2]
        return self.engines.evaluate(resolver, self.engine_inputs(fs), fs.extra_states)

    def _evaluate(self, fs: FlightState):
        """Aerodynamic and propulsive terms of one flight state, built once for the force, moment,
        state derivative and output hooks that the assembly calls in turn."""
        if self._cache is not None and self._cache[0] is fs:
            return self._cache[1]
        force_lbf, moment_lbfft, resolver = self.jsbsim_forces(fs)
        first = self._first_pass
        if first is not None and first[0] is fs:  # the engines ran first (their outputs reach the forces)
            prop = first[1]
            for table in ("fcs_rates", "fcs_steady"):  # the states only the engines reach
                setattr(resolver, table, {**getattr(first[2], table), **getattr(resolver, table)})
        else:
            prop = self.jsbsim_propulsion(fs, resolver) if self.engines is not None else None
        self._cache = (fs, (force_lbf, moment_lbfft, prop, resolver))
        return self._cache[1]

    def forces_and_moments(self, fs: FlightState):
        force_lbf, moment_lbfft, prop, _ = self._evaluate(fs)
        if prop is not None:
            force_lbf = force_lbf + prop["force"]
            moment_lbfft = moment_lbfft + prop["moment"]
        force = force_lbf * LBF
        moment = moment_lbfft * (LBF * FT)
        if self.data.thrusters and self.engines is None:
            cg_in = self.cg_structural_in(fs.parameters)
            share = fs.controls["thrust"] / len(self.data.thrusters)
            for thruster in self.data.thrusters:
                loc = thruster.location_in
                arm = ca.vertcat((cg_in[0] - loc[0]) * IN, (loc[1] - cg_in[1]) * IN, (cg_in[2] - loc[2]) * IN)
                f = share * ca.DM(thruster.direction)
                force = force + f
                moment = moment + ca.cross(arm, f)
        return force, moment

    # --- engine states ------------------------------------------------------------------------
    def extra_state_variables(self) -> list[Variable]:
        out = []
        for e in self.engines.engines if self.engines is not None else []:
            for name in self.engines.state_names(e):
                lo, hi, nominal, default, unit, text = self.engines.bounds(e, name)
                out.append(Variable(name, unit, text, lower=lo, upper=hi, nominal=nominal, default=default))
        out += [Variable(**accelerations.state_variable_fields(prop)) for prop in self.lagged]
        out += [Variable(name, "-", description, nominal=nominal, default=0.0)
                for name, (description, nominal) in self.fcs_declared.items()]  # fmt: skip
        return out

    def extra_state_derivatives(self, fs: FlightState) -> dict:
        out = dict(self._evaluate(fs)[2]["derivatives"]) if self.engines is not None else {}
        if self.lagged:
            force, moment = self.forces_and_moments(fs)
            mp = self.mass_properties(fs)
            w = ca.vertcat(fs.p, fs.q, fs.r)
            pqr_dot = ca.solve(mp.inertia, moment - ca.cross(w, mp.inertia @ w))
            now = accelerations.values(ca.vertsplit(force / mp.mass), ca.vertsplit(w), ca.vertsplit(pqr_dot),
                                       self._eye_arm(fs.parameters))  # fmt: skip
            for prop, current in LIFT_LAGGED.items():
                if prop in self.lagged:
                    now[prop] = self._evaluate(fs)[3].get(current, self.data.document)
            for prop in self.lagged:
                name = accelerations.LAGGED[prop][0]
                out[name] = (now[prop] - fs.extra_states[name]) / accelerations.LAG_TIME_S
        if self.fcs_declared:
            rates = self._evaluate(fs)[3].fcs_rates
            out.update({name: rates[name] for name in self.fcs_declared})
        return out

    def _eye_arm(self, parameters: dict) -> list:
        """The eye point from the c.g., body axes, m."""
        eye, cg = self.data.metrics.eyepoint, self.cg_structural_in(parameters)
        return [(cg[0] - eye[0]) * IN, (eye[1] - cg[1]) * IN, (cg[2] - eye[2]) * IN]

    def extra_output_variables(self) -> list[Variable]:
        if self.engines is None:
            return []
        weight_n = self.data.mass.weight * LBM * 9.80665
        out = [Variable("thrust" + self.engines._suffix(e), "N", f"thrust of engine {e.index} along its axis "
                        f"(JSBSim propulsion/engine[{e.index}]/thrust-lbs)", nominal=0.1 * weight_n)
               for e in self.engines.engines]  # fmt: skip
        for e in self.engines.engines:
            if self.engines.torque_name(e) is not None:
                limit = e.engine.ielu_max_torque
                note = (f"; JSBSim's IELU, not translated, lowers the throttle above {limit * LBF * FT:.6g} N m"
                        if limit > 0 else "")  # fmt: skip
                out.append(Variable(self.engines.torque_name(e), "N m", f"propeller shaft torque of engine "
                                    f"{e.index}, power over propeller speed{note}", nominal=0.01 * weight_n))  # fmt: skip
        return out

    def extra_outputs(self, fs: FlightState) -> dict:
        if self.engines is None:
            return {}
        records = self._evaluate(fs)[2]["engines"]
        out = {}
        for e, r in zip(self.engines.engines, records, strict=True):
            out["thrust" + self.engines._suffix(e)] = r["thrust"] * LBF
            if self.engines.torque_name(e) is not None:
                out[self.engines.torque_name(e)] = r["torque"] * LBF * FT
        return out

    def steady_model_states(self, state, controls) -> dict:
        """The engine states at equilibrium for the controls and the accelerations the flight
        controls read at the steady state of ``state`` (trim's guess), parameters at their defaults."""
        out = {}
        if self.lagged:
            out.update(accelerations.steady_values(self, state, controls))
        if self.fcs_declared:
            out.update(fcs_states.steady_values(self, state, controls, out))
        if self.engines is not None:
            x = ca.vertcat(*[out.get(n, state[n]) for n in self.state_names])  # with the settled states
            u = ca.vertcat(*[controls[n] for n in self.control_names])
            fs, _ = self.flight_state(x, u, ca.DM(self.parameters.to_array({})), 0.0, 0.0)
            out.update(self.engines.steady_states(self.jsbsim_forces(fs)[2], self.engine_inputs(fs)))
        if any(prop in self.lagged for prop in LIFT_LAGGED):  # last: the lift of the settled state
            out.update(accelerations.steady_lift_lags(self, state, controls, out))
        return out

    @property
    def label(self) -> str:
        return f"{self.name}:{Path(self.aircraft).stem}"

    def summary(self) -> dict:
        out = super().summary()
        out["aircraft"] = self.aircraft
        out["fcs_dynamics"] = self.data.fcs_dynamics
        out["propulsion"] = "thrust" if self.engines is None else "engines"
        out["data_envelope"] = {name: b.to_dict() for name, b in self.envelope_bounds.items()}
        return out
