"""The ocp command: success paths and one-line user errors with exit status 2."""

import json
import subprocess
import sys

import pytest

from ocp.cli.app import main


def run_cli(capsys, *args):
    try:
        status = main(list(args))
    except SystemExit as exc:  # argparse's own errors
        status = exc.code
    out, err = capsys.readouterr()
    return status, out, err


def test_models_lists_beaver_with_source(capsys):
    status, out, _ = run_cli(capsys, "models")
    assert status == 0
    assert "beaver" in out and "FDC" in out
    status, out, _ = run_cli(capsys, "models", "--json")
    assert any(m["name"] == "beaver" and m["source"] for m in json.loads(out))


def test_simulate_writes_csv_plot_and_json(capsys, tmp_path):
    csv_path, png = tmp_path / "b.csv", tmp_path / "b.png"
    status, out, err = run_cli(
        capsys, "simulate", "beaver", "--duration", "2", "--state", "V=45", "alpha=7.4deg", "h=2000ft",
        "--control", "elevator=-1.4deg", "--csv", str(csv_path), "--plot", str(png),
    )  # fmt: skip
    assert status == 0, err
    assert csv_path.exists() and png.exists()
    assert "h " in out
    status, out, _ = run_cli(capsys, "simulate", "beaver", "--duration", "0.5", "--state", "V=45", "--json")
    data = json.loads(out)
    assert data["states"]["h"][0] == 0.0 and len(data["time"]) == 51


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["simulate", "cessna", "--duration", "1"], "unknown model 'cessna'; allowed: "),
        (
            ["simulate", "beaver", "--duration", "1", "--state", "speed=3"],
            "unknown state 'speed'; allowed: V,",
        ),
        (["simulate", "beaver", "--duration", "1", "--control", "throttle=1"], "unknown control 'throttle'"),
        (["simulate", "beaver", "--duration", "1", "--set", "weight=1"], "unknown parameter 'weight'"),
        (["simulate", "beaver", "--duration", "1", "--state", "V=fast"], "not a number"),
        (["simulate", "beaver", "--duration", "1", "--state", "V=inf"], "not a finite number"),
        (["simulate", "beaver", "--duration", "1", "--state", "V"], "NAME=VALUE"),
        (["simulate", "beaver", "--duration", "-3"], "duration"),
        (["simulate", "beaver", "--duration", "1", "--set", "mass=-5"], "parameter 'mass'"),
        (["simulate", "beaver", "--duration", "1", "--csv", "/no/such/dir/x.csv"], "does not exist"),
        (["simulate", "beaver"], "--duration"),
    ],
)
def test_user_errors_are_one_line_with_status_2(capsys, args, message):
    status, _out, err = run_cli(capsys, *args)
    assert status == 2
    assert message in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_console_script_runs_as_a_process(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "ocp.cli", "simulate", "beaver", "--duration", "1", "--state", "X=1"],
        capture_output=True, text=True, check=False, cwd=tmp_path,
    )  # fmt: skip
    assert proc.returncode == 2
    assert proc.stderr.startswith("ocp: error: unknown state 'X'")


def test_a_command_line_loads_only_its_own_command():
    import subprocess
    import sys

    code = (
        "import sys; from ocp.cli.app import main; main(['models']); "
        "print(sorted(m for m in sys.modules if m.endswith('_command')))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "['ocp.cli.models_command']"


@pytest.mark.parametrize("args", [["-h", "trim"], ["--help", "sweep"]])
def test_help_before_a_command_lists_every_command(capsys, args):
    with pytest.raises(SystemExit) as info:
        main(args)
    assert info.value.code == 0
    out = capsys.readouterr().out
    assert all(
        name in out
        for name in ("models", "simulate", "trim", "linearize", "sweep", "solve", "codegen", "run")
    )


@pytest.mark.parametrize("json_flag", [(), ("--json",)], ids=["text", "json"])
def test_a_failed_trim_says_why_on_stderr_in_one_line(capsys, json_flag):
    """Stdout keeps the failed point (its report, or its JSON); stderr has the diagnosis, so that
    a script reading stdout into a file still sees why."""
    status, out, err = run_cli(capsys, "trim", "f16", "--speed", "30", *json_flag)
    assert status == 1
    assert err.count("\n") == 1 and err.startswith("ocp: cannot trim f16 at speed = 30 m/s")
    assert "elevator at its upper limit" in err
    if json_flag:
        assert json.loads(out)["success"] is False
    else:
        assert "FAILED" in out


def test_a_failed_maneuver_says_why_on_stderr(capsys):
    status, out, err = run_cli(capsys, "solve", "beaver_turn_entry", "--intervals", "2", "--quiet", "--json")
    assert status == 1 and json.loads(out)["success"] is False
    assert err.startswith("ocp: beaver_turn_entry: inaccurate: the re-simulation deviates")
    assert err.count("\n") == 1


def test_a_sweep_with_points_that_did_not_trim_says_so_on_stderr(capsys):
    status, out, err = run_cli(capsys, "sweep", "f16", "--speed", "20,150", "--quiet", "--json")
    assert status == 1 and [p["success"] for p in json.loads(out)["results"]] == [False, True]
    assert err == "ocp: 1 of 2 grid points did not trim (the report gives each one's reason)\n"


def test_a_scenario_with_a_failed_task_names_it_on_stderr(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(
        '[[task]]\nkind = "trim"\nname = "slow"\nmodel = "beaver"\nspeed = "5m/s"\n'
        '[[task]]\nkind = "trim"\nname = "cruise"\nmodel = "beaver"\nspeed = "45m/s"\n'
    )
    status, _, err = run_cli(capsys, "run", "s.toml", "--quiet")
    assert status == 1
    assert err.splitlines()[-1] == "ocp: 1 of 2 tasks failed: slow"


@pytest.mark.parametrize("stream", ["closed", "absent"])
def test_without_a_stderr_a_failure_still_sets_the_status_and_writes_nothing_to_stdout(
    monkeypatch, capsys, stream
):
    """No stderr to write to (closed, or None as under pythonw): the status still says it, and
    nothing goes to stdout instead."""
    import io

    from ocp.cli.verdict import exit_status

    closed = io.StringIO()
    closed.close()
    monkeypatch.setattr(sys, "stderr", closed if stream == "closed" else None)
    assert exit_status(False, True, False, "trim", "cannot trim") == 1
    assert exit_status(True, False, True, "trim") == 1
    monkeypatch.undo()
    assert capsys.readouterr().out == ""
