"""The judgement of a trim's answer: its steady residuals evaluated with CasADi, its outputs, its
limits and envelope, and the TrimPoint (raised as TrimError when the answer is not a trim)."""

from __future__ import annotations

import math

import numpy as np

from ocp.core.cache import cached
from ocp.core.errors import TrimError
from ocp.core.fastcall import BufferedFunction
from ocp.core.model import Model
from ocp.steady.failure import failure_message
from ocp.steady.problem import RESIDUAL_TOLERANCE
from ocp.steady.result import TrimPoint

SOLVED = ("Solve_Succeeded", "Newton_Converged")


def judged_point(
    model,
    prepared,
    z,
    stats,
    elapsed,
    method,
    compiled=None,
    residual_values=None,
    y_values=None,
    outside=None,
) -> TrimPoint:
    """The TrimPoint of the answer ``z`` (SI) to the condition ``prepared`` (a
    :class:`ocp.steady.solver.Prepared`: its condition, NLP, parameters and bounds), judged: its
    steady residuals evaluated with CasADi, its outputs too (or with ``compiled`` = (kind,
    CompiledTrim), the same expressions compiled and checked against CasADi when built).
    ``outside``: the point's envelope violations when the caller found them for a block of points."""
    cond, problem, p, pars = prepared.cond, prepared.problem, prepared.p, prepared.pars
    lbx, ubx = prepared.lbx, prepared.ubx
    nx, nu = problem.nx, problem.nu
    x, u, aux = z[:nx], z[nx : nx + nu], z[nx + nu :]
    if residual_values is None:  # else evaluated by the caller with the same function, batched
        with np.errstate(all="ignore"):
            residual_values = buffered(problem, "residuals", problem.residual_function)(
                z / problem.scale, pars
            )
            residual_values = residual_values[0].copy()
    residual_list = residual_values.tolist()
    residuals = dict(zip(problem.constraint_names, residual_list, strict=True))
    if residual_list:  # NaN when any residual is not finite
        finite_residuals = all(map(math.isfinite, residual_list))
        max_residual = max(map(abs, residual_list)) if finite_residuals else math.nan
    else:
        max_residual = 0.0
    status = stats.get("return_status", "unknown")
    if y_values is None and compiled is not None:
        y_values = compiled[1].outputs(x, u, p)
    elif y_values is None:
        y_values = buffered(model, "trim_outputs", model.output_function)(x, u, p)[0].copy()
    y = model.outputs.to_dict(y_values)
    y["turn_rate"] = float(aux[0])
    units = trim_units(model)
    finite = all(map(math.isfinite, z.tolist()))
    success = status in SOLVED and finite and max_residual <= RESIDUAL_TOLERANCE
    singular = model.singularity(x.reshape(-1, 1)) if finite else None
    point = TrimPoint(
        model=model.label, condition=cond, success=success, status=status,
        iterations=int(stats.get("iter_count", -1)), solve_time_s=elapsed,
        state=model.states.to_dict(x), controls=model.controls.to_dict(u),
        parameters=model.parameters.to_dict(p), outputs=y, residuals=residuals, max_residual=max_residual,
        outside_envelope=(outside if outside is not None else model.envelope_violations(x, u, p, y_values))
        if finite else [], units=units,
        method=method, _model=model,
    )  # fmt: skip
    if singular is not None:
        point.success = False
        theta = math.degrees(point.state["theta"])
        point.message = (
            f"cannot trim {model.label} at {cond.describe()}: its pitch attitude theta = {theta:.4g} deg is "
            "within 1 deg of +/-90 deg, the singularity of the Euler angles trims are solved in; no trim is "
            "reported there (a maneuver through it can use the quaternion layout)"
        )
        raise TrimError(point.message, point)
    if success and not upright(model, x):
        point.success = False
        bank = math.degrees(point.state["phi"])
        n = point.outputs.get("load_factor")
        point.message = (
            f"cannot trim {model.label} at {cond.describe()}: the steady state found is inverted flight "
            f"(bank {bank:.4g} deg" + (f", load factor {n:.3g}" if n is not None else "") + "), which the "
            "condition does not ask for (a given bank lies within +/-90 deg); no upright trim was found"
        )
        raise TrimError(point.message, point)
    if not success:
        point.message = failure_message(model, point, z, lbx, ubx, status, max_residual)
        raise TrimError(point.message, point)
    return point


def upright(model: Model, x: np.ndarray) -> np.ndarray | bool:
    """Whether the bank of each state (a column of ``x``, or one vector) lies within +/-90 deg: a
    trim condition never asks for inverted flight (True for a model without ``phi``)."""
    if "phi" not in model.state_names:
        return True
    phi = np.asarray(x)[model.states.index("phi")]
    with np.errstate(invalid="ignore"):
        return np.abs(phi) <= math.pi / 2


def trim_units(model: Model) -> dict[str, str]:
    """The SI unit of every named value of a trim: the model's, and its turn rate's (rad/s; a
    TrimPoint's outputs carry the turn rate)."""
    return {**model.units, "turn_rate": "rad/s"}


def buffered(owner, key: str, function):
    return cached(owner, ("buffered", key), lambda: BufferedFunction(function), per_thread=True)
