"""F-16 low-fidelity nonlinear model of Stevens & Lewis (aerodynamic and engine data of NASA TP-1538).

Source: B. L. Stevens and F. L. Lewis, *Aircraft Control and Simulation*, 2nd ed. (Wiley, 2003),
Appendix A (subroutines F, ADC, TGEAR, PDOT, RTAU, THRUST, DAMP, CX ... DNDR); the same figures appear in
the 3rd edition with E. N. Johnson (2015). The tables come from Nguyen et al., *Simulator Study of
Stall/Post-Stall Characteristics of a Fighter Airplane with Relaxed Longitudinal Static Stability*, NASA
TP-1538 (1979). The ``"morelli"`` option uses E. A. Morelli, *Global Nonlinear Parametric Modeling with
Application to F-16 Aerodynamics*, American Control Conference (1998). The numbers are in ``f16.json``
beside this module, with the public ports they were transcribed from and the variants found between them.
This module assembles the model; the aerodynamic coefficients are built in :mod:`ocp.models.f16_aero`,
the engine laws in :mod:`ocp.models.f16_engine`, and every table is looked up by :mod:`ocp.physics.tables`.

Units: SI and radians at the interface (states of :mod:`ocp.physics.aircraft`, controls in rad, parameters in kg,
kg m^2, kg m^2/s); ``throttle`` is 0..1 and the engine state ``power`` is in percent (0..100), the book's
units. Inside, the tables take degrees: alpha and beta are converted with the book's 57.29578, the
control deflections with 180/pi (so that a deflection given in degrees and converted to radians at the
interface reaches the table unchanged).

Validity: alpha -10..45 deg, beta -30..30 deg, Mach 0..1, altitude 0..50 000 ft (0..15 240 m), power
0..100 %; these are flagged (``Variable.valid_lower/upper``), never enforced. Control travel: elevator
+-25 deg, aileron +-21.5 deg, rudder +-30 deg, throttle 0..1. The centre of gravity ``xcg`` (fraction of
the mean chord, reference 0.35) is accepted in 0.1..0.6. Flat non-rotating Earth, no wind, no actuators.

Options (``F16(layout="wind", interpolation="linear", moments="book", engine="book", **parameters)``):

* ``interpolation="linear"`` (default): the original lookup, piecewise-linear in each argument (bilinear
  for two) with linear extrapolation of the end segment outside the breakpoints. Reproduces the book's
  digits; use it for trim, linearization and checks against published results. It is only C0: the
  derivatives jump at every breakpoint (alpha every 5 deg, elevator every 12 deg, beta every 5 or 10 deg);
  exactly on a breakpoint the Jacobian is the mean of the two slopes (what a central difference gives).
* ``interpolation="bspline"``: every table (aerodynamic and thrust) as a C2 cubic interpolating spline
  with natural end conditions (``a + b x + sum c_i |x - x_i|^3``), extended linearly beyond the end
  breakpoints; it passes through every table value. Pure SX expressions, like the other options, so
  the model stays an SXFunction and can be generated as C. Use it for gradient-based optimal control.
* ``interpolation="morelli"``: Morelli's global polynomial fit of the same aerodynamics (smooth, no
  breakpoints; thrust tables as in ``"bspline"``). Use it for gradient-based work where a fit is
  preferred to an interpolant; it is not the book's data and does not reproduce its digits.
* ``moments="book"`` (default): the book's rounded constants c1..c9 in the moment equations, which the
  published tables were computed with (Table 3.5-2 to the printed digits). They follow the inertia
  parameters: ``c_k = (c_k,book / c_k(J_nominal)) * c_k(J)``, the book's value at the nominal inertias.
  ``moments="exact"``: the exact inertia algebra of :mod:`ocp.physics.rigid_body` (about 2e-4 relative
  difference in p_dot, q_dot, r_dot at the Table 3.5-2 state).
* ``engine="book"`` (default): the book's piecewise power lag. ``engine="smooth"``: the same law with
  the branches blended smoothly (see below); use it with ``"bspline"``/``"morelli"`` in collocation.

Engine: commanded power ``tgear(throttle)`` = 64.94 throttle up to 0.77 (50 % = MIL), 217.38 throttle -
117.38 above (100 % = max afterburner). The power lag (PDOT) drives ``power`` toward the command with a
rate 5 1/s in afterburner and ``rtau(dp)`` (1 for dp <= 25, 0.1 for dp >= 50, linear between) below; it
spools toward 60 % while the command is in afterburner and the power still below 50 %, and toward 40 %
in the opposite case. Thrust interpolates idle, MIL and maximum tables (lbf, bilinear in altitude and
Mach, the original extrapolation) linearly in power. The engine's angular momentum (160 slug ft^2/s
along body x, parameter ``engine_angular_momentum``) enters as a rotor angular momentum.

* Trim: the book's law is smooth near every equilibrium ``power = commanded_power(throttle)``
  (``power_dot = 0`` there, slope -1 or -5 1/s) except exactly at 50 %, where its derivative is the
  afterburner branch's. Trim code sets ``power = commanded_power(throttle)``; the method is public.
* The book's law jumps across power = 50 % and command = 50 % and has kinks at dp = 25 and 50, and
  tgear and the thrust interpolation have kinks at throttle 0.77 and power 50 %: a collocation whose
  power or throttle crosses them needs ``engine="smooth"``. There the two branches of tgear are blended
  with the weight ``(1 + tanh(x / 2w)) / 2`` (w = 0.005 of throttle); the branches of the power lag
  and of the thrust at the 50 % switches (in power and in command) with the quintic smoothstep over
  50 +- 10 % (twice continuously differentiable, exactly 0 or 1 outside), and the kinks of rtau
  become ramps ``x s(x)`` over +-10 % of the same smoothstep. The rate used is the blended law minus
  its own value at ``power = command``: ``power_dot = 0`` exactly at ``power = commanded_power``, it
  has the sign of ``command - power`` everywhere (slope -1 to -5.9 1/s at the equilibria). The width
  lets a collocation with intervals of a few tenths of a second follow an afterburner light-off (the
  book's rate jumps there from about 10 to 250 %/s); its cost against the book's law, measured on a
  grid of power and command 0..100 % (steps 0.1 %) and of altitude 0..15 km and Mach 0..1: the
  thrust differs by at most 270 N (1.4 % of the thrust there), only for power within 40..60 %; the
  power rate by at most 1.35 %/s (the rounded rtau corners) where power and command are both outside
  40..60 %, by up to 120 %/s inside that band, and not at all farther than 10 % from every switch.

Atmosphere: the book's ADC, not ISA: T = 519 (1 - 0.703e-5 h_ft) degR, 390 degR from 35 000 ft (a
jump of 1.3 degR there), rho = 2.377e-3 (1 - 0.703e-5 h_ft)^4.14 slug/ft^3 at all altitudes,
a = sqrt(1.4 * 1716.3 T). Gravity is constant, g = 32.17 ft/s^2. Mass: weight 20490.446 lbf with this g
(636.94 slug, the book's 1/m = 1.57e-3 per slug).

Quirks reproduced or resolved (details in ``f16.json``):

* CL and CN are tabulated against |beta| and multiplied by sign(beta). They are built here as the odd
  extension of the tables over signed beta, identical in value (including the extrapolation) but with
  the correct derivative at beta = 0, where sign() would give a zero slope.
* The Fortran clips the signed-beta index only at -3; here every table extrapolates its end segment.
* The CZ sideslip factor uses the literal 57.3; aileron and rudder enter as ail/20 and rdr/30.
* cg shift: Cm += CZT (0.35 - xcg), Cn -= CYT (0.35 - xcg) cbar/b, with the damping terms in CZT, CYT.
* Table variants: CZ0 -0.416/-1.366, the CL "B" set and DLDR -0.002 (these reproduce the published
  checks), DNDA 0.016, the damping values as printed (CYp(45) = -2.27, Cmq(-5) = -0.540), idle thrust
  -710 lbf at Mach 0.6/10 000 ft.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from importlib import resources
from typing import ClassVar

import casadi as ca

from ocp.core.cache import cached
from ocp.core.errors import UnknownNameError
from ocp.core.model import ReferenceGeometry, positive
from ocp.core.units import DEG, FT, LBF, SLUG
from ocp.core.variables import Variable
from ocp.physics.aircraft import FlightState, MassProperties, RigidBodyAircraft
from ocp.physics.atmosphere import AirState
from ocp.physics.rigid_body import inertia_tensor

from .f16_aero import MorelliAerodynamics, TableAerodynamics
from .f16_engine import F16Engine

SLUG_FT2 = SLUG * FT**2  # kg m^2 per slug ft^2
RANKINE = 5.0 / 9.0  # K per degR
PSF = LBF / FT**2  # Pa per lbf/ft^2

INTERPOLATIONS = ("linear", "bspline", "morelli")
MOMENT_OPTIONS = ("book", "exact")
ENGINE_OPTIONS = ("book", "smooth")

# the book's nominal trim throttle (Table 3.6-3, 502 ft/s at sea level): default throttle and power
NOMINAL_THROTTLE = 0.1385


def load_data() -> dict:
    """The content of ``f16.json`` (the book's units: ft, slug, lbf, degR, deg)."""
    return json.loads(resources.files("ocp.models").joinpath("f16.json").read_text())


def _is_symbolic(*args) -> bool:
    return any(isinstance(a, ca.SX | ca.MX | ca.DM) for a in args)


def _numeric_function(builder: Callable, n_args: int) -> ca.Function:
    """``builder`` (a CasADi expression builder of ``n_args`` scalars, one or a tuple of outputs) as a
    Function of numbers."""
    symbols = [ca.SX.sym(f"arg{i}") for i in range(n_args)]
    out = builder(*symbols)
    return ca.Function("f16_helper", symbols, list(out) if isinstance(out, tuple) else [out])


def moment_constants(Jx, Jy, Jz, Jxz) -> dict:
    """The book's c1..c9 from the inertias (any consistent units; floats or CasADi expressions)."""
    gam = Jx * Jz - Jxz**2
    return {
        "c1": ((Jy - Jz) * Jz - Jxz**2) / gam,
        "c2": (Jx - Jy + Jz) * Jxz / gam,
        "c3": Jz / gam,
        "c4": Jxz / gam,
        "c5": (Jz - Jx) / Jy,
        "c6": Jxz / Jy,
        "c7": 1.0 / Jy,
        "c8": (Jx * (Jx - Jy) + Jxz**2) / gam,
        "c9": Jx / gam,
    }


class F16(RigidBodyAircraft):
    """Stevens & Lewis F-16; see the module docstring for sources, units, options and quirks."""

    name = "f16"
    description = "F-16, Stevens & Lewis low-fidelity model (NASA TP-1538 tables), afterburning turbofan"
    source = "Stevens & Lewis, Aircraft Control and Simulation (2003), Appendix A; NASA TP-1538 (1979)"
    handling_class = "IV"  # MIL-F-8785C aircraft class
    flight_phase_category = "A"  # MIL-F-8785C flight-phase category (default)
    default_trim_controls = ("throttle", "elevator", "aileron", "rudder")
    climb_control = "throttle"  # held fixed when the climb angle is free
    reference_speed = 502 * 0.3048  # m/s, the book's nominal trim speed (502 ft/s)
    envelope: ClassVar[dict] = {
        "alpha": (-10 * DEG, 45 * DEG),
        "beta": (-30 * DEG, 30 * DEG),
        "mach": (0.0, 1.0),
        "h": (0.0, 50000 * FT),
        "power": (0.0, 100.0),
    }

    def reference_geometry(self) -> ReferenceGeometry:
        """The book's S = 300 ft^2, b = 30 ft, cbar = 11.32 ft, in m^2 and m."""
        geo = self.data["geometry"]
        return ReferenceGeometry(geo["S_ft2"] * FT**2, geo["b_ft"] * FT, geo["cbar_ft"] * FT)

    def __init__(
        self,
        layout: str = "wind",
        interpolation: str = "linear",
        moments: str = "book",
        engine: str = "book",
        **parameter_overrides: float,
    ):
        for kind, value, allowed in (
            ("interpolation option", interpolation, INTERPOLATIONS),
            ("moments option", moments, MOMENT_OPTIONS),
            ("engine option", engine, ENGINE_OPTIONS),
        ):
            if value not in allowed:
                raise UnknownNameError(kind, str(value), list(allowed))
        self.interpolation = interpolation
        #: generated C looks the linear tables up by index (ocp.physics.table_index)
        self.indexed_lookups = interpolation == "linear"
        self.moments = moments
        self.engine = engine
        self.data = load_data()
        kind = "linear" if interpolation == "linear" else "spline"
        #: the engine's laws as CasADi expressions (``engine`` is the option's name)
        self.powerplant = F16Engine(self.data["engine"], engine, kind)
        #: the aerodynamic coefficients of a flight state (TableAerodynamics or MorelliAerodynamics)
        self.aerodynamics = (
            MorelliAerodynamics(self.data)
            if interpolation == "morelli"
            else TableAerodynamics(self.data, kind)
        )
        self._set_moment_constants()
        super().__init__(layout, **parameter_overrides)

    def _set_moment_constants(self):
        """The nominal inertias (kg m^2) and the factors c_k,book / c_k(J_nominal) that let the book's
        rounded constants follow the inertia parameters (``moments="book"``)."""
        mp = self.data["mass_properties"]
        self._nominal_inertia = [mp[k] * SLUG_FT2 for k in ("Jxx_slug_ft2", "Jyy_slug_ft2", "Jzz_slug_ft2",
                                                             "Jxz_slug_ft2")]  # fmt: skip
        exact = moment_constants(*self._nominal_inertia)
        book = self.data["moment_constants"]
        self._book_factor = {}
        for k, value in exact.items():
            per_inertia = f"{k}_per_slug_ft2" in book
            c_book = book[f"{k}_per_slug_ft2"] / SLUG_FT2 if per_inertia else book[k]
            self._book_factor[k] = c_book / value

    def _evaluate(self, key: str, builder: Callable, *args):
        """``builder(*args)`` on CasADi symbols directly; for numbers through a Function built once per
        model and ``key`` (kept on the model by :func:`ocp.core.cache.cached`), giving floats."""
        if _is_symbolic(*args):
            return builder(*args)
        fn = cached(self, ("f16_numeric", key), lambda: _numeric_function(builder, len(args)))
        out = fn(*args)
        return tuple(float(v) for v in out) if isinstance(out, tuple) else float(out)

    # --- schemas --------------------------------------------------------------------------------
    def control_variables(self):
        lim = self.data["control_limits"]
        return [
            Variable("throttle", "-", "throttle lever 0..1 (0.77 = MIL, 1 = max afterburner)",
                     lower=lim["throttle"][0], upper=lim["throttle"][1], nominal=0.5, default=NOMINAL_THROTTLE),
            Variable("elevator", "rad", "elevator, trailing edge down positive (nose-down moment)",
                     lower=lim["elevator_deg"][0] * DEG, upper=lim["elevator_deg"][1] * DEG, nominal=0.1),
            Variable("aileron", "rad", "aileron, positive gives a negative (left-wing-down) rolling moment",
                     lower=lim["aileron_deg"][0] * DEG, upper=lim["aileron_deg"][1] * DEG, nominal=0.1),
            Variable("rudder", "rad", "rudder, positive gives positive side force and nose-left yaw",
                     lower=lim["rudder_deg"][0] * DEG, upper=lim["rudder_deg"][1] * DEG, nominal=0.1),
        ]  # fmt: skip

    def parameter_variables(self):
        mp = self.data["mass_properties"]
        geo = self.data["geometry"]
        Jx, Jy, Jz, Jxz = self._nominal_inertia
        lo, hi = geo["xcg_range"]
        return [
            positive("mass", "kg", "aircraft mass (weight 20490.446 lbf at g = 32.17 ft/s^2)",
                     mp["mass_slug"] * SLUG),
            positive("Ixx", "kg m^2", "roll moment of inertia", Jx),
            positive("Iyy", "kg m^2", "pitch moment of inertia", Jy),
            positive("Izz", "kg m^2", "yaw moment of inertia", Jz),
            Variable("Ixz", "kg m^2", "product of inertia xz (integral of x z dm)", default=Jxz, nominal=1000.0),
            Variable("xcg", "-", "centre of gravity, fraction of the mean chord aft of its leading edge",
                     lower=lo, upper=hi, nominal=geo["xcg_default"], default=geo["xcg_default"]),
            Variable("engine_angular_momentum", "kg m^2/s", "engine rotor angular momentum along body x",
                     default=mp["engine_angular_momentum_slug_ft2_s"] * SLUG_FT2, nominal=200.0),
        ]  # fmt: skip

    def extra_state_variables(self):
        default_power = self.commanded_power(NOMINAL_THROTTLE)
        return [Variable("power", "%", "engine power level, percent (50 = MIL, 100 = max afterburner)",
                         nominal=50.0, default=default_power)]  # fmt: skip

    def extra_output_variables(self):
        return [
            Variable("thrust", "N", "engine thrust along body x", nominal=3e4),
            Variable("commanded_power", "%", "commanded power tgear(throttle), percent", nominal=50.0),
            Variable("An", "-", "normal acceleration -qbar S CZT / (m g) in g, g = 32.17 ft/s^2 (book)"),
            Variable("Alat", "-", "lateral acceleration qbar S CYT / (m g) in g, g = 32.17 ft/s^2 (book)"),
            Variable("CX", "-", "total body x force coefficient (aerodynamic, with damping)", nominal=0.05),
            Variable("CY", "-", "total body y force coefficient", nominal=0.05),
            Variable("CZ", "-", "total body z force coefficient", nominal=0.5),
            Variable("Cl", "-", "total rolling moment coefficient (reference b)", nominal=0.01),
            Variable(
                "Cm", "-", "total pitching moment coefficient (reference cbar, about the cg)", nominal=0.05
            ),
            Variable("Cn", "-", "total yawing moment coefficient (reference b, about the cg)", nominal=0.01),
        ]

    # --- environment ----------------------------------------------------------------------------
    def atmosphere(self, h) -> AirState:
        """The book's ADC at altitude ``h`` (m): temperature K, pressure Pa, density kg/m^3, speed of
        sound m/s. Accepts numbers or CasADi expressions."""
        return AirState(*self._evaluate("adc", self._adc, h))

    def _adc(self, h):
        c = self.data["atmosphere_adc"]["constants"]
        h_ft = h / FT
        tfac = 1.0 - c["lapse_factor_per_ft"] * h_ft
        T_R = ca.if_else(h_ft >= c["tropopause_ft"], c["T_stratosphere_R"], c["T0_R"] * tfac)
        rho = c["rho0_slug_ft3"] * tfac ** c["density_exponent"]
        ps = c["R_static_pressure"] * rho * T_R
        a = ca.sqrt(c["gamma"] * c["R_speed_of_sound_ft_lbf_per_slug_R"] * T_R)
        return T_R * RANKINE, ps * PSF, rho * SLUG / FT**3, a * FT

    def gravity(self, h, fs):
        return self.data["mass_properties"]["g_ft_s2"] * FT

    # --- engine (laws in ocp.models.f16_engine) ---------------------------------------------------
    def commanded_power(self, throttle):
        """TGEAR: commanded power (percent) at ``throttle`` (0..1); numbers or CasADi expressions.
        With ``engine="smooth"`` the two branches are blended over about +-0.01 in throttle."""
        return self._evaluate("tgear", self.powerplant.commanded_power, throttle)

    def steady_model_states(self, state: dict, controls: dict) -> dict:
        """The engine state at its equilibrium for ``controls``: ``{"power": commanded_power(throttle)}``
        (percent); ``state`` is not needed. Numbers or CasADi expressions."""
        throttle = controls.get("throttle", self.controls["throttle"].default)
        return {"power": self.commanded_power(throttle)}

    def power_rate(self, power, commanded):
        """PDOT: rate of the power level (percent/s) at ``power`` and ``commanded`` power (percent)."""
        return self._evaluate("pdot", self.powerplant.power_rate, power, commanded)

    def thrust(self, power, h, mach):
        """THRUST (N) at ``power`` (percent), altitude ``h`` (m) and Mach number; numbers or expressions."""
        return self._evaluate("thrust", self.powerplant.thrust, power, h, mach)

    # --- aerodynamics (builders in ocp.models.f16_aero) -------------------------------------------
    def coefficients(self, fs: FlightState) -> dict:
        """Total body-axis coefficients CX, CY, CZ, Cl, Cm, Cn (damping and cg shift included) and the
        thrust (N), computed once per flight state (forces, moments and outputs all ask for them)."""
        return cached(fs, "f16_coefficients", lambda: self._coefficients(fs))

    def _coefficients(self, fs: FlightState) -> dict:
        values = self.aerodynamics(fs)
        values["thrust"] = self.powerplant.thrust(fs.extra_states["power"], fs.h, fs.mach)
        return values

    # --- the hooks of RigidBodyAircraft ---------------------------------------------------------
    def mass_properties(self, fs: FlightState) -> MassProperties:
        p = fs.parameters
        J = inertia_tensor(p["Ixx"], p["Iyy"], p["Izz"], 0.0, p["Ixz"], 0.0)
        return MassProperties(p["mass"], J, ca.vertcat(p["engine_angular_momentum"], 0, 0))

    def forces_and_moments(self, fs: FlightState):
        geo = self.data["geometry"]
        S, b, cbar = geo["S_ft2"] * FT**2, geo["b_ft"] * FT, geo["cbar_ft"] * FT
        qS = fs.dynamic_pressure * S
        c = self.coefficients(fs)
        force = ca.vertcat(qS * c["CX"] + c["thrust"], qS * c["CY"], qS * c["CZ"])
        moment = ca.vertcat(qS * b * c["Cl"], qS * cbar * c["Cm"], qS * b * c["Cn"])
        return force, moment

    def angular_acceleration(self, fs: FlightState, moment, mass_properties: MassProperties):
        """The book's moment equations with its constants c1..c9 (``moments="book"``), or None."""
        if self.moments == "exact":
            return None
        p = fs.parameters
        exact = moment_constants(p["Ixx"], p["Iyy"], p["Izz"], p["Ixz"])
        c = {k: self._book_factor[k] * v for k, v in exact.items()}
        hx = p["engine_angular_momentum"]
        P, Q, R = fs.p, fs.q, fs.r
        L, M, N = moment[0], moment[1], moment[2]
        p_dot = (c["c2"] * P + c["c1"] * R + c["c4"] * hx) * Q + c["c3"] * L + c["c4"] * N
        q_dot = (c["c5"] * P - c["c7"] * hx) * R + c["c6"] * (R**2 - P**2) + c["c7"] * M
        r_dot = (c["c8"] * P - c["c2"] * R + c["c9"] * hx) * Q + c["c4"] * L + c["c9"] * N
        return ca.vertcat(p_dot, q_dot, r_dot)

    def extra_state_derivatives(self, fs: FlightState) -> dict:
        command = self.powerplant.commanded_power(fs.controls["throttle"])
        return {"power": self.powerplant.power_rate(fs.extra_states["power"], command)}

    def extra_outputs(self, fs: FlightState) -> dict:
        c = self.coefficients(fs)
        geo = self.data["geometry"]
        weight = fs.parameters["mass"] * self.gravity(fs.h, fs)
        qS = fs.dynamic_pressure * geo["S_ft2"] * FT**2
        return dict(
            c,
            commanded_power=self.powerplant.commanded_power(fs.controls["throttle"]),
            An=-qS * c["CZ"] / weight,
            Alat=qS * c["CY"] / weight,
        )
