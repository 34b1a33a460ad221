"""Display units: ``--units si|imperial|aviation`` changes what people read, never the JSON (SI)."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

import ocp
from ocp.core import display, units
from ocp.core.errors import InputError


def run_ocp(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "ocp", *args], cwd=cwd, capture_output=True, text=True, timeout=300
    )


# Exact or standard definitions (NIST SP 811 appendix B), not this package's constants.
@pytest.mark.parametrize(
    ("text", "si_unit", "si_value"),
    [
        ("1ft", "m", 0.3048),
        ("1nmi", "m", 1852.0),
        ("1mi", "m", 1609.344),
        ("1kt", "m/s", 1852.0 / 3600.0),
        ("1ft/min", "m/s", 0.3048 / 60.0),
        ("1mph", "m/s", 0.44704),
        ("1ft^2", "m^2", 0.09290304),
        ("1lbf", "N", 4.4482216152605),
        ("1slug", "kg", 14.59390293720636),
        ("1lb", "kg", 0.45359237),
        ("1BTU", "J", 1055.05585262),
        ("1hp", "W", 745.69987158227022),
        ("1psf", "Pa", 47.880258980335840),
        ("1psi", "Pa", 6894.7572931683613),
        ("0degC", "K", 273.15),
        ("32degF", "K", 273.15),
        ("212degF", "K", 373.15),
        ("1W/m^2", "W/m^2", 1.0),
        ("1BTU/(h ft^2)", "W/m^2", 3.1545907451),
    ],
)
def test_units_parse_to_their_standard_si_values(text, si_unit, si_value):
    assert units.parse_quantity(text, si_unit) == pytest.approx(si_value, rel=1e-10)


@pytest.mark.parametrize("unit", sorted(units.UNITS))
def test_every_unit_converts_back_and_forth(unit):
    for value in (-3.5, 0.0, 1.0, 1234.5):
        si = units.convert_to_si(value, unit)
        assert units.convert_from_si(si, unit) == pytest.approx(value, abs=1e-9 * max(1.0, abs(value)))


def test_a_unit_of_another_dimension_is_refused():
    with pytest.raises(InputError, match="is a length"):
        units.parse_quantity("3nmi", "m/s")


def test_systems_show_pilots_units():
    assert display.to_display(609.6, "m", "h", "aviation") == (pytest.approx(2000.0), "ft")
    assert display.to_display(5.08, "m/s", "climb_rate", "aviation") == (pytest.approx(1000.0), "ft/min")
    assert display.to_display(1852.0 / 3600.0, "m/s", "V", "aviation") == (pytest.approx(1.0), "kt")
    assert display.to_display(0.3048, "m/s", "V", "imperial") == (pytest.approx(1.0), "ft/s")
    assert display.to_display(14.59390293720636, "kg", "mass", "imperial") == (pytest.approx(1.0), "slug")
    assert display.to_display(math.pi, "rad", "alpha", "si") == (pytest.approx(180.0), "deg")
    assert display.to_display(7.0, "RPM", "rpm", "aviation") == (7.0, "RPM")  # unknown units stay


def test_a_drift_has_no_temperature_offset():
    assert display.difference_to_display(1.0, "K", None, "si") == (1.0, "K")
    display.register_display_unit("imperial", "K", "degF", name="oat_test")
    try:
        assert display.difference_to_display(1.0, "K", "oat_test", "imperial")[0] == pytest.approx(1.8)
        assert display.to_display(273.15, "K", "oat_test", "imperial")[0] == pytest.approx(32.0)
    finally:
        del display.NAMED["imperial"]["oat_test"]


def test_the_unit_tables_are_extensible():
    units.register_unit("furlong", 201.168, "length")
    try:
        assert units.parse_quantity("1furlong", "m") == pytest.approx(201.168)
        display.register_system("racing", {"m": "furlong"})
        assert display.to_display(201.168, "m", "h", "racing") == (pytest.approx(1.0), "furlong")
        with display.display_units("racing"):
            assert display.current_system() == "racing"
        assert display.current_system() == "si"
    finally:
        del units.UNITS["furlong"], display.SYSTEMS["racing"], display.NAMED["racing"]
    with pytest.raises(InputError, match="already defined"):
        units.register_unit("ft", 0.3, "length")
    with pytest.raises(InputError, match="is a length"):
        display.register_display_unit("aviation", "m/s", "nmi")
    with pytest.raises(InputError, match="allowed: aviation, imperial, si"):
        display.check_system("metric")


def test_trim_report_in_each_system_and_json_unchanged(tmp_path):
    point = ocp.trim("beaver", speed=45.0, altitude=609.6)
    si = point.report()
    assert "45 m/s" in " ".join(si.split()) and "609.6 m" in " ".join(si.split())
    aviation = " ".join(point.report(units="aviation").split())
    assert f"V {45.0 / units.KT:.8g} kt" in aviation
    assert "h 2000 ft" in aviation
    with ocp.display_units("imperial"):
        imperial = " ".join(point.report().split())
    assert f"V {45.0 / units.FT:.8g} ft/s" in imperial
    # the JSON of the command is SI whatever the display units
    plain = run_ocp("trim", "beaver", "--speed", "45", "--altitude", "2000ft", "--json", cwd=tmp_path)
    aviation_json = run_ocp(
        "trim",
        "beaver",
        "--speed",
        "45",
        "--altitude",
        "2000ft",
        "--json",
        "--units",
        "aviation",
        cwd=tmp_path,
    )
    assert plain.returncode == aviation_json.returncode == 0, aviation_json.stderr
    a, b = json.loads(plain.stdout), json.loads(aviation_json.stdout)
    assert a["state"] == b["state"] and a["controls"] == b["controls"]
    assert b["state"]["h"] == pytest.approx(609.6)


def test_cli_units_on_sweep_models_and_bad_system(tmp_path):
    sweep = run_ocp("sweep", "beaver", "--speed", "40,45", "--units", "imperial", cwd=tmp_path)
    assert sweep.returncode == 0, sweep.stderr
    assert "speed[ft/s]" in sweep.stdout and "elevator[deg]" in sweep.stdout
    row = sweep.stdout.splitlines()[2].split()
    assert float(row[0]) == pytest.approx(40.0 / units.FT, rel=1e-5)
    card = run_ocp("models", "f16", "--units", "aviation", cwd=tmp_path)
    assert card.returncode == 0 and " kt " in card.stdout and " ft " in card.stdout
    bad = run_ocp("trim", "beaver", "--units", "metric", cwd=tmp_path)
    assert bad.returncode == 2
    assert bad.stderr.strip() == "ocp: error: unknown unit system 'metric'; allowed: aviation, imperial, si"


def test_scenario_units_key(tmp_path):
    (tmp_path / "s.toml").write_text(
        'units = "aviation"\n[[task]]\nkind = "trim"\nmodel = "beaver"\nspeed = "45m/s"\n', encoding="utf-8"
    )
    done = run_ocp("run", "s.toml", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert " deg" in done.stdout and "inch Hg" in done.stdout
    (tmp_path / "bad.toml").write_text(
        'units = "cgs"\n[[task]]\nkind = "trim"\nmodel = "beaver"\n', encoding="utf-8"
    )
    bad = run_ocp("run", "bad.toml", cwd=tmp_path)
    assert bad.returncode == 2 and "units: unknown unit system 'cgs'" in bad.stderr
    assert not (tmp_path / "out" / "bad").exists()
