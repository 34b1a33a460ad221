"""The combined linear analysis (``ocp linearize``, the linearize task): every part is reported, and
a part that cannot be computed says so, with the reason, in the report and in the JSON."""

from __future__ import annotations

import json

import pytest

import ocp
from ocp.linear.analysis import analyse
from ocp.steady.condition import make_condition
from ocp.steady.result import TrimPoint


@pytest.fixture(scope="module")
def navion():
    return ocp.load_model("linear_aero:navion")


def test_stability_derivative_aircraft_get_derivatives_and_criteria(navion):
    result = analyse(navion, ocp.trim(navion))
    assert result.derivatives is not None and result.derivatives_unavailable is None
    # Nelson's Navion is statically stable: every classical sign criterion passes
    assert result.criteria and all(c["pass"] for c in result.criteria)
    # the derivative the data set was built from comes back (Nelson App. B: C_m_alpha = -0.683)
    assert result.derivatives.nondimensional["C_m_alpha"] == pytest.approx(-0.683, rel=2e-3)
    report = result.report()
    assert "static stability criteria" in report and "C_m_alpha < 0" in report


def test_a_model_without_geometry_says_why_it_has_no_derivatives(free_body_wind):
    """A force-free body cannot trim, so its operating point is given by hand (it falls freely)."""
    model = free_body_wind
    point = TrimPoint(
        model=model.name, condition=make_condition(model, speed=50.0), success=True, status="given",
        iterations=0, solve_time_s=0.0, state=model.states.default_dict() | {"V": 50.0},
        controls=model.controls.default_dict(), parameters=model.parameters.default_dict(), outputs={},
        residuals={}, max_residual=0.0,
    )  # fmt: skip
    result = analyse(model, point, aircraft_class="I", category="B")
    assert result.derivatives is None
    assert "reference geometry" in result.derivatives_unavailable
    data = result.to_dict()
    assert data["derivatives"] is None and "reference geometry" in data["derivatives_unavailable"]
    assert "not computed" in result.report()


def test_handling_qualities_have_a_report_and_missing_class_is_stated(navion):
    point = ocp.trim(navion)
    without = analyse(navion, point)
    assert without.handling is None and "class" in without.handling_unavailable
    assert json.loads(json.dumps(without.to_dict()))["handling_qualities"] is None
    rated = analyse(navion, point, aircraft_class="I", category="B")
    text = rated.handling.report()
    assert text.startswith("MIL-F-8785C class I, category B")
    assert all(c["criterion"] in text for c in rated.handling.criteria)


def test_a_divergence_no_mode_criterion_judges_sets_the_verdict():
    # the F-16 at 502 ft/s at sea level, its nominal c.g. aft of the neutral point (C_m_alpha > 0,
    # Stevens & Lewis): the short period splits into real roots, one unstable (about +0.1 1/s)
    f16 = ocp.load_model("f16")
    result = analyse(f16, ocp.trim(f16, 502 * 0.3048))
    unstable = [m for m in result.modes if m.time_to_double_s is not None]
    assert len(unstable) == 1 and unstable[0].name not in ("short_period", "phugoid", "spiral")
    rows = {c["criterion"]: c for c in result.handling.criteria}
    divergence = rows[f"divergence ({unstable[0].name})"]
    assert divergence["level"] == 4 and divergence["values"]["time_to_double_s"] < 55
    assert result.handling.worst_level == 4
    text = result.handling.report()
    assert "worst level 4 (worse than Level 3)" in text and "level None" not in text
    assert "not judged: short period not oscillatory" in text
    # an aircraft without a divergence has no such row
    beaver = ocp.load_model("beaver")
    stable = analyse(beaver, ocp.trim(beaver, 45.0), aircraft_class="I", category="B")
    assert not any(c["criterion"].startswith("divergence") for c in stable.handling.criteria)
