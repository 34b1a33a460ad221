"""Named variable schemas: states, controls, parameters and outputs addressed by name.

A :class:`Schema` is an ordered set of :class:`Variable`; it converts between CasADi vectors, NumPy
arrays and ``{name: value}`` dicts, creates symbols named after the variables, and rejects unknown
names with a message listing the allowed ones.
"""

from __future__ import annotations

import keyword
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, fields, replace

import casadi as ca
import numpy as np

from ocp.core.errors import InputError, ModelError, UnknownNameError, shorten
from ocp.core.numbers import as_real
from ocp.core.units import limits_text, quantity_text


class SchemaError(ModelError):
    """A schema that a model declares is malformed (a name that is not an identifier, a duplicate
    name, inverted bounds, a non-positive nominal scale). Raised while a model is constructed;
    :class:`~ocp.core.model.Model` re-raises it as a :class:`ModelError` naming the model."""


@dataclass(frozen=True)
class Variable:
    """One named quantity.

    ``lower``/``upper`` are hard limits (control travel, physical bounds); ``valid_lower`` and
    ``valid_upper`` mark the range where a model's data is valid (they do not bound a trim, they flag
    it). ``nominal`` is the magnitude used to scale decision variables. ``default`` is the value used
    when none is given (parameters, fixed controls).
    """

    name: str
    unit: str
    description: str = ""
    lower: float = -math.inf
    upper: float = math.inf
    nominal: float = 1.0
    default: float = 0.0
    valid_lower: float = -math.inf
    valid_upper: float = math.inf

    def with_(self, **changes) -> Variable:
        """A copy with the named fields changed (``lower=``, ``upper=``, ``default=``, ...)."""
        allowed = [f.name for f in fields(self)]
        for name in changes:
            if name not in allowed:
                raise UnknownNameError("variable field", name, allowed)
        return replace(self, **changes)


@dataclass(frozen=True)
class Schema:
    """An ordered, named collection of variables (e.g. the state vector)."""

    kind: str
    variables: tuple[Variable, ...] = field(default_factory=tuple)

    def __post_init__(self):
        variables = tuple(self.variables)
        object.__setattr__(self, "variables", variables)
        for var in variables:
            _check_variable(self.kind, var)
        names = [v.name for v in variables]
        if len(set(names)) != len(names):
            dup = sorted({n for n in names if names.count(n) > 1})
            raise SchemaError(
                f"duplicate {self.kind} names {dup}: each name appears once among the {self.kind}s "
                f"({', '.join(names)})"
            )
        object.__setattr__(self, "_index", {n: i for i, n in enumerate(names)})
        object.__setattr__(self, "_names", tuple(names))

    # --- basic access -------------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.variables)

    def __iter__(self):
        return iter(self.variables)

    def __contains__(self, name: object) -> bool:
        return name in self._index

    def __getitem__(self, name: str) -> Variable:
        return self.variables[self.index(name)]

    def __add__(self, other: Schema) -> Schema:
        return Schema(self.kind, self.variables + other.variables)

    @property
    def names(self) -> list[str]:
        return list(self._names)

    @property
    def units(self) -> list[str]:
        return [v.unit for v in self.variables]

    def index(self, name: str) -> int:
        try:
            return self._index[name]
        except KeyError:
            raise UnknownNameError(self.kind, name, self.names) from None

    def indices(self, names: Iterable[str]) -> list[int]:
        return [self.index(n) for n in names]

    def check_names(self, names: Iterable[str]) -> None:
        """Raise :class:`UnknownNameError` for the first name not in the schema."""
        for n in names:
            self.index(n)

    def subset(self, names: Sequence[str]) -> Schema:
        return Schema(self.kind, tuple(self[n] for n in names))

    # --- arrays -------------------------------------------------------------------------------
    @property
    def lower(self) -> np.ndarray:
        return np.array([v.lower for v in self.variables], dtype=float)

    @property
    def upper(self) -> np.ndarray:
        return np.array([v.upper for v in self.variables], dtype=float)

    @property
    def nominal(self) -> np.ndarray:
        return np.array([v.nominal for v in self.variables], dtype=float)

    @property
    def defaults(self) -> np.ndarray:
        return np.array([v.default for v in self.variables], dtype=float)

    def default_dict(self) -> dict[str, float]:
        return {v.name: float(v.default) for v in self.variables}

    # --- conversion ---------------------------------------------------------------------------
    def symbols(self, sym=ca.SX) -> dict:
        """One scalar symbol per variable, named after it."""
        return {v.name: sym.sym(v.name) for v in self.variables}

    def symbols_by_index(self, vector) -> dict:
        """``{name: vector[i]}``: the entries of a symbolic (or numeric) vector by name."""
        return {n: vector[i] for i, n in enumerate(self.names)}

    def vector(self, values: Mapping, sym=ca.SX):
        """Stack a dict of symbols or numbers in schema order as a CasADi column."""
        if not self.variables:
            return sym(0, 1)
        return ca.vertcat(*[values[n] for n in self.names])

    # --- expressions a model returns ---------------------------------------------------------
    def column(self, value, where: str, sym=ca.SX):
        """``value`` (a CasADi column, or a list of scalars, which is stacked) as one column with an
        entry per variable; :class:`ModelError` ``where ...`` when it is anything else."""
        return as_column(value, len(self), where, sym, f", one per {self.kind} ({', '.join(self.names)})")

    def scalars(self, values, owner: str, sym=ca.SX) -> dict:
        """``{name: 1x1 expression}`` for exactly this schema's names, from a mapping that ``owner``
        (e.g. "model 'x': build") returns; :class:`ModelError` for a name not declared, a declared
        name missing, or a value that is not one scalar."""
        kind = self.kind
        if not isinstance(values, Mapping):
            raise ModelError(
                f"{owner} returns its {kind}s as {describe(values)}; expected {{name: expression}}"
            )
        unknown = [n for n in values if n not in self]
        if unknown:
            raise ModelError(
                f"{owner} returns {kind}s {unknown} that are not declared; declare them in the {kind} "
                f"schema or leave them out (declared: {', '.join(self.names) or 'none'})"
            )
        missing = [n for n in self.names if n not in values]
        if missing:
            raise ModelError(f"{owner} does not return the declared {kind}s {missing}; give each a value")
        out = {}
        for name in self.names:
            value = as_casadi(values[name], f"{owner} returns {kind} '{name}'", sym)
            if value.shape != (1, 1):
                raise ModelError(f"{owner} returns {kind} '{name}' as a {value.shape[0]}x{value.shape[1]} "
                                 "expression; each is one scalar")  # fmt: skip
            out[name] = value
        return out

    def to_array(
        self,
        values: Mapping[str, float] | Sequence[float] | np.ndarray | None,
        defaults: Mapping[str, float] | np.ndarray | None = None,
        *,
        require_all: bool = False,
    ) -> np.ndarray:
        """Convert ``{name: value}`` (or an array already in order) to an array in schema order.

        Missing names take ``defaults`` (a dict or array) or the variables' defaults; with
        ``require_all`` a missing name is an error. Unknown names and non-finite values are errors.
        """
        if values is None:
            values = {}
        if not isinstance(values, Mapping):
            expected = (
                f"expected a dict of name to value or a vector of {len(self)} numbers in the order "
                f"{', '.join(self.names)}"
            )
            if isinstance(values, str | bytes):
                raise InputError(f"{self.kind} values: {expected}; got the text '{shorten(values)}'")
            try:
                arr = np.asarray(values, dtype=float).reshape(-1)
            except (TypeError, ValueError):
                raise InputError(f"{self.kind} values: {expected}; got {describe(values)}") from None
            if arr.size != len(self):
                raise InputError(
                    f"{self.kind} vector has {arr.size} entries, expected {len(self)} ({', '.join(self.names)})"
                )
            _check_finite(self.kind, dict(zip(self.names, arr, strict=True)))
            return arr.copy()
        self.check_names(values.keys())
        if defaults is None:
            base = self.defaults
        elif isinstance(defaults, Mapping):
            base = np.array(
                [float(defaults.get(n, v.default)) for n, v in zip(self.names, self, strict=True)]
            )
        else:
            base = np.asarray(defaults, dtype=float).reshape(-1).copy()
        if require_all:
            missing = [n for n in self.names if n not in values]
            if missing:
                raise InputError(f"missing {self.kind} values: {', '.join(missing)}")
        out = base.copy()
        for name, value in values.items():
            number = as_real(value)
            if number is None:
                raise InputError(f"{self.kind} '{name}': {shorten(repr(value))} is not a number")
            out[self.index(name)] = number
        _check_finite(self.kind, values)
        return out

    def to_dict(self, array) -> dict[str, float]:
        """Array (or CasADi DM) in schema order to ``{name: float}``."""
        arr = np.asarray(array, dtype=float).reshape(-1)
        if arr.size != len(self._names):
            raise ValueError(f"{self.kind} array has {arr.size} entries, expected {len(self._names)}")
        return dict(zip(self._names, arr.tolist(), strict=True))

    def describe(self) -> list[dict]:
        """Rows for tables and JSON: name, unit, description, bounds."""
        return [
            {
                "name": v.name,
                "unit": v.unit,
                "description": v.description,
                "lower": v.lower,
                "upper": v.upper,
                "default": v.default,
            }
            for v in self.variables
        ]


def _check_variable(kind: str, var: object) -> None:
    """Raise :class:`SchemaError` naming the variable when a declared variable is malformed."""
    if not isinstance(var, Variable):
        raise SchemaError(f"{kind} schema entry {var!r} is a {type(var).__name__}, expected a Variable")
    name = var.name
    if not isinstance(name, str) or not name.isidentifier() or keyword.iskeyword(name):
        raise SchemaError(
            f"{kind} name {name!r} is not a Python identifier (letters, digits and underscores, not "
            "starting with a digit, not a keyword): names serve as keyword arguments, dict keys and C macros"
        )
    if not isinstance(var.unit, str):
        raise SchemaError(f"{kind} '{name}': unit {var.unit!r} is not a string (e.g. 'm/s', '-')")
    for attr in ("lower", "upper", "nominal", "default", "valid_lower", "valid_upper"):
        value = getattr(var, attr)
        if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
            raise SchemaError(f"{kind} '{name}': {attr} = {value!r} is not a number")
        if math.isnan(value):
            raise SchemaError(f"{kind} '{name}': {attr} is NaN")
    if not var.lower <= var.upper:
        raise SchemaError(f"{kind} '{name}': lower bound {var.lower:g} exceeds upper bound {var.upper:g}")
    if not var.valid_lower <= var.valid_upper:
        raise SchemaError(
            f"{kind} '{name}': valid_lower {var.valid_lower:g} exceeds valid_upper {var.valid_upper:g}"
        )
    if not (math.isfinite(var.nominal) and var.nominal > 0):
        raise SchemaError(
            f"{kind} '{name}': nominal scale {var.nominal:g} {var.unit}; expected a positive, finite "
            "typical magnitude (it scales the decision variables)"
        )
    if not (math.isfinite(var.default) and var.lower <= var.default <= var.upper):
        raise SchemaError(
            f"{kind} '{name}': default {var.default:g} {var.unit} is not a finite value inside its "
            f"bounds [{var.lower:g}, {var.upper:g}]"
        )


def _check_finite(kind: str, values: Mapping) -> None:
    for name, value in values.items():
        number = as_real(value)
        if number is None:
            raise InputError(f"{kind} '{name}': {shorten(repr(value))} is not a number")
        if not math.isfinite(number):
            raise InputError(f"{kind} '{name}': {shorten(value)} is not a finite number")


def shape_of(value) -> tuple[int, int] | None:
    """Shape of a CasADi matrix, a NumPy array or a number ((1, 1)); None for anything else."""
    if isinstance(value, ca.SX | ca.MX | ca.DM):
        return value.shape
    if isinstance(value, int | float | np.number) and not isinstance(value, bool):
        return (1, 1)
    if isinstance(value, np.ndarray) and value.dtype != object:
        return (value.size, 1) if value.ndim <= 1 else value.shape[:2]
    return None


def describe(value) -> str:
    """``"a 3x1 SX"``, ``"a list of 4 items"``, ``"a NoneType"``: for error messages."""
    shape = shape_of(value)
    if shape is not None:
        return f"a {shape[0]}x{shape[1]} {type(value).__name__}"
    if isinstance(value, list | tuple):
        return f"a {type(value).__name__} of {len(value)} items"
    return f"a {type(value).__name__}"


def as_casadi(value, where: str, sym=ca.SX):
    """``value`` as a CasADi matrix of symbol type ``sym`` (numbers and arrays become DM); a
    :class:`ModelError` ``where is ...`` for anything else or for the other symbol type."""
    if isinstance(value, int | float | np.number | np.ndarray) and not isinstance(value, bool):
        try:
            arr = np.asarray(value, dtype=float)
            value = ca.DM(arr if arr.ndim == 2 else arr.reshape(-1, 1))
        except (TypeError, ValueError):
            raise ModelError(f"{where} as {describe(value)}, not numbers or expressions") from None
    if not isinstance(value, ca.SX | ca.MX | ca.DM):
        raise ModelError(f"{where} as {describe(value)}; expected a CasADi expression or a number")
    if not isinstance(value, ca.DM | sym):
        raise ModelError(
            f"{where} as a {type(value).__name__} expression but the model builds with {sym.__name__}; "
            "use the symbols it is given"
        )
    return value


def as_column(value, length: int, where: str, sym=ca.SX, expected: str = ""):
    """``value`` as a ``length`` x 1 CasADi column: a column, or a list, tuple or 1-D array of
    scalars (stacked; a list with a vector entry is refused as ambiguous). ``where`` starts the
    :class:`ModelError` message, ``expected`` ends it (e.g. ", one per state (V, h)")."""
    if isinstance(value, list | tuple) or (isinstance(value, np.ndarray) and value.dtype == object):
        entries = (
            list(np.asarray(value, dtype=object).reshape(-1)) if isinstance(value, np.ndarray) else value
        )
        for i, entry in enumerate(entries):
            shape = shape_of(entry)
            if shape != (1, 1):
                got = f"a {type(entry).__name__}" if shape is None else f"{shape[0]}x{shape[1]}"
                raise ModelError(
                    f"{where} as a {type(value).__name__} whose entry {i} is {got}; return one "
                    f"{length}x1 column (ca.vertcat of scalars){expected}"
                )
        try:
            value = ca.vertcat(*entries) if entries else ca.DM(0, 1)
        except (NotImplementedError, RuntimeError, TypeError):
            raise ModelError(f"{where} as a {type(value).__name__} mixing symbol types") from None
    value = as_casadi(value, where, sym)
    if value.shape != (length, 1):
        rows, cols = value.shape
        got = f"{rows} entr{'y' if rows == 1 else 'ies'}" if cols == 1 else f"a {rows}x{cols} matrix"
        raise ModelError(f"{where} as {got}; expected a {length}x1 column{expected}")
    return value


def check_within_limits(schema, values, what: str, command: str) -> None:
    """Every row of ``values`` (a variable of ``schema`` per row, one column per time or a 1-D
    vector) inside its variable's limits (a state the equations do not admit, such as a negative
    airspeed, or a control past its travel); InputError ``"<command>: <what> <name> = <value> is
    outside its limits [...]"`` naming the first that is not (NaN included)."""
    values = np.asarray(values, dtype=float)
    values = values.reshape(-1, 1) if values.ndim == 1 else values
    lower, upper = schema.lower[:, None], schema.upper[:, None]
    with np.errstate(invalid="ignore"):
        bad = ~((values >= lower) & (values <= upper))
    if not bad.any():
        return
    i = int(np.flatnonzero(bad.any(axis=1))[0])
    var = schema.variables[i]
    value = values[i][bad[i]][0]
    raise InputError(
        f"{command}: {what} {var.name} = {quantity_text(value, var.unit)} is outside its limits "
        f"{limits_text(var.lower, var.upper, var.unit)}"
    )
