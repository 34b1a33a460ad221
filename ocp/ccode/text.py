"""Text of the generated files other than CasADi's own C: the names header with index macros, and
the example program (``main.c``) with its ``Makefile``."""

from __future__ import annotations

from string import Template

import numpy as np

from ocp.ccode.identifiers import c_identifier
from ocp.core.errors import CodegenError
from ocp.core.limits import MAX_TIME_SAMPLES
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


def _comment(text: str) -> str:
    return " ".join(str(text).replace("*/", "* /").split())


def _c_string(text: str) -> str:
    return '"' + str(text).replace("\\", "\\\\").replace('"', '\\"') + '"'


def _c_number(value: float) -> str:
    return repr(float(value))


def names_header(model: Model, c_name: str, macros, p_values: np.ndarray, dt: float) -> str:
    """The ``<c_name>_names.h`` text: index macros, counts, units, parameter defaults."""
    prefix = c_name.upper()
    guard = f"{prefix}_NAMES_H"
    lines = [
        f"/* {c_name}_names.h: names, units and indices of the C functions generated for model '{model.name}'.",
        f" * {_comment(model.description)}",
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
                f"#define {macro:<{width}} {i:>3}  /* {var.name} [{var.unit}] {_comment(var.description)} */"
            )
        lines.append("")
    lines.append("/* parameter values the code was generated for (defaults, with overrides applied) */")
    for var, value in zip(model.parameters, p_values, strict=True):
        macro = macros["parameters"][var.name] + "_DEFAULT"
        lines.append(f"#define {macro:<{width + 8}} {_c_number(value)}  /* {var.unit} */")
    if len(model.parameters):
        lines.append(f"#define {prefix}_PARAMETER_DEFAULTS {{{', '.join(_c_number(v) for v in p_values)}}}")
    lines += [
        "",
        f"/* RK4 step of {c_name}_rk4_step used by the example (s) */",
        f"#define {prefix}_RK4_DT {_c_number(dt)}",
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
            lines.append(
                f"#define {prefix}_{label}_NAMES {{{', '.join(_c_string(n) for n in schema.names)}}}"
            )
            lines.append(
                f"#define {prefix}_{label}_UNITS {{{', '.join(_c_string(u) for u in schema.units)}}}"
            )
    lines += ["", f"#endif /* {guard} */", ""]
    return "\n".join(lines)


def example_main(
    model: Model, c_name: str, macros, point: dict, p_values, dt: float, duration: float, trim: bool = False
) -> str:
    """``main.c``: simulate from ``point`` with the generated RK4 step and print CSV, or ``--bench``
    (with ``trim``, the generated trim solver is timed too, at level flight of the point's speed and
    altitude)."""
    prefix = c_name.upper()
    x = model.state_array(point["state"])
    u = model.control_array(point["controls"])

    def initializer(schema, values, attr):
        if not len(schema):
            return "  0.0  /* (none) */"
        rows = []
        for var, value in zip(schema, values, strict=True):
            rows.append(f"  {_c_number(value)},  /* {macros[attr][var.name]}: {var.name} [{var.unit}] */")
        return "\n".join(rows)

    from ocp.ccode.trim_solver import trim_bench_code

    units = {v.name: v.unit for s in (model.states, model.controls, model.outputs) for v in s}
    columns = [*model.state_names, *model.control_names, *model.output_names]
    header = ",".join(["time [s]"] + [f"{n} [{units[n]}]" for n in columns])
    return _MAIN_C.substitute(
        c=c_name,
        C=prefix,
        model=model.label,
        source=_comment(point["source"]),
        x_init=initializer(model.states, x, "states"),
        u_init=initializer(model.controls, u, "controls"),
        p_init=initializer(model.parameters, p_values, "parameters"),
        nx=max(len(model.states), 1),
        nu=max(len(model.controls), 1),
        np=max(len(model.parameters), 1),
        ny=max(len(model.outputs), 1),
        nab=max(len(model.states) * len(model.states), 1),
        nbb=max(len(model.states) * len(model.controls), 1),
        duration=_c_number(duration),
        max_steps=MAX_TIME_SAMPLES,
        header=_c_string(header),
        trim_decl=trim_bench_code(model, c_name, x, _c_number) if trim else "",
        trim_call="  if (bench_trim(calls / 100 + 1)) return 1;\n" if trim else "",
    )  # fmt: skip


def example_makefile(c_name: str) -> str:
    return _MAKEFILE.substitute(c=c_name)


_MAKEFILE = Template(
    """\
# Build the ${c} example program and shared library (generated by ocp codegen).
#   make            builds ./${c}_sim
#   make run        simulates from the embedded operating point and prints CSV
#   make bench      nanoseconds per call of each generated function
#   make lib${c}.so   the shared library (for casadi.external / ocp.load_compiled)
CC ?= cc
CFLAGS ?= -O3
LDLIBS = -lm

all: ${c}_sim

${c}_sim: main.c ${c}.c ${c}.h ${c}_names.h
\t$$(CC) $$(CFLAGS) -o $$@ main.c ${c}.c $$(LDLIBS)

lib${c}.so: ${c}.c ${c}.h
\t$$(CC) $$(CFLAGS) -fPIC -shared -o $$@ ${c}.c $$(LDLIBS)

run: ${c}_sim
\t./${c}_sim

bench: ${c}_sim
\t./${c}_sim --bench

clean:
\trm -f ${c}_sim

.PHONY: all run bench clean
"""
)

_MAIN_C = Template(
    """\
/* ${c} example (generated by ocp codegen for model '${model}').
 *
 * Simulates from the operating point below (${source}) with the generated RK4 step
 * ${c}_rk4_step, the controls held constant, and prints CSV: time, states, controls, outputs (SI).
 *
 *   ./${c}_sim [--duration SECONDS] [--dt SECONDS] > ${c}.csv
 *   ./${c}_sim --bench [CALLS]    nanoseconds per call of each generated function (CSV)
 *
 * The generated functions use caller-provided work memory (struct work below, sized at compile
 * time from the *_SZ_* macros of ${c}.h); they allocate nothing and keep no state.
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "${c}.h"
#include "${c}_names.h"

/* operating point (SI), embedded when the code was generated */
static const casadi_real x_start[${nx}] = {
${x_init}
};
static const casadi_real u_hold[${nu}] = {
${u_init}
};
static const casadi_real p_values[${np}] = {
${p_init}
};

#define MAX2(a, b) ((a) > (b) ? (a) : (b))
#define MAX4(a, b, c, d) MAX2(MAX2(a, b), MAX2(c, d))
#define SZ_ARG MAX4(${c}_dynamics_SZ_ARG, ${c}_jacobian_SZ_ARG, ${c}_outputs_SZ_ARG, ${c}_rk4_step_SZ_ARG)
#define SZ_RES MAX4(${c}_dynamics_SZ_RES, ${c}_jacobian_SZ_RES, ${c}_outputs_SZ_RES, ${c}_rk4_step_SZ_RES)
#define SZ_IW MAX4(${c}_dynamics_SZ_IW, ${c}_jacobian_SZ_IW, ${c}_outputs_SZ_IW, ${c}_rk4_step_SZ_IW)
#define SZ_W MAX4(${c}_dynamics_SZ_W, ${c}_jacobian_SZ_W, ${c}_outputs_SZ_W, ${c}_rk4_step_SZ_W)

/* work memory of one caller; one struct per thread for concurrent calls */
struct work {
  const casadi_real* arg[SZ_ARG];
  casadi_real* res[SZ_RES];
  casadi_int iw[SZ_IW + 1];
  casadi_real w[SZ_W + 1];
};

typedef int (*generated_fn)(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);

struct entry {
  const char* name;
  generated_fn fn;
  int (*checkout)(void);
  void (*release)(int);
  void (*incref)(void);
  void (*decref)(void);
};

#define ENTRY(f) {#f, f, f##_checkout, f##_release, f##_incref, f##_decref}
static const struct entry functions[4] = {
  ENTRY(${c}_dynamics), ENTRY(${c}_jacobian), ENTRY(${c}_outputs), ENTRY(${c}_rk4_step)
};
enum { DYNAMICS, JACOBIAN, OUTPUTS, RK4_STEP };

static casadi_real xdot[${nx}], jac_a[${nab}], jac_b[${nbb}], y[${ny}];

/* point the argument and result arrays of function k at the right buffers */
static void bind(struct work* m, int k, const casadi_real* x, casadi_real* dt, casadi_real* x_next) {
  m->arg[0] = x;
  m->arg[1] = u_hold;
  m->arg[2] = p_values;
  m->arg[3] = dt;
  switch (k) {
    case DYNAMICS: m->res[0] = xdot; break;
    case JACOBIAN: m->res[0] = jac_a; m->res[1] = jac_b; break;
    case OUTPUTS: m->res[0] = y; break;
    default: m->res[0] = x_next; break;
  }
}

static int call(struct work* m, int k, int mem) {
  return functions[k].fn(m->arg, m->res, m->iw, m->w, mem);
}

static void print_row(double t, const casadi_real* x) {
  int i;
  printf("%.17g", t);
  for (i = 0; i < ${C}_NX; ++i) printf(",%.17g", x[i]);
  for (i = 0; i < ${C}_NU; ++i) printf(",%.17g", u_hold[i]);
  for (i = 0; i < ${C}_NY; ++i) printf(",%.17g", y[i]);
  printf("\\n");
}

static int simulate(double duration, double dt_request, int* mem) {
  struct work m;
  casadi_real x[${nx}], x_next[${nx}], h;
  long steps = (long)floor(duration / dt_request + 0.5), k;
  int i;
  if (steps < 1) steps = 1;
  h = duration / (double)steps;
  for (i = 0; i < ${C}_NX; ++i) x[i] = x_start[i];
  puts(${header});
  for (k = 0; k <= steps; ++k) {
    bind(&m, OUTPUTS, x, &h, x_next);
    if (call(&m, OUTPUTS, mem[OUTPUTS])) return 1;
    print_row((double)k * h, x);
    if (k == steps) break;
    bind(&m, RK4_STEP, x, &h, x_next);
    if (call(&m, RK4_STEP, mem[RK4_STEP])) return 1;
    for (i = 0; i < ${C}_NX; ++i) x[i] = x_next[i];
  }
  return 0;
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int compare(const void* a, const void* b) {
  double d = *(const double*)a - *(const double*)b;
  return (d > 0) - (d < 0);
}

${trim_decl}/* median over 5 rounds of `calls` calls of each function, in ns per call */
static int bench(long calls, int* mem) {
  struct work m;
  casadi_real x_next[${nx}], h = ${C}_RK4_DT;
  volatile casadi_real sink = 0;
  double rounds[5];
  int k, r;
  long i;
  printf("function,calls,ns_per_call\\n");
  for (k = 0; k < 4; ++k) {
    bind(&m, k, x_start, &h, x_next);
    for (i = 0; i < calls / 10 + 1; ++i) call(&m, k, mem[k]);
    for (r = 0; r < 5; ++r) {
      double t0 = now_s();
      for (i = 0; i < calls; ++i) {
        if (call(&m, k, mem[k])) return 1;
      }
      rounds[r] = (now_s() - t0) / (double)calls * 1e9;
      sink += m.res[0][0];
    }
    qsort(rounds, 5, sizeof rounds[0], compare);
    printf("%s,%ld,%.2f\\n", functions[k].name, calls, rounds[2]);
  }
${trim_call}  (void)sink;
  return 0;
}

static int usage(FILE* out, const char* program, int status) {
  fprintf(out, "usage: %s [--duration SECONDS] [--dt SECONDS] | --bench [CALLS]\\n", program);
  return status;
}

/* one line naming the argument that is wrong and what it takes; exit status 2 */
static int bad_argument(const char* program, const char* flag, const char* wanted, const char* got) {
  fprintf(stderr, "%s: %s takes %s, got '%s' (%s --help)\\n", program, flag, wanted, got, program);
  return 2;
}

/* a positive finite number: the whole text, nothing after it */
static int positive_number(const char* text, double* value) {
  char* end;
  *value = strtod(text, &end);
  return end != text && *end == '\\0' && isfinite(*value) && *value > 0;
}

int main(int argc, char* argv[]) {
  double duration = ${duration}, dt = ${C}_RK4_DT, count;
  long calls = 0;
  int mem[4], k, i, status;
  for (i = 1; i < argc; ++i) {
    const char* next = i + 1 < argc ? argv[i + 1] : "nothing";
    if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
      return usage(stdout, argv[0], 0);
    } else if (strcmp(argv[i], "--duration") == 0) {
      if (!positive_number(next, &duration)) return bad_argument(argv[0], "--duration", "a positive number of seconds", next);
      ++i;
    } else if (strcmp(argv[i], "--dt") == 0) {
      if (!positive_number(next, &dt)) return bad_argument(argv[0], "--dt", "a positive number of seconds", next);
      ++i;
    } else if (strcmp(argv[i], "--bench") == 0) {
      calls = 100000;
      if (i + 1 < argc && argv[i + 1][0] != '-') {
        if (!positive_number(next, &count) || count != floor(count) || count > 1e12)
          return bad_argument(argv[0], "--bench", "a whole number of calls (1 to 1e12)", next);
        calls = (long)count;
        ++i;
      }
    } else {
      fprintf(stderr, "%s: unknown argument '%s'; ", argv[0], argv[i]);
      return usage(stderr, argv[0], 2);
    }
  }
  if (!calls && !(duration / dt <= ${max_steps})) {
    fprintf(stderr, "%s: --duration %g s in steps of --dt %g s is more than ${max_steps} steps; "
            "give a shorter duration or a larger step\\n", argv[0], duration, dt);
    return 2;
  }
  for (k = 0; k < 4; ++k) {
    functions[k].incref();
    mem[k] = functions[k].checkout();
  }
  status = calls ? bench(calls, mem) : simulate(duration, dt, mem);
  for (k = 0; k < 4; ++k) {
    functions[k].release(mem[k]);
    functions[k].decref();
  }
  if (status) fprintf(stderr, "%s: a generated function reported an error\\n", argv[0]);
  return status;
}
"""
)
