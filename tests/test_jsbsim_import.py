"""JSBSim aircraft files translated to ocp models, checked against JSBSim itself.

References: the ``jsbsim`` 1.3.3 wheel (forces, moments and properties at the same state and
controls) and ../shared/reference/jsbsim/checks.md (JSBSim's trim of the c172x).
"""

from __future__ import annotations

import subprocess
import sys

import casadi as ca
import numpy as np
import pytest
from jsbsim_checks import AIR_NAMES, AIR_PROPERTIES, jsbsim, needs_jsbsim

import ocp
from ocp.core.errors import ModelError
from ocp.jsbsim.aircraft import COMMANDS
from ocp.jsbsim.fcs import component_property
from ocp.jsbsim.properties import AirData

FORCES = ("forces/fbx-aero-lbs", "forces/fby-aero-lbs", "forces/fbz-aero-lbs",
          "moments/l-aero-lbsft", "moments/m-aero-lbsft", "moments/n-aero-lbsft")  # fmt: skip
COMPARED = ("aero/qbar-psf", "velocities/mach", "aero/alpha-deg", "aero/beta-deg", "aero/bi2vel", "aero/ci2vel",
            "aero/h_b-mac-ft", "aero/qbar-area", "aero/cl-squared", "fcs/elevator-pos-rad",
            "fcs/rudder-pos-rad", "fcs/left-aileron-pos-rad", "fcs/flap-pos-deg", "velocities/vc-kts",
            "velocities/vc-fps", "velocities/vg-fps", "aero/Re")  # fmt: skip
SPEEDS = {"c172x": (150.0, 250.0), "737": (300.0, 750.0), "B747": (300.0, 800.0)}  # u, ft/s


def _fdm(name):
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    fdm.set_debug_level(0)
    fdm.load_model(name)
    return fdm


def _kinematic_outputs(model) -> list[str]:
    """Outputs of kinematic components: JSBSim moves them at a finite rate, so the check starts
    JSBSim at the translated steady position (where it then stays)."""
    out = []

    def walk(node):
        for child in node.children:
            if child.tag == "kinematic":
                out.append(component_property(child.attrib["name"]))
                out.extend(o.text.strip() for o in child.findall("output"))
            walk(child)

    for system in model.data.systems:
        walk(system)
    return out


def _translated(model):
    """The translation as a Function of JSBSim's own air data, commands and c.g. (JSBSim units)."""
    air = {n: ca.SX.sym(n) for n in AIR_NAMES}
    commands = {k: ca.SX.sym(k) for k in COMMANDS}
    cg = ca.SX.sym("cg", 3)
    force, moment, resolver = model.data.forces(
        AirData(**air), {COMMANDS[k][0]: commands[k] for k in COMMANDS}, [cg[0], cg[1], cg[2]]
    )
    extra = [resolver.get(p, model.data.document) for p in COMPARED]
    return ca.Function("translated", [ca.vertcat(*air.values()), ca.vertcat(*commands.values()), cg],
                       [ca.vertcat(force, moment), ca.vertcat(*extra)])  # fmt: skip


@needs_jsbsim
@pytest.mark.parametrize("aircraft", ["c172x", "737", "B747"])
def test_aerodynamic_forces_and_moments_match_jsbsim(aircraft):
    model = ocp.load_model("jsbsim", aircraft=aircraft)
    f = _translated(model)
    kinematic = _kinematic_outputs(model)
    rng = np.random.default_rng(7)
    lo, hi = SPEEDS[aircraft]
    worst_force = worst_property = worst_cl2 = 0.0
    for k in range(10):
        u = rng.uniform(lo, hi)
        state = {"ic/u-fps": u, "ic/v-fps": rng.uniform(-0.1, 0.1) * u, "ic/w-fps": rng.uniform(-0.05, 0.2) * u,
                 "ic/p-rad_sec": rng.uniform(-0.3, 0.3), "ic/q-rad_sec": rng.uniform(-0.2, 0.2),
                 "ic/r-rad_sec": rng.uniform(-0.2, 0.2), "ic/phi-deg": rng.uniform(-40, 40),
                 "ic/theta-deg": rng.uniform(-10, 15), "ic/psi-deg": rng.uniform(0, 360),
                 # every third state low, inside the ground-effect tables
                 "ic/h-sl-ft": rng.uniform(5, 60) if k % 3 == 0 else rng.uniform(100, 15000)}  # fmt: skip
        commands = {"elevator": rng.uniform(-1, 1), "aileron": rng.uniform(-1, 1), "rudder": rng.uniform(-1, 1),
                    "flaps": rng.uniform(0, 1), "speedbrake": rng.uniform(0, 1), "spoiler": rng.uniform(0, 1),
                    "gear": float(k % 2)}  # fmt: skip
        fdm = _fdm(aircraft)  # fresh: JSBSim's actuators start at their input only on the first frame
        for key, value in state.items():
            fdm[key] = value
        for key, value in commands.items():
            fdm[COMMANDS[key][0]] = value
        fdm["gear/gear-pos-norm"] = commands["gear"]
        steady = model.data.resolver(AirData(*[1.0] * len(AIR_NAMES)),
                                     {COMMANDS[c][0]: v for c, v in commands.items()}, model.data.mass.cg)  # fmt: skip
        for prop in kinematic:
            fdm[prop] = float(ca.DM(steady.get(prop, model.data.document)))
        fdm.run_ic()
        fdm.run_ic()  # aero/cl-squared uses the previous frame's lift: a second frame makes it current
        air = [fdm[p] for p in AIR_PROPERTIES]
        cg = [fdm["inertia/cg-x-in"], fdm["inertia/cg-y-in"], fdm["inertia/cg-z-in"]]
        ours, props = (np.array(v).ravel() for v in f(air, [commands[c] for c in COMMANDS], cg))
        ref = np.array([fdm[p] for p in FORCES])
        ref_props = np.array([fdm[p] for p in COMPARED])
        scale = np.r_[[np.abs(ref[:3]).max()] * 3, [np.abs(ref[3:]).max()] * 3]
        worst_force = max(worst_force, float(np.max(np.abs(ours - ref) / scale)))
        prop_err = np.abs(props - ref_props) / np.maximum(np.abs(ref_props), 1e-3)
        # JSBSim's aero/cl-squared is the previous frame's lift coefficient squared, ours the
        # current one: they differ by the change of alphadot between JSBSim's two frames
        i = COMPARED.index("aero/cl-squared")
        worst_cl2 = max(worst_cl2, float(prop_err[i]))
        prop_err[i] = 0.0
        worst_property = max(worst_property, float(prop_err.max()))
    assert worst_force < 1e-12, (
        f"{aircraft}: largest force/moment difference {worst_force:.3g} of the largest component"
    )
    assert worst_property < 1e-12, f"{aircraft}: largest property difference {worst_property:.3g}"
    assert worst_cl2 < 1e-4, f"{aircraft}: aero/cl-squared differs by {worst_cl2:.3g}"


@needs_jsbsim
def test_mass_properties_match_jsbsim():
    for aircraft in ("c172x", "737"):
        model = ocp.load_model("jsbsim", aircraft=aircraft)
        fdm = _fdm(aircraft)
        fdm.run_ic()
        mb = model.data.mass
        assert mb.weight == pytest.approx(fdm["inertia/weight-lbs"], rel=1e-12)
        for i, axis in enumerate("xyz"):
            assert mb.cg[i] == pytest.approx(fdm[f"inertia/cg-{axis}-in"], rel=1e-12, abs=1e-9)
        for key, (i, j) in {"ixx": (0, 0), "iyy": (1, 1), "izz": (2, 2)}.items():
            assert mb.inertia[i, j] == pytest.approx(fdm[f"inertia/{key}-slugs_ft2"], rel=1e-12)
        # JSBSim publishes minus the tensor's xy and yz elements but the xz element itself
        # (FGMassBalance::GetIxz returns mJ(1,3)): compare the tensor JSBSim integrates with
        for key, (i, j), sign in (("ixy", (0, 1), -1), ("ixz", (0, 2), 1), ("iyz", (1, 2), -1)):
            assert sign * mb.inertia[i, j] == pytest.approx(
                fdm[f"inertia/{key}-slugs_ft2"], rel=1e-12, abs=1e-9
            )


@needs_jsbsim
def test_model_air_data_against_jsbsim():
    """The model's own states -> JSBSim properties (qbar, alpha, mach), with ocp's atmosphere:
    geometric altitude through ISA 1976 agrees with JSBSim's standard atmosphere to 1e-5."""
    model = ocp.load_model("jsbsim:c172x")
    fdm = _fdm("c172x")
    fdm["ic/u-fps"], fdm["ic/w-fps"], fdm["ic/v-fps"], fdm["ic/h-sl-ft"] = 180.0, 12.0, 4.0, 8000.0
    fdm.run_ic()
    from ocp.jsbsim.model import air_data
    from ocp.jsbsim.units import FT

    x = dict.fromkeys(model.state_names, 0.0)
    x.update(V=fdm["velocities/vt-fps"] * FT, alpha=fdm["aero/alpha-rad"], beta=fdm["aero/beta-rad"],
             h=fdm["position/h-sl-ft"] * FT)  # fmt: skip
    X = model.states.to_array(x)
    U = model.controls.to_array({})
    P = model.parameters.to_array({})
    fs, _ = model.flight_state(X, U, P, 0.0, 0.0)
    air = air_data(fs)
    assert float(air.rho) == pytest.approx(fdm["atmosphere/rho-slugs_ft3"], rel=1e-5)
    assert float(air.sound_speed) == pytest.approx(fdm["atmosphere/a-fps"], rel=1e-5)
    q = 0.5 * float(air.rho) * float(air.vt) ** 2
    assert q == pytest.approx(fdm["aero/qbar-psf"], rel=1e-5)
    assert float(air.vt / air.sound_speed) == pytest.approx(fdm["velocities/mach"], rel=1e-5)


def test_unsupported_element_names_file_and_line(tmp_path):
    xml = tmp_path / "tiny.xml"
    xml.write_text(
        """<?xml version="1.0"?>
<fdm_config name="tiny">
  <metrics>
    <wingarea unit="FT2"> 100 </wingarea> <wingspan unit="FT"> 30 </wingspan> <chord unit="FT"> 4 </chord>
    <location name="AERORP" unit="IN"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </metrics>
  <mass_balance>
    <ixx unit="SLUG*FT2"> 1000 </ixx> <iyy unit="SLUG*FT2"> 1000 </iyy> <izz unit="SLUG*FT2"> 1000 </izz>
    <emptywt unit="LBS"> 2000 </emptywt>
    <location name="CG" unit="IN"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </mass_balance>
  <aerodynamics>
    <axis name="LIFT">
      <function name="aero/coefficient/CL">
        <product>
          <property> aero/qbar-area </property>
          <urandom/>
        </product>
      </function>
    </axis>
  </aerodynamics>
</fdm_config>
"""
    )
    with pytest.raises(ModelError, match=r"<urandom> at .*tiny\.xml:17"):
        ocp.load_model("jsbsim", aircraft=str(xml))


def test_integrating_component_in_the_force_path_is_a_model_error(tmp_path):
    xml = tmp_path / "pid.xml"
    xml.write_text(
        """<?xml version="1.0"?>
<fdm_config name="pid">
  <metrics>
    <wingarea unit="FT2"> 100 </wingarea> <wingspan unit="FT"> 30 </wingspan> <chord unit="FT"> 4 </chord>
    <location name="AERORP" unit="IN"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </metrics>
  <mass_balance>
    <ixx> 1000 </ixx> <iyy> 1000 </iyy> <izz> 1000 </izz> <emptywt> 2000 </emptywt>
    <location name="CG" unit="IN"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </mass_balance>
  <flight_control name="fcs">
    <channel name="pitch">
      <pid name="fcs/elevator-pos-rad">
        <input> fcs/elevator-cmd-norm </input>
        <kp> 1 </kp> <ki> 1 </ki> <kd> 0 </kd>
      </pid>
    </channel>
  </flight_control>
  <aerodynamics>
    <axis name="PITCH">
      <function name="aero/coefficient/Cmde">
        <product> <property> aero/qbar-area </property> <property> fcs/elevator-pos-rad </property> </product>
      </function>
    </axis>
  </aerodynamics>
</fdm_config>
"""
    )
    with pytest.raises(ModelError, match=r"<pid> at .*pid\.xml:13.*no steady state"):
        ocp.load_model("jsbsim", aircraft=str(xml))


@needs_jsbsim
def test_load_by_name_path_and_model_name():
    by_option = ocp.load_model("jsbsim", aircraft="c172x")
    by_name = ocp.load_model("jsbsim:c172x")
    by_path = ocp.load_model("jsbsim", aircraft=str(by_option.data.files.xml))
    assert by_option.control_names == by_name.control_names == by_path.control_names
    assert by_option.control_names == ["throttle", "elevator", "aileron", "rudder", "flaps"]
    assert by_name.parameters["mass"].default == pytest.approx(by_path.parameters["mass"].default)
    assert by_name.label == by_path.label == "jsbsim:c172x" and "'jsbsim:c172x'" in repr(by_name)
    assert ocp.load_model("beaver").label == "beaver"
    # an aircraft whose name reads as a number stays a name in the key=value form
    thrust = ocp.load_model("jsbsim:aircraft=737,propulsion=thrust")
    assert thrust.label == "jsbsim:737" and "thrust" in thrust.control_names
    with pytest.raises(ModelError, match="root folder '2024' has no 'aircraft'"):  # a path, not 2024.0
        ocp.load_model("jsbsim:aircraft=737,jsbsim_root=2024")
    with pytest.raises(ModelError, match="unknown JSBSim aircraft 'no_such_plane'"):
        ocp.load_model("jsbsim:no_such_plane")


@needs_jsbsim
def test_cli_lists_the_model():
    result = subprocess.run([sys.executable, "-m", "ocp", "models", "jsbsim:c172x"],
                            capture_output=True, text=True, timeout=300)  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "elevator" in result.stdout and "throttle" in result.stdout


def test_cli_jsbsim_root_flag(tmp_path):
    """--jsbsim-root names the folder aircraft are read from; a root without the aircraft says so."""
    empty = tmp_path / "root"
    (empty / "aircraft").mkdir(parents=True)
    result = subprocess.run(
        [sys.executable, "-m", "ocp", "models", "jsbsim:c172x", "--jsbsim-root", str(empty)],
        cwd=tmp_path, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert result.returncode == 2
    assert result.stderr.startswith("ocp: error:") and len(result.stderr.strip().splitlines()) == 1
    assert "c172x" in result.stderr
    missing = subprocess.run(
        [sys.executable, "-m", "ocp", "models", "jsbsim:c172x", "--jsbsim-root", str(tmp_path / "nowhere")],
        cwd=tmp_path, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert missing.returncode == 2 and "is not a folder" in missing.stderr
    if jsbsim is not None:
        ok = subprocess.run(
            [sys.executable, "-m", "ocp", "models", "jsbsim:c172x", "--jsbsim-root", jsbsim.get_default_root_dir()],
            cwd=tmp_path, capture_output=True, text=True, timeout=300,
        )  # fmt: skip
        assert ok.returncode == 0, ok.stderr


@needs_jsbsim
def test_calibrated_airspeed_matches_jsbsim_sub_and_supersonic():
    """velocities/vc-kts through the pitot formulas on both sides of Mach 1 (the fixed-point
    iterations of the supersonic branch included), against JSBSim's at the same state."""
    from ocp.jsbsim.properties import KTSTOFPS, calibrated_airspeed

    fdm = _fdm("f15")
    for mach, altitude_ft in ((0.3, 2000.0), (0.95, 20000.0), (1.2, 30000.0), (2.0, 45000.0)):
        fdm["ic/mach"], fdm["ic/h-sl-ft"] = mach, altitude_ft
        fdm.run_ic()
        ours = float(calibrated_airspeed(fdm["atmosphere/P-psf"], fdm["velocities/mach"])) / KTSTOFPS
        assert ours == pytest.approx(fdm["velocities/vc-kts"], rel=1e-12), (mach, altitude_ft)
