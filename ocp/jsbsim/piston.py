"""JSBSim's piston engine (FGPiston), running, as the power it delivers to its propeller.

Inputs are JSBSim's: throttle and mixture positions (0..1), engine speed (RPM), ambient and total
pressure (psf), temperature (R). The equations are FGPiston's: the manifold pressure from the
impedances of engine, air box and throttle, ``MAP = p_ram Ze / (Ze + Z_airbox + (1 - throttle)^2
Z_throttle)`` with ``Ze = peak piston speed / mean piston speed``; the air flow from displacement,
speed, volumetric efficiency and its compression-ratio correction; the fuel flow from the mixture
(equivalence ratio ``1.3 mixture 101325 Pa / p_amb``); the indicated power ``fuel flow / BSFC``
times the mixture efficiency, less static friction; the pumping and friction mean effective
pressures. Simplifications (steady running flight): the engine runs (magnetos both, fuel not
starved; JSBSim stops it below 0.8 idle RPM or under 0.125 indicated hp), the manifold pressure is
at its steady value (FGPiston lags it by ``man-press-lag``, 1 s by default), no starter.
Supercharging (``numboostspeeds``): :mod:`ocp.jsbsim.supercharger`.
"""

from __future__ import annotations

import casadi as ca

from ocp.jsbsim.files import Node
from ocp.jsbsim.supercharger import PSFTOPA, STANDARD_PRESSURE, Supercharger
from ocp.jsbsim.tables import interpolate
from ocp.jsbsim.units import optional_number

INHGTOPA = 3386.38
R_AIR = 287.3  # J/(kg K), FGPiston's
IN3TOM3 = 0.0254**3
HPTOFTLBSSEC = 550.0

#: FGPiston's default tables: combustion efficiency and mixture efficiency vs fuel/air ratio
MIXTURE_EFFICIENCY = (
    (0.05000, 0.05137, 0.05179, 0.05430, 0.05842, 0.06312, 0.06942, 0.07786, 0.08845, 0.09270, 0.10120,
     0.11455, 0.12158, 0.12435, 0.12500),
    (0.00000, 0.00862, 0.21552, 0.48276, 0.70690, 0.83621, 0.93103, 1.00000, 1.00000, 0.98276, 0.93103,
     0.72414, 0.45690, 0.23276, 0.00000),
)  # fmt: skip

#: element -> (units accepted with their factor to the unit used here)
_UNITS = {
    "minmp": {"INHG": 1.0}, "maxmp": {"INHG": 1.0}, "displacement": {"IN3": 1.0},
    "maxhp": {"HP": 1.0}, "static-friction": {"HP": 1.0}, "bsfc": {"LBS/HP*HR": 1.0, "LBS/HR/HP": 1.0},
    "stroke": {"IN": 1.0, "FT": 12.0}, "bore": {"IN": 1.0, "FT": 12.0},
    "dynamic-fmep": {"PA": 1.0, "PSI": 6894.76}, "static-fmep": {"PA": 1.0, "PSI": 6894.76},
}  # fmt: skip


class Piston:
    """One ``<piston_engine>``: the parameters FGPiston reads, with its defaults."""

    kind = "piston"
    #: the pilot's commands it reads (JSBSim's fcs/<command>-pos-norm[i])
    COMMANDS = ("throttle", "mixture")

    def __init__(self, node: Node, index: int):
        self.node = node
        self.index = index
        boosted = node.find("numboostspeeds") is not None and node.find("numboostspeeds").number() > 0
        self.supercharger = Supercharger(node) if boosted else None
        if self.supercharger is not None and not self.supercharger.active:
            self.supercharger = None  # no speed passes FGPiston's check: it runs unboosted
        for table in node.findall("table"):
            raise table.error("piston-engine COMBUSTION/MIXTURE tables are not translated yet")

        def num(tag, default):
            return optional_number(node, tag, default, _UNITS.get(tag, {}))

        self.cycles = num("cycles", 4.0)
        self.idle_rpm = num("idlerpm", 600.0)
        self.max_rpm = num("maxrpm", 2800.0)
        self.displacement = num("displacement", 360.0)  # in^3
        self.max_hp = num("maxhp", 200.0)
        self.min_mp = num("minmp", 6.5)  # inHg
        max_mp = num("maxmp", 28.5)
        self.volumetric_efficiency = num("volumetric-efficiency", 0.85)
        self.stroke = num("stroke", 4.375)  # in
        self.compression_ratio = num("compression-ratio", 8.5)
        self.ram_air_factor = num("ram-air-factor", 1.0)
        self.peak_piston_speed = num("peak-piston-speed", 100.0)  # ft/s
        self.fmep_dynamic = num("dynamic-fmep", 18400.0)  # Pa per m/s of piston speed
        self.fmep_static = num("static-fmep", 46500.0)  # Pa
        self.static_friction_hp = num("static-friction", 1.5)
        displacement_si = self.displacement * IN3TOM3
        self.displacement_si = displacement_si
        rated_piston_speed = self.max_rpm * self.stroke / 360.0
        isfc = num("bsfc", -1.0)  # lb/(hp h)
        if isfc < 0:  # FGPiston's estimate from the rated power
            pmep = (29.92 - max_mp) * INHGTOPA * self.volumetric_efficiency
            fmep = self.fmep_dynamic * rated_piston_speed * 0.3048 + self.fmep_static
            hp_loss = (pmep + fmep) * displacement_si * self.max_rpm / (self.cycles * 22371)
            isfc = (
                1.1 * self.displacement * self.max_rpm * self.volumetric_efficiency * (max_mp / 29.92)
            ) / (9411 * (self.max_hp + hp_loss - self.static_friction_hp))
        self.isfc = isfc
        max_mp = min(max_mp, 29.9)
        min_map, max_map = self.min_mp * INHGTOPA, max_mp * INHGTOPA
        z_airbox = num("air-intake-impedance-factor", -999.0)
        if z_airbox < 0.0:
            ze = self.peak_piston_speed / rated_piston_speed
            z_airbox = STANDARD_PRESSURE * ze / max_map - ze
        self.z_airbox = z_airbox
        self.z_throttle = (self.peak_piston_speed / (self.idle_rpm * self.stroke / 360.0)) * (
            STANDARD_PRESSURE / min_map - 1
        ) - z_airbox

    def register(self, resolver) -> None:
        """FGPiston defines no functions of its own."""

    def shaft_power(self, engine_rpm, positions: dict, n1, resolver, env) -> dict:
        """The engine's power (:meth:`power`) from its command ``positions`` (the interface of an
        engine that drives a propeller; a piston has no gas generator, ``n1`` None)."""
        return self.power(engine_rpm, positions["throttle"], positions["mixture"], env)

    def top_rpm(self, thruster) -> float:
        """The propeller's top speed (RPM): the rated engine speed through the gear."""
        return self.max_rpm / thruster.gear_ratio

    def scan_low_rpm(self, thruster) -> float:
        """The lowest propeller speed (RPM) a scan for the steady speed starts at: half idle."""
        return 0.5 * self.idle_rpm / thruster.gear_ratio

    def power(self, rpm, throttle, mixture, env) -> dict:
        """Brake power (ft lbf/s) at engine speed ``rpm`` (RPM), with manifold pressure (inHg) and
        fuel flow (lb/h) for the record."""
        p_amb = env.pressure * PSFTOPA
        p_ram = (env.total_pressure * PSFTOPA - p_amb) * self.ram_air_factor + p_amb
        t_amb = env.temperature / 1.8
        piston_speed = rpm * self.stroke / 360.0  # ft/s
        z_throttle = (1 - throttle) ** 2 * self.z_throttle
        z_engine = ca.if_else(piston_speed > 0, self.peak_piston_speed / piston_speed, 999999.0)
        throttled = p_ram * z_engine / (z_engine + self.z_airbox + z_throttle)  # Pa, FGPiston's TMAP
        pmep = (throttled - p_amb) * self.volumetric_efficiency
        boost = self.supercharger
        manifold = throttled if boost is None else boost.manifold(throttled, rpm, throttle, p_amb)
        gamma = 1.3
        cr = self.compression_ratio
        ratio = ca.fmin(ca.if_else(manifold < 1.0, cr, p_amb / manifold), cr)
        ve = (gamma - 1) / gamma + (cr - ratio) / (gamma * (cr - 1))
        swept = self.displacement_si * (rpm / 60) / 2
        air_volume_flow = swept * self.volumetric_efficiency * ve  # m^3/s
        m_dot_air = air_volume_flow * manifold / (R_AIR * t_amb)  # kg/s
        equivalence = 1.3 * mixture * 101325.0 / p_amb
        fuel_pph = m_dot_air * equivalence / 14.7 * 2.2046 * 3600
        efficiency = interpolate(equivalence / 14.7, list(MIXTURE_EFFICIENCY[0]), list(MIXTURE_EFFICIENCY[1]))
        fmep = -self.fmep_dynamic * piston_speed * 0.3048 - self.fmep_static
        indicated_hp = fuel_pph / self.isfc * efficiency - self.static_friction_hp
        pumping_hp = (pmep + fmep) * self.displacement_si * rpm / (self.cycles * 22371)
        hp = indicated_hp + pumping_hp
        if boost is not None:
            hp = hp - boost.loss_hp(throttled, manifold, air_volume_flow)
        return {"power": hp * HPTOFTLBSSEC, "hp": hp, "map_inhg": manifold / INHGTOPA, "fuel_pph": fuel_pph}
