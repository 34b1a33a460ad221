"""The trim condition, declared once.

Every field of :class:`TrimCondition` carries its unit, its help text and how it is spelled where a
user types it: the keyword of :func:`ocp.trim`, the TOML key of a scenario's trim, sweep and
linearize tasks and of a maneuver's named trims, the JSON key of ``TrimPoint.to_dict()["condition"]``
(all the field name) and the CLI flag (``--`` and the name with hyphens, unless the field says
otherwise). :func:`make_condition`, ``to_dict``, the failure description, sweeps, scenarios and the
CLI flags all read these declarations (:data:`CONDITION_FIELDS`); none repeats the list.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

import casadi as ca
import numpy as np

from ocp.core.errors import InputError, UnknownNameError, shorten
from ocp.core.limits import LOAD_FACTOR_MAX, PLAUSIBLE_FACTOR, RATE_MAX, SPEED_MAX
from ocp.core.model import Model
from ocp.core.numbers import as_real
from ocp.core.units import limits_text, quantity_text
from ocp.physics.atmosphere import ALTITUDE_MAX, ALTITUDE_MIN

ROLL_AXES = ("stability", "body")
_QUARTER = math.pi / 2


def _number(
    unit: str,
    help: str,
    default: float | None = None,
    words: tuple[str, ...] = (),
    limits: tuple[float, float] = (-math.inf, math.inf),
    open_ends: tuple[bool, bool] = (False, False),
) -> Any:
    """A numeric condition; ``limits`` is the range a value given must lie in (SI), each end
    included unless ``open_ends`` excludes it. The range is the only rule on one value: a sweep
    checks each grid value by it alone (:func:`checked_number`), the generated trim's status by it
    (:func:`ocp.steady.symbolic_trim`)."""
    meta = {"kind": "number", "unit": unit, "help": help, "words": words, "limits": limits, "open": open_ends}
    return field(default=default, metadata=meta)


@dataclass(frozen=True)
class TrimCondition:
    """A steady flight condition (SI units, rad). ``None`` means "not given"."""

    speed: float = _number(
        "m/s",
        "true airspeed, m/s or with a unit (250kt, 502ft/s)",
        limits=(0.0, SPEED_MAX),
        open_ends=(True, False),
    )
    altitude: float = _number(
        "m", "altitude, m or with a unit (2000ft)", 0.0, limits=(ALTITUDE_MIN, ALTITUDE_MAX)
    )
    climb_angle: float | str = _number(
        "rad",
        "flight-path angle, rad (3deg), or 'free' (the model's climb control held)",
        0.0,
        ("free",),
        limits=(-_QUARTER, _QUARTER),
        open_ends=(True, True),
    )
    turn_rate: float | None = _number(
        "rad/s", "coordinated turn rate, rad/s (3deg/s), + right", limits=(-RATE_MAX, RATE_MAX)
    )
    bank: float | None = _number(
        "rad", "coordinated turn at this bank angle, rad (30deg)", limits=(-_QUARTER, _QUARTER)
    )
    load_factor: float | None = _number(
        "-", "coordinated turn at this load factor", limits=(1.0, LOAD_FACTOR_MAX)
    )
    pull_up_rate: float | None = _number(
        "rad/s", "steady pull-up pitch rate, rad/s", limits=(-RATE_MAX, RATE_MAX)
    )
    roll_rate: float | None = _number("rad/s", "steady roll rate, rad/s", limits=(-RATE_MAX, RATE_MAX))
    roll_axis: str = field(
        default="stability",
        metadata={"kind": "choice", "choices": ROLL_AXES, "help": "axis of a steady roll"},
    )
    sideslip: float | None = _number("rad", "sideslip angle, rad (5deg)", limits=(-_QUARTER, _QUARTER))
    heading: float = _number("rad", "heading, rad (90deg)", 0.0, limits=(-2 * math.pi, 2 * math.pi))
    fix: tuple = field(
        default=(),
        metadata={
            "kind": "controls",
            "flag": "--fix",
            "metavar": "CONTROL=VALUE",
            "help": "hold controls fixed",
        },
    )  # ((control, value), ...)
    parameters: tuple = field(
        default=(),
        metadata={
            "kind": "parameters",
            "flag": "--set",
            "metavar": "PARAM=VALUE",
            "help": "model parameters",
        },
    )  # ((parameter, value), ...)
    enforce_limits: bool = field(
        default=True,
        metadata={
            "kind": "bool",
            "flag": "--ignore-limits",
            "negated": True,
            "help": "trim without control limits (textbook trims)",
        },
    )

    def to_dict(self) -> dict:
        """JSON-ready: the numbers given, the roll axis of a roll, fixed controls, parameters, limits."""
        out: dict = {}
        for f in CONDITION_FIELDS:
            value = getattr(self, f.name)
            if (f.metadata["kind"] == "number" and value is not None) or (
                f.metadata["kind"] == "choice" and self.roll_rate is not None
            ):
                out[f.name] = value
            elif f.metadata["kind"] in ("controls", "parameters"):
                out[f.name] = dict(value)
            elif f.metadata["kind"] == "bool":
                out[f.name] = value
        return out

    @property
    def kind(self) -> str:
        if self.roll_rate is not None:
            return "steady roll"
        if self.pull_up_rate is not None:
            return "pull-up"
        if self.turn_rate or self.bank or self.load_factor:
            return "turn"
        return "straight"

    def describe(self) -> str:
        """One line for messages: the numbers given, angles in degrees."""
        parts = []
        for f in NUMBER_FIELDS:
            value = getattr(self, f.name)
            if value is None or (f.name == "heading" and value == 0.0):
                continue
            if isinstance(value, str):
                parts.append(f"{f.name} {value}")
                continue
            if f.name == "climb_angle" and value == 0.0:
                continue
            unit = f.metadata["unit"]
            if unit.startswith("rad"):
                parts.append(f"{f.name} = {math.degrees(value):.4g} {unit.replace('rad', 'deg')}")
            else:
                parts.append(f"{f.name} = {value:g}" + ("" if unit == "-" else f" {unit}"))
        return ", ".join(parts)


CONDITION_FIELDS = fields(TrimCondition)
NUMBER_FIELDS = tuple(f for f in CONDITION_FIELDS if f.metadata["kind"] == "number")
_NUMBER_FIELD = {f.name: f for f in NUMBER_FIELDS}
#: condition name -> SI unit of every numeric condition (the names a sweep grid may vary)
CONDITION_UNITS: dict[str, str] = {f.name: f.metadata["unit"] for f in NUMBER_FIELDS}
#: every keyword of ocp.trim's condition (TOML keys, JSON keys)
CONDITION_NAMES: tuple[str, ...] = tuple(f.name for f in CONDITION_FIELDS)


def cli_flag(f) -> str:
    """The command-line flag of a condition field."""
    return f.metadata.get("flag", "--" + f.name.replace("_", "-"))


def parameters_section(indent: str = "    ") -> str:
    """The numpydoc ``Parameters`` entries of the condition's keywords (for docstrings)."""
    lines = []
    for f in CONDITION_FIELDS:
        kind = f.metadata["kind"]
        if kind == "number":
            words = "".join(f" or '{w}'" for w in f.metadata["words"])
            default = "" if f.default is None else f", default {f.default:g}"
            lines.append(f"{indent}{f.name} : float{words}, {f.metadata['unit']}{default}")
        elif kind == "choice":
            lines.append(f"{indent}{f.name} : {{{', '.join(map(repr, f.metadata['choices']))}}}")
        elif kind == "bool":
            lines.append(f"{indent}{f.name} : bool, default {f.default}")
        else:
            lines.append(f"{indent}{f.name} : dict of name to value (SI)")
        lines.append(f"{indent}    {f.metadata['help']}")
    return "\n".join(lines)


def check_trimmable(model: Model) -> None:
    """Trim needs the wind-axis state layout. A rigid-body aircraft loaded in another layout is told
    to load it with ``layout='wind'``; a model with its own layout (a point mass) cannot be trimmed."""
    if model.layout == "wind":
        return
    from ocp.physics.aircraft import RigidBodyAircraft

    if isinstance(model, RigidBodyAircraft):
        raise InputError(
            f"trim works in the wind-axis layout; load model '{model.name}' with layout='wind' "
            f"(got '{model.layout}'), and convert the trim with TrimPoint.in_layout('{model.layout}')"
        )
    raise InputError(
        f"model '{model.name}' ({model.layout} layout, states {', '.join(model.state_names)}) cannot be "
        "trimmed: trim, sweeps and linearization need a rigid-body aircraft in the wind-axis layout "
        "(V, alpha, beta, p, q, r, phi, theta, psi, ...); simulate it (ocp simulate) or plan its "
        "maneuvers (ocp solve, e.g. scenarios/min_time_climb.toml)"
    )


def make_condition(model: Model, **values) -> TrimCondition:
    """Check a condition's values (the keywords of :func:`ocp.trim`, SI) and return it."""
    check_trimmable(model)
    unknown = sorted(set(values) - set(CONDITION_NAMES))
    if unknown:
        raise UnknownNameError("trim option", unknown[0], ["guess", *CONDITION_NAMES])
    out: dict[str, Any] = {}
    for f in CONDITION_FIELDS:
        value = values.get(f.name, f.default)
        kind = f.metadata["kind"]
        if kind == "number":
            out[f.name] = _checked(f, value)
        elif kind == "choice":
            if value not in f.metadata["choices"]:
                raise UnknownNameError(f.name.replace("_", " "), str(value), list(f.metadata["choices"]))
            out[f.name] = value
        elif kind == "bool":
            if not isinstance(value, bool):
                raise InputError(f"trim: {f.name} must be true or false, got {value!r}")
            out[f.name] = value
        else:
            out[f.name] = _checked_table(model, f, value)
    _check_fixed_controls(model, dict(out["fix"]), out["enforce_limits"])
    if out["speed"] is None:
        raise InputError("trim: give a speed (m/s)")
    given = [n for n in ("turn_rate", "bank", "load_factor") if out[n] is not None]
    if len(given) > 1:
        raise InputError(f"trim: give one of turn_rate, bank, load_factor, not {' and '.join(given)}")
    if out["roll_rate"] is not None and any(
        out[n] is not None for n in ("turn_rate", "load_factor", "pull_up_rate")
    ):
        raise InputError("trim: a steady roll cannot be combined with a turn or pull-up")
    if out["roll_rate"] is None and out["roll_axis"] != "stability":
        raise InputError(
            f"trim: roll_axis = '{out['roll_axis']}' is the axis of a steady roll; give its roll_rate too"
        )
    return TrimCondition(**out)


def replaced(cond: TrimCondition, values: Mapping[str, Any]) -> TrimCondition:
    """``cond`` with ``values`` in place of its own, for values :func:`make_condition` has checked
    (a sweep's): a copy without the dataclass's ``__init__``, a microsecond instead of five."""
    out = object.__new__(TrimCondition)
    state = out.__dict__
    state.update(cond.__dict__)
    state.update(values)
    return out


def checked_number(name: str, value):
    """``value`` of the numeric condition ``name`` as :func:`make_condition` accepts it (a float,
    None, or one of the field's words); InputError when outside the field's range. A value's range
    is the only rule that looks at it alone: the others look at which conditions are given."""
    return _checked(_NUMBER_FIELD[name], value)


def check_numbers(name: str, values: list[float]) -> None:
    """InputError for the first of ``values`` (finite floats) outside the range of condition
    ``name``, as :func:`checked_number` words it; all at once while none is."""
    if not np.all(inside_range(name, np.asarray(values, dtype=float))):
        for value in values:
            checked_number(name, value)


def inside_range(name: str, value):
    """Whether a numeric ``value`` lies in the range of condition ``name`` (False for NaN); works on
    NumPy arrays (per entry) and CasADi expressions (a 0/1 expression) too."""
    f = _NUMBER_FIELD[name]
    (lo, hi), (open_lo, open_hi) = f.metadata["limits"], f.metadata["open"]
    above = value > lo if open_lo else value >= lo
    below = value < hi if open_hi else value <= hi
    if isinstance(above, bool | np.bool_):
        return bool(above and below)
    if isinstance(above, np.ndarray):
        return above & below
    return ca.logic_and(above, below)


def _checked(f, value):
    if value is None or (isinstance(value, str) and value in f.metadata["words"]):
        return value
    number = as_real(value)
    if number is None or not math.isfinite(number):
        words = "".join(f" or '{w}'" for w in f.metadata["words"])
        raise InputError(
            f"trim: {f.name} must be a finite number ({f.metadata['unit']}){words}, got {shorten(repr(value))}"
        )
    value = number
    if not inside_range(f.name, value):
        raise InputError(_range_message(f, value))
    return value


def _range_message(f, value: float) -> str:
    """ "trim: speed = 0 m/s is outside the allowed range 0 to 343 m/s (0 itself excluded)", with
    angles also in degrees and a hint where the number was meant in degrees."""
    (lo, hi), (open_lo, open_hi), unit = f.metadata["limits"], f.metadata["open"], f.metadata["unit"]
    angle = unit.startswith("rad")
    shown_unit, scale = (unit.replace("rad", "deg"), math.degrees(1.0)) if angle else (unit, 1.0)

    def with_unit(number: float, name: str) -> str:
        return f"{number:g}" if name == "-" else f"{number:g} {name}"

    shown = with_unit(value, unit)
    if angle and abs(value) < 1e300:
        shown += f" ({with_unit(value * scale, shown_unit)})"
    allowed = f"{lo * scale:g} to {with_unit(hi * scale, shown_unit)}"
    excluded = [f"{end * scale:g}" for end, out in ((lo, open_lo), (hi, open_hi)) if out]
    if len(excluded) == 2:
        allowed += " (the ends excluded)"
    elif excluded:
        allowed += f" ({excluded[0]} itself excluded)"
    if f.name == "altitude":
        allowed += " (the ISA 1976 atmosphere model)"
    message = f"trim: {f.name} = {shown} is outside the allowed range {allowed}"
    # a bare number of degrees (5, 30, 90, 2.5): what a value converted from a unit never looks like
    typed = abs(value) >= 2.0 and round(value, 1) == value
    if angle and typed and inside_range(f.name, math.radians(value)):
        message += f"; a number without a unit is in {unit} (write {value:g}{shown_unit} for degrees)"
    return message


def _check_fixed_controls(model: Model, fixed: dict[str, float], enforce_limits: bool) -> None:
    """A fixed control lies within its travel (with limits enforced) or, without them, within
    PLAUSIBLE_FACTOR of its nominal magnitude."""
    for name, value in fixed.items():
        var = model.controls[name]
        if enforce_limits and not var.lower <= value <= var.upper:
            raise InputError(
                f"trim: fix {name} = {quantity_text(value, var.unit)} is outside its limits "
                f"{limits_text(var.lower, var.upper, var.unit)}; fix it within them, or trim with "
                "enforce_limits=False (--ignore-limits)"
            )
        if abs(value) > PLAUSIBLE_FACTOR * var.nominal:
            raise InputError(
                f"trim: fix {name} = {quantity_text(value, var.unit)} is implausible (more than "
                f"{PLAUSIBLE_FACTOR:g} times its nominal magnitude {quantity_text(var.nominal, var.unit)})"
            )


def _checked_table(model: Model, f, value) -> tuple:
    if value is None or (isinstance(value, tuple | dict) and not value):
        return ()
    if isinstance(value, tuple):
        value = dict(value)
    if not isinstance(value, Mapping):
        raise InputError(f"trim: {f.name} must be a mapping of name to value, got {type(value).__name__}")
    table = dict(value)
    if f.metadata["kind"] == "controls":
        model.check_control_names(table)
        model.controls.to_array(table)  # finite numbers
    else:
        model.parameter_array(table)  # names and ranges
    return tuple(sorted((k, float(v)) for k, v in table.items()))
