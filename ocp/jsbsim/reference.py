"""JSBSim itself as the reference: an executive kept quiet, an aircraft at a level-cruise initial
condition with its engines running, the weight its forces carry in a trim, its body accelerations,
and an ocp trim set as its initial condition. Needs the ``jsbsim`` package (imported on use)."""

from __future__ import annotations

import contextlib
import math
import os
import sys

from ocp.core.units import FT

G0_FT = 9.80665 / FT  # ft/s^2


@contextlib.contextmanager
def quiet_jsbsim_output():
    """JSBSim's C++ prints its banner, trim reports and the complaints of an aircraft's own
    ``<output>`` and ``<input>`` directives (files it may not write, sockets already bound) to file
    descriptors 1 and 2: send them to the null device meanwhile (Python's streams are flushed
    first)."""
    sys.stdout.flush()
    sys.stderr.flush()
    devnull = os.open(os.devnull, os.O_WRONLY)
    saved = [os.dup(1), os.dup(2)]
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    try:
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (devnull, *saved):
            os.close(fd)


def executive(root, name: str):
    """A quiet JSBSim executive of the root folder ``root`` with the aircraft ``name`` loaded."""
    import jsbsim

    with quiet_jsbsim_output():
        fdm = jsbsim.FGFDMExec(str(root))
        fdm.set_debug_level(0)
        fdm.load_model(name)
    return fdm


def level_cruise(root, name: str, speed_kt: float, altitude_ft: float):
    """The aircraft at a level initial condition (true airspeed kt, altitude ft) with its engines
    running: ready for ``do_trim(1)``."""
    fdm = executive(root, name)
    fdm["ic/vt-kts"], fdm["ic/h-sl-ft"], fdm["ic/gamma-deg"] = speed_kt, altitude_ft, 0.0
    with quiet_jsbsim_output():
        fdm.run_ic()
        fdm["propulsion/set-running"] = -1
        fdm.run_ic()
    return fdm


def weight_ratio(fdm) -> float:
    """The weight JSBSim's forces carry (total force along the local vertical) over m g0: its gravity
    falls with altitude and its Earth rotates, which a flat-Earth model leaves out."""
    th, ph = fdm["attitude/theta-rad"], fdm["attitude/phi-rad"]
    F = [fdm[f"forces/fb{c}-total-lbs"] for c in "xyz"]
    down = -math.sin(th) * F[0] + math.sin(ph) * math.cos(th) * F[1] + math.cos(ph) * math.cos(th) * F[2]
    return -down / fdm["inertia/mass-slugs"] / G0_FT


def body_accelerations(fdm) -> tuple[float, float]:
    """The largest body acceleration, linear (ft/s^2) and angular (rad/s^2)."""
    lin = max(abs(fdm[f"accelerations/{c}dot-ft_sec2"]) for c in "uvw")
    ang = max(abs(fdm[f"accelerations/{c}dot-rad_sec2"]) for c in "pqr")
    return lin, ang


def start_engines(fdm, engine_commands: dict) -> None:
    """Run the initial condition, start every engine (``propulsion/set-running`` -1) and set the
    engine command properties (``{"fcs/throttle-cmd-norm[0]": 0.7, ...}``); two more
    initial-condition frames, as positions and computed mixtures follow their commands one frame
    later."""
    with quiet_jsbsim_output():
        fdm.run_ic()
        fdm["propulsion/set-running"] = -1
        for prop, value in engine_commands.items():
            fdm[prop] = value
        fdm.run_ic()
        fdm.run_ic()


#: N1 change per frame (%) below which a turboprop's spool counts as steady in running_frames
N1_STEADY = 1e-9


def running_frames(fdm, frames: int = 3, settle_s: float = 60.0) -> None:
    """Run the engines at their steady state, then ``frames`` time steps with JSBSim's integrators
    off (``simulation/integrator/*`` 0, none), so that the aircraft's state stays as it is while
    every model runs with a time step. JSBSim's turboprop (FGTurboProp) delivers no power in the
    zero-time-step frames of an initial condition or a trim, only in running frames: where an
    aircraft has one, its accelerations are read this way. JSBSim's steady-state search (half-second
    steps) can leave a turboprop's IELU torque limiter lowering the throttle, which it undoes at
    0.05 per second: the frames go on (up to ``settle_s`` of them) until no IELU acts and every N1
    has stopped moving (:class:`RuntimeError` if they do not; ``settle_s`` 0 skips the wait)."""
    for key in ("rate/rotational", "rate/translational", "position/rotational", "position/translational"):
        fdm[f"simulation/integrator/{key}"] = 0
    turboprops = [i for i in range(fdm.get_propulsion().get_num_engines())
                  if fdm.get_property_manager().hasNode(f"propulsion/engine[{i}]/ielu_intervent")]  # fmt: skip

    def n1() -> list[float]:
        return [fdm[f"propulsion/engine[{i}]/n1"] for i in turboprops]

    def limiting() -> list[int]:
        return [i for i in turboprops if fdm[f"propulsion/engine[{i}]/ielu_intervent"]]

    with quiet_jsbsim_output():
        fdm.get_propulsion().get_steady_state()
        for _ in range(frames):
            fdm.run()
        if not turboprops or settle_s <= 0:
            return
        for _ in range(round(settle_s / fdm.get_delta_t())):
            before = n1()
            fdm.run()
            moving = [i for i, a, b in zip(turboprops, n1(), before, strict=True) if abs(a - b) > N1_STEADY]
            if not moving and not limiting():
                return
    causes = [f"engine {i}: N1 still moving" for i in moving] + [
        f"engine {i}: IELU limiting" for i in limiting()
    ]
    raise RuntimeError(
        f"JSBSim's turboprops did not settle in {settle_s:g} s of running frames ({'; '.join(causes)}); "
        "give a lower throttle, a longer settle_s, or settle_s=0 to compare without waiting"
    )


def at_trim(root, name: str, model, point, running: bool = False) -> tuple[float, float]:
    """The largest body accelerations JSBSim computes with ``point`` (an ocp trim of ``model``) as
    its initial condition, the engines at JSBSim's steady state for the trim's throttle; with
    ``running``, in running frames (:func:`running_frames`)."""
    from ocp.jsbsim.aircraft import COMMANDS

    fdm = executive(root, name)
    x, u = point.state, point.controls
    V, a, b = x["V"] / FT, x["alpha"], x["beta"]
    ic = {"ic/u-fps": V * math.cos(a) * math.cos(b), "ic/v-fps": V * math.sin(b),
          "ic/w-fps": V * math.sin(a) * math.cos(b), "ic/p-rad_sec": x["p"], "ic/q-rad_sec": x["q"],
          "ic/r-rad_sec": x["r"], "ic/phi-rad": x["phi"], "ic/theta-rad": x["theta"],
          "ic/psi-rad": x["psi"], "ic/h-sl-ft": x["h"] / FT}  # fmt: skip
    for key, val in ic.items():
        fdm[key] = val
    for control, (prop, *_rest) in COMMANDS.items():
        if control in u:
            fdm[prop] = u[control]
    engines = model.engines
    start_engines(fdm, engines.commands(u, model.computed_mixture) if engines is not None else {})
    if running:
        running_frames(fdm)
    else:
        with quiet_jsbsim_output():
            fdm.get_propulsion().get_steady_state()
            fdm.run_ic()
            fdm.run_ic()
    return body_accelerations(fdm)
