"""Success means right: control travel and data envelopes, the verdict every result carries
(``success``, ``within_envelope``, ``outside_envelope``), ``--strict``, and sweeps whose answers do
not depend on the executor or the order of the grid."""

import json
import math
import subprocess
import sys
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from importlib import resources

import numpy as np
import pytest

import ocp

DEG = math.pi / 180


@pytest.fixture(scope="module")
def beaver():
    return ocp.load_model("beaver")


def run_cli(args, cwd):
    return subprocess.run([sys.executable, "-m", "ocp", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=300)  # fmt: skip


# --- limits and envelopes --------------------------------------------------------------------------
def test_beaver_control_travel_is_documented_and_enforced(beaver):
    data = json.loads(resources.files("ocp.models").joinpath("beaver.json").read_text())
    travel = data["control_travel"]
    assert "conservative" in travel["source"] and "FDC" in travel["source"]
    for name in ("elevator", "aileron", "rudder", "flaps"):
        lo, hi = travel[f"{name}_deg"]
        var = beaver.controls[name]
        assert (var.lower, var.upper) == pytest.approx((lo * DEG, hi * DEG))
        assert math.isfinite(var.lower) and math.isfinite(var.upper) and var.lower < var.upper
    # the data envelope covers at least V, alpha and beta
    for name in ("V", "alpha", "beta"):
        var = beaver.states[name]
        assert math.isfinite(var.valid_lower) and math.isfinite(var.valid_upper)


def test_beaver_at_20_m_s_fails_naming_the_limit(beaver):
    with pytest.raises(ocp.TrimError) as info:
        ocp.trim(beaver, 20.0)
    point = info.value.trim_point
    assert not point.success
    assert "at its upper limit" in point.message or "at its lower limit" in point.message
    names = [c for c in ("elevator", "aileron", "rudder") if f"{c} at its" in point.message]
    assert names, point.message
    for c in names:  # the control named really sits at its stop
        var = beaver.controls[c]
        assert min(abs(point.controls[c] - var.lower), abs(point.controls[c] - var.upper)) < 1e-6


def test_a_trim_with_limits_ignored_is_flagged_where_a_surface_passes_its_stop(beaver):
    point = ocp.trim(beaver, 45.0, fix={"rudder": 0.45}, enforce_limits=False)  # 26 deg: past its 20 deg stop
    assert point.success and point.within_envelope is False
    outside = {m.name: m for m in point.outside_envelope}
    assert outside["rudder"].kind == "control" and outside["rudder"].value == pytest.approx(0.45)
    assert outside["rudder"].upper == pytest.approx(beaver.controls["rudder"].upper)
    d = point.to_dict()
    assert d["within_envelope"] is False
    assert {"name", "kind", "value", "unit", "range"} <= set(d["outside_envelope"][0])
    assert point.report().splitlines()[0].startswith("WARNING: outside the model's data envelope")


def test_slow_and_high_is_flagged_beyond_attached_flow(beaver):
    point = ocp.trim(beaver, 36.0, altitude=3500.0)
    alpha = next(m for m in point.outside_envelope if m.name == "alpha")
    assert alpha.value > alpha.upper and alpha.unit == "rad" and alpha.kind == "state"


def test_a_failed_trim_gets_no_envelope_verdict(beaver):
    with pytest.raises(ocp.TrimError) as info:
        ocp.trim(beaver, 20.0)
    point = info.value.trim_point
    assert point.within_envelope is None and point.to_dict()["outside_envelope"] == []
    assert not point.report().startswith("WARNING")


def test_inside_the_envelope_no_warning(beaver):
    point = ocp.trim(beaver, 45.0, altitude=609.6)
    assert point.success and point.within_envelope and point.outside_envelope == []
    assert not point.report().startswith("WARNING")
    lin = ocp.linearize(beaver, point)
    assert lin.success and lin.within_envelope
    assert lin.to_dict()["success"] is True and lin.to_dict()["outside_envelope"] == []


def test_linear_model_carries_its_trims_verdict(beaver):
    point = ocp.trim(beaver, 36.0, altitude=3000.0)  # slow and high: alpha beyond 15 deg? flagged if so
    lin = ocp.linearize(beaver, point)
    assert lin.within_envelope == point.within_envelope
    assert [m.name for m in lin.outside_envelope] == [m.name for m in point.outside_envelope]


def test_verification_drift_per_state_in_its_unit(beaver):
    point = ocp.trim(beaver, 45.0)
    v = point.verify(5.0)
    units = {d["name"]: d["unit"] for d in v["drift"]}
    assert units["V"] == "m/s" and units["alpha"] == "rad" and units["h"] == "m"
    assert "max_drift" not in v  # no maximum over mixed units
    largest = max(v["drift"], key=lambda d: d["value"] / beaver.states[d["name"]].nominal)
    assert v["largest"]["name"] == largest["name"]


def test_strict_turns_an_outside_result_into_a_failure(tmp_path):
    args = ["trim", "beaver", "--speed", "36", "--altitude", "3500"]
    plain = run_cli([*args, "--json"], tmp_path)
    data = json.loads(plain.stdout)
    assert data["success"] is True
    strict = run_cli([*args, "--strict", "--json"], tmp_path)
    assert data["within_envelope"] is False  # 36 m/s at 3500 m needs alpha beyond attached flow
    assert plain.returncode == 0 and strict.returncode == 1
    assert "--strict" in strict.stderr and "Traceback" not in strict.stderr
    inside = run_cli(["trim", "beaver", "--strict"], tmp_path)
    assert inside.returncode == 0


# --- sweeps do not depend on how they run --------------------------------------------------------
GRID = {"speed": [20.0, 30.0, 40.0, 50.0], "altitude": [0.0, 3000.0]}  # infeasible, outside and inside points


def _key(values):
    return (values["speed"], values["altitude"])


def _answers(result):
    out = {}
    for values, p in zip(result.grid_values, result.points, strict=True):
        vec = np.concatenate(
            [[p.success, p.within_envelope], list(p.state.values()), list(p.controls.values())]
        )
        out[_key(values)] = (p.success, p.within_envelope, vec)
    return out


@pytest.fixture(scope="module")
def serial(beaver):
    return ocp.sweep(beaver, GRID)


def test_sweep_grid_has_infeasible_and_outside_points(serial):
    assert not all(p.success for p in serial.points)
    assert serial.points_outside_envelope >= 1
    assert any(p.success and p.within_envelope for p in serial.points)
    assert "OUTSIDE" in serial.report() and serial.report().startswith("WARNING")
    row = serial.rows()[2]
    assert "within_envelope" in row and "outside_envelope" in row


def _assert_same(a, b):
    A, B = _answers(a), _answers(b)
    assert A.keys() == B.keys()
    for k in A:
        assert A[k][0] == B[k][0] and A[k][1] == B[k][1], k
        if A[k][0]:
            assert np.allclose(A[k][2], B[k][2], rtol=0, atol=1e-8), k


def test_sweep_point_equals_single_trim(beaver, serial):
    for values, p in zip(serial.grid_values, serial.points, strict=True):
        if p.success:
            single = ocp.trim(beaver, values["speed"], altitude=values["altitude"])
            assert single.state["alpha"] == pytest.approx(p.state["alpha"], abs=1e-10)


def test_sweep_reversed_grid_same_answers(beaver, serial):
    reversed_grid = {"altitude": GRID["altitude"][::-1], "speed": GRID["speed"][::-1]}
    _assert_same(serial, ocp.sweep(beaver, reversed_grid))


@pytest.mark.parametrize("kind", ["thread", "process"])
def test_sweep_on_executors_same_answers(beaver, serial, kind):
    pool_type = ThreadPoolExecutor if kind == "thread" else ProcessPoolExecutor
    with pool_type(2) as pool:
        _assert_same(serial, ocp.sweep(beaver, GRID, executor=pool, chunks=3))


def test_sweep_on_dask_same_answers(beaver, serial):
    distributed = pytest.importorskip("dask.distributed", reason="install the 'dask' extra")
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        _assert_same(serial, ocp.sweep(beaver, GRID, executor=client.get_executor()))


def test_run_strict_and_the_task_verdict(tmp_path):
    scenario = tmp_path / "slow.toml"
    scenario.write_text(
        '[[task]]\nkind = "trim"\nname = "slow_high"\nmodel = "beaver"\nspeed = "36m/s"\naltitude = "3500m"\n'
    )
    plain = run_cli(["run", str(scenario), "--out", str(tmp_path / "out"), "--json"], tmp_path)
    data = json.loads(plain.stdout)
    assert data[0]["success"] is True
    assert data[0]["within_envelope"] is False  # alpha beyond attached flow
    assert plain.returncode == 0
    strict = run_cli(["run", str(scenario), "--out", str(tmp_path / "out"), "--strict"], tmp_path)
    assert strict.returncode == 1 and "WARNING" in strict.stdout and "Traceback" not in strict.stderr


def test_a_control_at_its_stop_is_inside_past_it_outside(beaver):
    """IPOPT relaxes bounds by about 1e-8: a solution sitting at a stop is not flagged."""
    x, p = beaver.state_array({"V": 45.0, "h": 500.0}), beaver.parameter_array()
    stop = beaver.controls["rudder"].upper
    for value, flagged in ((stop, False), (stop + 3e-9, False), (stop * (1 + 1e-4), True)):
        u = beaver.control_array({"rudder": value}) if value <= stop else beaver.control_array({})
        u[beaver.controls.index("rudder")] = value
        names = [m.name for m in beaver.envelope_violations(x, u, p)]
        assert ("rudder" in names) == flagged, value


def test_an_envelope_message_gives_a_unit_only_where_the_value_has_one():
    from ocp.core.envelope import EnvelopeViolation

    mach = EnvelopeViolation("mach", "output", 1.01675, "-", 0.0, 1.0)
    assert mach.message == "mach = 1.01675 outside the model's valid range [0, 1]"
    height = EnvelopeViolation("h", "state", 6000.0, "m", 0.0, 4000.0)
    assert height.message == "h = 6000 m outside the model's valid range [0, 4000] m"
