"""JSBSim engines (piston + propeller, turbine) translated to ocp, checked against JSBSim itself.

References: the ``jsbsim`` 1.3.3 wheel (propulsion forces and moments, total forces and
accelerations at the same state, with the engine at JSBSim's steady state) and
../shared/reference/jsbsim/checks.md (JSBSim's trims of the c172x and the 737).
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from jsbsim_checks import (
    AIR_NAMES,
    AIR_PROPERTIES,
    FT,
    jsbsim,
    jsbsim_trim,
    needs_jsbsim,
    propulsion_totals,
    relative_error,
)

import ocp
from ocp.jsbsim import reference
from ocp.jsbsim.aircraft import COMMANDS
from ocp.jsbsim.properties import AirData
from ocp.jsbsim.propulsion import EngineInputs, total_pressure

SPEEDS = {"c172x": (150.0, 250.0), "737": (350.0, 750.0), "T38": (350.0, 750.0)}  # u, ft/s
COMMANDED = ("elevator", "aileron", "rudder")


def _translated(model):
    """Aerodynamics + engines as a Function of JSBSim's own air data, body velocity and rates
    (air-relative and inertial), Mach, commands, engine states and c.g. (JSBSim units)."""
    air = {n: ca.SX.sym(n) for n in AIR_NAMES}
    uvw, pqr, pqri, mach = ca.SX.sym("uvw", 3), ca.SX.sym("pqr", 3), ca.SX.sym("pqri", 3), ca.SX.sym("mach")
    engines = model.engines
    n = len(engines.engines)
    throttle, xs, cg = ca.SX.sym("throttle"), ca.SX.sym("x", n), ca.SX.sym("cg", 3)
    controls = {c: ca.SX.sym(c) for c in COMMANDED}
    commands = {COMMANDS[c][0]: controls[c] for c in COMMANDED}
    for e in engines.engines:
        commands[f"fcs/throttle-cmd-norm[{e.index}]"] = throttle
        if e.engine.kind == "piston" and e.index not in model.computed_mixture:
            commands[f"fcs/mixture-cmd-norm[{e.index}]"] = 1.0  # JSBSim's set-running sets it to 1
    cg_list = [cg[0], cg[1], cg[2]]
    force, moment, resolver = model.data.forces(AirData(**air), commands, cg_list)
    env = EngineInputs(uvw=uvw, pqr=pqr, pqr_inertial=pqri, rho=air["rho"], pressure=air["pressure"],
                       total_pressure=total_pressure(air["pressure"], mach), temperature=air["temperature"],
                       sound_speed=air["sound_speed"], cg_in=cg_list)  # fmt: skip
    out = engines.evaluate(
        resolver, env, {engines.state_name(e): xs[i] for i, e in enumerate(engines.engines)}
    )
    thrust = ca.vertcat(*[r["thrust"] for r in out["engines"]])
    rates = ca.vertcat(*out["derivatives"].values())
    inputs = [
        ca.vertcat(*air.values()),
        uvw,
        pqr,
        pqri,
        mach,
        throttle,
        ca.vertcat(*controls.values()),
        xs,
        cg,
    ]
    return ca.Function("translated", inputs, [out["force"], out["moment"], thrust, rates,
                                              ca.vertcat(force + out["force"], moment + out["moment"])])  # fmt: skip


def _jsbsim_at(aircraft, rng, model, frame=False):
    """A fresh JSBSim at a random in-envelope state with random commands, its engines running at
    their steady state (FGPropulsion::GetSteadyState) for the throttle; with ``frame`` two more
    frames at zero time step, so that the totals and accelerations are of that engine state (at a
    zero time step FGTurbine computes its trim thrust, which applies the bleed before the
    afterburner: only without afterburner is that the running thrust)."""
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    fdm.set_debug_level(0)
    fdm.load_model(aircraft)
    lo, hi = SPEEDS[aircraft]
    u = rng.uniform(lo, hi)
    state = {"ic/u-fps": u, "ic/v-fps": rng.uniform(-0.1, 0.1) * u, "ic/w-fps": rng.uniform(-0.05, 0.2) * u,
             "ic/p-rad_sec": rng.uniform(-0.3, 0.3), "ic/q-rad_sec": rng.uniform(-0.2, 0.2),
             "ic/r-rad_sec": rng.uniform(-0.2, 0.2), "ic/phi-deg": rng.uniform(-40, 40),
             "ic/theta-deg": rng.uniform(-10, 15), "ic/psi-deg": rng.uniform(0, 360),
             "ic/h-sl-ft": rng.uniform(500, 15000)}  # fmt: skip
    commands = {c: rng.uniform(-0.5, 0.5) for c in COMMANDED}
    throttle = rng.uniform(0.3, 1.0)
    for key, value in state.items():
        fdm[key] = value
    for key, value in commands.items():  # before the first frame: actuators start at their input
        fdm[COMMANDS[key][0]] = value
    reference.start_engines(
        fdm, {f"fcs/throttle-cmd-norm[{e.index}]": throttle for e in model.engines.engines}
    )
    fdm.get_propulsion().get_steady_state()
    if frame:  # two: aero/cl-squared is the previous frame's lift, which depends on alphadot
        fdm.run_ic()
        fdm.run_ic()
    return fdm, throttle, commands


def _inputs(fdm, model, throttle, commands):
    air = [fdm[p] for p in AIR_PROPERTIES]
    uvw = [fdm[f"velocities/{c}-aero-fps"] for c in "uvw"]
    pqr = [fdm[f"velocities/{c}-aero-rad_sec"] for c in "pqr"]
    pqri = [fdm[f"velocities/{c}i-rad_sec"] for c in "pqr"]
    xs = [fdm[f"propulsion/engine[{e.index}]/propeller-rpm"] if e.engine.kind == "piston"
          else fdm[f"propulsion/engine[{e.index}]/n2"] for e in model.engines.engines]  # fmt: skip
    cg = [fdm[f"inertia/cg-{c}-in"] for c in "xyz"]
    return [air, uvw, pqr, pqri, fdm["velocities/mach"], throttle, [commands[c] for c in COMMANDED], xs, cg]


@needs_jsbsim
@pytest.mark.parametrize("aircraft", ["c172x", "737", "T38"])
def test_engine_forces_and_moments_match_jsbsim(aircraft):
    """Thrust, propulsive force and moment (propeller torque, gyroscopic moment, p-factor, thrust
    line) at JSBSim's steady engine state agree to rounding, and the translated state derivative
    (propeller torque balance, spool) is zero there. T38: two afterburning turbines (augmethod 2,
    the throttle position is twice the command), so random throttles reach the afterburner."""
    model = ocp.load_model("jsbsim", aircraft=aircraft)
    f = _translated(model)
    rng = np.random.default_rng(11)
    worst = {"thrust": 0.0, "force": 0.0, "moment": 0.0, "rate": 0.0}
    for _ in range(4):
        fdm, throttle, commands = _jsbsim_at(aircraft, rng, model)
        force, moment, thrust, rates, _ = (
            np.array(v).ravel() for v in f(*_inputs(fdm, model, throttle, commands))
        )
        ref_thrust = np.array(
            [fdm[f"propulsion/engine[{e.index}]/thrust-lbs"] for e in model.engines.engines]
        )
        ref_force, ref_moment = propulsion_totals(fdm)
        worst["thrust"] = max(worst["thrust"], relative_error(thrust, ref_thrust))
        worst["force"] = max(worst["force"], relative_error(force, ref_force))
        worst["moment"] = max(worst["moment"], relative_error(moment, ref_moment))
        # d(RPM)/dt in RPM/s, dN2/dt in %/s: zero at JSBSim's steady state (JSBSim stops within
        # 1e-4 lbf of thrust change per half-second step)
        worst["rate"] = max(worst["rate"], float(np.max(np.abs(rates))))
    assert worst["thrust"] < 1e-12 and worst["force"] < 1e-12 and worst["moment"] < 1e-12, worst
    assert worst["rate"] < 1e-3, worst


@needs_jsbsim
@pytest.mark.parametrize(
    ("aircraft", "total_tol", "angular_tol"), [("c172x", 1e-3, 1e-2), ("737", 1e-12, 1e-4)]
)
def test_total_forces_and_accelerations_match_jsbsim(aircraft, total_tol, angular_tol):
    """Total force and moment (aerodynamics + engines) to rounding; the model's own body
    accelerations (u, v, w from the wind-layout derivative; p, q, r) against JSBSim's. JSBSim's
    translational accelerations carry the Earth's rotation (centripetal up to 0.11 ft/s^2,
    Coriolis 2 Omega V up to 0.11 ft/s^2 at 750 ft/s) and JSBSim's gravity falls with altitude
    (-0.1 % at 15000 ft, 0.03 ft/s^2): the tolerance is 0.3 ft/s^2 on u, v, w dot. The angular
    accelerations carry only the Earth's rate in the gyroscopic terms (below 1e-4 rad/s^2). The
    c172x's tolerances are wider: at one state in four, JSBSim's piston power in the zero-time-step
    frames that make its totals current is 21 hp (10 %) below the steady value it had a frame
    before, with the same manifold pressure, speed and mixture, which moves the roll moment by
    4 lbf ft (4e-4 of the largest moment, 0.004 rad/s^2); the engine check above, at the steady
    state itself, agrees to rounding."""
    model = ocp.load_model("jsbsim", aircraft=aircraft)
    f = _translated(model)
    rng = np.random.default_rng(5)
    worst_total = worst_lin = worst_ang = 0.0
    for _ in range(4):
        fdm, throttle, commands = _jsbsim_at(aircraft, rng, model, frame=True)
        total = np.array(f(*_inputs(fdm, model, throttle, commands))[4]).ravel()
        ref = np.array(
            [fdm[f"forces/fb{c}-total-lbs"] for c in "xyz"] + [fdm[f"moments/{c}-total-lbsft"] for c in "lmn"]
        )
        scale = np.r_[[np.abs(ref[:3]).max()] * 3, [np.abs(ref[3:]).max()] * 3]
        worst_total = max(worst_total, float(np.max(np.abs(total - ref) / scale)))
        # the model's own state (wind layout), its derivative turned into body accelerations
        x = {"V": fdm["velocities/vt-fps"] * FT, "alpha": fdm["aero/alpha-rad"], "beta": fdm["aero/beta-rad"],
             "p": fdm["velocities/p-rad_sec"], "q": fdm["velocities/q-rad_sec"], "r": fdm["velocities/r-rad_sec"],
             "phi": fdm["attitude/phi-rad"], "theta": fdm["attitude/theta-rad"], "psi": fdm["attitude/psi-rad"],
             "north": 0.0, "east": 0.0, "h": fdm["position/h-sl-ft"] * FT}  # fmt: skip
        for i, e in enumerate(model.engines.engines):
            x[model.engines.state_name(e)] = _inputs(fdm, model, throttle, commands)[7][i]
        u = {**commands, "throttle": throttle}
        if "gear" in model.control_names:
            u["gear"] = 1.0  # JSBSim's default: gear down
        values = model.dynamics(
            model.states.to_array(x), model.controls.to_array(u), model.parameters.to_array({})
        )
        xdot = dict(zip(model.state_names, np.array(values).ravel(), strict=True))
        V, a, b = x["V"], x["alpha"], x["beta"]
        Vd, ad, bd = xdot["V"], xdot["alpha"], xdot["beta"]
        ca_, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
        lin = np.array([Vd * ca_ * cb - V * sa * cb * ad - V * ca_ * sb * bd, Vd * sb + V * cb * bd,
                        Vd * sa * cb + V * ca_ * cb * ad - V * sa * sb * bd]) / FT  # fmt: skip
        ang = np.array([xdot[k] for k in ("p", "q", "r")])
        ref_lin = np.array([fdm[f"accelerations/{c}dot-ft_sec2"] for c in "uvw"])
        ref_ang = np.array([fdm[f"accelerations/{c}dot-rad_sec2"] for c in "pqr"])
        worst_lin = max(worst_lin, float(np.max(np.abs(lin - ref_lin))))
        worst_ang = max(worst_ang, float(np.max(np.abs(ang - ref_ang))))
    assert worst_total < total_tol, f"{aircraft}: total force/moment differs by {worst_total:.3g}"
    assert worst_lin < 0.3, f"{aircraft}: body acceleration differs by {worst_lin:.3g} ft/s^2"
    assert worst_ang < angular_tol, f"{aircraft}: angular acceleration differs by {worst_ang:.3g} rad/s^2"
    print(
        f"{aircraft}: total {worst_total:.2g}, linear {worst_lin:.3g} ft/s^2, angular {worst_ang:.2g} rad/s^2"
    )


@needs_jsbsim
@pytest.mark.parametrize(
    ("aircraft", "speed_kt", "altitude_ft", "alpha_deg", "throttle", "pitch_trim", "flat_alpha_tol"),
    [("c172x", 100, 5000, 1.195, 0.754, 0.198, 0.015), ("737", 280, 20000, 6.060, 0.747, -0.408, 0.06)],
)
def test_trim_with_engines_matches_jsbsim_trim(aircraft, speed_kt, altitude_ft, alpha_deg, throttle, pitch_trim,
                                               flat_alpha_tol):  # fmt: skip
    """checks.md: JSBSim's trims. JSBSim trims with zero sideslip (bank free) and its default gear
    down; the same here. On the flat, non-rotating Earth the aircraft weighs 0.3 % (c172x) and 0.5 %
    (737) more than in JSBSim, which raises the trim alpha by about 0.01 deg and 0.04 deg (the
    flat tolerances). With the mass scaled by JSBSim's effective gravity the trim agrees with
    checks.md to its rounding (5e-4)."""
    model = ocp.load_model(f"jsbsim:{aircraft}")
    speed, altitude = speed_kt * 1852 / 3600, altitude_ft * FT
    fix = {"gear": 1.0} if "gear" in model.control_names else {}
    flat = ocp.trim(model, speed=speed, altitude=altitude, sideslip=0.0, fix=fix)
    assert flat.success
    assert math.degrees(flat.state["alpha"]) == pytest.approx(alpha_deg, abs=flat_alpha_tol)
    assert flat.controls["throttle"] == pytest.approx(throttle, abs=0.01)
    assert flat.controls["elevator"] == pytest.approx(pitch_trim, abs=0.01)
    fdm, scale = jsbsim_trim(aircraft, speed_kt, altitude_ft)
    assert 0.99 < scale < 1.0
    mass = model.parameters["mass"].default * scale
    point = ocp.trim(model, speed=speed, altitude=altitude, sideslip=0.0, fix=fix, parameters={"mass": mass})
    assert point.success
    assert math.degrees(point.state["alpha"]) == pytest.approx(alpha_deg, abs=6e-4)
    assert point.controls["throttle"] == pytest.approx(throttle, abs=6e-4)
    assert point.controls["elevator"] == pytest.approx(pitch_trim, abs=6e-4)
    if aircraft == "c172x":  # the propeller speed JSBSim settles at, and its bank against the torque
        assert point.state["rpm"] == pytest.approx(fdm["propulsion/engine/propeller-rpm"], abs=0.1)
        assert math.degrees(point.state["phi"]) == pytest.approx(fdm["attitude/phi-deg"], abs=1e-3)


@needs_jsbsim
def test_engine_controls_ganged_or_separate():
    ganged = ocp.load_model("jsbsim:737")
    separate = ocp.load_model("jsbsim", aircraft="737", engine_controls="separate")
    assert "throttle" in ganged.control_names and "throttle_1" not in ganged.control_names
    assert {"throttle_1", "throttle_2"} <= set(separate.control_names)
    assert ganged.extra_state_names == separate.extra_state_names == ["n2_1", "n2_2"]
    thrust = ocp.load_model("jsbsim", aircraft="737", propulsion="thrust")
    assert "thrust" in thrust.control_names and thrust.extra_state_names == []
    with pytest.raises(ocp.core.errors.InputError, match="engine_controls must be one of ganged, separate"):
        ocp.load_model("jsbsim", aircraft="737", engine_controls="each")


@needs_jsbsim
def test_unsupported_engine_names_the_element():
    with pytest.raises(ocp.core.errors.ModelError, match=r"<electric_engine> at .*propulsion='thrust'"):
        ocp.load_model("jsbsim:Pterosaur")
    assert "thrust" in ocp.load_model("jsbsim", aircraft="c310", propulsion="thrust").control_names


@needs_jsbsim
def test_spool_speed_derivative_is_smooth_through_its_target():
    """JSBSim's spool moves N2 at its spool-up rate below the target and at three times that rate
    (spool-down) above it. The translation blends the two, so d(dN2/dt)/dN2 is continuous through
    the target, the steady state of every trim. On either side it is the mean rate over 1 %, and
    far from the target dN2/dt is JSBSim's rate, with down three times up."""
    model = ocp.load_model("jsbsim:737")
    point = ocp.trim(model, speed=280 * 0.514444, altitude=20000 * FT)
    x0, u, p = (np.array(v, dtype=float) for v in (model.states.to_array(point.state),
                model.controls.to_array(point.controls), model.parameters.to_array(point.parameters)))  # fmt: skip
    i = model.states.index("n2_1")
    X = ca.SX.sym("x", len(x0))
    rate = ca.Function("rate", [X], [model.dynamics(X, u, p)[i]])
    slope = ca.Function("slope", [X], [ca.jacobian(model.dynamics(X, u, p)[i], X)[i]])

    def at(offset, fn):
        x = x0.copy()
        x[i] += offset
        return float(fn(x))

    assert abs(at(0.0, rate)) < 1e-9  # the trim: N2 at its target
    below, above = at(-1e-4, slope), at(1e-4, slope)
    assert below < 0 and above == pytest.approx(below, rel=1e-3)
    engine = model.engines.engines[0].engine
    rho_ratio = float(model.atmosphere(point.state["h"]).density) / (0.0023769 * 515.378818)

    def jsbsim_rate(n2, k):  # FGSpoolUp, %/s, for k = 1 (up) and 3 (down)
        n = min(1.0, (n2 - engine.idle_n2) / (engine.max_n2 - engine.idle_n2) + 0.1)
        return k * 90.0 / (engine.bypass_ratio + 3.0) / (1 + 3 * (1 - n) ** 3 + 1 - rho_ratio)

    # 6 % from the target: tanh(6) = 1 - 1.2e-5
    assert at(-6.0, rate) == pytest.approx(jsbsim_rate(x0[i] - 6.0, 1.0), rel=1e-4)
    assert -at(6.0, rate) == pytest.approx(jsbsim_rate(x0[i] + 6.0, 3.0), rel=1e-4)
    assert below == pytest.approx(-(at(-1e-4, rate) / 1e-4), rel=1e-3)
