"""Trim timings, interleaved in one run: each round times every case once, in turn, so machine load
affects all alike; the table gives medians over the rounds and ratios to a baseline measured in the
same run. Cases: the F-16 and Beaver level trims and an F-16 coordinated turn by the default path
(Newton where the trim is square) and forced through the IPOPT NLP; a sweep's cost per point; and,
when the optional ``jsbsim`` package is installed, JSBSim's own full trim (``do_trim(1)``) of its
shipped F-16 and c172x at comparable conditions: the baseline then, each row's note giving its
ratio to JSBSim's trim of the comparable aircraft (F-16 rows to the F-16, Beaver rows to the c172x).

Run: ``python benchmarks/bench_trim.py [--rounds N] [--calls N] [--warmup N] [--json FILE]``
(default ``benchmarks/results/trim.json``). A "cold" trim starts from the physics guess; the solver
of a condition kind is built once per model and reused, as in a session. Each case and round makes
``--warmup`` untimed calls (default 1) before its ``--calls`` timed ones, every case alike: the first
call after the previous case's work (JSBSim's 8 ms trim above all) finds the CPU caches cold and takes
several times longer; ``--warmup 0`` times that too.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _timing import interleaved_medians, print_table, write_record

# the compiled trim (ocp.steady.compiled_trim) is built at the first trim and cached, as after a
# first large sweep: the timings are those of a session that has it
os.environ.setdefault("OCP_COMPILED_TRIM", "1")

import ocp

FT = 0.3048
SWEEP_POINT, COLD_TRIM = "f16 sweep, per point", "f16 level trim (newton)"


def python_path(fn):
    """``fn`` with the compiled trim switched off: the Python Newton path."""

    def run():
        os.environ["OCP_COMPILED_TRIM"] = "0"
        try:
            fn()
        finally:
            os.environ["OCP_COMPILED_TRIM"] = "1"

    return run


def our_cases() -> dict:
    beaver, f16 = ocp.load_model("beaver"), ocp.load_model("f16")
    turn = math.radians(10.0)
    speeds = np.linspace(130.0, 250.0, 41)
    sweep_f16 = (lambda: ocp.sweep(f16, {"speed": speeds}, altitude=3000.0), len(speeds))
    return {
        "f16 level trim (newton)": (lambda: ocp.trim(f16, 502 * FT), 1, "502 ft/s, sea level"),
        "f16 level trim (newton, python path)": (
            python_path(lambda: ocp.trim(f16, 502 * FT)),
            1,
            "not compiled",
        ),
        "f16 level trim (ipopt)": (lambda: ocp.trim(f16, 502 * FT, method="ipopt"), 1, "the NLP path"),
        "f16 coordinated turn (newton)": (lambda: ocp.trim(f16, 502 * FT, turn_rate=turn), 1, "10 deg/s"),
        "f16 coordinated turn (ipopt)": (
            lambda: ocp.trim(f16, 502 * FT, turn_rate=turn, method="ipopt"),
            1,
            "",
        ),
        "beaver level trim (newton)": (lambda: ocp.trim(beaver, 45.0, altitude=609.6), 1, "45 m/s, 2000 ft"),
        "beaver level trim (newton, python path)": (
            python_path(lambda: ocp.trim(beaver, 45.0, altitude=609.6)),
            1,
            "not compiled",
        ),
        "beaver level trim (ipopt)": (lambda: ocp.trim(beaver, 45.0, altitude=609.6, method="ipopt"), 1, ""),
        SWEEP_POINT: (*sweep_f16, "41 speeds, 3000 m, each from the physics guess"),
    }


def jsbsim_cases() -> dict:
    try:
        import jsbsim
    except ImportError:
        print("(jsbsim not installed: pip install jsbsim to compare with JSBSim's trim)")
        return {}
    from ocp.jsbsim.reference import level_cruise, quiet_jsbsim_output

    cases = {}
    for aircraft, speed_kt, alt_ft in (("f16", 502 / 1.68781, 1000.0), ("c172x", 100.0, 2000.0)):
        fdm = level_cruise(jsbsim.get_default_root_dir(), aircraft, speed_kt, alt_ft)

        def trim_once(fdm=fdm):
            with quiet_jsbsim_output():
                fdm.run_ic()
                fdm.do_trim(1)  # JSBSim's full trim (tFull)

        cases[f"JSBSim {aircraft} full trim"] = (trim_once, 1, f"{speed_kt:.0f} kt, {alt_ft:.0f} ft")
    return cases


#: the JSBSim trim each of our rows is compared with (its note gives the ratio)
COMPARABLE = {"f16": "JSBSim f16 full trim", "beaver": "JSBSim c172x full trim"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=21)
    parser.add_argument("--calls", type=int, default=5, help="back-to-back calls per case and round")
    parser.add_argument(
        "--warmup", type=int, default=1, help="untimed calls per case and round before the timed ones"
    )
    parser.add_argument("--json", default=str(Path(__file__).parent / "results" / "trim.json"))
    args = parser.parse_args()
    cases = {**our_cases(), **jsbsim_cases()}
    for fn, _, _ in cases.values():
        fn()  # build solvers, load models
    medians = interleaved_medians(cases, args.rounds, args.calls, args.warmup)
    baseline = "JSBSim f16 full trim" if "JSBSim f16 full trim" in medians else "f16 level trim (ipopt)"
    rows = []
    for name in cases:
        note = cases[name][2]
        other = COMPARABLE.get(name.split()[0])
        if other in medians:
            note = f"{note}; {medians[name] / medians[other]:.3g} of {other}".lstrip("; ")
        if name == SWEEP_POINT:  # the measure: a sweep point against the cold trim
            note = f"{note}; {medians[name] / medians[COLD_TRIM]:.3g} of {COLD_TRIM}"
        rows.append((name, medians[name], note))
    print_table(
        f"Trim, median of {args.rounds} interleaved rounds of {args.calls} calls each"
        f" (after {args.warmup} untimed)",
        rows,
        baseline=baseline,
    )
    write_record(
        args.json, "trim", args.rounds, rows, baseline, calls_per_round=args.calls, warmup_calls=args.warmup
    )


if __name__ == "__main__":
    main()
