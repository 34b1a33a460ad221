"""JSBSim's turboprop engine (FGTurboProp), running, as the power it delivers to its propeller.

The gas-generator speed N1 (%) is a state. FGTurboProp moves it exponentially towards
``IdleN1 + throttle (MaxN1 - IdleN1)``, with the time constant ``n1idle_max_delay`` when it
accelerates and 2.4 times that when it decelerates (its ``ExpSeek``): ``dN1/dt = (target - N1) /
tau``. The switch between the two time constants sits at the steady state itself, so here the
rate ``1/tau`` blends from the deceleration to the acceleration value as ``(1 + tanh(error /
1 %)) / 2``: the same rate a few percent from the target, the same steady state, and a Jacobian
without a kink at every trim (as for the turbine's spool, :mod:`ocp.jsbsim.turbine`). The power
is ``min(EnginePowerRPM_N1(RPM, N1) EnginePowerVC, maxpower)`` hp, with ``RPM`` the engine's speed
(the propeller's times the gear ratio, as FGPropeller gives it to the engine) and
``EnginePowerVC`` the file's function (or its older table form) of the flight condition; a
propeller turning below 0.1 RPM gets no negative power.

Out of scope, as for the other engines: starting, the condition lever (off at 10), reverse and
beta range (the reverser stays stowed), fuel flow, ITT, temperatures and oil. The IELU torque
limiter (``ielumaxtorque``), which lowers the throttle while the propeller's torque is above its
limit, is not translated: the torque is an output (``torque``) whose data envelope ends at the
limit, so a trim or maneuver beyond it is flagged (``outside_envelope``), and a maneuver can
bound it.
"""

from __future__ import annotations

import casadi as ca

from ocp.jsbsim.files import Node
from ocp.jsbsim.functions import translate
from ocp.jsbsim.piston import HPTOFTLBSSEC
from ocp.jsbsim.propeller import PropTable  # a 2-D internal table, looked up by two keys
from ocp.jsbsim.properties import Resolver, normalize
from ocp.jsbsim.units import optional_number

#: the width (% N1) over which the acceleration and deceleration rates blend (module docstring)
SEEK_WIDTH = 1.0

#: element -> the units accepted: FGTurboProp reads these numbers as they are (hp, ft lbf), without
#: converting a unit attribute, so only these spellings of its own units are taken
_UNITS = {"maxpower": {"HP": 1.0}, "ielumaxtorque": {u: 1.0 for u in ("FT*LB", "FT*LBS", "LBS*FT", "FT*LBF")}}


class TurboProp:
    """One ``<turboprop_engine>`` with FGTurboProp's defaults."""

    kind = "turboprop"
    #: the pilot's commands it reads (JSBSim's fcs/<command>-pos-norm[i])
    COMMANDS = ("throttle",)
    #: the gas generator's speed, a state of its own (%)
    SPOOL = "n1"

    def __init__(self, node: Node, index: int):
        self.node = node
        self.index = index

        def num(tag, default):
            note = "; FGTurboProp reads the number as it is, whatever the unit says"
            return optional_number(node, tag, default, _UNITS.get(tag), note)

        if node.find("maxpower") is None:  # FGTurboProp leaves it undefined
            raise node.error("a turboprop engine needs <maxpower> (hp)")
        self.idle_n1 = num("idlen1", 30.0)
        self.max_n1 = num("maxn1", 100.0)
        self.max_power = num("maxpower", None)  # hp
        self.delay = num("n1idle_max_delay", 1.0)  # s
        self.ielu_max_torque = num("ielumaxtorque", -1.0)  # ft lbf, <= 0: no limiter
        self.ielu_where = node.find("ielumaxtorque").where() if node.find("ielumaxtorque") is not None else ""
        self.functions = {fn.attrib.get("name", ""): fn for fn in node.findall("function")}
        tables = {t.attrib.get("name", ""): t for t in node.findall("table")}
        if "EnginePowerRPM_N1" not in tables:
            raise node.error("a turboprop engine needs the table 'EnginePowerRPM_N1'")
        self.power_table = PropTable(tables["EnginePowerRPM_N1"])
        if not self.power_table.two_dimensional:
            raise tables["EnginePowerRPM_N1"].error(
                "EnginePowerRPM_N1 is a table of RPM (rows) and N1 (columns)"
            )
        self.power_vc_table = tables.get("EnginePowerVC") if "EnginePowerVC" not in self.functions else None
        if "EnginePowerVC" not in self.functions and self.power_vc_table is None:
            raise node.error("a turboprop engine needs the function (or table) 'EnginePowerVC'")

    def property_name(self, name: str) -> str:
        return normalize(f"propulsion/engine[{self.index}]/{name}")

    def register(self, resolver: Resolver):
        """Define the engine's functions: ``EnginePowerVC`` as ``propulsion/engine[i]/EnginePowerVC``
        (FGTurboProp renames it so), the others by their names with ``#`` the engine's index."""
        for name, fn in self.functions.items():
            target = (
                self.property_name(name) if name == "EnginePowerVC" else name.replace("#", str(self.index))
            )
            resolver.define(target, lambda r, fn=fn: translate(fn, r), fn, f"<function name='{name}'>")
        if self.power_vc_table is not None:
            table = self.power_vc_table
            resolver.define(self.property_name("EnginePowerVC"), lambda r: translate(table, r), table,
                            "<table name='EnginePowerVC'>")  # fmt: skip

    def target_n1(self, throttle):
        """The steady N1 (%) for a throttle position (0..1)."""
        return self.idle_n1 + throttle * (self.max_n1 - self.idle_n1)

    def shaft_power(self, engine_rpm, positions: dict, n1, resolver: Resolver, env) -> dict:
        """The power of :meth:`power` at gas-generator speed ``n1`` (%) with ``n1`` in the record
        (the interface of an engine that drives a propeller)."""
        return {**self.power(n1, engine_rpm, resolver), "n1": n1}

    def top_rpm(self, thruster) -> float:
        """The propeller's top speed (RPM): the governor's maximum, else the power table's last
        speed through the gear."""
        return thruster.max_rpm if thruster.max_rpm > 0 else self.power_table.keys[-1] / thruster.gear_ratio

    def scan_low_rpm(self, thruster) -> float:
        """The lowest propeller speed (RPM) a scan for the steady speed starts at."""
        return 0.05 * self.top_rpm(thruster)

    def power(self, n1, engine_rpm, resolver: Resolver) -> dict:
        """Power (ft lbf/s and hp) at N1 ``n1`` (%) and engine speed ``engine_rpm`` (RPM)."""
        vc = resolver.get(self.property_name("EnginePowerVC"), self.node)
        hp = ca.fmin(self.power_table(engine_rpm, n1) * vc, self.max_power)
        power = hp * HPTOFTLBSSEC
        return {"power": ca.if_else(engine_rpm <= 0.1, ca.fmax(power, 0.0), power), "hp": hp}

    def n1_rate(self, n1, throttle):
        """dN1/dt (%/s) at N1 ``n1`` (%) and a throttle position (module docstring)."""
        error = self.target_n1(throttle) - n1
        accelerate, decelerate = 1.0 / self.delay, 1.0 / (2.4 * self.delay)
        return (decelerate + (accelerate - decelerate) * 0.5 * (1.0 + ca.tanh(error / SEEK_WIDTH))) * error
