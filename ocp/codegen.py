"""C code generation: a model's dynamics as plain C, compiled and checked against CasADi.

:func:`codegen` writes, into one folder (``c`` is the model name as a C identifier):

* ``c.c`` and ``c.h``: CasADi-generated C with the functions

  - ``c_dynamics(x, u, p) -> xdot``: the state derivative (SI units);
  - ``c_jacobian(x, u, p) -> A, B``: ``A = d xdot/dx`` (nx by nx) and ``B = d xdot/du`` (nx by nu),
    dense and column-major, ``A[i + nx*j] = d xdot_i / d x_j``;
  - ``c_outputs(x, u, p) -> y``: the model's output functions;
  - ``c_rk4_step(x, u, p, dt) -> x_next``: one classical Runge-Kutta step of ``dt`` seconds with
    ``u`` held over the step (the same step as ``ocp.simulate(..., method="rk4")``);
  - ``jac_c_dynamics`` and ``jac_c_outputs``: the Jacobians CasADi asks for when it differentiates
    the loaded library (``casadi.external``), e.g. inside CVODES.

  All follow CasADi's generated-code calling convention ``int f(const casadi_real** arg,
  casadi_real** res, casadi_int* iw, casadi_real* w, int mem)`` with ``f_work`` (work sizes),
  ``f_n_in``, ``f_sparsity_in`` and the other meta functions, and the ``f_SZ_ARG``,
  ``f_SZ_RES``, ``f_SZ_IW`` and ``f_SZ_W`` macros in the header for statically sized work memory.

* ``c_names.h``: index macros for every state, control, parameter and output
  (``BEAVER_X_V``, ``BEAVER_U_ELEVATOR``, ``BEAVER_P_MASS``, ``BEAVER_Y_MACH``), the counts
  (``BEAVER_NX``...), units and descriptions in comments, the parameter values the code was generated
  for (``BEAVER_P_MASS_DEFAULT``, ``BEAVER_PARAMETER_DEFAULTS``) and the RK4 step ``BEAVER_RK4_DT``.
* ``c_manifest.json``: names, units, parameter values and function names, read back by
  :func:`load_compiled`.
* with ``compile=True``: ``libc.so``, built with ``$CC`` (default ``cc``) ``-O3 -fPIC -shared`` plus
  ``$CFLAGS``, then loaded and compared with the CasADi functions at random points around the
  operating point before anything is written.
* with ``example=True``: ``main.c`` and a ``Makefile``: a program that simulates from an operating
  point embedded as constants (a trim computed at generation time) with the generated RK4 step and
  prints CSV, or with ``--bench`` prints nanoseconds per call of each generated function.

Reentrancy: the code is generated with ``with_mem`` off, so the functions keep no state. They use
only their arguments, the caller's work arrays ``iw``/``w`` and the stack; the only static data are
``static const`` sparsity patterns and constants (read-only). ``checkout``/``release``/``incref``/
``decref`` are no-ops kept for the protocol. So any number of threads may call them at once, each
with its own work arrays, and nothing is allocated (no ``malloc``). Compile with
``-Dcasadi_real=float`` for single precision or ``-Dcasadi_int=int`` for 32-bit indices (such a
library can no longer be loaded by ``casadi.external``, which needs ``double`` and ``long long``).

Generation happens in a temporary folder that is moved into place only when everything, including
the compilation and its check, has succeeded, so a failure leaves nothing half-written.
"""

from __future__ import annotations

import importlib
import importlib.util
import json
import math
import os
import secrets
import shutil
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import casadi as ca

from .codegen_text import _macro_names, c_identifier, example_main, example_makefile, names_header
from .compiled import (
    CHECK_POINTS,
    CHECK_TOLERANCE,
    DIFFERENTIABLE,
    INSTALL_HINT,
    MANIFEST_FORMAT,
    ROLES,
    CompiledModel,
    check_library,
    compile_library,
    find_compiler,
    load_compiled,
    max_scaled_error,
)
from .errors import CodegenError, InputError, OcpError
from .model import Model
from .simulate import rk4_step_function

__all__ = [
    "CHECK_POINTS",
    "CHECK_TOLERANCE",
    "INSTALL_HINT",
    "CodegenResult",
    "CompiledModel",
    "build_functions",
    "c_identifier",
    "check_library",
    "codegen",
    "compile_library",
    "find_compiler",
    "load_compiled",
    "max_scaled_error",
    "names_header",
]


# --------------------------------------------------------------------------------------------------
# results


@dataclass
class CodegenResult:
    """What :func:`codegen` wrote. ``files`` maps a role ("source", "header", "names", "manifest",
    "library", "example", "makefile") to its path; ``functions`` maps a role ("dynamics",
    "jacobian", "outputs", "rk4_step") to its C name. ``dt`` is the RK4 step (s) written to the
    names header and the example; ``operating_point`` the example's state and controls (SI)."""

    model: str
    c_name: str
    out_dir: Path
    files: dict[str, Path]
    functions: dict[str, str]
    dt: float
    parameters: dict[str, float]
    operating_point: dict | None
    check: dict | None
    compiler: list[str] | None
    wall_time_s: float

    @property
    def library(self) -> Path | None:
        return self.files.get("library")

    def to_dict(self) -> dict:
        return {
            "model": self.model,
            "c_name": self.c_name,
            "out_dir": str(self.out_dir),
            "files": {k: str(v) for k, v in self.files.items()},
            "functions": dict(self.functions),
            "dt": self.dt,
            "parameters": dict(self.parameters),
            "operating_point": self.operating_point,
            "check": self.check,
            "compiler": self.compiler,
            "wall_time_s": self.wall_time_s,
        }

    def report(self) -> str:
        lines = [f"{self.model}: C code in {self.out_dir} ({self.wall_time_s:.2f} s)"]
        for role, path in self.files.items():
            lines.append(f"  {role:<9} {path}")
        lines.append("  functions " + ", ".join(self.functions.values()))
        if self.check:
            lines.append(
                f"  checked against CasADi at {self.check['points']} points: largest relative error "
                f"{max(self.check['max_error'].values()):.2g} (tolerance {self.check['tolerance']:g})"
            )
        if "example" in self.files:
            src = self.operating_point["source"] if self.operating_point else ""
            lines.append(f"  run       cd {self.out_dir} && make && ./{self.c_name}_sim  (starts from {src})")
        return "\n".join(lines)

    __str__ = report


# --------------------------------------------------------------------------------------------------
# generation


def codegen(
    model: Model | str,
    out_dir: str | Path,
    *,
    parameters: Mapping[str, float] | None = None,
    dt: float = 0.01,
    compile: bool = False,
    example: bool = False,
    force: bool = False,
    trim=None,
    state: Mapping[str, float] | None = None,
    controls: Mapping[str, float] | None = None,
    duration: float = 10.0,
) -> CodegenResult:
    """Write ``model``'s dynamics, Jacobian, outputs and RK4 step as C into ``out_dir``.

    ``model``: a :class:`~ocp.model.Model` or a registered name. ``parameters``: values (SI) that
    replace the parameter defaults written to the names header, the manifest and the example (the
    generated functions take ``p`` as an input all the same). ``dt``: the RK4 step (s) of the names
    header and the example. ``compile``: build ``lib<model>.so`` with ``$CC`` and check it against
    CasADi. ``example``: add ``main.c`` and a ``Makefile``; the example starts from ``trim`` (an
    object with ``.state`` and ``.controls`` dicts, SI), or from ``state``/``controls`` given here
    (missing names take the model's defaults), or, when neither is given, from the trim that
    ``ocp.trim.trim`` computes for the model's default condition, or the model's default state and
    controls where the trim module is not available (a given trim's own ``.parameters``, if it has
    them and ``parameters`` is not given, become the written parameter values). ``duration``: the
    example's default simulated time (s). ``force``: write into a non-empty folder, replacing the
    files of an earlier generation (other files stay). Raises :class:`~ocp.errors.CodegenError` for
    a missing compiler, an unwritable or non-empty folder, or a failed compilation or check; nothing
    is written then.
    """
    started = time.perf_counter()
    model = _as_model(model)
    for what, value in (("dt", dt), ("duration", duration)):
        if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
            raise InputError(f"{what} must be a positive finite number of seconds, got {value!r}")
    model.parameter_array(parameters)  # names and ranges, before anything else
    c_name = c_identifier(model.name).lower()
    out_dir = Path(out_dir)
    _check_out_dir(out_dir, force)
    compiler = find_compiler() if compile else None
    macros = _macro_names(model, c_name.upper())
    point = _operating_point(model, trim, state, controls, parameters) if example else None
    if not parameters and point is not None and isinstance(getattr(trim, "parameters", None), Mapping):
        parameters = trim.parameters  # a trim holds for the parameters it was computed with
    p_values = model.parameter_array(parameters)

    functions = build_functions(model, c_name)
    with _Staging(out_dir) as stage:
        files = _write_sources(stage.path, c_name, functions)
        names_text = names_header(model, c_name, macros, p_values, dt)
        files["names"] = _write(stage.path / f"{c_name}_names.h", names_text)
        check = None
        if compiler is not None:
            files["library"] = compile_library(
                stage.path / f"{c_name}.c", stage.path / f"lib{c_name}.so", compiler
            )
            center = (
                (model.state_array(point["state"]), model.control_array(point["controls"])) if point else None
            )
            check = check_library(model, functions, files["library"], p_values, center)
        if point is not None:
            files["example"] = _write(
                stage.path / "main.c", example_main(model, c_name, macros, point, p_values, dt, duration)
            )
            files["makefile"] = _write(stage.path / "Makefile", example_makefile(c_name))
        manifest = _manifest(model, c_name, macros, functions, p_values, dt, point, files, compiler)
        files["manifest"] = _write(
            stage.path / f"{c_name}_manifest.json", json.dumps(manifest, indent=2) + "\n"
        )
        stage.commit(own_files(c_name))
    final = {role: out_dir / path.name for role, path in files.items()}
    return CodegenResult(
        model=model.name,
        c_name=c_name,
        out_dir=out_dir,
        files=dict(sorted(final.items(), key=lambda kv: _FILE_ORDER.index(kv[0]))),
        functions={role: f.name() for role, f in functions.items() if role in ROLES},
        dt=float(dt),
        parameters=model.parameters.to_dict(p_values),
        operating_point=point,
        check=check,
        compiler=compiler,
        wall_time_s=time.perf_counter() - started,
    )


_FILE_ORDER = ("source", "header", "names", "manifest", "library", "example", "makefile")


def own_files(c_name: str) -> tuple[str, ...]:
    """Every file a generation may write (or the example's Makefile builds) in the output folder."""
    return (
        f"{c_name}.c", f"{c_name}.h", f"{c_name}_names.h", f"{c_name}_manifest.json",
        f"lib{c_name}.so", "main.c", "Makefile", f"{c_name}_sim",
    )  # fmt: skip


def build_functions(model: Model, c_name: str) -> dict[str, ca.Function]:
    """The CasADi Functions that are generated, by role, named ``<c_name>_<role>``; plus the
    Jacobians of the DIFFERENTIABLE ones under ``jac_<role>``."""
    sym = model.symbol_type
    nx, nu, np_ = len(model.states), len(model.controls), len(model.parameters)
    x = _input_symbol(sym, model.states.names, "x")
    u = _input_symbol(sym, model.controls.names, "u")
    p = _input_symbol(sym, model.parameters.names, "p")
    dt = sym.sym("dt")
    xdot = model.dynamics(x, u, p)
    y = model.output_function(x, u, p)
    step = rk4_step_function(model.dynamics, nx, nu, np_, sym)
    opts = {"cse": True}
    xup = ["x", "u", "p"]
    out = {
        "dynamics": ca.Function(f"{c_name}_dynamics", [x, u, p], [xdot], xup, ["xdot"], opts),
        "jacobian": ca.Function(
            f"{c_name}_jacobian",
            [x, u, p],
            [ca.densify(ca.jacobian(xdot, x)), ca.densify(ca.jacobian(xdot, u))],
            xup,
            ["A", "B"],
            opts,
        ),
        "outputs": ca.Function(f"{c_name}_outputs", [x, u, p], [y], xup, ["y"], opts),
        "rk4_step": ca.Function(
            f"{c_name}_rk4_step", [x, u, p, dt], [step(x, u, p, dt)], [*xup, "dt"], ["x_next"], opts
        ),
    }
    for role in DIFFERENTIABLE:
        out[f"jac_{role}"] = out[role].jacobian()
    return out


def _input_symbol(sym, names: list[str], vector_name: str):
    if not names:
        return sym(0, 1)
    if sym is ca.SX:
        return ca.vertcat(*[ca.SX.sym(n) for n in names])
    return sym.sym(vector_name, len(names))


def _write_sources(folder: Path, c_name: str, functions: dict[str, ca.Function]) -> dict[str, Path]:
    cg = ca.CodeGenerator(f"{c_name}.c", {"with_header": True, "with_mem": False, "casadi_real": "double"})
    for f in functions.values():
        cg.add(f)
    cg.generate(str(folder) + os.sep)
    source, header = folder / f"{c_name}.c", folder / f"{c_name}.h"
    banner = _source_banner(c_name, functions)
    for path in (source, header):
        path.write_text(banner + path.read_text())
    return {"source": source, "header": header}


def _source_banner(c_name: str, functions: dict[str, ca.Function]) -> str:
    lines = [
        f"/* {c_name}: generated by ocp codegen. Functions (CasADi calling convention):",
        " *   int f(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);",
        " * arg[i] points to input i, res[i] to output i (dense, column-major); iw and w are caller-",
        " * provided work arrays of f_SZ_IW and f_SZ_W elements (f_work() returns the same sizes).",
        " * Reentrant: no static state and no allocation; mem may be 0 (checkout/release are no-ops).",
        " *",
    ]
    for f in functions.values():
        ins = ", ".join(f"{f.name_in(i)}[{f.size1_in(i)}x{f.size2_in(i)}]" for i in range(f.n_in()))
        outs = ", ".join(f"{f.name_out(i)}[{f.size1_out(i)}x{f.size2_out(i)}]" for i in range(f.n_out()))
        lines.append(f" *   {f.name()}({ins}) -> ({outs})")
    lines += [f" * Names, units and indices: {c_name}_names.h", " */", ""]
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------------
# compiler


def _manifest(model, c_name, macros, functions, p_values, dt, point, files, compiler) -> dict:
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
        "model": model.name,
        "c_name": c_name,
        "layout": getattr(model, "layout", None),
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


# --------------------------------------------------------------------------------------------------
# operating point of the example


def trim_function():
    """The trim routine used when no operating point is given: ``ocp.trim.trim`` where that module
    provides it, else None (the example then starts from the model's default state and controls)."""
    if importlib.util.find_spec("ocp.trim") is None:
        return None
    return getattr(importlib.import_module("ocp.trim"), "trim", None)


def _operating_point(model: Model, trim, state, controls, parameters) -> dict:
    if trim is None and state is None and controls is None:
        trim_fn = trim_function()
        if trim_fn is None:
            source = "the model's default state and controls (no trim module)"
        else:
            try:
                trim = trim_fn(model, parameters=dict(parameters)) if parameters else trim_fn(model)
            except OcpError as exc:
                raise CodegenError(
                    f"the example starts from a trim of '{model.name}' at its default condition, which "
                    f"failed: {exc}; give the example's state and controls (state=, controls= or "
                    "--state/--control) or trim="
                ) from None
            if getattr(trim, "success", True) is False:
                raise CodegenError(
                    f"the example needs a trim point, and the trim of '{model.name}' at its default "
                    f"condition failed ({getattr(trim, 'status', 'no status')}); give state= and "
                    "controls= (--state/--control) or trim="
                )
            source = "trim at the default condition, computed at generation"
    elif trim is not None:
        source = "the given trim point"
    else:
        source = "the given state and controls"
    base_x = base_u = None
    if trim is not None:
        if not (
            isinstance(getattr(trim, "state", None), Mapping)
            and isinstance(getattr(trim, "controls", None), Mapping)
        ):
            raise InputError("trim= needs an object with .state and .controls dicts by name (SI)")
        base_x = model.state_array(trim.state)
        base_u = model.control_array(trim.controls)
    x = model.state_array(state or {}, base_x)
    u = model.control_array(controls or {}, base_u)
    if trim is not None and (state or controls):
        source += ", with the given state and controls"
    return {"source": source, "state": model.states.to_dict(x), "controls": model.controls.to_dict(u)}


def _as_model(model) -> Model:
    if isinstance(model, Model):
        return model
    if isinstance(model, str):
        from . import load_model

        return load_model(model)
    raise InputError(f"model must be an ocp Model or a model name, got {type(model).__name__}")


# --------------------------------------------------------------------------------------------------
# the output folder


def _check_out_dir(out_dir: Path, force: bool) -> None:
    if out_dir.exists():
        if not out_dir.is_dir():
            raise CodegenError(f"output folder '{out_dir}' is a file; give a folder")
        if not force and any(out_dir.iterdir()):
            raise CodegenError(
                f"output folder '{out_dir}' is not empty; use --force (force=True) to replace the "
                "generated files in it, or choose a new folder"
            )
    else:
        parent = out_dir.parent
        if not parent.is_dir():
            raise CodegenError(f"output folder '{out_dir}': folder '{parent}' does not exist")


class _Staging:
    """A temporary folder beside (or, for an existing folder, inside) the output folder. ``commit``
    moves its files into place; leaving the block without ``commit`` removes it."""

    def __init__(self, out_dir: Path):
        self.out_dir = out_dir
        self.path: Path | None = None

    def __enter__(self) -> _Staging:
        base = self.out_dir if self.out_dir.is_dir() else self.out_dir.parent
        for _ in range(100):
            path = base / f".ocp-codegen-{secrets.token_hex(6)}"
            try:
                os.mkdir(path)  # the user's umask applies, as for any folder they create
            except FileExistsError:
                continue
            except OSError as exc:
                where = f"output folder '{self.out_dir}'" if base == self.out_dir else f"folder '{base}'"
                raise CodegenError(f"cannot write to the {where}: {exc.strerror}") from None
            self.path = path
            return self
        raise CodegenError(f"cannot create a temporary folder in '{base}'")

    def commit(self, own: tuple[str, ...]) -> None:
        assert self.path is not None
        try:
            if not self.out_dir.exists():
                os.rename(self.path, self.out_dir)
            else:
                produced = {p.name for p in self.path.iterdir()}
                for name in own:
                    stale = self.out_dir / name
                    if name not in produced and (stale.is_file() or stale.is_symlink()):
                        stale.unlink()
                for item in self.path.iterdir():
                    os.replace(item, self.out_dir / item.name)
                self.path.rmdir()
        except OSError as exc:
            raise CodegenError(
                f"cannot move the generated files into '{self.out_dir}': {exc.strerror}"
            ) from None
        self.path = None

    def __exit__(self, *exc) -> None:
        if self.path is not None:
            shutil.rmtree(self.path, ignore_errors=True)


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path
