"""The manifest of a generation (``<c>_manifest.json``): names, units, parameter values and
function names, which :func:`ocp.load_compiled` reads back."""

from __future__ import annotations

import casadi as ca

from ocp.ccode.compiled import DIFFERENTIABLE, MANIFEST_FORMAT, ROLES


def manifest_dict(model, c_name, macros, functions, p_values, dt, point, files, compiler) -> dict:
    def rows(attr, with_default=False):
        schema = getattr(model, attr)
        out = []
        for i, var in enumerate(schema):
            row = {"name": var.name, "unit": var.unit, "description": var.description, "index": i}
            row["macro"] = macros[attr][var.name]
            if with_default:
                row["default"] = float(p_values[i])
            out.append(row)
        return out

    return {
        "format": MANIFEST_FORMAT,
        "model": model.label,
        "c_name": c_name,
        "layout": model.layout,
        "description": model.description,
        "functions": {role: functions[role].name() for role in ROLES},
        "derivatives": [functions[f"jac_{role}"].name() for role in DIFFERENTIABLE],
        "library": files["library"].name if "library" in files else None,
        "compiler": compiler,
        "dt": float(dt),
        "states": rows("states"),
        "controls": rows("controls"),
        "parameters": rows("parameters", with_default=True),
        "outputs": rows("outputs"),
        "operating_point": point,
        "casadi_version": ca.__version__,
        "ocp_version": _ocp_version(),
    }


def _ocp_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("ocp-flight")
    except PackageNotFoundError:
        return "unknown"
