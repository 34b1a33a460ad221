"""A sweep's grid: its values checked (finite numbers, within MAX_SWEEP_POINTS points), its points,
and the trim condition of each point (:func:`sweep_conditions`, which solves nothing)."""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence

import numpy as np

from ocp.core.errors import InputError, UnknownNameError, shorten
from ocp.core.limits import MAX_SWEEP_POINTS, check_count
from ocp.core.model import Model
from ocp.core.numbers import as_real
from ocp.steady.condition import CONDITION_UNITS, check_numbers, make_condition, replaced


def sweep_conditions(model: Model, grid: Mapping[str, Sequence[float]], **condition):
    """Check a sweep's grid and condition without solving anything: ``(grid {name: values},
    grid_values [{name: value}], conditions [TrimCondition])``; InputError for a grid above
    MAX_SWEEP_POINTS points, a value that is not a finite number, or a condition out of range."""
    if not isinstance(grid, Mapping):
        raise InputError(f"sweep: grid must be a dict of name to a list of values, got {type(grid).__name__}")
    if not grid:
        raise InputError("sweep: the grid is empty; give at least one name with values")
    grid = {name: _grid_values(name, values) for name, values in grid.items()}
    given = {k: v for k, v in condition.items() if k not in ("parameters", "fix")}
    for key in ("parameters", "fix"):
        given.update(_pairs(condition.get(key), key))
    twice = [name for name in grid if given.get(name) is not None]
    if twice:
        raise InputError(
            f"sweep: {twice[0]} is both swept (grid) and given as a fixed value; give it in one place"
        )
    size = math.prod(len(v) for v in grid.values())
    check_count(size, MAX_SWEEP_POINTS, "sweep: grid points", "MAX_SWEEP_POINTS")
    grid_values = grid_points(grid)

    def checked(values):
        cond, params, fix = _split(model, values, condition)
        speed = cond.pop("speed", None)
        if speed is None:
            raise InputError("sweep: give a speed, as a grid variable or a fixed condition")
        return make_condition(model, speed=speed, parameters=params, fix=fix, **cond)

    if not all(name in CONDITION_UNITS for name in grid):  # parameters or controls vary
        return grid, grid_values, [checked(values) for values in grid_values]
    # Only condition values vary, and a condition's checks see one value at a time (its range) or
    # which values are given (the same at every point): the first point is checked whole, every
    # other grid value by its range (a float, as checked), and every point is the first one with
    # its own values.
    first = checked(grid_values[0])
    for name, values in grid.items():
        check_numbers(name, values)
    return grid, grid_values, [replaced(first, values) for values in grid_values]


def _grid_values(name: str, values) -> list[float]:
    """The values of one grid variable: a sequence of finite numbers (not a string)."""
    if isinstance(values, str | bytes) or not isinstance(values, Sequence | np.ndarray):
        got = (
            f"the text '{shorten(values)}'"
            if isinstance(values, str)
            else f"{type(values).__name__} {shorten(values)}"
        )
        raise InputError(
            f"sweep: the values of '{shorten(str(name))}' must be a list of numbers (a text is not "
            f"one: give [45.0] or ocp.core.units.parse_grid_values('40:60:5', 'm/s', ...)), got {got}"
        )
    if len(values) > MAX_SWEEP_POINTS:
        check_count(len(values), MAX_SWEEP_POINTS, f"sweep: values of '{name}'", "MAX_SWEEP_POINTS")
    if type(values) is np.ndarray and values.ndim == 1 and values.dtype.kind in "fiu":  # not masked
        numbers = values.astype(float)
        if numbers.size and np.all(np.isfinite(numbers)):
            return numbers.tolist()  # an array of finite numbers: checked at once
    out = []
    for v in values:
        number = as_real(v)
        if number is None:
            raise InputError(f"sweep: the values of '{name}' must be numbers, got {shorten(v)}")
        if not math.isfinite(number):
            raise InputError(f"sweep: the values of '{name}' must be finite, got {number}")
        out.append(number)
    if not out:
        raise InputError(f"sweep: no values for '{name}'")
    return out


def grid_points(grid: Mapping[str, Sequence[float]]) -> list[dict[str, float]]:
    """Every point of the grid as ``{name: value}``, the last name varying fastest."""
    names = list(grid)
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*(grid[n] for n in names))]


def _pairs(given, what: str) -> dict:
    """A sweep's fixed ``parameters`` or ``fix``: a mapping, or the (name, value) pairs a
    TrimCondition keeps."""
    try:
        return dict(given or {})
    except (TypeError, ValueError):
        raise InputError(
            f"sweep: {what} must be a mapping of name to value, got {type(given).__name__}"
        ) from None


def _split(model: Model, values: dict[str, float], base: dict):
    """Condition keyword arguments for one grid point: grid names may be condition names,
    parameters or controls (held fixed)."""
    cond = dict(base)
    params, fix = (_pairs(cond.pop(key, None), key) for key in ("parameters", "fix"))
    for name, value in values.items():
        if name in CONDITION_UNITS:
            cond[name] = value
        elif name in model.parameters:
            params[name] = value
        elif name in model.controls:
            fix[name] = value
        else:
            raise UnknownNameError(
                "sweep variable", name, [*CONDITION_UNITS, *model.parameter_names, *model.control_names]
            )
    return cond, params, fix
