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


def interleaved_medians(cases: dict, rounds: int, calls: int = 1, warmup: int = 0) -> dict[str, float]:
    """``cases``: {name: (fn, count, note)}. Each round times every case once, in turn, so machine
    load affects all alike; returns the median seconds per item (time / count) of each case. With
    ``calls`` > 1 a round times that many back-to-back calls of each case (their mean is the
    sample), so that a sub-millisecond case is not timed only right after another case has
    evicted its code and data from the CPU caches; ``warmup`` untimed calls before them make the
    sample the time of a call in a run of them (after a baseline's milliseconds of work, the first
    call of a sub-millisecond case takes several times longer). The order of the cases turns by one
    each round, so that no case is always the one timed right after another program's work."""
    import statistics

    samples: dict[str, list[float]] = {name: [] for name in cases}
    names = list(cases)
    for k in range(rounds):
        for name in names[k % len(names) :] + names[: k % len(names)]:
            fn, count, _ = cases[name]
            for _ in range(warmup):
                fn()
            start = time.perf_counter()
            for _ in range(calls):
                fn()
            samples[name].append((time.perf_counter() - start) / (count * calls))
    return {name: statistics.median(s) for name, s in samples.items()}


def write_record(
    path, benchmark: str, rounds: int, rows: list[tuple[str, float, str]], baseline: str, **extra
):
    """The benchmark's table as strict JSON: machine, baseline, and each row's seconds and ratio."""
    import json
    import os
    import platform
    from pathlib import Path

    base = dict((r[0], r[1]) for r in rows)[baseline]
    record = {
        "benchmark": benchmark,
        "rounds": rounds,
        "baseline": baseline,
        "machine": {
            "python": platform.python_version(),
            "processor": platform.machine(),
            "cpus": os.cpu_count(),
        },
        "cases": [{"case": n, "seconds": s, "ratio": s / base, "note": note} for n, s, note in rows],
        **extra,
    }
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(record, indent=2, allow_nan=False) + "\n")
    print(f"wrote {out}")
