"""JSBSim's turboprop engine (FGTurboProp) translated to ocp, checked against JSBSim itself.

References: the ``jsbsim`` 1.3.3 wheel: the DHC-6 Twin Otter's PT6A-27 turboprops and their
constant-speed propellers at random states, speeds, throttles and propeller levers, run to their
steady state in JSBSim's running frames (integrators off, so the state stays put): N1, power,
thrust, the propulsive force and moment, and JSBSim's own trim of the DHC-6 (the coverage row).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from jsbsim_checks import (
    AIR_NAMES,
    AIR_PROPERTIES,
    FT,
    jsbsim,
    needs_jsbsim,
    propulsion_totals,
    relative_error,
)

import ocp
from ocp.jsbsim import coverage, reference
from ocp.jsbsim.aircraft import COMMANDS
from ocp.jsbsim.properties import AirData
from ocp.jsbsim.propulsion import EngineInputs, total_pressure
from ocp.jsbsim.units import LBF


@pytest.fixture(scope="module")
def twin_otter():
    return ocp.load_model("jsbsim:DHC6")


def _jsbsim_running(model, rng, full_power: bool = False):
    """A fresh JSBSim DHC-6 at a random state and engine commands (with ``full_power``, full
    throttle and propeller lever at 1000 ft), run to its engines' steady state in running frames;
    the commands as ocp controls."""
    fdm = reference.executive(jsbsim.get_default_root_dir(), "DHC6")
    u_fps = rng.uniform(170.0, 280.0)
    state = {"ic/u-fps": u_fps, "ic/v-fps": rng.uniform(-0.05, 0.05) * u_fps, "ic/w-fps": rng.uniform(-0.05, 0.15) * u_fps,
             "ic/p-rad_sec": rng.uniform(-0.2, 0.2), "ic/q-rad_sec": rng.uniform(-0.1, 0.1),
             "ic/r-rad_sec": rng.uniform(-0.1, 0.1), "ic/phi-deg": rng.uniform(-30, 30),
             "ic/theta-deg": rng.uniform(-5, 10), "ic/psi-deg": rng.uniform(0, 360),
             "ic/h-sl-ft": rng.uniform(500, 15000)}  # fmt: skip
    controls = {"throttle": rng.uniform(0.3, 1.0), "propeller": rng.uniform(0.0, 1.0), "flaps": 0.0,
                **{c: rng.uniform(-0.3, 0.3) for c in ("elevator", "aileron", "rudder")}}  # fmt: skip
    if full_power:
        state["ic/h-sl-ft"], controls["throttle"], controls["propeller"] = 1000.0, 1.0, 1.0
    for key, value in state.items():
        fdm[key] = value
    for c in ("elevator", "aileron", "rudder", "flaps"):
        fdm[COMMANDS[c][0]] = controls[c]
    commands = {}
    for e in model.engines.engines:
        commands[f"fcs/throttle-cmd-norm[{e.index}]"] = controls["throttle"]
        commands[f"fcs/advance-cmd-norm[{e.index}]"] = controls["propeller"]
    reference.start_engines(fdm, commands)
    # at full power the IELU keeps acting (the torque stays at its limit): no waiting for it to stop
    reference.running_frames(fdm, settle_s=0.0 if full_power else 60.0)
    return fdm, controls


def _engine_states(fdm, model) -> dict:
    x = {}
    for e in model.engines.engines:
        x[model.engines.state_name(e)] = fdm[f"propulsion/engine[{e.index}]/propeller-rpm"]
        x[model.engines.spool_name(e)] = fdm[f"propulsion/engine[{e.index}]/n1"]
        # JSBSim's blade angle is the governor state where it lies between the stops
        x[model.engines.governor_name(e)] = fdm[f"propulsion/engine[{e.index}]/blade-angle"]
    return x


def _translated_engines(fdm, model, controls: dict, states: dict) -> dict:
    """The translated engines (ocp.jsbsim.propulsion) on JSBSim's own air data, body velocity and
    rates, c.g. and engine states (JSBSim units), as ``Propulsion.evaluate`` gives them."""
    air = AirData(**{n: fdm[p] for n, p in zip(AIR_NAMES, AIR_PROPERTIES, strict=True)})
    commands = {}
    for e in model.engines.engines:
        commands[f"fcs/throttle-cmd-norm[{e.index}]"] = controls["throttle"]
        commands[f"fcs/advance-cmd-norm[{e.index}]"] = controls["propeller"]
    cg = [fdm[f"inertia/cg-{c}-in"] for c in "xyz"]
    resolver = model.data.resolver(air, commands, cg)
    env = EngineInputs(uvw=ca.DM([fdm[f"velocities/{c}-aero-fps"] for c in "uvw"]),
                       pqr=ca.DM([fdm[f"velocities/{c}-aero-rad_sec"] for c in "pqr"]),
                       pqr_inertial=ca.DM([fdm[f"velocities/{c}i-rad_sec"] for c in "pqr"]), rho=air.rho,
                       pressure=air.pressure, total_pressure=total_pressure(air.pressure, fdm["velocities/mach"]),
                       temperature=air.temperature, sound_speed=air.sound_speed, cg_in=cg)  # fmt: skip
    return model.engines.evaluate(resolver, env, states)


@needs_jsbsim
def test_turboprop_power_thrust_and_moments_match_jsbsim(twin_otter):
    """N1 at its target, power (EnginePowerRPM_N1 of the engine's speed and N1, times
    EnginePowerVC, capped at maxpower), thrust, propulsive force and moment (reaction torque,
    gyroscopic moment, thrust line) equal JSBSim's to rounding at JSBSim's steady state, where the
    translated N1 and propeller-speed derivatives vanish. Blade angles on a stop are left out of
    the governor's check (the state lies beyond the stop there)."""
    model = twin_otter
    rng = np.random.default_rng(7)
    worst = {
        "power": 0.0,
        "thrust": 0.0,
        "force": 0.0,
        "moment": 0.0,
        "n1": 0.0,
        "n1_dot": 0.0,
        "rpm_dot": 0.0,
    }
    for _ in range(5):
        fdm, u = _jsbsim_running(model, rng)
        x = _engine_states(fdm, model)
        with reference.quiet_jsbsim_output():
            fdm.run()  # a frame's power, thrust and moments are of the engine speeds at its start
        prop = _translated_engines(fdm, model, u, x)
        xdot = {k: float(ca.evalf(v)) for k, v in prop["derivatives"].items()}
        for e, record in zip(model.engines.engines, prop["engines"], strict=True):
            i = e.index
            ref_hp = fdm[f"propulsion/engine[{i}]/power-hp"]
            worst["power"] = max(worst["power"], abs(float(record["hp"]) - ref_hp) / ref_hp)
            ref_thrust = fdm[f"propulsion/engine[{i}]/thrust-lbs"]
            worst["thrust"] = max(
                worst["thrust"], abs(float(record["thrust"]) - ref_thrust) / abs(ref_thrust)
            )
            target = e.engine.target_n1(u["throttle"])
            worst["n1"] = max(worst["n1"], abs(x[model.engines.spool_name(e)] - target))
            worst["n1_dot"] = max(worst["n1_dot"], abs(xdot[model.engines.spool_name(e)]))
            worst["rpm_dot"] = max(worst["rpm_dot"], abs(xdot[model.engines.state_name(e)]))
        ref_force, ref_moment = propulsion_totals(fdm)
        worst["force"] = max(worst["force"], relative_error(ca.evalf(prop["force"]), ref_force))
        worst["moment"] = max(worst["moment"], relative_error(ca.evalf(prop["moment"]), ref_moment))
    assert worst["n1"] < 1e-6, worst  # JSBSim's N1 has reached the target the translation holds
    assert worst["power"] < 1e-9 and worst["thrust"] < 1e-9, worst
    assert worst["force"] < 1e-9 and worst["moment"] < 1e-9, worst
    # JSBSim stops its steady-state search within 1e-4 lbf of thrust change per half-second step
    assert worst["n1_dot"] < 1e-4 and worst["rpm_dot"] < 1e-2, worst


@needs_jsbsim
def test_above_the_ielu_torque_limit_jsbsim_lowers_the_throttle_and_ocp_flags_it(twin_otter):
    """Full throttle and propeller lever at 1000 ft: the translated engine at the commanded N1
    turns its propeller with more torque than the IELU's limit (ielumaxtorque), at more power
    than JSBSim's; JSBSim's IELU, not translated, has lowered the engine's throttle (its N1 stays below
    the target). The model's data envelope ends at the limit, so such a state is flagged."""
    model = twin_otter
    fdm, u = _jsbsim_running(model, np.random.default_rng(1), full_power=True)
    x = _engine_states(fdm, model)
    e = model.engines.engines[0]
    assert fdm["propulsion/engine[0]/n1"] < e.engine.target_n1(1.0) - 1.0  # the IELU acted
    x[model.engines.spool_name(e)] = e.engine.target_n1(1.0)
    record = _translated_engines(fdm, model, u, x)["engines"][0]
    assert float(record["torque"]) > e.engine.ielu_max_torque
    assert float(record["hp"]) > fdm["propulsion/engine[0]/power-hp"]  # more than JSBSim's lowered power
    limit = model.envelope["torque_1"][1]
    assert limit == pytest.approx(e.engine.ielu_max_torque * LBF * FT)
    assert model.outputs["torque_1"].valid_upper == limit


@needs_jsbsim
def test_turboprop_states_and_torque_output(twin_otter):
    """Each engine has its propeller speed, N1 and governor as states (N1 in %, bounded by
    1.2 MaxN1), and the propeller's torque as an output in N m."""
    model = twin_otter
    assert [n for n in model.state_names if n[-1].isdigit()] == ["rpm_1", "n1_1", "blade_angle_1", "rpm_2",
                                                                 "n1_2", "blade_angle_2"]  # fmt: skip
    n1 = model.states["n1_1"]
    assert n1.unit == "%" and n1.upper == pytest.approx(120.0)
    assert "torque_1" in model.output_names and model.outputs["torque_1"].unit == "N m"


@needs_jsbsim
def test_twin_otter_trim_matches_jsbsim():
    """The DHC-6's level trim agrees with JSBSim's own (alpha, throttle, elevator), and in JSBSim's
    running frames, where its turboprops deliver their power and the propellers' reaction torque
    acts, the ocp trim is as steady as JSBSim's trim is in its own frames."""
    row = coverage.check_aircraft("DHC6", jsbsim.get_default_root_dir(), True)
    assert all(row[c] for c in coverage.COLUMNS), row["reason"]
    assert row["jsbsim"]["frames"] == "running"
    # JSBSim's own trim, in running frames, rolls under the two reaction torques it left out
    assert row["jsbsim"]["running_angular_rad_s2"] > 100 * row["ocp_in_jsbsim"]["angular_rad_s2"]


@needs_jsbsim
def test_running_frames_wait_until_the_ielu_lets_go():
    """The Pogo's YT40 at 250 ft/s, 5000 ft, throttle 0.7: JSBSim's half-second steady-state search
    leaves its IELU lowering the throttle (N1 near 79 % instead of 79.7 %); the running frames go on
    until the IELU has let go and N1 sits at the target the translation holds."""
    fdm = reference.executive(jsbsim.get_default_root_dir(), "pogo-jsbsim")
    fdm["ic/u-fps"], fdm["ic/h-sl-ft"] = 250.0, 5000.0
    reference.start_engines(fdm, {"fcs/throttle-cmd-norm[0]": 0.7})
    reference.running_frames(fdm)
    engine = ocp.load_model("jsbsim:pogo-jsbsim").engines.engines[0].engine
    assert fdm["propulsion/engine[0]/ielu_intervent"] == 0
    assert fdm["propulsion/engine[0]/n1"] == pytest.approx(engine.target_n1(0.7), abs=1e-6)
