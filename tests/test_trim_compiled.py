"""The compiled trim (``ocp.steady.compiled_trim``): for the conditions it covers it gives the
Python path's answer to 1e-9, passes the same residual checks, hands what it refuses to the Python
path (which diagnoses it), and is skipped, not trusted, when it is switched off, absent or broken."""

from __future__ import annotations

import dataclasses
import math
import threading

import numpy as np
import pytest

import ocp
from ocp.core.errors import InputError
from ocp.steady import compiled_trim, trim_cache

CASES = [
    ("f16", {"speed": 150.0, "altitude": 3000.0}),
    ("f16", {"speed": 200.0, "altitude": 6000.0, "climb_angle": math.radians(5)}),
    ("f16", {"speed": 153.0, "altitude": 0.0, "turn_rate": math.radians(10)}),
    ("f16", {"speed": 150.0, "altitude": 3000.0, "turn_rate": 0.0, "heading": 1.0}),
    ("beaver", {"speed": 45.0, "altitude": 609.6}),
    ("beaver", {"speed": 40.0, "altitude": 1000.0, "turn_rate": math.radians(-3), "climb_angle": 0.03}),
    ("beaver", {"speed": 50.0, "altitude": 0.0, "parameters": {"mass": 2100.0}}),
    ("linear_aero", {}),
]


@pytest.fixture
def compiled_on(monkeypatch, tmp_path_factory):
    monkeypatch.setenv("OCP_COMPILED_TRIM", "1")
    return monkeypatch


def _vector(point, model):
    return np.concatenate([model.states.to_array(point.state), model.controls.to_array(point.controls)])


@pytest.mark.parametrize("name, condition", CASES, ids=[f"{n}-{i}" for i, (n, _) in enumerate(CASES)])
def test_compiled_trim_gives_the_python_answer(compiled_on, name, condition):
    model = ocp.load_model(name)
    fast = ocp.trim(model, **condition)
    compiled_on.setenv("OCP_COMPILED_TRIM", "0")
    slow = ocp.trim(model, **condition)
    assert fast.compiled and not slow.compiled
    assert fast.method == slow.method == "newton" and fast.success and fast.status == "Newton_Converged"
    scale = np.concatenate([model.states.nominal, model.controls.nominal])
    assert np.max(np.abs(_vector(fast, model) - _vector(slow, model)) / scale) <= 1e-9
    assert fast.max_residual <= 1e-8
    # its residuals are the model's own, evaluated here by CasADi as well
    xdot = model.xdot(fast.state, fast.controls, fast.parameters)
    steady = [n for n in ("V", "alpha", "beta", "p", "q", "r") if n in xdot]
    assert max(abs(xdot[n]) for n in steady) <= 1e-7
    assert fast.within_envelope == slow.within_envelope
    assert fast.outputs == pytest.approx(slow.outputs, rel=1e-9, abs=1e-9)


def test_a_condition_it_refuses_gets_the_python_diagnosis(compiled_on):
    model = ocp.load_model("beaver")
    ocp.trim(model, 45.0)  # the library is there
    with pytest.raises(ocp.TrimError) as fast:
        ocp.trim(model, 5.0)
    compiled_on.setenv("OCP_COMPILED_TRIM", "0")
    with pytest.raises(ocp.TrimError) as slow:
        ocp.trim(model, 5.0)
    assert str(fast.value) == str(slow.value)
    assert "lower limit" in str(fast.value)


def test_conditions_it_does_not_cover_take_the_python_path(compiled_on):
    model = ocp.load_model("beaver")
    for condition in ({"sideslip": 0.05}, {"bank": 0.3}, {"fix": {"flaps": 0.2}}, {"climb_angle": "free"}):
        assert not ocp.trim(model, 45.0, **condition).compiled
    assert not ocp.trim(model, 45.0, method="ipopt").compiled
    assert ocp.trim(model, 45.0).compiled


def test_it_is_built_after_repeated_trims_and_then_read_from_the_cache(monkeypatch, tmp_path):
    monkeypatch.setenv("OCP_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("OCP_COMPILED_TRIM", raising=False)
    model = ocp.load_model("linear_aero")
    flags = [ocp.trim(model).compiled for _ in range(compiled_trim.REPEATS_BEFORE_BUILD + 1)]
    assert flags == [False] * compiled_trim.REPEATS_BEFORE_BUILD + [True]
    assert len(list(tmp_path.glob("trim-linear_aero-*.so"))) == 1
    assert ocp.trim(ocp.load_model("linear_aero")).compiled  # a new model finds it at once


def test_switched_off_or_broken_it_is_not_used(monkeypatch, tmp_path):
    monkeypatch.setenv("OCP_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("OCP_COMPILED_TRIM", "0")
    assert not ocp.trim(ocp.load_model("beaver"), 45.0).compiled
    monkeypatch.setenv("OCP_COMPILED_TRIM", "1")
    model = ocp.load_model("beaver")
    path = compiled_trim.library_path(model)
    path.write_bytes(b"not a library")
    point = ocp.trim(model, 45.0)
    assert point.success and not point.compiled
    monkeypatch.setenv("CC", "false")  # and a build that fails
    path.unlink()
    point = ocp.trim(ocp.load_model("beaver"), 45.0)
    assert point.success and not point.compiled
    assert not path.exists()
    # and a compiler that reports success but writes no shared library
    monkeypatch.setenv("CC", str(fake_compiler(tmp_path)))
    point = ocp.trim(ocp.load_model("beaver"), 45.0)
    assert point.success and not point.compiled
    assert not path.exists()


@pytest.mark.parametrize("text, mode", [("true", "1"), (" On ", "1"), ("no", "off"), ("", "auto")])
def test_the_switch_reads_as_the_node_functions_switch_does(monkeypatch, text, mode):
    monkeypatch.setenv("OCP_COMPILED_TRIM", text)
    assert compiled_trim._mode() == mode


def test_an_unknown_switch_value_is_an_error(monkeypatch):
    monkeypatch.setenv("OCP_COMPILED_TRIM", "maybe")
    with pytest.raises(InputError, match=r"OCP_COMPILED_TRIM must be auto, 1 .* or 0 .*'maybe'"):
        ocp.trim(ocp.load_model("beaver"), 45.0)


def fake_compiler(folder):
    """A "compiler" that exits 0 and writes text where its ``-o`` points."""
    script = folder / "fake-cc"
    script.write_text('#!/bin/sh\nfor a; do [ "$prev" = -o ] && echo text > "$a"; prev="$a"; done\nexit 0\n')
    script.chmod(0o755)
    return script


def test_a_sweep_uses_it_and_matches_the_python_sweep(compiled_on):
    model = ocp.load_model("f16")
    grid = {"speed": [130.0, 180.0, 240.0], "altitude": [0.0, 5000.0]}
    fast = ocp.sweep(model, grid, climb_angle=0.02)
    compiled_on.setenv("OCP_COMPILED_TRIM", "0")
    slow = ocp.sweep(model, grid, climb_angle=0.02)
    assert all(p.compiled for p in fast.points if p.success) and not any(p.compiled for p in slow.points)
    scale = np.concatenate([model.states.nominal, model.controls.nominal])
    for a, b in zip(fast.points, slow.points, strict=True):
        assert a.success == b.success
        if a.success:
            assert np.max(np.abs(_vector(a, model) - _vector(b, model)) / scale) <= 1e-9


def test_the_report_says_it_was_compiled(compiled_on):
    point = ocp.trim(ocp.load_model("beaver"), 45.0)
    assert "(newton, compiled)" in point.report() and 1 <= point.iterations <= 20
    assert point.to_dict()["compiled"] is True


def test_ipopt_runs_on_its_compiled_derivatives_with_the_same_answers(compiled_on):
    from ocp.steady.condition import make_condition
    from ocp.steady.solver import _ipopt_solver, prepare

    model = ocp.load_model("f16")
    ocp.trim(model, 150.0)  # the library is there
    prepared = prepare(model, make_condition(model, speed=150.0, altitude=1000.0))
    assert _ipopt_solver(model, prepared) is not prepared.problem.solver  # the compiled derivatives
    fast = ocp.trim(model, 150.0, altitude=1000.0, method="ipopt")
    # infeasible at the throttle's limit: IPOPT decides, with the same diagnosis
    with pytest.raises(ocp.TrimError) as fast_failure:
        ocp.trim(model, 120.0, climb_angle=math.radians(15), altitude=9714.3)
    compiled_on.setenv("OCP_COMPILED_TRIM", "0")
    assert _ipopt_solver(model, prepared) is prepared.problem.solver
    slow = ocp.trim(model, 150.0, altitude=1000.0, method="ipopt")
    with pytest.raises(ocp.TrimError) as slow_failure:
        ocp.trim(model, 120.0, climb_angle=math.radians(15), altitude=9714.3)
    assert fast.method == slow.method == "ipopt" and fast.iterations == slow.iterations
    scale = np.concatenate([model.states.nominal, model.controls.nominal])
    assert np.max(np.abs(_vector(fast, model) - _vector(slow, model)) / scale) <= 1e-9
    assert fast_failure.value.trim_point.status == slow_failure.value.trim_point.status
    assert "throttle at its upper limit" in str(fast_failure.value)
    assert str(fast_failure.value) == str(slow_failure.value)


def test_before_it_is_built_a_trim_does_not_look_for_it_again(monkeypatch, tmp_path):
    monkeypatch.setenv("OCP_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("OCP_COMPILED_TRIM", raising=False)
    calls = []
    real = compiled_trim.library_path
    monkeypatch.setattr(compiled_trim, "library_path", lambda model: calls.append(1) or real(model))
    model = ocp.load_model("beaver")
    assert not any(ocp.trim(model, 45.0 + k).compiled for k in range(5))  # not built yet
    assert len(calls) == 1  # its fingerprint reads the package's sources: once per model


SWEEPS = {
    # 70 points: a block of 64 and one of 6 (ocp.steady.batch.BLOCK); infeasible points (IPOPT)
    # and points past the envelope's Mach among them
    "speeds": ({"speed": np.linspace(60.0, 420.0, 70)}, {"altitude": 12000.0}),
    # a parameter and a climb angle varying inside a block (their columns differ point to point)
    "speed x mass x climb": (
        {"speed": [120.0, 180.0, 250.0], "mass": [8000.0, 9295.0, 12000.0], "climb_angle": [0.0, 0.05]},
        {"altitude": 3000.0, "turn_rate": 0.02},
    ),
}


@pytest.mark.parametrize("grid, fixed", SWEEPS.values(), ids=SWEEPS.keys())
def test_a_sweep_point_of_the_compiled_block_is_its_single_trim_field_for_field(compiled_on, grid, fixed):
    model = ocp.load_model("f16")
    swept = ocp.sweep(model, grid, **fixed)
    kinds = {(p.success, p.compiled, bool(p.outside_envelope)) for p in swept.points}
    if "mass" in grid:
        assert all(p.compiled and p.success for p in swept.points)
    else:
        assert {(False, False, False), (True, True, False), (True, True, True)} <= kinds
    for values, point in zip(swept.grid_values, swept.points, strict=True):
        condition = {**fixed, **values}
        if "mass" in condition:
            condition["parameters"] = {"mass": condition.pop("mass")}
        speed = condition.pop("speed")
        try:
            alone = ocp.trim(model, speed, **condition)
        except ocp.TrimError as exc:
            alone = exc.trim_point
        got, want = point.to_dict(), alone.to_dict()
        got.pop("solve_time_s"), want.pop("solve_time_s")
        # the residuals are evaluated at the scaled answer, which a single trim takes back from SI
        # (a rounding apart)
        got_residuals, want_residuals = got.pop("residuals"), want.pop("residuals")
        assert got_residuals.keys() == want_residuals.keys()
        for name, value in got_residuals.items():
            assert value == pytest.approx(want_residuals[name], rel=1e-6, abs=1e-13), (speed, name)
        assert got.pop("max_residual") == pytest.approx(want.pop("max_residual"), abs=1e-13)
        assert got == want, values
        assert point.units == alone.units and point.message == alone.message
        assert vars(point).keys() == {f.name for f in dataclasses.fields(ocp.TrimPoint)}


def test_what_an_ended_thread_built_is_forgotten_and_a_living_one_keeps_its_own():
    import threading
    import types

    from ocp.core.cache import CACHE_ATTRIBUTE, cached, thread_of

    owner = types.SimpleNamespace()
    mine = cached(owner, "solver", object, per_thread=True)

    def build_in_a_thread() -> int:
        thread = threading.Thread(target=lambda: cached(owner, "solver", object, per_thread=True))
        thread.start()
        thread.join()
        return thread.ident

    first, second = build_in_a_thread(), build_in_a_thread()
    threads = [t for t in map(thread_of, owner.__dict__[CACHE_ATTRIBUTE]) if t is not None]
    # the first thread's entry is gone (unless the second thread got its ident, and so its entry)
    assert sorted(threads) == sorted(
        {threading.get_ident(), second} | ({first} if first == second else set())
    )
    assert cached(owner, "solver", object, per_thread=True) is mine


def test_sweeps_on_one_new_thread_pool_after_another_keep_the_living_threads_entries():
    from concurrent.futures import ThreadPoolExecutor

    from ocp.core.cache import CACHE_ATTRIBUTE, thread_of

    model = ocp.load_model("beaver")
    earlier: set[int] = set()  # the workers of the pools before
    for _ in range(4):
        with ThreadPoolExecutor(2) as pool:
            ocp.sweep(model, {"speed": [40.0, 45.0, 50.0, 55.0]}, executor=pool)
            workers = {t.ident for t in pool._threads}
        threads = {t for t in map(thread_of, model.__dict__[CACHE_ATTRIBUTE]) if t is not None}
        ended = earlier - workers - {t.ident for t in threading.enumerate()}
        assert not threads & ended, "an ended pool's entries are gone"
        assert workers <= threads
        earlier |= workers


def test_threads_find_the_compiled_library_one_at_a_time(compiled_on):
    # its fingerprint parses the package's sources, which Python 3.11's parser cannot do in two
    # threads at once (SystemError: AST constructor recursion depth mismatch)
    import time
    from concurrent.futures import ThreadPoolExecutor

    calls, inside, most = [], [0], [0]
    real = compiled_trim.library_path

    def watched(model):
        calls.append(threading.get_ident())
        inside[0] += 1
        most[0] = max(most[0], inside[0])
        time.sleep(0.05)
        try:
            return real(model)
        finally:
            inside[0] -= 1

    compiled_on.setattr(compiled_trim, "library_path", watched)
    model = ocp.load_model("beaver")
    barrier = threading.Barrier(4)

    def first_use(_):
        barrier.wait()
        return compiled_trim.compiled_trim(model, "straight")

    with ThreadPoolExecutor(4) as pool:
        found = list(pool.map(first_use, range(4)))
    assert len(calls) == 1 and most[0] == 1
    assert len({id(f) for f in found}) == 4 and all(f is not None for f in found)  # each thread its own


def test_the_fingerprint_follows_the_model_class_source(tmp_path):
    """A model class defined outside the package: its file's text is part of the library's
    fingerprint (a changed file, a new library), the same text the same fingerprint."""
    import importlib.util

    def digest(text: str, name: str) -> str:
        path = tmp_path / f"{name}.py"
        path.write_text(text)
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        import sys

        sys.modules[name] = module
        try:
            spec.loader.exec_module(module)
            return trim_cache._class_source(module.MyF16)
        finally:
            del sys.modules[name]

    text = "from ocp.models.f16 import F16\n\n\nclass MyF16(F16):\n    pass\n"
    first = digest(text, "user_f16_a")
    assert digest(text, "user_f16_b") == first
    assert digest(text + "# a changed line\n", "user_f16_c") != first


def test_a_compiled_block_never_returns_an_inverted_steady_state(compiled_on, monkeypatch):
    """A trim condition never asks for inverted flight: a block's converged point banked past 90 deg
    (here the first point's bank turned to 150 deg, residuals left as solved) is handed to the
    Python path, which finds the upright trim; the other points stay compiled."""
    from ocp.steady import compiled_batch

    model = ocp.load_model("beaver")
    phi = model.states.index("phi")
    real = compiled_batch._judged
    judged = []

    def with_the_first_point_inverted(model, kind, fast, conditions, setups, Z, *rest):
        Z = Z.copy()
        Z[phi, 0] = math.radians(150.0)
        points = real(model, kind, fast, conditions, setups, Z, *rest)
        judged.append(points)
        return points

    monkeypatch.setattr(compiled_batch, "_judged", with_the_first_point_inverted)
    result = ocp.sweep(model, grid={"speed": [44.0, 45.0, 46.0]})
    assert len(judged) == 1
    assert judged[0][0] is None and all(p is not None and p.compiled for p in judged[0][1:])
    first = result.points[0]
    assert first.success and not first.compiled and abs(first.state["phi"]) < math.pi / 2
    assert all(p.success and p.compiled for p in result.points[1:])
