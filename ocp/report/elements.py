"""The pieces of an HTML report page: escaped text, numbers in display units, tables, badges and
notes.

Every text that reaches the page goes through :func:`esc` (``html.escape``) unless it is
:class:`Markup`, the HTML this package builds itself. Values are SI on the way in and shown in the
display units in force (:mod:`ocp.core.display`): in the ``si`` system an angle is shown in degrees
with its SI value beside it, as in the printed reports.
"""

from __future__ import annotations

import html
import math
from collections.abc import Iterable, Sequence

from ocp.core.display import current_system, difference_to_display, display_unit, to_display


class Markup(str):
    """HTML built by this package: put on the page as it is (any other text is escaped)."""


def esc(value) -> Markup:
    """``value`` as escaped HTML text (Markup passes through)."""
    if isinstance(value, Markup):
        return value
    return Markup(html.escape(str(value), quote=True))


def join(parts: Iterable) -> Markup:
    """The pieces concatenated, each escaped unless it is Markup."""
    return Markup("".join(esc(p) for p in parts))


def tag(name: str, content="", **attributes) -> Markup:
    """``<name attr="...">content</name>``; ``class_`` sets ``class``; a None attribute is left out."""
    attrs = "".join(
        f' {key.rstrip("_").replace("_", "-")}="{esc(value)}"'
        for key, value in attributes.items()
        if value is not None
    )
    return Markup(f"<{name}{attrs}>{esc(content)}</{name}>")


def num(value, digits: int = 6) -> str:
    """A number as text with ``digits`` significant digits; booleans as yes/no; None (a value JSON
    could not hold: not finite, or not defined) as an en dash."""
    if value is None:
        return "\u2013"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return f"{value:,}" if abs(value) >= 10_000 else str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return "\u2013"
        text = f"{value:.{digits}g}"
        return "0" if text == "-0" else text
    return str(value)


def unit_text(unit: str) -> str:
    """A unit as shown in a table ('' for a dimensionless ``-``)."""
    return "" if unit in ("-", "", None) else unit


def unit_of(si_unit: str, name: str | None = None) -> str:
    """The display unit of values of SI unit ``si_unit`` ('' when dimensionless)."""
    return unit_text(display_unit(si_unit, name))


def shown(value, si_unit: str, name: str | None = None, digits: int = 6) -> tuple[Markup, str]:
    """``(value cell, unit)`` of an SI value in the display units in force. In the ``si`` system a
    converted value (an angle in degrees) carries its SI value beside it."""
    if value is None or isinstance(value, bool) or not isinstance(value, int | float):
        return esc(num(value)), unit_text(si_unit)
    display, unit = to_display(float(value), si_unit, name)
    cell = esc(num(display, digits))
    if current_system() == "si" and unit != si_unit:
        cell = join([cell, tag("span", f"{num(float(value), digits)} {si_unit}", class_="si")])
    return cell, unit_text(unit)


def shown_difference(value, si_unit: str, name: str | None = None, digits: int = 3) -> tuple[str, str]:
    """``(text, unit)`` of a difference or drift (no zero offset) in the display units in force."""
    if value is None or not isinstance(value, int | float) or isinstance(value, bool):
        return num(value), unit_text(si_unit)
    display, unit = difference_to_display(float(value), si_unit, name)
    return num(float(display), digits), unit_text(unit)


def header_with_unit(label: str, si_unit: str, name: str | None = None) -> str:
    """``"speed [kt]"``: a column header naming the display unit of its values."""
    unit = unit_of(si_unit, name)
    return f"{label} [{unit}]" if unit else label


def column_values(values, si_unit: str, name: str | None = None, digits: int = 6) -> list[str]:
    """Values of one column in the display unit of its header (see :func:`header_with_unit`)."""
    out = []
    for value in values:
        if value is None or isinstance(value, bool) or not isinstance(value, int | float):
            out.append(num(value))
        else:
            out.append(num(float(to_display(float(value), si_unit, name)[0]), digits))
    return out


def table(
    headers: Sequence,
    rows: Iterable[Sequence],
    caption: str | None = None,
    class_: str | None = None,
    row_classes: Sequence[str | None] | None = None,
    numeric: Sequence[int] = (),
) -> Markup:
    """A table with a header row; ``numeric`` lists the columns aligned right (numbers)."""
    rows = list(rows)
    right = set(numeric)
    head = join(
        tag("th", h, scope="col", class_="num" if i in right else None) for i, h in enumerate(headers)
    )
    body = []
    for k, row in enumerate(rows):
        cls = row_classes[k] if row_classes else None
        cells = join(tag("td", c, class_="num" if i in right else None) for i, c in enumerate(row))
        body.append(tag("tr", cells, class_=cls))
    parts = [tag("caption", caption)] if caption else []
    parts += [tag("thead", tag("tr", head)), tag("tbody", join(body))]
    return tag("table", join(parts), class_=class_)


def quantity_table(
    values: dict, units: dict, caption: str, flagged: set[str] = frozenset(), digits: int = 6
) -> Markup:
    """A name | value | unit table of SI values (``units``: name -> SI unit); ``flagged`` names
    rows outside the model's data envelope."""
    rows, classes = [], []
    for name, value in values.items():
        cell, unit = shown(value, units.get(name, "-"), name, digits)
        mark = tag("span", "outside envelope", class_="flag") if name in flagged else ""
        rows.append([join([name, " ", mark]) if mark else name, cell, unit])
        classes.append("warn" if name in flagged else None)
    return table(["name", "value", "unit"], rows, caption, "quantities", classes, numeric=(1,))


def key_values(pairs: Iterable[tuple], caption: str | None = None) -> Markup:
    """A two-column table of label | value (values text or Markup), labels as row headers."""
    rows = join(tag("tr", join([tag("th", k, scope="row"), tag("td", v)])) for k, v in pairs)
    parts = [tag("caption", caption)] if caption else []
    return tag("table", join([*parts, tag("tbody", rows)]), class_="facts")


BADGES = {
    "ok": ("ok", "success"),
    "outside": ("outside envelope", "warning"),
    "failed": ("FAILED", "failure"),
    "error": ("error", "failure"),
    "not run": ("not run", "muted"),
}


def badge(verdict: str, text: str | None = None) -> Markup:
    """A verdict badge: ``ok``, ``outside``, ``failed``, ``error`` or ``not run``."""
    label, cls = BADGES[verdict]
    return tag("span", text or label, class_=f"badge {cls}")


def level_badge(level) -> Markup:
    """A MIL-F-8785C level (1 best .. 3, 4 worse than Level 3; None: not assessed)."""
    if level is None:
        return tag("span", "n/a", class_="badge muted")
    cls = {1: "success", 2: "warning"}.get(level, "failure")
    return tag("span", f"Level {level}" if level <= 3 else "worse than Level 3", class_=f"badge {cls}")


def note(text, kind: str = "info") -> Markup:
    """A callout paragraph: ``info``, ``warning`` or ``failure``."""
    return tag("p", text, class_=f"note {kind}")


def heading(level: int, text, id_: str | None = None) -> Markup:
    return tag(f"h{level}", text, id=id_)


def details(summary: str, content: Markup) -> Markup:
    """A block closed by default (opens without JavaScript)."""
    return tag("details", join([tag("summary", summary), content]))


def grid(*blocks: Markup) -> Markup:
    """Blocks side by side where the page is wide enough."""
    return tag("div", join(blocks), class_="grid")
