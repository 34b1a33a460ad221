"""What the JSBSim checks share: the optional package, JSBSim's air-data properties, and JSBSim's own
trim with the weight its forces carry there."""

from __future__ import annotations

import numpy as np
import pytest

from ocp.jsbsim import reference

try:
    import jsbsim
except ImportError:
    jsbsim = None

needs_jsbsim = pytest.mark.skipif(jsbsim is None, reason="the jsbsim package is needed for the JSBSim checks")

FT, LBF = 0.3048, 4.4482216152605  # m per ft, N per lbf
AIR_NAMES = ("vt", "alpha", "beta", "p", "q", "r", "alphadot", "betadot", "h_sl", "h_agl", "phi", "theta",
             "psi", "rho", "sound_speed", "pressure", "temperature")  # fmt: skip
AIR_PROPERTIES = ("velocities/vt-fps", "aero/alpha-rad", "aero/beta-rad", "velocities/p-aero-rad_sec",
                  "velocities/q-aero-rad_sec", "velocities/r-aero-rad_sec", "aero/alphadot-rad_sec",
                  "aero/betadot-rad_sec", "position/h-sl-ft", "position/h-agl-ft", "attitude/phi-rad",
                  "attitude/theta-rad", "attitude/psi-rad", "atmosphere/rho-slugs_ft3", "atmosphere/a-fps",
                  "atmosphere/P-psf", "atmosphere/T-R")  # fmt: skip


def propulsion_totals(fdm):
    """JSBSim's propulsive force (lbf) and moment about the c.g. (lbf ft), body axes."""
    return (np.array([fdm[f"forces/fb{c}-prop-lbs"] for c in "xyz"]),
            np.array([fdm[f"moments/{c}-prop-lbsft"] for c in "lmn"]))  # fmt: skip


def relative_error(value, reference) -> float:
    """The largest difference from ``reference`` over its largest magnitude."""
    value, reference = np.asarray(value, dtype=float).ravel(), np.asarray(reference, dtype=float).ravel()
    return float(np.max(np.abs(value - reference)) / np.abs(reference).max())


def jsbsim_trim(aircraft: str, speed_kt: float, altitude_ft: float):
    """``(fdm, scale)``: JSBSim's own level trim (``do_trim(1)``, engines running, as in checks.md)
    and the ratio of the weight its forces carry there (total force along the local vertical) to the
    mass times g0 — Earth's rotation and the weaker gravity aloft, which a flat-Earth model leaves out."""
    fdm = reference.level_cruise(jsbsim.get_default_root_dir(), aircraft, speed_kt, altitude_ft)
    fdm.do_trim(1)
    return fdm, reference.weight_ratio(fdm)


_AXES = "".join(
    f'<axis name="{axis}"> <function name="aero/coefficient/C{axis}"> <product> '
    f"<property> aero/qbar-area </property> <value> {value} </value> </product> </function> </axis>"
    for axis, value in (("DRAG", 0.02), ("SIDE", 0.0), ("LIFT", 0.3), ("ROLL", 0.0), ("YAW", 0.0))
)


def small_aircraft_xml(name: str, channel: str, pitch_coefficient: str, fcs_properties: str = "",
                       functions: str = "") -> str:  # fmt: skip
    """A minimal aircraft file that JSBSim loads (metrics, mass, one contact, constant lift and drag)
    with the flight-control components ``channel`` and a pitch moment ``qbar S`` times the function
    body ``pitch_coefficient``: the components reach the forces, so both translate them.
    ``functions``: ``<function>`` definitions of the aerodynamics section."""
    return f"""<?xml version="1.0"?>
<fdm_config name="{name}" version="2.0" release="ALPHA">
  <metrics>
    <wingarea unit="FT2"> 100 </wingarea> <wingspan unit="FT"> 30 </wingspan> <chord unit="FT"> 4 </chord>
    <location name="AERORP" unit="IN"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </metrics>
  <mass_balance>
    <ixx> 1000 </ixx> <iyy> 3000 </iyy> <izz> 3500 </izz> <emptywt> 2000 </emptywt>
    <location name="CG" unit="IN"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </mass_balance>
  <ground_reactions>
    <contact type="BOGEY" name="GEAR">
      <location unit="IN"> <x> 0 </x> <y> 0 </y> <z> -50 </z> </location>
      <static_friction> 0.8 </static_friction> <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.02 </rolling_friction>
      <spring_coeff unit="LBS/FT"> 1000 </spring_coeff> <damping_coeff unit="LBS/FT/SEC"> 100 </damping_coeff>
    </contact>
  </ground_reactions>
  <flight_control name="fcs">
    {fcs_properties}
    <channel name="pitch">
      {channel}
    </channel>
  </flight_control>
  <aerodynamics>
    {functions}
    {_AXES}
    <axis name="PITCH">
      <function name="aero/coefficient/Cm">
        <product> <property> aero/qbar-area </property> {pitch_coefficient} </product>
      </function>
    </axis>
  </aerodynamics>
</fdm_config>
"""


def write_small_aircraft(root, name: str, *args, **kwargs):
    """Write :func:`small_aircraft_xml` as ``root/aircraft/NAME/NAME.xml`` (a JSBSim root folder)."""
    folder = root / "aircraft" / name
    folder.mkdir(parents=True)
    (folder / f"{name}.xml").write_text(small_aircraft_xml(name, *args, **kwargs))
    return folder / f"{name}.xml"
