"""FGPiston's turbo- and supercharging (``numboostspeeds`` > 0), in flight at a steady state.

Each boost speed ``i`` has a rated boost (psi above FGPiston's standard pressure), power, RPM and
altitude. FGPiston multiplies the throttled manifold pressure ``TMAP`` by
``1 + (BoostMul_i - 1) RPM / RatedRPM_i``, ``BoostMul_i = RatedMAP_i / p_std(RatedAltitude_i)``,
and clips the result at ``RatedMAP_i`` (the boost-control valve or wastegate; ``TakeoffMAP_i``
with the throttle above 0.98 where a take-off boost is fitted; no clip with ``boostoverride``).
The pumping work reads ``TMAP``, the air flow the boosted pressure; with a ``boost-loss-factor``
the compressor's work is taken from the power. The automatic gear change moves to speed ``i + 1``
below ``p_std(RatedAltitude_i + 1000 ft) - 1000 Pa`` and back above that plus 1000 Pa: the speed
translated is the one FGPiston reaches from speed 0 (its initial speed), i.e. climbing to the
altitude. A manual gear (``boostmanual`` 1) stays at speed 0, the ``boost-speed`` property's
default. Speeds whose rated boost or power is not positive, or whose rated altitude is below the
one before, end the list, as FGPiston's check does (which counts one speed less at the first such
speed, keeping a later one at its initial values when there are three).
"""

from __future__ import annotations

import casadi as ca

from ocp.jsbsim.files import Node
from ocp.jsbsim.units import optional_number

#: watts per horsepower as FGPiston rounds it (ocp.core.units.HP is the exact 745.69987...)
FGPISTON_W_PER_HP = 745.7

STANDARD_PRESSURE = 101320.73  # Pa, FGPiston's (its piston engine's too: ocp.jsbsim.piston)
PSFTOPA = 47.88  # FGPiston's
PSI_TO_PA = 6895.0  # FGPiston's
SWITCH_HYSTERESIS = 1000.0  # Pa
MAX_SPEEDS = 3  # FG_MAX_BOOST_SPEEDS
#: accepted units with their factors (JSBSim's own: FGJSBBase's conversion table); None: a plain
#: number, whatever the unit attribute says (FGPiston does not convert it)
_UNITS = {"-": None, "PSI": {"PSI": 1.0, "INHG": 1.0 / 2.03625437}, "HP": {"HP": 1.0, "WATTS": 0.001341022},
          "FT": {"FT": 1.0, "M": 3.2808399}}  # fmt: skip


def std_pressure_psf(altitude_ft: float) -> float:
    """FGPiston's standard-atmosphere pressure polynomial (psf) at an altitude (ft, up to 100000)."""
    h = min(altitude_ft, 100000.0)
    coef = (2116.217, -7.648932746e-2, 1.0925498604e-6, -7.1135726027e-12, 1.7470331356e-17)
    return sum(c * h**i for i, c in enumerate(coef))


class Supercharger:
    """The boost speeds of one ``<piston_engine>`` that has ``numboostspeeds`` > 0."""

    def __init__(self, node: Node):
        def num(tag, unit, default):
            return optional_number(node, tag, default, _UNITS[unit])

        count = int(node.find("numboostspeeds").number())
        self.override = int(num("boostoverride", "-", 0.0)) == 1
        self.manual = int(num("boostmanual", "-", 0.0)) == 1
        takeoff_boost = num("takeoffboost", "PSI", 0.0)
        self.loss_factor = num("boost-loss-factor", "-", 0.0)
        boost = [num(f"ratedboost{i + 1}", "PSI", 0.0) for i in range(MAX_SPEEDS)]
        power = [num(f"ratedpower{i + 1}", "HP", 0.0) for i in range(MAX_SPEEDS)]
        self.rated_rpm = [num(f"ratedrpm{i + 1}", "-", 2500.0) for i in range(MAX_SPEEDS)]
        altitude = [num(f"ratedaltitude{i + 1}", "FT", 0.0) for i in range(MAX_SPEEDS)]
        count = min(count, MAX_SPEEDS)
        # FGPiston's arrays with their initial values, then its check, as it runs
        self.rated_map, self.takeoff_map = [100000.0] * MAX_SPEEDS, [100000.0] * MAX_SPEEDS
        self.multiplier = [1.0] * MAX_SPEEDS
        switch_altitude, self.switch_pressure = [0.0] * (MAX_SPEEDS - 1), [0.0] * (MAX_SPEEDS - 1)
        self.takeoff = takeoff_boost > boost[0]
        for i in range(count):
            if (
                boost[i] <= 0.0
                or power[i] <= 0.0
                or altitude[i] < 0.0
                or (i > 0 and altitude[i] < altitude[i - 1])
            ):
                count -= 1  # this speed and those after it are dropped (one less speed, as FGPiston counts)
                break
            if i < count - 1:  # the gear change: 1000 ft above the rated altitude
                if switch_altitude[i] < altitude[i]:
                    switch_altitude[i] = altitude[i] + 1000.0
                self.switch_pressure[i] = std_pressure_psf(switch_altitude[i]) * PSFTOPA
            self.rated_map[i] = STANDARD_PRESSURE + boost[i] * PSI_TO_PA
            self.takeoff_map[i] = self.rated_map[i] + max(takeoff_boost - boost[0], 0.0) * PSI_TO_PA
            self.multiplier[i] = self.rated_map[i] / (std_pressure_psf(altitude[i]) * PSFTOPA)
        self.count = count

    @property
    def active(self) -> bool:
        """Whether any boost speed survived FGPiston's check (else the engine is unboosted)."""
        return self.count > 0

    def _by_speed(self, values: list, p_amb):
        """``values[speed]`` at the boost speed reached at ambient pressure ``p_amb`` (Pa)."""
        if self.manual or self.count == 1:
            return values[0]
        out = values[self.count - 1]
        for i in reversed(range(self.count - 1)):  # speed i unless p_amb is below switch i
            out = ca.if_else(p_amb < self.switch_pressure[i] - SWITCH_HYSTERESIS, out, values[i])
        return out

    def manifold(self, tmap, rpm, throttle, p_amb):
        """The boosted manifold pressure (Pa) from the throttled one ``tmap`` (Pa)."""
        mul = self._by_speed(self.multiplier, p_amb)
        rated_rpm = self._by_speed(self.rated_rpm, p_amb)
        boosted = tmap * ((mul - 1.0) / rated_rpm * rpm + 1.0)
        if self.override:
            return boosted
        limit = self._by_speed(self.rated_map, p_amb)
        if self.takeoff:
            limit = ca.if_else(throttle > 0.98, self._by_speed(self.takeoff_map, p_amb), limit)
        return ca.fmin(boosted, limit)

    def loss_hp(self, tmap, manifold, air_volume_flow):
        """The compressor's power (hp) with a ``boost-loss-factor``: one adiabatic stage from
        ``tmap`` to ``manifold`` (Pa) at the volume flow (m^3/s)."""
        if self.loss_factor <= 0.0:
            return 0.0
        gamma = 1.414
        work = (
            tmap
            * air_volume_flow
            * gamma
            / (gamma - 1.0)
            * ((manifold / tmap) ** ((gamma - 1.0) / gamma) - 1.0)
        )
        return work * self.loss_factor / FGPISTON_W_PER_HP
