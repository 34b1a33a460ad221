"""Dymos' own minimum-time-climb example, set up as its test ``test_ex_min_time_climb.py`` does
(Radau, 15 segments of order 3), with OpenMDAO's ScipyOptimizeDriver running SLSQP.

Uses the installed ``dymos`` package's ``MinTimeClimbODE``; nothing of Dymos is copied here. Needs
the optional packages ``dymos`` and ``openmdao`` (``pip install dymos openmdao``).

The driver differs from the test's (pyOptSparse, which is not installed here); everything else is
the test's phase: the same state, control and parameter options, scaling, boundary and path
constraints, objective and initial guess. ``free_control=True`` changes the control's discretization
to ours, for a like-for-like check: the control may jump between segments (no value or rate
continuity) and is bounded at its nodes only (no ``alpha`` path constraint, which also bounds the
control extrapolated to each segment's end).
"""

from __future__ import annotations

import contextlib
import io
import os
import tempfile
import time
from dataclasses import dataclass

import numpy as np


@dataclass
class DymosRun:
    final_time: float  # s
    final_mach: float
    success: bool
    iterations: int  # SLSQP iterations
    seconds: float  # wall time of set-up, coloring and optimization
    optimizer_seconds: float  # wall time of run_problem alone (includes total-derivative coloring)


def build_problem(
    num_segments: int = 15, order: int = 3, maxiter: int = 500, tol: float = 1e-6, free_control: bool = False
):
    """The OpenMDAO Problem of the test's Radau case, set up and with the test's initial guess."""
    import dymos as dm
    import openmdao.api as om
    from dymos.examples.min_time_climb.min_time_climb_ode import MinTimeClimbODE

    p = om.Problem(model=om.Group(), reports=False)
    p.driver = om.ScipyOptimizeDriver(optimizer="SLSQP", maxiter=maxiter, tol=tol, disp=False)
    p.driver.declare_coloring()

    phase = dm.Phase(
        ode_class=MinTimeClimbODE, transcription=dm.Radau(num_segments=num_segments, order=order)
    )
    traj = dm.Trajectory()
    traj.add_phase("phase0", phase)
    p.model.add_subsystem("traj", traj)

    phase.set_time_options(fix_initial=True, duration_bounds=(50, 400), duration_ref=100.0)
    phase.add_state("r", fix_initial=True, lower=0, upper=1.0e6, ref=1.0e3, defect_ref=1.0e3, units="m",
                    rate_source="flight_dynamics.r_dot")  # fmt: skip
    phase.add_state("h", fix_initial=True, lower=0, upper=20000.0, ref=20_000, defect_ref=20_000, units="m",
                    rate_source="flight_dynamics.h_dot", targets=["h"])  # fmt: skip
    phase.add_state("v", fix_initial=True, lower=10.0, ref=1.0e2, defect_ref=1.0e2, units="m/s",
                    rate_source="flight_dynamics.v_dot", targets=["v"])  # fmt: skip
    phase.add_state("gam", fix_initial=True, lower=-1.5, upper=1.5, ref=1.0, defect_ref=1.0, units="rad",
                    rate_source="flight_dynamics.gam_dot", targets=["gam"])  # fmt: skip
    phase.add_state("m", fix_initial=True, lower=10.0, upper=1.0e5, ref=10_000, defect_ref=10_000, units="kg",
                    rate_source="prop.m_dot", targets=["m"])  # fmt: skip
    phase.add_control("alpha", units="deg", lower=-8.0, upper=8.0, scaler=1.0, continuity=not free_control,
                      rate_continuity=not free_control, rate_continuity_scaler=100.0, rate2_continuity=False,
                      targets=["alpha"])  # fmt: skip
    phase.add_parameter("S", val=49.2386, units="m**2", opt=False, targets=["S"])
    phase.add_parameter("Isp", val=1600.0, units="s", opt=False, targets=["Isp"])
    phase.add_parameter("throttle", val=1.0, opt=False, targets=["throttle"])

    phase.add_boundary_constraint("h", loc="final", equals=20000, scaler=1.0e-3)
    phase.add_boundary_constraint("aero.mach", loc="final", equals=1.0)
    phase.add_boundary_constraint("gam", loc="final", equals=0.0)
    phase.add_path_constraint(name="h", lower=100.0, upper=20000, ref=20000)
    phase.add_path_constraint(name="aero.mach", lower=0.1, upper=1.8)
    if not free_control:
        phase.add_path_constraint(name="alpha", lower=-8, upper=8)
    phase.add_path_constraint(name="time", lower=0, upper=400)
    phase.add_path_constraint(name="time_phase", lower=0, upper=400)
    phase.add_objective("time", loc="final", ref=1.0)
    phase.add_timeseries_output(
        ["aero.*", "prop.thrust", "prop.m_dot"], units={"aero.f_lift": "lbf", "prop.thrust": "lbf"}
    )

    p.model.linear_solver = om.DirectSolver()
    p.setup()

    phase.set_time_val(initial=0.0, duration=350.0)
    phase.set_state_val("r", [0.0, 111319.54])
    phase.set_state_val("h", [100.0, 20000.0])
    phase.set_state_val("v", [135.964, 283.159])
    phase.set_state_val("gam", [0.0, 0.0])
    phase.set_state_val("m", [19030.468, 16841.431])
    phase.set_control_val("alpha", [0.0, 0.0])
    return p


def solve(num_segments: int = 15, order: int = 3, tol: float = 1e-6, free_control: bool = False) -> DymosRun:
    """Build and optimize once, in a scratch directory (OpenMDAO writes its coloring files there)."""
    import dymos as dm

    previous = os.getcwd()
    with tempfile.TemporaryDirectory() as scratch:
        os.chdir(scratch)
        try:
            start = time.perf_counter()
            with contextlib.redirect_stdout(io.StringIO()):
                p = build_problem(num_segments, order, tol=tol, free_control=free_control)
                run_start = time.perf_counter()
                result = dm.run_problem(p, run_driver=True, simulate=False, make_plots=False)
            end = time.perf_counter()
            run = DymosRun(
                final_time=float(p.get_val("traj.phase0.timeseries.time")[-1, 0]),
                final_mach=float(p.get_val("traj.phase0.timeseries.mach")[-1, 0]),
                success=bool(result.success),
                iterations=int(result.iter_count),
                seconds=end - start,
                optimizer_seconds=end - run_start,
            )
            p.cleanup()
        finally:
            os.chdir(previous)
    return run


#: (our output or state-rate name, Dymos ODE variable, its unit, sign): every stage of the ODE
COMPONENTS = (
    ("temperature", "atmos.temp", "degK", 1.0),
    ("density", "atmos.rho", "kg/m**3", 1.0),
    ("speed_of_sound", "atmos.sos", "m/s", 1.0),
    ("mach", "aero.mach", None, 1.0),
    ("CLalpha", "aero.CLa", None, 1.0),
    ("CD0", "aero.CD0", None, 1.0),
    ("kappa", "aero.kappa", None, 1.0),
    ("dynamic_pressure", "aero.q", "Pa", 1.0),
    ("lift", "aero.f_lift", "N", 1.0),
    ("drag", "aero.f_drag", "N", 1.0),
    ("max_thrust", "prop.max_thrust", "N", 1.0),
    ("fuel_flow", "prop.m_dot", "kg/s", -1.0),
    ("d(V)/dt", "flight_dynamics.v_dot", "m/s**2", 1.0),
    ("d(gamma)/dt", "flight_dynamics.gam_dot", "rad/s", 1.0),
    ("d(h)/dt", "flight_dynamics.h_dot", "m/s", 1.0),
    ("d(range)/dt", "flight_dynamics.r_dot", "m/s", 1.0),
)


def compare_models(points: int = 5000, seed: int = 0) -> list[tuple[str, float, float]]:
    """Dymos' ``MinTimeClimbODE`` (an OpenMDAO Problem of the ODE alone) against our ``f4_climb``
    at the same random states and controls over the climb's envelope (altitude 0-21 km, V 20-560 m/s,
    alpha +-8 deg; the first points on the atmosphere and thrust table breakpoints). Returns
    (component, max |ours - Dymos|, that divided by max |Dymos|) per stage of the ODE."""
    import openmdao.api as om
    from dymos.examples.min_time_climb.min_time_climb_ode import MinTimeClimbODE

    import ocp

    rng = np.random.default_rng(seed)
    h = rng.uniform(0.0, 21000.0, points)
    knots = np.concatenate((np.arange(0.0, 70001.0, 1000.0), [5e3, 15e3, 25e3])) * 0.3048
    h[: knots.size] = knots
    inputs = {
        "h": (h, "m"),
        "v": (rng.uniform(20.0, 560.0, points), "m/s"),
        "gam": (rng.uniform(-1.2, 1.2, points), "rad"),
        "m": (rng.uniform(15000.0, 20000.0, points), "kg"),
        "alpha": (np.radians(rng.uniform(-8.0, 8.0, points)), "rad"),
    }
    parameters = {"S": 49.2386, "Isp": 1600.0, "throttle": 1.0}

    p = om.Problem(reports=False)
    p.model.add_subsystem("ode", MinTimeClimbODE(num_nodes=points), promotes=["*"])
    for name, (_, unit) in inputs.items():
        p.model.set_input_defaults(name, val=np.ones(points), units=unit)
    p.setup()
    for name, (value, unit) in inputs.items():
        p.set_val(name, value, units=unit)
    for name, value in parameters.items():
        p.set_val(name, value)
    p.run_model()

    model = ocp.load_model("f4_climb")
    ours = {"V": inputs["v"][0], "gamma": inputs["gam"][0], "h": h, "range": np.zeros(points),
            "mass": inputs["m"][0]}  # fmt: skip
    x = np.vstack([ours[n] for n in model.state_names])
    u = inputs["alpha"][0][None, :]
    prm = np.tile(model.parameter_array(parameters)[:, None], (1, points))
    xdot = np.asarray(model.dynamics.map(points)(x, u, prm))
    y = np.asarray(model.output_function.map(points)(x, u, prm))

    rows = []
    for name, dymos_name, unit, sign in COMPONENTS:
        theirs = sign * np.ravel(p.get_val(dymos_name, units=unit))
        if name.startswith("d("):
            mine = xdot[model.state_names.index(name[2:-4])]
        else:
            mine = y[model.output_names.index(name)]
        diff = float(np.max(np.abs(mine - theirs)))
        rows.append((name, diff, diff / float(np.max(np.abs(theirs)))))
    return rows


if __name__ == "__main__":
    for row in compare_models():
        print(*row)
    print(solve())
