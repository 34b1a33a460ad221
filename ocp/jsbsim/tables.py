"""JSBSim ``<table>`` elements (1-, 2- and 3-D) as CasADi expressions.

JSBSim's rule (FGTable): linear interpolation between breakpoints in each dimension, the key
clamped to the first and last breakpoint (no extrapolation). Written here as a weighted sum of
"hat" functions, one per breakpoint: in each interval the two neighbouring weights are the linear
interpolation factors, beyond the ends the end weight is 1. The result is exactly JSBSim's
(up to rounding) and stays a plain SX expression, differentiable almost everywhere.

A 1-D table's rows are ``key value``; a 2-D table's first line holds the column breakpoints and every
further line ``row-key value...``; a 3-D table is several 2-D ``<tableData breakPoint="k">``.
``<independentVar lookup="row|column|table">`` names the property for each dimension (row by
default).
"""

from __future__ import annotations

import itertools

import casadi as ca

from ocp.jsbsim.files import Node


def _is_const(x) -> bool:
    return isinstance(x, float | int) or (isinstance(x, ca.SX) and x.is_constant())


def hat_weights(key, breakpoints: list[float]) -> list:
    """The interpolation weights of ``breakpoints`` at ``key`` (clamped at both ends); they sum to 1."""
    n = len(breakpoints)
    if n == 1:
        return [1.0]

    return ca.vertsplit(hat_weight_vector(key, breakpoints))


def hat_weight_vector(key, breakpoints: list[float]) -> ca.SX:
    """:func:`hat_weights` as one SX column, built with a few vector operations: ramp j is 0
    left of breakpoint j-1, 1 right of breakpoint j and linear between."""
    n = len(breakpoints)
    if n == 1:
        return ca.SX(1.0)
    x0 = ca.DM(breakpoints[:-1])
    span = ca.DM([breakpoints[j] - breakpoints[j - 1] for j in range(1, n)])
    ramps = ca.fmin(ca.fmax((ca.SX(key) - x0) / span, 0.0), 1.0)
    if n == 2:
        return ca.vertcat(1.0 - ramps[0], ramps[0])
    return ca.vertcat(1.0 - ramps[0], ramps[: n - 2] - ramps[1:], ramps[n - 2])


def interpolate(key, breakpoints: list[float], values: list):
    """Clamped piecewise-linear interpolation of ``values`` (numbers or expressions) at ``key``."""
    if _is_const(key):  # fold numerically, JSBSim's own formula
        k = float(key) if not isinstance(key, ca.SX) else float(ca.DM(key))
        if k <= breakpoints[0]:
            return values[0]
        if k >= breakpoints[-1]:
            return values[-1]
        r = next(i for i, b in enumerate(breakpoints) if b >= k)
        factor = (k - breakpoints[r - 1]) / (breakpoints[r] - breakpoints[r - 1])
        return factor * (values[r] - values[r - 1]) + values[r - 1]
    total = 0.0
    for w, v in zip(hat_weights(key, breakpoints), values, strict=True):
        if isinstance(v, float | int) and v == 0.0:
            continue
        total = total + w * v
    return total


def _numbers(node: Node, line: str, lineno: int) -> list[float]:
    try:
        return [float(t) for t in line.split()]
    except ValueError:
        raise node.error(f"table line {lineno} is not a list of numbers: '{line[:60]}'") from None


def _check_increasing(node: Node, keys: list[float], what: str):
    for a, b in itertools.pairwise(keys):
        if not b > a:
            raise node.error(f"the {what} breakpoints must increase strictly; found {a:g} then {b:g}")


def _read_2d(data: Node, one_dimensional: bool):
    lines = data.lines()
    if not lines:
        raise data.error("empty table data")
    if one_dimensional:
        rows = [_numbers(data, line, i) for i, line in enumerate(lines)]
        if any(len(r) != 2 for r in rows):
            raise data.error("a 1-D table needs two numbers per line (key value)")
        keys = [r[0] for r in rows]
        _check_increasing(data, keys, "row")
        return keys, None, [[r[1]] for r in rows]
    columns = _numbers(data, lines[0], 0)
    _check_increasing(data, columns, "column")
    keys, values = [], []
    for i, line in enumerate(lines[1:], start=1):
        row = _numbers(data, line, i)
        if len(row) != len(columns) + 1:
            raise data.error(
                f"table line {i} has {len(row) - 1} values for {len(columns)} column breakpoints"
            )
        keys.append(row[0])
        values.append(row[1:])
    _check_increasing(data, keys, "row")
    return keys, columns, values


class Table:
    """A parsed ``<table>``: its independent properties and data; ``expression(resolve)`` builds the
    lookup, ``resolve(property_text, node)`` giving each key."""

    def __init__(self, node: Node):
        self.node = node
        variables = node.findall("independentVar")
        if not variables:
            raise node.error("a table needs at least one <independentVar>")
        by_lookup = {}
        for var in variables:
            lookup = var.attrib.get("lookup", "row")
            if lookup not in ("row", "column", "table"):
                raise var.error(f"lookup must be row, column or table, not '{lookup}'")
            if lookup in by_lookup:
                raise var.error(f"two independent variables with lookup '{lookup}'")
            by_lookup[lookup] = var
        self.dimension = len(variables)
        wanted = ["row", "column", "table"][: self.dimension]
        if set(by_lookup) != set(wanted):
            raise node.error(f"a {self.dimension}-D table needs the lookups {', '.join(wanted)}")
        self.variables = [by_lookup[k] for k in ("row", "column", "table")[: self.dimension]]
        datas = node.findall("tableData")
        if not datas:
            raise node.error("a table needs <tableData>")
        if self.dimension == 3:
            self.breakpoints = []
            self.layers = []
            for data in datas:
                if "breakPoint" not in data.attrib:
                    raise data.error("each <tableData> of a 3-D table needs a breakPoint attribute")
                self.breakpoints.append(float(data.attrib["breakPoint"]))
                self.layers.append(_read_2d(data, False))
            _check_increasing(node, self.breakpoints, "table")
        else:
            if len(datas) != 1:
                raise datas[1].error(f"a {self.dimension}-D table has one <tableData>")
            self.layers = [_read_2d(datas[0], self.dimension == 1)]
            self.breakpoints = None

    @staticmethod
    def _lookup2(layer, row_key, col_key):
        keys, columns, values = layer
        if columns is None or len(columns) == 1:
            return interpolate(row_key, keys, [v[0] for v in values])
        column_values = [interpolate(row_key, keys, [v[j] for v in values]) for j in range(len(columns))]
        return interpolate(col_key, columns, column_values)

    def key_ranges(self) -> list[tuple[Node, float, float]]:
        """Each independent variable with its first and last breakpoint (over all layers of a 3-D
        table, the narrowest): where the table's data end and JSBSim holds the end value."""
        out = []
        for dim, var in enumerate(self.variables):
            if dim == 2:
                out.append((var, self.breakpoints[0], self.breakpoints[-1]))
                continue
            spans = [layer[0] if dim == 0 else (layer[1] or [0.0]) for layer in self.layers]
            if dim == 1 and all(layer[1] is None or len(layer[1]) == 1 for layer in self.layers):
                continue  # a single column: no dependence on the column key
            out.append((var, max(s[0] for s in spans), min(s[-1] for s in spans)))
        return out

    def expression(self, resolve):
        keys = [resolve(var.text, var) for var in self.variables]
        if self.dimension == 3:
            layer_values = [self._lookup2(layer, keys[0], keys[1]) for layer in self.layers]
            return interpolate(keys[2], self.breakpoints, layer_values)
        return self._lookup2(self.layers[0], keys[0], keys[1] if self.dimension == 2 else None)
