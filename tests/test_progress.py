"""Progress of long work on stderr: ``ocp solve`` (IPOPT's iterations, the mesh history under
refinement), ``ocp sweep`` (its bar), ``--json`` keeping stdout clean, ``--quiet`` silencing it, a
terminal redrawn in place; and ``Maneuver.solve(progress=...)`` in Python, silent by default."""

from __future__ import annotations

import fcntl
import io
import json
import os
import pty
import re
import struct
import subprocess
import sys
import termios

import pytest
from test_maneuver import Brachistochrone, rest_to_rest

from ocp.core.errors import InputError
from ocp.core.progress import StatusLine
from ocp.maneuvers.problem import Maneuver
from ocp.maneuvers.progress import SolveProgress, passes_expected

CLIMB = """[[task]]
kind = "solve"
name = "climb"
model = "f4_climb"
objective = "time"

[task.mesh]
intervals = {intervals}
degree = 3

[task.solve]
max_refinements = 1
tolerance = 1e-4

[[task.phases]]
name = "climb"
duration = [50, 400]
duration_guess = 350
initial = {{ range = 0, h = 100, V = 136, gamma = 0, mass = 19030 }}
final = {{ h = 20000, mach = 1.0, gamma = 0 }}
bounds = {{ h = [100, 20000], alpha = ["-8deg", "8deg"], mach = [0.1, 1.8] }}
"""


def ocp(tmp_path, *args, stderr=subprocess.PIPE) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "ocp", *args], cwd=tmp_path, stdout=subprocess.PIPE, stderr=stderr,
        text=True, timeout=300,
    )  # fmt: skip


def climb_file(tmp_path, intervals: int = 20) -> str:
    (tmp_path / "climb.toml").write_text(CLIMB.format(intervals=intervals))
    return "climb.toml"


# --- the command line -------------------------------------------------------------------------------
def test_solve_reports_on_stderr_and_json_stays_clean_on_stdout(tmp_path):
    done = ocp(tmp_path, "solve", climb_file(tmp_path), "--json")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["success"] is True  # stdout is the JSON alone
    err = done.stderr
    assert "\r" not in err, "not a terminal: plain lines"
    assert re.search(
        r"^mesh 0: 20 intervals, 61 nodes: Solve_Succeeded, \d+ iterations in [\d.]+ s \(build [\d.]+ s\), "
        r"objective 324\.\d+; error estimate \S+$",
        err, re.M,
    ), err  # fmt: skip
    assert re.search(r"^solved in [\d.]+ s: 1 mesh, \d+ IPOPT iterations$", err, re.M), err
    assert len(err.splitlines()) < 12, "a few lines, not one per iteration"


def test_quiet_silences_the_progress(tmp_path):
    done = ocp(tmp_path, "solve", climb_file(tmp_path), "--json", "--quiet")
    assert done.returncode == 0 and done.stderr == ""
    assert json.loads(done.stdout)["status"] == "Solve_Succeeded"


def test_refinement_prints_the_mesh_history_as_it_goes(tmp_path):
    done = ocp(tmp_path, "solve", climb_file(tmp_path, intervals=8), "--refine")
    assert done.returncode == 0, done.stderr
    mesh = [
        line
        for line in done.stderr.splitlines()
        if re.match(r"mesh \d: \d+ intervals, \d+ nodes: \w+, \d+ iterations in ", line)
    ]
    assert len(mesh) == 2, done.stderr
    assert mesh[0].startswith("mesh 0: 8 intervals, 25 nodes: Solve_Succeeded")
    assert re.search(r"error estimate \S+ > tolerance 0\.0001; at least 1 more pass expected", mesh[0])
    assert mesh[1].startswith("mesh 1: ") and "refinement limit reached (max_refinements)" in mesh[1]
    assert "solved in" in done.stderr and "2 meshes" in done.stderr
    assert "f4_climb: solved" in done.stdout  # the report, on stdout


def test_a_terminal_sees_the_iterations_redrawn_in_place(tmp_path):
    primary, secondary = pty.openpty()
    fcntl.ioctl(secondary, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 250, 0, 0))  # 250 columns
    try:
        proc = subprocess.Popen(
            [sys.executable, "-m", "ocp", "solve", climb_file(tmp_path), "--json"],
            cwd=tmp_path, stdout=subprocess.PIPE, stderr=secondary, text=True,
        )  # fmt: skip
        os.close(secondary)
        chunks = []
        while True:
            try:
                chunk = os.read(primary, 4096)
            except OSError:  # the terminal closed with the process
                break
            if not chunk:
                break
            chunks.append(chunk)
        out, _ = proc.communicate(timeout=300)
    finally:
        os.close(primary)
    err = b"".join(chunks).decode()
    assert proc.returncode == 0 and json.loads(out)["success"] is True
    assert re.search(
        r"\rmesh 0: iteration 0  objective 350  inf_pr \S+  inf_du \S+  elapsed [\d.]+ s", err
    ), err
    assert "\rmesh 0: 20 intervals, 61 nodes: Solve_Succeeded" in err


def test_sweep_json_keeps_its_bar_on_stderr(tmp_path):
    done = ocp(tmp_path, "sweep", "beaver", "--speed", "40:50:40", "--json")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["points"] == 40
    assert re.search(r"^\[#+\] 40/40 trims, [\d.]+ s$", done.stderr, re.M), done.stderr
    quiet = ocp(tmp_path, "sweep", "beaver", "--speed", "40:50:3", "--json", "--quiet")
    assert quiet.returncode == 0 and quiet.stderr == "" and json.loads(quiet.stdout)["points"] == 3


# --- Python ---------------------------------------------------------------------------------------
def brachistochrone() -> Maneuver:
    m = Maneuver(Brachistochrone())
    m.add_phase("slide", duration=(0.5, 10.0), intervals=3, degree=3).initial(x=0, y=0, v=0).final(
        x=10.0, y=5.0
    )
    return m.minimize_time()


def test_the_progress_callable_sees_every_iteration_and_mesh(capfd):
    events = []
    sol = brachistochrone().solve(refine=True, tolerance=1e-6, max_refinements=4, progress=events.append)
    assert capfd.readouterr() == ("", ""), "the library prints nothing"
    kinds = [e["event"] for e in events]
    assert kinds[0] == "mesh_start" and kinds[-2:] == ["verify", "done"]
    meshes = len(sol.mesh_history)
    assert kinds.count("mesh_start") == kinds.count("solve") == kinds.count("mesh_iteration") == meshes >= 2
    for mesh in range(meshes):
        its = [e for e in events if e["event"] == "iteration" and e["mesh"] == mesh]
        assert [e["iteration"] for e in its] == list(range(len(its))) and its
        assert len(its) == sol.mesh_history[mesh]["iterations"] + 1  # IPOPT's iteration 0 too
        times = [e["elapsed_s"] for e in its]
        assert times == sorted(times)
        assert its[-1]["primal_infeasibility"] < 1e-6 and its[-1]["dual_infeasibility"] is not None
    last = [e for e in events if e["event"] == "iteration"][-1]
    assert last["objective"] == pytest.approx(sol.objective, rel=1e-9)
    history = [e for e in events if e["event"] == "mesh_iteration"]
    assert history[0]["tolerance"] == 1e-6 and history[0]["refinements_left"] == 4
    assert events[-1]["success"] is True and events[-1]["meshes"] == meshes


def test_the_printer_redraws_a_terminal_line_and_records_each_mesh():
    stream = io.StringIO()
    m, _ = rest_to_rest()
    m.solve(progress=SolveProgress(status=StatusLine(stream, terminal=True, interval_s=0)))
    text = stream.getvalue()
    iterations = re.findall(r"\rmesh 0: iteration (\d+)  objective", text)
    assert [int(k) for k in iterations] == list(range(len(iterations))) and len(iterations) > 3
    assert re.search(r"\rmesh 0: 10 intervals, 31 nodes: Solve_Succeeded, \d+ iterations", text)
    last = text.split("\n")[-2].split("\r")[-1]
    assert text.endswith("\n") and re.fullmatch(r"solved in [\d.]+ s: 1 mesh, \d+ IPOPT iterations *", last)


def test_an_error_in_the_progress_callable_stops_ipopt_and_is_raised():
    seen = []

    def progress(event):
        seen.append(event)
        if event["event"] == "iteration" and event["iteration"] == 2:
            raise KeyboardInterrupt  # as a Ctrl-C inside the callback would

    m, _ = rest_to_rest()
    with pytest.raises(KeyboardInterrupt):
        m.solve(progress=progress)
    assert [e["iteration"] for e in seen if e["event"] == "iteration"] == [0, 1, 2], "IPOPT stopped at once"
    assert seen[-1]["event"] == "stopped"
    m.solve(progress=None)  # the next solve runs as usual


def test_progress_must_be_a_function_or_a_flag():
    m, _ = rest_to_rest()
    with pytest.raises(InputError, match="progress must be a function"):
        m.solve(progress="yes")


def test_passes_expected_from_the_error_decrease():
    entry = lambda e: {"max_error": e}  # noqa: E731
    assert passes_expected([entry(1e-2)], 1e-6, 5).startswith("at least 1 more pass expected (first mesh")
    assert (
        passes_expected([entry(1e-2), entry(1e-4)], 1e-6, 5) == "about 1 more pass expected (at most 5 left)"
    )
    assert (
        passes_expected([entry(1e-2), entry(1e-3)], 1e-6, 5)
        == "about 3 more passes expected (at most 5 left)"
    )
    assert "more than the 2 left" in passes_expected([entry(1e-2), entry(1e-3)], 1e-6, 2)
    assert "did not decrease" in passes_expected([entry(1e-3), entry(1e-2)], 1e-6, 5)
    assert passes_expected([entry(1e-2), entry(1e-7)], 1e-6, 5) == "tolerance met"
    assert passes_expected([entry(1e-2), entry(1e-3)], 1e-6, 0).startswith("refinement limit reached")


def test_a_sweep_that_first_builds_the_compiled_trim_says_so(tmp_path, monkeypatch, capsys):
    import ocp
    from ocp.cli.app import main
    from ocp.steady import compiled_trim

    monkeypatch.setenv("OCP_CACHE_DIR", str(tmp_path / "cache"))  # nothing built there
    monkeypatch.setenv("OCP_COMPILED_TRIM", "auto")
    beaver = ocp.load_model("beaver")
    assert compiled_trim.builds_first(beaver, compiled_trim.SWEEP_POINTS_TO_BUILD)
    assert not compiled_trim.builds_first(beaver, compiled_trim.SWEEP_POINTS_TO_BUILD - 1)  # no build
    monkeypatch.setenv("OCP_COMPILED_TRIM", "0")
    assert not compiled_trim.builds_first(beaver, compiled_trim.SWEEP_POINTS_TO_BUILD)
    # the command says it before its progress bar (the build takes seconds); --quiet does not
    monkeypatch.setattr(compiled_trim, "builds_first", lambda model, count: True)
    assert main(["sweep", "beaver", "--speed", "40,45"]) == 0
    assert "building the compiled trim of beaver first" in capsys.readouterr().err
    assert main(["sweep", "beaver", "--speed", "40,45", "--quiet"]) == 0
    assert "building" not in capsys.readouterr().err
