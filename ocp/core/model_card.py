"""What a model is, for people and scripts: its states, controls, parameters and outputs with
units, limits, defaults and the range its data are valid for, and where the data come from
(``ocp models MODEL``, :func:`model_card`), and a one-line ``repr``."""

from __future__ import annotations

import math

from ocp.core.display import check_system, display_unit, to_display
from ocp.core.model import Model
from ocp.core.variables import Variable

IN_FLIGHT = "in flight only: no ground reactions, flat non-rotating Earth"


def _number(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def _plain(value: object, default: object) -> object:
    """An option's value as JSON can hold it: a loaded data set shows as its label, else as the
    option's default name."""
    if isinstance(value, str | int | float | bool) or value is None:
        return value
    label = getattr(value, "label", None)
    if isinstance(label, str):
        return label.strip("'\"")
    return default if isinstance(default, str) else type(value).__name__


def _row(var: Variable, kind: str) -> dict:
    row = {"name": var.name, "unit": var.unit, "description": var.description}
    if kind != "output":
        row["default"] = var.default
    if kind in ("state", "control", "parameter"):
        row["lower"], row["upper"] = _number(var.lower), _number(var.upper)
        row["nominal"] = var.nominal
    row["valid_lower"], row["valid_upper"] = _number(var.valid_lower), _number(var.valid_upper)
    return row


def model_card(model: Model) -> dict:
    """JSON-ready description (SI; None for an unbounded limit)."""
    sections = (("states", model.states, "state"), ("controls", model.controls, "control"),
                ("parameters", model.parameters, "parameter"), ("outputs", model.outputs, "output"))  # fmt: skip
    from ocp.core.registry import model_options

    card = {**model.summary(), "layout": getattr(model, "layout", None)}
    summary = model.summary()
    card["options"] = {
        k: summary.get(k, _plain(getattr(model, k, default), default))
        for k, default in model_options(type(model)).items()
    }
    card["reference_speed"] = model.reference_speed
    card["trim_controls"] = list(model.default_trim_controls)
    card["climb_control"] = model.climb_control
    card["scope"] = IN_FLIGHT
    for key, schema, kind in sections:
        card[key] = [_row(v, kind) for v in schema.variables]
    card["envelope"] = [
        {
            "name": v.name,
            "kind": kind,
            "unit": v.unit,
            "lower": _number(v.valid_lower),
            "upper": _number(v.valid_upper),
        }
        for _, schema, kind in sections
        for v in schema.variables
        if math.isfinite(v.valid_lower) or math.isfinite(v.valid_upper)
    ]
    return card


def model_report(model: Model, units: str | None = None) -> str:
    """The card as text tables, in the display units ``units`` (``si``: SI with angles also in
    degrees; ``imperial``, ``aviation``; default the current system)."""
    system = check_system(units)
    card = model_card(model)
    lines = [f"{card['name']}: {card['description']}", f"  source: {card['source']}"]
    options = {
        k: v for k, v in card.items() if k in model.summary() and k not in ("name", "description", "source")
    }
    options.update(card["options"])
    if options:
        lines.append(
            "  options: "
            + ", ".join(f"{k}={str(v).lower() if isinstance(v, bool) else v}" for k, v in options.items())
            + f" (set them as '{model.name}:key=value,...')"
        )
    lines.append(f"  layout: {card['layout']}; {card['scope']}")
    if card["reference_speed"]:
        speed, speed_unit = to_display(card["reference_speed"], "m/s", "V", system)
        lines.append(
            f"  reference speed {speed:.6g} {speed_unit}; trim controls: {', '.join(card['trim_controls'])}"
        )
    for title, schema in (
        ("states", model.states),
        ("controls", model.controls),
        ("parameters", model.parameters),
    ):
        lines.append(f"{title} ({len(schema)}):")
        lines.append(
            f"  {'name':<22} {'unit':<10} {'default':>12} {'limits':<26} {'valid range':<26} description"
        )
        for v in schema.variables:
            shown = _unit(v, system)
            lines.append(
                f"  {v.name:<22} {shown:<10} {_fmt(v.default, v, system):>12} "
                f"{_range(v.lower, v.upper, v, system):<26} "
                f"{_range(v.valid_lower, v.valid_upper, v, system):<26} {v.description}"
            )
    lines.append(f"outputs ({len(model.outputs)}):")
    lines.append(f"  {'name':<22} {'unit':<10} {'valid range':<26} description")
    for v in model.outputs.variables:
        lines.append(
            f"  {v.name:<22} {_unit(v, system):<10} {_range(v.valid_lower, v.valid_upper, v, system):<26} "
            f"{v.description}"
        )
    return "\n".join(lines)


def _unit(var: Variable, system: str) -> str:
    return var.unit if system == "si" else display_unit(var.unit, var.name, system)


def _fmt(value: float, var: Variable, system: str) -> str:
    if not math.isfinite(value):
        return f"{value:.6g}"
    if system != "si":
        return f"{to_display(value, var.unit, var.name, system)[0]:.6g}"
    if var.unit in ("rad", "rad/s") and value != 0.0:
        return f"{math.degrees(value):.4g} {var.unit.replace('rad', 'deg')}"
    return f"{value:.6g}"


def _range(lower: float, upper: float, var: Variable, system: str) -> str:
    if not (math.isfinite(lower) or math.isfinite(upper)):
        return "-"
    return f"[{_fmt(lower, var, system)}, {_fmt(upper, var, system)}]"
