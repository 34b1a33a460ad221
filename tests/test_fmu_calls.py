"""The FMU's FMI functions called directly (ctypes, and a C program for allocation): out-of-order
calls, bad value references and bad values fail with an error status and a logged message, the
instance recovers with Reset, and stepping allocates nothing. Also: a failed export writes no file
and leaves an existing one as it was, and the command's bad inputs are one-line errors."""

from __future__ import annotations

import contextlib
import ctypes
import json
import subprocess
import sys
import textwrap
import zipfile

import numpy as np
import pytest

import ocp
from ocp.core.errors import CodegenError, InputError
from ocp.core.registry import load_model
from ocp.fmu.check import FmiLibrary

OK, DISCARD, ERROR = 0, 2, 3


@pytest.fixture(scope="module", params=[2, 3], ids=["fmi2", "fmi3"])
def library(request, tmp_path_factory):
    folder = tmp_path_factory.mktemp(f"fmu{request.param}")
    result = ocp.export_fmu("beaver", folder / "beaver.fmu", fmi_version=request.param)
    with zipfile.ZipFile(result.path) as zf:
        zf.extractall(folder / "x")
    binary = next((folder / "x" / "binaries").rglob("beaver.so"))
    return result, binary


def _fresh(library, cosimulation=True):
    result, binary = library
    fmi = FmiLibrary(binary, result.fmi_version)
    c = fmi.instantiate(result.guid, cosimulation=cosimulation)
    assert c
    return fmi, c


def _refs(model):
    nx, nu, np_ = len(model.states), len(model.controls), len(model.parameters)
    return {
        "x": 1,
        "dx": 1 + nx,
        "u": 1 + 2 * nx,
        "p": 1 + 2 * nx + nu,
        "y": 1 + 2 * nx + nu + np_,
        "end": 1 + 2 * nx + nu + np_ + len(model.outputs),
    }


def test_wrong_guid_is_refused_with_a_message(library):
    result, binary = library
    fmi = FmiLibrary(binary, result.fmi_version)
    assert not fmi.instantiate("{not-this-fmu}", cosimulation=True)
    assert fmi.messages and "does not match" in fmi.messages[-1][2]


def test_step_before_initialization_is_an_error_and_reset_recovers(library):
    fmi, c = _fresh(library)
    assert fmi.do_step(c, 0.0, 0.1) == ERROR
    assert "illegal call sequence" in fmi.messages[-1][2] and "Instantiated" in fmi.messages[-1][2]
    status, _values = fmi.get_real(c, [0])  # the error state still answers getters
    assert status == OK
    assert fmi.set_real(c, [_refs(load_model("beaver"))["u"]], [0.0]) == ERROR  # but nothing else
    assert fmi.call("Reset", ctypes.c_void_p(c)) == OK
    assert fmi.initialize(c) == OK
    assert fmi.do_step(c, 0.0, 0.1) == OK
    status, t = fmi.get_real(c, [0])
    assert status == OK and t[0] == pytest.approx(0.1)
    fmi.free(c)


@pytest.mark.parametrize(
    "what, expected",
    [
        ("output", "cannot be set"),
        ("derivative", "cannot be set"),
        ("unknown", "no variable has value reference"),
        ("elevator_out_of_travel", "outside its range"),
        ("nan_parameter", "must be a finite number"),
    ],
)
def test_bad_sets_fail_with_a_message_naming_the_variable(library, what, expected):
    model = load_model("beaver")
    r = _refs(model)
    fmi, c = _fresh(library)
    ref, value = {
        "output": (r["y"], 1.0),
        "derivative": (r["dx"], 1.0),
        "unknown": (r["end"] + 5, 1.0),
        "elevator_out_of_travel": (r["u"] + model.controls.names.index("elevator"), 1.0),
        "nan_parameter": (r["p"], float("nan")),
    }[what]
    assert fmi.set_real(c, [ref], [value]) == ERROR
    assert expected in fmi.messages[-1][2]
    if what == "elevator_out_of_travel":
        assert "elevator" in fmi.messages[-1][2]
    fmi.free(c)


def test_parameters_are_fixed_after_initialization(library):
    model = load_model("beaver")
    fmi, c = _fresh(library)
    assert fmi.set_real(c, [_refs(model)["p"]], [2000.0]) == OK  # before: allowed
    assert fmi.initialize(c) == OK
    assert fmi.set_real(c, [_refs(model)["p"]], [2100.0]) == ERROR
    assert "illegal call sequence" in fmi.messages[-1][2]
    fmi.free(c)


def test_step_must_start_at_the_instance_time_and_be_positive(library):
    fmi, c = _fresh(library)
    assert fmi.initialize(c) == OK
    assert fmi.do_step(c, 0.5, 0.1) == ERROR
    assert "not the instance's time" in fmi.messages[-1][2]
    fmi.call("Reset", ctypes.c_void_p(c))
    assert fmi.initialize(c) == OK
    assert fmi.do_step(c, 0.0, -0.1) == ERROR
    assert "positive and finite" in fmi.messages[-1][2]
    fmi.free(c)


def test_model_exchange_calls_on_a_co_simulation_instance_fail(library):
    fmi, c = _fresh(library, cosimulation=True)
    assert fmi.initialize(c) == OK
    status, _ = fmi.derivatives(c, len(load_model("beaver").states))
    assert status == ERROR
    assert "model-exchange function" in fmi.messages[-1][2]
    fmi.free(c)


def test_wrong_vector_length_and_unknown_log_category_fail(library):
    fmi, c = _fresh(library, cosimulation=False)
    assert fmi.initialize(c) == OK
    status, _ = fmi.derivatives(c, 3)
    assert status == ERROR and "this model has 12" in fmi.messages[-1][2]
    fmi.call("Reset", ctypes.c_void_p(c))
    categories = (ctypes.c_char_p * 1)(b"logEverything")
    assert fmi.call("SetDebugLogging", ctypes.c_void_p(c), 1, ctypes.c_size_t(1), categories) == ERROR
    assert "unknown log category 'logEverything'" in fmi.messages[-1][2]
    fmi.free(c)


def test_a_state_the_model_cannot_evaluate_is_discarded_not_a_nan(library):
    """An integrator handing Model Exchange a state at zero speed: no NaN but Discard (the
    standard's status for a function outside its domain) with a message naming the state, and the
    instance goes on with a state it can evaluate."""
    model = load_model("beaver")
    fmi, c = _fresh(library, cosimulation=False)
    assert fmi.initialize(c) == OK
    assert fmi.call("EnterContinuousTimeMode", ctypes.c_void_p(c)) == OK
    x = model.state_array({"V": 0.0})
    states = (ctypes.c_double * len(x))(*x)
    assert fmi.call("SetContinuousStates", ctypes.c_void_p(c), states, ctypes.c_size_t(len(x))) == OK
    status, _ = fmi.derivatives(c, len(x))
    assert status == DISCARD
    assert "'V' = 0 at t=0 s is outside its range" in fmi.messages[-1][2]
    good = model.state_array({"V": 45.0})
    states = (ctypes.c_double * len(good))(*good)
    assert fmi.call("SetContinuousStates", ctypes.c_void_p(c), states, ctypes.c_size_t(len(good))) == OK
    status, xdot = fmi.derivatives(c, len(good))
    assert status == OK
    assert np.allclose(
        xdot, np.asarray(model.dynamics(good, model.control_array({}), model.parameter_array())).ravel()
    )
    fmi.free(c)


NO_ALLOCATION_DRIVER = r"""
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static long allocations = 0;
static int counting = 0;
static void *(*real_malloc)(size_t);
static void *(*real_calloc)(size_t, size_t);
static void *(*real_realloc)(void *, size_t);
void *malloc(size_t n) {
    if (!real_malloc) real_malloc = dlsym(RTLD_NEXT, "malloc");
    if (counting) ++allocations;
    return real_malloc(n);
}
void *calloc(size_t a, size_t b) {
    if (!real_calloc) {  /* dlsym may itself calloc: serve it from a static block */
        static char block[4096];
        static int inside = 0;
        if (inside) return memset(block, 0, sizeof block);
        inside = 1;
        real_calloc = dlsym(RTLD_NEXT, "calloc");
        inside = 0;
    }
    if (counting) ++allocations;
    return real_calloc(a, b);
}
void *realloc(void *p, size_t n) {
    if (!real_realloc) real_realloc = dlsym(RTLD_NEXT, "realloc");
    if (counting) ++allocations;
    return real_realloc(p, n);
}

typedef struct { void *logger, *alloc, *free, *step, *env; } Callbacks;
typedef void *(*Instantiate)(const char *, int, const char *, const char *, const Callbacks *, int, int);
typedef int (*Setup)(void *, int, double, double, int, double);
typedef int (*Plain)(void *);
typedef int (*DoStep)(void *, double, double, int);
typedef int (*Real)(void *, const unsigned *, size_t, double *);
typedef int (*Vec)(void *, double *, size_t);
typedef int (*SetTime)(void *, double);

int main(int argc, char **argv) {
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    Callbacks cb = {0, 0, 0, 0, 0};
    Instantiate inst = (Instantiate)dlsym(lib, "fmi2Instantiate");
    Setup setup = (Setup)dlsym(lib, "fmi2SetupExperiment");
    Plain enter = (Plain)dlsym(lib, "fmi2EnterInitializationMode");
    Plain leave = (Plain)dlsym(lib, "fmi2ExitInitializationMode");
    Plain ct = (Plain)dlsym(lib, "fmi2EnterContinuousTimeMode");
    DoStep step = (DoStep)dlsym(lib, "fmi2DoStep");
    Real get = (Real)dlsym(lib, "fmi2GetReal");
    Real set = (Real)dlsym(lib, "fmi2SetReal");
    Vec der = (Vec)dlsym(lib, "fmi2GetDerivatives");
    Vec setx = (Vec)dlsym(lib, "fmi2SetContinuousStates");
    Vec getx = (Vec)dlsym(lib, "fmi2GetContinuousStates");
    SetTime settime = (SetTime)dlsym(lib, "fmi2SetTime");
    int nx = atoi(argv[3]);
    unsigned input = (unsigned)atoi(argv[4]), output = (unsigned)atoi(argv[5]);
    double x[64], dx[64], value[1];
    void *cs = inst("cs", 1, argv[2], "", &cb, 0, 0);
    void *me = inst("me", 0, argv[2], "", &cb, 0, 0);
    if (!cs || !me) return 3;
    if (setup(cs, 0, 0, 0, 0, 0) || enter(cs) || leave(cs)) return 4;
    if (setup(me, 0, 0, 0, 0, 0) || enter(me) || leave(me) || ct(me)) return 5;
    if (getx(me, x, (size_t)nx)) return 6;
    counting = 1;
    double t = 0.0;
    for (int k = 0; k < 1000; ++k) {
        value[0] = 0.001 * (k % 7);
        if (set(cs, &input, 1, value) || step(cs, t, 0.025, 1) || get(cs, &output, 1, value)) return 7;
        if (settime(me, t) || setx(me, x, (size_t)nx) || der(me, dx, (size_t)nx)) return 8;
        for (int i = 0; i < nx; ++i) x[i] += 1e-4 * dx[i];
        t += 0.025;
    }
    counting = 0;
    printf("%ld\n", allocations);
    return 0;
}
"""


def test_stepping_and_derivatives_allocate_nothing(tmp_path):
    """A C master that counts every malloc, calloc and realloc in the process: 1000 co-simulation
    steps (each four RK4 steps) and 1000 model-exchange derivative evaluations allocate nothing."""
    model = load_model("beaver")
    result = ocp.export_fmu(model, tmp_path / "beaver.fmu", kind="both")
    with zipfile.ZipFile(result.path) as zf:
        zf.extractall(tmp_path / "x")
    source = tmp_path / "driver.c"
    source.write_text(textwrap.dedent(NO_ALLOCATION_DRIVER))
    subprocess.run(["cc", "-O1", "-o", str(tmp_path / "driver"), str(source), "-ldl"], check=True)
    r = _refs(model)
    elevator = r["u"] + model.controls.names.index("elevator")
    done = subprocess.run(
        [str(tmp_path / "driver"), str(tmp_path / "x/binaries/linux64/beaver.so"), result.guid,
         str(len(model.states)), str(elevator), str(r["y"])],
        capture_output=True, text=True,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "0"


def test_failed_export_writes_nothing_and_keeps_the_old_fmu(tmp_path, monkeypatch):
    target = tmp_path / "beaver.fmu"
    target.write_bytes(b"the earlier FMU")
    monkeypatch.setenv("CC", "false")
    with pytest.raises(CodegenError, match="failed on the FMU sources"):
        ocp.export_fmu("beaver", target)
    assert target.read_bytes() == b"the earlier FMU"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["beaver.fmu"]


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"fmi_version": 4}, "fmi_version must be 2 or 3"),
        ({"kind": "hybrid"}, "kind must be one of"),
        ({"dt": 0.0}, "dt"),
        (
            {"controls": {"elevator": 1.0}},
            r"FMU export: start value of control elevator = 1 rad \(57.3 deg\) is outside its limits",
        ),
        ({"state": {"V": float("nan")}}, "V"),
    ],
)
def test_bad_arguments_are_input_errors(tmp_path, kwargs, message):
    with pytest.raises(InputError, match=message):
        ocp.export_fmu("beaver", tmp_path / "x.fmu", **kwargs)
    assert not list(tmp_path.iterdir())


def _ocp(*args, cwd):
    return subprocess.run([sys.executable, "-m", "ocp", *args], cwd=cwd, capture_output=True, text=True)


def test_cli_writes_a_default_named_fmu_and_strict_json(tmp_path):
    done = _ocp("codegen", "beaver", "--fmu", "--kind", "cs", "--speed", "45", "--json", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout, parse_constant=lambda c: pytest.fail(f"non-strict JSON: {c}"))
    assert data["path"].endswith("beaver.fmu") and (tmp_path / "beaver.fmu").is_file()
    assert data["kinds"] == ["cs"] and data["start"]["state"]["V"] == pytest.approx(45.0)
    state = load_model("beaver").state_array(data["start"]["state"])
    controls = load_model("beaver").control_array(data["start"]["controls"])
    xdot = np.asarray(load_model("beaver").dynamics(state, controls, load_model("beaver").parameter_array()))
    assert np.max(np.abs(xdot[:9])) < 1e-6  # a trim: steady apart from position


@pytest.mark.parametrize(
    "args, message",
    [
        (["--fmu", "--fmi-version", "4"], "invalid choice: '4'"),
        (["--fmu", "--out", "x.zip"], "must end in .fmu"),
        (["--fmu", "--out", "missing/x.fmu"], "does not exist"),
        (["--fmu", "--compile"], "--compile is for C folders"),
        (["--kind", "me", "--out", "c"], "--kind is an option of --fmu"),
        (["--fmu", "--speed", "5"], "the start trim failed"),
        (["--speed", "45", "--out", "c"], "operating point of --example or --fmu"),
    ],
)
def test_cli_bad_inputs_are_one_line_errors(tmp_path, args, message):
    done = _ocp("codegen", "beaver", *args, cwd=tmp_path)
    assert done.returncode == 2
    assert message in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
    assert not list(tmp_path.iterdir())


def test_euler_singularity_is_an_error_as_in_simulate(library):
    """The wind-axis layout's theta = +/-90 deg: a start value within the margin fails at
    initialization, naming theta and the quaternion layout, as ``ocp.simulate`` refuses it."""
    model = load_model("beaver")
    fmi, c = _fresh(library, cosimulation=True)
    theta = _refs(model)["x"] + model.states.names.index("theta")
    assert fmi.set_real(c, [theta], [np.radians(89.5)]) == OK
    assert fmi.initialize(c) == ERROR
    message = fmi.messages[-1][2]
    assert "theta = 89.5 deg" in message and "singularity" in message and "quaternion" in message
    with pytest.raises(ocp.InputError, match="singularity"):
        ocp.simulate(model, 1.0, state={"theta": np.radians(89.5)})
    fmi.free(c)


def test_interrupt_during_compilation_stops_the_compiler_and_writes_nothing(tmp_path):
    """Ctrl-C while the compiler runs: exit status 130, no FMU and no temporary folder left, and
    the compiler (driver and cc1) killed rather than left running."""
    import signal
    import time

    psutil = pytest.importorskip("psutil")
    process = subprocess.Popen(
        [sys.executable, "-m", "ocp", "codegen", "f16", "--fmu", "--out", "f16.fmu"],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    compilers = []
    deadline = time.monotonic() + 60
    while not compilers and time.monotonic() < deadline and process.poll() is None:
        with contextlib.suppress(psutil.Error):
            compilers = [p for p in psutil.Process(process.pid).children(recursive=True) if "cc" in p.name()]
        time.sleep(0.05)
    assert compilers, "the compiler never started"
    time.sleep(0.3)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    assert not list(tmp_path.iterdir())
    time.sleep(0.5)
    for p in compilers:
        assert not p.is_running() or p.status() == psutil.STATUS_ZOMBIE


def test_a_step_that_would_take_too_long_is_refused(library):
    fmi, c = _fresh(library)
    assert fmi.initialize(c) == OK
    assert fmi.do_step(c, 0.0, 1e17) == ERROR
    assert "at most 1e+06 per call" in fmi.messages[-1][2]
    fmi.free(c)


def test_a_failed_step_leaves_the_instance_at_its_time_and_state(library):
    """A step that runs into the Euler singularity fails, and the instance reads as it was at the
    communication point (time, states, and derivatives of those states), not half-way."""
    model = load_model("beaver")
    r = _refs(model)
    theta, q = r["x"] + model.states.names.index("theta"), r["x"] + model.states.names.index("q")
    fmi, c = _fresh(library)
    assert fmi.set_real(c, [theta, q], [np.radians(85.0), 0.5]) == OK
    assert fmi.initialize(c) == OK
    _, before = fmi.get_real(c, list(range(r["x"], r["u"])))
    assert fmi.do_step(c, 0.0, 1.0) == ERROR and "singularity" in fmi.messages[-1][2]
    status, after = fmi.get_real(c, [0, *range(r["x"], r["u"])])
    assert status == OK and after[0] == 0.0
    nx = len(model.states)
    assert np.array_equal(after[1 : 1 + nx], before[:nx])  # the states at t = 0
    x = after[1 : 1 + nx]
    expected = np.asarray(model.dynamics(x, model.control_array({}), model.parameter_array())).ravel()
    assert np.allclose(after[1 + nx :], expected, rtol=1e-12, atol=1e-12)  # derivatives of those states
    fmi.free(c)


def test_a_tiny_step_still_integrates(library):
    model = load_model("beaver")
    fmi, c = _fresh(library)
    assert fmi.initialize(c) == OK
    _, before = fmi.get_real(c, [1])
    assert fmi.do_step(c, 0.0, 1e-11) == OK
    _, after = fmi.get_real(c, [0, 1])
    xdot = np.asarray(
        model.dynamics(model.states.defaults, model.control_array({}), model.parameter_array())
    ).ravel()
    assert after[0] == 1e-11 and after[1] - before[0] == pytest.approx(1e-11 * float(xdot[0]), rel=1e-3)
    fmi.free(c)


def test_unavailable_status_is_discard_and_the_instance_goes_on(library):
    result, binary = library
    if result.fmi_version == 3:  # FMI 3.0 has no status functions: DoStep returns what they gave
        assert not hasattr(ctypes.CDLL(str(binary)), "fmi3GetRealStatus")
        return
    fmi, c = _fresh(library)
    assert fmi.initialize(c) == OK
    value = ctypes.c_double()
    assert (
        fmi.call("GetRealStatus", ctypes.c_void_p(c), 0, ctypes.byref(value)) == DISCARD
    )  # fmi2DoStepStatus
    assert (
        fmi.call("GetRealStatus", ctypes.c_void_p(c), 2, ctypes.byref(value)) == OK
    )  # fmi2LastSuccessfulTime
    assert fmi.do_step(c, 0.0, 0.1) == OK
    me = fmi.instantiate(result.guid, cosimulation=False, name="me")
    assert fmi.call("GetRealStatus", ctypes.c_void_p(me), 2, ctypes.byref(value)) == ERROR
    fmi.free(me)
    fmi.free(c)


def test_only_the_fmi_and_model_functions_are_exported(library):
    _, binary = library
    lib = ctypes.CDLL(str(binary))
    assert not hasattr(lib, "ocp_setup") and not hasattr(lib, "ocp_do_step")
    assert hasattr(lib, "beaver_dynamics")


def test_messages_with_percent_signs_reach_the_logger_intact(library):
    result, binary = library
    fmi = FmiLibrary(binary, result.fmi_version)
    c = fmi.instantiate(result.guid, cosimulation=True, name="100% test")
    assert fmi.do_step(c, 0.0, 0.1) == ERROR
    assert "illegal call sequence" in fmi.messages[-1][2]
    assert not fmi.instantiate("{wrong}", cosimulation=True)
    assert "(%s)" not in fmi.messages[-1][2] and result.guid in fmi.messages[-1][2]
    fmi.free(c)
