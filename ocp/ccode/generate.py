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

Generation happens in a temporary folder beside the output folder, which is renamed into place
(an existing generation renamed aside first) only when everything, including the compilation and
its check, has succeeded, so a failure or an interrupt leaves nothing half-written; a lock beside
the output folder stops a second generation into it (see :mod:`ocp.ccode.staging`).
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from ocp.ccode.compiled import (
    CHECK_POINTS,
    CHECK_TOLERANCE,
    INSTALL_HINT,
    ROLES,
    CompiledModel,
    check_library,
    compile_library,
    find_compiler,
    load_compiled,
    max_scaled_error,
)
from ocp.ccode.example_program import example_main, example_makefile
from ocp.ccode.functions import FILE_ORDER, build_functions, own_files, reference_functions, write_sources
from ocp.ccode.identifiers import c_identifier
from ocp.ccode.manifest import manifest_dict
from ocp.ccode.operating_point import operating_point
from ocp.ccode.staging import Staging, check_out_dir, write_text
from ocp.ccode.text import macro_names, names_header
from ocp.core.errors import CodegenError, InputError, shorten
from ocp.core.files import check_path_name, json_text
from ocp.core.limits import check_time_grid
from ocp.core.model import Model
from ocp.core.registry import as_model
from ocp.core.variables import check_within_limits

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

    def __repr__(self) -> str:
        return f"<CodegenResult {self.model}: {len(self.files)} files in {self.out_dir}>"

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
        if self.check and "trim" in self.check:
            t = self.check["trim"]
            lines.append(
                f"  trim      {self.c_name}_trim checked against ocp.trim at {t['conditions']} conditions "
                f"({t['trimmed']} trimmed, {t['refused']} refused as ocp.trim refuses them): largest scaled "
                f"difference {t['max_scaled_difference']:.2g} (limit 1e-8)"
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
    trim_solver: bool = False,
) -> CodegenResult:
    """Write ``model``'s dynamics, Jacobian, outputs and RK4 step as C into ``out_dir``.

    Raises :class:`~ocp.core.errors.CodegenError` for a missing compiler, an unwritable or non-empty
    folder, or a failed compilation or check; nothing is written then.

    Parameters
    ----------
    model : Model or str
    out_dir : path
        the folder to write; created, or with ``force`` replaced as a whole (other files in it kept)
    parameters : dict of name to value (SI), optional
        replace the parameter defaults written to the names header, the manifest and the example
        (the generated functions take ``p`` as an input all the same)
    dt : float, s, default 0.01
        the RK4 step of the names header and the example
    compile : bool
        build ``lib<model>.so`` with ``$CC`` and check it against CasADi before keeping it
    example : bool
        add ``main.c`` and a ``Makefile``: a program that simulates from an operating point
    force : bool
        write into a non-empty folder: the earlier generation is replaced in one rename, files of
        your own in it are carried over
    trim : True or TrimPoint, optional
        ``True`` adds the trim solver ``<model>_trim(condition, p) -> (x, u, status, residual)``
        (:mod:`ocp.ccode.trim_solver`; checked against ``ocp.trim`` with ``compile``). A TrimPoint
        is the example's operating point (an object with ``.state`` and ``.controls`` dicts, SI;
        its ``.parameters`` become the written values when ``parameters`` is not given); by
        default a trim at the model's default condition, computed at generation time
    trim_solver : bool
        add the trim solver as ``trim=True`` does, while ``trim`` gives the example's operating
        point
    state, controls : dict, optional
        the example's operating point by name instead of (or on top of) ``trim``
    duration : float, s, default 10
        the example's default simulated time
    """
    started = time.perf_counter()
    model = as_model(model)
    for flag, value in (
        ("trim_solver", trim_solver),
        ("compile", compile),
        ("example", example),
        ("force", force),
    ):
        if not isinstance(value, bool):
            raise InputError(f"{flag} must be True or False, got {shorten(repr(value))}")
    if trim is not None and not isinstance(trim, bool) and not hasattr(trim, "state"):
        raise InputError(
            f"trim= needs True, None or an object with .state and .controls dicts by name (SI), got {shorten(repr(trim))}"
        )
    if not example and (state or controls or (trim is not None and not isinstance(trim, bool))):
        raise InputError(
            "state, controls and a trim point give the example's operating point: add example=True (--example)"
        )
    if trim is True:
        trim_solver, trim = True, None
    check_time_grid(duration, dt, "duration", "dt")  # the example program's steps
    model.parameter_array(parameters)  # names and ranges, before anything else
    c_name = c_identifier(model.label).lower()
    if not isinstance(out_dir, str | os.PathLike):
        raise InputError(f"out_dir must be a folder path, got {type(out_dir).__name__}")
    # the folder's problems are CodegenErrors, as check_out_dir's are
    out_dir = check_path_name(
        out_dir, "--out (out_dir)", "folder", f"give a folder such as '{c_name}_c'", CodegenError
    )
    check_out_dir(out_dir, force)
    compiler = find_compiler() if compile else None
    macros = macro_names(model, c_name.upper())
    point = operating_point(model, trim, state, controls, parameters) if example else None
    if point is not None:  # as simulate refuses them (the FMU export checks its start values itself)
        check_within_limits(
            model.states, model.state_array(point["state"]), "the example's initial state", "codegen"
        )
        check_within_limits(
            model.controls, model.control_array(point["controls"]), "the example's control", "codegen"
        )
    if not parameters and point is not None and isinstance(getattr(trim, "parameters", None), Mapping):
        parameters = trim.parameters  # a trim holds for the parameters it was computed with
    p_values = model.parameter_array(parameters)

    functions = build_functions(model, c_name, trim=trim_solver)
    with Staging(out_dir, force) as stage:
        files = write_sources(stage.path, c_name, functions)
        names_text = names_header(model, c_name, macros, p_values, dt)
        files["names"] = write_text(stage.path / f"{c_name}_names.h", names_text)
        check = None
        if compiler is not None:
            files["library"] = compile_library(
                stage.path / f"{c_name}.c", stage.path / f"lib{c_name}.so", compiler
            )
            center = (
                (model.state_array(point["state"]), model.control_array(point["controls"])) if point else None
            )
            reference = reference_functions(model, c_name, functions)
            check = check_library(model, reference, files["library"], p_values, center)
            if trim_solver:
                from ocp.ccode.trim_solver import check_compiled_trim

                speed = point["state"]["V"] if point is not None and "V" in point["state"] else None
                check["trim"] = check_compiled_trim(model, c_name, files["library"], p_values, speed)
        if point is not None:
            files["example"] = write_text(
                stage.path / "main.c",
                example_main(model, c_name, macros, point, p_values, dt, duration, trim=trim_solver),
            )
            files["makefile"] = write_text(stage.path / "Makefile", example_makefile(c_name))
        manifest = manifest_dict(model, c_name, macros, functions, p_values, dt, point, files, compiler)
        if trim_solver:
            from ocp.ccode.trim_solver import manifest_entry

            manifest["trim"] = manifest_entry(functions["trim"])
        files["manifest"] = write_text(stage.path / f"{c_name}_manifest.json", json_text(manifest) + "\n")
        stage.commit(own_files(c_name))
    final = {role: out_dir / path.name for role, path in files.items()}
    return CodegenResult(
        model=model.label,
        c_name=c_name,
        out_dir=out_dir,
        files=dict(sorted(final.items(), key=lambda kv: FILE_ORDER.index(kv[0]))),
        functions={role: f.name() for role, f in functions.items() if role in (*ROLES, "trim")},
        dt=float(dt),
        parameters=model.parameters.to_dict(p_values),
        operating_point=point,
        check=check,
        compiler=compiler,
        wall_time_s=time.perf_counter() - started,
    )
