"""Receding-horizon re-planning of the Beaver's turn entry, warm-started, against cold solves.

The example: the Beaver flies the planned roll into a 30 deg banked turn (scenarios/
beaver_turn_entry.toml); every ``STEP`` seconds the nonlinear model is simulated with the planned
controls from where the aircraft really is, a gust disturbs it once (a roll-rate kick at the second
step), and the turn entry is planned again from the state reached with
``solution.replan(initial=state)``: same 8 s horizon (a shifted horizon), the controls at the start
fixed to the ones applied. Each re-plan is timed beside a cold solve of the same problem (a new NLP
from the automatic guess), interleaved; medians and ratios in one run.

Run: ``python benchmarks/bench_replan.py [--steps N]``; writes ``benchmarks/results/replan.json``.
Aim: a warm re-solve at most 0.2 of the cold solve, with at most 0.3 of its IPOPT iterations.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import tomllib

from ocp.maneuvers.from_dict import TOP_KEYS, maneuver_from_dict
from ocp.scenario.values import model_for, trim_kwargs
from ocp.simulation.integration import simulate
from ocp.steady.solver import trim

ROOT = Path(__file__).resolve().parents[1]
STEP = 0.5  # s between re-plans
GUST_P = math.radians(8.0)  # rad/s of roll rate added at the second step


def build():
    task = tomllib.loads((ROOT / "scenarios" / "beaver_turn_entry.toml").read_text())["task"][0]
    model = model_for(task)
    trims = {name: trim(model, **trim_kwargs(table, model, name)) for name, table in task["trims"].items()}
    table = {k: v for k, v in task.items() if k in TOP_KEYS}
    return model, table, trims


def fly(model, solution, state, duration):
    """The nonlinear model flown for ``duration`` s with the solution's control history."""
    t0 = solution.initial_time

    def controls(t):
        return {n: float(v) for n, v in solution.at(t0 + t).items() if n in model.control_names}

    sim = simulate(model, duration, state, controls, dt=0.05)
    end = sim.at(sim.time[-1])
    return {n: end[n] for n in model.state_names}, controls(duration)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=6)
    args = parser.parse_args(argv)
    model, table, trims = build()
    start = time.perf_counter()
    maneuver = maneuver_from_dict(model, table, trims)
    plan = maneuver.solve(resimulate=False)
    first_cold = time.perf_counter() - start
    state = {n: trims["cruise"].state[n] for n in model.state_names}
    rows = []
    for k in range(args.steps):
        state, applied = fly(model, plan, state, STEP)
        if k == 1:
            state["p"] += GUST_P
        initial = {**state, **applied}
        initial.pop("psi", None)  # heading and position stay free, as in the scenario
        for n in ("north", "east"):
            initial.pop(n, None)
        t = time.perf_counter()
        plan = plan.replan(initial=initial, resimulate=False, on_failure="return")
        warm = time.perf_counter() - t
        cold_problem = maneuver_from_dict(model, table, trims)
        cold_problem.phases[0].initial(**initial, controls=False)
        t = time.perf_counter()
        cold = cold_problem.solve(resimulate=False, on_failure="return")
        cold_time = time.perf_counter() - t
        rows.append(
            {
                "step": k + 1,
                "time_s": (k + 1) * STEP,
                "warm_s": warm,
                "warm_iterations": plan.iterations,
                "warm_success": plan.success,
                "cold_s": cold_time,
                "cold_iterations": cold.iterations,
                "cold_success": cold.success,
                "objective_difference": abs(plan.objective - cold.objective),
            }
        )
    print(
        f"\nBeaver turn entry re-planned every {STEP:g} s (gust of {math.degrees(GUST_P):g} deg/s roll rate at step 2)"
    )
    print(f"{'step':>4} {'warm':>9} {'iter':>5} {'cold':>9} {'iter':>5} {'ratio':>7} {'|dJ|':>9}  ok")
    for r in rows:
        print(f"{r['step']:>4} {r['warm_s'] * 1e3:>7.1f}ms {r['warm_iterations']:>5} {r['cold_s'] * 1e3:>7.1f}ms "
              f"{r['cold_iterations']:>5} {r['warm_s'] / r['cold_s']:>7.3f} {r['objective_difference']:>9.2e}  "
              f"{'yes' if r['warm_success'] and r['cold_success'] else 'NO'}")  # fmt: skip
    later = rows[1:] or rows  # the first re-plan builds the warm-start solver once
    summary = {
        "first_cold_solve_s": first_cold,
        "median_warm_s": statistics.median(r["warm_s"] for r in later),
        "median_cold_s": statistics.median(r["cold_s"] for r in later),
        "median_time_ratio": statistics.median(r["warm_s"] / r["cold_s"] for r in later),
        "median_iteration_ratio": statistics.median(
            r["warm_iterations"] / max(r["cold_iterations"], 1) for r in later
        ),
        "all_succeeded": all(r["warm_success"] and r["cold_success"] for r in rows),
        "largest_objective_difference": max(r["objective_difference"] for r in rows),
    }
    print(
        f"median re-plan {summary['median_warm_s'] * 1e3:.1f} ms against a cold solve of "
        f"{summary['median_cold_s'] * 1e3:.1f} ms (ratio {summary['median_time_ratio']:.3f}, aim <= 0.2); "
        f"iterations ratio {summary['median_iteration_ratio']:.3f} (aim <= 0.3); the first re-plan, which "
        f"builds the warm-start solver, took {rows[0]['warm_s'] * 1e3:.0f} ms"
    )
    out = ROOT / "benchmarks" / "results" / "replan.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(
        json.dumps({"rows": rows, "summary": summary, "step_s": STEP, "gust_p_rad_s": GUST_P}, indent=1)
    )
    print(f"wrote {out}")
    return 0 if summary["all_succeeded"] else 1


if __name__ == "__main__":
    np.set_printoptions(precision=4)
    sys.exit(main())
