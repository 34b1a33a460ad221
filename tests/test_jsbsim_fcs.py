"""Flight-control semantics of the JSBSim translation against JSBSim itself: the order of
execution when several components write one property, a PID whose trigger holds its integral, and
the F-16, whose g-command loop reads the pilot's acceleration (a lag state of one JSBSim frame).

References: the ``jsbsim`` 1.3.3 wheel running the same files (a small aircraft written here, and
its own f16), and the kinematics of steady flight (the specific force that holds a steady state).
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from jsbsim_checks import jsbsim, needs_jsbsim, write_small_aircraft

import ocp
from ocp.jsbsim import accelerations, coverage, reference
from ocp.jsbsim.aircraft import COMMANDS

ORDER_CHANNEL = """
      <summer name="fcs/before"> <input> fcs/x </input> </summer>
      <pure_gain name="fcs/first"> <input> fcs/elevator-cmd-norm </input> <gain> 2 </gain> <output> fcs/x </output> </pure_gain>
      <summer name="fcs/between"> <input> fcs/x </input> </summer>
      <summer name="fcs/through-function"> <input> aero/f </input> </summer>
      <pure_gain name="fcs/second"> <input> fcs/elevator-cmd-norm </input> <gain> 3 </gain> <output> fcs/x </output> </pure_gain>
      <pid name="fcs/held">
        <trigger> fcs/hold </trigger>
        <input> fcs/aileron-cmd-norm </input>
        <kp> 0.5 </kp> <ki> 2 </ki> <kd> 0 </kd>
      </pid>
"""
ORDER_PITCH = """<sum> <property> fcs/before </property>
      <product> <value> 10 </value> <property> fcs/between </property> </product>
      <product> <value> 100 </value> <property> fcs/x </property> </product>
      <product> <value> 1000 </value> <property> fcs/held </property> </product>
      <product> <value> 10000 </value> <property> fcs/through-function </property> </product> </sum>"""
ORDER_FUNCTIONS = "<function name='aero/f'> <property> fcs/x </property> </function>"


@needs_jsbsim
def test_several_writers_and_a_held_pid_read_as_in_jsbsim(tmp_path):
    """``fcs/x`` is written by two components: the summer between them sees the first's value, the
    one before them and the aerodynamics the second's (the previous frame's, in JSBSim), and so
    does an aerodynamic function of it, even when a component between the writers reads it. The
    PID's trigger is 1, so JSBSim holds its integral at 0 and only the proportional path acts."""
    write_small_aircraft(
        tmp_path,
        "order",
        ORDER_CHANNEL,
        ORDER_PITCH,
        '<property value="1"> fcs/hold </property>',
        ORDER_FUNCTIONS,
    )
    model = ocp.load_model("jsbsim", aircraft="order", jsbsim_root=str(tmp_path))
    with reference.quiet_jsbsim_output():
        fdm = jsbsim.FGFDMExec(str(tmp_path))
        fdm.set_debug_level(0)
        assert fdm.load_model("order")
    commands = {"elevator": 0.1, "aileron": 0.2}
    fdm["ic/vt-kts"], fdm["ic/h-sl-ft"] = 150.0, 3000.0
    for name, value in commands.items():
        fdm[COMMANDS[name][0]] = value
    with reference.quiet_jsbsim_output():
        fdm.run_ic()
        fdm.run()
    x = {n: 0.0 for n in model.state_names}
    x.update(V=fdm["velocities/vt-fps"] * 0.3048, h=fdm["position/h-sl-ft"] * 0.3048)
    fs, _ = model.flight_state(model.states.to_array(x), model.controls.to_array(commands),
                               model.parameters.to_array({}), 0.0, 0.0)  # fmt: skip
    _, moment, resolver = model.jsbsim_forces(fs)
    for prop in ("fcs/before", "fcs/between", "fcs/x", "fcs/held", "aero/f", "fcs/through-function"):
        assert float(resolver.get(prop, model.data.document)) == pytest.approx(fdm[prop], abs=1e-12), prop
    assert (fdm["fcs/before"], fdm["fcs/between"], fdm["fcs/held"]) == pytest.approx((0.3, 0.2, 0.1))
    assert fdm["fcs/through-function"] == pytest.approx(0.3)
    # the pitch moment over qbar S (the two atmospheres' densities differ by 1e-5)
    qbar_area = float(resolver.get("aero/qbar-area", model.data.document))
    assert float(moment[1]) / qbar_area == pytest.approx(
        fdm["moments/m-aero-lbsft"] / fdm["aero/qbar-area"], rel=1e-12
    )


@needs_jsbsim
def test_f16_imports_trims_and_matches_jsbsim():
    """JSBSim's f16 (its g-command pitch loop reads accelerations/n-pilot-z-norm, its yaw loop
    n-pilot-y-norm, both PIDs held by their triggers in flight) imports with the two accelerations
    as lag states, trims in cruise, and agrees with JSBSim's own trim (alpha, throttle, elevator,
    and as steady in JSBSim as JSBSim's trim)."""
    row = coverage.check_aircraft("f16", jsbsim.get_default_root_dir(), True)
    assert all(row[c] for c in coverage.COLUMNS), row["reason"]
    assert row["differences"]["alpha_deg"] < coverage.ALPHA_TOL_DEG


@needs_jsbsim
def test_lag_states_hold_the_steady_acceleration_in_a_turn():
    """In a steady coordinated turn the pilot's acceleration is kinematic: the specific force that
    holds the body velocity, pqr x uvw - g, plus the centripetal term of the eye point. The trimmed
    lag states equal it (their own derivative is zero there, and they enter the forces)."""
    model = ocp.load_model("jsbsim:f16")
    assert model.lagged == ["accelerations/n-pilot-y-norm", "accelerations/n-pilot-z-norm"]
    point = ocp.trim(model, speed=150.0, altitude=3000.0, turn_rate=math.radians(8))
    s = point.state
    V, a, b = s["V"], s["alpha"], s["beta"]
    uvw = np.array([V * math.cos(a) * math.cos(b), V * math.sin(b), V * math.sin(a) * math.cos(b)])
    w = np.array([s["p"], s["q"], s["r"]])
    g = 9.80665 * np.array([-math.sin(s["theta"]), math.sin(s["phi"]) * math.cos(s["theta"]),
                            math.cos(s["phi"]) * math.cos(s["theta"])])  # fmt: skip
    eye = np.array([float(e) for e in model._eye_arm(point.parameters)])
    pilot = (np.cross(w, uvw) - g + np.cross(w, np.cross(w, eye))) / 9.80665
    assert s["n_pilot_z"] == pytest.approx(pilot[2], abs=1e-9) and s["n_pilot_z"] < -1.05  # pulling g
    assert s["n_pilot_y"] == pytest.approx(pilot[1], abs=1e-9)
    assert point.outputs["load_factor"] == pytest.approx(-pilot[2], rel=0.02)  # eye point near the c.g.
    x = model.states.to_array(point.state)
    u, p = model.controls.to_array(point.controls), model.parameters.to_array(point.parameters)
    X = ca.SX.sym("x", len(x))
    dz = ca.Function("d", [X], [ca.jacobian(model.dynamics(X, u, p), X)])(x)
    iz = model.states.index("n_pilot_z")
    assert float(dz[iz, iz]) == pytest.approx(-1 / accelerations.LAG_TIME_S, rel=0.05)
    assert np.any(np.abs(np.asarray(dz[: model.states.index("n2"), iz])) > 0)  # it feeds the forces
