"""What a model is, for people and scripts: its states, controls, parameters and outputs with
units, limits, defaults and the range its data are valid for, and where the data come from
(``ocp models MODEL``, :func:`model_card`), and a one-line ``repr``."""

from __future__ import annotations

import math

from ocp.core.model import Model
from ocp.core.variables import Variable

IN_FLIGHT = "in flight only: no ground reactions, flat non-rotating Earth"


def _number(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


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
    card = {**model.summary(), "layout": getattr(model, "layout", None)}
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


def model_report(model: Model) -> str:
    """The card as text tables (angles also in degrees)."""
    card = model_card(model)
    lines = [f"{card['name']}: {card['description']}", f"  source: {card['source']}"]
    options = {
        k: v for k, v in card.items() if k in model.summary() and k not in ("name", "description", "source")
    }
    if options:
        lines.append("  options: " + ", ".join(f"{k}={v}" for k, v in options.items()))
    lines.append(f"  layout: {card['layout']}; {card['scope']}")
    if card["reference_speed"]:
        lines.append(
            f"  reference speed {card['reference_speed']:g} m/s; trim controls: {', '.join(card['trim_controls'])}"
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
            lines.append(
                f"  {v.name:<22} {v.unit:<10} {_fmt(v.default, v.unit):>12} {_range(v.lower, v.upper, v.unit):<26} "
                f"{_range(v.valid_lower, v.valid_upper, v.unit):<26} {v.description}"
            )
    lines.append(f"outputs ({len(model.outputs)}):")
    lines.append(f"  {'name':<22} {'unit':<10} {'valid range':<26} description")
    for v in model.outputs.variables:
        lines.append(
            f"  {v.name:<22} {v.unit:<10} {_range(v.valid_lower, v.valid_upper, v.unit):<26} {v.description}"
        )
    return "\n".join(lines)


def _fmt(value: float, unit: str) -> str:
    if unit in ("rad", "rad/s") and math.isfinite(value) and value != 0.0:
        return f"{math.degrees(value):.4g} {unit.replace('rad', 'deg')}"
    return f"{value:.6g}"


def _range(lower: float, upper: float, unit: str) -> str:
    if not (math.isfinite(lower) or math.isfinite(upper)):
        return "-"
    return f"[{_fmt(lower, unit)}, {_fmt(upper, unit)}]"
