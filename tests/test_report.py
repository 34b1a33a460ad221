"""``ocp run FILE --report report.html``: one self-contained HTML page of a scenario run.

A cheap scenario (a verified Beaver trim, its linearization, a small sweep) runs once through the
CLI; the page is parsed with ``html.parser`` and checked for a section per task, the expected
tables and headers, every figure the tasks wrote embedded byte for byte, and no reference to any
file, network address, script or style sheet. Display units, a bad report path, a failing task and
an interrupt are checked on runs of their own.
"""

from __future__ import annotations

import base64
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from html.parser import HTMLParser
from pathlib import Path

import pytest

SCENARIO = '''
title = "Beaver <cruise> & modes"
description = """
A verified cruise trim, its linear analysis and a small speed sweep.

Second paragraph, with <b>markup</b> that must show as text.
"""
output = "out"

[[task]]
kind = "trim"
name = "cruise"
model = "beaver"
speed = "45m/s"
altitude = "2000ft"
verify = "2s"

[[task]]
kind = "linearize"
name = "modes"
model = "beaver"
speed = "45m/s"
altitude = "2000ft"

[[task]]
kind = "sweep"
name = "speeds"
model = "beaver"
altitude = "2000ft"
grid = { speed = "40:50:3" }
'''

TRIM_ONLY = """
title = "Beaver cruise"
output = "out"

[[task]]
kind = "trim"
name = "cruise"
model = "beaver"
speed = "45m/s"
altitude = "2000ft"
"""

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def run_ocp(cwd: Path, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "ocp", *args], cwd=cwd, capture_output=True, text=True, timeout=timeout, check=False
    )  # fmt: skip


class Page(HTMLParser):
    """The parts of a report page the tests look at: sections, tables (caption, header cells,
    rows of cell texts, the section they are in), images, every attribute, every tag name."""

    def __init__(self, text: str):
        super().__init__(convert_charrefs=True)
        self.tags: list[str] = []
        self.attributes: list[tuple[str, str, str]] = []  # tag, attribute, value
        self.sections: dict[str, dict] = {}
        self.tables: list[dict] = []
        self.images: list[dict] = []
        self.links: list[str] = []
        self.text: list[str] = []
        self._section: str | None = None
        self._table: dict | None = None
        self._cell: list[str] | None = None
        self._row: list[str] | None = None
        self._in_head = False
        self._capture: list[str] | None = None
        self._h2: list[str] | None = None
        self.feed(text)
        self.close()

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.append(tag)
        self.attributes += [(tag, k, v or "") for k, v in attrs]
        if tag == "section":
            self._section = a.get("id")
            self.sections[self._section] = {"class": a.get("class", ""), "title": "", "badges": []}
        elif tag == "h2" and self._section:
            self._h2 = []
        elif tag == "span" and "badge" in a.get("class", "") and self._section:
            self._capture = []
        elif tag == "table":
            self._table = {
                "section": self._section,
                "caption": "",
                "headers": [],
                "rows": [],
                "class": a.get("class"),
            }
            self.tables.append(self._table)
        elif tag == "thead":
            self._in_head = True
        elif tag == "tr" and self._table is not None and not self._in_head:
            self._row = []
        elif tag in ("td", "th", "caption") and self._table is not None:
            self._cell = []
        elif tag == "img":
            self.images.append({**a, "section": self._section})
        elif tag == "a" and "href" in a:
            self.links.append(a["href"])

    def handle_endtag(self, tag):
        if tag == "section":
            self._section = None
        elif tag == "h2" and self._h2 is not None and self._section:
            self.sections[self._section]["title"] = "".join(self._h2).strip()
            self._h2 = None
        elif tag == "span" and self._capture is not None:
            self.sections[self._section]["badges"].append("".join(self._capture).strip())
            self._capture = None
        elif tag == "table":
            self._table = None
        elif tag == "thead":
            self._in_head = False
        elif tag == "caption" and self._table is not None and self._cell is not None:
            self._table["caption"] = "".join(self._cell).strip()
            self._cell = None
        elif tag in ("td", "th") and self._table is not None and self._cell is not None:
            text = " ".join("".join(self._cell).split())
            if self._in_head:
                self._table["headers"].append(text)
            elif self._row is not None:
                self._row.append(text)
            self._cell = None
        elif tag == "tr" and self._row is not None and self._table is not None:
            self._table["rows"].append(self._row)
            self._row = None

    def handle_data(self, data):
        self.text.append(data)
        for part in (self._cell, self._h2, self._capture):
            if part is not None:
                part.append(data)

    def section_of(self, name: str) -> str:
        found = [k for k in self.sections if k.endswith("-" + name)]
        assert len(found) == 1, (name, list(self.sections))
        return found[0]

    def table(self, section: str, caption: str) -> dict:
        found = [t for t in self.tables if t["section"] == section and t["caption"].startswith(caption)]
        assert found, (caption, [t["caption"] for t in self.tables if t["section"] == section])
        return found[0]


@pytest.fixture(scope="session")
def run(tmp_path_factory):
    """The scenario run once with --json and --report: (folder, results, page text, stderr)."""
    folder = tmp_path_factory.mktemp("report")
    (folder / "scenario.toml").write_text(SCENARIO)
    proc = run_ocp(folder, "run", "scenario.toml", "--json", "--report", "report.html")
    assert proc.returncode == 0, proc.stderr
    return folder, json.loads(proc.stdout), (folder / "report.html").read_text(encoding="utf-8"), proc.stderr


@pytest.fixture(scope="session")
def page(run) -> Page:
    return Page(run[2])


def test_every_task_has_a_section_with_its_verdict_and_summary(run, page):
    _, results, text, _ = run
    assert "<title>Beaver &lt;cruise&gt; &amp; modes</title>" in text
    assert "<b>markup</b>" not in text and "&lt;b&gt;markup&lt;/b&gt;" in text  # escaped
    assert "A verified cruise trim" in "".join(page.text)
    for r in results:
        sid = page.section_of(r["name"])
        section = page.sections[sid]
        assert section["title"].startswith(r["name"]) or r["name"] in section["title"]
        assert "ok" in section["badges"]
        assert f"#{sid}" in page.links  # the table of contents links to it
    for r in results:  # each task's summary line is on the page
        first = r["name"]
        assert first in "".join(page.text)


def test_trim_tables_show_state_controls_outputs_with_units(page):
    sid = page.section_of("cruise")
    for caption in ("State", "Controls", "Outputs"):
        t = page.table(sid, caption)
        assert t["headers"] == ["name", "value", "unit"]
    state = {row[0]: row for row in page.table(sid, "State")["rows"]}
    assert state["V"][2] == "m/s" and float(state["V"][1]) == pytest.approx(45.0)
    assert state["alpha"][2] == "deg"  # angles in degrees, the SI value beside them
    assert "rad" in state["alpha"][1]
    assert state["h"][2] == "m" and float(state["h"][1]) == pytest.approx(609.6)
    condition = {row[0]: row[1] for row in page.table(sid, "Condition")["rows"]}
    assert condition["speed"] == "45 m/s"
    drift = page.table(sid, "Verification drift")
    assert drift["headers"][:3] == ["state", "largest drift", "unit"]


def test_linearize_tables_show_modes_with_levels_and_derivatives(page):
    sid = page.section_of("modes")
    modes = page.table(sid, "Modes of the linear model")
    headers = modes["headers"]
    assert "HQ level" in headers and "\u03b6" in headers and "\u03c9n [rad/s]" in headers
    assert "time constant [s]" in headers
    names = [row[0] for row in modes["rows"]]
    for mode in ("short period", "phugoid", "dutch roll", "roll", "spiral"):
        assert any(n.startswith(mode) for n in names), names
    level = headers.index("HQ level")
    assert all(row[level].startswith("Level") for row in modes["rows"] if row[0].startswith("short period"))
    handling = page.table(sid, "MIL-F-8785C")
    assert handling["headers"][-1] == "level"
    motion = page.table(sid, "Non-dimensional motion derivatives")
    assert "alpha [1/rad]" in motion["headers"]
    assert [row[0] for row in motion["rows"]] == ["C_D", "C_Y", "C_L", "C_l", "C_m", "C_n"]
    page.table(sid, "Non-dimensional control derivatives")
    assert page.table(sid, "State")["headers"] == ["name", "value", "unit"]  # the trim it came from


def test_sweep_section_counts_and_lists_the_points(run, page):
    sid = page.section_of("speeds")
    summary = {row[0]: row[1] for row in page.table(sid, "Summary")["rows"]}
    assert summary == {"points": "3", "trimmed": "3", "failed": "0", "outside the data envelope": "0"}
    points = page.table(sid, "Trim points")
    assert points["headers"][:3] == ["speed [m/s]", "verdict", "alpha [deg]"]
    assert [float(r[0]) for r in points["rows"]] == [40.0, 45.0, 50.0]
    assert all(r[1] == "ok" for r in points["rows"])


def test_every_figure_the_tasks_wrote_is_embedded(run, page):
    folder, results, _, _ = run
    embedded = [base64.b64decode(img["src"].split(",", 1)[1]) for img in page.images]
    figures = [f for r in results for f in r["files"] if f.endswith(".png")]
    assert len(figures) >= 4  # verification, s-plane, doublets, sweep
    for img in page.images:
        assert img["src"].startswith("data:image/png;base64,")
        assert img.get("alt")
    for f in figures:
        raw = (folder / f).read_bytes()
        assert raw.startswith(PNG_SIGNATURE)
        assert raw in embedded, f
    assert all(b.startswith(PNG_SIGNATURE) for b in embedded)
    assert len(embedded) == len(figures)
    assert len([t for t in page.tags if t == "figcaption"]) == len(figures)


def test_the_page_is_self_contained(run, page):
    text = run[2]
    for tag, attribute, value in page.attributes:
        if attribute in ("src", "href", "srcset", "action", "data", "poster"):
            assert value.startswith(("data:", "#")), (tag, attribute, value[:80])
    assert "script" not in page.tags and "link" not in page.tags and "iframe" not in page.tags
    assert not re.search(r"<script\b|<link\b|@import|url\(", text, re.IGNORECASE)
    assert not re.search(r"(src|href)\s*=\s*[\"']?\s*(https?:|file:|//)", text, re.IGNORECASE)


def test_the_json_is_unchanged_and_no_temporary_is_left(run):
    folder, results, _, stderr = run
    assert "[1/3]" not in stderr and "wrote report" not in stderr  # --json: no progress lines
    assert [r["name"] for r in results] == ["cruise", "modes", "speeds"]
    assert not [p for p in folder.iterdir() if p.name.startswith(".report")]  # no temporary left


def test_write_report_from_python_in_the_display_units_in_force(run, tmp_path, monkeypatch):
    from ocp.core.display import display_units
    from ocp.report import write_report
    from ocp.scenario.values import TaskResult

    folder, results, _, _ = run
    monkeypatch.chdir(folder)  # the result files are relative to the run's folder
    tasks = [
        TaskResult(
            r["name"],
            r["kind"],
            r["success"],
            f"{r['kind']} done",
            r["files"],
            r["result"],
            r["within_envelope"],
        )
        for r in results
    ]  # no units given: the report takes them from the model the data names
    with display_units("imperial"):
        path = write_report(tasks, tmp_path / "python.html", "From Python")
    page = Page(path.read_text(encoding="utf-8"))
    state = {row[0]: row for row in page.table(page.section_of("cruise"), "State")["rows"]}
    assert state["V"][2] == "ft/s" and float(state["V"][1]) == pytest.approx(45.0 / 0.3048, rel=1e-5)
    assert page.table(page.section_of("speeds"), "Trim points")["headers"][0] == "speed [ft/s]"
    assert len(page.images) == len([f for r in results for f in r["files"] if f.endswith(".png")])


def test_solve_and_simulate_sections_from_their_records(tmp_path, monkeypatch):
    """A failed maneuver's accuracy, mesh and violated constraints, and a simulation's first and last
    samples, rendered from records of the shape the tasks produce."""
    from ocp.report import render_report
    from ocp.scenario.values import TaskResult

    monkeypatch.chdir(tmp_path)
    Path("sim.csv").write_text("time [s],V [m/s],h [m]\n0.0,45.0,609.6\n0.5,45.5,600.0\n1.0,46.0,590.0\n")
    deviation = {"name": "h", "value": 250.0, "unit": "m", "nominal": 1000.0, "relative": 0.25}
    solve = {
        "model": "beaver", "success": False, "status": "inaccurate", "solver_status": "Solve_Succeeded",
        "message": "h deviates by 250 m: refine the mesh", "objective": 12.5, "initial_time": 0.0,
        "final_time": 8.0, "iterations": 20, "solve_time_s": 0.5, "build_time_s": 1.0, "max_defect": 1e-9,
        "accuracy": {"passed": False, "tolerance": 0.1, "mesh_error": 3.0, "mesh_error_limit": 1.0,
                     "resimulated": True, "resimulation_failure": None, "deviations": [deviation]},
        "mesh": {"intervals": 4, "degree": 3, "nodes": 13, "max_error": 3.0, "tolerance": 0.01, "converged": False,
                 "phases": [{"name": "climb", "transcription": "lgr", "intervals": 4, "degrees": [3, 3, 4, 4],
                             "nodes": 13, "max_error": 3.0}],
                 "history": [{"iteration": 0, "intervals": 2, "nodes": 7, "max_degree": 3, "max_error": 9.0},
                             {"iteration": 1, "intervals": 4, "nodes": 13, "max_degree": 4, "max_error": 3.0}]},
        "phases": [{"name": "climb", "t0": 0.0, "tf": 8.0}],
        "final_state": {"V": 45.0, "h": 1000.0}, "final_controls": {"elevator": -0.05},
        "violations": [{"constraint": "path h", "phase": "climb", "time": 4.0, "value": 700.0, "lower": 0.0,
                        "upper": 650.0, "scaled_violation": 0.05}],
        "units": {"V": "m/s", "h": "m", "elevator": "rad"},
    }  # fmt: skip
    results = [
        TaskResult("climb", "solve", False, "solve beaver: FAILED (inaccurate)", [], solve, True),
        TaskResult("sim", "simulate", True, "simulate beaver: 1 s", ["sim.csv"]),
    ]
    page = Page(render_report(results, "Records"))
    sid = page.section_of("climb")
    assert "FAILED" in page.sections[sid]["badges"]
    facts = {row[0]: row[1] for row in page.tables[[t["section"] for t in page.tables].index(sid)]["rows"]}
    assert facts["objective"] == "12.5" and facts["final time"] == "8 s"
    accuracy = page.table(sid, "Final state and re-simulation deviation")
    assert accuracy["headers"][:3] == ["state", "final value", "re-simulation deviation"]
    assert {r[0]: r[2] for r in accuracy["rows"]}["h"] == "250"
    assert [r[6] for r in page.table(sid, "Phases")["rows"]] == ["3..4"]  # degrees
    violated = [t for t in page.tables if t["section"] == sid and t["headers"][:1] == ["constraint"]]
    assert violated and violated[0]["rows"][0][0] == "path h"
    samples = page.table(page.section_of("sim"), "First and last samples")
    assert samples["headers"] == ["quantity", "initial", "final", "unit"]
    assert {r[0]: r[1:] for r in samples["rows"]}["h"] == ["609.6", "590", "m"]
    assert "1 of 2 tasks failed" in "".join(page.text)


def test_a_large_sweep_is_cut_with_a_note_keeping_its_failures(tmp_path, monkeypatch):
    from ocp.report import render_report
    from ocp.report.steady_sections import MAX_SWEEP_ROWS
    from ocp.scenario.values import TaskResult

    monkeypatch.chdir(tmp_path)
    speeds = [30.0 + 0.01 * k for k in range(1000)]
    failed = {7, 500, 993}
    records = [
        {"grid": {"speed": v}, "success": k not in failed, "within_envelope": k not in failed,
         "state": {"alpha": 0.1}, "controls": {"elevator": -0.01 * k, "flaps": 0.0}, "max_residual": 1e-12}
        for k, v in enumerate(speeds)
    ]  # fmt: skip
    full = {
        "model": "beaver",
        "grid": {"speed": speeds},
        "points": 1000,
        "succeeded": 997,
        "points_outside_envelope": 0,
    }
    Path("big.json").write_text(json.dumps({**full, "results": records}))
    summary = {k: full[k] for k in ("points", "succeeded", "points_outside_envelope")}
    result = TaskResult("big", "sweep", False, "sweep beaver: 997/1000 points trimmed", ["big.json"], summary)
    page = Page(render_report([result]))
    sid = page.section_of("big")
    points = page.table(sid, "Trim points")
    assert len(points["rows"]) == MAX_SWEEP_ROWS
    assert [r[1] for r in points["rows"]].count("FAILED") == len(failed)
    assert "flaps [deg]" not in points["headers"] and "elevator [deg]" in points["headers"]
    text = "".join(page.text)
    assert f"Showing {MAX_SWEEP_ROWS} of 1,000 points" in text and "flaps 0 deg" in text
    assert {r[0]: r[1] for r in page.table(sid, "Summary")["rows"]}["failed"] == "3"


def test_aviation_units_show_ft_and_kt(tmp_path):
    (tmp_path / "trim.toml").write_text(TRIM_ONLY)
    proc = run_ocp(tmp_path, "run", "trim.toml", "--units", "aviation", "--report", "r.html")
    assert proc.returncode == 0, proc.stderr
    assert "wrote report r.html" in proc.stderr
    page = Page((tmp_path / "r.html").read_text(encoding="utf-8"))
    sid = page.section_of("cruise")
    state = {row[0]: row for row in page.table(sid, "State")["rows"]}
    assert state["V"][2] == "kt" and float(state["V"][1]) == pytest.approx(45.0 / 0.514444, rel=1e-4)
    assert state["h"][2] == "ft" and float(state["h"][1]) == pytest.approx(2000.0)
    assert state["alpha"][2] == "deg" and "rad" not in state["alpha"][1]
    condition = {row[0]: row[1] for row in page.table(sid, "Condition")["rows"]}
    assert condition["altitude"] == "2000 ft"
    assert "aviation" in "".join(page.text)


@pytest.mark.parametrize("where", ["folder", "missing/report.html"])
def test_a_bad_report_path_is_one_line_before_any_task(tmp_path, where):
    (tmp_path / "trim.toml").write_text(TRIM_ONLY)
    (tmp_path / "folder").mkdir()
    proc = run_ocp(tmp_path, "run", "trim.toml", "--report", where)
    assert proc.returncode == 2
    assert proc.stderr.startswith("ocp: error: --report '") and len(proc.stderr.strip().splitlines()) == 1
    assert "[1/1]" not in proc.stderr and not (tmp_path / "out").exists()  # no task ran


def test_a_report_is_written_when_tasks_fail_or_stop_the_run(tmp_path):
    (tmp_path / "bad.toml").write_text(
        TRIM_ONLY.replace('speed = "45m/s"', 'speed = "15m/s"')
        + """
[[task]]
kind = "solve"
name = "entry"
model = "beaver"
objective = { kind = "control_effort", reference = "slow" }
[task.trims.slow]
speed = "15m/s"
altitude = "2000ft"
[[task.phases]]
name = "one"
duration = "4s"
start = "slow"

[[task]]
kind = "trim"
name = "after"
model = "beaver"
"""
    )
    proc = run_ocp(tmp_path, "run", "bad.toml", "--report", "r.html")
    assert proc.returncode == 2 and proc.stderr.strip().splitlines()[-1].startswith("ocp: error: ")
    page = Page((tmp_path / "r.html").read_text(encoding="utf-8"))
    assert "FAILED" in page.sections[page.section_of("cruise")]["badges"]
    entry = page.sections[page.section_of("entry")]
    assert "error" in entry["badges"] and "error" in entry["class"]
    assert "not run" in page.sections[page.section_of("after")]["badges"]
    assert "trims.slow" in "".join(page.text)


def test_an_interrupt_writes_the_report_of_what_was_kept_and_nothing_half_written(tmp_path, monkeypatch):
    monkeypatch.setenv("OCP_COMPILED_TRIM", "0")  # the sweep's points at once (no build first)
    (tmp_path / "long.toml").write_text(
        TRIM_ONLY
        + """
[[task]]
kind = "sweep"
name = "long"
model = "beaver"
grid = { speed = "35:55:300", altitude = "0:1500:300" }
"""
    )
    (tmp_path / "r.html").write_text("<html>an earlier report</html>")
    proc = subprocess.Popen(
        [sys.executable, "-m", "ocp", "run", "long.toml", "--report", "r.html"],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        for line in proc.stderr:
            if "[2/2]" in line:
                break
            assert time.monotonic() < deadline
        time.sleep(2.0)  # into the sweep (90,000 points: seconds more)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1] == "ocp: interrupted; kept the results of 2 of 2 tasks; report r.html"
    # the finished trim, and the sweep's points computed before the signal (marked interrupted)
    page = Page((tmp_path / "r.html").read_text(encoding="utf-8"))
    assert "ok" in page.sections[page.section_of("cruise")]["badges"]
    assert "interrupted" in "".join(page.text) and (tmp_path / "out" / "long.csv").is_file()
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []


BROWSERS = ("chromium", "chromium-browser", "google-chrome", "headless_shell", "chromium-headless-shell")

PROBE = (
    '<script>window.addEventListener("load", function () { var i = document.images, n = 0;'
    " for (var k = 0; k < i.length; k++) { if (i[k].complete && i[k].naturalWidth > 0) n++; }"
    ' document.body.setAttribute("data-loaded", n + "/" + i.length); });</script>'
)


def test_a_browser_renders_the_page_with_every_image(run, tmp_path):
    browser = next((found for name in BROWSERS if (found := shutil.which(name))), None)
    if browser is None:
        pytest.skip(f"no headless Chromium installed (looked for {', '.join(BROWSERS)})")
    text = run[2]
    probe = tmp_path / "probe.html"  # a copy with a script that counts the images the browser decoded
    probe.write_text(text.replace("</body>", PROBE + "</body>"), encoding="utf-8")
    args = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--enable-logging=stderr", "--v=0",
            "--host-resolver-rules=MAP * ~NOTFOUND", "--dump-dom", probe.as_uri()]  # fmt: skip
    if os.path.basename(browser) in ("headless_shell", "chromium-headless-shell"):
        args.remove("--headless")
    proc = subprocess.run(args, capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr[-2000:]
    images = len(Page(text).images)
    assert f'data-loaded="{images}/{images}"' in proc.stdout
    assert [line for line in proc.stderr.splitlines() if ":CONSOLE" in line] == []


def test_the_report_never_replaces_the_scenario_or_a_tasks_file(tmp_path):
    scenario = tmp_path / "trim.toml"
    scenario.write_text(TRIM_ONLY)
    proc = run_ocp(tmp_path, "run", "trim.toml", "--report", "trim.toml")
    assert proc.returncode == 2 and "is the scenario file itself" in proc.stderr
    assert scenario.read_text() == TRIM_ONLY and not (tmp_path / "out").exists()  # before any task
    (tmp_path / "out").mkdir()
    proc = run_ocp(tmp_path, "run", "trim.toml", "--report", "out/cruise.json", "--quiet")
    assert proc.returncode == 2 and "takes the name of a task's files" in proc.stderr
    assert not (tmp_path / "out" / "cruise.json").exists()  # refused before the task ran
    # a link to a task's file under another name: the task runs, its file is kept, no report
    (tmp_path / "out" / "link.html").symlink_to("cruise.json")
    proc = run_ocp(tmp_path, "run", "trim.toml", "--report", "out/link.html", "--quiet")
    assert proc.returncode == 2 and "is a file task 'cruise' wrote" in proc.stderr
    assert json.loads((tmp_path / "out" / "cruise.json").read_text())["success"] is True
