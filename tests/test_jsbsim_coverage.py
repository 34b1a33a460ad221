"""The JSBSim coverage table (ocp.jsbsim.coverage): its rows for an aircraft that works, one the
translator refuses and a glider, its Markdown, its cruise speed, and its command line on a folder
without aircraft.

References: the lift equation (the cruise speed), the ``jsbsim`` 1.3.3 wheel (JSBSim's own trim of
the c172x, which the row compares with) and its aircraft folder (the X15's rocket engine).
"""

from __future__ import annotations

import json
import math

import pytest
from jsbsim_checks import jsbsim, needs_jsbsim

import ocp
from ocp.jsbsim import coverage


def test_cruise_speed_flies_at_the_lift_coefficient():
    """0.5 rho V^2 S C_L = m g at the speed returned, for any wing loading."""
    model = ocp.load_model("beaver")
    h = 1524.0
    for cl in coverage.CRUISE_LIFT_COEFFICIENTS:
        V = coverage.cruise_speed(model, h, cl)
        rho = float(model.atmosphere(h).density)
        lift = 0.5 * rho * V**2 * model.reference_geometry().S * cl
        assert lift == pytest.approx(model.parameters["mass"].default * 9.80665, rel=1e-12)


def test_markdown_marks_each_column_and_counts():
    rows = [
        {"aircraft": "a", "imports": True, "evaluates": True, "trims": True, "matches": True, "reason": "",
         "speed_kt": 100.4, "altitude_ft": 5000.0},
        {"aircraft": "g", "imports": True, "evaluates": True, "trims": None, "matches": None,
         "reason": "no throttle"},
        {"aircraft": "x", "imports": False, "evaluates": False, "trims": False, "matches": False,
         "reason": "ModelError: a | b"},
    ]  # fmt: skip
    lines = coverage.markdown(rows).splitlines()
    assert lines[2] == "| a | yes | yes | yes | yes | n/a | 100 kt, 5000 ft |  |"
    assert lines[3] == "| g | yes | yes | n/a | n/a | n/a |  | no throttle |"
    assert lines[4] == "| x | no | no | no | no | n/a |  | ModelError: a \\| b |"
    assert lines[-1] == "3 aircraft: 2 imports, 2 evaluates, 1 trims, 1 matches."
    rows[0]["jsbsim_trims"], rows[1]["jsbsim_trims"], rows[2]["jsbsim_trims"] = True, None, True
    lines = coverage.markdown(rows).splitlines()
    assert lines[2] == "| a | yes | yes | yes | yes | yes | 100 kt, 5000 ft |  |"
    assert lines[-1] == (
        "3 aircraft: 2 imports, 2 evaluates, 1 trims, 1 matches; JSBSim's own trim succeeds for 2, of which 1 match."
    )


def test_command_line_without_aircraft_folder_is_one_line_error(tmp_path, capsys):
    assert coverage.main(["--root", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: no JSBSim root folder with aircraft/") and "\n" not in err


@needs_jsbsim
def test_rows_for_a_working_a_refused_and_an_unpowered_aircraft(tmp_path):
    """The c172x imports, trims at CL 0.4 (about 110 kt at 5000 ft) and agrees with JSBSim's own
    trim there; the X15's rocket engine is refused with the element named; the SGS glider has no
    throttle and so no level cruise."""
    root = jsbsim.get_default_root_dir()
    row = coverage.check_aircraft("c172x", root, True)
    assert all(row[c] for c in coverage.COLUMNS), row["reason"]
    assert row["lift_coefficient"] == 0.4 and 100 < row["speed_kt"] < 120
    assert row["differences"]["alpha_deg"] < coverage.ALPHA_TOL_DEG
    assert row["ocp_in_jsbsim"]["linear_ft_s2"] < row["jsbsim"]["linear_ft_s2"] + coverage.LINEAR_STEADY_TOL
    json.dumps(row, allow_nan=False)  # strict JSON
    assert row["jsbsim_trims"] is True
    refused = coverage.check_aircraft("X15", root, True)
    assert not refused["imports"] and "<rocket_engine>" in refused["reason"]
    assert refused["jsbsim_trims"] is False  # JSBSim's own trim of the rocket plane fails as well
    glider = coverage.check_aircraft("SGS", root, True)
    assert glider["imports"] and glider["evaluates"] and glider["trims"] is None
    assert glider["jsbsim_trims"] is None  # no engines: no level cruise in JSBSim either
    out = tmp_path / "rows.json"
    assert coverage.main(["--only", "X15", "--json", str(out), "--markdown", str(tmp_path / "t.md")]) == 0
    assert json.loads(out.read_text())[0]["aircraft"] == "X15"
    assert "| X15 | no |" in (tmp_path / "t.md").read_text()
    assert math.isfinite(row["speed_kt"])


def test_command_line_refuses_unknown_aircraft_and_unwritable_files(tmp_path, capsys):
    root = tmp_path / "root"
    (root / "aircraft" / "plane").mkdir(parents=True)
    (root / "aircraft" / "plane" / "plane.xml").write_text("<fdm_config/>")
    assert coverage.main(["--root", str(root), "--only", "plane", "nope"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: no aircraft nope in") and err.endswith("allowed: plane") and "\n" not in err
    assert coverage.main(["--root", str(root), "--json", str(tmp_path / "missing" / "rows.json")]) == 2
    assert "folder" in capsys.readouterr().err and not (tmp_path / "missing").exists()


@needs_jsbsim
def test_ctrl_c_keeps_the_rows_checked_so_far(tmp_path):
    """SIGINT while the second aircraft is checked: exit 130, and the JSON holds the first row."""
    import signal
    import subprocess
    import sys

    out = tmp_path / "rows.json"
    cmd = [sys.executable, "-m", "ocp.jsbsim.coverage", "--only", "X15", "c172x", "737", "--json", str(out)]
    proc = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for line in proc.stderr:
        if line.startswith("[2/3]"):
            break
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert "interrupted" in stderr and "Traceback" not in stderr
    rows = json.loads(out.read_text())
    assert rows[0]["aircraft"] == "X15" and len(rows) < 3
    assert "| X15 | no |" in stdout


@needs_jsbsim
@pytest.mark.parametrize("name", ["c172p", "F4N"])
def test_aircraft_that_read_engine_properties_match_jsbsim(name):
    """The c172p's aerodynamics read its propeller's induced velocity (JSBSim runs the engines
    before the aerodynamics in a frame), the F4N's boundary-layer control its engines' N2: both
    import, trim and agree with JSBSim's own trim."""
    row = coverage.check_aircraft(name, jsbsim.get_default_root_dir(), True)
    assert all(row[c] for c in coverage.COLUMNS), row["reason"]


@needs_jsbsim
def test_an_aircraft_jsbsim_itself_cannot_run_keeps_its_columns():
    """The f104 imports and trims here; JSBSim stops on a property of FlightGear's its files read:
    the row says so, without losing the columns that passed."""
    row = coverage.check_aircraft("f104", jsbsim.get_default_root_dir(), True)
    assert row["imports"] and row["evaluates"] and row["trims"] and not row["matches"]
    assert row["reason"].startswith("JSBSim itself fails to run it")


@needs_jsbsim
def test_a_lift_with_alpha_dot_and_a_drag_of_cl_squared_match_jsbsim():
    """The J3Cub's drag reads aero/cl-squared, JSBSim's previous-frame lift coefficient squared,
    while its lift depends on alpha-dot: cl-squared is then a lag state (exact at the trim) and the
    J3Cub imports, trims and agrees with JSBSim's own trim; the 737 (lift without alpha-dot) keeps
    the current state's value and no extra state."""
    import ocp

    assert ocp.load_model("jsbsim:J3Cub").lagged == ["aero/cl-squared"]
    assert "cl_squared" not in ocp.load_model("jsbsim:737").state_names
    row = coverage.check_aircraft("J3Cub", jsbsim.get_default_root_dir(), True)
    assert all(row[c] for c in coverage.COLUMNS), row["reason"]
