"""The report page: a self-contained HTML document (inline CSS, figures as ``data:`` URIs, no
script, no reference to any file or network address) with a title, the scenario's description, a
table of contents with each task's verdict, and one section per task.

Values are shown in the display units in force (:mod:`ocp.core.display`); call inside
``display_units(...)`` to choose them, as :func:`ocp.scenario.loader.run_scenario` does.
"""

from __future__ import annotations

import datetime
import re
from collections.abc import Callable, Sequence
from pathlib import Path

from ocp.core.display import current_system
from ocp.core.files import atomic_write_text
from ocp.report.elements import Markup, badge, join, key_values, note, num, tag
from ocp.report.embed import caption_for, figure, file_list, is_figure, model_units
from ocp.report.linear_sections import linearize_body
from ocp.report.solve_sections import solve_body
from ocp.report.steady_sections import simulate_body, sweep_body, trim_body
from ocp.report.style import CSS

BODIES: dict[str, Callable] = {
    "trim": lambda result, units: trim_body(result.data, units),
    "sweep": sweep_body,
    "simulate": simulate_body,
    "linearize": linearize_body,
    "solve": solve_body,
}
"""Task kind -> the function that renders its section from the task result and the units."""

KIND_TITLES = {
    "trim": "trim",
    "sweep": "trim sweep",
    "simulate": "simulation",
    "linearize": "linear analysis",
    "solve": "optimal maneuver",
}


def verdict(result) -> str:
    """``ok``, ``outside`` (succeeded outside the model's data envelope) or ``failed``."""
    if not result.success:
        return "failed"
    return "ok" if result.within_envelope else "outside"


def units_of(result) -> dict[str, str]:
    """The SI unit of each named variable of a task's model: the result's ``units``, else those of
    the model its data names."""
    units = dict(getattr(result, "units", None) or {})
    if units:
        return units
    data = result.data or {}
    return model_units(data.get("model") or (data.get("trim") or {}).get("model"))


def _anchor(index: int, name: str) -> str:
    return f"task-{index + 1}-" + re.sub(r"[^A-Za-z0-9_-]+", "-", name)[:60]


def _model(result) -> str:
    data = result.data or {}
    return str(data.get("model") or (data.get("trim") or {}).get("model") or "")


def _task_section(index: int, result, figure_counter: list[int]) -> Markup:
    kind = result.kind
    state = verdict(result)
    title = join([f"{index + 1}. {result.name} ", tag("span", f"{KIND_TITLES.get(kind, kind)}", class_="kind"),
                  " ", badge(state)])  # fmt: skip
    parts = [tag("h2", title), tag("pre", result.summary, class_="summary")]
    body = BODIES.get(kind)
    try:
        parts.append(body(result, units_of(result)) if body else _generic(result.data or {}))
    except (KeyError, TypeError, ValueError, AttributeError) as exc:  # a result of an unexpected shape
        parts.append(note(f"The {kind} result could not be shown as tables ({type(exc).__name__}: {exc}); "
                          "see its JSON file.", "warning"))  # fmt: skip
    images = [f for f in result.files if is_figure(f)]
    if images:
        parts.append(tag("h3", "Figures"))
        for f in images:
            figure_counter[0] += 1
            parts.append(figure(f, caption_for(f, result.name, kind), figure_counter[0]))
    parts.append(file_list([f for f in result.files if not is_figure(f)]))
    return tag("section", join(parts), id=_anchor(index, result.name), class_=f"task {state}")


def _generic(data: dict) -> Markup:
    pairs = [(k, num(v)) for k, v in data.items() if isinstance(v, int | float | str | bool) or v is None]
    return key_values(pairs, "Result") if pairs else Markup("")


def _stopped_section(index: int, name: str, kind: str, message: str | None) -> Markup:
    state = "error" if message is not None else "not run"
    title = join(
        [f"{index + 1}. {name} ", tag("span", KIND_TITLES.get(kind, kind), class_="kind"), " ", badge(state)]
    )
    text = (
        note(f"The task stopped with an error: {message}", "failure")
        if message is not None
        else note("Not run: an earlier task stopped the scenario.", "info")
    )
    return tag("section", join([tag("h2", title), text]), id=_anchor(index, name), class_=f"task {state}")


def render_report(
    results: Sequence,
    title: str | None = None,
    description: str | None = None,
    source: str | None = None,
    error: tuple[str, str, str] | None = None,
    not_run: Sequence[tuple[str, str]] = (),
) -> str:
    """The report page of ``results`` (task results: ``name``, ``kind``, ``success``, ``summary``,
    ``files``, ``data``, ``within_envelope``, optional ``units``) as HTML text.

    ``error`` is ``(name, kind, message)`` of a task that stopped the scenario with an error and
    ``not_run`` the ``(name, kind)`` of the tasks after it; both get a section too."""
    title = title or "Scenario report"
    entries = [
        (r.name, r.kind, verdict(r), r.summary.splitlines()[0] if r.summary else "", _model(r))
        for r in results
    ]
    if error is not None:
        entries.append((error[0], error[1], "error", error[2], ""))
    entries += [(name, kind, "not run", "", "") for name, kind in not_run]
    counter = [0]
    sections = [_task_section(k, r, counter) for k, r in enumerate(results)]
    if error is not None:
        sections.append(_stopped_section(len(sections), error[0], error[1], error[2]))
    for name, kind in not_run:
        sections.append(_stopped_section(len(sections), name, kind, None))
    failed = sum(1 for e in entries if e[2] in ("failed", "error", "not run"))
    outside = sum(1 for e in entries if e[2] == "outside")
    n = len(entries)
    every = "the task" if n == 1 else f"all {n} tasks"
    if failed:
        overall = badge(
            "failed", f"{failed} of {n} tasks failed or did not run" if n > 1 else "the task failed"
        )
    elif outside:
        overall = badge("outside", f"{every} succeeded, {outside} outside the data envelope")
    else:
        overall = badge("ok", f"{every} succeeded")
    return _page(title, description, source, overall, entries, sections)


def _page(title, description, source, overall, entries, sections) -> str:
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    meta = [("verdict", overall), ("display units", current_system())]
    if source:
        meta.append(("scenario file", tag("code", source)))
    meta += [("generated", f"{now} by ocp {_version()}")]
    rows = []
    for k, (name, kind, state, summary, model) in enumerate(entries):
        link = tag("a", name, href="#" + _anchor(k, name))
        rows.append(tag("tr", join([tag("td", str(k + 1), class_="num"), tag("td", link), tag("td", kind),
                                    tag("td", model), tag("td", badge(state)), tag("td", summary, class_="small")])))  # fmt: skip
    head = join(tag("th", h, scope="col") for h in ("#", "task", "kind", "model", "verdict", "summary"))
    toc = tag("table", join([tag("thead", tag("tr", head)), tag("tbody", join(rows))]), class_="toc")
    intro = [tag("p", p.strip()) for p in re.split(r"\n\s*\n", description or "") if p.strip()]
    header = join([tag("h1", title), *intro, key_values(meta)])
    nav = tag("nav", join([tag("h2", "Contents"), toc]))
    body = join([tag("header", header), nav, tag("main", join(sections)),
                 tag("footer", "SI inside; values shown in the display units above. Each task's JSON file "
                               "holds the full result in SI.")])  # fmt: skip
    head = join([
        Markup('<meta charset="utf-8">'),
        Markup('<meta name="viewport" content="width=device-width, initial-scale=1">'),
        tag("title", title),
        tag("style", Markup(CSS)),
    ])  # fmt: skip
    html = tag("html", join([tag("head", head), tag("body", body)]), lang="en")
    return f"<!DOCTYPE html>\n{html}\n"


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("ocp-flight")
    except PackageNotFoundError:
        return "(not installed)"


def write_report(results: Sequence, path: str | Path, title: str | None = None, **options) -> Path:
    """Write the report page of ``results`` to ``path`` atomically (complete or absent; an
    interrupt leaves an existing file untouched); ``options`` as :func:`render_report`. Returns
    ``path``."""
    text = render_report(results, title, **options)
    return atomic_write_text(path, text, "report")
