"""The trim solver in generated C: ``<model>_trim(condition, p)`` matches ``ocp.trim`` to 1e-8 on a
grid of conditions, reports failure (status 1) where ``ocp.trim`` fails, allocates nothing, and the
example program times it."""

from __future__ import annotations

import math
import os
import shutil
import subprocess

import casadi as ca
import numpy as np
import pytest

import ocp

CC = os.environ.get("CC", "cc").split()
pytestmark = pytest.mark.skipif(shutil.which(CC[0]) is None, reason="no C compiler")
DEG = math.pi / 180


@pytest.fixture(scope="module", params=["beaver", "f16"])
def generated(request, tmp_path_factory):
    model = ocp.load_model(request.param)
    out = tmp_path_factory.mktemp(f"{request.param}_trim") / "c"
    result = ocp.codegen(model, out, compile=True, example=True, trim=True)
    function = ca.external(f"{result.c_name}_trim", str(result.files["library"]))
    return model, result, function


def test_the_generation_checked_the_trim(generated):
    _, result, _ = generated
    check = result.check["trim"]
    assert check["trimmed"] >= 6 and check["max_scaled_difference"] <= 1e-8
    assert "trim" in result.functions and "_trim checked against ocp.trim" in result.report()
    manifest = (result.out_dir / f"{result.c_name}_manifest.json").read_text()
    assert f'"{result.c_name}_trim"' in manifest


def _grid(model):
    V = model.reference_speed
    for speed in np.linspace(0.85 * V, 1.2 * V, 4):
        for altitude in (0.0, 2000.0):
            for climb, turn, heading in (
                (0.0, 0.0, 0.0),
                (2 * DEG, 0.0, 1.0),
                (0.0, 4 * DEG, -0.5),
                (-3 * DEG, -2 * DEG, 0.0),
            ):
                yield (float(speed), altitude, climb, turn, heading)


def test_compiled_trim_matches_python_on_a_grid(generated):
    model, _, function = generated
    p = model.parameter_array()
    scale = np.concatenate([model.states.nominal, model.controls.nominal])
    compared = 0
    for condition in _grid(model):
        x, u, status, residual = (np.asarray(v).reshape(-1) for v in function(condition, p))
        try:
            point = ocp.trim(model, condition[0], altitude=condition[1], climb_angle=condition[2],
                             turn_rate=condition[3], heading=condition[4])  # fmt: skip
        except ocp.TrimError:
            assert status[0] == 1, condition
            continue
        assert status[0] == 0 and residual[0] <= 1e-8, condition
        expected = np.concatenate(
            [model.states.to_array(point.state), model.controls.to_array(point.controls)]
        )
        assert np.max(np.abs(np.concatenate([x, u]) - expected) / scale) <= 1e-8, condition
        compared += 1
    assert compared >= 16


def test_outside_the_trimmable_region_it_reports_failure(generated):
    model, _, function = generated
    p = model.parameter_array()
    slow = 0.25 * model.reference_speed  # far below the stall: no trim inside the limits
    for condition in ((slow, 0.0, 0.0, 0.0, 0.0), (0.2 * model.reference_speed, 1000.0, 10 * DEG, 0.0, 0.0)):
        with pytest.raises(ocp.TrimError):
            ocp.trim(model, condition[0], altitude=condition[1], climb_angle=condition[2], turn_rate=0.0)
        *_, status, _ = (np.asarray(v).reshape(-1) for v in function(condition, p))
        assert status[0] == 1, condition
    nan = (float("nan"), 0.0, 0.0, 0.0, 0.0)
    assert np.asarray(function(nan, p)[2]).item() == 1


def test_a_condition_ocp_trim_refuses_is_no_trim_in_c_either(generated):
    model, _, function = generated
    p = model.parameter_array()
    V = model.reference_speed
    refused = {
        "a negative speed": (-V, 0.0, 0.0, 0.0, 0.0),
        "no speed": (0.0, 0.0, 0.0, 0.0, 0.0),
        "above the atmosphere model": (V, 90_000.0, 0.0, 0.0, 0.0),
        "a climb angle of 100 deg": (V, 0.0, 100 * DEG, 0.0, 0.0),
        "a climb angle of 90 deg (the open end)": (V, 0.0, math.pi / 2, 0.0, 0.0),
        "a heading of 7 rad": (V, 0.0, 0.0, 0.0, 7.0),
        "a turn rate that is not a number": (V, 0.0, 0.0, float("nan"), 0.0),
    }
    for what, condition in refused.items():
        with pytest.raises(ocp.InputError):
            ocp.trim(model, condition[0], altitude=condition[1], climb_angle=condition[2],
                     turn_rate=condition[3], heading=condition[4])  # fmt: skip
        assert np.asarray(function(condition, p)[2]).item() == 1, what
    assert np.asarray(function((V, 0.0, 0.0, 0.0, 0.0), p)[2]).item() == 0


def test_the_example_bench_times_the_trim(generated):
    _, result, _ = generated
    if shutil.which("make") is None:
        pytest.skip("no make")
    subprocess.run(["make", "-s"], cwd=result.out_dir, check=True, capture_output=True, timeout=300)
    run = subprocess.run([f"./{result.c_name}_sim", "--bench", "2000"], cwd=result.out_dir, capture_output=True,
                         text=True, timeout=300)  # fmt: skip
    assert run.returncode == 0, run.stderr
    line = next(row for row in run.stdout.splitlines() if row.startswith(f"{result.c_name}_trim,"))
    assert float(line.split(",")[2]) > 0


def test_a_check_that_trims_nothing_is_an_error(generated):
    from ocp.ccode.trim_solver import check_compiled_trim

    model, result, _ = generated
    library, p = result.files["library"], model.parameter_array()
    with pytest.raises(ocp.CodegenError, match=r"could not be checked: ocp\.trim trims .* at none of the 9"):
        check_compiled_trim(model, result.c_name, library, p, speed=3.0)  # nothing flies at 3 m/s
    # about another speed the check trims there
    check = check_compiled_trim(model, result.c_name, library, p, speed=1.1 * model.reference_speed)
    assert check["trimmed"] >= 6


def test_the_cli_trim_solver_keeps_the_condition_of_the_example(tmp_path):
    import json

    from ocp.cli.app import main

    out = tmp_path / "beaver_c"
    assert (
        main(
            [
                "codegen",
                "beaver",
                "--example",
                "--trim",
                "--speed",
                "40",
                "--altitude",
                "300",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    manifest = json.loads((out / "beaver_manifest.json").read_text())
    point = manifest["operating_point"]
    assert point["state"]["V"] == pytest.approx(40.0) and point["state"]["h"] == pytest.approx(300.0)
    assert "beaver_trim" in (out / "beaver.h").read_text()
