"""What a report takes from outside the result record: the figures a task wrote, embedded in the
page as base64 ``data:`` URIs (the page references no file and no network address), the list of
files, the task's own JSON and CSV where the record holds only a summary (a sweep's points, a
simulation's first and last samples), and the units of the model a record names."""

from __future__ import annotations

import base64
import csv
import io
import json
from pathlib import Path

from ocp.core.errors import OcpError
from ocp.report.elements import Markup, join, note, tag

FIGURE_TYPES = {".png": "image/png", ".svg": "image/svg+xml", ".jpg": "image/jpeg", ".jpeg": "image/jpeg"}
"""Figure files embedded in a report, by suffix, and their media types."""

SIGNATURES = {".png": b"\x89PNG\r\n\x1a\n", ".jpg": b"\xff\xd8\xff", ".jpeg": b"\xff\xd8\xff"}

MAX_FIGURE_BYTES = 20_000_000
"""Largest figure file embedded, bytes (the workbench's plots are about 100 kB)."""

MAX_JSON_BYTES = 200_000_000
"""Largest result file read for a report's tables, bytes."""

CAPTIONS = {
    "_verification": "Simulation from the trim with the trim controls held: flat lines mean the trim holds",
    "_s_plane": "Eigenvalues in the s-plane (modes of the linear model)",
    "_doublets": "Responses of the linear model to control doublets",
    "_states": "States and controls of the solution",
    "_constraints": "Path constraints with their bounds",
    "_path": "Flight path",
}


def is_figure(path: str) -> bool:
    return Path(path).suffix.lower() in FIGURE_TYPES


def caption_for(path: str, task_name: str, kind: str) -> str:
    """What a figure shows, from its file name (``<task>_s_plane.png`` ...)."""
    stem = Path(path).stem
    rest = stem[len(task_name) :] if stem.startswith(task_name) else stem
    if rest in CAPTIONS:
        return CAPTIONS[rest]
    if not rest:
        return {"sweep": "Trim sweep across the grid", "simulate": "Time histories of the simulation"}.get(
            kind, "Figure"
        )
    return rest.strip("_").replace("_", " ").capitalize()


def figure(path: str, caption: str, number: int) -> Markup:
    """One figure as ``<figure><img src="data:..."><figcaption>``, or a note saying why not."""
    suffix = Path(path).suffix.lower()
    try:
        size = Path(path).stat().st_size
        if size > MAX_FIGURE_BYTES:
            return note(
                f"Figure {path} not embedded: {size:,} bytes (more than {MAX_FIGURE_BYTES:,}).", "warning"
            )
        raw = Path(path).read_bytes()
    except OSError as exc:
        return note(f"Figure {path} could not be read: {exc.strerror or exc}", "warning")
    signature = SIGNATURES.get(suffix)
    if signature is not None and not raw.startswith(signature):
        return note(f"Figure {path} is not a {suffix[1:].upper()} file; not embedded.", "warning")
    if suffix == ".svg" and b"<svg" not in raw[:4096]:
        return note(f"Figure {path} is not an SVG file; not embedded.", "warning")
    uri = f"data:{FIGURE_TYPES[suffix]};base64,{base64.b64encode(raw).decode('ascii')}"
    text = f"Figure {number}. {caption}."
    return tag(
        "figure",
        join([tag("img", src=uri, alt=caption), tag("figcaption", join([text, " ", tag("code", path)]))]),
    )


def file_list(files: list[str]) -> Markup:
    """The files a task wrote, as text (the page links to no file)."""
    if not files:
        return Markup("")
    items = join(tag("li", tag("code", f)) for f in files)
    return join([tag("p", "Files written:", class_="files-title"), tag("ul", items, class_="files")])


def task_file(files: list[str], suffix: str) -> Path | None:
    """The first file of ``files`` with ``suffix`` (``.json``, ``.csv``), or None."""
    for f in files:
        if f.lower().endswith(suffix):
            return Path(f)
    return None


def read_json(path: Path | None) -> dict | None:
    """A task's JSON result file, or None when absent, too large or unreadable."""
    if path is None:
        return None
    try:
        if path.stat().st_size > MAX_JSON_BYTES:
            return None
        with path.open(encoding="utf-8") as fh:
            data = json.load(fh)
    except (OSError, ValueError, RecursionError):
        return None
    return data if isinstance(data, dict) else None


def csv_ends(path: Path | None) -> tuple[list[str], list[str], list[str]] | None:
    """``(header, first row, last row)`` of a CSV file, reading only its beginning and end."""
    if path is None:
        return None
    try:
        with path.open("rb") as fh:
            head = fh.read(1 << 16).decode("utf-8", "replace")
            fh.seek(0, io.SEEK_END)
            size = fh.tell()
            fh.seek(max(0, size - (1 << 16)))
            tail = fh.read().decode("utf-8", "replace")
    except OSError:
        return None
    rows = list(csv.reader(head.splitlines()[:2]))
    last = [line for line in tail.splitlines() if line.strip()]
    if len(rows) < 2 or not last:
        return None
    return rows[0], rows[1], next(csv.reader([last[-1]]))


def model_units(model) -> dict[str, str]:
    """The SI unit of every state, control, parameter and output of the registered model named
    ``model`` (empty when there is none of that name)."""
    if not isinstance(model, str):
        return {}
    from ocp.core.registry import load_model

    try:
        m = load_model(model)
    except OcpError:
        return {}
    units: dict[str, str] = {}
    for schema in (m.states, m.controls, m.parameters, m.outputs):
        units.update({v.name: v.unit for v in schema})
    return units
