"""Output files that are either complete or absent, and strict JSON.

:func:`atomic_path` hands out a temporary name in the target's folder (same suffix, so that
matplotlib picks the right format) and moves the finished file over the target with
``os.replace`` only when the block succeeds; a failure or an interrupt removes it and leaves an
existing target untouched. :func:`check_writable` checks a path up front without creating it.
:func:`finite_json` replaces non-finite numbers by ``null`` and lists where they were, so that every
JSON document the workbench writes parses with any strict parser.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from ocp.core.errors import InputError, shorten
from ocp.core.interrupts import deferred

NON_FINITE_KEY = "non_finite"
"""The key of a JSON object that lists the fields whose numbers were not finite (written as null)."""


def _special(path: Path) -> bool:
    """An existing target that is not a regular file (a device such as /dev/stdout, a FIFO): written
    in place, since replacing it would replace the device node."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return False
    return not stat.S_ISREG(mode) and not stat.S_ISDIR(mode)


def check_path_name(
    path: str | os.PathLike, what: str, kind: str = "file", advice: str = "", error: type = InputError
) -> Path:
    """``path`` as a Path when it can name a ``kind`` ("file", "folder", ...): not empty or blank
    (nor its last part), no NUL, and a name the file system takes (not too long, no loop of
    links). ``error`` (default InputError) naming ``what`` otherwise; ``advice`` says what to
    give instead of an empty name."""
    text = os.fspath(path)
    name = Path(text).name  # '' for '.', the working folder: a name in its own right
    if not text.strip() or (name and not name.strip()):
        raise error(f"{what}: the {kind} name is empty; {advice or f'give a {kind} name'}")
    shown = shorten(text)
    if "\x00" in text:
        raise error(f"{what} '{shown}': a {kind} name holds no NUL character")
    try:
        os.stat(text)
    except (FileNotFoundError, NotADirectoryError):
        pass
    except OSError as exc:  # a name too long for the file system, a loop of links
        raise error(f"{what} '{shown}': {exc.strerror or exc}") from None
    return Path(text)


def check_writable(path: str | Path, what: str = "output") -> Path:
    """``path`` if a file can be written there (its folder exists and is writable, it is not a
    folder); nothing is created. InputError naming ``what`` otherwise."""
    path = check_path_name(path, what)
    shown = shorten(str(path))
    if path.is_dir():
        raise InputError(f"{what} '{shown}' is a folder; give a file name")
    if _special(path):
        if not os.access(path, os.W_OK):
            raise InputError(f"{what} '{shown}' is not writable")
        return path
    target = Path(os.path.realpath(path))
    folder = target.parent
    if not folder.is_dir():
        above = next((p for p in path.parents if p.exists()), None)  # as given, not resolved
        if above is not None and not above.is_dir():
            raise InputError(f"{what} '{shown}': '{shorten(str(above))}' is a file, not a folder")
        raise InputError(f"{what} '{shown}': folder '{shorten(str(path.parent))}' does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InputError(f"{what} '{shown}': folder '{shorten(str(folder))}' is not writable")
    if target.exists() and not os.access(target, os.W_OK):
        raise InputError(f"{what} '{shown}' exists and is not writable")
    try:  # the permissions say yes; a file made and removed at once says whether one can be (/proc)
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".ocp-check-"):
            pass
    except OSError as exc:
        raise InputError(
            f"{what} '{shown}': cannot create a file in folder '{shorten(str(folder))}' ({exc.strerror or exc})"
        ) from None
    return path


@contextlib.contextmanager
def atomic_path(path: str | Path, what: str = "output") -> Iterator[Path]:
    """A temporary path beside ``path`` to write to; moved over ``path`` when the block succeeds,
    removed when it fails. An OSError while writing becomes an InputError naming ``what``."""
    path = Path(path)
    shown = shorten(str(path))
    if _special(path):  # a device or a pipe: write in place
        try:
            yield path
        except OSError as exc:
            raise InputError(f"cannot write {what} '{shown}': {exc.strerror or exc}") from None
        return
    target = Path(os.path.realpath(path))  # through a symbolic link to the file it names
    try:
        fd, name = tempfile.mkstemp(prefix=f".{target.stem[:40]}.", suffix=target.suffix, dir=target.parent)
    except OSError as exc:
        raise InputError(f"cannot write {what} '{shown}': {exc.strerror or exc}") from None
    os.close(fd)
    temporary = Path(name)
    try:
        yield temporary
        _permissions(temporary, target)
        with deferred():
            os.replace(temporary, target)
    except OSError as exc:
        raise InputError(f"cannot write {what} '{shown}': {exc.strerror or exc}") from None
    finally:
        with contextlib.suppress(OSError):
            temporary.unlink()


def _permissions(temporary: Path, target: Path) -> None:
    """The mode an ordinary ``open(target, "w")`` would give: the existing file's, else 0666 less
    the umask (mkstemp makes files private to their owner)."""
    try:
        mode = stat.S_IMODE(os.stat(target).st_mode)
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    os.chmod(temporary, mode)


def atomic_write_text(path: str | Path, text: str, what: str = "output") -> Path:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_path`); returns ``path``."""
    path = Path(path)
    with atomic_path(path, what) as temporary, open(temporary, "w", encoding="utf-8", newline="") as fh:
        fh.write(text)
    return path


def finite_json(data):
    """``data`` with every non-finite float replaced by None; a dict (or each dict of a top-level
    list) that held any gets the key :data:`NON_FINITE_KEY` listing their dotted paths."""
    if isinstance(data, list):
        return [finite_json(item) if isinstance(item, dict) else _clean(item, "", []) for item in data]
    found: list[str] = []
    clean = _clean(data, "", found)
    if found and isinstance(clean, dict):
        clean[NON_FINITE_KEY] = found
    return clean


def _clean(value, where: str, found: list[str]):
    if isinstance(value, np.ndarray | np.generic):
        value = value.tolist()
    if isinstance(value, float):
        if math.isfinite(value):
            return value
        found.append(where or "value")
        return None
    if isinstance(value, dict):
        return {k: _clean(v, f"{where}.{k}" if where else str(k), found) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v, f"{where}[{i}]", found) for i, v in enumerate(value)]
    return value


#: JSON longer than this (characters, compact) is written without indentation: a 10,000-point
#: sweep is 30 MB indented, and indenting it took seconds
COMPACT_ABOVE = 1_000_000


def json_text(data, indent: int | None = 2) -> str:
    """Strict JSON text of ``data`` (see :func:`finite_json`): never ``NaN`` or ``Infinity``.
    Indented by ``indent`` unless the text is longer than :data:`COMPACT_ABOVE` characters."""
    clean = data
    try:  # most data holds only finite numbers and plain types: no cleaning pass needed
        text = json.dumps(clean, allow_nan=False, default=_default)
    except (ValueError, TypeError):  # a non-finite number, or a NumPy value to convert
        clean = finite_json(data)
        text = json.dumps(clean, allow_nan=False, default=_default)
    if indent is None or len(text) > COMPACT_ABOVE:
        return text
    return json.dumps(clean, indent=indent, allow_nan=False, default=_default)


def _default(value):
    """Paths are written as text."""
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


def write_json(path: str | Path, data, what: str = "JSON file") -> Path:
    """Write ``data`` as strict JSON to ``path`` atomically; returns ``path``."""
    return atomic_write_text(path, json_text(data) + "\n", what)
