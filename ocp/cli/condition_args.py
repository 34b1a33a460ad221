"""The trim condition flags shared by ``ocp trim``, ``ocp sweep`` and ``ocp linearize``, derived from
the fields of :class:`~ocp.steady.condition.TrimCondition`."""

from __future__ import annotations

from ocp.cli.common import parse_assignments
from ocp.core.errors import InputError
from ocp.core.units import parse_grid_values, parse_quantity
from ocp.steady.condition import CONDITION_FIELDS, check_trimmable, cli_flag


def add_condition_arguments(p, grid: bool = False, skip: tuple[str, ...] = ()) -> None:
    """The flags of ``ocp trim``; with ``grid`` each number may be a list ``a,b,c`` or a range
    ``start:stop:count``. Fields named in ``skip`` get no flag (a command that has its own)."""
    hint = " (a list a,b,c or a range start:stop:count sweeps it)" if grid else ""
    for f in CONDITION_FIELDS:
        if f.name in skip:
            continue
        kind, help_text = f.metadata["kind"], f.metadata["help"]
        if kind == "number":
            p.add_argument(cli_flag(f), dest=f.name, help=help_text + hint)
        elif kind == "choice":
            p.add_argument(
                cli_flag(f),
                dest=f.name,
                choices=list(f.metadata["choices"]),
                default=f.default,
                help=help_text,
            )
        elif kind == "bool":
            p.add_argument(cli_flag(f), dest=f.name, action="store_true", help=help_text)
        else:
            p.add_argument(
                cli_flag(f),
                dest=f.name,
                nargs="+",
                action="extend",
                metavar=f.metadata["metavar"],
                help=help_text,
            )


def condition_given(args) -> bool:
    """Whether any trim-condition flag was given on the command line."""
    for f in CONDITION_FIELDS:
        value = getattr(args, f.name, None)
        if f.metadata["kind"] == "choice":
            continue
        if value not in (None, False, []):
            return True
    return False


def condition_from_args(args, model, grid: bool = False) -> tuple[dict, dict]:
    """(keyword arguments of ocp.trim, grid {name: values}) from parsed flags."""
    check_trimmable(model)
    kwargs: dict = {}
    sweep_grid: dict[str, list[float]] = {}
    for f in CONDITION_FIELDS:
        value = getattr(args, f.name, None)
        kind = f.metadata["kind"]
        if kind == "number":
            if value is None:
                continue
            if value.strip() in f.metadata["words"]:
                kwargs[f.name] = value.strip()
            elif grid and ("," in value or ":" in value):
                sweep_grid[f.name] = parse_grid_values(value, f.metadata["unit"], cli_flag(f))
            else:
                kwargs[f.name] = parse_quantity(value, f.metadata["unit"], what=cli_flag(f))
        elif kind == "choice":  # the roll axis: with a roll rate, or given alone (which is refused)
            if getattr(args, "roll_rate", None) is not None or value != f.default:
                kwargs[f.name] = value
        elif kind == "bool":
            kwargs[f.name] = not value if f.metadata.get("negated") else bool(value)
        else:
            schema = model.controls if kind == "controls" else model.parameters
            plain, ranged = _assignments(value, schema, cli_flag(f), grid)
            sweep_grid.update(ranged)
            if plain:
                kwargs[f.name] = plain
    if "speed" not in kwargs and "speed" not in sweep_grid:
        speed = model.reference_speed
        if speed is None:
            raise InputError(f"give --speed (model '{model.name}' has no reference speed)")
        kwargs["speed"] = speed
    return kwargs, sweep_grid


def _assignments(items, schema, flag, grid):
    plain, ranged = [], {}
    for item in items or []:
        name, sep, text = item.partition("=")
        if grid and sep and ("," in text or ":" in text):
            unit = schema[name.strip()].unit
            ranged[name.strip()] = parse_grid_values(text, unit, f"{flag} {name.strip()}")
        else:
            plain.append(item)
    return parse_assignments(plain, schema, flag), ranged
