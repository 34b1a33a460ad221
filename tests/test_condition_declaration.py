"""The trim condition is declared once (the fields of TrimCondition); the CLI flags, the scenario
keys, sweeps and ``to_dict`` follow that declaration. Unit suffixes follow one rule: a suffix's
dimension must be the variable's own."""

from __future__ import annotations

import dataclasses
import json
import math
import re

import numpy as np
import pytest

import ocp
from ocp.cli import main
from ocp.cli.parser import OneLineParser
from ocp.core.errors import InputError, UnknownNameError
from ocp.core.units import parse_quantity
from ocp.scenario.values import TRIM_KEYS, TRIM_OTHER
from ocp.steady.condition import (
    CONDITION_NAMES,
    NUMBER_FIELDS,
    TrimCondition,
    cli_flag,
    inside_range,
    make_condition,
)

FIELD_NAMES = [f.name for f in dataclasses.fields(TrimCondition)]


def test_the_cli_flags_are_the_fields():
    from ocp.cli.condition_args import add_condition_arguments

    parser = OneLineParser(prog="x")
    add_condition_arguments(parser)
    dests = {a.dest for a in parser._actions if a.dest != "help"}
    assert dests == set(FIELD_NAMES)
    flags = {s for a in parser._actions for s in a.option_strings if s not in ("-h", "--help")}
    assert flags == {cli_flag(f) for f in dataclasses.fields(TrimCondition)}
    assert {"--speed", "--climb-angle", "--fix", "--set", "--ignore-limits"} <= flags


def test_scenario_keys_and_trim_keywords_are_the_fields():
    assert set(TRIM_KEYS) | TRIM_OTHER == set(FIELD_NAMES) == set(CONDITION_NAMES)


def test_to_dict_keys_are_field_names_and_round_trip(beaver):
    point = ocp.trim(beaver, speed=45.0, altitude=600.0, roll_rate=0.1, fix={"flaps": 0.0})
    cond = point.condition.to_dict()
    assert set(cond) <= set(FIELD_NAMES)
    again = ocp.trim(beaver, **cond)
    assert again.condition == point.condition


def test_unknown_trim_keyword_lists_the_fields(beaver):
    with pytest.raises(UnknownNameError) as info:
        ocp.trim(beaver, speed=45.0, altitud=0.0)
    assert "altitud" in str(info.value) and "altitude" in str(info.value)


def test_trim_accepts_a_model_name():
    assert ocp.trim("beaver", speed=45.0).success


def test_trim_docstring_lists_every_condition_with_its_unit():
    for f in dataclasses.fields(TrimCondition):
        assert f"{f.name} :" in ocp.trim.__doc__


@pytest.mark.parametrize(
    ("text", "unit"),
    [("5000ft", "kg m^2"), ("3deg", "RPM"), ("2m", "-"), ("10kt", "rad"), ("1g", "-"), ("3deg", None)],
)
def test_a_suffix_of_another_dimension_is_refused_naming_the_unit(text, unit):
    with pytest.raises(InputError) as info:
        parse_quantity(text, unit, what="x")
    if unit not in (None, "-"):
        assert unit in str(info.value)


@pytest.mark.parametrize(("text", "unit", "value"), [("5000", "kg m^2", 5000.0), ("2400RPM", "RPM", 2400.0),
                                                      ("50%", "-", 0.5), ("250kt", "m/s", 250 * 1852 / 3600)])  # fmt: skip
def test_a_suffix_of_the_same_dimension_or_the_unit_itself_is_accepted(text, unit, value):
    assert parse_quantity(text, unit) == pytest.approx(value)


@pytest.mark.parametrize(
    ("args", "unit"),
    [
        (["trim", "beaver", "--speed", "45", "--set", "Ixx=5000ft"], "kg m^2"),
        (["trim", "beaver", "--speed", "45", "--fix", "rpm=3deg"], "RPM"),
        (["simulate", "beaver", "--duration", "1", "--control", "rpm=3deg"], "RPM"),
    ],
)
def test_cli_refuses_wrong_dimension_suffixes_with_exit_2(capsys, args, unit):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("ocp: error:") and unit in err and len(err.strip().splitlines()) == 1


def test_scenario_refuses_wrong_dimension_suffixes(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(
        '[[task]]\nkind = "trim"\nmodel = "beaver"\nspeed = 45.0\nparameters = { Ixx = "5000ft" }\n'
    )
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    assert "kg m^2" in capsys.readouterr().err


def test_scenario_booleans_must_be_booleans(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text('[[task]]\nkind = "trim"\nmodel = "beaver"\nspeed = 45.0\nenforce_limits = "no"\n')
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    assert "enforce_limits" in capsys.readouterr().err


def test_sweep_grid_names_follow_the_declaration(beaver):
    result = ocp.sweep(beaver, {"speed": [40.0, 45.0]}, altitude=300.0)
    assert [p.condition.speed for p in result.points] == [40.0, 45.0]
    assert json.dumps(result.to_dict(), allow_nan=False)


def _ends(f):
    """Values at, just inside and just outside each end of a numeric field's range."""
    lo, hi = f.metadata["limits"]
    out = [0.0, 1.0, -1.0]
    for end in (lo, hi):
        if math.isfinite(end):
            step = max(abs(end), 1.0) * 1e-9
            out += [end, end - step, end + step]
    return out


@pytest.mark.parametrize("f", NUMBER_FIELDS, ids=lambda f: f.name)
def test_a_sweep_checks_each_grid_value_as_trim_would(beaver, f):
    """A sweep that varies only conditions checks each grid value by its field's range alone; the
    values it refuses, and its messages, are those of the whole condition check."""
    base = {"speed": 45.0}
    for value in _ends(f):
        try:
            make_condition(beaver, **{**base, f.name: value})
            refused = None
        except InputError as exc:
            refused = str(exc)
        try:
            ocp.sweep(beaver, {f.name: [value]}, **({} if f.name == "speed" else base))
            swept = None
        except InputError as exc:
            swept = str(exc)
        assert swept == refused, (f.name, value)


def test_a_range_rule_has_its_open_ends_in_the_generated_status():
    import casadi as ca

    for f in NUMBER_FIELDS:
        x = ca.SX.sym("x")
        rule = ca.Function("rule", [x], [inside_range(f.name, x)])
        for value in _ends(f):
            assert bool(rule(value)) == inside_range(f.name, value), (f.name, value)
        assert not bool(rule(float("nan"))) and not inside_range(f.name, float("nan"))


@pytest.mark.parametrize(
    "values, message",
    [
        (np.array([40.0, np.nan]), "must be finite, got nan"),
        (np.array([40.0, np.inf]), "must be finite, got inf"),
        (np.array([True, False]), "must be numbers, got "),
        (np.array([], dtype=float), "no values for 'speed'"),
        (np.array([45.0, -3.0]), "speed = -3 m/s is outside"),
        ([45.0, 0.0], "speed = 0 m/s is outside"),
    ],
    ids=["nan", "inf", "bools", "empty", "negative-array", "zero-list"],
)
def test_a_sweep_grid_array_is_checked_as_a_list_is(beaver, values, message):
    with pytest.raises(InputError, match=re.escape(message)):
        ocp.sweep(beaver, {"speed": values})


@pytest.mark.parametrize(
    "name, value, hinted",
    [("heading", 90.0, True), ("climb_angle", 5.0, True), ("climb_angle", 2.5, True),
     ("heading", math.radians(400.0), False), ("climb_angle", math.radians(120.0), False),
     ("climb_angle", 1.6, False), ("turn_rate", 100.0, True)],
)  # fmt: skip
def test_a_bare_number_of_degrees_is_told_to_write_deg(beaver, name, value, hinted):
    """The hint is for a number typed without a unit, not for one converted from degrees; the unit
    it gives is one the condition takes (deg/s for a rate)."""
    with pytest.raises(InputError) as info:
        make_condition(beaver, speed=45.0, **{name: value})
    assert ("write " in str(info.value)) is hinted, str(info.value)
    if hinted:
        written = str(info.value).split("(write ")[1].split(" for degrees")[0]
        unit = dataclasses.fields(TrimCondition)[FIELD_NAMES.index(name)].metadata["unit"]
        assert parse_quantity(written, unit) == pytest.approx(math.radians(value))


def test_a_masked_grid_array_is_refused():
    with pytest.raises(InputError, match="must be numbers"):
        ocp.sweep("beaver", {"speed": np.ma.array([40.0, 50.0, 60.0], mask=[0, 1, 0])})
