"""Timing helpers shared by the benchmark scripts."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable


def median_time(fn: Callable[[], object], repeat: int = 7, number: int = 1) -> float:
    """Median wall time in seconds of ``number`` calls of ``fn``, over ``repeat`` rounds, per call."""
    fn()  # warm up (JIT-free, but first calls allocate)
    rounds = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        rounds.append((time.perf_counter() - start) / number)
    return statistics.median(rounds)


def print_table(title: str, rows: list[tuple[str, float, str]], baseline: str) -> None:
    """Rows of (case, seconds, note); ratio against the row named ``baseline`` (same run)."""
    base = dict((r[0], r[1]) for r in rows)[baseline]
    print(f"\n{title}")
    print(f"{'case':<46} {'time':>12} {'ratio':>9}  note")
    for name, seconds, note in rows:
        print(f"{name:<46} {_fmt(seconds):>12} {seconds / base:>9.3g}  {note}")
    print(f"(ratio = time / '{baseline}')")


def _fmt(seconds: float) -> str:
    if seconds < 1e-6:
        return f"{seconds * 1e9:.0f} ns"
    if seconds < 1e-3:
        return f"{seconds * 1e6:.2f} us"
    if seconds < 1.0:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds:.3f} s"
