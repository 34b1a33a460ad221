"""A status line for long computations, on stderr (or any text stream).

On a terminal the line is redrawn in place (``\\r``) at most :data:`TERMINAL_INTERVAL_S` apart; into
a file or a pipe an update is written as a plain line only when :data:`PLAIN_INTERVAL_S` (and a
tenth of the time since the first update) have passed since the last one, so that a log holds a
line a second or so at first and some tens of lines in all, not one per iteration. Lines that
record a result (:meth:`StatusLine.record`) are always written.

Library functions never print: they take a ``progress`` callable, and the command line passes one
that writes here. :func:`reporting` makes a reporter available to code that runs below a caller
who cannot pass it along (the tasks of ``ocp run``); :func:`current` returns it, None by default.
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import shutil
import sys
import time
from collections.abc import Callable, Iterator
from typing import TextIO

TERMINAL_INTERVAL_S = 0.1  # shortest time between two redraws of the line on a terminal, s
PLAIN_INTERVAL_S = 1.0  # shortest time between two update lines in a file or a pipe, s
PLAIN_SLOWDOWN = 0.1  # ... and at least this fraction of the time since the first update: a log of a
# long run holds some tens of lines, not one a second

_current: contextvars.ContextVar[Callable | None] = contextvars.ContextVar("ocp_progress", default=None)


def _is_terminal(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, OSError, ValueError):
        return False


def _columns(stream) -> int:
    """The width of the terminal ``stream`` writes to (else of the process's terminal, or 100)."""
    try:
        columns = os.get_terminal_size(stream.fileno()).columns
    except (AttributeError, OSError, ValueError):
        columns = 0
    return columns or shutil.get_terminal_size((100, 24)).columns


class StatusLine:
    """A line of progress on ``stream`` (default ``sys.stderr`` at the time of each write).

    ``terminal`` forces in-place redrawing on or off (default: whether the stream is a terminal);
    ``interval_s`` overrides the shortest time between two updates (s)."""

    def __init__(
        self, stream: TextIO | None = None, *, terminal: bool | None = None, interval_s: float | None = None
    ):
        self._stream = stream
        self.terminal = _is_terminal(self.stream) if terminal is None else bool(terminal)
        default = TERMINAL_INTERVAL_S if self.terminal else PLAIN_INTERVAL_S
        self.interval_s = default if interval_s is None else float(interval_s)
        self._shown = 0  # characters of the line drawn in place and not yet ended
        self._last = -float("inf")  # time.perf_counter() of the last update written
        self._first: float | None = None  # time.perf_counter() of the first update

    @property
    def stream(self) -> TextIO:
        return self._stream if self._stream is not None else sys.stderr

    def update(self, text: str, *, force: bool = False) -> bool:
        """Show ``text`` as the current state (redrawn on a terminal, a plain line otherwise), unless
        the last update is too recent (more recent than ``interval_s``; ``force`` draws it at once on
        a terminal). Returns whether it was written."""
        now = time.perf_counter()
        if self._first is None:
            self._first = now
        wait = (
            self.interval_s if self.terminal else max(self.interval_s, PLAIN_SLOWDOWN * (now - self._first))
        )
        if not (force and self.terminal) and now - self._last < wait:
            return False
        self._last = now
        if self.terminal:
            width = max(_columns(self.stream) - 1, 20)
            text = text if len(text) <= width else text[: width - 3] + "..."
            self._write("\r" + text + " " * max(self._shown - len(text), 0))
            self._shown = len(text)
        else:
            self._write(text + "\n")
        return True

    def record(self, text: str) -> None:
        """Write ``text`` as a line that stays (it replaces the line drawn in place)."""
        if self.terminal and self._shown:
            self._write("\r" + text + " " * max(self._shown - len(text), 0) + "\n")
            self._shown = 0
        else:
            self._write(text + "\n")
        # on a terminal the next state shows at once; in a log an update follows a while later
        self._last = -float("inf") if self.terminal else time.perf_counter()

    def clear(self) -> None:
        """Remove the line drawn in place (a terminal), so that what follows starts at column 0."""
        if self.terminal and self._shown:
            self._write("\r" + " " * self._shown + "\r")
            self._shown = 0

    def end(self) -> None:
        """End the line drawn in place, keeping it (before an interrupt's message, say)."""
        if self.terminal and self._shown:
            self._write("\n")
            self._shown = 0

    def _write(self, text: str) -> None:
        stream = self.stream
        with contextlib.suppress(OSError, ValueError):  # a closed stderr stops the progress only
            stream.write(text)
            stream.flush()


@contextlib.contextmanager
def reporting(reporter: Callable | None) -> Iterator[None]:
    """Make ``reporter`` the :func:`current` one during the block."""
    token = _current.set(reporter)
    try:
        yield
    finally:
        _current.reset(token)


def current() -> Callable | None:
    """The reporter set by the innermost :func:`reporting` block, or None."""
    return _current.get()


def duration_text(seconds: float) -> str:
    """``0.42 s``, ``12.3 s``, ``4 min 05 s``, ``1 h 02 min``."""
    if seconds < 10:
        return f"{seconds:.2f} s"
    if seconds < 60:
        return f"{seconds:.1f} s"
    if seconds < 3600:
        return f"{int(seconds // 60)} min {int(seconds % 60):02d} s"
    return f"{int(seconds // 3600)} h {int(seconds % 3600 // 60):02d} min"
