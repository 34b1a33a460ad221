"""Sweep timings: a 10,000-point F-16 envelope sweep (speed x altitude x climb angle), serially in
every round (each followed by a batch of JSBSim trims of its F-16, for the ratio to JSBSim trims of
the same count) and once on a process pool, and, interleaved in rounds on a 1,000-point slice of
the same grid, the cost per point of the sweep (batched Newton), of single ``ocp.trim`` calls
(Newton), and of the IPOPT NLP path; medians over the rounds, ratios to the IPOPT path measured in
the same run.

Run: ``python benchmarks/bench_sweep.py [--rounds N] [--points N] [--json FILE]`` (default
``benchmarks/results/sweep.json``).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _timing import interleaved_medians, print_table, write_record

# the compiled trim (ocp.steady.compiled_trim) is built at the first trim and cached, as after a
# first large sweep: the timings are those of a session that has it
os.environ.setdefault("OCP_COMPILED_TRIM", "1")

import ocp

JSBSIM_BATCH = 200  # JSBSim trims timed after each round's serial sweep


def grid(points: int) -> dict:
    n = round(points ** (1 / 3))
    return {
        "speed": list(np.linspace(120.0, 260.0, n)),
        "altitude": list(np.linspace(0.0, 12000.0, n)),
        "climb_angle": list(np.radians(np.linspace(-5.0, 15.0, points // (n * n)))),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--points", type=int, default=10_000)
    parser.add_argument("--json", default=str(Path(__file__).parent / "results" / "sweep.json"))
    args = parser.parse_args()
    f16 = ocp.load_model("f16")
    big = grid(args.points)
    total = int(np.prod([len(v) for v in big.values()]))
    small = {
        "speed": big["speed"][::2],
        "altitude": big["altitude"][::2],
        "climb_angle": big["climb_angle"][::2],
    }
    combos = [(v, h, g) for v in small["speed"] for h in small["altitude"] for g in small["climb_angle"]]
    n_small = len(combos)
    ipopt_sample = combos[:: max(1, n_small // 150)]

    def singles(method):
        for v, h, g in combos if method == "auto" else ipopt_sample:
            with contextlib.suppress(ocp.TrimError):
                ocp.trim(f16, v, altitude=h, climb_angle=g, method=method)

    cases = {
        f"sweep, per point ({n_small} points)": (lambda: ocp.sweep(f16, small), n_small, "batched Newton"),
        "ocp.trim one by one, per point": (lambda: singles("auto"), n_small, "Newton, single calls"),
        "IPOPT NLP one by one, per point": (lambda: singles("ipopt"), len(ipopt_sample), "method='ipopt'"),
    }
    from bench_trim import jsbsim_cases

    jsbsim = {k: v for k, v in jsbsim_cases().items() if "f16" in k}
    cases.update(jsbsim)
    ocp.sweep(f16, {"speed": small["speed"][:3]})  # build what the sweep needs
    medians = interleaved_medians(cases, args.rounds)
    # the whole serial sweep in every round, each followed by a batch of JSBSim trims, so that the
    # two are measured under the same machine load; medians over the rounds
    serial_times, jsbsim_times = [], []
    jsbsim_trim = cases[next(iter(jsbsim))][0] if jsbsim else None
    for _ in range(args.rounds):
        start = time.perf_counter()
        serial = ocp.sweep(f16, big)
        serial_times.append(time.perf_counter() - start)
        if jsbsim_trim is not None:
            start = time.perf_counter()
            for _ in range(JSBSIM_BATCH):
                jsbsim_trim()
            jsbsim_times.append((time.perf_counter() - start) / JSBSIM_BATCH)
    serial_s = float(np.median(serial_times))
    with ProcessPoolExecutor(2) as pool:
        start = time.perf_counter()
        parallel = ocp.sweep(f16, big, executor=pool)
        parallel_s = time.perf_counter() - start
    same = all(
        (a.success == b.success) and (not a.success or abs(a.state["alpha"] - b.state["alpha"]) <= 1e-8)
        for a, b in zip(serial.points, parallel.points, strict=True)
    )
    baseline = "IPOPT NLP one by one, per point"
    rows = [(name, medians[name], cases[name][2]) for name in cases]
    rows.append((f"{total}-point sweep, serial (whole)", serial_s,
                 f"{serial.succeeded} trimmed; median of {args.rounds}"))  # fmt: skip
    rows.append((f"{total}-point sweep, 2 processes (whole)", parallel_s, f"same answers: {same}"))
    extra = {}
    if jsbsim:
        per_trim = float(np.median(jsbsim_times))
        rows.append((f"JSBSim f16 full trims x {total} (per-trim median x count)", per_trim * total,
                     f"{JSBSIM_BATCH} trims after each serial sweep"))  # fmt: skip
        extra["ratio_serial_sweep_to_jsbsim_trims"] = serial_s / (per_trim * total)
    print_table(f"Sweeps, median of {args.rounds} interleaved rounds", rows, baseline=baseline)
    if extra:
        print(
            f"{total}-point serial sweep / JSBSim trims of the same count: {extra['ratio_serial_sweep_to_jsbsim_trims']:.3f}"
        )
    write_record(
        args.json,
        "sweep",
        args.rounds,
        rows,
        baseline,
        grid_points=total,
        trimmed=serial.succeeded,
        parallel_same_answers=same,
        **extra,
    )


if __name__ == "__main__":
    main()
