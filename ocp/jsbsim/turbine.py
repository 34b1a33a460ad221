"""JSBSim's turbine engine (FGTurbine), running, in JSBSim units (lbf, % spool speed).

The high-pressure spool speed N2 (%) is a state. FGTurbine moves it towards
``IdleN2 + throttle (MaxN2 - IdleN2)`` at a constant rate (``Seek``): the spool-up or spool-down
rate of FGSpoolUp, ``90 k / (BPR + 3) / (1 + 3 (1 - n)^3 + 1 - rho/rho_SL)`` %/s with
``n = min(1, N2norm + 0.1)`` and k = 1 up, 3 down (or the file's N2SpoolUp/N2SpoolDown
functions). That rate limit is smoothed here: ``dN2/dt = rate tanh(error / SEEK_WIDTH)``, the same
rate as JSBSim's beyond a few ``SEEK_WIDTH`` from the target and an exponential approach inside it,
with the same steady state; ``rate`` blends from the spool-down to the spool-up rate as
``(1 + tanh(error / SEEK_WIDTH)) / 2``, so that the derivative is smooth at the steady state too
(time constant there ``SEEK_WIDTH`` over the mean of the two rates, about 0.06 s for the 737's
CFM56 near full power). The thrust is FGTurbine's Run(): ``idle + (mil - idle) N2norm^2``, ``idle`` and
``mil`` the ``milthrust`` scaled by the IdleThrust and MilThrust functions, times ``1 - bleed``;
the afterburner (``augmented`` 1) by ``augmethod`` 2 adds ``(maxthrust AugThrust - thrust)
min(throttle - 1, 1)`` for a throttle position above 1, and by ``augmethod`` 1 switches to
``maxthrust AugThrust`` above throttle 0.99 and N2 97 % (a switch, translated as one: it is not
differentiable there). ``augmethod`` 0 leaves the afterburner to a flag that FGTurbine neither
ties to a property nor sets in flight, so it stays off, as it does in JSBSim. Out of scope: starting, stall, seizure, water injection (its command stays
off), reversers; N1, EGT,
fuel flow and oil are not states (they do not act on the thrust).
"""

from __future__ import annotations

import casadi as ca

from ocp.jsbsim.files import Node
from ocp.jsbsim.functions import translate
from ocp.jsbsim.properties import STD_SL_DENSITY, Resolver, normalize
from ocp.jsbsim.units import optional_number

#: the width (% N2) of the smoothed rate limit of the spool (see the module docstring)
SEEK_WIDTH = 1.0

#: the thrusts, which FGTurbine reads as plain numbers in lbf: only those spellings are taken
_UNITS = {"milthrust": {"LBS": 1.0, "LBF": 1.0}, "maxthrust": {"LBS": 1.0, "LBF": 1.0}}
_FUNCTIONS = ("IdleThrust", "MilThrust", "AugThrust", "Injection", "N1SpoolUp", "N1SpoolDown",
              "N2SpoolUp", "N2SpoolDown")  # fmt: skip


class Turbine:
    """One ``<turbine_engine>`` with FGTurbine's defaults."""

    kind = "turbine"
    #: the pilot's commands it reads (JSBSim's fcs/<command>-pos-norm[i])
    COMMANDS = ("throttle",)

    def __init__(self, node: Node, index: int):
        self.node = node
        self.index = index

        def num(tag, default):
            return optional_number(node, tag, default, _UNITS.get(tag))

        self.mil_thrust = num("milthrust", 10000.0)
        self.max_thrust = num("maxthrust", 10000.0)
        self.bypass_ratio = num("bypassratio", 0.0)
        self.bleed = num("bleed", 0.0)
        self.idle_n2 = num("idlen2", 60.0)
        self.max_n2 = num("maxn2", 100.0)
        self.augmented = int(num("augmented", 0))
        self.aug_method = int(num("augmethod", 0))
        # water injection (``injected`` 1) acts only while its command is on, which is off here
        if self.augmented == 1 and self.aug_method not in (0, 1, 2):
            el = node.find("augmethod") or node
            raise el.error(f"augmethod {self.aug_method} is not one of JSBSim's (0, 1, 2)")
        self.functions = {}
        for fn in node.findall("function"):
            name = fn.attrib.get("name", "")
            self.functions[name] = fn
        for name in ("IdleThrust", "MilThrust") + (("AugThrust",) if self.augmented else ()):
            if name not in self.functions:
                raise node.error(f"a turbine engine needs the function '{name}'")

    def property_name(self, name: str) -> str:
        return normalize(f"propulsion/engine[{self.index}]/{name}")

    def register(self, resolver: Resolver):
        """Define the engine's functions as JSBSim names them (``propulsion/engine[i]/IdleThrust``)."""
        for name, fn in self.functions.items():
            target = self.property_name(name) if name in _FUNCTIONS else name.replace("#", str(self.index))
            resolver.define(target, lambda r, fn=fn: translate(fn, r), fn, f"<function name='{name}'>")

    def target_n2(self, throttle):
        """The steady N2 (%) for a throttle position (0..1, the part above 1 is the afterburner)."""
        return self.idle_n2 + ca.fmin(throttle, 1.0) * (self.max_n2 - self.idle_n2)

    def evaluate(self, n2, throttle, resolver: Resolver, env) -> dict:
        """Thrust (lbf) and dN2/dt (%/s) at spool speed ``n2`` (%) and throttle position."""
        augment = ca.fmax(throttle - 1.0, 0.0)
        position = ca.fmin(throttle, 1.0)
        n2_factor = self.max_n2 - self.idle_n2
        n2norm = (n2 - self.idle_n2) / n2_factor

        def fn(name):
            return resolver.get(self.property_name(name), self.node)

        idle = self.mil_thrust * fn("IdleThrust")
        mil = (self.mil_thrust - idle) * fn("MilThrust")
        base = idle + mil * n2norm**2
        thrust = base * (1.0 - self.bleed)
        if self.augmented == 1 and self.aug_method == 1:
            on = ca.logic_and(position > 0.99, n2 > 97.0)
            thrust = ca.if_else(on, self.max_thrust * fn("AugThrust"), thrust)
        elif self.augmented == 1 and self.aug_method == 2:
            boosted = base + (self.max_thrust * fn("AugThrust") - base) * ca.fmin(augment, 1.0)
            thrust = ca.if_else(augment > 0.0, boosted, thrust)
        target = self.target_n2(throttle)
        n = ca.fmin(1.0, n2norm + 0.1)
        density_ratio = env.rho / STD_SL_DENSITY

        def rate(name, factor):
            if name in self.functions:
                return fn(name)
            return factor * 90.0 / (self.bypass_ratio + 3.0) / (1 + 3 * (1 - n) ** 3 + (1 - density_ratio))

        error = target - n2
        # the spool-up rate above the target, the spool-down rate below, blended over the same
        # width: a switch at error = 0, the steady state itself, would put a kink into the
        # Jacobian at every trim and stall the collocation NLP near it
        up, down = rate("N2SpoolUp", 1.0), rate("N2SpoolDown", 3.0)
        step = ca.tanh(error / SEEK_WIDTH)
        speed = down + (up - down) * 0.5 * (1.0 + step)
        return {"thrust": thrust, "n2_dot": speed * step}
