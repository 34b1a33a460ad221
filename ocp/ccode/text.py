"""Text of the generated files other than CasADi's own C: the names header with index macros (the
example program and its Makefile are in :mod:`ocp.ccode.example_program`), and the C literals both
write."""

from __future__ import annotations

import numpy as np

from ocp.ccode.identifiers import c_identifier
from ocp.core.errors import CodegenError
from ocp.core.model import Model

_KINDS = (("X", "states"), ("U", "controls"), ("P", "parameters"), ("Y", "outputs"))


def macro_names(model: Model, prefix: str) -> dict[str, dict[str, str]]:
    """``{schema attribute: {variable name: macro}}``, e.g. ``BEAVER_X_V``. Names that coincide when
    upper-cased keep their case; any remaining clash among all macros is an error."""
    out: dict[str, dict[str, str]] = {}
    for letter, attr in _KINDS:
        names = getattr(model, attr).names
        upper = {n: c_identifier(n).upper() for n in names}
        counts: dict[str, int] = {}
        for v in upper.values():
            counts[v] = counts.get(v, 0) + 1
        out[attr] = {
            n: f"{prefix}_{letter}_{upper[n] if counts[upper[n]] == 1 else c_identifier(n)}" for n in names
        }
    seen: dict[str, str] = {}
    fixed = [f"{prefix}_{k}" for k in ("NX", "NU", "NP", "NY", "RK4_DT", "NAMES_H")]
    all_macros = [(m, f"{attr} '{n}'") for attr, d in out.items() for n, m in d.items()]
    all_macros += [(m + "_DEFAULT", f"the default of parameter '{n}'") for n, m in out["parameters"].items()]
    all_macros += [(m, "a fixed macro") for m in fixed]
    for macro, what in all_macros:
        if macro in seen:
            raise CodegenError(
                f"model '{model.name}': {what} and {seen[macro]} both give the C macro {macro}; "
                "rename one of them"
            )
        seen[macro] = what
    return out


def c_comment(text: str) -> str:
    """``text`` on one line, safe inside a C comment."""
    return " ".join(str(text).replace("*/", "* /").split())


def c_string(text: str) -> str:
    """``text`` as a C string literal."""
    return '"' + str(text).replace("\\", "\\\\").replace('"', '\\"') + '"'


def c_number(value: float) -> str:
    """A finite ``value`` as a C double literal that reads back exactly."""
    return repr(float(value))


def names_header(model: Model, c_name: str, macros, p_values: np.ndarray, dt: float) -> str:
    """The ``<c_name>_names.h`` text: index macros, counts, units, parameter defaults."""
    prefix = c_name.upper()
    guard = f"{prefix}_NAMES_H"
    lines = [
        f"/* {c_name}_names.h: names, units and indices of the C functions generated for model '{model.name}'.",
        f" * {c_comment(model.description)}",
        " * Vectors are in the order of these indices; all values SI (rad, m, s, kg, N) unless noted.",
        f" * Jacobian outputs of {c_name}_jacobian are column-major: A[{prefix}_A_INDEX(i, j)] = d xdot_i / d x_j.",
        " */",
        f"#ifndef {guard}",
        f"#define {guard}",
        "",
    ]
    titles = {
        "states": ("states: indices into x, xdot and x_next", "NX"),
        "controls": ("controls: indices into u", "NU"),
        "parameters": ("parameters: indices into p", "NP"),
        "outputs": ("outputs: indices into y", "NY"),
    }
    lines.append("/* dimensions */")
    for attr, (_title, count) in titles.items():
        lines.append(f"#define {prefix}_{count} {len(getattr(model, attr))}  /* number of {attr} */")
    lines.append("")
    width = max([len(m) for d in macros.values() for m in d.values()] + [10])
    for attr, (title, _count) in titles.items():
        schema = getattr(model, attr)
        lines.append(f"/* {title} */")
        for i, var in enumerate(schema):
            macro = macros[attr][var.name]
            lines.append(
                f"#define {macro:<{width}} {i:>3}  /* {var.name} [{var.unit}] {c_comment(var.description)} */"
            )
        lines.append("")
    lines.append("/* parameter values the code was generated for (defaults, with overrides applied) */")
    for var, value in zip(model.parameters, p_values, strict=True):
        macro = macros["parameters"][var.name] + "_DEFAULT"
        lines.append(f"#define {macro:<{width + 8}} {c_number(value)}  /* {var.unit} */")
    if len(model.parameters):
        lines.append(f"#define {prefix}_PARAMETER_DEFAULTS {{{', '.join(c_number(v) for v in p_values)}}}")
    lines += [
        "",
        f"/* RK4 step of {c_name}_rk4_step used by the example (s) */",
        f"#define {prefix}_RK4_DT {c_number(dt)}",
        "",
        "/* element (i, j) of the column-major Jacobians A (NX x NX) and B (NX x NU) */",
        f"#define {prefix}_A_INDEX(i, j) ((i) + {prefix}_NX * (j))",
        f"#define {prefix}_B_INDEX(i, j) ((i) + {prefix}_NX * (j))",
        "",
        f"/* names and units as initializers: static const char* names[] = {prefix}_STATE_NAMES; */",
    ]
    for attr, label in (
        ("states", "STATE"),
        ("controls", "CONTROL"),
        ("parameters", "PARAMETER"),
        ("outputs", "OUTPUT"),
    ):
        schema = getattr(model, attr)
        if len(schema):
            lines.append(f"#define {prefix}_{label}_NAMES {{{', '.join(c_string(n) for n in schema.names)}}}")
            lines.append(f"#define {prefix}_{label}_UNITS {{{', '.join(c_string(u) for u in schema.units)}}}")
    lines += ["", f"#endif /* {guard} */", ""]
    return "\n".join(lines)
