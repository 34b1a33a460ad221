"""Test inputs (``ocp.inputs``, ``ocp simulate --from-trim --input``): the signals have their
defining values, the command adds them to the trim's controls, and bad specifications are
one-line errors."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import ocp


def test_signals_have_their_defining_values():
    d = ocp.inputs.doublet(2.0, start=1.0, width=0.5)
    assert [d(t) for t in (0.9, 1.0, 1.4, 1.5, 1.9, 2.0)] == [0.0, 2.0, 2.0, -2.0, -2.0, 0.0]
    assert [ocp.inputs.step(0.1, 5.0)(t) for t in (4.99, 5.0, 100.0)] == [0.0, 0.1, 0.1]
    assert [ocp.inputs.pulse(3.0, 1.0, 1.0)(t) for t in (0.5, 1.5, 2.0)] == [0.0, 3.0, 0.0]
    r = ocp.inputs.ramp(2.0, start=1.0, stop=3.0)
    assert [r(t) for t in (0.0, 2.0, 3.0, 10.0)] == [0.0, 2.0, 4.0, 4.0]
    s = ocp.inputs.frequency_sweep(1.0, 0.5, 1.5, start=0.0, duration=10.0)
    # the phase 2 pi (f0 t + (f1 - f0) t^2 / (2 T)): at t = 1 s, 2 pi (0.5 + 0.05) = 2 pi 0.55
    assert s(1.0) == pytest.approx(math.sin(2 * math.pi * 0.55)) and s(10.0) == 0.0
    assert d.on(-0.02)(1.2) == pytest.approx(1.98)
    with pytest.raises(ocp.InputError, match="start must be a time"):
        ocp.inputs.step(1.0, -1.0)


def _ocp(*args, cwd):
    return subprocess.run([sys.executable, "-m", "ocp", *args], cwd=cwd, capture_output=True, text=True)


def test_simulate_from_trim_with_a_doublet_adds_it_to_the_trim_elevator(tmp_path):
    done = _ocp("simulate", "beaver", "--duration", "4", "--from-trim", "--speed", "45", "--altitude", "2000ft",
                "--input", "elevator=doublet:2deg:1s:1s", "--json", cwd=tmp_path)  # fmt: skip
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    trim = ocp.trim("beaver", 45.0, altitude=609.6)
    t = np.asarray(data["time"])
    elevator = np.asarray(data["controls"]["elevator"])
    base = trim.controls["elevator"]
    expected = (
        base
        + np.where((t >= 1) & (t < 2), 1, 0) * math.radians(2)
        - np.where((t >= 2) & (t < 3), 1, 0) * math.radians(2)
    )
    assert np.allclose(elevator, expected, atol=1e-12)
    assert data["states"]["h"][0] == pytest.approx(609.6) and data["states"]["V"][0] == pytest.approx(45.0)
    assert np.allclose(data["controls"]["manifold_pressure"], trim.controls["manifold_pressure"])
    q = np.asarray(data["states"]["q"])
    assert np.max(np.abs(q[t < 1.0])) < 1e-6 < np.max(np.abs(q[t > 1.1]))  # steady until the input


@pytest.mark.parametrize(
    "args, message",
    [
        (["--input", "elevator=wobble:1"], "unknown input 'wobble'"),
        (["--input", "elevator=doublet:2deg"], "needs doublet:amplitude:start:width"),
        (["--input", "trottle=step:0.1"], "unknown control 'trottle'"),
        (["--input", "elevator=step:1deg", "elevator=step:2deg"], "given twice"),
        (["--input", "elevator"], "expected CONTROL=KIND:ARGS"),
        (["--speed", "45"], "add it"),
        (["--from-trim", "--speed", "5"], "--from-trim: cannot trim"),
    ],
)
def test_bad_input_specifications_are_one_line_errors(tmp_path, args, message):
    done = _ocp("simulate", "beaver", "--duration", "2", *args, cwd=tmp_path)
    assert done.returncode == 2, done.stdout
    assert message in done.stderr and len(done.stderr.strip().splitlines()) == 1


def test_control_histories_from_csv_are_held_and_inputs_add_to_them(tmp_path):
    (tmp_path / "c.csv").write_text(
        "time [s],elevator [deg],manifold_pressure\n0,-1,23.6\n1,-3,23.6\n2,0.5,25\n"
    )
    model = ocp.load_model("beaver")
    histories = ocp.inputs.from_csv(tmp_path / "c.csv", model.controls)
    e = histories["elevator"]
    assert [round(math.degrees(e(t)), 9) for t in (-1.0, 0.0, 0.99, 1.0, 1.5, 2.0, 50.0)] == [
        -1,
        -1,
        -1,
        -3,
        -3,
        0.5,
        0.5,
    ]
    done = _ocp("simulate", "beaver", "--duration", "3", "--from-trim", "--speed", "45", "--controls-csv", "c.csv",
                "--input", "elevator=step:1deg:2.5s", "--json", cwd=tmp_path)  # fmt: skip
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    t, elevator = np.asarray(data["time"]), np.degrees(data["controls"]["elevator"])
    expected = np.select([t < 1, t < 2, t < 2.5], [-1.0, -3.0, 0.5], 1.5)
    assert np.allclose(elevator, expected, atol=1e-9)
    assert data["controls"]["manifold_pressure"][-1] == pytest.approx(25.0)


@pytest.mark.parametrize(
    "text, message",
    [
        ("time,elevatr\n0,1\n", "unknown control 'elevatr'"),
        ("t,elevator\n0,1\n", "the first column must be 'time'"),
        ("time,elevator\n1,0\n0,0\n", "times must increase"),
        ("time,elevator\n0\n", "1 values for 2 columns"),
        ("time,elevator\n", "at least one row"),
        ("time,elevator\n0,abc\n", "'abc' is not a number"),
    ],
)
def test_bad_control_csvs_are_one_line_errors(tmp_path, text, message):
    (tmp_path / "c.csv").write_text(text)
    done = _ocp("simulate", "beaver", "--duration", "1", "--controls-csv", "c.csv", cwd=tmp_path)
    assert done.returncode == 2 and message in done.stderr, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1


def test_a_scenario_simulate_task_takes_inputs(tmp_path):
    (tmp_path / "s.toml").write_text(
        '[[task]]\nkind = "simulate"\nname = "doublet"\nmodel = "beaver"\nduration = "3s"\n'
        'state = { V = "45m/s", h = "600m" }\ncontrols = { elevator = "-1deg" }\n'
        'inputs = { elevator = "doublet:2deg:1s:0.5s" }\nplot = false\n'
    )
    done = _ocp("run", "s.toml", "--out", "out", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    import csv

    with open(tmp_path / "out" / "doublet.csv") as fh:
        rows = list(csv.DictReader(fh))
    key = next(k for k in rows[0] if k.startswith("elevator"))
    t = np.array([float(r[next(k for k in r if k.startswith("time"))]) for r in rows])
    e = np.array([float(r[key]) for r in rows])
    expected = math.radians(-1) + math.radians(2) * (
        ((t >= 1) & (t < 1.5)) * 1.0 - ((t >= 1.5) & (t < 2)) * 1.0
    )
    assert np.allclose(e, expected, atol=1e-12)


def test_a_scenario_input_that_is_not_understood_is_refused_before_anything_runs(tmp_path):
    (tmp_path / "s.toml").write_text(
        '[[task]]\nkind = "simulate"\nmodel = "beaver"\ninputs = { elevator = "doublet:2deg" }\n'
    )
    done = _ocp("run", "s.toml", "--out", "out", cwd=tmp_path)
    assert done.returncode == 2 and "needs doublet:amplitude:start:width" in done.stderr
    assert not (tmp_path / "out").exists()


def test_the_command_line_filter_drops_casadi_lines_it_names_and_passes_the_rest_at_once():
    import io

    from ocp.core.casadi_messages import LineFilter

    out = io.StringIO()
    stream = LineFilter(out, ("KeyboardInterruptException",))
    stream.write("progress 1/3\r")
    assert out.getvalue() == "progress 1/3\r", "text that is not CasADi's is written at once"
    for piece in (
        "CasADi - ",
        "2026",
        '-12 WARNING("',
        "KeyboardInterruptException",
        '") [ipopt_nlp.cpp:132]',
        "]\n",
    ):
        stream.write(piece)  # CasADi writes its warning in pieces
    for piece in ("CasADi - ", 'WARNING("another")', "\nnext line\n"):
        stream.write(piece)
    stream.flush()
    assert out.getvalue() == 'progress 1/3\rCasADi - WARNING("another")\nnext line\n'


def test_numpy_numbers_of_any_width_are_numbers():
    """A float32, an int64 or a 0-d array is a number like a float: the same trim and simulation."""
    import numpy as np

    import ocp

    model = ocp.load_model("beaver")
    reference = ocp.trim(model, 45.0)
    for speed in (np.float32(45.0), np.int64(45), np.array(45.0)):
        assert ocp.trim(model, speed).state == reference.state
    assert ocp.simulate(model, np.float32(0.5)).time[-1] == 0.5


def test_a_float32_duration_gives_a_float64_time_grid():
    import numpy as np

    import ocp

    result = ocp.simulate("beaver", np.float32(0.3))
    assert np.asarray(result.time).dtype == np.float64 and result.time[-1] == float(np.float32(0.3))


def test_inputs_the_checks_must_keep_taking():
    """What the stricter checks of numbers and option values must still accept: a linear_aero
    table given as a mapping, a sweep's fixed parameters as the pairs a TrimCondition keeps, a
    maximized objective in a scenario, and two trim tasks whose names differ by a figure suffix
    (a trim writes no <name>.png)."""
    import json
    from pathlib import Path

    import ocp.models

    import ocp
    from ocp.maneuvers.from_dict import maneuver_from_dict
    from ocp.scenario.loader import check_scenario
    from ocp.steady.sweeping import sweep_conditions

    data = json.loads((Path(ocp.models.__file__).parent / "derivatives_navion.json").read_text())
    assert ocp.trim(ocp.load_model("linear_aero", data=data)).success
    _, _, conditions = sweep_conditions(
        ocp.load_model("beaver"), {"speed": [40.0]}, parameters=(("mass", 2200.0),)
    )
    assert dict(conditions[0].parameters) == {"mass": 2200.0}
    phase = {"name": "climb", "duration": [50, 400], "initial": {"range": 0, "h": 100, "V": 136, "gamma": 0,
             "mass": 19030}, "final": {"mach": 1.0, "gamma": 0}}  # fmt: skip
    problem = maneuver_from_dict(ocp.load_model("f4_climb"), {"objective": {"kind": "final", "name": "h", "sense": "maximize"},
                                              "phases": [phase]})  # fmt: skip
    assert [t.weight for t in problem.objective] == [-1.0]
    trims = [{"kind": "trim", "model": "beaver", "name": n} for n in ("cruise", "cruise_path")]
    check_scenario({"task": trims, "_path": "s.toml"})


def test_a_free_rate_limit_leaves_the_controls_rate_free():
    """``rate_limits = { alpha = "free" }`` in a scenario (None in Python): no rate limit on it,
    also where an earlier call set one."""
    import ocp
    from ocp.maneuvers.from_dict import maneuver_from_dict

    phase = {"name": "climb", "duration": [50, 400], "initial": {"range": 0, "h": 100, "V": 136, "gamma": 0,
             "mass": 19030}, "final": {"mach": 1.0, "gamma": 0}, "rate_limits": {"alpha": "free"}}  # fmt: skip
    problem = maneuver_from_dict(ocp.load_model("f4_climb"), {"objective": "time", "phases": [phase]})
    assert problem.phases[0].rates == {}
    problem.phases[0].rate_limits(alpha=0.1)
    assert problem.phases[0].rate_limits(alpha=None).rates == {}
