"""The CasADi Functions that become C (dynamics, Jacobian, outputs, RK4 step) and the C sources
CasADi generates from them."""

from __future__ import annotations

import os
from pathlib import Path

import casadi as ca

from ocp.ccode.compiled import DIFFERENTIABLE
from ocp.core.generated_form import generated_form
from ocp.core.model import Model
from ocp.simulation.rk4 import rk4_step_function

FILE_ORDER = ("source", "header", "names", "manifest", "library", "example", "makefile")


def own_files(c_name: str) -> tuple[str, ...]:
    """Every file a generation may write (or the example's Makefile builds) in the output folder."""
    return (
        f"{c_name}.c", f"{c_name}.h", f"{c_name}_names.h", f"{c_name}_manifest.json",
        f"lib{c_name}.so", "main.c", "Makefile", f"{c_name}_sim",
    )  # fmt: skip


def build_functions(
    model: Model, c_name: str, trim: bool = False, generated: bool = True
) -> dict[str, ca.Function]:
    """The CasADi Functions that are generated, by role, named ``<c_name>_<role>``; plus the
    Jacobians of the DIFFERENTIABLE ones under ``jac_<role>``, and with ``trim`` the trim solver
    (:mod:`ocp.ccode.trim_solver`) under ``trim``. They are built from the model's generated form
    (:mod:`ocp.core.generated_form`: tables looked up by index where the model has them), or with
    ``generated=False`` from its own Functions, which the compiled library is checked against."""
    form = generated_form(model) if generated else None
    sym = form.symbol_type if form else model.symbol_type
    dynamics = form.dynamics if form else model.dynamics
    outputs = form.outputs if form else model.output_function
    # the functions that give values evaluate the form made for values (the same values, fewer
    # instructions); the Jacobians differentiate the full form
    value_dynamics = form.value_dynamics if form else dynamics
    value_outputs = form.value_outputs if form else outputs
    nx, nu, np_ = len(model.states), len(model.controls), len(model.parameters)
    x = _input_symbol(sym, model.states.names, "x")
    u = _input_symbol(sym, model.controls.names, "u")
    p = _input_symbol(sym, model.parameters.names, "p")
    dt = sym.sym("dt")
    opts = {"cse": True}
    xup = ["x", "u", "p"]

    def inlined(function, suffix, label):
        # inlined, so that an MX form is one expression (its Jacobian then differentiates the
        # expression instead of a call)
        value = function.call([x, u, p], True, False)[0]
        return value, ca.Function(f"{c_name}_{suffix}", [x, u, p], [value], xup, [label], opts)

    xdot, differentiable_dynamics = inlined(dynamics, "dynamics", "xdot")
    _, differentiable_outputs = inlined(outputs, "outputs", "y")
    jac = ca.densify(ca.jacobian(xdot, ca.vertcat(x, u)))
    step = rk4_step_function(value_dynamics, nx, nu, np_, sym)
    out = {
        "dynamics": differentiable_dynamics
        if value_dynamics is dynamics
        else inlined(value_dynamics, "dynamics", "xdot")[1],
        "jacobian": ca.Function(
            f"{c_name}_jacobian",
            [x, u, p],
            [jac[:, :nx], jac[:, nx:]],
            xup,
            ["A", "B"],
            opts,
        ),
        "outputs": differentiable_outputs
        if value_outputs is outputs
        else inlined(value_outputs, "outputs", "y")[1],
        "rk4_step": ca.Function(
            f"{c_name}_rk4_step", [x, u, p, dt], [step(x, u, p, dt)], [*xup, "dt"], ["x_next"], opts
        ),
    }
    differentiable = {"dynamics": differentiable_dynamics, "outputs": differentiable_outputs}
    for role in DIFFERENTIABLE:
        out[f"jac_{role}"] = differentiable[role].jacobian()
    if trim:
        from ocp.ccode.trim_solver import trim_function

        out["trim"] = trim_function(model, f"{c_name}_trim")
    return out


def reference_functions(
    model: Model, c_name: str, functions: dict[str, ca.Function]
) -> dict[str, ca.Function]:
    """What a library compiled from ``functions`` (:func:`build_functions`) is checked against: the
    model's own Functions, which an indexed generated form must reproduce; ``functions`` itself
    when it was built from them."""
    return build_functions(model, c_name, generated=False) if generated_form(model).indexed else functions


def _input_symbol(sym, names: list[str], vector_name: str):
    if not names:
        return sym(0, 1)
    if sym is ca.SX:
        return ca.vertcat(*[ca.SX.sym(n) for n in names])
    return sym.sym(vector_name, len(names))


def write_sources(folder: Path, c_name: str, functions: dict[str, ca.Function]) -> dict[str, Path]:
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
