"""FMU export, checked and timed: for each model and FMI version, the FMPy validation result, the
largest deviation of FMPy's simulation from ``ocp.simulate`` (Model Exchange under FMPy's CVODE
against CVODES, both at rtol 1e-12, over 2 s from the trim with a 0.01 rad step on the first surface; Co-Simulation against ``ocp.simulate``'s RK4 with the same
step), and the time of a 10 s Co-Simulation run in FMPy against ``ocp.simulate(method="rk4")``
(interleaved, medians). Needs fmpy (``pip install ".[fmu]"``).

    python benchmarks/bench_fmu.py [--rounds 5] [--json benchmarks/results/fmu.json]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import interleaved_medians, print_table, write_record

import ocp
from ocp.core.registry import load_model

MODELS = ("beaver", "f16", "linear_aero")


def deviation(model, got, expected) -> float:
    worst = 0.0
    for v in model.states.variables:
        a, b = np.asarray(got[v.name]), np.asarray(expected[v.name])
        worst = max(worst, float(np.max(np.abs(a - b) / np.maximum(np.abs(b), v.nominal))))
    return worst


def main() -> None:
    import fmpy
    from fmpy.validation import validate_fmu

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--json", default="benchmarks/results/fmu.json")
    args = ap.parse_args()
    checks, rows = [], []
    folder = Path(tempfile.mkdtemp(prefix="bench-fmu-"))
    for name in MODELS:
        model = load_model(name)
        for version in (2, 3):
            result = ocp.export_fmu(model, folder / f"{name}{version}.fmu", fmi_version=version, trim=True)
            path = str(result.path)
            x0, u0, p0 = result.start["state"], result.start["controls"], result.start["parameters"]
            u = dict(u0)
            first = "elevator" if "elevator" in u else model.controls.names[0]
            u[first] += 0.01
            start = {first: u[first]}
            me = fmpy.simulate_fmu(
                path, fmi_type="ModelExchange", stop_time=2.0, relative_tolerance=1e-12,
                output_interval=0.1, start_values=start, output=model.states.names,
            )  # fmt: skip
            ref = ocp.simulate(
                model, 2.0, state=x0, controls=u, parameters=p0, dt=0.1, rtol=1e-12, atol=1e-12
            )
            cs = fmpy.simulate_fmu(
                path, fmi_type="CoSimulation", stop_time=2.0, output_interval=0.1, start_values=start,
                output=model.states.names,
            )  # fmt: skip
            rk4 = ocp.simulate(model, 2.0, state=x0, controls=u, parameters=p0, dt=result.dt, method="rk4")
            every = round(0.1 / result.dt)
            checks.append(
                {
                    "model": name,
                    "fmi_version": version,
                    "validation_problems": validate_fmu(path),
                    "model_exchange_max_relative_deviation": deviation(model, me, ref.states),
                    "co_simulation_max_relative_deviation": deviation(
                        model, cs, {n: v[::every] for n, v in rk4.states.items()}
                    ),
                    "export_s": result.wall_time_s,
                }
            )
            if version == 2:
                cases = {
                    f"{name}: FMPy co-simulation, 10 s": (
                        lambda p=path: fmpy.simulate_fmu(
                            p, fmi_type="CoSimulation", stop_time=10.0, output_interval=0.1
                        ),
                        1,
                        "from the trim: 1000 RK4 steps in C, FMPy's master loop",
                    ),
                    f"{name}: ocp.simulate rk4, 10 s": (
                        lambda m=model, x=x0, uu=u0, p=p0: ocp.simulate(
                            m, 10.0, state=x, controls=uu, parameters=p, method="rk4"
                        ),
                        1,
                        "CasADi RK4, same steps",
                    ),
                }
                times = interleaved_medians(cases, args.rounds)
                rows += [(case, times[case], note) for case, (_, _, note) in cases.items()]
    print(
        f"\n{'model':<12} {'FMI':>4} {'validation':>12} {'ME vs simulate':>16} {'CS vs RK4':>12} {'export':>8}"
    )
    for c in checks:
        problems = "ok" if not c["validation_problems"] else f"{len(c['validation_problems'])} problems"
        print(
            f"{c['model']:<12} {c['fmi_version']:>4} {problems:>12} "
            f"{c['model_exchange_max_relative_deviation']:>16.2g} {c['co_simulation_max_relative_deviation']:>12.2g} "
            f"{c['export_s']:>7.1f}s"
        )
    baseline = rows[1][0]
    print_table("FMU co-simulation against ocp.simulate (interleaved medians)", rows, baseline)
    write_record(args.json, "fmu", args.rounds, rows, baseline, checks=checks)


if __name__ == "__main__":
    main()
