"""The trim solver in generated C: ``<model>_trim(condition, p) -> (x, u, status, residual)``, the
coordinated trim of :mod:`ocp.steady.symbolic_trim` (see there for what it solves and how), checked
against ``ocp.trim`` at generation, described in the manifest and timed by the example program.

Inputs: ``condition`` = (speed m/s, altitude m, climb angle rad, turn rate rad/s, heading rad),
``p`` the model's parameters. No allocation, reentrant, in CasADi's calling convention.
"""

from __future__ import annotations

import math
from string import Template

import casadi as ca
import numpy as np

from ocp.core.errors import CodegenError, ModelError
from ocp.core.model import Model
from ocp.steady.symbolic_trim import CONDITION, CONDITION_UNITS
from ocp.steady.symbolic_trim import trim_function as symbolic_trim_function


def trim_function(model: Model, name: str) -> ca.Function:
    """The coordinated trim solver ``name`` of ``model``; CodegenError when it is not square."""
    try:
        return symbolic_trim_function(model, name)
    except ModelError as exc:
        raise CodegenError(f"{exc}; no C trim solver") from None


def check_conditions(
    model: Model, speed: float | None = None
) -> list[tuple[float, float, float, float, float]]:
    """A grid of conditions around ``speed`` (m/s; default the model's reference speed): level,
    climbing, turning, high."""
    V = speed or model.reference_speed or 100.0
    out = []
    for speed in (0.9 * V, V, 1.1 * V):
        for altitude, climb, turn in (
            (0.0, 0.0, 0.0),
            (1000.0, math.radians(3), 0.0),
            (500.0, 0.0, math.radians(3)),
        ):
            out.append((speed, altitude, climb, turn, 0.0))
    return out


def check_compiled_trim(
    model: Model, c_name: str, library, p_values: np.ndarray, speed: float | None = None
) -> dict:
    """Compare the compiled trim solver with ``ocp.trim`` on :func:`check_conditions` about
    ``speed``: where Python trims, the C status is 0 and x, u agree to 1e-8 (scaled by nominal
    values); where Python fails, the C status is 1. Raises CodegenError otherwise, and when
    Python trims none of the conditions (nothing would have been compared)."""
    from ocp.ccode.compiled import load_library
    from ocp.core.errors import CodegenError, TrimError
    from ocp.steady.solver import trim

    compiled = ca.external(f"{c_name}_trim", load_library(library, f"the trim solver of {model.label}"))
    parameters = model.parameters.to_dict(p_values)
    worst, trimmed, refused = 0.0, 0, 0
    scale = np.concatenate([model.states.nominal, model.controls.nominal])
    for condition in check_conditions(model, speed):
        x, u, status, _ = (np.asarray(v).reshape(-1) for v in compiled(condition, p_values))
        try:
            point = trim(model, condition[0], altitude=condition[1], climb_angle=condition[2],
                         turn_rate=condition[3], heading=condition[4], parameters=parameters)  # fmt: skip
        except TrimError:
            point = None
        if point is None:
            if status[0] != 1:
                raise CodegenError(
                    f"the compiled {c_name}_trim reports a trim at {condition} where ocp.trim fails"
                )
            refused += 1
            continue
        if status[0] != 0:
            raise CodegenError(f"the compiled {c_name}_trim fails at {condition} where ocp.trim succeeds")
        expected = np.concatenate(
            [model.states.to_array(point.state), model.controls.to_array(point.controls)]
        )
        worst = max(worst, float(np.max(np.abs(np.concatenate([x, u]) - expected) / scale)))
        trimmed += 1
    if not trimmed:
        V = speed or model.reference_speed or 100.0
        raise CodegenError(
            f"the compiled {c_name}_trim could not be checked: ocp.trim trims {model.label} at none of the "
            f"{refused} check conditions about {V:g} m/s; give an operating point it trims at (--example "
            "with --speed and --altitude, or ocp.codegen(..., trim=<TrimPoint>, trim_solver=True))"
        )
    if worst > 1e-8:
        raise CodegenError(
            f"the compiled {c_name}_trim differs from ocp.trim by {worst:.2e} (scaled; limit 1e-8)"
        )
    return {
        "conditions": trimmed + refused,
        "trimmed": trimmed,
        "refused": refused,
        "max_scaled_difference": worst,
    }


def manifest_entry(function: ca.Function) -> dict:
    """The manifest's description of the trim solver: its name, inputs and outputs with units."""
    return {
        "function": function.name(),
        "inputs": {
            "condition": [f"{n} [{u}]" for n, u in zip(CONDITION, CONDITION_UNITS, strict=True)],
            "p": "parameters",
        },
        "outputs": ["x", "u", "status (0 trimmed, 1 no trim)", "residual (largest steady residual, SI)"],
        "equivalent": "ocp.trim(model, speed, altitude=, climb_angle=, turn_rate=, heading=)",
    }


def trim_bench_code(model: Model, c_name: str, x: np.ndarray, c_number) -> str:
    """The example program's ``bench_trim``: the trim solver timed at level flight of the operating
    point's speed and altitude (``x``, SI)."""
    ix = model.states.index
    condition = (x[ix("V")], x[ix("h")], 0.0, 0.0, x[ix("psi")])
    return _TRIM_BENCH.substitute(
        c=c_name,
        nx=max(len(model.states), 1),
        nu=max(len(model.controls), 1),
        condition=", ".join(c_number(v) for v in condition),
    )


_TRIM_BENCH = Template(
    """\
/* the generated trim solver at level flight of the operating point's speed and altitude:
   condition = (speed m/s, altitude m, climb angle rad, turn rate rad/s, heading rad) */
static const casadi_real trim_condition[5] = {${condition}};

static int bench_trim(long calls) {
  const casadi_real* arg[${c}_trim_SZ_ARG];
  casadi_real* res[${c}_trim_SZ_RES];
  casadi_int iw[${c}_trim_SZ_IW + 1];
  casadi_real w[${c}_trim_SZ_W + 1];
  casadi_real x[${nx}], u[${nu}], status = 1, residual = 0;
  double rounds[5];
  long i;
  int r;
  arg[0] = trim_condition;
  arg[1] = p_values;
  res[0] = x;
  res[1] = u;
  res[2] = &status;
  res[3] = &residual;
  for (r = 0; r < 5; ++r) {
    double t0 = now_s();
    for (i = 0; i < calls; ++i) {
      if (${c}_trim(arg, res, iw, w, 0)) return 1;
    }
    rounds[r] = (now_s() - t0) / (double)calls * 1e9;
  }
  qsort(rounds, 5, sizeof rounds[0], compare);
  printf("%s,%ld,%.2f\\n", "${c}_trim", calls, rounds[2]);
  if (status != 0) {
    fprintf(stderr, "${c}_trim: no trim at the operating point's speed and altitude (status %g)\\n", status);
    return 1;
  }
  return 0;
}

"""
)
