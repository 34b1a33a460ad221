"""The one cache of built CasADi Functions and solvers: kept on the object they are built from.

A model (or any object with a ``__dict__``) owns a dictionary of what was built from it, so the
cache lives exactly as long as the model: nothing global keeps a model alive, and a model sent to
another process (pickled) arrives without it and rebuilds on demand. Solvers that keep work memory
are cached per thread (``per_thread=True``), since a CasADi solver's memory is not shared safely
between threads; what a thread built is forgotten once it has ended (when another thread first
builds on the same object), so sweeps on one new thread pool after another keep only the living
threads' solvers.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Hashable
from typing import TypeVar

T = TypeVar("T")

CACHE_ATTRIBUTE = "_built_functions"
_LOCK = threading.Lock()


_PER_THREAD = object()  # the first item of the key (_PER_THREAD, key, thread ident) of a thread's entry
_THREADS = "threads with entries"  # the store's key of the set of their idents


def cached(owner: object, key: Hashable, build: Callable[[], T], *, per_thread: bool = False) -> T:
    """``build()`` the first time ``key`` is asked of ``owner``, the same object afterwards (with
    ``per_thread``, one for each thread)."""
    store = owner.__dict__.get(CACHE_ATTRIBUTE)
    if store is None:
        with _LOCK:
            store = owner.__dict__.setdefault(CACHE_ATTRIBUTE, {})
    full_key = (_PER_THREAD, key, threading.get_ident()) if per_thread else key
    try:
        return store[full_key]
    except KeyError:
        value = build()
        if per_thread:
            _forget_ended_threads(store, full_key[2])
        return store.setdefault(full_key, value)


def _forget_ended_threads(store: dict, thread: int) -> None:
    """At a thread's first entry in ``store``: drop the entries of the threads that have ended."""
    with _LOCK:
        threads = store.setdefault(_THREADS, set())
        if thread in threads:
            return
        ended = threads - {t.ident for t in threading.enumerate()}
        if ended:
            for k in [k for k in list(store) if thread_of(k) in ended]:
                store.pop(k, None)
            threads -= ended
        threads.add(thread)


def thread_of(key) -> int | None:
    """The ident of the thread whose entry ``key`` is (None for an entry of every thread)."""
    return key[2] if type(key) is tuple and len(key) == 3 and key[0] is _PER_THREAD else None


def clear(owner: object) -> None:
    """Forget everything built from ``owner``."""
    owner.__dict__.pop(CACHE_ATTRIBUTE, None)
