"""Generated C per call, interleaved in one run: the example program's C loop (``--bench``) for
the dynamics, Jacobian, outputs, RK4 step and trim solver, beside the same program built from the
model's own SX Functions (the tables as hinge sums: the baseline), CasADi's virtual machine (``map``,
per point), the Python trim (``ocp.trim``, compiled path), and JSBSim's time step of its F-16 when the
``jsbsim`` package is installed. Each round runs every program and case once, in turn; medians.

Run: ``python benchmarks/bench_codegen.py [--rounds N] [--json FILE]`` (default
``benchmarks/results/codegen.json``; needs a C compiler, ``$CC`` or ``cc``, and make).
Aims: F-16 dynamics at most 300 ns per call, its RK4 step at most 1.5 us, and the generated trim
at most 0.01 of the Python trim.
"""

from __future__ import annotations

import argparse
import csv
import io
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _timing import median_time, print_table, write_record

os.environ.setdefault("OCP_COMPILED_TRIM", "1")  # the Python trim as a session that has it

import ocp
from ocp.ccode.functions import build_functions, write_sources
from ocp.ccode.generate import codegen, find_compiler

BATCH = 10_000
C_CALLS = 100_000
DT = 0.01
# operating points of the example programs (SI); timing hardly depends on them
POINTS = {
    "beaver": (
        {"V": 45.0, "alpha": 0.1292, "beta": -0.0663, "theta": 0.1095, "h": 609.6},
        {"elevator": -0.0248, "aileron": 0.0388, "rudder": -0.0478},
    ),
    "f16": ({"V": 153.0, "alpha": 0.036, "theta": 0.036, "h": 0.0}, {"throttle": 0.14, "elevator": -0.03}),
}
AIMS_NS = {("f16", "dynamics"): 300.0, ("f16", "rk4_step"): 1500.0}
TRIM_AIM = 0.01  # generated trim / Python trim
PYTHON_CALLS = 50  # Python trims per round (at speeds 1e-4 apart), after as many untimed
ROLES = ("dynamics", "jacobian", "outputs", "rk4_step", "trim")


def build_programs(name: str, tmp: Path) -> dict[str, Path]:
    """The example program as generated (``shipped``) and rebuilt from the model's own Functions
    (``hinge``), each compiled with make."""
    model = ocp.load_model(name)
    state, controls = POINTS[name]
    programs = {}
    for variant in ("shipped", "hinge"):
        folder = tmp / f"{name}_{variant}"
        codegen(model, folder, example=True, state=state, controls=controls, dt=DT, trim=True)
        if variant == "hinge":
            c_name = name
            write_sources(folder, c_name, build_functions(model, c_name, trim=True, generated=False))
        subprocess.run(
            ["make", f"CC={' '.join(find_compiler())}"], cwd=folder, check=True, capture_output=True
        )
        programs[variant] = folder / f"{name}_sim"
    return programs


def run_program(program: Path) -> dict[str, float]:
    """Seconds per call of each generated function, from one ``--bench`` run."""
    out = subprocess.run([str(program), "--bench", str(C_CALLS)], check=True, capture_output=True, text=True)
    rows = csv.DictReader(io.StringIO(out.stdout))
    name = program.name.removesuffix("_sim")
    return {row["function"].removeprefix(f"{name}_"): float(row["ns_per_call"]) * 1e-9 for row in rows}


def python_trim(name: str):
    model = ocp.load_model(name)
    state, _ = POINTS[name]
    speed, altitude = state["V"], state["h"]
    ocp.trim(model, speed, altitude=altitude)  # the compiled trim built or loaded

    def run():
        for k in range(PYTHON_CALLS):
            ocp.trim(model, speed * (1 + 1e-4 * k), altitude=altitude)

    return run


def casadi_per_point(name: str) -> dict[str, float]:
    model = ocp.load_model(name)
    state, controls = POINTS[name]
    x, u, p = model.state_array(state), model.control_array(controls), model.parameter_array()
    functions = build_functions(model, name, generated=False)
    X, U, P = (np.repeat(v.reshape(-1, 1), BATCH, axis=1) for v in (x, u, p))
    H = np.full((1, BATCH), DT)
    out = {}
    for role in ("dynamics", "jacobian", "rk4_step"):
        mapped = functions[role].map(BATCH)
        args = (X, U, P, H) if role == "rk4_step" else (X, U, P)
        out[role] = median_time(lambda f=mapped, a=args: f(*a), repeat=3) / BATCH
    return out


def jsbsim_step() -> float | None:
    """Seconds per ``FGFDMExec.run()`` of JSBSim's F-16 (one time step, all its systems), or None."""
    try:
        import jsbsim
    except ImportError:
        return None
    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    if not fdm.load_model("f16"):
        return None
    fdm["ic/h-sl-ft"] = 10000.0
    fdm["ic/vc-kts"] = 300.0
    fdm.run_ic()
    fdm["propulsion/engine/set-running"] = 1
    return median_time(fdm.run, repeat=5, number=2000)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--json", default=str(Path(__file__).parent / "results" / "codegen.json"))
    args = parser.parse_args()
    if shutil.which("make") is None:
        sys.exit("bench_codegen: needs make (apt-get install make)")
    find_compiler()
    rows, summary, extra = [], [], {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in ("beaver", "f16"):
            programs = build_programs(name, Path(tmp))
            trim_run = python_trim(name)
            samples: dict[str, list[float]] = {}
            for _ in range(args.rounds):  # interleaved: both programs and the Python trim per round
                for variant, program in programs.items():
                    for role, seconds in run_program(program).items():
                        samples.setdefault(f"{variant} {role}", []).append(seconds)
                trim_run()  # untimed: after the C programs, Python's own code and data back in cache
                start = time.perf_counter()
                trim_run()
                samples.setdefault("python trim", []).append((time.perf_counter() - start) / PYTHON_CALLS)
            med = {k: float(np.median(v)) for k, v in samples.items()}
            vm = casadi_per_point(name)
            table = []
            for role in ROLES:
                shipped, hinge = med[f"shipped {role}"], med[f"hinge {role}"]
                table.append((f"{name} {role}: generated C", shipped, f"{name}_sim --bench {C_CALLS}"))
                table.append((f"{name} {role}: C, SX hinge tables", hinge, "baseline"))
                if role in vm:
                    table.append((f"{name} {role}: CasADi VM, map per point", vm[role], f"map({BATCH})"))
            table.append((f"{name} trim: Python ocp.trim", med["python trim"], "compiled path, Newton"))
            print_table(f"{name}: time per call ({args.rounds} rounds, medians)", table, baseline=table[1][0])
            rows += table
            for role in ROLES:
                aim = AIMS_NS.get((name, role))
                if aim is not None:
                    ns = med[f"shipped {role}"] * 1e9
                    summary.append(f"{name} {role}: {ns:.0f} ns per call in C (aim <= {aim:.0f} ns: "
                                   f"{'met' if ns <= aim else 'NOT met'})")  # fmt: skip
            ratio = med["shipped trim"] / med["python trim"]
            extra[f"{name}_trim_ratio_to_python"] = ratio
            summary.append(f"{name} generated trim: {ratio:.4f} of the Python trim (aim <= {TRIM_AIM}: "
                           f"{'met' if ratio <= TRIM_AIM else 'NOT met'})")  # fmt: skip
    step = jsbsim_step()
    if step is not None:
        rows.append(("JSBSim f16: one step, fdm.run()", step, "called from Python"))
        summary.append(f"JSBSim F-16 time step {step * 1e6:.1f} us against the generated RK4 step")
    print()
    for line in summary:
        print(line)
    print(f"(CC={os.environ.get('CC', 'cc')}, -O3)")
    write_record(args.json, "codegen", args.rounds, rows, rows[1][0], summary=summary, **extra)


if __name__ == "__main__":
    main()
