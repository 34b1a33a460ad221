"""CasADi warnings that the workbench states better itself, kept off the terminal.

CasADi writes its warnings through Python's ``sys.stderr``, a line in several pieces starting with
``CasADi - ``. A trim that fixes more than it frees (more conditions than unknowns, e.g. a fixed
throttle in level flight) is solvable only where the conditions agree; IPOPT tries it, and CasADi's
"NLP is overconstrained" line would precede the trim's own message, which names the counts and
what to free (:func:`without_warning`, around that solve). A Ctrl-C during a solve makes CasADi
warn "KeyboardInterruptException" before the command says "ocp: interrupted" (:class:`LineFilter`,
on the command line's stderr).
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager

OVERCONSTRAINED = "NLP is overconstrained"
INTERRUPTED = "KeyboardInterruptException"
_PREFIX = "CasADi - "
_LOCK = threading.Lock()


class LineFilter:
    """A text stream over ``stream`` that drops CasADi's warning lines containing one of ``texts``
    and writes everything else through at once (a CasADi line is held until its end)."""

    def __init__(self, stream, texts: tuple[str, ...]):
        self._stream, self._texts, self._held = stream, texts, ""

    def write(self, text: str) -> int:
        if not self._held and not text.startswith(_PREFIX):
            return self._stream.write(text)
        self._held += text
        line, newline, rest = self._held.partition("\n")
        if newline:
            self._held = ""
            if not any(t in line for t in self._texts):
                self._stream.write(line + newline)
            if rest:
                self.write(rest)
        return len(text)

    def flush(self) -> None:
        if self._held:
            held, self._held = self._held, ""
            if not any(t in held for t in self._texts):
                self._stream.write(held)
        self._stream.flush()

    def __getattr__(self, name):  # fileno, isatty, encoding, ... of the stream
        return getattr(self._stream, name)


@contextmanager
def filtered_stderr(texts: tuple[str, ...]) -> Iterator[None]:
    """``sys.stderr`` as a :class:`LineFilter` of ``texts`` inside (a command's run)."""
    real = sys.stderr
    sys.stderr = LineFilter(real, texts)
    try:
        yield
    finally:
        sys.stderr.flush()
        sys.stderr = real


@contextmanager
def without_warning(text: str) -> Iterator[None]:
    """:func:`filtered_stderr` of ``text`` around one call, one thread at a time (the others' writes
    in between pass through it at once)."""
    with _LOCK, filtered_stderr((text,)):
        yield
