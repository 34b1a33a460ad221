"""The F-16's afterburning turbofan (Stevens & Lewis, Appendix A: TGEAR, PDOT, RTAU, THRUST).

Book units throughout, as CasADi expressions: throttle 0..1, power and commanded power in percent
(50 = MIL, 100 = maximum afterburner), power rate in percent/s; thrust takes the altitude in m and
returns N (the tables are in ft and lbf). ``engine="book"`` is the book's piecewise law,
``engine="smooth"`` the same law with its branches blended; both are described in :mod:`ocp.models.f16`,
whose :class:`~ocp.models.f16.F16` evaluates them for numbers as well.

The smooth law blends the afterburner switches (power and command at 50 %) and rounds the rtau kinks
over +-``SMOOTH_POWER_WIDTH`` (10 %) of power with a quintic smoothstep, wide enough for a collocation
mesh to follow a light-off. Against the book's law (power and command 0..100 %, altitude 0..15 km,
Mach 0..1): thrust within 270 N (1.4 %), nonzero only for power in 40..60 %; power rate within
1.35 %/s where power and command are both outside 40..60 %, up to 120 %/s inside (where the book's
rate jumps from about 10 to 250 %/s), identical farther than 10 % from every switch.
"""

from __future__ import annotations

import casadi as ca

from ocp.core.units import FT, LBF
from ocp.physics.tables import Axis, lookup2

# smoothing widths of engine="smooth": power in percent (the half width of the blends), throttle 0..1
SMOOTH_POWER_WIDTH = 10.0
SMOOTH_THROTTLE_WIDTH = 0.005


def smooth_step(x, width: float):
    """Smooth step 0 -> 1 around x = 0 (logistic with scale ``width``, in the units of x)."""
    return 0.5 * (1.0 + ca.tanh(x / (2.0 * width)))


def blend_step(x, half_width: float):
    """Step 0 -> 1 over -half_width <= x <= half_width, exactly 0 below and 1 above: the quintic
    smoothstep 6 s^5 - 15 s^4 + 10 s^3 of s = (x + half_width) / (2 half_width) clipped to 0..1, twice
    continuously differentiable."""
    s = ca.fmin(ca.fmax((x + half_width) / (2.0 * half_width), 0.0), 1.0)
    return s**3 * (10.0 - 15.0 * s + 6.0 * s**2)


def smooth_ramp(x, width: float):
    """Smooth max(x, 0): x times the blend step; exact for |x| >= width."""
    return x * blend_step(x, width)


class F16Engine:
    """TGEAR, PDOT, RTAU and THRUST from the ``engine`` section of ``f16.json``.

    ``law`` is the engine option ("book" or "smooth"); ``kind`` the interpolation of the thrust tables
    ("linear" or "spline", see :class:`ocp.physics.tables.Axis`).
    """

    def __init__(self, data: dict, law: str, kind: str):
        self.data = data
        self.law = law
        thrust = data["thrust"]
        self.alt_axis = Axis(thrust["alt_ft"], kind)
        self.mach_axis = Axis(thrust["mach"], kind)

    def commanded_power(self, thtl):
        """TGEAR: commanded power (percent) at throttle ``thtl`` (0..1)."""
        t = self.data["tgear"]
        low = t["low_slope"] * thtl
        high = t["high_slope"] * thtl + t["high_offset"]
        if self.law == "smooth":
            return low + (high - low) * smooth_step(thtl - t["breakpoint_throttle"], SMOOTH_THROTTLE_WIDTH)
        return ca.if_else(thtl <= t["breakpoint_throttle"], low, high)

    def power_rate(self, power, c):
        """PDOT: rate (percent/s) of the power level ``power`` toward the commanded power ``c`` (percent)."""
        e = self.data["pdot"]
        ab, up, down, k_ab = (e["afterburner_threshold_percent"], e["spool_up_target_percent"],
                              e["spool_down_target_percent"], e["afterburner_rate_per_s"])  # fmt: skip
        if self.law == "book":
            p2 = ca.if_else(c >= ab, ca.if_else(power >= ab, c, up), ca.if_else(power >= ab, down, c))
            rate = ca.if_else(power >= ab, k_ab, self.rtau(p2 - power))
            return rate * (p2 - power)

        w_c = blend_step(c - ab, SMOOTH_POWER_WIDTH)

        def blended(x):
            w_x = blend_step(x - ab, SMOOTH_POWER_WIDTH)
            return (
                w_c * w_x * k_ab * (c - x)
                + w_c * (1 - w_x) * self.rtau(up - x) * (up - x)
                + (1 - w_c) * w_x * k_ab * (down - x)
                + (1 - w_c) * (1 - w_x) * self.rtau(c - x) * (c - x)
            )

        # the blend of the four branches, less its value at power = command: an exact equilibrium there
        return blended(power) - blended(c)

    def rtau(self, dp):
        """RTAU: reciprocal time constant (1/s) of the power lag for a power step dp (percent)."""
        if self.law == "smooth":
            w = SMOOTH_POWER_WIDTH
            return 1.0 - 0.036 * (smooth_ramp(dp - 25.0, w) - smooth_ramp(dp - 50.0, w))
        return ca.if_else(dp <= 25.0, 1.0, ca.if_else(dp >= 50.0, 0.1, 1.9 - 0.036 * dp))

    def thrust(self, power, h, mach):
        """THRUST (N) at ``power`` (percent), altitude ``h`` (m) and Mach number ``mach``: idle, MIL and
        maximum tables (lbf over ft and Mach) interpolated linearly in power."""
        t = self.data["thrust"]
        b_alt = self.alt_axis.basis(h / FT)
        b_mach = self.mach_axis.basis(mach)
        idle, mil, mx = (lookup2(b_alt, b_mach, t[k]) for k in ("idle_lbf", "mil_lbf", "max_lbf"))
        low = idle + (mil - idle) * power / 50.0
        high = mil + (mx - mil) * (power - 50.0) / 50.0
        if self.law == "smooth":
            lbf = low + (high - low) * blend_step(power - 50.0, SMOOTH_POWER_WIDTH)
        else:
            lbf = ca.if_else(power < 50.0, low, high)
        return lbf * LBF
