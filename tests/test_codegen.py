"""Generated C against the CasADi functions it came from, the example program against ocp.simulate,
and the bad-input paths of code generation.

Agreement is measured per output component ``i`` (a row of a vector, an entry of a matrix) over the
whole random sample: ``|c - r| <= tol * (|r| + s_i)`` with ``c`` the compiled value, ``r`` the CasADi
value and ``s_i`` the largest ``|r|`` of that component over the sample. That is relative error where
a value is large, and error relative to the component's own scale where it passes through zero (a
component that is exactly zero at every point is compared absolutely).

Tests that compile need a C compiler (``$CC``, default ``cc``); without one they skip, saying what to
install. Nothing else skips.
"""

from __future__ import annotations

import csv
import importlib
import io
import json
import math
import os
import shlex
import shutil
import subprocess
from pathlib import Path
from types import SimpleNamespace

import casadi as ca
import numpy as np
import pytest

import ocp
import ocp.cli
from ocp.ccode import operating_point
from ocp.core.errors import CodegenError, InputError, UnknownNameError
from ocp.simulation.rk4 import rk4_step_function

# the module (ocp.codegen, the attribute, is the function once ocp re-exports it)
cg = importlib.import_module("ocp.ccode.generate")

# one line per model; each is generated, compiled and compared at N_POINTS random points
MODELS = ["beaver", "f16", "linear_aero"]
FUNCTIONS = ["dynamics", "jacobian", "outputs", "rk4_step"]
N_POINTS = 10_000
RTOL = 1e-12

CRUISE = {"V": 45.0, "alpha": 0.1292, "beta": -0.0663, "theta": 0.1095, "h": 609.6}
CRUISE_CONTROLS = {"elevator": -0.0248, "aileron": 0.0388, "rudder": -0.0478}

_CC = shlex.split(os.environ.get("CC", "").strip() or "cc")
needs_cc = pytest.mark.skipif(
    shutil.which(_CC[0]) is None,
    reason=f"no C compiler '{_CC[0]}': install gcc (apt-get install gcc) or set CC",
)
needs_make = pytest.mark.skipif(
    shutil.which("make") is None or shutil.which(_CC[0]) is None,
    reason="the example needs make and a C compiler: install them (apt-get install make gcc)",
)
needs_binutils = pytest.mark.skipif(
    shutil.which("nm") is None or shutil.which(_CC[0]) is None,
    reason="needs nm and a C compiler: install binutils and gcc (apt-get install binutils gcc)",
)


# --------------------------------------------------------------------------------------------------
# helpers


def scaled_error(got, expected) -> float:
    """Largest ``|c - r| / (|r| + s_i)``, see the module docstring. Arrays are (components, points)."""
    got, expected = np.asarray(got, dtype=float), np.asarray(expected, dtype=float)
    assert got.shape == expected.shape
    assert np.all(np.isfinite(expected)), "the reference itself is not finite: resample"
    scale = np.max(np.abs(expected), axis=1, keepdims=True)
    denominator = np.abs(expected) + scale
    diff = np.abs(got - expected)
    assert np.all(np.isfinite(got))
    return float(np.max(np.where(diff == 0, 0.0, diff / np.where(denominator > 0, denominator, 1.0))))


def matrix_components(mapped, rows: int, cols: int, n: int) -> np.ndarray:
    """``map`` stacks n matrices side by side; return (rows*cols components, n points)."""
    arr = np.asarray(mapped, dtype=float).reshape(rows, n, cols)
    return arr.transpose(0, 2, 1).reshape(rows * cols, n)


def sample_range(var) -> tuple[float, float]:
    """The model's declared valid range where it has one; else the default +- the nominal magnitude;
    always inside the hard bounds. Airspeed stays above 20 % of its nominal (f divides by V)."""
    lo, hi = max(var.lower, var.valid_lower), min(var.upper, var.valid_upper)
    if not (math.isfinite(var.valid_lower) and math.isfinite(var.valid_upper)):
        lo, hi = max(lo, var.default - var.nominal), min(hi, var.default + var.nominal)
    if var.name == "V":
        lo = max(lo, 0.2 * var.nominal)
    return lo, hi


def in_envelope_points(model, n: int, seed: int):
    """n random (x, u, p, dt) columns, every state, control and output inside the model's envelope."""
    rng = np.random.default_rng(seed)
    keep: list[np.ndarray] = []
    total = 0
    while total < n:
        m = 2 * n
        X = np.array([rng.uniform(*sample_range(v), m) for v in model.states])
        U = np.array([rng.uniform(*sample_range(v), m) for v in model.controls]).reshape(-1, m)
        P = []
        for v in model.parameters:
            half = 0.1 * (abs(v.default) or v.nominal)
            P.append(rng.uniform(max(v.lower, v.default - half), min(v.upper, v.default + half), m))
        P = np.array(P).reshape(-1, m)
        Y = np.asarray(model.output_function.map(m)(X, U, P))
        ok = np.ones(m, dtype=bool)
        for i, v in enumerate(model.outputs):
            ok &= (Y[i] >= v.valid_lower) & (Y[i] <= v.valid_upper)
        block = np.vstack([X, U, P])[:, ok]
        keep.append(block)
        total += block.shape[1]
    allpts = np.hstack(keep)[:, :n]
    nx, nu = len(model.states), len(model.controls)
    dt = rng.uniform(1e-3, 0.05, (1, n))
    return allpts[:nx], allpts[nx : nx + nu], allpts[nx + nu :], dt


def reference(model, function: str, X, U, P, DT) -> list[np.ndarray]:
    """The CasADi values, each as (components, points)."""
    n = X.shape[1]
    nx, nu = len(model.states), len(model.controls)
    f = model.dynamics.map(n)
    if function == "dynamics":
        return [np.asarray(f(X, U, P))]
    if function == "outputs":
        return [np.asarray(model.output_function.map(n)(X, U, P))]
    if function == "jacobian":
        x, u, p = ca.SX.sym("x", nx), ca.SX.sym("u", nu), ca.SX.sym("p", len(model.parameters))
        xdot = model.dynamics(x, u, p)
        jac = ca.Function("reference_jacobian", [x, u, p], [ca.jacobian(xdot, x), ca.jacobian(xdot, u)])
        A, B = jac.map(n)(X, U, P)
        return [matrix_components(A, nx, nx, n), matrix_components(B, nx, nu, n)]
    # classical RK4 written out here, with the CasADi dynamics
    k1 = np.asarray(f(X, U, P))
    k2 = np.asarray(f(X + DT / 2 * k1, U, P))
    k3 = np.asarray(f(X + DT / 2 * k2, U, P))
    k4 = np.asarray(f(X + DT * k3, U, P))
    return [X + DT / 6 * (k1 + 2 * k2 + 2 * k3 + k4)]


def compiled_values(compiled, model, function: str, X, U, P, DT) -> list[np.ndarray]:
    n = X.shape[1]
    nx, nu = len(model.states), len(model.controls)
    if function == "jacobian":
        A, B = compiled.jacobian.map(n)(X, U, P)
        return [matrix_components(A, nx, nx, n), matrix_components(B, nx, nu, n)]
    if function == "rk4_step":
        return [np.asarray(compiled.rk4_step.map(n)(X, U, P, DT))]
    return [np.asarray(getattr(compiled, function).map(n)(X, U, P))]


def run_cli(capsys, *args):
    """``ocp ARGS`` through the CLI's entry point."""
    try:
        status = ocp.cli.main(list(args))
    except SystemExit as exc:
        status = exc.code
    out, err = capsys.readouterr()
    return status, out, err


def tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


# --------------------------------------------------------------------------------------------------
# compiled functions against CasADi


@pytest.fixture(scope="module", params=MODELS)
def generated(request, tmp_path_factory):
    if shutil.which(_CC[0]) is None:
        pytest.skip(f"no C compiler '{_CC[0]}': install gcc (apt-get install gcc) or set CC")
    model = ocp.load_model(request.param)
    out = tmp_path_factory.mktemp(f"codegen_{request.param}") / "out"
    result = cg.codegen(model, out, compile=True)
    compiled = cg.load_compiled(result.library)
    points = in_envelope_points(model, N_POINTS, seed=7)
    return SimpleNamespace(model=model, result=result, compiled=compiled, points=points)


@pytest.mark.parametrize("function", FUNCTIONS)
def test_compiled_function_equals_casadi_at_random_envelope_points(generated, function):
    model, compiled = generated.model, generated.compiled
    X, U, P, DT = generated.points
    assert X.shape[1] == N_POINTS
    expected = reference(model, function, X, U, P, DT)
    got = compiled_values(compiled, model, function, X, U, P, DT)
    for g, e in zip(got, expected, strict=True):
        error = scaled_error(g, e)
        assert error <= RTOL, f"{model.name} {function}: scaled error {error:.3g}"


def test_load_compiled_recovers_names_units_and_defaults(generated):
    model, compiled = generated.model, generated.compiled
    assert compiled.name == model.name
    assert compiled.state_names == model.state_names
    assert compiled.control_names == model.control_names
    assert compiled.parameter_names == model.parameter_names
    assert compiled.output_names == model.output_names
    assert compiled.units["V"] == "m/s"
    assert compiled.parameter_defaults == model.parameters.default_dict()
    assert compiled.dynamics.name_in() == ["x", "u", "p"]
    assert compiled.rk4_step.name_in() == ["x", "u", "p", "dt"]
    # the same library found from its folder
    assert cg.load_compiled(generated.result.out_dir).state_names == model.state_names


@pytest.fixture(scope="module")
def beaver_library(tmp_path_factory):
    """The Beaver's compiled library (path), generated once for the tests below."""
    if shutil.which(_CC[0]) is None:
        pytest.skip(f"no C compiler '{_CC[0]}': install gcc (apt-get install gcc) or set CC")
    return cg.codegen(
        ocp.load_model("beaver"), tmp_path_factory.mktemp("beaver_lib") / "c", compile=True
    ).library


@pytest.mark.parametrize("method", ["rk4", "cvodes"])
def test_simulate_with_the_compiled_backend_matches_casadi(beaver, beaver_library, method):
    compiled = cg.load_compiled(beaver_library)
    reference_run = ocp.simulate(beaver, 3.0, CRUISE, CRUISE_CONTROLS, method=method, dt=0.02)
    for backend_arg in (compiled, str(beaver_library)):
        run = ocp.simulate(
            beaver,
            3.0,
            CRUISE,
            CRUISE_CONTROLS,
            method=method,
            dt=0.02,
            backend="compiled",
            compiled=backend_arg,
        )
        for name in beaver.state_names:
            a, b = reference_run.states[name], run.states[name]
            assert np.max(np.abs(a - b)) <= 1e-9 * (np.max(np.abs(a)) + 1.0), name


def test_compiled_dynamics_are_differentiable_through_casadi(beaver, beaver_library):
    """CVODES needs Jacobians of the external function; the library carries them."""
    compiled = cg.load_compiled(beaver_library)
    x, u, p = ca.MX.sym("x", 12), ca.MX.sym("u", 6), ca.MX.sym("p", 7)
    jac = ca.Function("j", [x, u, p], [ca.jacobian(compiled.dynamics(x, u, p), x)])
    ref = ca.Function("r", [x, u, p], [ca.jacobian(beaver.dynamics(x, u, p), x)])
    args = (beaver.state_array(CRUISE), beaver.control_array(CRUISE_CONTROLS), beaver.parameter_array())
    assert np.allclose(np.asarray(jac(*args)), np.asarray(ref(*args)), rtol=1e-13, atol=1e-13)


@needs_binutils
def test_generated_code_has_no_writable_static_data_and_no_allocation(generated, tmp_path):
    """Reentrancy: the object file defines no writable data (only read-only constants and code)
    and calls nothing but libm; so concurrent calls with separate work arrays cannot interfere."""
    source = generated.result.files["source"]
    obj = tmp_path / "code.o"
    subprocess.run([*_CC, "-O1", "-c", str(source), "-o", str(obj)], check=True, capture_output=True)
    listing = subprocess.run(["nm", str(obj)], check=True, capture_output=True, text=True).stdout
    symbols = [line.split()[-2:] for line in listing.splitlines() if len(line.split()) >= 2]
    writable = [name for kind, name in symbols if kind in ("b", "B", "d", "D", "C", "G", "g", "S", "s")]
    assert writable == []
    undefined = {name for kind, name in symbols if kind == "U"}
    assert not undefined & {"malloc", "calloc", "realloc", "free", "alloca", "printf", "fprintf", "puts"}
    allowed = {"sin", "cos", "sincos", "tan", "asin", "acos", "atan", "atan2", "sqrt", "pow", "exp", "log"}
    allowed |= {"fabs", "floor", "ceil", "fmin", "fmax", "tanh", "sinh", "cosh", "erf", "fmod", "exp2"}
    allowed |= {"memcpy", "memset", "memmove", "__stack_chk_fail", "_GLOBAL_OFFSET_TABLE_"}
    assert undefined <= allowed, undefined - allowed


def test_threaded_batch_evaluation_equals_serial(generated):
    X, U, P, _ = generated.points
    n = 2000
    f = generated.compiled.dynamics
    serial = np.asarray(f.map(n)(X[:, :n], U[:, :n], P[:, :n]))
    threaded = np.asarray(f.map(n, "thread", 2)(X[:, :n], U[:, :n], P[:, :n]))
    assert np.array_equal(serial, threaded)


# --------------------------------------------------------------------------------------------------
# names header


@needs_cc
def test_names_header_indices_counts_and_overridden_defaults_compile(beaver, tmp_path):
    result = cg.codegen(beaver, tmp_path / "c", parameters={"mass": 2000.0}, dt=0.02)
    names = result.files["names"]
    lines = ["#include <stdio.h>", f'#include "{names.name}"', "int main(void) {"]
    lines.append('  printf("NX %d NU %d NP %d NY %d\\n", BEAVER_NX, BEAVER_NU, BEAVER_NP, BEAVER_NY);')
    for prefix, schema in (
        ("X", beaver.states),
        ("U", beaver.controls),
        ("P", beaver.parameters),
        ("Y", beaver.outputs),
    ):
        for var in schema:
            lines.append(f'  printf("{prefix} {var.name} %d\\n", BEAVER_{prefix}_{var.name.upper()});')
    for var in beaver.parameters:
        lines.append(f'  printf("default {var.name} %.17g\\n", (double)BEAVER_P_{var.name.upper()}_DEFAULT);')
    lines += [
        '  { static const double d[] = BEAVER_PARAMETER_DEFAULTS; printf("array mass %.17g\\n", d[BEAVER_P_MASS]); }',
        '  { static const char* s[] = BEAVER_STATE_NAMES; printf("name V %s\\n", s[BEAVER_X_V]); }',
        '  printf("dt step %.17g\\n", (double)BEAVER_RK4_DT);',
        "  return 0;",
        "}",
    ]
    program = tmp_path / "names.c"
    program.write_text("\n".join(lines) + "\n")
    exe = tmp_path / "names"
    subprocess.run(
        [*_CC, "-Wall", "-Werror", "-I", str(names.parent), str(program), "-o", str(exe)], check=True
    )
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.splitlines()
    assert out[0] == f"NX 12 NU 6 NP 7 NY {len(beaver.outputs)}"
    values = {tuple(line.split()[:2]): line.split()[2] for line in out[1:]}
    for prefix, schema in (
        ("X", beaver.states),
        ("U", beaver.controls),
        ("P", beaver.parameters),
        ("Y", beaver.outputs),
    ):
        for i, var in enumerate(schema):
            assert values[(prefix, var.name)] == str(i)
    assert float(values[("default", "mass")]) == 2000.0
    assert float(values[("default", "Ixx")]) == beaver.parameters["Ixx"].default
    assert float(values[("array", "mass")]) == 2000.0
    assert values[("name", "V")] == "V"
    assert float(values[("dt", "step")]) == 0.02
    header = names.read_text()
    assert "/* V [m/s] true airspeed */" in header and "[inch Hg]" in header
    manifest = json.loads(result.files["manifest"].read_text())
    assert {r["name"]: r["default"] for r in manifest["parameters"]}["mass"] == 2000.0


def test_macro_names_are_valid_c_identifiers():
    assert cg.c_identifier("f-16") == "f_16"
    assert cg.c_identifier("747") == "m_747"
    assert cg.c_identifier("_x") == "x"
    assert cg.c_identifier("a b.c") == "a_b_c"


# --------------------------------------------------------------------------------------------------
# the example program


@needs_make
def test_example_builds_with_make_and_matches_rk4_simulation(beaver, tmp_path):
    trim_point = SimpleNamespace(state=CRUISE, controls=CRUISE_CONTROLS)
    result = cg.codegen(beaver, tmp_path / "ex", example=True, trim=trim_point, dt=0.02, duration=4.0)
    folder = result.out_dir
    assert result.operating_point["state"]["V"] == 45.0
    env = {**os.environ, "CC": " ".join(_CC)}
    subprocess.run(["make"], cwd=folder, check=True, capture_output=True, env=env)
    run = subprocess.run([str(folder / "beaver_sim")], check=True, capture_output=True, text=True)
    rows = list(csv.reader(io.StringIO(run.stdout)))
    header, data = rows[0], np.array(rows[1:], dtype=float)

    sim = ocp.simulate(beaver, 4.0, CRUISE, CRUISE_CONTROLS, method="rk4", dt=0.02)
    units = {"time": "s", **sim.units}
    columns = sim.columns()
    assert header == [f"{k} [{units[k]}]" for k in columns]
    assert data.shape == (len(sim.time), len(columns))
    for j, (name, values) in enumerate(columns.items()):
        assert scaled_error(data[:, j][None, :], values[None, :]) <= 1e-9, name

    # arguments of the program: another duration and step
    run = subprocess.run(
        [str(folder / "beaver_sim"), "--duration", "1", "--dt", "0.05"],
        check=True,
        capture_output=True,
        text=True,
    )
    assert len(run.stdout.splitlines()) == 1 + 21

    bench = subprocess.run(
        [str(folder / "beaver_sim"), "--bench", "200"], check=True, capture_output=True, text=True
    )
    table = list(csv.DictReader(io.StringIO(bench.stdout)))
    assert [r["function"] for r in table] == [f"beaver_{f}" for f in FUNCTIONS]
    assert all(float(r["ns_per_call"]) > 0 for r in table)
    bad = subprocess.run([str(folder / "beaver_sim"), "--nonsense"], capture_output=True, text=True)
    assert bad.returncode == 2 and "unknown argument '--nonsense'" in bad.stderr and "usage" in bad.stderr
    helped = subprocess.run([str(folder / "beaver_sim"), "--help"], capture_output=True, text=True)
    assert helped.returncode == 0 and helped.stdout.startswith("usage:") and helped.stderr == ""
    for args, said in (
        (["--dt", "0"], "--dt takes a positive number of seconds, got '0'"),
        (["--duration", "abc"], "--duration takes a positive number of seconds, got 'abc'"),
        (["--duration"], "--duration takes a positive number of seconds, got 'nothing'"),
        (["--bench", "2.5"], "--bench takes a whole number of calls"),
        (["--duration", "1e300", "--dt", "1e-300"], "is more than 1000000 steps"),  # as MAX_TIME_SAMPLES
        (["--duration", "1e6", "--dt", "0.5"], "is more than 1000000 steps"),
    ):
        bad = subprocess.run([str(folder / "beaver_sim"), *args], capture_output=True, text=True)
        assert bad.returncode == 2 and said in bad.stderr and bad.stdout == "", args
        assert len(bad.stderr.strip().splitlines()) == 1


def test_example_starts_from_a_trim_at_the_default_condition(beaver, tmp_path, monkeypatch):
    calls = []

    def fake_trim(model, **kwargs):
        calls.append((model, kwargs))
        return SimpleNamespace(state=CRUISE, controls=CRUISE_CONTROLS, success=True)

    monkeypatch.setattr(operating_point, "trim_at_default", fake_trim)
    result = cg.codegen(beaver, tmp_path / "ex", example=True, parameters={"mass": 2100.0})
    assert calls == [(beaver, {"parameters": {"mass": 2100.0}})]
    assert result.operating_point["state"]["alpha"] == CRUISE["alpha"]
    assert "trim" in result.operating_point["source"]
    manifest = json.loads(result.files["manifest"].read_text())
    assert manifest["operating_point"]["controls"]["elevator"] == CRUISE_CONTROLS["elevator"]

    monkeypatch.setattr(
        operating_point, "trim_at_default", lambda model: SimpleNamespace(success=False, status="x")
    )
    with pytest.raises(CodegenError, match="trim"):
        cg.codegen(beaver, tmp_path / "ex2", example=True)
    assert not (tmp_path / "ex2").exists()


def test_explicit_state_and_controls_override_the_trim(beaver, tmp_path, monkeypatch):
    monkeypatch.setattr(operating_point, "trim_at_default", lambda *a, **k: pytest.fail("no trim is needed"))
    trim_point = SimpleNamespace(state=CRUISE, controls=CRUISE_CONTROLS)
    result = cg.codegen(beaver, tmp_path / "ex", example=True, trim=trim_point, state={"h": 1000.0})
    assert result.operating_point["state"]["h"] == 1000.0
    assert result.operating_point["state"]["V"] == 45.0
    only_state = cg.codegen(beaver, tmp_path / "ex2", example=True, state={"V": 50.0})
    assert only_state.operating_point["state"]["V"] == 50.0
    assert only_state.operating_point["controls"] == beaver.controls.default_dict()


# --------------------------------------------------------------------------------------------------
# bad input


@pytest.mark.parametrize(
    "flags, named",
    [
        (["--state", "V=-5"], "initial state V = -5 m/s"),
        (["--control", "elevator=60deg"], "control elevator"),
    ],
)
def test_an_example_outside_the_limits_is_refused_as_simulate_refuses_it(capsys, tmp_path, flags, named):
    out = tmp_path / "ex"
    status, _, err = run_cli(capsys, "codegen", "beaver", "--example", *flags, "--out", str(out))
    assert status == 2 and named in err and "outside its limits" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
    status, _, err = run_cli(capsys, "simulate", "beaver", "--duration", "1", *flags)
    assert status == 2 and named in err and "outside its limits" in err


def test_missing_compiler_names_cc_and_what_to_install(beaver, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("CC", "/nonexistent/ocp-test-cc")
    with pytest.raises(CodegenError) as info:
        cg.codegen(beaver, tmp_path / "out", compile=True)
    message = str(info.value)
    assert "CC" in message and "apt-get install gcc" in message and "/nonexistent/ocp-test-cc" in message
    assert not (tmp_path / "out").exists()
    status, _, err = run_cli(capsys, "codegen", "beaver", "--out", str(tmp_path / "out"), "--compile")
    assert status == 2 and len(err.strip().splitlines()) == 1 and "install gcc" in err


def test_a_compiler_whose_output_is_no_library_is_named(beaver, tmp_path, monkeypatch, capsys):
    from test_trim_compiled import fake_compiler

    monkeypatch.setenv("CC", str(fake_compiler(tmp_path)))
    for flag, out in (("--compile", tmp_path / "out"), ("--fmu", tmp_path / "beaver.fmu")):
        status, _, err = run_cli(capsys, "codegen", "beaver", "--out", str(out), flag)
        assert status == 2 and len(err.strip().splitlines()) == 1, err
        assert "cannot be loaded as a shared library" in err and "Traceback" not in err
        assert not out.exists()


def test_non_empty_folder_needs_force(beaver, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    with pytest.raises(CodegenError, match=r"not empty.*force"):
        cg.codegen(beaver, out)
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]
    status, _, err = run_cli(capsys, "codegen", "beaver", "--out", str(out))
    assert status == 2 and "--force" in err
    result = cg.codegen(beaver, out, force=True, example=True, state=CRUISE)
    assert (out / "notes.txt").read_text() == "mine"
    assert {p.name for p in out.iterdir()} == {"notes.txt", *(p.name for p in result.files.values())}
    # regenerating without the example removes the example's files, which would be stale
    cg.codegen(beaver, out, force=True)
    assert not (out / "main.c").exists() and not (out / "Makefile").exists()
    assert (out / "notes.txt").exists() and (out / "beaver.c").exists()


def test_an_empty_existing_folder_is_used(beaver, tmp_path):
    out = tmp_path / "empty"
    out.mkdir()
    result = cg.codegen(beaver, out)
    assert result.files["source"] == out / "beaver.c" and result.files["source"].exists()
    assert [p.name for p in out.iterdir() if p.name.startswith(".")] == []


def _read_only_folder(tmp_path: Path) -> Path:
    """A folder this process cannot write to: a chmod'ed one, or for root (who ignores modes) /sys."""
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    for candidate in (folder, Path("/sys"), Path("/proc/sys")):
        try:
            (candidate / "probe").mkdir()
        except OSError:
            return candidate
        (candidate / "probe").rmdir()
    raise AssertionError("found no read-only folder to test with")


@pytest.mark.parametrize(
    "case", ["read-only parent", "read-only folder", "parent is a file", "folder is a file"]
)
def test_unwritable_output_is_a_clear_error(beaver, tmp_path, case):
    ro = _read_only_folder(tmp_path)
    if case == "read-only parent":
        out = ro / "ocp-codegen-out"
        expected = "cannot write"
    elif case == "read-only folder":
        out = ro
        expected = "cannot write"
    elif case == "parent is a file":
        (tmp_path / "file").write_text("x")
        out = tmp_path / "file" / "out"
        expected = "does not exist"
    else:
        out = tmp_path / "plain"
        out.write_text("x")
        expected = "is a file"
    try:
        with pytest.raises(CodegenError, match=expected):
            cg.codegen(beaver, out, force=case == "read-only folder")
    finally:
        (tmp_path / "ro").chmod(0o700)


def test_a_failing_compiler_leaves_nothing_half_written(beaver, tmp_path, monkeypatch):
    monkeypatch.setenv("CC", shutil.which("false") or "false")
    out = tmp_path / "new"
    with pytest.raises(CodegenError, match="failed"):
        cg.codegen(beaver, out, compile=True, example=True, state=CRUISE)
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []  # no temporary folder left behind either
    # an earlier generation stays as it was
    monkeypatch.delenv("CC")
    previous = tmp_path / "previous"
    cg.codegen(beaver, previous, dt=0.05)
    before = tree(previous)
    monkeypatch.setenv("CC", shutil.which("false") or "false")
    with pytest.raises(CodegenError):
        cg.codegen(beaver, previous, compile=True, force=True, dt=0.01)
    assert tree(previous) == before
    assert [p.name for p in previous.iterdir() if p.name.startswith(".")] == []


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"parameters": {"weight": 1.0}}, UnknownNameError, "unknown parameter 'weight'; allowed: mass"),
        ({"parameters": {"mass": -1.0}}, InputError, "parameter 'mass'"),
        ({"example": True, "state": {"speed": 3.0}}, UnknownNameError, "unknown state 'speed'; allowed: V"),
        ({"example": True, "controls": {"throttle": 1.0}}, UnknownNameError, "unknown control 'throttle'"),
        ({"example": True, "trim": object()}, InputError, "state and .controls"),
        ({"dt": -0.01}, InputError, "dt must be a positive"),
        ({"dt": math.nan}, InputError, "dt must be a positive"),
    ],
)
def test_bad_arguments_name_what_is_allowed(beaver, tmp_path, kwargs, error, message):
    with pytest.raises(error, match=message):
        cg.codegen(beaver, tmp_path / "out", **kwargs)
    assert not (tmp_path / "out").exists()


def test_unknown_model_and_unknown_keyword(tmp_path):
    with pytest.raises(UnknownNameError, match=r"unknown model 'cessna'; allowed: .*beaver"):
        cg.codegen("cessna", tmp_path / "out")
    with pytest.raises(TypeError):
        cg.codegen("beaver", tmp_path / "out", compiler="gcc")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["codegen", "cessna", "--out", "X"], "unknown model 'cessna'"),
        (["codegen", "beaver", "--out", "X", "--set", "weight=1"], "unknown parameter 'weight'"),
        (["codegen", "beaver", "--out", "X", "--dt", "-1"], "--dt must be a positive"),
        (["codegen", "beaver", "--out", "X", "--example", "--state", "speed=3"], "unknown state 'speed'"),
        (["codegen", "beaver"], "--out"),
    ],
)
def test_cli_errors_are_one_line_with_status_2(capsys, tmp_path, args, message):
    args = [str(tmp_path / "X") if a == "X" else a for a in args]
    status, _, err = run_cli(capsys, *args)
    assert status == 2
    assert message in err and len(err.strip().splitlines()) == 1


def test_cli_writes_sources_names_and_example(capsys, tmp_path):
    out = tmp_path / "cli"
    status, stdout, err = run_cli(
        capsys, "codegen", "beaver", "--out", str(out), "--set", "mass=2100", "--dt", "0.02",
        "--example", "--state", "V=45", "h=2000ft", "--control", "elevator=-1.4deg", "--json",
    )  # fmt: skip
    assert status == 0, err
    data = json.loads(stdout)
    assert data["parameters"]["mass"] == 2100.0 and data["dt"] == 0.02
    assert data["operating_point"]["state"]["h"] == pytest.approx(609.6)
    assert data["operating_point"]["controls"]["elevator"] == pytest.approx(-1.4 * math.pi / 180)
    assert {"source", "header", "names", "manifest", "example", "makefile"} <= set(data["files"])
    assert "#define BEAVER_P_MASS_DEFAULT" in (out / "beaver_names.h").read_text()
    assert "2100.0" in (out / "beaver_names.h").read_text()
    status, stdout, _ = run_cli(capsys, "codegen", "beaver", "--out", str(out), "--force")
    assert status == 0 and "beaver_dynamics" in stdout


def test_load_compiled_errors_say_what_to_do(tmp_path):
    with pytest.raises(CodegenError, match=r"does not exist.*--compile"):
        cg.load_compiled(tmp_path / "libnothing.so")
    with pytest.raises(CodegenError, match="one generated library"):
        cg.load_compiled(tmp_path)
    (tmp_path / "libfake.so").write_text("not a library")
    with pytest.raises(CodegenError, match="cannot load"):
        cg.load_compiled(tmp_path / "libfake.so")


@needs_cc
def test_a_regenerated_library_is_loaded_afresh(tmp_path):
    """The dynamic loader returns the first library loaded from a path; load_compiled must not."""
    out = tmp_path / "c"
    first = cg.load_compiled(cg.codegen(ocp.load_model("beaver"), out, compile=True).library)
    assert first.state_names[0] == "V"
    quaternion = ocp.load_model("beaver", layout="quaternion")
    second = cg.load_compiled(cg.codegen(quaternion, out, compile=True, force=True).library)
    assert second.state_names[0] == "u"
    assert second.dynamics.numel_in(0) == 13
    x = quaternion.state_array({"u": 45.0})
    args = (x, quaternion.control_array({}), quaternion.parameter_array())
    assert np.allclose(np.asarray(second.dynamics(*args)), np.asarray(quaternion.dynamics(*args)), rtol=1e-14)


def test_rk4_step_is_the_one_simulate_uses(beaver):
    """The generated step and simulate's RK4 are one definition (ocp.simulation.rk4.rk4_step_function)."""
    functions = cg.build_functions(beaver, "beaver")
    step = rk4_step_function(beaver.dynamics, 12, 6, 7)
    args = (beaver.state_array(CRUISE), beaver.control_array(CRUISE_CONTROLS), beaver.parameter_array(), 0.02)
    assert np.array_equal(np.asarray(functions["rk4_step"](*args)), np.asarray(step(*args)))


def test_result_serialises(beaver, tmp_path):
    result = cg.codegen(beaver, tmp_path / "out")
    data = json.loads(json.dumps(result.to_dict()))
    assert data["functions"] == {f: f"beaver_{f}" for f in FUNCTIONS}
    assert Path(data["files"]["source"]).exists()
    assert "beaver_dynamics" in str(result)
