"""Sweeps (with failures kept) and scenario files; executors and order: tests/test_verdicts.py."""

import json
import math
from pathlib import Path

import pytest

import ocp
from ocp.cli.app import main
from ocp.core.errors import ScenarioError, UnknownNameError
from ocp.scenario.loader import run_scenario

SCENARIOS = sorted((Path(__file__).parent.parent / "scenarios").glob("*.toml"))


@pytest.fixture(scope="module")
def beaver():
    return ocp.load_model("beaver")


def test_sweep_keeps_failed_points_and_matches_single_trims(beaver):
    climbs = [0.0, math.radians(3), math.radians(40)]
    result = ocp.sweep(beaver, {"climb_angle": climbs}, speed=45.0, altitude=609.6)
    assert [p.success for p in result.points] == [True, True, False]
    assert "manifold_pressure at its upper limit" in result.points[2].message
    single = ocp.trim(beaver, 45.0, altitude=609.6, climb_angle=math.radians(3))
    assert result.points[1].state["alpha"] == pytest.approx(single.state["alpha"], abs=1e-10)
    assert "NO" in result.report()


def test_a_grid_of_condition_values_is_checked_as_each_point_would_be(beaver):
    from ocp.core.errors import InputError
    from ocp.steady.condition import make_condition
    from ocp.steady.sweeping import sweep_conditions

    grid = {"speed": [40.0, 45], "altitude": [0.0, 600.0, 1200.0], "turn_rate": [0.0, -0.05]}
    _, values, conditions = sweep_conditions(beaver, grid, heading=1.0, parameters={"mass": 2100.0})
    assert len(conditions) == 12
    for point, cond in zip(values, conditions, strict=True):
        assert cond == make_condition(beaver, heading=1.0, parameters={"mass": 2100.0}, **point)
    # a value out of range is the error the point's own check gives
    with pytest.raises(InputError) as swept:
        sweep_conditions(beaver, {"speed": [45.0], "climb_angle": [0.0, 2.0]})
    with pytest.raises(InputError) as single:
        make_condition(beaver, speed=45.0, climb_angle=2.0)
    assert str(swept.value) == str(single.value)
    with pytest.raises(InputError, match="give one of turn_rate, bank"):
        sweep_conditions(beaver, {"speed": [45.0], "bank": [0.1]}, turn_rate=0.1)


def test_sweep_over_a_parameter_and_a_control(beaver):
    result = ocp.sweep(beaver, {"mass": [2000.0, 2300.0], "flaps": [0.0, math.radians(10)]}, speed=45.0)
    assert result.succeeded == 4
    alphas = [p.state["alpha"] for p in result.points]
    assert alphas[0] > alphas[1]  # flaps lower the trim alpha
    assert alphas[2] > alphas[0]  # heavier needs more alpha
    with pytest.raises(UnknownNameError, match="sweep variable 'weight'"):
        ocp.sweep(beaver, {"weight": [1.0]}, speed=45.0)


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_every_scenario_runs(path, tmp_path, shared_solves):
    results = run_scenario(path, tmp_path)
    assert results and all(r.success for r in results), [r.summary for r in results]
    for r in results:
        for f in r.files:
            assert Path(f).exists()


def test_scenario_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[[task]\nkind = 'trim'")
    with pytest.raises(ScenarioError, match="malformed TOML"):
        run_scenario(bad, tmp_path)
    bad.write_text("[[task]]\nkind = 'trim'\nmodel = 'beaver'\nspeedd = 45\n")
    with pytest.raises(ScenarioError, match=r"unknown key 'speedd'; allowed: .*speed"):
        run_scenario(bad, tmp_path)
    bad.write_text("[[task]]\nkind = 'trimm'\nmodel = 'beaver'\n")
    with pytest.raises(ScenarioError, match="unknown kind 'trimm'"):
        run_scenario(bad, tmp_path)
    bad.write_text("[[task]]\nkind = 'trim'\nmodel = 'beaver'\naltitude = '2000 parsecs'\n")
    with pytest.raises(ScenarioError, match="altitude"):
        run_scenario(bad, tmp_path)
    with pytest.raises(ScenarioError, match="does not exist"):
        run_scenario(tmp_path / "missing.toml", tmp_path)


def run_cli(capsys, *args):
    try:
        status = main(list(args))
    except SystemExit as exc:
        status = exc.code
    out, err = capsys.readouterr()
    return status, out, err


def test_cli_trim_json_and_failure_status(capsys):
    status, out, _ = run_cli(
        capsys, "trim", "beaver", "--speed", "45", "--altitude", "2000ft", "--verify", "5", "--json"
    )
    assert status == 0
    data = json.loads(out)
    for key in ("model", "condition", "success", "status", "iterations", "solve_time_s", "state", "controls",
                "parameters", "outputs", "residuals", "max_residual", "verification"):  # fmt: skip
        assert key in data
    assert data["condition"]["altitude"] == pytest.approx(609.6)
    status, out, _ = run_cli(
        capsys, "trim", "beaver", "--speed", "87.5kt", "--climb-angle", "30deg", "--json"
    )
    assert status == 1
    data = json.loads(out)
    assert data["success"] is False and "manifold_pressure" in data["message"]
    status, _, err = run_cli(capsys, "trim", "beaver", "--speed", "45", "--fix", "throttle=1")
    assert status == 2 and "unknown control 'throttle'" in err
    status, _, err = run_cli(capsys, "trim", "beaver", "--climb-angle", "steep")
    assert status == 2 and "--climb-angle" in err


def test_cli_sweep_csv_and_plot(capsys, tmp_path):
    csv_path, png = tmp_path / "s.csv", tmp_path / "s.png"
    status, _out, _ = run_cli(capsys, "sweep", "beaver", "--speed", "40:50:3", "--altitude", "0,1000",
                             "--csv", str(csv_path), "--plot", str(png), "--quiet")  # fmt: skip
    assert status == 0
    assert len(csv_path.read_text().splitlines()) == 7
    assert png.stat().st_size > 1000
    status, _, err = run_cli(capsys, "sweep", "beaver", "--speed", "45")
    assert status == 2 and "swept flag" in err


def test_a_scenario_loads_each_model_once(tmp_path, monkeypatch):
    """Two tasks on the Beaver and one on another mass option: two models built, not three; the
    cache lives only while the scenario runs."""
    import ocp.scenario.values as values

    built = []
    real = values.load_model
    monkeypatch.setattr(values, "load_model", lambda name, **kw: built.append((name, kw)) or real(name, **kw))
    file = tmp_path / "two.toml"
    file.write_text(
        "[[task]]\nkind = 'trim'\nname = 'a'\nmodel = 'beaver'\nspeed = 45\n"
        "[[task]]\nkind = 'trim'\nname = 'b'\nmodel = 'beaver'\nspeed = 50\n"
        "[[task]]\nkind = 'trim'\nname = 'c'\nmodel = 'beaver'\nspeed = 45\nmodel_options = { mass = 2000 }\n"
    )
    results = run_scenario(file, tmp_path / "out")
    assert [r.success for r in results] == [True] * 3
    assert built == [("beaver", {}), ("beaver", {"mass": 2000})]
    assert values._shared_models is None
