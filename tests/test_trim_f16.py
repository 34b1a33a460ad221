"""F-16 trims against Stevens & Lewis (Aircraft Control and Simulation, Table 3.6-3 and Section 3.6).

Book units: ft/s, degrees for the elevator; the workbench is SI and converts at this boundary."""

import math

import pytest

import ocp
from ocp.core.errors import TrimError

FT = 0.3048


@pytest.fixture(scope="module")
def f16():
    return ocp.load_model("f16")


def test_nominal_trim_table_3_6_3(f16):
    """Column 1: Vt = 502 ft/s, h = 0, xcg = 0.35, wings level, gamma = 0: alpha = theta = 0.03691 rad,
    beta = 0, throttle 0.1385, elevator -0.7588 deg, aileron = rudder = 0."""
    point = ocp.trim(f16, 502 * FT, altitude=0.0, parameters={"xcg": 0.35})
    assert point.success and point.max_residual < 1e-9
    assert point.state["alpha"] == pytest.approx(0.03691, abs=5e-6)
    assert point.state["theta"] == pytest.approx(0.03691, abs=5e-6)
    assert point.controls["throttle"] == pytest.approx(0.1385, abs=5e-5)
    assert math.degrees(point.controls["elevator"]) == pytest.approx(-0.7588, abs=5e-5)
    for name in ("beta",):
        assert point.state[name] == pytest.approx(0.0, abs=1e-7)
    for name in ("aileron", "rudder"):
        assert point.controls[name] == pytest.approx(0.0, abs=1e-7)
    # engine power at its commanded value (the power lag is steady)
    assert f16.xdot(point.state, point.controls)["power"] == pytest.approx(0.0, abs=1e-9)


def test_pull_up_needs_more_than_full_throttle(f16):
    """Stevens & Lewis' 0.3 rad/s pull-up at 502 ft/s (xcg 0.3) needs throttle 1.023: only without limits."""
    point = ocp.trim(f16, 502 * FT, pull_up_rate=0.3, enforce_limits=False, parameters={"xcg": 0.3})
    assert point.controls["throttle"] == pytest.approx(1.023, abs=5e-4)
    assert point.state["q"] == pytest.approx(0.3, abs=1e-12)
    with pytest.raises(TrimError, match="throttle at its upper limit 1"):
        ocp.trim(f16, 502 * FT, pull_up_rate=0.3, parameters={"xcg": 0.3})


def test_slow_trim_is_flagged_outside_the_table_envelope(f16):
    """The book's 130 ft/s trim sits at alpha = 45.6 deg, just past the tables (extrapolated)."""
    point = ocp.trim(f16, 130 * FT, parameters={"xcg": 0.35})
    assert point.success
    assert math.degrees(point.state["alpha"]) == pytest.approx(45.6, abs=0.05)
    assert any(m.name == "alpha" for m in point.outside_envelope)


def test_coordinated_turn(f16):
    rate = math.radians(10)
    point = ocp.trim(f16, 502 * FT, turn_rate=rate)
    assert point.outputs["lateral_load_factor"] == pytest.approx(0.0, abs=1e-10)
    assert f16.xdot(point.state, point.controls)["psi"] == pytest.approx(rate, abs=1e-10)
    assert point.outputs["load_factor"] > 1.0
    assert max(d["value"] for d in point.verify(5.0)["drift"]) < 1e-5


def test_climb_beyond_the_engine_fails_with_the_throttle_named(f16):
    """At 9 km the thinner air leaves too little thrust for a 30 deg climb at 502 ft/s."""
    with pytest.raises(TrimError) as err:
        ocp.trim(f16, 502 * FT, altitude=9000.0, climb_angle=math.radians(30))
    message = str(err.value)
    assert "throttle at its upper limit 1" in message and "V_dot" in message


def test_an_inverted_steady_state_is_no_sideslip_trim(f16):
    """At 200 m/s and 3000 m the upright steady sideslip runs out of rudder just below 10 deg; the
    solver then finds a steady state banked past 90 deg with negative g, which is not the trim asked
    for."""
    upright = ocp.trim(f16, 200.0, altitude=3000.0, sideslip=math.radians(9.5))
    assert abs(upright.state["phi"]) < math.pi / 2 and upright.outputs["load_factor"] > 0
    with pytest.raises(
        TrimError, match=r"inverted flight \(bank 139\.\d deg, load factor -0\.7\d+\)"
    ) as info:
        ocp.trim(f16, 200.0, altitude=3000.0, sideslip=math.radians(10.0))
    point = info.value.trim_point
    assert not point.success and point.max_residual < 1e-8  # steady, but not upright


def test_smooth_table_options_trim_across_the_envelope():
    """The B-spline tables (for optimal control) trim as reliably as the book's linear lookup."""
    smooth = ocp.load_model("f16", interpolation="bspline", engine="smooth")
    result = ocp.sweep(smooth, {"speed": [130.0, 180.0, 230.0, 280.0], "altitude": [0.0, 5000.0, 10000.0]})
    assert result.succeeded == len(result.points), result.report()
    assert max(p.max_residual for p in result.points) < 1e-9


def test_a_trim_fixing_more_than_it_frees_says_so_and_prints_nothing_else(capsys):
    """A fixed throttle in level flight: 11 conditions for 10 unknowns, generally no trim; the
    message names the counts and what to free, and CasADi's own warning stays off stderr."""
    f16 = ocp.load_model("f16")
    with pytest.raises(ocp.TrimError) as info:
        ocp.trim(f16, 150.0, fix={"throttle": 0.3})
    message = str(info.value)
    assert "leaves 10 unknowns free for 11 conditions" in message and "climb_angle='free'" in message
    # where the extra conditions agree (the lateral ones of a symmetric aircraft), it trims
    point = ocp.trim(f16, 150.0, fix={"aileron": 0.0, "rudder": 0.0})
    assert point.success and abs(point.state["beta"]) < 1e-8
    captured = capsys.readouterr()
    assert "overconstrained" not in captured.err and "overconstrained" not in captured.out
