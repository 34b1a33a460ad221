"""The data envelope of a model: where its aerodynamic and engine data are valid.

Every state, control and output may declare a valid range (``Variable.valid_lower`` /
``valid_upper``); a control's range is also limited by its travel (``lower``/``upper``), so a
result obtained with limits ignored is flagged where a surface goes past its stop.
``envelope_excess`` is the symbolic scaled distance outside it (an output of every model, 0 inside);
``envelope_violations`` lists what lies outside at a numeric point, ``trajectory_violations`` along
a trajectory (the worst excursion of each variable).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ocp.core.variables import Variable

ENVELOPE_EXCESS = Variable(
    "envelope_excess", "-", "distance outside the model's data envelope (0 inside), in nominal scales"
)

#: relative slack on a range before a value counts as outside it: IPOPT relaxes bounds by about 1e-8
#: of the scaled variable, so a solution at a control's stop may lie that far past it
SLACK = 1e-7


@dataclass(frozen=True)
class EnvelopeViolation:
    """One state, control or output outside the range where the model's data is valid (SI)."""

    name: str
    kind: str  # "state", "control" or "output"
    value: float
    unit: str
    lower: float
    upper: float
    time: float | None = None  # s, where a trajectory's worst excursion lies (None for a point)

    @property
    def message(self) -> str:
        where = f" at t = {self.time:.4g} s" if self.time is not None else ""
        if not math.isfinite(self.value):
            return f"{self.name} is not finite ({self.value}){where}"
        unit = "" if self.unit in ("", "-") else f" {self.unit}"  # a dimensionless value has none
        return (
            f"{self.name} = {self.value:.6g}{unit}{where} outside the model's valid range "
            f"[{self.lower:g}, {self.upper:g}]{unit}"
        )

    def __str__(self) -> str:
        return self.message

    def to_dict(self) -> dict:
        """JSON form: name, kind, value, unit, range [lower, upper] (null for an open end), time."""
        out = {
            "name": self.name,
            "kind": self.kind,
            "value": _finite_or_none(self.value),
            "unit": self.unit,
            "range": [_finite_or_none(self.lower), _finite_or_none(self.upper)],
        }
        if self.time is not None:
            out["time"] = self.time
        return out


def _finite_or_none(value: float) -> float | None:
    return value if math.isfinite(value) else None


def valid_range(var: Variable, kind: str) -> tuple[float, float]:
    """The range a variable's data is valid for; a control's travel limits it too."""
    lo, hi = var.valid_lower, var.valid_upper
    if kind == "control":
        lo, hi = max(lo, var.lower), min(hi, var.upper)
    return lo, hi


def outside(value, var: Variable, kind: str = "state"):
    """Scaled distance of a symbolic value outside the variable's valid range (0 inside)."""
    scale = max(abs(var.nominal), 1e-12)
    lo, hi = valid_range(var, kind)
    out = 0
    if math.isfinite(lo):
        out = out + ca.fmax(0, lo - value) / scale
    if math.isfinite(hi):
        out = out + ca.fmax(0, value - hi) / scale
    return out


def envelope_excess(model, x, u, outputs: dict):
    """Symbolic scaled distance of states ``x``, controls ``u`` and ``outputs`` outside the envelope."""
    excess = 0
    for kind, schema, values in (("state", model.states, x), ("control", model.controls, u)):
        for i, var in enumerate(schema):
            excess = excess + outside(values[i], var, kind)
    for var in model.model_outputs:
        excess = excess + outside(outputs[var.name], var, "output")
    return excess


def _schemas(model):
    return (("state", model.states), ("control", model.controls), ("output", model.model_outputs))


def _is_outside(value: float, lo: float, hi: float, var: Variable) -> bool:
    slack = SLACK * max(
        abs(var.nominal), abs(lo) if math.isfinite(lo) else 0, abs(hi) if math.isfinite(hi) else 0
    )
    return bool(value < lo - slack or value > hi + slack)


def _ranges(model):
    """Per model (cached): the variables of states, controls and outputs in order, with their kind,
    lower and upper valid bounds and slack as arrays."""
    from ocp.core.cache import cached

    def build():
        entries = [(kind, var) for kind, schema in _schemas(model) for var in schema]
        lo = np.array([valid_range(v, k)[0] for k, v in entries])
        hi = np.array([valid_range(v, k)[1] for k, v in entries])
        size = np.maximum(
            np.abs(np.nan_to_num(lo, posinf=0, neginf=0)), np.abs(np.nan_to_num(hi, posinf=0, neginf=0))
        )
        slack = SLACK * np.maximum(size, [abs(v.nominal) for _, v in entries])
        return entries, lo, hi, slack, lo - slack, hi + slack, len(model.model_outputs)

    return cached(model, "envelope_ranges", build)


def inside_envelope(model, XU: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Per column of states and controls ``XU`` and outputs ``Y`` (one point each): whether every
    value is finite and inside its valid range (with the slack :func:`envelope_violations` allows)."""
    _, _, _, _, lower, upper, n_outputs = _ranges(model)
    values = np.vstack([np.asarray(XU, dtype=float), np.asarray(Y, dtype=float)[:n_outputs]])
    with np.errstate(invalid="ignore"):
        return np.all(np.isfinite(values) & (values >= lower[:, None]) & (values <= upper[:, None]), axis=0)


def envelope_violations(
    model, x: np.ndarray, u: np.ndarray, p: np.ndarray, y: np.ndarray | None = None
) -> list[EnvelopeViolation]:
    """Every state, control or output of ``model`` outside its valid range at the numeric point
    (x, u, p); empty inside the envelope. Non-finite values count as outside."""
    if y is None:
        y = model.output_function(x, u, p)
    xu = np.concatenate([np.asarray(x, dtype=float).reshape(-1), np.asarray(u, dtype=float).reshape(-1)])
    y = np.asarray(y, dtype=float).reshape(-1)
    if inside_envelope(model, xu[:, None], y[:, None])[0]:
        return []
    entries, lo, hi, _, lower, upper, n_outputs = _ranges(model)
    values = np.concatenate([xu, y[:n_outputs]])
    bad = ~(np.isfinite(values) & (values >= lower) & (values <= upper))
    return [
        EnvelopeViolation(
            entries[i][1].name, entries[i][0], float(values[i]), entries[i][1].unit, lo[i], hi[i]
        )
        for i in np.flatnonzero(bad)
    ]


def trajectory_violations(model, time: np.ndarray, series: dict[str, np.ndarray]) -> list[EnvelopeViolation]:
    """The worst excursion outside its valid range of each state, control and output in
    ``series`` (``{name: values at time}``); names missing from ``series`` are not checked."""
    found = []
    for kind, schema in _schemas(model):
        for var in schema:
            if var.name not in series:
                continue
            values = np.asarray(series[var.name], dtype=float).reshape(-1)
            lo, hi = valid_range(var, kind)
            if not (math.isfinite(lo) or math.isfinite(hi)) and np.all(np.isfinite(values)):
                continue
            excess = np.where(np.isfinite(values), np.maximum(lo - values, values - hi), np.inf)
            k = int(np.argmax(excess))
            if not math.isfinite(values[k]) or _is_outside(values[k], lo, hi, var):
                t = float(np.asarray(time).reshape(-1)[k]) if len(time) == len(values) else None
                found.append(EnvelopeViolation(var.name, kind, float(values[k]), var.unit, lo, hi, t))
    return found
