"""Which JSBSim aircraft work as ocp models: a table of every aircraft in a JSBSim root folder.

Run: ``python -m ocp.jsbsim.coverage [--root DIR] [--only NAME ...] [--json FILE] [--markdown FILE]``
(needs the ``jsbsim`` package for the comparison columns; without it they say so). Per aircraft:

* **imports**: the files translate (otherwise the ``ModelError``'s first line is the reason);
* **evaluates**: the state derivative at the cruise guess is finite;
* **trims**: ``ocp.trim`` succeeds in level cruise with zero sideslip at the cruise condition below
  (n/a without a throttle: gliders and unpowered bodies);
* **matches**: JSBSim's own ``do_trim(1)`` succeeds at one of the cruise speeds (the fastest it
  reaches, with the controls it leaves at their defaults: gear down, propellers at minimum RPM)
  and agrees: alpha within 0.05 deg and throttle and elevator within 0.01, for the ocp trim with
  those controls whose mass is scaled by the weight
  JSBSim's forces carry in its trim (its gravity falls with altitude and its Earth rotates; the
  model's Earth is flat and still), and the ocp trim set as JSBSim's initial condition is as steady in
  JSBSim as JSBSim's own trim (the largest body acceleration, in ft/s^2 and rad/s^2, within
  0.05 ft/s^2 and 1e-3 rad/s^2 of it). JSBSim's turboprop delivers no power in the zero-time-step
  frames of its trim (FGTurboProp's trim phase), so its own trim of a turboprop aircraft leaves
  out the propellers' reaction torque; the ocp trim of such an aircraft is therefore evaluated in
  running frames with JSBSim's integrators off (:func:`ocp.jsbsim.reference.running_frames`),
  against the steadiness JSBSim's trim reports for itself (its own trim in running frames is
  recorded too).

**JSBSim trims** (beside the four, for the record): whether JSBSim's own trim succeeds at one of
the cruise speeds (from JSBSim's own weight and wing area where the row did not get to compare;
n/a without engines), so that the table shows which aircraft JSBSim itself can trim.

The cruise condition is 5000 ft and the speed at which the lift coefficient is 0.4 at the model's
default mass (``cruise_speed``), or 0.6 or 0.8 when the aircraft cannot trim that fast: a generic
cruise for any wing loading, no per-aircraft tuning.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
from pathlib import Path

import numpy as np

from ocp.core.errors import OcpError, TrimError
from ocp.core.units import FT, KT
from ocp.jsbsim import reference
from ocp.jsbsim.units import LBF

ALTITUDE_FT = 5000.0
CRUISE_LIFT_COEFFICIENTS = (0.4, 0.6, 0.8)  # tried in turn until one trims (slower each time)
ALPHA_TOL_DEG, CONTROL_TOL = 0.05, 0.01
LINEAR_STEADY_TOL, ANGULAR_STEADY_TOL = 0.05, 1e-3  # ft/s^2, rad/s^2 beyond JSBSim's own trim
COLUMNS = ("imports", "evaluates", "trims", "matches")


def aircraft_names(root: str | os.PathLike) -> list[str]:
    """The aircraft of a JSBSim root folder: folders ``aircraft/NAME`` holding ``NAME.xml``."""
    folder = Path(root) / "aircraft"
    return sorted(p.name for p in folder.iterdir() if (p / f"{p.name}.xml").is_file())


def level_speed(weight_n: float, area_m2: float, density: float, lift_coefficient: float) -> float:
    """The true airspeed (m/s) at which lift ``0.5 rho V^2 S C_L`` carries the weight (N)."""
    return math.sqrt(2.0 * weight_n / (density * area_m2 * lift_coefficient))


def cruise_speed(model, altitude_m: float, lift_coefficient: float = 0.4) -> float:
    """The true airspeed (m/s) at which the default mass flies at ``lift_coefficient`` at
    ``altitude_m``."""
    rho = float(model.atmosphere(altitude_m).density)
    weight = model.parameters["mass"].default * 9.80665
    return level_speed(weight, model.reference_geometry().S, rho, lift_coefficient)


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}"


def jsbsim_cruise(root, name: str, speed_kt: float, altitude_ft: float, running: bool = False) -> dict:
    """JSBSim's own level trim (engines running): alpha, throttle, elevator, its accelerations as
    JSBSim's trim leaves them, and the ratio of the weight its forces carry to m g0; with
    ``running``, also its accelerations in running frames (:func:`ocp.jsbsim.reference.running_frames`),
    for the record."""
    fdm = reference.level_cruise(root, name, speed_kt, altitude_ft)
    try:
        with reference.quiet_jsbsim_output():
            fdm.do_trim(1)
    except RuntimeError as exc:  # JSBSim's TrimFailureError and its other errors (BaseError)
        return {"success": False, "reason": f"JSBSim's trim fails ({_first_line(exc)})"}
    trimmed = {
        "alpha_deg": fdm["aero/alpha-deg"],
        "throttle": fdm["fcs/throttle-cmd-norm[0]"],
        "elevator": fdm["fcs/elevator-cmd-norm"] + fdm["fcs/pitch-trim-cmd-norm"],
        "gravity_scale": reference.weight_ratio(fdm),
    }
    lin, ang = reference.body_accelerations(fdm)
    out = {**trimmed, "success": True, "linear_ft_s2": lin, "angular_rad_s2": ang}
    if running:
        reference.running_frames(fdm)
        out["running_linear_ft_s2"], out["running_angular_rad_s2"] = reference.body_accelerations(fdm)
    return out


def _ocp_cruise(model, speed: float, altitude: float, mass: float | None = None):
    """The level trim with zero sideslip; with ``mass``, as JSBSim trims: that mass and the controls
    JSBSim's trim leaves at its defaults (gear down, propeller governors at 0, minimum RPM)."""
    from ocp.steady.solver import trim

    fix = {"gear": 1.0} if "gear" in model.control_names else {}  # JSBSim's default: gear down
    if mass is not None:
        fix.update({n: 0.0 for n in model.control_names if n.startswith("propeller")})
    parameters = {} if mass is None else {"mass": mass}
    return trim(model, speed=speed, altitude=altitude, sideslip=0.0, fix=fix, parameters=parameters)


def jsbsim_trims_alone(root, name: str) -> bool | None:
    """Whether JSBSim's own level trim succeeds at one of the cruise speeds, these taken from
    JSBSim's own weight and wing area (for an aircraft the translator does not take); None for an
    aircraft without engines. JSBSim failing to run the aircraft (its errors are RuntimeErrors)
    counts as no; an error of this code is raised, not counted."""
    from ocp.physics.atmosphere import isa

    try:
        fdm = reference.executive(root, name)
        if fdm.get_propulsion().get_num_engines() == 0:
            return None
        weight, area = fdm["inertia/weight-lbs"] * LBF, fdm["metrics/Sw-sqft"] * FT**2
        rho = float(isa(ALTITUDE_FT * FT).density)
        for cl in CRUISE_LIFT_COEFFICIENTS:
            if jsbsim_cruise(root, name, level_speed(weight, area, rho, cl) / KT, ALTITUDE_FT)["success"]:
                return True
    except RuntimeError:  # JSBSim itself cannot run it
        return False
    return False


def check_aircraft(name: str, root, with_jsbsim: bool) -> dict:
    """One row of the coverage table (see the module docstring); file names in its reason are
    relative to ``root``. ``jsbsim_trims``: whether JSBSim's own trim succeeds at a cruise speed
    (:func:`jsbsim_trims_alone` where the row did not get to compare), None without the package."""
    row = _check_aircraft(name, root, with_jsbsim)
    if with_jsbsim:
        ref = row.get("jsbsim")
        row["jsbsim_trims"] = ref["success"] if ref is not None else jsbsim_trims_alone(root, name)
    else:
        row["jsbsim_trims"] = None
    prefix = str(Path(root).resolve()) + os.sep
    row["reason"] = row["reason"].replace(prefix, "").replace(str(root).rstrip(os.sep) + os.sep, "")
    return row


def _check_aircraft(name: str, root, with_jsbsim: bool) -> dict:
    from ocp.core.registry import load_model

    row = {"aircraft": name, **{c: False for c in COLUMNS}, "reason": ""}
    try:
        model = load_model("jsbsim", aircraft=name, jsbsim_root=str(root))
        row["states"], row["controls"] = len(model.states), list(model.control_names)
    except OcpError as exc:
        row["reason"] = _first_line(exc)
        return row
    row["imports"] = True
    altitude = ALTITUDE_FT * FT
    try:
        speed = cruise_speed(model, altitude, CRUISE_LIFT_COEFFICIENTS[0])
        guess = {**{v.name: v.default for v in model.states}, "V": speed, "h": altitude}
        xdot = model.dynamics(model.states.to_array(guess), model.controls.to_array({}),
                              model.parameters.to_array({}))  # fmt: skip
        if not np.all(np.isfinite(np.asarray(xdot, dtype=float))):
            row["reason"] = "the state derivative at the cruise guess is not finite"
            return row
        row["evaluates"] = True
        if not any(n.startswith("throttle") for n in model.control_names):
            row["trims"] = row["matches"] = None
            row["reason"] = "no throttle (a glider or an unpowered body): no level cruise to trim"
            return row
        for cl in CRUISE_LIFT_COEFFICIENTS:
            speed = cruise_speed(model, altitude, cl)
            row["speed_kt"], row["altitude_ft"], row["lift_coefficient"] = speed / KT, ALTITUDE_FT, cl
            try:
                point = _ocp_cruise(model, speed, altitude)
                break
            except TrimError:
                if cl == CRUISE_LIFT_COEFFICIENTS[-1]:
                    raise
    except OcpError as exc:
        row["reason"] = _first_line(exc)
        return row
    row["trims"] = True
    row["ocp"] = {"alpha_deg": math.degrees(point.state["alpha"]), "elevator": point.controls.get("elevator"),
                  "throttle": point.controls.get("throttle", point.controls.get("throttle_1"))}  # fmt: skip
    if not with_jsbsim:
        row["reason"] = "the jsbsim package is not installed: not compared"
        return row
    # compared at the first of the cruise speeds (fastest first) that JSBSim's own trim reaches;
    # JSBSim's turboprops deliver power in running frames only (reference.running_frames)
    running = model.engines is not None and any(e.engine.kind == "turboprop" for e in model.engines.engines)
    try:
        for cl in CRUISE_LIFT_COEFFICIENTS:
            speed = cruise_speed(model, altitude, cl)
            ref = jsbsim_cruise(root, name, speed / KT, ALTITUDE_FT, running)
            if ref["success"]:
                break
    except Exception as exc:  # JSBSim itself cannot run the aircraft (a property its files miss)
        row["reason"] = f"JSBSim itself fails to run it ({_first_line(exc)})"
        return row
    row["jsbsim"] = {**ref, "speed_kt": speed / KT, "lift_coefficient": cl,
                     "frames": "running" if running else "initial condition"}  # fmt: skip
    if not ref["success"]:
        row["reason"] = f"{ref['reason']} at each cruise speed"
        return row
    try:
        scaled = _ocp_cruise(model, speed, altitude, model.parameters["mass"].default * ref["gravity_scale"])
    except OcpError as exc:
        row["reason"] = f"the trim at JSBSim's effective gravity fails ({_first_line(exc)})"
        return row
    try:
        lin, ang = reference.at_trim(root, name, model, scaled, running)
    except Exception as exc:
        row["reason"] = f"JSBSim itself fails to run it ({_first_line(exc)})"
        return row
    row["ocp_in_jsbsim"] = {"linear_ft_s2": lin, "angular_rad_s2": ang}
    diffs = {
        "alpha_deg": abs(math.degrees(scaled.state["alpha"]) - ref["alpha_deg"]),
        "throttle": abs(
            scaled.controls.get("throttle", scaled.controls.get("throttle_1", ref["throttle"]))
            - ref["throttle"]
        ),
        "elevator": abs(scaled.controls.get("elevator", 0.0) - ref["elevator"]),
    }
    row["differences"] = diffs
    problems = []
    if diffs["alpha_deg"] > ALPHA_TOL_DEG:
        problems.append(f"alpha differs by {diffs['alpha_deg']:.3g} deg")
    for key in ("throttle", "elevator"):
        if diffs[key] > CONTROL_TOL:
            problems.append(f"{key} differs by {diffs[key]:.3g}")
    if lin > ref["linear_ft_s2"] + LINEAR_STEADY_TOL or ang > ref["angular_rad_s2"] + ANGULAR_STEADY_TOL:
        problems.append(f"in JSBSim the ocp trim accelerates at {lin:.3g} ft/s^2, {ang:.3g} rad/s^2 "
                        f"(JSBSim's own trim {ref['linear_ft_s2']:.3g}, {ref['angular_rad_s2']:.3g})")  # fmt: skip
    row["matches"] = not problems
    row["reason"] = "; ".join(problems)
    return row


def markdown(rows: list[dict]) -> str:
    """The table in Markdown, one line per aircraft."""
    mark = {True: "yes", False: "no", None: "n/a"}
    lines = ["| aircraft | imports | evaluates | trims in cruise | matches JSBSim | JSBSim trims | cruise | reason |",
             "|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        cruise = f"{r['speed_kt']:.0f} kt, {r['altitude_ft']:.0f} ft" if "speed_kt" in r else ""
        compared = r.get("jsbsim", {}).get("speed_kt")
        if compared is not None and r["jsbsim"]["success"] and abs(compared - r["speed_kt"]) > 0.5:
            cruise += f" (compared at {compared:.0f} kt)"
        reason = r["reason"].replace("|", "\\|")
        marks = [mark[r[c]] for c in COLUMNS] + [mark[r.get("jsbsim_trims")]]
        lines.append(f"| {r['aircraft']} | " + " | ".join(marks) + f" | {cruise} | {reason} |")
    counts = {c: sum(bool(r[c]) for r in rows) for c in COLUMNS}
    lines.append("")
    summary = f"{len(rows)} aircraft: " + ", ".join(f"{counts[c]} {c}" for c in COLUMNS)
    trimmed = [r for r in rows if r.get("jsbsim_trims")]
    if any(r.get("jsbsim_trims") is not None for r in rows):
        summary += f"; JSBSim's own trim succeeds for {len(trimmed)}, of which {sum(bool(r['matches']) for r in trimmed)} match"
    lines.append(summary + ".")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """The command line; 0 with the table printed (and written), 2 on bad input, 130 on Ctrl-C or
    SIGTERM (the table of the aircraft checked so far is still printed and written)."""
    from ocp.core import interrupts
    from ocp.core.files import atomic_write_text, check_writable, finite_json

    parser = argparse.ArgumentParser(
        prog="python -m ocp.jsbsim.coverage", description=__doc__.splitlines()[0]
    )
    parser.add_argument(
        "--root", help="JSBSim root folder (default: $JSBSIM_ROOT, else the jsbsim package's)"
    )
    parser.add_argument("--only", nargs="+", metavar="NAME", help="these aircraft only")
    parser.add_argument("--json", metavar="FILE", help="write the rows as JSON to this file")
    parser.add_argument("--markdown", metavar="FILE", help="write the table as Markdown to this file")
    args = parser.parse_args(argv)
    try:
        import jsbsim
    except ImportError:
        jsbsim = None
    root = args.root or os.environ.get("JSBSIM_ROOT") or (jsbsim.get_default_root_dir() if jsbsim else None)
    try:
        if root is None or not (Path(root) / "aircraft").is_dir():
            raise OcpError("no JSBSim root folder with aircraft/: pass --root DIR or install jsbsim")
        known = aircraft_names(root)
        unknown = [n for n in args.only or [] if n not in known]
        if unknown:
            raise OcpError(
                f"no aircraft {', '.join(unknown)} in {root}/aircraft; allowed: {', '.join(known)}"
            )
        for path, what in ((args.json, "--json"), (args.markdown, "--markdown")):
            if path:
                check_writable(path, what)
    except OcpError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    names = args.only or known
    rows, code = [], 0
    with interrupts.recording((signal.SIGINT, signal.SIGTERM)):
        try:
            for i, name in enumerate(names, 1):
                print(f"[{i}/{len(names)}] {name}", file=sys.stderr, flush=True)
                try:
                    row = check_aircraft(name, root, jsbsim is not None)
                except Exception as exc:  # a defect in one aircraft's check: its row says which
                    if interrupts.is_interrupt(exc):
                        raise
                    row = {"aircraft": name, **{c: False for c in COLUMNS}, "reason": _first_line(exc)}
                interrupts.raise_if_interrupted()  # a Ctrl-C that a solver swallowed
                rows.append(row)
        except BaseException as exc:
            if not interrupts.is_interrupt(exc):
                raise
            print(f"interrupted: the table holds the {len(rows)} aircraft checked so far", file=sys.stderr)
            code = 130
        interrupts.clear()
        table = markdown(rows)
        try:
            with interrupts.deferred():  # a second signal waits until the files are whole
                print(table)
                if args.json:
                    atomic_write_text(
                        args.json, json.dumps(finite_json(rows), indent=1, allow_nan=False) + "\n"
                    )
                if args.markdown:
                    atomic_write_text(args.markdown, table + "\n")
        except KeyboardInterrupt:
            code = 130
    return code


if __name__ == "__main__":
    sys.exit(main())
