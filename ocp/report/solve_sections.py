"""Report section of a solve task (an optimal maneuver): the solver's verdict, objective and final
time, the accuracy check (re-simulation deviation and mesh error against their limits), the mesh
and its refinement history, the phases, the final state with each state's re-simulation deviation,
and the constraints a failed solve violates most. Values in the display units in force."""

from __future__ import annotations

from ocp.report.elements import (
    Markup,
    badge,
    details,
    grid,
    heading,
    join,
    key_values,
    note,
    num,
    quantity_table,
    shown,
    shown_difference,
    table,
)
from ocp.report.steady_sections import envelope_table


def solve_body(result, units: dict) -> Markup:
    data = result.data or {}
    if not data:
        return note("No solution was recorded.", "warning")
    units = {**units, **(data.get("units") or {})}
    parts = [_summary(data)]
    for text, kind in ((data.get("message"), "failure" if not data.get("success") else "info"),
                       (data.get("refinement_note"), "info")):  # fmt: skip
        if text:
            parts.append(note(text, kind))
    if data.get("outside_envelope"):
        parts.append(envelope_table(data["outside_envelope"]))
    parts.append(_accuracy(data, units))
    parts.append(_mesh(data))
    if data.get("violations"):
        parts.append(_violations(data["violations"]))
    finals = [
        quantity_table(data[key], units, title)
        for key, title in (("final_controls", "Final controls"), ("final_outputs", "Final outputs"))
        if data.get(key)
    ]
    if finals:
        parts += [heading(3, "Final controls and outputs"), grid(*finals)]
    return join(parts)


def _summary(data: dict) -> Markup:
    solver = data.get("solver_status")
    status = data.get("status", "?") + (
        f" (IPOPT {solver})" if solver and solver != data.get("status") else ""
    )
    facts = [
        ("verdict", badge("ok", "solved and accurate") if data.get("success") else badge("failed")),
        ("status", status),
        ("objective", num(data.get("objective"), 8)),
        ("initial time", f"{num(data.get('initial_time'))} s"),
        ("final time", f"{num(data.get('final_time'))} s"),
        ("IPOPT iterations", num(data.get("iterations"))),
        ("solve time", f"{num(data.get('solve_time_s'), 3)} s (build {num(data.get('build_time_s'), 3)} s)"),
        ("max collocation defect", num(data.get("max_defect"), 3)),
    ]
    return key_values(facts, "Solution")


def _accuracy(data: dict, units: dict) -> Markup:
    a = data.get("accuracy")
    if not a:
        return note("No accuracy check was recorded.", "warning")
    tolerance = a.get("tolerance")
    mesh_error = a.get("mesh_error")
    mesh = (
        "not estimated"
        if mesh_error is None
        else f"{num(mesh_error, 3)} (limit {num(a.get('mesh_error_limit'))})"
    )
    resim = "yes" if a.get("resimulated") else "no"
    if a.get("resimulation_failure"):
        resim += f": {a['resimulation_failure']}"
    facts = [
        ("accuracy", badge("ok", "passed") if a.get("passed") else badge("failed")),
        ("tolerance", f"{num(tolerance)} of each state's nominal scale"),
        ("mesh error estimate", mesh),
        ("re-simulated", resim),
    ]
    parts = [heading(3, "Accuracy"), key_values(facts)]
    deviations = {d.get("name"): d for d in a.get("deviations", [])}
    final = data.get("final_state") or {}
    rows, classes = [], []
    for name in dict.fromkeys([*final, *deviations]):
        unit = units.get(name, deviations.get(name, {}).get("unit", "-"))
        cell, shown_unit = shown(final.get(name), unit, name)
        d = deviations.get(name)
        if d is None:
            rows.append([name, cell, "\u2013", "\u2013", shown_unit])
            classes.append(None)
            continue
        deviation, _ = shown_difference(d.get("value"), d.get("unit", unit), name)
        relative = d.get("relative")
        bad = (
            isinstance(relative, int | float)
            and isinstance(tolerance, int | float)
            and not relative <= tolerance
        )
        rows.append([name, cell, deviation, num(relative, 2), shown_unit])
        classes.append("fail" if bad else None)
    headers = ["state", "final value", "re-simulation deviation", "relative to nominal", "unit"]
    parts.append(
        table(headers, rows, "Final state and re-simulation deviation", "quantities", classes, (1, 2, 3))
    )
    return join(parts)


def _mesh(data: dict) -> Markup:
    mesh = data.get("mesh") or {}
    if not mesh:
        return Markup("")
    facts = [
        ("intervals", num(mesh.get("intervals"))),
        ("degree", num(mesh.get("degree"))),
        ("nodes", num(mesh.get("nodes"))),
        ("largest mesh error estimate", num(mesh.get("max_error"), 3)),
    ]
    if mesh.get("tolerance") is None:
        facts.append(("refinement", "not asked for (one mesh)"))
    else:
        facts += [
            ("refinement tolerance", num(mesh.get("tolerance"))),
            ("refinement converged", num(mesh.get("converged"))),
        ]
    parts = [heading(3, "Mesh"), key_values(facts)]
    times = {p.get("name"): p for p in data.get("phases", [])}
    rows = []
    for p in mesh.get("phases", []):
        t = times.get(p.get("name"), {})
        t0, tf = t.get("t0"), t.get("tf")
        duration = tf - t0 if isinstance(t0, int | float) and isinstance(tf, int | float) else None
        degrees = sorted(set(p.get("degrees", [])))
        degree = (
            "\u2013"
            if not degrees
            else (str(degrees[0]) if len(degrees) == 1 else f"{degrees[0]}..{degrees[-1]}")
        )
        rows.append([p.get("name", "?"), p.get("transcription", ""), num(t0), num(tf), num(duration),
                     num(p.get("intervals")), degree, num(p.get("nodes")), num(p.get("max_error"), 3)])  # fmt: skip
    if rows:
        headers = ["phase", "transcription", "t0 [s]", "tf [s]", "duration [s]", "intervals", "degree", "nodes",
                   "mesh error"]  # fmt: skip
        parts.append(table(headers, rows, "Phases", None, None, (2, 3, 4, 5, 6, 7, 8)))
    history = mesh.get("history") or []
    if len(history) > 1:
        rows = [[num(h.get("iteration")), num(h.get("intervals")), num(h.get("nodes")), num(h.get("max_degree")),
                 num(h.get("max_error"), 3), num(h.get("objective"), 8), h.get("status", ""),
                 num(h.get("iterations")), num(h.get("wall_time_s"), 3)] for h in history]  # fmt: skip
        headers = ["iteration", "intervals", "nodes", "max degree", "mesh error", "objective", "status",
                   "IPOPT iterations", "wall time [s]"]  # fmt: skip
        parts.append(details(f"Mesh refinement history ({len(history)} meshes)",
                             table(headers, rows, None, None, None, (0, 1, 2, 3, 4, 5, 7, 8))))  # fmt: skip
    return join(parts)


def _violations(violations: list[dict]) -> Markup:
    rows = [[v.get("constraint", "?"), v.get("phase", ""), num(v.get("time"), 4), num(v.get("value"), 4),
             num(v.get("lower"), 4), num(v.get("upper"), 4), num(v.get("scaled_violation"), 3)]
            for v in violations]  # fmt: skip
    headers = ["constraint", "phase", "time [s]", "value (SI)", "lower", "upper", "scaled violation"]
    return join([heading(3, "Most violated constraints"),
                 table(headers, rows, None, "warn-table", None, (2, 3, 4, 5, 6))])  # fmt: skip
