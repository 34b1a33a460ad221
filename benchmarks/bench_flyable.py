"""Are the shipped maneuvers flyable, how fast are they, and what does the smoothing cost? Each
maneuver scenario is solved whole process (``ocp solve FILE --json --quiet``, timed from the
command's start to its end), interleaved: as shipped; with the control-rate regularization off
(``[solve] regularization = 0``); and, as the baseline, with the NLP's derivatives taken from the
whole NLP expanded to one SX graph (``[solve] expand = true``) instead of assembled from one node's
derivatives (the default, :mod:`ocp.maneuvers.node_derivatives`). Each round also makes a first run: the shipped scenario with
an empty cache (nothing compiled yet; it starts the compilation, whose end the benchmark awaits). Per run: the time, NLP build and
IPOPT time, the objective (without the penalty), the penalty's value, the worst rate-limit
violation on the dense grid (as a fraction of the limit), and per control its chattering ratio
(total variation against the smoothed one's; 1 is smooth) and its largest node-to-node jump.

Run: ``python benchmarks/bench_flyable.py [--repeat 3] [--only NAME]``; writes
``benchmarks/results/flyable.json``.
Aims: rate limits within 1e-6 of their limit on the dense grid; the F-16 reversal under 3 s and the
loop (from its automatic guess) under 10 s, whole process, as shipped and on a first run.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ("beaver_turn_entry", "f16_heading_reversal", "f16_loop")
AIMS_S = {"f16_heading_reversal": 3.0, "f16_loop": 10.0}
AIM_RATE = 1e-6


def with_solve_option(text: str, line: str) -> str:
    """The scenario text with ``line`` (``key = value``) in its ``[task.solve]`` table."""
    if "[task.solve]" in text:
        return text.replace("[task.solve]", f"[task.solve]\n{line}", 1)
    head, sep, rest = text.partition("\n[[task.phases]]")
    return head + f"\n[task.solve]\n{line}\n" + sep + rest


#: run -> (line added to [task.solve], OCP_COMPILED_NODES); "shipped" uses the compiled node
#: functions from the cache, "virtual machine" the same NLP on CasADi's virtual machine
VARIANTS = {
    "shipped": (None, "auto"),
    "virtual machine": (None, "0"),
    "unregularized": ("regularization = 0", "auto"),
    "expanded": ("expand = true", "0"),
}


def solve(path: Path, compiled: str = "auto", cache: Path | None = None) -> tuple[float, dict]:
    env = {**os.environ, "OCP_COMPILED_NODES": compiled}
    if cache is not None:
        env["OCP_CACHE_DIR"] = str(cache)
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "ocp", "solve", str(path), "--json", "--quiet"],
        capture_output=True, text=True, cwd=tempfile.gettempdir(), timeout=1200, env=env,
    )  # fmt: skip
    seconds = time.perf_counter() - start
    if not done.stdout.strip():
        raise SystemExit(f"{path.name}: no result ({done.stderr.strip()[-300:]})")
    return seconds, json.loads(done.stdout)


def wait_for_compilation(cache: Path, timeout: float = 300.0) -> None:
    """Until the background compilation a solve started has finished (its work folders gone)."""
    deadline = time.monotonic() + timeout
    time.sleep(0.5)
    while any(cache.glob("nodes-*/")) and time.monotonic() < deadline:
        time.sleep(0.5)


def summary(seconds: float, result: dict) -> dict:
    checks = result.get("rate_check") or []
    chatter = result.get("chattering") or {}
    return {
        "seconds": seconds,
        "success": result["success"],
        "objective": result["objective"],
        "regularization": result.get("regularization", 0.0),
        "iterations": result["iterations"],
        "build_time_s": result.get("build_time_s"),
        "ipopt_time_s": result.get("solve_time_s"),
        "worst_rate_violation": max((c["worst_violation"] for c in checks), default=0.0),
        "chattering_ratio": {n: c["ratio"] for n, c in chatter.items()},
        "largest_jump": {n: c["largest_jump"] for n, c in chatter.items()},
        "units": {n: result["units"].get(n, "-") for n in chatter},
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--only", choices=SCENARIOS)
    args = parser.parse_args(argv)
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        cache = Path(tmp) / "cache"
        os.environ["OCP_CACHE_DIR"] = str(cache)  # an empty cache of the run's own
        for name in [args.only] if args.only else SCENARIOS:
            shipped = ROOT / "scenarios" / f"{name}.toml"
            files = {}
            for kind, (line, _) in VARIANTS.items():
                files[kind] = shipped if line is None else Path(tmp) / f"{name}_{kind.replace(' ', '_')}.toml"
                if line is not None:
                    files[kind].write_text(with_solve_option(shipped.read_text(), line))
            runs = {kind: [] for kind in VARIANTS}
            firsts = []
            for round_ in range(args.repeat):  # interleaved
                # a first solve of the model: nothing compiled yet; it starts the compilation (the
                # first round's fills the cache of the other runs, the later ones a cache of their own)
                fresh = cache if round_ == 0 else Path(tmp) / f"first-{name}-{round_}"
                firsts.append(summary(*solve(shipped, cache=fresh)))
                wait_for_compilation(fresh)
                if fresh != cache:
                    shutil.rmtree(fresh, ignore_errors=True)
                for kind, path in files.items():
                    runs[kind].append(summary(*solve(path, VARIANTS[kind][1])))
                wait_for_compilation(cache)  # the unregularized NLP's own node functions
            results[name] = {
                kind: {
                    **rs[-1],
                    "seconds": statistics.median(r["seconds"] for r in rs),
                    "build_time_s": statistics.median(r["build_time_s"] or 0.0 for r in rs),
                    "ipopt_time_s": statistics.median(r["ipopt_time_s"] or 0.0 for r in rs),
                }
                for kind, rs in runs.items()
            }
            results[name]["first run"] = {
                **firsts[-1],
                "seconds": statistics.median(r["seconds"] for r in firsts),
                "build_time_s": statistics.median(r["build_time_s"] or 0.0 for r in firsts),
                "ipopt_time_s": statistics.median(r["ipopt_time_s"] or 0.0 for r in firsts),
            }
    print(
        f"\n{'scenario':<22} {'run':<16} {'time':>8} {'ratio':>6} {'build':>7} {'IPOPT':>7} {'iter':>5} {'ok':>3} "
        f"{'objective':>13} {'penalty':>9} {'rate viol.':>10}"
    )
    for name, r in results.items():
        base = r["expanded"]["seconds"]
        for kind, s in r.items():
            print(f"{name:<22} {kind:<16} {s['seconds']:>7.2f}s {s['seconds'] / base:>6.2f} {s['build_time_s']:>6.2f}s "
                  f"{s['ipopt_time_s']:>6.2f}s {s['iterations']:>5} {'yes' if s['success'] else 'NO':>3} "
                  f"{s['objective']:>13.8g} {s['regularization']:>9.2e} {s['worst_rate_violation']:>10.2e}")  # fmt: skip
    print(
        "ratio: time over the baseline's (expanded: the whole NLP expanded to one SX graph, the NLP's"
        " derivatives before node derivatives); shipped: node derivatives, compiled, from the cache;"
        " virtual machine: node derivatives on CasADi's VM; first run: shipped, with nothing"
        " compiled yet (it starts the compilation)"
    )
    print(
        "\ncontrol smoothness (chattering ratio, 1 = smooth; largest node-to-node jump), shipped vs unregularized"
    )
    for name, r in results.items():
        a, b = r["shipped"], r["unregularized"]
        parts = []
        for n in a["chattering_ratio"]:
            unit = a["units"][n]
            scale, shown = (180 / math.pi, "deg") if unit == "rad" else (1.0, unit)
            parts.append(
                f"{n} {a['chattering_ratio'][n]:.2f}/{b['chattering_ratio'][n]:.2f} "
                f"({a['largest_jump'][n] * scale:.3g}/{b['largest_jump'][n] * scale:.3g} {shown})"
            )
        print(f"  {name}: " + ", ".join(parts))
    for name, aim in AIMS_S.items():
        if name in results:
            for kind in ("shipped", "first run"):
                t = results[name][kind]["seconds"]
                print(
                    f"{name}, {kind}: {t:.2f} s whole process (aim <= {aim:g} s: {'met' if t <= aim else 'missed'})"
                )
    worst = max(r["shipped"]["worst_rate_violation"] for r in results.values())
    print(f"worst rate-limit violation on the dense grid: {worst:.2e} of the limit (aim <= {AIM_RATE:g}: "
          f"{'met' if worst <= AIM_RATE else 'missed'})")  # fmt: skip
    out = ROOT / "benchmarks" / "results" / "flyable.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=1))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
