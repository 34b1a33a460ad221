"""The message of a failed trim: where it ended, which residuals are left and what to try."""

from __future__ import annotations

import math

import numpy as np

from ocp.core.units import quantity_text
from ocp.steady.problem import RESIDUAL_TOLERANCE

#: IPOPT statuses after which a retry nearby (or a guess) may help
NOT_CONVERGED = (
    "Maximum_Iterations_Exceeded", "Maximum_CpuTime_Exceeded", "Maximum_WallTime_Exceeded", "Restoration_Failed",
)  # fmt: skip


def failure_message(model, point, z, lbx, ubx, status: str, max_residual: float) -> str:
    """Why ``point`` (a failed trim ending at ``z``, SI, within bounds ``lbx``/``ubx``) is no trim and
    what to try: the controls at their limits, the residuals left, and the hint its case needs."""
    nx = len(model.states)
    at_limits = []
    for i, var in enumerate(model.controls):
        value, lo, hi = z[nx + i], lbx[nx + i], ubx[nx + i]
        if lo == hi:
            continue
        span = max(abs(hi - lo), var.nominal) if math.isfinite(hi - lo) else var.nominal
        if math.isfinite(hi) and value >= hi - 1e-6 * span:
            where = "past" if value > hi + 1e-6 * span else "at"
            at_limits.append(f"{var.name} {where} its upper limit {quantity_text(hi, var.unit)}")
        elif math.isfinite(lo) and value <= lo + 1e-6 * span:
            where = "past" if value < lo - 1e-6 * span else "at"
            at_limits.append(f"{var.name} {where} its lower limit {quantity_text(lo, var.unit)}")
    # a residual that is not finite is the worst of all and always named (NaN is above no tolerance)
    failed = [(n, v) for n, v in point.residuals.items() if not abs(v) <= RESIDUAL_TOLERANCE]
    failed.sort(key=lambda kv: (math.isfinite(kv[1]), -abs(kv[1]) if math.isfinite(kv[1]) else 0.0))
    free = int(np.sum(lbx != ubx))
    solver = "Newton" if point.method == "newton" else "IPOPT"
    parts = [f"cannot trim {model.label} at {point.condition.describe()} ({solver}: {status})"]
    if status == "Invalid_Starting_Point":
        parts[0] = f"cannot trim {model.label} at {point.condition.describe()}"
    if at_limits:
        parts.append("; ".join(at_limits))
    left = [f"{n} = {v:.3g}" for n, v in failed[:3]]
    not_finite = [n for n, v in failed if not math.isfinite(v)]
    if not_finite:
        parts.append("residuals not finite: " + ", ".join(not_finite))
    parts.append("residuals left: " + (", ".join(left) if left else "none above tolerance"))
    if status == "Invalid_Starting_Point":
        parts.append(
            "the equations overflow at the starting point: check the parameters and the condition "
            "(a unit slip?); IPOPT was not started"
        )
    elif free < len(point.residuals):
        parts.append(
            f"the condition leaves {free} unknowns free for {len(point.residuals)} conditions, so it trims only "
            "where they agree: free one (climb_angle='free', --climb-angle free) or fix fewer controls"
        )
    elif at_limits:
        parts.append("try enforce_limits=False (--ignore-limits) to see the unconstrained trim")
    elif status in NOT_CONVERGED:
        parts.append("the solver did not converge; try another speed or altitude nearby, or a guess")
    elif not_finite or status == "Invalid_Number_Detected":
        parts.append("the equations gave a number that is not finite: check the parameters and the condition")
    return "; ".join(parts)
