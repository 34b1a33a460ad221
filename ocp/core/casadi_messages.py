"""CasADi warnings that the workbench states better itself, kept off the terminal.

CasADi writes its warnings through Python's ``sys.stderr``. A trim that fixes more than it frees
(more conditions than unknowns, e.g. a fixed throttle in level flight) is solvable only where the
conditions agree; IPOPT tries it, and CasADi's "NLP is overconstrained" line would precede the
trim's own message, which names the counts and what to free.
"""

from __future__ import annotations

import io
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager

OVERCONSTRAINED = "NLP is overconstrained"
_LOCK = threading.Lock()


@contextmanager
def without_warning(text: str) -> Iterator[None]:
    """Inside, lines written to ``sys.stderr`` that contain ``text`` are dropped; the others are
    written when the block ends (also on an error or an interrupt). One thread at a time."""
    with _LOCK:
        real, buffer = sys.stderr, io.StringIO()
        sys.stderr = buffer
        try:
            yield
        finally:
            sys.stderr = real
            kept = [line for line in buffer.getvalue().splitlines(keepends=True) if text not in line]
            if kept:
                real.write("".join(kept))
