"""JSBSim thrusters: the propeller (FGPropeller) and the direct thruster (FGThruster), in JSBSim
units (lbf, ft, slug, s, RPM).

A propeller's speed is a state: ``d(RPM)/dt = 60 (P_engine - P_required) / (2 pi omega Ixx)``, the
torque balance FGPropeller integrates. Thrust ``C_T rho n^2 D^4`` and power ``C_P rho n^3 D^5``
(n in rev/s) come from the file's C_THRUST and C_POWER tables of the advance ratio
``J = V / (n D)`` (and of the blade pitch for a variable-pitch propeller), scaled by
``ct_factor``/``cp_factor`` and the CT_MACH/CP_MACH tables of the helical tip Mach number. ``V`` is
the air speed along the thruster axis at the propeller (body velocity plus ``omega x r``). The
moment is the reaction torque ``-sense P_engine / omega`` about the thruster axis, the gyroscopic
term ``pqr x (Ixx omega sense)`` as JSBSim writes it, and the p-factor: the thrust acts off the
axis by ``p_factor * angle`` inches, ``angle`` being the local flow angle against the propeller
axis including the momentum-theory induced velocity. ``sense`` and ``p_factor`` are read where
FGPropeller reads them, in the aircraft's ``<thruster>`` element: a propeller file's own are ignored.

A constant-speed propeller (``minpitch`` != ``maxpitch`` and a ``<maxrpm>``) has a second state,
its governor: FGPropeller moves the blade angle at ``RPM - RPM command`` deg/s, the command being
``minrpm + (maxrpm - minrpm) advance`` with the propeller control ``advance`` (0..1), and holds it
between the stops. At a steady state the propeller therefore turns at the commanded RPM with the
blade angle that balances the engine's torque, or rests on a stop (fine pitch at low power, coarse
at high speed) at the speed that balances the torque there. The stops are translated by letting
the state pass them while the blade stays on them (:meth:`Propeller.governor_rate`).
"""

from __future__ import annotations

import math

import casadi as ca

from ocp.jsbsim.files import Node
from ocp.jsbsim.tables import _is_const, _read_2d, hat_weight_vector, interpolate
from ocp.jsbsim.units import value

#: FGPropeller's governor: the blade angle changes by (RPM - RPM command) deg per second
GOVERNOR_GAIN = 1.0  # deg/(s RPM)
#: the rate (1/s) at which the governor state returns from beyond a pitch stop (a fast mode,
#: 1 ms; at a steady state on a stop the state lies (RPM - command)/1000 deg beyond it)
STOP_RATE = 1000.0

#: a small floor (ft/s) under the local cross-flow speed, so that the p-factor's flow angle over
#: that speed stays differentiable when the cross-flow vanishes (its effect is below 1e-9 ft)
CROSSFLOW_FLOOR = 1e-6


def transform(thruster: Node) -> ca.DM:
    """The thruster-to-body rotation of an ``<orient>`` (roll, pitch, yaw), FGForce's mT."""
    orient = thruster.find("orient")
    angles = {"roll": 0.0, "pitch": 0.0, "yaw": 0.0}
    if orient is not None:
        unit = orient.attrib.get("unit", "RAD")
        for axis in angles:
            el = orient.find(axis)
            if el is not None:
                angles[axis] = value(Node(el.tag, {"unit": unit}, el.file, el.line, text=el.text), "RAD")
    cr, sr = math.cos(angles["roll"]), math.sin(angles["roll"])
    cp, sp = math.cos(angles["pitch"]), math.sin(angles["pitch"])
    cy, sy = math.cos(angles["yaw"]), math.sin(angles["yaw"])
    return ca.DM([
        [cp * cy, sr * sp * cy - cr * sy, cr * sp * cy + sr * sy],
        [cp * sy, sr * sp * sy + cr * cy, cr * sp * sy - sr * cy],
        [-sp, sr * cp, cr * cp],
    ])  # fmt: skip


def body_arm_ft(location_in, cg_in):
    """A structural-frame point (in) from the c.g. (in, symbols allowed), body axes, ft."""
    return ca.vertcat(cg_in[0] - location_in[0], location_in[1] - cg_in[1], cg_in[2] - location_in[2]) / 12.0


class PropTable:
    """A propeller's internal table: 1-D of J, or 2-D of J (rows) and blade pitch (columns, deg)."""

    def __init__(self, node: Node):
        data = node.require("tableData")
        lines = data.lines()
        one_d = len(lines[0].split()) == 2 and all(len(line.split()) == 2 for line in lines)
        self.node = node
        self.keys, self.columns, self.values = _read_2d(data, one_d)

    @property
    def two_dimensional(self) -> bool:
        return self.columns is not None and len(self.columns) > 1

    def _column(self, key, j: int, weights):
        values = [v[j] for v in self.values]
        if weights is None:
            return interpolate(key, self.keys, values)
        return ca.dot(weights, ca.DM(values))

    def __call__(self, key, pitch=None):
        """The coefficient at advance ratio ``key`` (and blade angle ``pitch``, deg): FGTable's
        clamped (bi)linear interpolation. The row weights are built once for all columns, and a
        constant blade angle reads only the two columns about it."""
        weights = None if _is_const(key) else hat_weight_vector(key, self.keys)
        if not self.two_dimensional:
            return self._column(key, 0, weights)
        cols = self.columns
        if _is_const(pitch):
            k = min(max(float(pitch), cols[0]), cols[-1])
            r = next(i for i, b in enumerate(cols) if b >= k and i > 0)
            factor = (k - cols[r - 1]) / (cols[r] - cols[r - 1])
            low = self._column(key, r - 1, weights)
            return low + factor * (self._column(key, r, weights) - low) if factor else low
        if weights is None:
            values = [self._column(key, j, None) for j in range(len(cols))]
        else:
            values = ca.vertsplit(ca.mtimes(ca.DM(self.values).T, weights))
        return interpolate(pitch, cols, values)


class Propeller:
    """One ``<propeller>`` (its file merged with the aircraft's ``<thruster>`` element)."""

    kind = "propeller"

    def __init__(self, node: Node, location_in, index: int, local: Node | None = None):
        self.node = node
        self.location_in = location_in
        self.index = index
        self.mT = transform(node)

        def num(tag, default, unit=None, where=node):
            el = where.find(tag)
            if el is None:
                return default
            return value(el, unit) if unit else el.number()

        self.ixx = max(num("ixx", 0.0, "SLUG*FT2"), 1e-6)  # slug ft^2
        self.diameter = max(num("diameter", 0.0, "FT"), 0.001)  # ft
        self.gear_ratio = max(num("gearratio", 1.0), 0.001)
        self.min_pitch = num("minpitch", 0.0)  # deg
        self.max_pitch = num("maxpitch", 0.0)
        self.ct_factor = num("ct_factor", 1.0)
        self.cp_factor = num("cp_factor", 1.0)
        local = node if local is None else local  # the aircraft's <thruster> element
        sense = num("sense", 1.0, where=local)
        self.sense = 1.0 if sense >= 0.0 else -1.0
        self.p_factor = num("p_factor", 0.0, where=local)
        if self.p_factor < 0:
            raise local.require("p_factor").error("the p-factor must not be negative")
        version = float(node.attrib.get("version", "1") or 1)
        self.sense_multiplier = -1.0 if version > 1.0 else 1.0
        tables = {}
        for table in node.findall("table"):
            name = table.attrib.get("name", "")
            if name not in ("C_THRUST", "C_POWER", "CT_MACH", "CP_MACH"):
                raise table.error(f"unknown propeller table '{name}' (C_THRUST, C_POWER, CT_MACH, CP_MACH)")
            tables[name] = PropTable(table)
        for name in ("C_THRUST", "C_POWER"):
            if name not in tables:
                raise node.error(f"a propeller needs a {name} table")
        self.tables = tables
        # FGPropeller: minpitch != maxpitch makes the pitch variable; <maxrpm> makes it a
        # constant-speed propeller (a governor), unless <constspeed> says otherwise
        self.variable_pitch = self.max_pitch != self.min_pitch
        self.min_rpm = num("minrpm", 0.0)  # RPM
        self.max_rpm = num("maxrpm", 0.0)
        constant_speed = node.find("maxrpm") is not None
        if node.find("constspeed") is not None:
            constant_speed = int(node.find("constspeed").number()) != 0
        self.constant_speed = self.variable_pitch and constant_speed
        if self.variable_pitch:
            if not constant_speed:
                raise (node.find("constspeed") or node.require("minpitch")).error(
                    "a manual-pitch propeller (variable pitch without a governor: no <maxrpm>, or "
                    "<constspeed>0) is not translated: its blade angle is set from outside through "
                    f"propulsion/engine[{index}]/blade-angle; use propulsion='thrust' (model name jsbsim:aircraft=NAME,propulsion=thrust)"
                )
            if self.max_pitch < self.min_pitch:
                raise node.require("maxpitch").error("maxpitch must not be below minpitch")
            for name in ("C_THRUST", "C_POWER"):
                if not tables[name].two_dimensional:
                    raise tables[name].node.error(
                        f"a variable-pitch propeller needs a {name} table of the advance ratio (rows) "
                        "and the blade angle (columns, deg)"
                    )
        else:
            for name in ("C_THRUST", "C_POWER"):
                if tables[name].two_dimensional:
                    raise tables[name].node.error(
                        f"a fixed-pitch propeller (minpitch = maxpitch) needs a {name} table of the "
                        "advance ratio alone (FGPropeller looks it up by J only)"
                    )
        self.pitch = self.min_pitch

    # --- equations ------------------------------------------------------------------------------
    def rpm_command(self, advance):
        """The governor's RPM command (RPM) for the propeller control ``advance`` (0..1, JSBSim's
        ``fcs/advance-pos-norm[i]``): ``minrpm + (maxrpm - minrpm) advance``."""
        return self.min_rpm + (self.max_rpm - self.min_rpm) * advance

    def blade_angle(self, governor):
        """The blade angle (deg) for the governor state ``governor`` (deg): the state held
        between the stops ``minpitch`` and ``maxpitch``."""
        return ca.fmin(ca.fmax(governor, self.min_pitch), self.max_pitch)

    def governor_rate(self, rpm, governor, advance):
        """d(governor)/dt (deg/s) of FGPropeller's governor: the blade angle moves at
        ``GOVERNOR_GAIN (RPM - RPM command)``, held at the stops. Beyond a stop the state
        returns at ``STOP_RATE`` times its distance from it, so a propeller resting on a stop
        has the steady state ``governor = stop + GOVERNOR_GAIN (RPM - command) / STOP_RATE``
        with the blade (:meth:`blade_angle`) exactly at the stop, as in JSBSim."""
        blade = self.blade_angle(governor)
        return GOVERNOR_GAIN * (rpm - self.rpm_command(advance)) - STOP_RATE * (governor - blade)

    def _flow(self, rpm, env):
        """Local air velocity at the propeller (ft/s, thruster axes), rev/s, advance ratio J and
        helical tip Mach number."""
        d = self.diameter
        arm = body_arm_ft(self.location_in, env.cg_in)
        local = ca.mtimes(self.mT.T, env.uvw + ca.cross(env.pqr, arm))
        vel = local[0]
        rps = rpm / 60.0
        tip_mach = ca.sqrt((rps * d * math.pi) ** 2 + vel**2) / env.sound_speed
        J = ca.if_else(rps > 0.01, vel / (d * rps), vel / d)
        return local, rps, J, tip_mach

    def _pitch(self, pitch):
        if self.variable_pitch and pitch is None:
            raise ValueError("a variable-pitch propeller needs its blade angle")
        return pitch if self.variable_pitch else None

    def _power_required(self, rps, J, tip_mach, env, pitch):
        cp = self.tables["C_POWER"](J, pitch) * self.cp_factor
        if "CP_MACH" in self.tables:
            cp = cp * self.tables["CP_MACH"](tip_mach)
        return cp * ca.fmax(rps, 0.01) ** 3 * self.diameter**5 * env.rho

    @staticmethod
    def _rpm_dot(rps, engine_power, power_required, ixx):
        omega = rps * 2.0 * math.pi
        excess_torque = (engine_power - power_required) / ca.if_else(omega > 0.01, omega, 1.0)
        return 60.0 * excess_torque / ixx / (2.0 * math.pi)

    def rpm_rate(self, rpm, engine_power, env, pitch=None):
        """d(RPM)/dt alone (RPM/s), as in :meth:`evaluate` (for the steady-state search)."""
        pitch = self._pitch(pitch)
        _, rps, J, tip_mach = self._flow(rpm, env)
        return self._rpm_dot(rps, engine_power, self._power_required(rps, J, tip_mach, env, pitch), self.ixx)

    def evaluate(self, rpm, engine_power, env, pitch=None) -> dict:
        """Thrust (lbf), body force (lbf) and moment about the c.g. (lbf ft), power required
        (ft lbf/s) and d(RPM)/dt at propeller speed ``rpm`` (RPM) with the engine delivering
        ``engine_power`` (ft lbf/s); ``env`` is the :class:`~ocp.jsbsim.propulsion.EngineInputs`.
        ``pitch`` is the blade angle (deg) of a variable-pitch propeller (the tables' columns)."""
        pitch = self._pitch(pitch)
        d = self.diameter
        local, rps, J, tip_mach = self._flow(rpm, env)
        vel = local[0]
        area = 0.25 * d * d * math.pi
        ct = self.tables["C_THRUST"](J, pitch) * self.ct_factor
        if "CT_MACH" in self.tables:
            ct = ct * self.tables["CT_MACH"](tip_mach)
        power_required = self._power_required(rps, J, tip_mach, env, pitch)
        thrust = ct * rps**2 * d**4 * env.rho
        acting_y, acting_z = self.location_in[1], self.location_in[2]
        # momentum theory's induced velocity in the disk (ft/s), signs as FGPropeller handles them
        vel2 = vel * ca.fabs(vel) + 2.0 * thrust / (env.rho * area)
        induced = 0.5 * (-vel + ca.sign(vel2) * ca.sqrt(ca.fabs(vel2)))
        if self.p_factor > 0.0001:
            cross = ca.sqrt(local[1] ** 2 + local[2] ** 2 + CROSSFLOW_FLOOR**2)
            factor = self.sense * self.p_factor * ca.atan2(cross, vel + induced) / cross
            acting_y = acting_y + factor * local[2]
            acting_z = acting_z + factor * local[1]
        omega = rps * 2.0 * math.pi
        force = ca.mtimes(self.mT, ca.vertcat(thrust, 0, 0))
        torque = ca.mtimes(self.mT, ca.vertcat(-self.sense * engine_power / ca.fmax(0.01, omega), 0, 0))
        momentum = ca.mtimes(self.mT, ca.vertcat(self.ixx * omega * self.sense * self.sense_multiplier, 0, 0))
        acting = (self.location_in[0], acting_y, acting_z)
        moment = (
            ca.cross(env.pqr_inertial, momentum) + torque + ca.cross(body_arm_ft(acting, env.cg_in), force)
        )
        rpm_dot = self._rpm_dot(rps, engine_power, power_required, self.ixx)
        return {"thrust": thrust, "force": force, "moment": moment, "power_required": power_required,
                "rpm_dot": rpm_dot, "advance_ratio": J, "thrust_coefficient": ct,
                "induced_velocity": induced}  # fmt: skip


class DirectThruster:
    """FGThruster itself (``<direct>``): the engine's thrust along the thruster axis at its location."""

    kind = "direct"

    def __init__(self, node: Node, location_in, index: int, local: Node | None = None):
        self.node = node
        self.location_in = location_in
        self.index = index
        self.mT = transform(node)

    def evaluate(self, thrust, env) -> dict:
        force = ca.mtimes(self.mT, ca.vertcat(thrust, 0, 0))
        moment = ca.cross(body_arm_ft(self.location_in, env.cg_in), force)
        return {"thrust": thrust, "force": force, "moment": moment}
