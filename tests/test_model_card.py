"""Models describe themselves: ``ocp models MODEL [--json]`` (every state, control, parameter and
output with unit, limits, default and valid range, and the sources), ``ocp --version``, and
readable ``repr`` of models and results."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

import ocp
from ocp.core.model_card import model_card


def _ocp(*args, cwd):
    return subprocess.run([sys.executable, "-m", "ocp", *args], cwd=cwd, capture_output=True, text=True)


@pytest.mark.parametrize("name", ["beaver", "f16", "linear_aero", "f4_climb"])
def test_the_card_lists_every_variable_with_its_declared_numbers(name):
    model = ocp.load_model(name)
    card = json.loads(json.dumps(model_card(model), allow_nan=False))  # strict JSON
    for key, schema in (("states", model.states), ("controls", model.controls),
                        ("parameters", model.parameters), ("outputs", model.outputs)):  # fmt: skip
        assert [row["name"] for row in card[key]] == schema.names
        for row, var in zip(card[key], schema.variables, strict=True):
            assert row["unit"] == var.unit and row["description"] == var.description
            if "lower" in row:
                assert row["lower"] == (var.lower if math.isfinite(var.lower) else None)
                assert row["upper"] == (var.upper if math.isfinite(var.upper) else None)
    assert card["source"] == model.source and card["scope"].startswith("in flight only")
    enveloped = {e["name"] for e in card["envelope"]}
    assert enveloped == {v.name for s in (model.states, model.controls, model.outputs) for v in s.variables
                         if math.isfinite(v.valid_lower) or math.isfinite(v.valid_upper)}  # fmt: skip


def test_ocp_models_model_prints_limits_in_degrees_and_json(tmp_path):
    done = _ocp("models", "beaver", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    text = done.stdout
    assert "elevator" in text and "[-20 deg, 20 deg]" in text and "manifold_pressure" in text
    assert "valid range" in text and "[35, 55]" in text and "source: Rauw" in text
    done = _ocp("models", "linear_aero:b747", "--json", cwd=tmp_path)
    data = json.loads(done.stdout)
    assert data["reference_speed"] == pytest.approx(235.9) and data["controls"][0]["name"] == "elevator"


def test_ocp_models_unknown_model_is_a_one_line_error(tmp_path):
    done = _ocp("models", "concorde", cwd=tmp_path)
    assert done.returncode == 2 and "unknown model 'concorde'" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1


def test_version(tmp_path):
    from importlib.metadata import version

    done = _ocp("--version", cwd=tmp_path)
    assert done.returncode == 0 and done.stdout.strip() == f"ocp {version('ocp-flight')}"


def test_reprs_are_one_readable_line():
    model = ocp.load_model("beaver")
    assert repr(model) == "<Beaver 'beaver': 12 states, 6 controls, 7 parameters, 15 outputs, wind layout>"
    point = ocp.trim(model, 45.0)
    assert repr(point).startswith("<TrimPoint beaver at speed = 45 m/s") and "success" in repr(point)
    sweep = ocp.sweep(model, {"speed": [40.0, 45.0]})
    assert repr(sweep) == "<SweepResult beaver over speed (2): 2 of 2 trimmed>"
    sim = ocp.simulate(model, 1.0)
    assert repr(sim) == "<SimulationResult beaver: 0 to 1 s, 101 samples, cvodes>"
    for text in (repr(model), repr(point), repr(sweep), repr(sim)):
        assert "\n" not in text and len(text) < 200
