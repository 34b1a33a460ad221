"""What the JSBSim checks share: the optional package, JSBSim's air-data properties, and JSBSim's own
trim with the weight its forces carry there."""

from __future__ import annotations

import math

import pytest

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


def jsbsim_trim(aircraft: str, speed_kt: float, altitude_ft: float):
    """``(fdm, scale)``: JSBSim's own level trim (``do_trim(1)``, engines running, as in checks.md)
    and the ratio of the weight its forces carry there (total force along the local vertical) to the
    mass times g0 — Earth's rotation and the weaker gravity aloft, which a flat-Earth model leaves out."""
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    fdm.set_debug_level(0)
    fdm.load_model(aircraft)
    fdm["ic/vt-kts"], fdm["ic/h-sl-ft"], fdm["ic/gamma-deg"] = speed_kt, altitude_ft, 0.0
    fdm.run_ic()
    fdm["propulsion/set-running"] = -1
    fdm.run_ic()
    fdm.do_trim(1)
    th, ph = fdm["attitude/theta-rad"], fdm["attitude/phi-rad"]
    F = [fdm[f"forces/fb{c}-total-lbs"] for c in "xyz"]
    down = -math.sin(th) * F[0] + math.sin(ph) * math.cos(th) * F[1] + math.cos(ph) * math.cos(th) * F[2]
    return fdm, -down / fdm["inertia/mass-slugs"] / (9.80665 / FT)
