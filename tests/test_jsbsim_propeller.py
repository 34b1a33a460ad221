"""Constant-speed propellers (FGPropeller's governor) translated to ocp, checked against JSBSim.

Reference: the ``jsbsim`` 1.3.3 wheel. JSBSim's ``FGPropulsion::GetSteadyState`` marches the
engines with a half-second step, at which the governor (blade angle rate ``RPM - RPM command``
deg/s) overshoots from stop to stop, so it does not reach the governed steady state. JSBSim is
therefore run here at its own time step with the aircraft's motion frozen (the four integrators
set to none, fuel frozen) until the governor has settled. The last frame's thrust is that of
FGPiston's ``engine-rpm`` (the speed before FGPropeller steps it) and of the blade angle.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from jsbsim_checks import jsbsim, needs_jsbsim

import ocp
from ocp.jsbsim.aircraft import COMMANDS
from ocp.jsbsim.properties import AirData
from ocp.jsbsim.propulsion import EngineInputs, total_pressure

FT, LBF, KT = 0.3048, 4.4482216152605, 1852 / 3600
AIR = {"vt": "velocities/vt-fps", "alpha": "aero/alpha-rad", "beta": "aero/beta-rad",
       "p": "velocities/p-aero-rad_sec", "q": "velocities/q-aero-rad_sec", "r": "velocities/r-aero-rad_sec",
       "alphadot": "aero/alphadot-rad_sec", "betadot": "aero/betadot-rad_sec", "h_sl": "position/h-sl-ft",
       "h_agl": "position/h-agl-ft", "phi": "attitude/phi-rad", "theta": "attitude/theta-rad",
       "psi": "attitude/psi-rad", "rho": "atmosphere/rho-slugs_ft3", "sound_speed": "atmosphere/a-fps",
       "pressure": "atmosphere/P-psf", "temperature": "atmosphere/T-R"}  # fmt: skip
SURFACES = ("elevator", "aileron", "rudder")
#: s of JSBSim frames for the governor (lightly damped), the 1 s manifold-pressure lag and, on a
#: stop, the propeller speed to settle (the pa28's on its fine stop slowest, at about 0.3 /s)
SETTLE_S = {"c310": 30.0, "pa28": 90.0}


def _translated(model):
    """Aerodynamics and engines as a Function of JSBSim's air data, body velocity and rates,
    Mach, surface commands, per-engine throttle, propeller control, RPM and governor state, and
    the c.g. (JSBSim units): propulsive force, moment, thrusts, the engine states' derivatives,
    total force and moment, and the engines' steady state (trim's guess)."""
    air = {n: ca.SX.sym(n) for n in AIR}
    uvw, pqr, pqri, mach, cg = (ca.SX.sym(n, k) for n, k in (("uvw", 3), ("pqr", 3), ("pqri", 3), ("mach", 1),
                                                            ("cg", 3)))  # fmt: skip
    engines = model.engines
    n = len(engines.engines)
    throttle, advance, rpm, governor = (ca.SX.sym(k, n) for k in ("throttle", "advance", "rpm", "governor"))
    surfaces, gear = ca.SX.sym("surfaces", len(SURFACES)), ca.SX.sym("gear")
    commands = {COMMANDS[c][0]: surfaces[i] for i, c in enumerate(SURFACES)}
    commands["gear/gear-cmd-norm"] = gear
    states = {}
    for i, e in enumerate(engines.engines):
        commands[f"fcs/throttle-cmd-norm[{i}]"] = throttle[i]
        commands[f"fcs/advance-cmd-norm[{i}]"] = advance[i]
        if e.index not in model.computed_mixture:
            commands[f"fcs/mixture-cmd-norm[{i}]"] = 1.0  # JSBSim's set-running sets it to 1
        states[engines.state_name(e)], states[engines.governor_name(e)] = rpm[i], governor[i]
    cg_list = [cg[0], cg[1], cg[2]]
    force, moment, resolver = model.data.forces(AirData(**air), commands, cg_list)
    env = EngineInputs(uvw=uvw, pqr=pqr, pqr_inertial=pqri, rho=air["rho"], pressure=air["pressure"],
                       total_pressure=total_pressure(air["pressure"], mach), temperature=air["temperature"],
                       sound_speed=air["sound_speed"], cg_in=cg_list)  # fmt: skip
    out = engines.evaluate(resolver, env, states)
    steady = engines.steady_states(resolver, env)
    thrust = ca.vertcat(*[r["thrust"] for r in out["engines"]])
    rates = ca.vertcat(*out["derivatives"].values())
    guess = ca.vertcat(*[steady[engines.state_name(e)] for e in engines.engines],
                       *[steady[engines.governor_name(e)] for e in engines.engines])  # fmt: skip
    inputs = [
        ca.vertcat(*air.values()),
        uvw,
        pqr,
        pqri,
        mach,
        surfaces,
        throttle,
        advance,
        rpm,
        governor,
        cg,
        gear,
    ]
    return ca.Function("translated", inputs, [out["force"], out["moment"], thrust, rates,
                                              ca.vertcat(force + out["force"], moment + out["moment"]), guess])  # fmt: skip


def _jsbsim_settled(aircraft, state, surfaces, throttle, advance, gear=None):
    """A fresh JSBSim at ``state`` (ic/ properties) with the commands, its motion frozen while the
    engines and the governors settle."""
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    fdm.set_debug_level(0)
    fdm.load_model(aircraft)
    for key, value in state.items():
        fdm[key] = value
    for name, value in surfaces.items():  # before the first frame: actuators start at their input
        fdm[COMMANDS[name][0]] = value
    if gear is not None:
        fdm["gear/gear-cmd-norm"] = fdm["gear/gear-pos-norm"] = gear
    fdm.run_ic()
    fdm["propulsion/set-running"] = -1
    fdm["propulsion/fuel_freeze"] = 1
    for i, (t, a) in enumerate(zip(throttle, advance, strict=True)):
        fdm[f"fcs/throttle-cmd-norm[{i}]"] = t
        fdm[f"fcs/advance-cmd-norm[{i}]"] = a
    fdm.run_ic()
    fdm.run_ic()
    for k in ("rate/rotational", "rate/translational", "position/rotational", "position/translational"):
        fdm[f"simulation/integrator/{k}"] = 0  # none: the aircraft's state stays as set
    for _ in range(round(SETTLE_S[aircraft] / fdm.get_delta_t())):
        fdm.run()
    return fdm


def _inputs(fdm, model, surfaces, throttle, advance):
    n, gear = len(throttle), model.engines.engines[0].thruster.gear_ratio
    return [[fdm[p] for p in AIR.values()], [fdm[f"velocities/{c}-aero-fps"] for c in "uvw"],
            [fdm[f"velocities/{c}-aero-rad_sec"] for c in "pqr"], [fdm[f"velocities/{c}i-rad_sec"] for c in "pqr"],
            fdm["velocities/mach"], [surfaces[c] for c in SURFACES], list(throttle), list(advance),
            # the propeller speed of the frame's thrust (FGPiston reads it before FGPropeller steps it)
            [fdm[f"propulsion/engine[{i}]/engine-rpm"] / gear for i in range(n)],
            [fdm[f"propulsion/engine[{i}]/blade-angle"] for i in range(n)],
            [fdm[f"inertia/cg-{c}-in"] for c in "xyz"], fdm["gear/gear-cmd-norm"]]  # fmt: skip


def _steady(f, args):
    """The translated engines' own steady state (RPM and governor per engine): Newton from
    trim's guess on the torque balance and the governor."""
    n = len(args[6])
    z = ca.SX.sym("z", 2 * n)
    rest = [ca.DM(a) for a in args]
    residual = f(*rest[:8], z[:n], z[n:], *rest[10:])[3]
    solve = ca.rootfinder("steady", "newton", ca.Function("g", [z], [residual]), {"abstol": 1e-9})
    return np.array(solve(f(*rest)[5])).ravel()


@needs_jsbsim
@pytest.mark.parametrize(("aircraft", "speeds"), [("c310", (180.0, 330.0)), ("pa28", (140.0, 230.0))])
def test_constant_speed_propeller_matches_jsbsim(aircraft, speeds):
    """At random states, throttles (0.3..1) and propeller controls (0..1), some of them on the
    coarse-pitch stop: thrust, propulsive force and moment at JSBSim's RPM and blade angle agree
    to rounding, the translated torque balance is zero there, and the translated steady state
    (governed RPM and blade angle, or the stop and its RPM) is the one JSBSim's governor settles
    at (measured: 1.5e-10 RPM, 1e-11 deg)."""
    model = ocp.load_model("jsbsim", aircraft=aircraft)
    f = _translated(model)
    n = len(model.engines.engines)
    rng = np.random.default_rng(3)
    worst = {"force": 0.0, "moment": 0.0, "thrust": 0.0, "rpm_dot": 0.0, "rpm": 0.0, "blade": 0.0}
    at_stop = 0
    for _ in range(4):
        u = rng.uniform(*speeds)
        state = {"ic/u-fps": u, "ic/v-fps": rng.uniform(-0.1, 0.1) * u, "ic/w-fps": rng.uniform(-0.05, 0.15) * u,
                 "ic/p-rad_sec": rng.uniform(-0.3, 0.3), "ic/q-rad_sec": rng.uniform(-0.2, 0.2),
                 "ic/r-rad_sec": rng.uniform(-0.2, 0.2), "ic/phi-deg": rng.uniform(-40, 40),
                 "ic/theta-deg": rng.uniform(-10, 15), "ic/h-sl-ft": rng.uniform(500, 12000)}  # fmt: skip
        surfaces = {c: rng.uniform(-0.5, 0.5) for c in SURFACES}
        throttle, advance = rng.uniform(0.3, 1.0, n), rng.uniform(0.0, 1.0, n)
        fdm = _jsbsim_settled(aircraft, state, surfaces, throttle, advance)
        args = _inputs(fdm, model, surfaces, throttle, advance)
        settled = np.array([args[8], args[9]])
        force, moment, thrust, rates, _, _ = (np.array(v).ravel() for v in f(*args))
        ref_force = np.array([fdm[f"forces/fb{c}-prop-lbs"] for c in "xyz"])
        ref_moment = np.array([fdm[f"moments/{c}-prop-lbsft"] for c in "lmn"])
        ref_thrust = np.array([fdm[f"propulsion/engine[{i}]/thrust-lbs"] for i in range(n)])
        worst["force"] = max(worst["force"], float(np.abs(force - ref_force).max() / np.abs(ref_force).max()))
        worst["moment"] = max(
            worst["moment"], float(np.abs(moment - ref_moment).max() / np.abs(ref_moment).max())
        )
        worst["thrust"] = max(
            worst["thrust"], float(np.abs(thrust - ref_thrust).max() / np.abs(ref_thrust).max())
        )
        worst["rpm_dot"] = max(worst["rpm_dot"], float(np.abs(rates[::2]).max()))  # rpm, governor per engine
        ours = _steady(f, args)
        blade = np.array(model.engines.engines[0].thruster.blade_angle(ca.DM(ours[n:]))).ravel()
        worst["rpm"] = max(worst["rpm"], float(np.abs(ours[:n] - settled[0]).max()))
        worst["blade"] = max(worst["blade"], float(np.abs(blade - settled[1]).max()))
        prop = model.engines.engines[0].thruster
        at_stop += int(np.any((settled[1] <= prop.min_pitch) | (settled[1] >= prop.max_pitch)))
    print(aircraft, worst, "states with a propeller on a stop:", at_stop)
    assert at_stop >= 1  # the stops are exercised
    assert worst["force"] < 1e-11 and worst["moment"] < 1e-11 and worst["thrust"] < 1e-11, worst
    assert worst["rpm_dot"] < 1e-6, worst
    assert worst["rpm"] < 1e-6 and worst["blade"] < 1e-6, worst


@needs_jsbsim
def test_c310_trims_where_jsbsim_does_not():
    """checks.md: JSBSim's own trim fails for the c310 at 150 kt, 6000 ft. The translated c310
    trims there (propeller control 1: 2700 RPM, governed). JSBSim, set to the trimmed state and
    controls, settles at the same RPM and blade angle (18.4129 deg), and its aerodynamic plus
    propulsive force and moment there agree with the translation's to rounding (1e-12 of the
    weight, and of the weight times the chord)."""
    model = ocp.load_model("jsbsim:c310")
    point = ocp.trim(model, speed=150 * KT, altitude=6000 * FT)
    assert point.success and point.controls["propeller"] == 1.0
    x, u = point.state, point.controls
    assert x["rpm_1"] == pytest.approx(2700.0, abs=1e-6) and x["rpm_2"] == pytest.approx(2700.0, abs=1e-6)
    prop = model.engines.engines[0].thruster
    assert prop.min_pitch < x["blade_angle_1"] < prop.max_pitch
    V = x["V"] / FT
    state = {"ic/u-fps": V * math.cos(x["alpha"]) * math.cos(x["beta"]), "ic/v-fps": V * math.sin(x["beta"]),
             "ic/w-fps": V * math.sin(x["alpha"]) * math.cos(x["beta"]), "ic/p-rad_sec": x["p"],
             "ic/q-rad_sec": x["q"], "ic/r-rad_sec": x["r"], "ic/phi-rad": x["phi"], "ic/theta-rad": x["theta"],
             "ic/psi-rad": x["psi"], "ic/h-sl-ft": x["h"] / FT}  # fmt: skip
    surfaces = {c: u[c] for c in SURFACES}
    fdm = _jsbsim_settled("c310", state, surfaces, [u["throttle"]] * 2, [u["propeller"]] * 2,
                                   gear=u["gear"])  # fmt: skip
    settled = np.array(_inputs(fdm, model, surfaces, [u["throttle"]] * 2, [u["propeller"]] * 2)[8:10])
    # JSBSim's inertial rates carry the Earth's rotation (7e-5 rad/s), which moves the blade by 8e-6 deg
    assert settled[0] == pytest.approx([x["rpm_1"], x["rpm_2"]], abs=1e-6)
    assert settled[1] == pytest.approx([x["blade_angle_1"], x["blade_angle_2"]], abs=1e-4)
    ref = np.array([fdm[f"forces/fb{c}-aero-lbs"] + fdm[f"forces/fb{c}-prop-lbs"] for c in "xyz"]
                   + [fdm[f"moments/{c}-aero-lbsft"] + fdm[f"moments/{c}-prop-lbsft"] for c in "lmn"])  # fmt: skip
    # the translation at JSBSim's own inputs (its alphadot is that of its round, rotating Earth)
    args = _inputs(fdm, model, surfaces, [u["throttle"]] * 2, [u["propeller"]] * 2)
    ours = np.array(_translated(model)(*args)[4]).ravel()
    scale = fdm["inertia/weight-lbs"] * np.r_[[1.0] * 3, [model.data.metrics.chord] * 3]
    diff = float(np.max(np.abs(ours - ref) / scale))
    print(f"c310 trim: forces and moments differ by {diff:.2g} of the weight (times the chord)")
    assert diff < 1e-12, diff


def test_manual_pitch_propeller_names_the_element(tmp_path):
    """A variable-pitch propeller without a governor (<constspeed>0) is a ModelError naming the
    element, its file and line."""
    from ocp.jsbsim.files import parse
    from ocp.jsbsim.propeller import Propeller

    path = tmp_path / "manual.xml"
    table = "<tableData>\n 11 27\n 0.0 0.05 0.06\n 1.0 0.01 0.02\n</tableData>"
    path.write_text(
        f"""<propeller name="manual">
  <diameter unit="IN"> 76 </diameter>
  <minpitch> 11 </minpitch>
  <maxpitch> 27 </maxpitch>
  <maxrpm> 2700 </maxrpm>
  <constspeed> 0 </constspeed>
  <table name="C_THRUST">{table}</table>
  <table name="C_POWER">{table}</table>
</propeller>"""
    )
    with pytest.raises(ocp.core.errors.ModelError, match=r"<constspeed> at .*manual\.xml:6: a manual-pitch"):
        Propeller(parse(path), (0.0, 0.0, 0.0), 0)
