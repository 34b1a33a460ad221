"""Report section of a linearize task: the trim it came from, the modes with their MIL-F-8785C
handling-quality levels, the textbook approximations, the static stability criteria and the
stability derivatives.

Frequencies are in rad/s, times in s and derivatives per SI unit (per rad for angles), as the
printed reports show them; the trim's values are in the display units in force.
"""

from __future__ import annotations

from ocp.report.elements import (
    Markup,
    badge,
    details,
    heading,
    join,
    key_values,
    level_badge,
    note,
    num,
    table,
    tag,
    unit_of,
)
from ocp.report.steady_sections import quantity, trim_body

#: mode name -> the handling-quality criteria that judge it (ocp.linear.handling)
MODE_CRITERIA = {
    "short_period": ("short_period_damping", "short_period_frequency"),
    "phugoid": ("phugoid_damping",),
    "dutch_roll": ("dutch_roll",),
    "roll": ("roll_time_constant",),
    "spiral": ("spiral",),
}

AXES = ("C_D", "C_Y", "C_L", "C_l", "C_m", "C_n")
DIMENSIONAL_AXES = ("X", "Y", "Z", "L", "M", "N")


def eigenvalue_text(pair) -> str:
    """``"-2.44 ± 2.45j"`` for a complex pair, ``"-5.79"`` for a real root."""
    if not isinstance(pair, list | tuple) or len(pair) != 2:
        return num(None)
    re_, im = pair
    if im is None or re_ is None:
        return num(None)
    return num(re_, 4) if im == 0 else f"{num(re_, 4)} \u00b1 {num(abs(im), 4)}j"


def linearize_body(result, units: dict) -> Markup:
    data = result.data or {}
    parts = []
    if not data.get("modes"):
        parts.append(note("The linear model was not computed (the trim failed).", "failure"))
    if data.get("modes"):
        parts += [heading(3, "Modes"), _modes_table(data)]
        if data.get("approximations"):
            parts.append(details("Textbook approximations of the modes", _approximations_table(data)))
    parts.append(_handling_block(data))
    parts.append(_criteria_block(data))
    parts.append(_derivatives_block(data))
    trim = data.get("trim")
    if trim:
        title = "Trim the linear model is taken about"
        parts += [heading(3, title), trim_body(trim, units, compact=True)]
    if data.get("states"):
        parts.append(tag(
            "p",
            f"Linear model: {len(data['states'])} states ({', '.join(data['states'])}), "
            f"{len(data.get('inputs', []))} inputs, {len(data.get('outputs', []))} outputs; the A, B, C "
            "and D matrices (SI, named rows and columns) are in the task's JSON file.",
            class_="small",
        ))  # fmt: skip
    return join(parts)


def _levels(data: dict) -> dict[str, list]:
    hq = data.get("handling_qualities") or {}
    found: dict[str, list] = {}
    for c in hq.get("criteria", []):
        found.setdefault(c.get("criterion"), []).append(c.get("level"))
    return found


def _modes_table(data: dict) -> Markup:
    levels = _levels(data)
    seen = set()
    rows, classes = [], []
    for m in data["modes"]:
        name = m.get("name", "?")
        level = None
        if name in MODE_CRITERIA and name not in seen:  # the criteria judge the first mode of a name
            graded = [lv for c in MODE_CRITERIA[name] for lv in levels.get(c, []) if lv is not None]
            level = max(graded) if graded else None
            seen.add(name)
        stable = m.get("stable")
        rows.append([
            join([name.replace("_", " "), tag("span", m["note"], class_="small block") if m.get("note") else ""]),
            eigenvalue_text(m.get("eigenvalue")),
            num(m.get("natural_frequency"), 4),
            num(m.get("damping_ratio"), 4),
            num(m.get("damped_frequency"), 4),
            num(m.get("period_s"), 4),
            num(m.get("time_constant_s"), 4),
            num(m.get("time_to_half_s") if stable else m.get("time_to_double_s"), 4),
            badge("ok", "stable") if stable else badge("failed", "unstable"),
            level_badge(level),
        ])  # fmt: skip
        classes.append(None if stable else "fail")
    hq = data.get("handling_qualities") or {}
    level_head = "HQ level" + (
        f" (MIL-F-8785C class {hq['aircraft_class']}, cat. {hq['category']})"
        if hq.get("aircraft_class")
        else ""
    )
    headers = [
        "mode",
        "eigenvalue [1/s]",
        "\u03c9n [rad/s]",
        "\u03b6",
        "\u03c9d [rad/s]",
        "period [s]",
        "time constant [s]",
        "t\u00bd / t2 [s]",
        "stability",
        "HQ level",
    ]
    legend = (
        "\u03c9n natural frequency, \u03b6 damping ratio, \u03c9d damped frequency; time constant "
        "1/|\u03c3|; t\u00bd time to half amplitude (stable modes), t2 time to double (unstable "
        f"ones). HQ level: the worst {level_head[len('HQ level ') :].strip('()') or 'MIL-F-8785C'} "
        "level of the criteria that judge the mode (below)."
    )
    modes = table(headers, rows, "Modes of the linear model", "modes", classes, numeric=(1, 2, 3, 4, 5, 6, 7))
    return join([tag("div", modes, class_="scroll"), tag("p", legend, class_="small")])


def _approximations_table(data: dict) -> Markup:
    rows = [
        [name.replace("_", " "), eigenvalue_text(a.get("eigenvalue")), num(a.get("natural_frequency"), 4),
         num(a.get("damping_ratio"), 4), a.get("method", "")]
        for name, a in data["approximations"].items()
    ]  # fmt: skip
    headers = ["mode", "eigenvalue [1/s]", "\u03c9n [rad/s]", "\u03b6", "approximation"]
    return table(
        headers,
        rows,
        "Textbook approximations (for comparison; the modes above are exact)",
        numeric=(1, 2, 3),
    )


def _handling_block(data: dict) -> Markup:
    hq = data.get("handling_qualities")
    if not hq:
        why = data.get("handling_qualities_unavailable", "no aircraft class and flight-phase category")
        return join([heading(3, "Handling qualities"), note(f"Not assessed: {why}", "info")])
    rows = []
    for c in hq.get("criteria", []):
        values = "; ".join(_criterion_value(k, v) for k, v in (c.get("values") or {}).items())
        rows.append(
            [
                c.get("criterion", "?").replace("_", " "),
                c.get("paragraph", ""),
                values,
                level_badge(c.get("level")),
            ]
        )
    caption = (
        f"{hq.get('specification', 'MIL-F-8785C')}, class {hq.get('aircraft_class', '?')}, "
        f"flight-phase category {hq.get('category', '?')}"
    )
    worst = hq.get("worst_level")
    return join([
        heading(3, "Handling qualities"),
        tag("p", join(["Worst level: ", level_badge(worst)])),
        table(["criterion", "paragraph", "values", "level"], rows, caption, "handling"),
    ])  # fmt: skip


#: units of the values a handling-quality criterion reports (ocp.linear.handling)
CRITERION_UNITS = {"natural_frequency": "rad/s", "damping_times_frequency": "rad/s", "eigenvalue": "1/s",
                   "n_alpha": "g/rad", "cap": "1/(g s^2)"}  # fmt: skip


def _criterion_value(key: str, value) -> str:
    """``"time to double 12.3 s"``, ``"natural frequency 3.457 rad/s"``, ``"stable yes"``."""
    unit = CRITERION_UNITS.get(key, "")
    if key.endswith("_s"):
        key, unit = key[:-2], "s"
    if value is None:
        return f"{key.replace('_', ' ')} \u2013"
    if isinstance(value, str):
        return f"{key.replace('_', ' ')}: {value}"
    return f"{key.replace('_', ' ')} {num(value, 4)} {unit}".rstrip()


def _criteria_block(data: dict) -> Markup:
    criteria = data.get("criteria") or []
    if not criteria:
        return Markup("")
    rows, classes = [], []
    for c in criteria:
        ok = c.get("pass")
        rows.append([c.get("criterion", "?"), num(c.get("value"), 4), unit_of(c.get("unit", "-")),
                     badge("ok", "pass") if ok else badge("failed", "FAIL"), c.get("meaning", "")])  # fmt: skip
        classes.append(None if ok else "fail")
    return join([heading(3, "Static stability"),
                 table(["criterion", "value", "unit", "verdict", "meaning"], rows, None, None, classes, numeric=(1,))])  # fmt: skip


def _derivatives_block(data: dict) -> Markup:
    d = data.get("derivatives")
    if not d:
        why = data.get("derivatives_unavailable")
        return note(f"Stability derivatives not computed: {why}", "info") if why else Markup("")
    units = d.get("units", {})
    parts = [heading(3, "Stability derivatives")]
    reference = d.get("reference") or {}
    facts = [(k, quantity(v, unit)) for k, v, unit in (
        ("reference area S", reference.get("S"), "m^2"),
        ("span b", reference.get("b"), "m"),
        ("mean chord c\u0304", reference.get("cbar"), "m"),
    ) if v is not None]  # fmt: skip
    facts += [(k, f"{num(v, 4)} {unit}") for k, v, unit in (
        ("static margin", d.get("static_margin"), "of c\u0304"),
        ("n/\u03b1", d.get("n_alpha"), "g/rad"),
    ) if v is not None]  # fmt: skip
    if facts:
        parts.append(key_values(facts, "Reference geometry"))
    inputs = set(data.get("inputs") or [])
    for title, wanted in (("motion", lambda v: v not in inputs), ("control", lambda v: v in inputs)):
        parts.append(
            _matrix(d.get("nondimensional", {}), units, AXES, f"Non-dimensional {title} derivatives", wanted)
        )
    dimensional = d.get("dimensional", {})
    if dimensional:
        tables = [_matrix(dimensional, units, DIMENSIONAL_AXES, f"Dimensional {title} derivatives (SI)", wanted)
                  for title, wanted in (("motion", lambda v: v not in inputs), ("control", lambda v: v in inputs))]  # fmt: skip
        parts.append(details("Dimensional derivatives (SI)", join(tables)))
    if d.get("conventions"):
        parts.append(tag("p", f"Conventions: {d['conventions']}.", class_="small"))
    return join(parts)


def _matrix(values: dict, units: dict, axes: tuple[str, ...], caption: str, wanted=lambda v: True) -> Markup:
    """A table of derivatives: one row per force or moment coefficient, one column per variable
    (those ``wanted`` keeps). A unit ``"m/s^2 per rad"`` is split between its row (``m/s^2``) and
    its column (``per rad``)."""
    columns: list[str] = []
    for key in values:
        axis = next((a for a in axes if key.startswith(a + "_")), None)
        variable = key[len(axis) + 1 :] if axis is not None else None
        if variable is not None and variable not in columns and wanted(variable):
            columns.append(variable)
    if not columns:
        return Markup("")
    axes = tuple(a for a in axes if any(f"{a}_{v}" in values for v in columns))

    def split(unit: str) -> tuple[str, str]:
        head, sep, tail = unit.partition(" per ")
        return (head, f"per {tail}") if sep else ("", unit)

    parts = {(a, v): split(units.get(f"{a}_{v}", "-")) for a in axes for v in columns if f"{a}_{v}" in values}
    row_unit = {a: {p[0] for (r, _), p in parts.items() if r == a} for a in axes}
    col_unit = {v: {p[1] for (_, c), p in parts.items() if c == v} for v in columns}
    shared = all(len(s) == 1 for s in (*row_unit.values(), *col_unit.values()))

    def label(text: str, found: set[str]) -> str:
        unit = unit_of(next(iter(found))) if shared and found else ""
        return f"{text} [{unit}]" if unit else text

    headers = ["", *[label(v, col_unit[v]) for v in columns]]
    rows = []
    for a in axes:
        cells = []
        for v in columns:
            value = num(values.get(f"{a}_{v}"), 4)
            unit = units.get(f"{a}_{v}", "-")
            cells.append(value if shared or unit_of(unit) == "" else f"{value} {unit}")
        rows.append([tag("strong", label(a, row_unit[a])), *cells])
    return tag(
        "div", table(headers, rows, caption, "matrix", numeric=range(1, len(headers))), class_="scroll"
    )
