"""Ctrl-C (SIGINT) and SIGTERM that are not lost inside CasADi.

CasADi notices a Ctrl-C during an IPOPT or CVODES call, stops the solver and swallows the Python
``KeyboardInterrupt``: the call merely returns a failed status. :func:`recording` installs (in the
main thread, for the time of a block) a handler that notes the signal before raising
``KeyboardInterrupt``, and :func:`raise_if_interrupted`, called after each solve, raises it again
when a solver has swallowed it. The ``ocp`` command records SIGINT and SIGTERM for its whole run;
:func:`ocp.sweep` records SIGINT while it runs, so that an interrupted sweep stops at once.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

_received: list[int] = []  # signal numbers seen and not yet raised as KeyboardInterrupt


class Interrupted(KeyboardInterrupt):
    """A ``KeyboardInterrupt`` from SIGINT or SIGTERM; ``signum`` is the signal's number."""

    def __init__(self, signum: int = signal.SIGINT):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _handler(signum, frame) -> None:
    _received.append(signum)
    raise Interrupted(signum)


def pending() -> bool:
    """Whether a recorded signal has not been handled yet. An exception met then (a SystemError
    from a C extension whose call the signal cut short) is the interrupt in disguise."""
    return bool(_received)


def is_interrupt(exc: BaseException) -> bool:
    """``exc`` is a KeyboardInterrupt, or an error raised while a recorded signal is pending."""
    return isinstance(exc, KeyboardInterrupt) or (isinstance(exc, Exception) and pending())


def signal_of(exc: BaseException) -> int:
    """The signal behind an interrupt (SIGINT unless recorded otherwise)."""
    if isinstance(exc, Interrupted):
        return exc.signum
    return _received[-1] if _received else signal.SIGINT


def raise_if_interrupted() -> None:
    """Raise :class:`Interrupted` when a recorded signal was swallowed by a solver."""
    if _received:
        signum = _received[-1]
        _received.clear()
        raise Interrupted(signum)


def clear() -> None:
    """Forget recorded signals (once the interrupt has been handled)."""
    _received.clear()


@contextlib.contextmanager
def recording(signals: tuple[int, ...] = (signal.SIGINT,)) -> Iterator[None]:
    """Record ``signals`` during the block (main thread only; elsewhere a no-op). A signal whose
    handler is not Python's default (ignored, or set by the caller) is left alone."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {}
    for signum in signals:
        current = signal.getsignal(signum)
        default = signal.default_int_handler if signum == signal.SIGINT else signal.SIG_DFL
        if current is default:
            previous[signum] = current
            signal.signal(signum, _handler)
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        if previous:  # the outermost recording: what it recorded has been raised by now
            _received.clear()


@contextlib.contextmanager
def deferred(second_passes: bool = False) -> Iterator[None]:
    """Hold recorded signals during a short critical block (a rename pair, the final write of a
    file) and raise the interrupt after it (main thread with :func:`recording` active only). With
    ``second_passes``, for a block that may wait on others (a write to a pipe), a second signal
    interrupts at once."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    held: list[int] = []
    replaced = {}

    def hold(signum, frame):
        if second_passes and held:
            raise Interrupted(signum)
        held.append(signum)

    for signum in (signal.SIGINT, signal.SIGTERM):
        if signal.getsignal(signum) is _handler:
            replaced[signum] = _handler
            signal.signal(signum, hold)
    try:
        yield
    finally:
        for signum, handler in replaced.items():
            signal.signal(signum, handler)
        if held:
            raise Interrupted(held[-1])
