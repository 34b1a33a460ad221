"""The workbench on JSBSim's own aircraft against JSBSim, interleaved in one run: the full trim
(``ocp.trim`` of the imported ``jsbsim:NAME`` against JSBSim's ``do_trim(1)`` on the same file and
condition) and trim plus linearization (``ocp.linearize`` against ``FGLinearization``), per aircraft,
medians over the rounds, ratios to JSBSim's trim of that aircraft.

Run: ``python benchmarks/bench_jsbsim.py [--rounds N] [--json FILE]`` (default
``benchmarks/results/jsbsim.json``; needs the ``jsbsim`` package). An aircraft the translator cannot
import is listed with the reason and JSBSim's own times.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _timing import interleaved_medians, print_table, write_record

import ocp
from ocp.core.errors import ModelError
from ocp.jsbsim import reference
from ocp.jsbsim.reference import quiet_jsbsim_output

FT, KT = 0.3048, 1852.0 / 3600.0
#: aircraft, cruise speed (kt) and altitude (ft): those of checks.md for the c172x and the 737
AIRCRAFT = (("c172x", 100.0, 5000.0), ("737", 280.0, 20000.0), ("f16", 300.0, 10000.0))


def jsbsim_cases(jsbsim, name: str, speed_kt: float, altitude_ft: float) -> dict:
    fdm = reference.level_cruise(jsbsim.get_default_root_dir(), name, speed_kt, altitude_ft)

    def trim():
        with quiet_jsbsim_output():
            fdm.run_ic()
            fdm.do_trim(1)

    def trim_and_linearize():
        trim()
        with quiet_jsbsim_output():
            jsbsim.FGLinearization(fdm)

    note = f"{speed_kt:.0f} kt, {altitude_ft:.0f} ft"
    return {
        f"JSBSim {name}: do_trim(1)": (trim, 1, note),
        f"JSBSim {name}: do_trim + FGLinearization": (trim_and_linearize, 1, note),
    }


def our_cases(name: str, speed_kt: float, altitude_ft: float) -> tuple[dict, str]:
    try:
        model = ocp.load_model(f"jsbsim:{name}")
    except ModelError as exc:
        return {}, str(exc).splitlines()[0]
    speed, altitude = speed_kt * KT, altitude_ft * FT
    fix = {"gear": 1.0} if "gear" in model.control_names else {}

    def trim():
        return ocp.trim(model, speed=speed, altitude=altitude, sideslip=0.0, fix=fix)

    def trim_and_linearize():
        ocp.linearize(model, trim())

    note = f"{trim().method}; jsbsim:{name}"
    return {
        f"ocp {name}: trim": (trim, 1, note),
        f"ocp {name}: trim + linearize": (trim_and_linearize, 1, note),
    }, ""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--json", default=str(Path(__file__).parent / "results" / "jsbsim.json"))
    args = parser.parse_args()
    try:
        import jsbsim
    except ImportError:
        sys.exit("bench_jsbsim: needs the jsbsim package (pip install '.[jsbsim]')")
    tables, skipped, record = [], {}, {}
    for name, speed_kt, altitude_ft in AIRCRAFT:
        ours, reason = our_cases(name, speed_kt, altitude_ft)
        theirs = jsbsim_cases(jsbsim, name, speed_kt, altitude_ft)
        if reason:
            skipped[name] = reason
        cases = {**ours, **theirs}
        for fn, _, _ in cases.values():
            fn()  # load, build the trim's functions
        medians = interleaved_medians(cases, args.rounds)
        same_work = {f"ocp {name}: trim": f"JSBSim {name}: do_trim(1)",
                     f"ocp {name}: trim + linearize": f"JSBSim {name}: do_trim + FGLinearization"}  # fmt: skip
        rows = []
        for n in cases:
            note = cases[n][2]
            if n in same_work:
                note += f"; {medians[n] / medians[same_work[n]]:.3g} of JSBSim's same work"
            rows.append((n, medians[n], note))
        baseline = f"JSBSim {name}: do_trim(1)"
        print_table(f"{name}: median of {args.rounds} interleaved rounds", rows, baseline=baseline)
        if reason:
            print(f"(jsbsim:{name} does not import: {reason})")
        tables.append((rows, baseline))
        base = medians[baseline]
        record[name] = {n: {"seconds": s, "ratio": s / base, "note": note} for n, s, note in rows}
    all_rows = [row for rows, _ in tables for row in rows]
    write_record(args.json, "jsbsim", args.rounds, all_rows, tables[0][1], per_aircraft=record,
                 not_imported=skipped)  # fmt: skip


if __name__ == "__main__":
    main()
