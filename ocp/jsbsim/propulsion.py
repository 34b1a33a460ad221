"""JSBSim's propulsion (FGPropulsion): the engines and their thrusters of an aircraft file, with
their states (propeller RPM, turbine N2), the pilot's engine commands and the force and moment they
put on the aircraft, in JSBSim units.

Each ``<engine>`` names an engine file (piston, turboprop or turbine) and a ``<thruster>``
(propeller or direct). The throttle of engine i is JSBSim's ``fcs/throttle-cmd-norm[i]``, its position
``fcs/throttle-pos-norm[i]`` the command unless a flight-control component writes it (the F-16's
doubles it for the afterburner); the mixture likewise (``fcs/mixture-cmd-norm[i]``, which some
aircraft compute in a system: then it is no control). The commands are ganged (one ``throttle``
and one ``mixture`` for every engine) or, with ``engine_controls="separate"``, one per engine
(``throttle_1``, ``throttle_2``, ... numbered from 1 for JSBSim's engine 0, 1, ...).

A turboprop adds its gas generator's speed ``n1`` (%) to the propeller's ``rpm``
(:mod:`ocp.jsbsim.turboprop`). A constant-speed propeller adds the propeller control ``propeller`` (JSBSim's
``fcs/advance-cmd-norm[i]``, 0..1: the governor's RPM command from ``minrpm`` to ``maxrpm``) and
the governor state ``blade_angle`` (deg, JSBSim's ``propulsion/engine[i]/blade-angle`` between the
stops; see :mod:`ocp.jsbsim.propeller`).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ocp.jsbsim.files import AircraftFiles, Node, load_section
from ocp.jsbsim.piston import Piston
from ocp.jsbsim.propeller import GOVERNOR_GAIN, STOP_RATE, DirectThruster, Propeller
from ocp.jsbsim.properties import Resolver, normalize, pitot_total_pressure
from ocp.jsbsim.turbine import Turbine
from ocp.jsbsim.turboprop import TurboProp
from ocp.jsbsim.units import triplet

ENGINE_CONTROLS = ("ganged", "separate")
_ENGINES = {"piston_engine": Piston, "turbine_engine": Turbine, "turboprop_engine": TurboProp}
#: the engines that drive a propeller (a propeller-speed state)
PROPELLER_ENGINES = ("piston", "turboprop")
_THRUSTERS = {"propeller": Propeller, "direct": DirectThruster}
#: JSBSim's command (fcs/<command>-cmd-norm[i]) -> the ocp control it is
_CONTROL_OF_COMMAND = {"throttle": "throttle", "mixture": "mixture", "advance": "propeller"}


@dataclass
class EngineInputs:
    """What the engines read (JSBSim units): body air velocity (ft/s, 3x1), body rates relative to
    the air and to inertial space (rad/s, 3x1), density (slug/ft^3), pressure and total pressure
    (psf), temperature (R), speed of sound (ft/s), and the c.g. (structural frame, in)."""

    uvw: object
    pqr: object
    pqr_inertial: object
    rho: object
    pressure: object
    total_pressure: object
    temperature: object
    sound_speed: object
    cg_in: list


def total_pressure(pressure, mach):
    """FGAuxiliary's pitot total pressure (:func:`ocp.jsbsim.properties.pitot_total_pressure`)."""
    return pitot_total_pressure(pressure, mach)


class Engine:
    """One engine with its thruster; ``number`` counts from 1 (names), ``index`` from 0 (JSBSim)."""

    def __init__(self, node: Node, files: AircraftFiles, index: int):
        self.index = index
        doc = load_section(node, files, "engine")
        if doc.tag not in _ENGINES:
            raise doc.error(
                f"the engine type <{doc.tag}> is not translated (piston_engine, turboprop_engine, turbine_engine); "
                "use propulsion='thrust' (model name jsbsim:aircraft=NAME,propulsion=thrust)"
            )
        self.engine = _ENGINES[doc.tag](doc, index)
        local = node.find("thruster")
        if local is None:
            raise node.error("an <engine> without a <thruster>")
        thruster = load_section(local, files, "engine")
        if thruster.tag not in _THRUSTERS:
            raise thruster.error(f"the thruster type <{thruster.tag}> is not translated (propeller, direct)")
        location = triplet(local.require("location"), "IN")
        self.thruster = _THRUSTERS[thruster.tag](thruster, location, index, local)
        if (self.engine.kind in PROPELLER_ENGINES) != (self.thruster.kind == "propeller"):
            raise thruster.error(
                f"a {self.engine.kind} engine with a {thruster.tag} thruster is not translated; use "
                "propulsion='thrust' (model name jsbsim:aircraft=NAME,propulsion=thrust)"
            )
        self.node = node


class Propulsion:
    """The engines of a ``<propulsion>`` section."""

    def __init__(self, node: Node, files: AircraftFiles, engine_controls: str = "ganged"):
        self.engines = [Engine(e, files, i) for i, e in enumerate(node.findall("engine"))]
        self.engine_controls = engine_controls
        self.node = node

    def _suffix(self, engine: Engine) -> str:
        return "" if len(self.engines) == 1 else f"_{engine.index + 1}"

    def state_name(self, engine: Engine) -> str:
        return ("rpm" if engine.engine.kind in PROPELLER_ENGINES else "n2") + self._suffix(engine)

    def spool_name(self, engine: Engine) -> str | None:
        """A turboprop's gas-generator speed state (``n1``), else None."""
        spool = getattr(engine.engine, "SPOOL", None)
        return spool + self._suffix(engine) if spool else None

    def torque_name(self, engine: Engine) -> str | None:
        """A turboprop's propeller-torque output (``torque``), else None."""
        return "torque" + self._suffix(engine) if engine.engine.kind == "turboprop" else None

    @staticmethod
    def governed(engine: Engine) -> bool:
        """Whether the engine drives a constant-speed propeller (a governor state and control)."""
        return getattr(engine.thruster, "constant_speed", False)

    def governor_name(self, engine: Engine) -> str | None:
        """The governor state of a constant-speed propeller (``blade_angle``), else None."""
        return "blade_angle" + self._suffix(engine) if self.governed(engine) else None

    def state_names(self, engine: Engine) -> list[str]:
        """The engine's states: its (propeller's) speed, a turboprop's N1, then the governor of a
        constant-speed propeller."""
        spool = [self.spool_name(engine)] if self.spool_name(engine) else []
        return [self.state_name(engine), *spool] + (
            [self.governor_name(engine)] if self.governed(engine) else []
        )

    def control_name(self, kind: str, engine: Engine) -> str:
        return kind if self.engine_controls == "ganged" else f"{kind}_{engine.index + 1}"

    def command_kinds(self, engine: Engine) -> list[str]:
        """The commands the engine reads: its own (throttle, a piston's mixture) and the
        propeller control (``advance``) of a constant-speed propeller."""
        return [*engine.engine.COMMANDS, *(["advance"] if self.governed(engine) else [])]

    def register(self, resolver: Resolver):
        """The engines' properties; called after the systems are registered. FGFCS sets each
        engine's throttle (and mixture and propeller) position to its command before the systems
        run, so a position no component writes reads the command."""
        for e in self.engines:
            e.engine.register(resolver)
            for kind in self.command_kinds(e):
                pos = f"fcs/{kind}-pos-norm[{e.index}]"
                if normalize(pos) not in resolver.definitions:
                    cmd = f"fcs/{kind}-cmd-norm[{e.index}]"
                    resolver.define(
                        pos, lambda r, cmd=cmd, e=e: r.get(cmd, e.node), e.node, f"the command {cmd}"
                    )

    def mixture_is_computed(self, resolver: Resolver, engine: Engine) -> bool:
        """Whether a flight-control or system component writes the engine's mixture command (a
        component that writes only the position, as the c310's automatic mixture control from
        the command, leaves the command a control)."""
        return normalize(f"fcs/mixture-cmd-norm[{engine.index}]") in resolver.definitions

    def commands(self, controls: dict, computed_mixture: set) -> dict:
        """JSBSim command properties from the ocp engine controls (``{name: value}``)."""
        out = {}
        for e in self.engines:
            for kind in self.command_kinds(e):
                if kind != "mixture" or e.index not in computed_mixture:
                    out[f"fcs/{kind}-cmd-norm[{e.index}]"] = controls[
                        self.control_name(_CONTROL_OF_COMMAND[kind], e)
                    ]
        return out

    @staticmethod
    def _position(resolver: Resolver, what: str, engine: Engine, node: Node):
        pos = normalize(f"fcs/{what}-pos-norm[{engine.index}]")
        if pos in resolver.definitions:
            return resolver.get(pos, node)
        return resolver.get(f"fcs/{what}-cmd-norm[{engine.index}]", node)

    def throttle_position(self, resolver: Resolver, engine: Engine):
        return self._position(resolver, "throttle", engine, engine.node)

    def positions(self, resolver: Resolver, engine: Engine) -> dict:
        """The positions of the engine's own commands (throttle, a piston's mixture)."""
        return {kind: self._position(resolver, kind, engine, engine.node) for kind in engine.engine.COMMANDS}

    def advance_position(self, resolver: Resolver, engine: Engine):
        """The propeller control's position (``fcs/advance-pos-norm[i]``, else the command)."""
        return self._position(resolver, "advance", engine, engine.node)

    def evaluate(self, resolver: Resolver, env: EngineInputs, states: dict) -> dict:
        """Force (lbf) and moment about the c.g. (lbf ft), body axes, the derivatives of the engine
        states, and per-engine records (thrust lbf, power, ...)."""
        force, moment = ca.DM.zeros(3), ca.DM.zeros(3)
        derivatives, records = {}, []
        for e in self.engines:
            x = states[self.state_name(e)]
            positions = self.positions(resolver, e)
            throttle = positions["throttle"]
            if e.engine.kind in PROPELLER_ENGINES:
                engine_rpm = x * e.thruster.gear_ratio
                spool = self.spool_name(e)
                n1 = states[spool] if spool else None
                power = e.engine.shaft_power(engine_rpm, positions, n1, resolver, env)
                if spool:
                    derivatives[spool] = e.engine.n1_rate(n1, throttle)
                pitch, governor = e.thruster.min_pitch, {}
                if self.governed(e):
                    state = states[self.governor_name(e)]
                    advance = self.advance_position(resolver, e)
                    pitch = e.thruster.blade_angle(state)
                    governor = {"rpm_command": e.thruster.rpm_command(advance),
                                "governor_rate": e.thruster.governor_rate(x, state, advance)}  # fmt: skip
                out = e.thruster.evaluate(x, power["power"], env, pitch)
                derivatives[self.state_name(e)] = out["rpm_dot"]
                if governor:
                    derivatives[self.governor_name(e)] = governor["governor_rate"]
                record = {**power, **out, **governor, "engine_rpm": engine_rpm, "blade_angle": pitch,
                          "torque": power["power"] / ca.fmax(2.0 * np.pi * x / 60.0, 0.01)}  # fmt: skip
            else:
                turbine = e.engine.evaluate(x, throttle, resolver, env)
                out = e.thruster.evaluate(turbine["thrust"], env)
                derivatives[self.state_name(e)] = turbine["n2_dot"]
                record = {**out, "n2": x}
            force = force + out["force"]
            moment = moment + out["moment"]
            records.append(record)
        return {"force": force, "moment": moment, "derivatives": derivatives, "engines": records}

    def steady_states(self, resolver: Resolver, env: EngineInputs) -> dict:
        """The engine states at their equilibrium (trim's guess): N2 at its target; the propeller
        speed at the highest stable root of the torque balance on a grid of speeds (linear
        interpolation between grid points). A constant-speed propeller turns at its RPM command
        with the blade angle whose torque balance crosses zero on a grid of angles, or, when the
        engine cannot hold the command even at a stop, rests on that stop at its own root."""
        out = {}
        for e in self.engines:
            name = self.state_name(e)
            positions = self.positions(resolver, e)
            throttle = positions["throttle"]
            if e.engine.kind not in PROPELLER_ENGINES:
                out[name] = e.engine.target_n2(throttle)
                continue
            spool, n1 = self.spool_name(e), None
            if spool:
                n1 = out[spool] = e.engine.target_n1(throttle)

            def engine_power(engine_rpm, e=e, positions=positions, n1=n1):
                return e.engine.shaft_power(engine_rpm, positions, n1, resolver, env)["power"]

            prop = e.thruster
            if not self.governed(e):
                out[name] = self._rpm_root(e, engine_power, env, prop.min_pitch)
                continue
            command = prop.rpm_command(self.advance_position(resolver, e))
            power = engine_power(command * prop.gear_ratio)
            angles = np.linspace(prop.min_pitch, prop.max_pitch, 9)
            dots = [prop.rpm_rate(command, power, env, float(a)) for a in angles]
            pitch = _crossing(angles, dots, ca.SX(0.5 * (prop.min_pitch + prop.max_pitch)))
            rpm = command
            for stop, beyond in ((prop.min_pitch, dots[0] <= 0), (prop.max_pitch, dots[-1] >= 0)):
                at_stop = self._rpm_root(e, engine_power, env, stop, points=20)
                rpm = ca.if_else(beyond, at_stop, rpm)
                pitch = ca.if_else(beyond, stop + GOVERNOR_GAIN * (at_stop - command) / STOP_RATE, pitch)
            out[name] = rpm
            out[self.governor_name(e)] = pitch
        return out

    def _rpm_root(self, e: Engine, engine_power, env: EngineInputs, pitch: float, points: int = 40):
        """The highest stable root of the torque balance (RPM) at a blade angle (deg);
        ``engine_power(engine RPM)`` gives the engine's power (ft lbf/s)."""
        gear, top = e.thruster.gear_ratio, e.engine.top_rpm(e.thruster)
        low = e.engine.scan_low_rpm(e.thruster)
        grid = np.linspace(low, 1.6 * top, points)
        dots = [e.thruster.rpm_rate(float(rpm), engine_power(rpm * gear), env, pitch) for rpm in grid]
        return _crossing(grid, dots, ca.SX(0.8 * top))

    def governor_bounds(self, engine: Engine) -> tuple:
        """(lower, upper, nominal, default, unit, description) of a governor state (deg)."""
        prop = engine.thruster
        margin = 10.0  # deg: room beyond the stops for the state of a propeller resting on one
        return (prop.min_pitch - margin, prop.max_pitch + margin, max(abs(prop.max_pitch), 1.0),
                0.5 * (prop.min_pitch + prop.max_pitch), "deg",
                f"governor of engine {engine.index}'s constant-speed propeller: the blade angle (JSBSim "
                f"propulsion/engine[{engine.index}]/blade-angle) between the stops {prop.min_pitch:g} and "
                f"{prop.max_pitch:g} deg; beyond them the blade rests on the stop")  # fmt: skip

    def bounds(self, engine: Engine, name: str) -> tuple:
        """(lower, upper, nominal, default, unit, description) of the engine state ``name``."""
        if name == self.governor_name(engine):
            return self.governor_bounds(engine)
        if name == self.spool_name(engine):
            t = engine.engine
            return (0.0, 1.2 * t.max_n1, t.max_n1, t.target_n1(0.7), "%",
                    f"gas-generator speed N1 of engine {engine.index} (JSBSim propulsion/engine[{engine.index}]/n1)")  # fmt: skip
        return self.state_bounds(engine)

    def state_bounds(self, engine: Engine) -> tuple:
        """(lower, upper, nominal, default, unit, description) of an engine's speed state."""
        if engine.engine.kind in PROPELLER_ENGINES:
            top_engine = engine.engine.top_rpm(engine.thruster)  # the propeller's RPM
            return (0.0, 1.6 * top_engine, top_engine, 0.85 * top_engine, "RPM",
                    f"propeller speed of engine {engine.index} (JSBSim propulsion/engine[{engine.index}]/propeller-rpm)")  # fmt: skip
        t = engine.engine
        return (0.0, 1.2 * t.max_n2, t.max_n2, t.idle_n2 + 0.7 * (t.max_n2 - t.idle_n2), "%",
                f"high-pressure spool speed N2 of engine {engine.index} (JSBSim propulsion/engine[{engine.index}]/n2)")  # fmt: skip


def _crossing(grid, values: list, default):
    """The last downward zero crossing (positive, then not) of ``values`` along ``grid``, linear
    between grid points; ``default`` when there is none."""
    root = default
    for k in range(len(grid) - 1):
        a, b = values[k], values[k + 1]
        crossing = grid[k] + (grid[k + 1] - grid[k]) * a / ca.if_else(a - b != 0, a - b, 1.0)
        root = ca.if_else(ca.logic_and(a > 0, b <= 0), crossing, root)
    return root
