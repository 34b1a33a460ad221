"""``fcs_dynamics="states"``: dynamic flight-control components as states, against JSBSim's own
step responses of the same components, and trims that equal those of the steady translation.

References: the ``jsbsim`` 1.3.3 wheel running the same small aircraft file at its default time
step and at a tenth of it (the Tustin discretization JSBSim uses converges to the continuous laws
translated here as its step shrinks), and its 737.
"""

from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from jsbsim_checks import jsbsim, needs_jsbsim, write_small_aircraft

import ocp
from ocp.core.errors import ModelError
from ocp.jsbsim import reference

COMPONENTS = {
    "fcs/lag": "<lag_filter name='fcs/lag'> <input> fcs/elevator-cmd-norm </input> <c1> 5 </c1> </lag_filter>",
    "fcs/leadlag": "<lead_lag_filter name='fcs/leadlag'> <input> fcs/elevator-cmd-norm </input> <c1> 1 </c1> "
    "<c2> 2 </c2> <c3> 0.5 </c3> <c4> 4 </c4> </lead_lag_filter>",
    "fcs/wash": "<washout_filter name='fcs/wash'> <input> fcs/elevator-cmd-norm </input> <c1> 2 </c1> </washout_filter>",
    "fcs/second": "<second_order_filter name='fcs/second'> <input> fcs/elevator-cmd-norm </input> <c1> 0 </c1> "
    "<c2> 0 </c2> <c3> 25 </c3> <c4> 1 </c4> <c5> 6 </c5> <c6> 25 </c6> </second_order_filter>",
    "fcs/integ": "<integrator name='fcs/integ'> <input> fcs/elevator-cmd-norm </input> <c1> 0.5 </c1> </integrator>",
    "fcs/act": "<actuator name='fcs/act'> <input> fcs/elevator-cmd-norm </input> <lag> 10 </lag> "
    "<rate_limit> 0.4 </rate_limit> </actuator>",
    "fcs/kin": "<kinematic name='fcs/kin'> <input> fcs/elevator-cmd-norm </input> <traverse> <setting> "
    "<position> 0 </position> <time> 0 </time> </setting> <setting> <position> 1 </position> <time> 2 </time> "
    "</setting> </traverse> </kinematic>",
}
LINEAR = ("fcs/lag", "fcs/leadlag", "fcs/wash", "fcs/second", "fcs/integ")
STEP, DURATION = 0.5, 2.0  # elevator command step at t = 0, s


def _jsbsim_step(root, dt: float) -> np.ndarray:
    """JSBSim's outputs of every component after each frame of a command step: rows (t, outputs)."""
    with reference.quiet_jsbsim_output():
        fdm = jsbsim.FGFDMExec(str(root))
        fdm.set_debug_level(0)
        fdm.set_dt(dt)  # before loading: the filters compute their coefficients from it
        assert fdm.load_model("dyn")
        fdm["ic/vt-kts"], fdm["ic/h-sl-ft"], fdm["fcs/elevator-cmd-norm"] = 150.0, 3000.0, 0.0
        fdm.run_ic()
        fdm["fcs/elevator-cmd-norm"] = STEP
        rows = []
        for _ in range(round(DURATION / dt)):
            fdm.run()
            rows.append([fdm.get_sim_time()] + [fdm[n] for n in COMPONENTS])
    return np.array(rows)


def _ours(model, times) -> np.ndarray:
    """The translated components' outputs at ``times``, their states integrated by CVODES from 0
    (the aircraft's own states held: the components depend on the command only)."""
    u, p = model.controls.to_array({"elevator": STEP}), model.parameters.to_array({})
    x0 = model.states.to_array({"V": 150 * 0.514444, "h": 3000 * 0.3048})
    fcs = [i for i, n in enumerate(model.state_names) if n.startswith("fcs_")]
    z = ca.SX.sym("z", len(fcs))
    x = ca.SX(ca.DM(x0))
    for j, i in enumerate(fcs):
        x[i] = z[j]
    rates = ca.vertcat(*[model.dynamics(x, u, p)[i] for i in fcs])
    fs, _ = model.flight_state(x, u, p, 0.0, 0.0)
    resolver = model.jsbsim_forces(fs)[2]
    outputs = ca.Function("y", [z], [ca.vertcat(*[resolver.get(n, model.data.document) for n in COMPONENTS])])
    F = ca.integrator(
        "F", "cvodes", {"x": z, "ode": rates}, 0.0, list(times), {"abstol": 1e-12, "reltol": 1e-12}
    )
    zs = np.array(F(x0=np.zeros(len(fcs)))["xf"])
    return np.array([np.array(outputs(zs[:, k])).ravel() for k in range(zs.shape[1])])


@needs_jsbsim
def test_step_responses_match_jsbsim(tmp_path):
    """The linear components (lag, lead-lag, washout, second order, integrator) agree with JSBSim
    to its discretization error: below 5 % of the step at JSBSim's 1/120 s and ten times smaller at
    1/1200 s. The lag-plus-rate-limit actuator and the kinematic flap agree to the smoothing of
    their rate limits, 0.5 % of the step at either time step."""
    terms = "".join(f"<property> {n} </property>" for n in COMPONENTS)
    write_small_aircraft(
        tmp_path, "dyn", "\n".join(COMPONENTS.values()), f"<value> 1e-6 </value> <sum> {terms} </sum>"
    )
    model = ocp.load_model("jsbsim", aircraft="dyn", jsbsim_root=str(tmp_path), fcs_dynamics="states")
    assert [n for n in model.state_names if n.startswith("fcs_")] == [
        "fcs_lag", "fcs_leadlag", "fcs_wash", "fcs_second", "fcs_second_2", "fcs_integ", "fcs_act", "fcs_act_2",
        "fcs_kin",
    ]  # fmt: skip
    errors = {}
    for dt in (1 / 120, 1 / 1200):
        ref = _jsbsim_step(tmp_path, dt)
        errors[dt] = dict(
            zip(COMPONENTS, np.abs(_ours(model, ref[:, 0]) - ref[:, 1:]).max(axis=0), strict=True)
        )
    for name in LINEAR:
        coarse, fine = errors[1 / 120][name], errors[1 / 1200][name]
        assert coarse < 0.05 * STEP and fine < 0.15 * coarse, (name, coarse, fine)
    for name in ("fcs/act", "fcs/kin"):
        assert max(errors[1 / 120][name], errors[1 / 1200][name]) < 0.005 * STEP, (name, errors)


@needs_jsbsim
def test_states_trim_equals_the_steady_trim():
    """At a steady state every component sits at its steady value: the 737's trim with its flap,
    spoiler and gear kinematics as states is the trim of the steady translation."""
    steady = ocp.load_model("jsbsim:737")
    states = ocp.load_model("jsbsim", aircraft="737", fcs_dynamics="states")
    extra = [n for n in states.state_names if n.startswith("fcs_")]
    assert {"fcs_flaps_control", "fcs_gear_control"} <= set(extra)
    a = ocp.trim(steady, speed=144.0, altitude=6096.0)
    b = ocp.trim(states, speed=144.0, altitude=6096.0)
    assert b.success and b.method == "newton"
    for n in steady.state_names:
        assert b.state[n] == pytest.approx(a.state[n], rel=1e-9, abs=1e-9), n
    for n in steady.control_names:
        assert b.controls[n] == pytest.approx(a.controls[n], abs=1e-9), n
    assert all(abs(b.state[n]) < 1e-9 for n in extra)  # flaps, spoilers and gear retracted


@needs_jsbsim
def test_what_states_cannot_translate_names_the_element():
    """A backlash (the c172x's elevator actuator hysteresis) and an integrator held by a trigger
    that depends on the flight state (the F-16's airborne switches) have a continuum of equilibria:
    ModelErrors naming the element; the steady translation loads both."""
    with pytest.raises(ModelError, match=r"<hysteresis_width> at .*c172x\.xml:\d+"):
        ocp.load_model("jsbsim", aircraft="c172x", fcs_dynamics="states")
    with pytest.raises(ModelError, match=r"<trigger> at .*f16\.xml:\d+.*depends on the flight state"):
        ocp.load_model("jsbsim", aircraft="f16", fcs_dynamics="states")


@needs_jsbsim
def test_a_pid_without_input_keeps_its_derivative_term(tmp_path):
    """A pid whose input is 0 (a disengaged loop) still outputs kd times its ``pvdot`` property, in
    JSBSim and in both translations."""
    channel = ("<pid name='fcs/damper'> <input> fcs/zero </input> <kp> 1 </kp> <ki> 1 </ki> <kd> 2 </kd> "
               "<pvdot> velocities/q-aero-rad_sec </pvdot> </pid>")  # fmt: skip
    write_small_aircraft(tmp_path, "damper", channel, "<property> fcs/damper </property>",
                         "<property value='0'> fcs/zero </property>")  # fmt: skip
    with reference.quiet_jsbsim_output():
        fdm = jsbsim.FGFDMExec(str(tmp_path))
        fdm.set_debug_level(0)
        assert fdm.load_model("damper")
        fdm["ic/vt-kts"], fdm["ic/h-sl-ft"], fdm["ic/q-rad_sec"] = 150.0, 3000.0, 0.1
        fdm.run_ic()
    q = fdm["velocities/q-aero-rad_sec"]
    assert fdm["fcs/damper"] == pytest.approx(2 * q, rel=1e-12)
    for mode in ("steady", "states"):
        model = ocp.load_model("jsbsim", aircraft="damper", jsbsim_root=str(tmp_path), fcs_dynamics=mode)
        x = model.states.to_array({"V": 77.0, "h": 900.0, "q": q})
        fs, _ = model.flight_state(x, model.controls.to_array({}), model.parameters.to_array({}), 0.0, 0.0)
        value = model.jsbsim_forces(fs)[2].get("fcs/damper", model.data.document)
        assert float(value) == pytest.approx(2 * q, rel=1e-12), mode


def _modified_737(tmp_path, fcs: str, lift: str = "") -> None:
    """The 737 under ``tmp_path`` (a JSBSim root) with a channel ``fcs`` added to its flight
    controls and functions ``lift`` added to its LIFT axis."""
    root = Path(jsbsim.get_default_root_dir())
    (tmp_path / "aircraft" / "737").mkdir(parents=True)
    for folder in ("engine", "systems"):
        (tmp_path / folder).symlink_to(root / folder)
    text = (root / "aircraft" / "737" / "737.xml").read_text()
    at = text.index("</flight_control>")
    text = text[:at] + f"<channel name='Added'> {fcs} </channel>\n" + text[at:]
    at = text.index('<axis name="LIFT">') + len('<axis name="LIFT">')
    text = text[:at] + lift + text[at:]
    (tmp_path / "aircraft" / "737" / "737.xml").write_text(text)


@needs_jsbsim
def test_an_engine_output_reaching_the_forces_through_a_state(tmp_path):
    """A lag filter of the engine's thrust feeds a lift term: with the filter a state, the thrust
    reaches the forces only through its rate, and the engines still run first."""
    _modified_737(
        tmp_path,
        "<lag_filter name='fcs/thrust-filt'> <input> propulsion/engine[0]/thrust-lbs </input> <c1> 2 </c1> </lag_filter>",
        "<function name='aero/force/test_lift'> <product> <property> fcs/thrust-filt </property> "
        "<value> 0.01 </value> </product> </function>",
    )
    for mode in ("steady", "states"):
        model = ocp.load_model("jsbsim", aircraft="737", jsbsim_root=str(tmp_path), fcs_dynamics=mode)
        assert model.engine_outputs_used == ["propulsion/engine[0]/thrust-lbs"], mode
        point = ocp.trim(model, speed=144.0, altitude=6096.0)
        assert point.success, mode
        if mode == "states":  # the filter holds the thrust of engine 0 (lbf)
            assert point.state["fcs_thrust_filt"] == pytest.approx(
                point.outputs["thrust_1"] / 4.4482216152605, rel=1e-9
            )


@needs_jsbsim
def test_states_the_engines_reach_settle_in_the_trim_guess(tmp_path):
    """The 737 with a lagged, rate-limited actuator between each throttle command and its engine:
    those states are found through the engines, the trim's guess settles them (and the spool
    speeds behind them), and the trim is the one of the steady translation."""
    actuators = "".join(
        f"<actuator name='fcs/throttle-act-{i}'> <input> fcs/throttle-cmd-norm[{i}] </input> <lag> 2 </lag> "
        f"<rate_limit> 0.5 </rate_limit> <output> fcs/throttle-pos-norm[{i}] </output> </actuator>"
        for i in (0, 1)
    )
    _modified_737(tmp_path, actuators)
    states = ocp.load_model("jsbsim", aircraft="737", jsbsim_root=str(tmp_path), fcs_dynamics="states")
    assert {"fcs_throttle_act_0", "fcs_throttle_act_0_2", "fcs_throttle_act_1"} <= set(states.state_names)
    steady = ocp.load_model("jsbsim", aircraft="737", jsbsim_root=str(tmp_path))
    a = ocp.trim(steady, speed=144.0, altitude=6096.0)
    b = ocp.trim(states, speed=144.0, altitude=6096.0)
    assert b.success and b.method == "newton"
    assert b.controls["throttle"] == pytest.approx(a.controls["throttle"], abs=1e-9)
    assert b.state["fcs_throttle_act_0_2"] == pytest.approx(a.controls["throttle"], abs=1e-9)
    assert b.state["n2_1"] == pytest.approx(a.state["n2_1"], rel=1e-9)
    from ocp.steady.symbolic_trim import guess_function

    guess_function(states, "guess", True)  # the symbolic guess settles states given as expressions
