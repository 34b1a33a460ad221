"""Report sections of the steady-flight tasks: a trim (condition, state, controls, outputs, envelope,
verification), a sweep (counts and a table of points) and a simulation (first and last samples).

Each ``*_body`` takes a task result (``name``, ``kind``, ``success``, ``files``, ``data``) and the SI
unit of each named variable, and returns the section's HTML; values are shown in the display units
in force.
"""

from __future__ import annotations

import re

from ocp.core.display import current_system, to_display
from ocp.report.elements import (
    Markup,
    column_values,
    details,
    esc,
    grid,
    header_with_unit,
    join,
    key_values,
    note,
    num,
    quantity_table,
    shown,
    shown_difference,
    table,
    tag,
    unit_of,
)
from ocp.report.embed import csv_ends, model_units, read_json, task_file
from ocp.steady.condition import CONDITION_UNITS

MAX_SWEEP_ROWS = 200
"""Most sweep points listed in a report; the CSV file holds them all."""


def quantity(value, si_unit: str, name: str | None = None) -> Markup:
    """A value with its display unit in one cell: ``"2000 ft"`` (an angle in the ``si`` system:
    ``"3 deg (0.0523599 rad)"``)."""
    if value is None or isinstance(value, bool) or not isinstance(value, int | float):
        return esc(num(value))
    display, unit = to_display(float(value), si_unit, name)
    text = f"{num(float(display))} {unit_of(si_unit, name)}".rstrip()
    if current_system() == "si" and unit != si_unit:
        return join([text, " ", tag("span", f"({num(float(value))} {si_unit})", class_="small")])
    return esc(text)


def solver_line(data: dict) -> str:
    """``"Newton_Converged (newton), 3 iterations, 7.1 ms, max residual 8.9e-16"``."""
    how = data.get("method", "")
    if data.get("compiled"):
        how += ", compiled"
    seconds = data.get("solve_time_s")
    time = f", {seconds * 1e3:.3g} ms" if isinstance(seconds, int | float) else ""
    return (
        f"{data.get('status', '?')} ({how}), {num(data.get('iterations'))} iterations{time}, "
        f"max residual {num(data.get('max_residual'), 2)}"
    )


def condition_table(condition: dict, units: dict) -> Markup:
    """The trim condition: each given quantity in its display unit, fixed controls and parameters."""
    rows = []
    for key, value in condition.items():
        if isinstance(value, dict):
            for sub, v in value.items():
                rows.append((f"{key}: {sub}", quantity(v, units.get(sub, "-"), sub)))
        elif key in CONDITION_UNITS and isinstance(value, int | float) and not isinstance(value, bool):
            rows.append((key.replace("_", " "), quantity(value, CONDITION_UNITS[key], key)))
        else:
            rows.append((key.replace("_", " "), num(value)))
    return key_values(rows, "Condition")


def envelope_table(violations: list[dict], caption: str = "Outside the model's data envelope") -> Markup:
    """Each quantity outside its valid range: name, kind, value, range, unit (display units)."""
    rows = []
    for v in violations:
        unit = v.get("unit", "-")
        cell, shown_unit = shown(v.get("value"), unit, v.get("name"))
        low, high = [*(v.get("range") or []), None, None][:2]
        bounds = [shown(b, unit, v.get("name"))[0] if b is not None else "open" for b in (low, high)]
        row = [v.get("name", "?"), v.get("kind", ""), cell, join(["[", bounds[0], ", ", bounds[1], "]"])]
        if "time" in v:
            row.append(num(v["time"], 4))
        rows.append([*row, shown_unit])
    headers = ["name", "kind", "value", "valid range"] + (
        ["time [s]"] if any("time" in v for v in violations) else []
    )
    return table([*headers, "unit"], rows, caption, "quantities warn-table", numeric=(2,))


def verification_block(verification: dict) -> Markup:
    """The drift of each state over the verification simulation."""
    largest = verification.get("largest") or {}
    drift, unit = shown_difference(largest.get("value"), largest.get("unit", "-"), largest.get("name"))
    text = (
        f"Verified by a {num(verification.get('duration_s'))} s simulation with the trim controls held: "
        f"largest drift {largest.get('name', '?')} {drift} {unit} "
        f"({num(largest.get('relative'), 2)} of its nominal scale)."
    )
    rows = []
    for d in verification.get("drift", []):
        value, u = shown_difference(d.get("value"), d.get("unit", "-"), d.get("name"))
        rows.append([d.get("name", "?"), value, u, num(d.get("relative"), 2)])
    drift_table = table(
        ["state", "largest drift", "unit", "relative to nominal"], rows, "Verification drift", numeric=(1, 3)
    )
    return join([tag("p", text), drift_table])


def trim_body(data: dict, units: dict, compact: bool = False) -> Markup:
    """A trim point: solver line, condition, state, controls and outputs tables, what lies outside
    the envelope, the verification; ``compact`` leaves out the outputs, parameters and residuals."""
    if not data:
        return note("No trim result was recorded.", "warning")
    flagged = {v.get("name") for v in data.get("outside_envelope", [])}
    parts = [tag("p", join([tag("strong", "Solver: "), solver_line(data)]))]
    if data.get("message"):
        parts.append(note(data["message"], "failure" if not data.get("success") else "info"))
    if data.get("outside_envelope"):
        parts.append(envelope_table(data["outside_envelope"]))
    parts.append(condition_table(data.get("condition", {}), units))
    if not data.get("success"):
        parts.append(
            note(
                "The trim failed: the values below are the solver's last iterate, not a trim point.",
                "warning",
            )
        )
    kept = (("state", "State"), ("controls", "Controls")) + (() if compact else (("outputs", "Outputs"),))
    tables = [
        quantity_table(data.get(key, {}), units, title, flagged) for key, title in kept if data.get(key)
    ]
    parts.append(grid(*tables))
    if data.get("verification"):
        parts.append(verification_block(data["verification"]))
    if not compact:
        extra = []
        if data.get("parameters"):
            extra.append(quantity_table(data["parameters"], units, "Parameters"))
        if data.get("residuals"):
            rows = [[k, num(v, 3)] for k, v in data["residuals"].items()]
            extra.append(table(["equation", "residual (SI)"], rows, "Steady-flight residuals", numeric=(1,)))
        if extra:
            parts.append(details("Parameters and residuals", grid(*extra)))
    return join(parts)


def sweep_body(result, units: dict) -> Markup:
    """A sweep: how many points trimmed, failed or lie outside the envelope, the grid, and a table
    of points (at most MAX_SWEEP_ROWS, failures and outside points first kept)."""
    data = result.data or {}
    full = read_json(task_file(result.files, ".json")) or {}
    points = data.get("points", full.get("points", 0))
    succeeded = data.get("succeeded", full.get("succeeded", 0))
    outside = data.get("points_outside_envelope", full.get("points_outside_envelope", 0))
    facts = [
        ("points", num(points)),
        ("trimmed", num(succeeded)),
        (
            "failed",
            num(points - succeeded) if isinstance(points, int) and isinstance(succeeded, int) else "?",
        ),
        ("outside the data envelope", num(outside)),
    ]
    if full.get("interrupted"):
        facts.append(
            ("interrupted", f"yes: {full.get('points', 0)} of {full.get('planned_points', '?')} points")
        )
    parts = [key_values(facts, "Summary")]
    grid_values = full.get("grid") or {}
    units = units or model_units(full.get("model"))
    known = {**CONDITION_UNITS, **units}
    if grid_values:
        rows = []
        for name, values in grid_values.items():
            unit = known.get(name, "-")
            shown_values = column_values(values, unit, name)
            span = (
                ", ".join(shown_values) if len(values) <= 12 else f"{shown_values[0]} to {shown_values[-1]}"
            )
            rows.append([name, num(len(values)), span, unit_of(unit, name)])
        parts.append(table(["variable", "values", "grid", "unit"], rows, "Grid", numeric=(1,)))
    records = full.get("results")
    if isinstance(records, list) and records:
        parts.append(_points_table(records, list(grid_values), known))
    elif full == {}:
        parts.append(note("The sweep's result file could not be read; no table of points.", "warning"))
    return join(parts)


def _points_table(records: list[dict], names: list[str], units: dict) -> Markup:
    chosen = _choose(records)
    controls = list(next((r["controls"] for r in records if r.get("success") and r.get("controls")), {}))
    varying, constant = [], []
    for c in controls:
        values = {
            round(r["controls"][c], 12) for r in records if r.get("success") and c in r.get("controls", {})
        }
        (varying if len(values) > 1 else constant).append(c)
    headers = [header_with_unit(n, units.get(n, "-"), n) for n in names]
    headers += ["verdict", header_with_unit("alpha", units.get("alpha", "rad"), "alpha")]
    headers += [header_with_unit(c, units.get(c, "-"), c) for c in varying] + ["max residual"]
    rows, classes = [], []
    for k in chosen:
        r = records[k]
        point = r.get("grid", {})
        row = [column_values([point.get(n)], units.get(n, "-"), n)[0] for n in names]
        ok = r.get("success")
        inside = r.get("within_envelope") is not False
        row.append("ok" if ok and inside else ("outside envelope" if ok else "FAILED"))
        if ok:
            row.append(
                column_values([r.get("state", {}).get("alpha")], units.get("alpha", "rad"), "alpha", 5)[0]
            )
            row += [column_values([r["controls"].get(c)], units.get(c, "-"), c, 5)[0] for c in varying]
        else:
            row += ["\u2013"] * (1 + len(varying))
        row.append(num(r.get("max_residual"), 2))
        rows.append(row)
        classes.append(None if ok and inside else ("warn" if ok else "fail"))
    numeric = [i for i in range(len(headers)) if i != len(names)]
    caption = f"Trim points ({len(records):,})"
    parts = [table(headers, rows, caption, "points", classes, numeric)]
    if len(chosen) < len(records):
        parts.append(note(
            f"Showing {len(chosen)} of {len(records):,} points: every failed or outside-envelope point "
            "(up to the limit), the others evenly spaced; the CSV file lists them all."
        ))  # fmt: skip
    if constant:
        held = ", ".join(
            f"{c} {num(to_display(records[0]['controls'][c], units.get(c, '-'), c)[0])} "
            f"{unit_of(units.get(c, '-'), c)}".rstrip()
            for c in constant
            if c in records[0].get("controls", {})
        )
        parts.append(tag("p", f"The same at every trimmed point: {held}.", class_="small"))
    return join(parts)


def _choose(records: list[dict]) -> list[int]:
    """Indices of the points listed: all when few, else the failed and outside ones first (up to
    the limit) and evenly spaced others, in grid order."""
    if len(records) <= MAX_SWEEP_ROWS:
        return list(range(len(records)))
    special = [k for k, r in enumerate(records) if not r.get("success") or r.get("within_envelope") is False]
    chosen = set(special[:MAX_SWEEP_ROWS])
    room = MAX_SWEEP_ROWS - len(chosen)
    others = [k for k in range(len(records)) if k not in chosen]
    if room > 0 and others:
        step = len(others) / room
        chosen.update(others[int(i * step)] for i in range(room))
    return sorted(chosen)


_COLUMN = re.compile(r"^(.*\S)\s*\[(.*)\]$")


def simulate_body(result, units: dict) -> Markup:
    """A simulation: the first and last sample of every column of its CSV file."""
    ends = csv_ends(task_file(result.files, ".csv"))
    if ends is None:
        return note("The simulation's CSV file could not be read; no table of values.", "warning")
    header, first, last = ends
    rows = []
    for column, a, b in zip(header, first, last, strict=False):
        match = _COLUMN.match(column)
        name, unit = (match.group(1), match.group(2)) if match else (column, units.get(column, "-"))
        values = []
        for text in (a, b):
            try:
                values.append(float(text))
            except ValueError:
                values.append(None)
        cells = column_values(values, unit, name)
        rows.append([name, *cells, unit_of(unit, name)])
    return table(["quantity", "initial", "final", "unit"], rows, "First and last samples", numeric=(1, 2))
