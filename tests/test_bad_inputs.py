"""The bad-input corpus: bad input loses nothing and never shows a traceback.

Every case runs the ``ocp`` command in a subprocess (``python -m ocp``, in a fresh folder) or calls
the Python API, and checks:

* the exit status (2 bad input, 1 a computation that failed, 130 an interrupt);
* one line on stderr that names what was wrong and what is allowed (the case's ``message`` parts),
  never longer than a few hundred characters however long the input;
* no ``Traceback`` anywhere, and no hang (each subprocess has a generous timeout);
* no empty, half-written or temporary file left behind, and nothing written outside the folder the
  command runs in;
* with ``--json``: stdout is empty or strict JSON (``NaN``/``Infinity`` refused by the parser).

Almost every case fails in the argument checks, before a model is solved; the subprocesses of the
command-line cases run a few at a time.
"""

from __future__ import annotations

import concurrent.futures
import csv
import errno
import io
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import ocp
import ocp.cli
from ocp.core.errors import CodegenError, InputError, OcpError, ScenarioError, UnknownNameError

TIMEOUT_S = 120  # a hang fails the case; no case comes near it
LONG = "x" * 100_000  # a pasted file where a name or a number belongs (argv takes at most 128 kB)
HUGE = "x" * 200_000  # the same in a scenario file
MESSAGE_LIMIT = 600  # characters: an error never echoes a long input


def _strict(constant: str):
    raise ValueError(f"not JSON: {constant}")


def parse_json(text: str):
    return json.loads(text, parse_constant=_strict)


# --------------------------------------------------------------------------------------------------
# scenario files used by the cases

TRIM = '[[task]]\nkind = "trim"\nmodel = "beaver"\n'
SWEEP = '[[task]]\nkind = "sweep"\nmodel = "beaver"\n'
SIMULATE = '[[task]]\nkind = "simulate"\nmodel = "beaver"\n'
LINEARIZE = '[[task]]\nkind = "linearize"\nmodel = "beaver"\n'


def solve_file(task: str = "", phase: str = "", objective: str = 'objective = "time"') -> str:
    """A small solve task (Bryson's climb) with extra keys in the task and in its phase."""
    return f"""[[task]]
kind = "solve"
name = "climb"
model = "f4_climb"
{objective}
{task}
[[task.phases]]
name = "climb"
duration = [50, 400]
initial = {{ range = 0, h = 100, V = 136, gamma = 0, mass = 19030 }}
final = {{ h = 20000, mach = 1.0, gamma = 0 }}
{phase}
"""


@dataclass(frozen=True)
class Cli:
    """One command-line case: ``ocp ARGS`` in a fresh folder holding ``files``."""

    id: str
    args: tuple[str, ...]
    status: int
    message: tuple[str, ...] = ()  # parts of the one stderr line (empty: stderr may be empty)
    files: dict = field(default_factory=dict)  # name -> text or bytes, written first
    absent: tuple[str, ...] = ()  # files that must not exist afterwards
    needs: str | None = None  # an optional module the case needs ("dask")

    def __str__(self) -> str:
        return self.id


def cli(id_: str, args: str | list, status: int, *message: str, **kw) -> Cli:
    return Cli(id_, tuple(args.split() if isinstance(args, str) else args), status, message, **kw)


# fmt: off
CLI_CASES = [
    # --- the command and its arguments ---------------------------------------------------------
    cli("unknown-command", "fly beaver", 2, "invalid choice: 'fly'", "choose from"),
    cli("unknown-flag", "models --bogus", 2, "unrecognized arguments: --bogus"),
    cli("long-unknown-flag", ["models", "--" + LONG], 2, "unrecognized arguments"),
    # --- models and names --------------------------------------------------------------------------
    cli("unknown-model", "simulate cessna --duration 1", 2, "unknown model 'cessna'", "allowed: beaver"),
    cli("long-model-name", ["trim", LONG], 2, "unknown model 'xxx", "allowed: beaver"),
    cli("model-option-unknown", "trim beaver:b747", 2, "takes no ':b747' in its name"),
    # --- simulate ------------------------------------------------------------------------------------
    cli("sim-duration-1e7", "simulate beaver --duration 1e7", 2, "--duration 1e+07 s", "at most 1,000,000"),
    cli("sim-duration-1e308", "simulate beaver --duration 1e308", 2, "--duration", "MAX_TIME_SAMPLES"),
    cli("sim-dt-tiny", "simulate beaver --duration 1 --dt 1e-300", 2, "--dt 1e-300", "at most 1,000,000"),
    cli("sim-dt-longer-than-duration", "simulate beaver --duration 1 --dt 2", 2, "--dt 2 s is longer than --duration 1 s"),
    cli("sim-dt-zero", "simulate beaver --duration 1 --dt 0", 2, "--dt must be a positive number"),
    cli("sim-dt-negative", "simulate beaver --duration 1 --dt -0.1", 2, "--dt must be a positive number"),
    cli("sim-duration-zero", "simulate beaver --duration 0", 2, "--duration must be a positive number"),
    cli("sim-duration-negative", "simulate beaver --duration -3", 2, "--duration must be a positive"),
    cli("sim-duration-nan", "simulate beaver --duration nan", 2, "--duration", "not a finite number"),
    cli("sim-duration-inf", "simulate beaver --duration inf", 2, "--duration", "not a finite number"),
    cli("sim-duration-minus-inf", "simulate beaver --duration -inf", 2, "--duration: '-inf' is not a finite number"),
    cli("trim-speed-minus-inf", "trim f16 --speed -INF", 2, "--speed: '-INF' is not a finite number"),
    cli("sim-duration-unit", "simulate beaver --duration 5parsec", 2, "unknown unit 'parsec'", "known units"),
    cli("sim-duration-wrong-dim", "simulate beaver --duration 5m", 2, "unit 'm' is a length", "its unit is s"),
    cli("sim-altitude-high", "simulate beaver --duration 1 --state h=1e7", 2, "altitude h 1e+07 m", "-5000 m to 84852 m"),
    cli("sim-equations-not-finite", "simulate f16 --duration 1 --state V=150 h=84000", 2, "equations of f16 are not finite at the initial state", "V_dot = nan"),
    cli("sim-altitude-low", "simulate beaver --duration 1 --state h=-1e4", 2, "outside the atmosphere", "-5000 m"),
    cli("sim-state-overflow", "simulate beaver --duration 1 --state V=1e309", 2, "--state V", "not a finite number"),
    cli("sim-state-unit-overflow", "simulate beaver --duration 1 --state h=1e308km", 2, "not a finite number in m"),
    cli("sim-unknown-state", "simulate beaver --duration 1 --state speed=3", 2, "unknown state 'speed'", "allowed: V"),
    cli("sim-state-no-value", "simulate beaver --duration 1 --state V", 2, "--state expects NAME=VALUE"),
    cli("sim-control-text", "simulate beaver --duration 1 --control elevator=abc", 2, "'abc' is not a number"),
    cli("sim-state-outside", "simulate beaver --duration 1 --state V=-5", 2, "initial state V = -5 m/s is outside its limits [0.001, inf] m/s"),
    cli("sim-control-past-travel", "simulate beaver --duration 1 --control elevator=90deg", 2, "control elevator", "(90 deg) is outside its limits", "[-20, 20] deg"),
    cli("sim-unknown-control", "simulate beaver --duration 1 --control throttle=1", 2, "unknown control 'throttle'", "allowed"),
    cli("sim-mass-tiny", "simulate beaver --duration 1 --set mass=1e-300", 2, "parameter 'mass' = 1e-300 kg", "allowed ["),
    cli("sim-mass-zero", "simulate beaver --duration 1 --set mass=0", 2, "parameter 'mass' = 0 kg", "allowed ["),
    cli("sim-mass-negative", "simulate beaver --duration 1 --set mass=-5", 2, "parameter 'mass'", "out of range"),
    cli("sim-unknown-parameter", "simulate beaver --duration 1 --set weight=1", 2, "unknown parameter 'weight'", "allowed: mass"),
    cli("sim-method", "simulate beaver --duration 1 --method euler", 2, "invalid choice: 'euler'", "cvodes"),
    cli("sim-controls-csv-nan", "simulate beaver --duration 1 --controls c.csv", 2, "control CSV 'c.csv' line 2 elevator: 'nan' is not a finite number", files={"c.csv": "time,elevator [deg]\n0,nan\n"}),
    cli("sim-csv-full-device", "simulate beaver --duration 1 --csv /dev/full", 2, "cannot write CSV file '/dev/full'", "No space left"),
    cli("sim-csv-no-folder", "simulate beaver --duration 1 --csv no/such/x.csv", 2, "--csv 'no/such/x.csv'", "does not exist"),
    cli("sim-csv-is-folder", "simulate beaver --duration 1 --csv sub", 2, "--csv 'sub' is a folder", "give a file name", files={"sub/keep": "x"}),
    cli("sim-plot-format", "simulate beaver --duration 1 --plot out.csv", 2, "unknown image format '.csv'", ".png", absent=("out.csv",)),
    cli("sim-plot-no-folder", "simulate beaver --duration 1 --plot no/such/x.png", 2, "--plot", "does not exist"),
    cli("sim-long-state-name", ["simulate", "beaver", "--duration", "1", "--state", LONG + "=1"], 2, "unknown state 'xxx", "allowed: V"),
    cli("sim-long-state-value", ["simulate", "beaver", "--duration", "1", "--state", "V=" + LONG], 2, "--state V", "is not a number"),
    cli("sim-long-assignment", ["simulate", "beaver", "--duration", "1", "--state", LONG], 2, "--state expects NAME=VALUE"),
    cli("sim-json-bad", "simulate beaver --duration 1e7 --json", 2, "MAX_TIME_SAMPLES"),
    cli("sim-no-duration", "simulate beaver", 2, "--duration"),
    # --- trim ----------------------------------------------------------------------------------------
    cli("trim-altitude-1e7", "trim beaver --altitude 1e7 --json", 2, "altitude = 1e+07 m", "-5000 to 84852 m", "ISA 1976"),
    cli("trim-altitude-negative", "trim beaver --altitude -1e4", 2, "altitude = -10000 m", "-5000 to 84852 m"),
    cli("trim-altitude-unit-overflow", "trim beaver --altitude 1e308km", 2, "--altitude", "not a finite number in m"),
    cli("trim-speed-1e308", "trim beaver --speed 1e308 --json", 2, "speed = 1e+308 m/s", "0 to 10000 m/s"),
    cli("trim-speed-zero", "trim beaver --speed 0", 2, "speed = 0 m/s is outside", "(0 itself excluded)"),
    cli("trim-speed-negative", "trim beaver --speed -5", 2, "speed = -5 m/s", "0 to 10000 m/s"),
    cli("trim-speed-text", "trim beaver --speed fast", 2, "--speed: 'fast' is not a number"),
    cli("trim-speed-wrong-dim", "trim beaver --speed 45km", 2, "unit 'km' is a length", "its unit is m/s"),
    cli("trim-speed-long", ["trim", "beaver", "--speed", LONG], 2, "--speed", "is not a number"),
    cli("trim-mass-tiny", "trim beaver --set mass=1e-300", 2, "parameter 'mass' = 1e-300 kg", "allowed [0.00228"),
    cli("trim-mass-huge", "trim beaver --set mass=1e308 --json", 2, "parameter 'mass' = 1e+308 kg", "allowed ["),
    cli("trim-fix-huge", "trim beaver --fix elevator=1e308", 2, "fix elevator = 1e+308 rad", "outside its limits"),
    cli("trim-fix-past-travel", "trim beaver --fix elevator=40deg", 2, "fix elevator = 0.698132 rad (40 deg)", "[-0.349066, 0.349066] rad ([-20, 20] deg)"),
    cli("trim-fix-huge-no-limits", "trim beaver --fix elevator=1e308 --ignore-limits --json", 2, "fix elevator"),
    cli("trim-fix-unknown", "trim beaver --fix throttle=1", 2, "unknown control 'throttle'", "allowed: elevator"),
    cli("trim-fix-no-value", "trim beaver --fix elevator", 2, "--fix expects NAME=VALUE"),
    cli("trim-verify-1e7", "trim beaver --verify 1e7", 2, "--verify 1e+07 s", "at most 1,000,000"),
    cli("trim-verify-1e308", "trim beaver --verify 1e308 --json", 2, "--verify", "MAX_TIME_SAMPLES"),
    cli("trim-verify-zero", "trim beaver --verify 0", 2, "--verify must be a positive number"),
    cli("trim-turn-rate-huge", "trim beaver --turn-rate 1e308", 2, "turn_rate = 1e+308 rad/s", "-572.958 to 572.958 deg/s"),
    cli("trim-bank-100deg", "trim beaver --bank 100deg", 2, "bank = 1.74533 rad (100 deg)", "-90 to 90 deg"),
    cli("trim-load-factor-low", "trim beaver --load-factor 0.5", 2, "load_factor = 0.5", "1 to 100"),
    cli("trim-load-factor-huge", "trim beaver --load-factor 1e9", 2, "load_factor = 1e+09", "1 to 100"),
    cli("trim-climb-angle", "trim beaver --climb-angle 2", 2, "climb_angle = 2 rad (114.592 deg)", "-90 to 90 deg (the ends excluded)", "write 2deg"),
    cli("trim-sideslip", "trim beaver --sideslip 95deg", 2, "sideslip", "-90 to 90 deg"),
    cli("trim-heading", "trim beaver --heading 1e308", 2, "heading = 1e+308 rad", "-360 to 360 deg"),
    cli("trim-pull-up-huge", "trim beaver --pull-up-rate 1e308", 2, "pull_up_rate", "deg/s"),
    cli("trim-two-turns", "trim beaver --bank 30deg --turn-rate 0.1", 2, "give one of turn_rate, bank, load_factor"),
    cli("trim-roll-and-turn", "trim beaver --roll-rate 0.1 --turn-rate 0.1", 2, "steady roll cannot be combined"),
    cli("trim-roll-axis", "trim beaver --roll-axis diagonal", 2, "invalid choice: 'diagonal'", "stability"),
    cli("trim-point-mass", "trim f4_climb", 2, "model 'f4_climb'", "cannot be trimmed", "ocp solve"),
    cli("trim-point-mass-json", "trim f4_climb --speed 200 --json", 2, "cannot be trimmed"),
    cli("trim-start-overflow", "trim beaver --set Ixz=1e300 --json", 1),
    cli("trim-unreachable-json", "trim beaver --altitude 80000 --json", 1),
    # --- linearize -----------------------------------------------------------------------------------
    cli("lin-altitude", "linearize beaver --altitude 1e7", 2, "altitude = 1e+07 m", "ISA 1976"),
    cli("lin-speed-json", "linearize beaver --speed 1e308 --json", 2, "0 to 10000 m/s"),
    cli("lin-unknown-output", "linearize beaver --outputs bogus", 2, "unknown output 'bogus'", "allowed: "),
    cli("lin-class", "linearize beaver --class V", 2, "unknown aircraft class 'V'", "allowed: I"),
    cli("lin-category", "linearize beaver --category Z", 2, "unknown flight-phase category 'Z'", "allowed: A"),
    cli("lin-plot-file", "linearize beaver --plot afile", 2, "--plot 'afile' is a file", "give a folder", files={"afile": "mine"}),
    cli("lin-point-mass", "linearize f4_climb --speed 200", 2, "cannot be trimmed"),
    # --- sweep ---------------------------------------------------------------------------------------
    cli("roll-axis-alone", "trim f16 --speed 150 --roll-axis body", 2, "roll_axis = 'body' is the axis of a steady roll", "give its roll_rate too"),
    cli("fix-twice", "trim beaver --speed 45 --fix elevator=0 elevator=0.1", 2, "--fix gives elevator twice", "give it once"),
    cli("model-option-misspelt", "trim f16:bogus=1 --speed 150", 2, "unknown parameter 'bogus'; allowed: mass", "or a model option: layout, interpolation, moments, engine"),
    cli("sweep-csv-below-a-file", "sweep beaver --speed 40,45 --csv afile/x.csv", 2, "'afile' is a file, not a folder", files={"afile": "text"}),
    cli("sweep-csv-empty", ["sweep", "beaver", "--speed", "40,45", "--csv", ""], 2, "--csv: the file name is empty"),
    cli("sweep-csv-blank-name", ["sweep", "beaver", "--speed", "40,45", "--csv", "out/  "], 2, "--csv: the file name is empty", files={"out/keep": ""}),
    cli("sweep-csv-blank", ["sweep", "beaver", "--speed", "40,45", "--csv", "  "], 2, "--csv: the file name is empty", absent=("  ",)),
    cli("lin-plot-empty", ["linearize", "beaver", "--plot", ""], 2, "--plot: the folder name is empty"),
    cli("lin-plot-blank", ["linearize", "beaver", "--plot", " "], 2, "--plot: the folder name is empty", absent=(" ",)),
    cli("sweep-count-1e7", "sweep beaver --speed 40:60:10000000", 2, "count 10,000,000", "100,000 grid points", "MAX_SWEEP_POINTS"),
    cli("sweep-grid-1e7", "sweep beaver --speed 40:60:10000 --altitude 0:100:1000", 2, "grid points: 10,000,000", "100,000"),
    cli("sweep-dask-unreachable", "sweep beaver --speed 40,45 --executor dask --scheduler tcp://127.0.0.1:1", 2, "cannot reach the Dask scheduler at 'tcp://127.0.0.1:1'", "tcp://host:port", needs="dask"),
    cli("sweep-scheduler-without-dask", "sweep beaver --speed 40,45 --scheduler tcp://x:1", 2, "--scheduler goes with --executor dask"),
    cli("sweep-workers-zero", "sweep beaver --speed 40,45 --workers 0", 2, "--workers must be at least 1"),
    cli("sweep-workers-many", "sweep beaver --speed 40,45 --workers 100000", 2, "--workers 100000 is more than", "per CPU"),
    cli("sweep-plot-format", "sweep beaver --speed 40,45 --csv out.csv --plot out.pgn", 2, "unknown image format '.pgn'", "allowed: ", absent=("out.csv",)),
    cli("sweep-csv-proc", "sweep beaver --speed 40,45 --csv /proc/x.csv", 2, "--csv '/proc/x.csv'", "cannot create a file in folder '/proc'"),
    cli("sweep-workers-text", "sweep beaver --speed 40,45 --workers many", 2, "invalid int value: 'many'"),
    cli("sweep-executor", "sweep beaver --speed 40,45 --executor mpi", 2, "invalid choice: 'mpi'", "process"),
    cli("sweep-nothing-swept", "sweep beaver --speed 45", 2, "needs at least one swept flag"),
    cli("sweep-range-two-parts", "sweep beaver --speed 40:60", 2, "a range is start:stop:count"),
    cli("sweep-range-count-text", "sweep beaver --speed 40:60:x", 2, "must be a whole number"),
    cli("sweep-range-count-zero", "sweep beaver --speed 40:60:0", 2, "must be at least 1"),
    cli("sweep-altitude", "sweep beaver --speed 40,45 --altitude 0,1e7", 2, "altitude = 1e+07 m", "ISA 1976"),
    cli("sweep-speed-huge", "sweep beaver --speed 40,1e308 --json", 2, "speed = 1e+308 m/s", "0 to 10000"),
    cli("sweep-mass-grid", "sweep beaver --speed 45 --set mass=1000,1e-300", 2, "parameter 'mass' = 1e-300 kg"),
    cli("sweep-fix-grid", "sweep beaver --speed 45 --fix elevator=0,1e308", 2, "fix elevator = 1e+308 rad"),
    cli("sweep-workers-checked-first", "sweep beaver --speed 40,45 --workers 2 --altitude 1e7", 2, "altitude = 1e+07 m"),
    cli("sweep-csv-is-folder", "sweep beaver --speed 40,45 --csv sub", 2, "--csv 'sub' is a folder", files={"sub/keep": "x"}),
    cli("sweep-csv-full-device", "sweep beaver --speed 40,45 --csv /dev/full --quiet", 2, "cannot write CSV file '/dev/full'"),
    cli("sweep-plot-no-folder", "sweep beaver --speed 40,45 --plot no/such/p.png", 2, "does not exist"),
    cli("sweep-point-mass", "sweep f4_climb --speed 200,300", 2, "cannot be trimmed"),
    cli("sweep-unknown-parameter", "sweep beaver --speed 45 --set weight=1,2", 2, "unknown parameter 'weight'"),
    # --- solve ---------------------------------------------------------------------------------------
    cli("solve-no-file", "solve nosuch.toml", 2, "scenario file 'nosuch.toml' does not exist"),
    cli("solve-intervals-1e7", "solve min_time_climb --intervals 10000000", 2, "--intervals", "10,000", "MAX_INTERVALS_PER_PHASE"),
    cli("solve-intervals-zero", "solve min_time_climb --intervals 0", 2, "--intervals must be at least 1 and at most 10,000"),
    cli("solve-plot-empty", ["solve", "min_time_climb", "--plot", ""], 2, "--plot: the folder name is empty"),
    cli("solve-intervals-text", "solve min_time_climb --intervals many", 2, "invalid int value: 'many'"),
    cli("solve-degree-100", "solve min_time_climb --degree 100 --json", 2, "--degree must be at least 1 and at most 20"),
    cli("solve-csv-is-folder", "solve min_time_climb --csv sub", 2, "--csv 'sub' is a folder", files={"sub/keep": "x"}),
    cli("solve-max-iterations-text", "solve s.toml", 2, "max_iterations must be a whole number", "'many'", files={"s.toml": solve_file('solve = { max_iterations = "many" }')}),
    cli("solve-tolerance-text", "solve s.toml", 2, "tolerance must be a positive number", "'small'", files={"s.toml": solve_file('solve = { tolerance = "small" }')}),
    cli("solve-solver-tolerance-zero", "solve s.toml --json", 2, "solver_tolerance must be a positive finite number", files={"s.toml": solve_file("solve = { solver_tolerance = 0 }")}),
    cli("solve-refine-text", "solve s.toml", 2, "refine must be true or false", files={"s.toml": solve_file('solve = { refine = "yes" }')}),
    cli("solve-max-intervals-huge", "solve s.toml", 2, "max_intervals must be at least 1 and at most 10,000", files={"s.toml": solve_file("solve = { max_intervals = 1000000000 }")}),
    cli("solve-duration-huge", "solve s.toml", 2, "phase 'climb': duration [1e+300, 1e+300] s", "MAX_PHASE_DURATION_S", files={"s.toml": solve_file().replace("duration = [50, 400]", "duration = 1e300")}),
    cli("solve-duration-range-huge", "solve s.toml", 2, "duration [50, 1e+300] s is beyond", files={"s.toml": solve_file().replace("duration = [50, 400]", "duration = [50, 1e300]")}),
    cli("solve-rate-limit-negative", "solve s.toml", 2, "rate limit of alpha", "is negative", files={"s.toml": solve_file(phase='rate_limits = { alpha = "-1deg/s" }')}),
    cli("solve-on-failure", "solve s.toml", 2, "unknown on_failure mode 'ignore'", "allowed: raise, return", files={"s.toml": solve_file('solve = { on_failure = "ignore" }')}),
    cli("solve-weight-text", "solve s.toml", 2, "objective weight", "'heavy' is not a number", files={"s.toml": solve_file(objective='objective = { kind = "time", weight = "heavy" }')}),
    cli("solve-link-number", "solve s.toml", 2, "phase 'climb'.link", "a list of state names", files={"s.toml": solve_file(phase="link = 5")}),
    cli("solve-continuity-text", "solve s.toml", 2, "control_continuity: expected true or false", files={"s.toml": solve_file(phase='control_continuity = "yes"')}),
    cli("solve-mesh-intervals-huge", "solve s.toml", 2, "intervals must be at least 1 and at most 10,000", files={"s.toml": solve_file(phase="intervals = 10000000")}),
    cli("solve-intervals-float", "solve s.toml", 2, "intervals must be a whole number", files={"s.toml": solve_file(phase="intervals = 2.5")}),
    cli("solve-scales-not-table", "solve s.toml", 2, "[scales] must be a table", files={"s.toml": solve_file("scales = 5")}),
    cli("solve-objective-kind", "solve s.toml", 2, "unknown objective kind 'speed'", "allowed: time", files={"s.toml": solve_file(objective='objective = "speed"')}),
    cli("solve-no-solve-task", "solve t.toml", 2, "no task with kind = 'solve'", files={"t.toml": TRIM}),
    cli("solve-plot-text", "solve s.toml", 2, "plot: expected true or false", files={"s.toml": solve_file('plot = "no"')}),
    # --- codegen -------------------------------------------------------------------------------------
    cli("codegen-dt-zero", "codegen beaver --out c --dt 0", 2, "--dt must be a positive number", absent=("c",)),
    cli("codegen-dt-tiny", "codegen beaver --out c --dt 1e-300", 2, "dt 1e-300 s", "at most 1,000,000", absent=("c",)),
    cli("codegen-out-file", "codegen beaver --out afile", 2, "output folder 'afile' is a file", files={"afile": "mine"}),
    cli("codegen-out-not-empty", "codegen beaver --out mine", 2, "is not empty", "--force", files={"mine/notes.txt": "mine"}),
    cli("codegen-out-no-parent", "codegen beaver --out no/such/c", 2, "does not exist"),
    cli("codegen-mass-tiny", "codegen beaver --out c --set mass=1e-300", 2, "parameter 'mass' = 1e-300 kg", absent=("c",)),
    cli("codegen-force-working-folder", "codegen beaver --out . --force", 2, "is the working folder", files={"notes.txt": "mine"}),
    cli("codegen-unknown-model", "codegen cessna --out c", 2, "unknown model 'cessna'", absent=("c",)),
    cli("codegen-state-without-example", "codegen beaver --out c --state V=40", 2, "add example=True (--example)", absent=("c",)),
    cli("codegen-no-out", "codegen beaver", 2, "--out"),
    cli("codegen-out-empty", ["codegen", "beaver", "--out", ""], 2, "--out (out_dir): the folder name is empty", "'beaver_c'"),
    cli("codegen-out-blank", ["codegen", "beaver", "--out", " "], 2, "--out (out_dir): the folder name is empty", absent=(" ",)),
    cli("codegen-fmu-empty", ["codegen", "beaver", "--fmu", "--out", ""], 2, "--out (path): the FMU file name is empty"),
    # --- run: the scenario file itself ---------------------------------------------------------------
    cli("run-not-utf8", "run s.toml", 2, "not UTF-8 text (byte 0xff", "save it as UTF-8", files={"s.toml": b'title = "\xff\xfe"\n'}),
    cli("run-folder", "run s.toml", 2, "scenario 's.toml' is a folder", files={"s.toml/x": "x"}),
    cli("run-deep-nesting", "run s.toml", 2, "nest too deeply", files={"s.toml": "x = " + "[" * 100000 + "]" * 100000 + "\n"}),
    cli("run-task-list", "run s.toml", 2, "task 1 is", "not a table", "[[task]]", files={"s.toml": "task = [1, 2]\n"}),
    cli("run-malformed", "run s.toml", 2, "malformed TOML", files={"s.toml": "[[task]\n"}),
    cli("run-unknown-top-key", "run s.toml", 2, "unknown top-level key 'tasks'", "allowed: description", files={"s.toml": "tasks = 1\n"}),
    cli("run-title-number", "run s.toml", 2, "'title' must be a text", files={"s.toml": "title = 5\n" + TRIM}),
    cli("run-no-task", "run s.toml", 2, "no [[task]] tables", files={"s.toml": 'title = "x"\n'}),
    cli("run-kind", "run s.toml", 2, "unknown kind 'fly'", "allowed: linearize", files={"s.toml": '[[task]]\nkind = "fly"\nmodel = "beaver"\n'}),
    cli("run-no-model", "run s.toml", 2, "needs a 'model'", files={"s.toml": '[[task]]\nkind = "trim"\n'}),
    cli("run-model-number", "run s.toml", 2, "model must be a model name", files={"s.toml": '[[task]]\nkind = "trim"\nmodel = 5\n'}),
    cli("run-unknown-model", "run s.toml", 2, "unknown model 'cessna'", files={"s.toml": '[[task]]\nkind = "trim"\nmodel = "cessna"\n'}),
    cli("run-model-options", "run s.toml", 2, "'heavy' is not a number", files={"s.toml": TRIM + 'model_options = { mass = "heavy" }\n'}),
    cli("run-absolute-output", "run s.toml", 2, "must be a relative folder", "--out", files={"s.toml": 'output = "/tmp/ocp-bad-input-out"\n' + TRIM}),
    cli("run-output-up", "run s.toml", 2, "must be a relative folder", files={"s.toml": 'output = "../elsewhere"\n' + TRIM}),
    cli("run-out-is-file", "run s.toml --out afile", 2, "output folder 'afile' is a file", files={"s.toml": TRIM, "afile": "mine"}),
    cli("run-task-files-collide", "run s.toml --out o", 2, "tasks 1 and 2 ('a' and 'a_verification') can write the same file (a_verification.png)", absent=("o",), files={"s.toml": '[[task]]\nkind = "trim"\nname = "a"\nmodel = "beaver"\nverify = 1\n[[task]]\nkind = "simulate"\nname = "a_verification"\nmodel = "beaver"\nduration = 1\n'}),
    cli("run-output-too-long", "run s.toml", 2, "cannot create output folder", "File name too long", files={"s.toml": f'output = "{"a" * 300}"\n' + TRIM}),
    cli("run-model-option-list", "run s.toml --out o", 2, "layout = ['wind']", "one number, text or boolean", files={"s.toml": TRIM + 'model_options = { layout = ["wind"] }\n'}),
    cli("solve-override-mesh-text", "solve s.toml --intervals 5", 2, "[mesh] must be a table", files={"s.toml": solve_file('mesh = "x"')}),
    cli("run-output-tilde", "run s.toml", 2, "'~' is not expanded in a scenario file", absent=("~",), files={"s.toml": 'output = "~/runs"\n' + TRIM}),
    cli("run-output-empty", "run s.toml", 2, "output = '' names no folder", "leave it out", files={"s.toml": 'output = ""\n' + TRIM}),
    cli("run-output-blank", "run s.toml", 2, "names no folder", files={"s.toml": 'output = "   "\n' + TRIM}, absent=("   ",)),
    cli("run-out-empty", ["run", "s.toml", "--out", ""], 2, "--out (out_dir): the folder name is empty", files={"s.toml": TRIM}),
    # --- run: task names (they name the output files) -------------------------------------------------
    cli("run-name-escape", "run s.toml", 2, "'../../escaped' cannot name output files", "without '/'", files={"s.toml": TRIM + 'name = "../../escaped"\n'}),
    cli("run-name-slash", "run s.toml", 2, "cannot name output files", files={"s.toml": TRIM + 'name = "a/b"\n'}),
    cli("run-name-backslash", "run s.toml", 2, "cannot name output files", files={"s.toml": TRIM + 'name = "a\\\\b"\n'}),
    cli("run-name-dotdot", "run s.toml", 2, "cannot name output files", "not '.' or '..'", files={"s.toml": TRIM + 'name = ".."\n'}),
    cli("run-name-dot", "run s.toml", 2, "cannot name output files", files={"s.toml": TRIM + 'name = "."\n'}),
    cli("run-name-nul", "run s.toml", 2, "cannot name output files", files={"s.toml": TRIM + 'name = "a\\u0000b"\n'}),
    cli("run-name-empty", "run s.toml", 2, "name must be a non-empty text", files={"s.toml": TRIM + 'name = ""\n'}),
    cli("run-name-number", "run s.toml", 2, "name must be a non-empty text", files={"s.toml": TRIM + "name = 5\n"}),
    cli("run-name-wide", "run s.toml --out o", 2, "(and bytes, in UTF-8)", absent=("o",), files={"s.toml": TRIM + 'name = "' + "\U0001f600" * 100 + '"\n'}),
    cli("run-name-long", "run s.toml", 2, "at most 100 characters", files={"s.toml": TRIM + 'name = "' + "n" * 500 + '"\n'}),
    cli("run-names-twice", "run s.toml", 2, "both named 'a'", "own name", files={"s.toml": TRIM + 'name = "a"\n' + TRIM + 'name = "a"\n'}),
    # --- run: task values ----------------------------------------------------------------------------
    cli("run-parameter-text", "run s.toml", 2, "parameters.mass: 'heavy' is not a number", files={"s.toml": TRIM + 'parameters = { mass = "heavy" }\n'}),
    cli("run-enforce-limits-text", "run s.toml", 2, "enforce_limits: expected true or false", "TOML boolean", files={"s.toml": TRIM + 'enforce_limits = "no"\n'}),
    cli("run-plot-text", "run s.toml", 2, "plot: expected true or false", files={"s.toml": TRIM + 'plot = "no"\n'}),
    cli("run-verify-text", "run s.toml", 2, "verify: 'long' is not a number", files={"s.toml": TRIM + 'verify = "long"\n'}),
    cli("run-verify-1e7", "run s.toml", 2, "verify 1e+07 s", "at most 1,000,000", files={"s.toml": TRIM + "verify = 1e7\n"}),
    cli("run-altitude", "run s.toml", 2, "altitude = 1e+07 m", "ISA 1976", files={"s.toml": TRIM + 'altitude = "1e7m"\n'}),
    cli("run-speed-table", "run s.toml", 2, "speed: expected a number", files={"s.toml": TRIM + "speed = { v = 1 }\n"}),
    cli("run-roll-axis", "run s.toml", 2, "is not one of stability, body", files={"s.toml": TRIM + "roll_rate = 0.1\nroll_axis = 5\n"}),
    cli("run-unknown-key", "run s.toml", 2, "unknown key 'sped'", "allowed: ", files={"s.toml": TRIM + "sped = 45\n"}),
    cli("run-long-value", "run s.toml", 2, "parameters.mass: 'xxx", "is not a number", files={"s.toml": TRIM + f'parameters = {{ mass = "{HUGE}" }}\n'}),
    cli("run-long-key", "run s.toml", 2, "unknown control 'xxx", "allowed: elevator", files={"s.toml": TRIM + f"fix = {{ {HUGE} = 1 }}\n"}),
    cli("run-long-name", "run s.toml", 2, "cannot name output files", files={"s.toml": TRIM + f'name = "{HUGE}"\n'}),
    cli("run-fix-text", "run s.toml", 2, "fix.elevator", "not a number", files={"s.toml": TRIM + 'fix = { elevator = "up" }\n'}),
    cli("run-sweep-count", "run s.toml", 2, "100,000", files={"s.toml": SWEEP + 'grid = { speed = "40:60:10000000" }\n'}),
    cli("run-sweep-value-text", "run s.toml", 2, "grid.speed: 'fast' is not a number", files={"s.toml": SWEEP + 'grid = { speed = [40, "fast"] }\n'}),
    cli("run-sweep-grid-number", "run s.toml", 2, "give a list or 'start:stop:count'", files={"s.toml": SWEEP + "grid = { speed = 45 }\n"}),
    cli("run-sweep-no-grid", "run s.toml", 2, "a sweep needs grid", files={"s.toml": SWEEP}),
    cli("run-sweep-unknown-name", "run s.toml", 2, "unknown name 'wind'", "parameters", files={"s.toml": SWEEP + "grid = { wind = [1, 2] }\n"}),
    cli("run-simulate-duration", "run s.toml", 2, "duration 1e+07 s", "at most 1,000,000", files={"s.toml": SIMULATE + "duration = 1e7\n"}),
    cli("run-simulate-dt", "run s.toml", 2, "dt must be a positive finite number", files={"s.toml": SIMULATE + "dt = 0\n"}),
    cli("run-simulate-method", "run s.toml", 2, "'euler' is not one of cvodes, rk4", files={"s.toml": SIMULATE + 'method = "euler"\n'}),
    cli("run-simulate-altitude", "run s.toml", 2, "altitude h 1e+07 m", files={"s.toml": SIMULATE + "state = { h = 1e7 }\n"}),
    cli("run-simulate-state-list", "run s.toml", 2, "expected a table of NAME = VALUE", files={"s.toml": SIMULATE + "state = [1, 2]\n"}),
    cli("run-linearize-outputs", "run s.toml", 2, "outputs: give a list of output names", files={"s.toml": LINEARIZE + 'outputs = "mach"\n'}),
    cli("run-linearize-class", "run s.toml", 2, "unknown aircraft class 'V'", files={"s.toml": LINEARIZE + 'aircraft_class = "V"\n'}),
    cli("run-linearize-output-name", "run s.toml", 2, "unknown output 'bogus'", files={"s.toml": LINEARIZE + 'outputs = ["bogus"]\n'}),
    cli("run-solve-in-scenario", "run s.toml", 2, "max_iterations must be a whole number", files={"s.toml": solve_file('solve = { max_iterations = "many" }')}),
    cli("run-checked-whole", "run s.toml --json", 2, "task '03_trim'", "altitude", files={"s.toml": TRIM + TRIM + TRIM + "altitude = 1e9\n"}, absent=("out",)),
]
# fmt: on

_IDS = [c.id for c in CLI_CASES]
assert len(_IDS) == len(set(_IDS)), "case ids are unique"


def _write_files(folder: Path, files: dict) -> None:
    for name, content in files.items():
        path = folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)


def _snapshot(root: Path) -> dict[Path, int]:
    return {p: p.stat().st_size for p in root.rglob("*") if p.is_file()}


def _run_case(case: Cli, root: Path) -> dict:
    """Run one command-line case in ``root/work`` (its parent catches anything written outside)."""
    work = root / "a" / "work"
    work.mkdir(parents=True)
    _write_files(work, case.files)
    before = _snapshot(root)
    env = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1"}
    env.pop("OCP_TRACEBACK", None)
    start = time.perf_counter()
    try:
        proc = subprocess.run(
            [sys.executable, "-m", "ocp", *case.args], cwd=work, capture_output=True, text=True,
            timeout=TIMEOUT_S, env=env,
        )  # fmt: skip
    except subprocess.TimeoutExpired:
        return {"hang": True}
    return {
        "hang": False,
        "status": proc.returncode,
        "stdout": proc.stdout,
        "stderr": proc.stderr,
        "seconds": time.perf_counter() - start,
        "before": before,
        "after": _snapshot(root),
        "work": work,
        "root": root,
    }


def _module_available(name: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(name) is not None


@pytest.fixture(scope="module")
def cli_results(request, tmp_path_factory):
    """Every selected command-line case, run a few at a time."""
    selected = [
        item.callspec.params["case"]
        for item in request.session.items
        if getattr(item, "module", None) is request.module
        and hasattr(item, "callspec")
        and isinstance(item.callspec.params.get("case"), Cli)
    ]
    runnable = [c for c in selected if c.needs is None or _module_available(c.needs)]
    base = tmp_path_factory.mktemp("bad_inputs")
    with concurrent.futures.ThreadPoolExecutor(max_workers=3) as pool:
        futures = {c.id: pool.submit(_run_case, c, base / c.id) for c in runnable}
        return {cid: f.result() for cid, f in futures.items()}


@pytest.mark.parametrize("case", CLI_CASES, ids=_IDS)
def test_command_line_case(case: Cli, cli_results):
    if case.needs is not None and not _module_available(case.needs):
        pytest.skip(f"needs {case.needs}")
    r = cli_results[case.id]
    assert not r["hang"], f"no answer within {TIMEOUT_S} s"
    out, err = r["stdout"], r["stderr"]
    assert "Traceback" not in out + err, err
    assert r["status"] == case.status, err
    assert len(err) <= MESSAGE_LIMIT, f"stderr is {len(err)} characters"
    if case.message:
        lines = err.strip().splitlines()
        assert len(lines) == 1, err
        assert lines[0].startswith("ocp"), lines[0]
        for part in case.message:
            assert part in lines[0], (part, lines[0])
    if "--json" in case.args:
        if case.status == 2:
            assert out == "", "a refused input prints no JSON"
        else:
            data = parse_json(out)
            assert data.get("success") is False
    new = {p: size for p, size in r["after"].items() if p not in r["before"]}
    for path, size in new.items():
        assert r["work"] in path.parents, f"{path} was written outside the working folder"
        assert size > 0, f"{path} is empty"
        assert not path.name.startswith("."), f"{path} is a temporary file left behind"
    for name in case.absent:
        assert not (r["work"] / name).exists(), f"{name} exists"
    for path, size in r["before"].items():
        assert path.exists() and path.stat().st_size == size, f"{path} was changed"


def test_the_corpus_is_broad():
    commands = {c.args[0] for c in CLI_CASES}
    assert commands >= {"models", "simulate", "trim", "linearize", "sweep", "solve", "codegen", "run"}
    assert len(CLI_CASES) + len(API_CASES) >= 150


def test_a_failed_trim_names_the_residuals_that_are_not_finite(cli_results):
    r = cli_results["trim-start-overflow"]
    data = parse_json(r["stdout"])
    assert data["success"] is False and data["status"] == "Invalid_Starting_Point"
    assert "not finite" in data["message"] and "none above tolerance" not in data["message"]
    assert data["non_finite"], "the fields written as null are listed"
    assert r["seconds"] < TIMEOUT_S


def test_a_trim_that_fails_prints_strict_json(cli_results):
    data = parse_json(cli_results["trim-unreachable-json"]["stdout"])
    assert data["success"] is False and data["message"].startswith("cannot trim beaver")


def test_nothing_escapes_the_output_folder(cli_results):
    r = cli_results["run-name-escape"]
    assert not [p for p in r["root"].rglob("escaped*")]


def test_a_scenario_is_checked_before_its_first_task_runs(cli_results):
    r = cli_results["run-checked-whole"]
    assert not (r["work"] / "out").exists(), "tasks 1 and 2 did not run"


# --------------------------------------------------------------------------------------------------
# the Python API


@dataclass(frozen=True)
class Api:
    id: str
    call: object  # a function of the case folder
    error: type = InputError
    message: tuple[str, ...] = ()

    def __str__(self) -> str:
        return self.id


def _maneuver(**phase):
    m = ocp.Maneuver("f4_climb")
    m.add_phase("climb", duration=(50, 400), **phase)
    m.minimize_time()
    return m


def _fake_library(folder: Path, manifest: str) -> Path:
    (folder / "libfake.so").write_text("not a library")
    (folder / "fake_manifest.json").write_text(manifest)
    return folder


def _other_model_library():
    f16 = ocp.load_model("f16")
    return SimpleNamespace(
        dynamics=f16.dynamics, name="f16", state_names=f16.state_names, library="libf16.so"
    )


# fmt: off
API_CASES = [
    Api("sweep-grid-text", lambda d: ocp.sweep("beaver", grid={"speed": "45"}), InputError, ("'speed'", "list of numbers", "'45'")),
    Api("sweep-grid-text-value", lambda d: ocp.sweep("beaver", grid={"speed": [40, "x"]}), InputError, ("must be numbers",)),
    Api("sweep-grid-number", lambda d: ocp.sweep("beaver", grid={"speed": 45}), InputError, ("list of numbers",)),
    Api("sweep-grid-not-dict", lambda d: ocp.sweep("beaver", grid="speed"), InputError, ("grid must be a dict",)),
    Api("sweep-grid-empty", lambda d: ocp.sweep("beaver", grid={}), InputError, ("grid is empty",)),
    Api("option-list", lambda d: ocp.load_model("beaver", layout=["wind"]), InputError, ("layout = ['wind']", "one number, text or boolean")),
    Api("option-none", lambda d: ocp.load_model("linear_aero", data=None), InputError, ("data = None",)),
    Api("maneuver-t0-inf", lambda d: ocp.Maneuver("beaver", t0=math.inf), InputError, ("t0 = inf s", "MAX_PHASE_DURATION_S")),
    Api("maneuver-t0-huge", lambda d: ocp.Maneuver("beaver", t0=1e300), InputError, ("a start time is finite and at most",)),
    Api("maneuver-scale-negative", lambda d: ocp.Maneuver("beaver", scales={"V": -10}), InputError, ("scale of V must be positive",)),
    Api("phase-degree-fraction", lambda d: ocp.Maneuver("beaver").add_phase("a", duration=(1, 10), degree=3.9), InputError, ("collocation degree must be an integer, got 3.9",)),
    Api("objective-weight-zero", lambda d: _maneuver().minimize_time(0), InputError, ("objective weight must be a finite number above zero",)),
    Api("effort-weight-inf", lambda d: _maneuver().minimize_control_effort(weights={"alpha": math.inf}), InputError, ("effort weight of alpha", "zero or more")),
    Api("effort-weights-list", lambda d: _maneuver().minimize_control_effort(weights=[1]), InputError, ("weights must map control names to numbers",)),
    Api("sweep-swept-and-fixed", lambda d: ocp.sweep("beaver", grid={"speed": [40.0]}, speed=50.0), InputError, ("speed is both swept (grid) and given as a fixed value",)),
    Api("sweep-parameter-swept-and-fixed", lambda d: ocp.sweep("beaver", grid={"mass": [2000.0]}, speed=45.0, parameters={"mass": 2500.0}), InputError, ("mass is both swept",)),
    Api("sweep-fix-not-a-mapping", lambda d: ocp.sweep("beaver", grid={"speed": [40.0]}, parameters=5), InputError, ("parameters must be a mapping",)),
    Api("trim-climb-angle-array", lambda d: ocp.trim("beaver", 45, climb_angle=np.array([0.1, 0.2])), InputError, ("climb_angle must be a finite number",)),
    Api("phase-link-number", lambda d: ocp.Maneuver("beaver").add_phase("a", duration=(1, 10), link=5), InputError, ('link must be "all" or a list of state names',)),
    Api("linearize-input-twice", lambda d: ocp.linearize("beaver", ocp.trim("beaver", 45), inputs=["elevator", "elevator"]), InputError, ("inputs give elevator twice",)),
    Api("sweep-chunks-negative", lambda d: ocp.sweep("beaver", grid={"speed": [40, 45]}, executor=concurrent.futures.ThreadPoolExecutor(2), chunks=-1), InputError, ("chunks must be a whole number of at least 1",)),
    Api("sweep-executor-text", lambda d: ocp.sweep("beaver", grid={"speed": [40, 45]}, executor="thread"), InputError, ("executor must be a concurrent.futures executor",)),
    Api("linearize-input-name", lambda d: ocp.linearize("beaver", ocp.trim("beaver", 45), inputs="bogus"), InputError, ("unknown control 'bogus'",)),
    Api("codegen-out-nul", lambda d: ocp.codegen("beaver", str(d / "a\x00b")), CodegenError, ("holds no NUL character",)),
    Api("fmu-name-too-long", lambda d: ocp.export_fmu("beaver", str(d / ("f" * 300 + ".fmu"))), InputError, ("File name too long",)),
    Api("parameter-boolean", lambda d: ocp.load_model("beaver", mass=True), InputError, ("parameter 'mass': True is not a number",)),
    Api("parameter-option-boolean", lambda d: ocp.load_model("beaver:mass=true"), InputError, ("parameter 'mass': True is not a number",)),
    Api("trim-parameter-boolean", lambda d: ocp.trim("beaver", 45, parameters={"mass": True}), InputError, ("True is not a number",)),
    Api("simulate-state-boolean", lambda d: ocp.simulate("beaver", 1, {"V": True}), InputError, ("state 'V': True is not a number",)),
    Api("trim-speed-huge-int", lambda d: ocp.trim("beaver", 10**400), InputError, ("speed must be a finite number",)),
    Api("trim-fix-huge-int", lambda d: ocp.trim("beaver", 45, fix={"flaps": 10**400}), InputError, ("control 'flaps'", "is not a finite number")),
    Api("simulate-duration-huge-int", lambda d: ocp.simulate("beaver", 10**400), InputError, ("duration must be a positive finite number",)),
    Api("sweep-value-huge-int", lambda d: ocp.sweep("beaver", grid={"speed": [40, 10**400]}), InputError, ("must be finite, got inf",)),
    Api("sweep-grid-no-values", lambda d: ocp.sweep("beaver", grid={"speed": []}), InputError, ("no values for 'speed'",)),
    Api("sweep-grid-nan", lambda d: ocp.sweep("beaver", grid={"speed": [float("nan")]}), InputError, ("finite",)),
    Api("sweep-grid-large", lambda d: ocp.sweep("beaver", grid={"speed": range(200000)}), InputError, ("100,000", "MAX_SWEEP_POINTS")),
    Api("sweep-grid-product", lambda d: ocp.sweep("beaver", grid={"speed": np.linspace(40, 50, 1000), "altitude": np.zeros(1000)}), InputError, ("1,000,000",)),
    Api("sweep-unknown-name", lambda d: ocp.sweep("beaver", grid={"wind": [1.0]}), UnknownNameError, ("unknown sweep variable 'wind'", "allowed: speed")),
    Api("sweep-altitude", lambda d: ocp.sweep("beaver", grid={"speed": [40.0]}, altitude=1000000000.0), InputError, ("ISA 1976",)),
    Api("simulate-short-vector", lambda d: ocp.simulate("beaver", 1.0, np.zeros(3)), InputError, ("3 entries, expected 12",)),
    Api("simulate-text-state", lambda d: ocp.simulate("beaver", 1.0, "V=45"), InputError, ("a vector of 12 numbers",)),
    Api("simulate-duration-1e7", lambda d: ocp.simulate("beaver", 10000000.0), InputError, ("MAX_TIME_SAMPLES",)),
    Api("simulate-duration-text", lambda d: ocp.simulate("beaver", "10"), InputError, ("duration", "positive number of seconds")),
    Api("simulate-dt-zero", lambda d: ocp.simulate("beaver", 1.0, dt=0.0), InputError, ("dt must be a positive",)),
    Api("simulate-altitude", lambda d: ocp.simulate("beaver", 1.0, {"h": 10000000.0}), InputError, ("-5000 m to 84852 m",)),
    Api("simulate-controls-number", lambda d: ocp.simulate("beaver", 1.0, controls=5), InputError, ("control vector",)),
    Api("simulate-other-model-library", lambda d: ocp.simulate("beaver", 1.0, backend="compiled", compiled=_other_model_library()), InputError, ("generated for model 'f16'", "not for 'beaver'")),
    Api("simulate-method", lambda d: ocp.simulate("beaver", 1.0, method="euler"), InputError, ("allowed: cvodes",)),
    Api("trim-altitude", lambda d: ocp.trim("beaver", altitude=10000000.0), InputError, ("ISA 1976",)),
    Api("trim-speed-nan", lambda d: ocp.trim("beaver", speed=float("nan")), InputError, ("finite number",)),
    Api("trim-speed-text", lambda d: ocp.trim("beaver", speed="45"), InputError, ("finite number (m/s)", "'45'")),
    Api("trim-mass-tiny", lambda d: ocp.trim("beaver", parameters={"mass": 1e-300}), InputError, ("parameter 'mass'",)),
    Api("trim-fix-huge", lambda d: ocp.trim("beaver", fix={"elevator": 1e+308}), InputError, ("outside its limits",)),
    Api("trim-enforce-limits-text", lambda d: ocp.trim("beaver", enforce_limits="no"), InputError, ("true or false",)),
    Api("trim-point-mass", lambda d: ocp.trim("f4_climb", speed=200.0), InputError, ("cannot be trimmed",)),
    Api("trim-quaternion", lambda d: ocp.trim(ocp.load_model("beaver", layout="quaternion")), InputError, ("layout='wind'", "in_layout")),
    Api("trim-not-a-model", lambda d: ocp.trim(5), InputError, ("model name",)),
    Api("trim-unknown-option", lambda d: ocp.trim("beaver", spead=45.0), UnknownNameError, ("unknown trim option 'spead'",)),
    Api("linearize-not-a-trim", lambda d: ocp.linearize("beaver", 5), InputError, ("TrimPoint",)),
    Api("linearize-not-a-model", lambda d: ocp.linearize(5, {}), InputError, ("model name",)),
    Api("codegen-state-without-example", lambda d: ocp.codegen("beaver", d / "c", state={"V": 40.0}), InputError, ("add example=True (--example)",)),
    Api("codegen-trim-text", lambda d: ocp.codegen("beaver", d / "c", trim="x"), InputError, ("trim= needs True, None or an object with .state and .controls",)),
    Api("codegen-compile-text", lambda d: ocp.codegen("beaver", d / "c", compile="yes"), InputError, ("compile must be True or False",)),
    Api("codegen-out-number", lambda d: ocp.codegen("beaver", 5), InputError, ("folder path",)),
    Api("codegen-dt-zero", lambda d: ocp.codegen("beaver", d / "c", dt=0.0), InputError, ("dt must be a positive",)),
    Api("codegen-out-file", lambda d: ocp.codegen("beaver", _touch(d / "f")), CodegenError, ("is a file",)),
    Api("load-compiled-manifest-not-json", lambda d: ocp.load_compiled(_fake_library(d, "{bad")), CodegenError, ("not valid JSON", "ocp codegen")),
    Api("load-compiled-manifest-other", lambda d: ocp.load_compiled(_fake_library(d, '{"format": "x"}')), CodegenError, ("not a manifest of ocp codegen",)),
    Api("load-compiled-manifest-list", lambda d: ocp.load_compiled(_fake_library(d, "[1, 2]")), CodegenError, ("not a manifest",)),
    Api("load-compiled-manifest-incomplete", lambda d: ocp.load_compiled(_fake_library(d, '{"format": "ocp-codegen/1"}')), CodegenError, ("lacks model",)),
    Api("load-compiled-missing", lambda d: ocp.load_compiled(d / "libnothing.so"), CodegenError, ("does not exist",)),
    Api("maneuver-not-a-model", lambda d: ocp.Maneuver(5), InputError, ("model name",)),
    Api("maneuver-intervals-1e7", lambda d: _maneuver(intervals=10 ** 7), InputError, ("at most 10,000",)),
    Api("maneuver-intervals-text", lambda d: _maneuver(intervals="many"), InputError, ("whole number",)),
    Api("maneuver-tolerance-text", lambda d: _maneuver().solve(tolerance="small"), InputError, ("tolerance must be a positive number",)),
    Api("maneuver-iterations-text", lambda d: _maneuver().solve(max_iterations="many"), InputError, ("max_iterations must be a whole number",)),
    Api("maneuver-solver-tolerance", lambda d: _maneuver().solve(solver_tolerance=0.0), InputError, ("solver_tolerance",)),
    Api("maneuver-max-intervals", lambda d: _maneuver().solve(refine=True, max_intervals=10 ** 9), InputError, ("max_intervals",)),
    Api("maneuver-ipopt-not-dict", lambda d: _maneuver().solve(ipopt=5), InputError, ("ipopt must be a dict",)),
    Api("scenario-not-utf8", lambda d: ocp.run_scenario(_bytes(d / "s.toml", b"\xff\xfe")), ScenarioError, ("not UTF-8",)),
    Api("scenario-folder", lambda d: ocp.run_scenario(d), ScenarioError, ("is a folder",)),
]
# fmt: on

_API_IDS = [c.id for c in API_CASES]
assert len(_API_IDS) == len(set(_API_IDS))


def _touch(path: Path) -> Path:
    path.write_text("mine")
    return path


def _bytes(path: Path, data: bytes) -> Path:
    path.write_bytes(data)
    return path


@pytest.mark.parametrize("case", API_CASES, ids=_API_IDS)
def test_python_api_case(case: Api, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    before = _snapshot(tmp_path)
    with pytest.raises(OcpError) as info:
        case.call(tmp_path)
    assert isinstance(info.value, case.error), type(info.value)
    message = str(info.value)
    assert "\n" not in message and len(message) <= MESSAGE_LIMIT
    for part in case.message:
        assert part in message, (part, message)
    for path in set(_snapshot(tmp_path)) - set(before):
        assert path.stat().st_size > 0 and not path.name.startswith("."), path


# --------------------------------------------------------------------------------------------------
# interrupts, pipes and concurrent writers (subprocesses with signals)


def _start(args: list[str], cwd: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "ocp", *args], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )


def _wait_for(proc: subprocess.Popen, needle: bytes, limit_s: float = 60.0) -> bytes:
    """Read stderr until ``needle`` appears (the process keeps running)."""
    os.set_blocking(proc.stderr.fileno(), False)
    seen = b""
    deadline = time.monotonic() + limit_s
    while time.monotonic() < deadline and proc.poll() is None:
        chunk = proc.stderr.read() or b""
        seen += chunk
        if needle in seen:
            return seen
        time.sleep(0.02)
    raise AssertionError(f"{needle!r} did not appear on stderr: {seen[-300:]!r}")


def _finish(proc: subprocess.Popen, seen: bytes, timeout: float = 30.0) -> tuple[bytes, str]:
    os.set_blocking(proc.stderr.fileno(), True)
    out, err = proc.communicate(timeout=timeout)
    return out, (seen + err).decode()


@pytest.mark.parametrize(
    ("extra", "signum"),
    [
        ([], signal.SIGINT),
        ([], signal.SIGTERM),
        (["--workers", "2"], signal.SIGINT),
        (["--workers", "2", "--executor", "thread"], signal.SIGINT),
    ],
    ids=["serial-sigint", "serial-sigterm", "processes-sigint", "threads-sigint"],
)
def test_an_interrupted_sweep_stops_promptly_and_keeps_its_points(tmp_path, extra, signum):
    # 900 points (below the 1000 that build the compiled trim): a second or more, so the signal,
    # sent once the first block is done, comes while the sweep runs
    proc = _start(["sweep", "beaver", "--speed", "36:54:900", "--csv", "out.csv", "--json", *extra], tmp_path)
    seen = _wait_for(proc, b" trims")  # progress on stderr: at least one point is done
    proc.send_signal(signum)
    sent = time.monotonic()
    out, err = _finish(proc, seen)
    assert proc.returncode == 130, err
    assert time.monotonic() - sent < 30.0, "stops promptly (generous bound)"
    assert "Traceback" not in err and "ocp: interrupted" in err
    data = parse_json(out.decode())
    assert data["complete"] is False and data["interrupted"] is True
    assert 1 <= data["points"] < 900 and data["planned_points"] == 900
    with (tmp_path / "out.csv").open(newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:2] == ["speed [m/s]", "success"]
    # a row for every grid point: the unfinished ones say so, with their speed
    assert len(rows) - 1 == 900
    status = rows[0].index("status")
    missing = [r for r in rows[1:] if r[status] == "not_computed"]
    assert len(missing) == 900 - data["points"]
    assert sorted(float(r[0]) for r in rows[1:]) == pytest.approx(list(np.linspace(36, 54, 900)))
    assert all(r[1] == "False" and "interrupted" in r[-1] for r in missing)
    assert [p.name for p in tmp_path.iterdir()] == ["out.csv"], "no temporary file left"


def test_ctrl_c_during_a_maneuver_solve_says_interrupted_and_nothing_of_casadi(tmp_path):
    # the conftest's OCP_COMPILED_NODES=0: IPOPT on the virtual machine, seconds of iterations
    scenario = Path(__file__).resolve().parents[1] / "scenarios" / "f16_heading_reversal.toml"
    proc = _start(["solve", str(scenario)], tmp_path)
    seen = _wait_for(proc, b"mesh 0: iteration")  # IPOPT is running
    proc.send_signal(signal.SIGINT)
    _out, err = _finish(proc, seen)
    assert proc.returncode == 130, err
    assert "CasADi" not in err and "Traceback" not in err
    assert err.strip().splitlines()[-1] == "ocp: interrupted"


def test_an_interrupted_refinement_keeps_its_best_mesh(tmp_path):
    scenario = Path(__file__).resolve().parents[1] / "scenarios" / "beaver_turn_entry.toml"
    proc = _start(["solve", str(scenario), "--refine", "--csv", "out.csv", "--json"], tmp_path)
    seen = _wait_for(proc, b"mesh 1: ")  # mesh 0 solved, the next one started
    proc.send_signal(signal.SIGTERM)
    out, err = _finish(proc, seen)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    last = err.strip().splitlines()[-1]
    kept = re.fullmatch(r"ocp: interrupted; kept mesh iteration (\d+), the most accurate .*\(out.csv\)", last)
    assert kept, last  # the mesh before the one the signal stopped (solves are fast: 0 or later)
    k = int(kept.group(1))
    data = parse_json(out.decode())
    assert re.match(
        rf"interrupted at mesh iteration \d+; returning mesh iteration {k},", data["refinement_note"]
    )
    assert data["mesh"]["converged"] is False and len(data["mesh"]["history"]) == k + 1
    assert (tmp_path / "out.csv").stat().st_size > 0
    assert [p.name for p in tmp_path.iterdir()] == ["out.csv"], "no temporary file left"


def test_an_interrupt_in_the_second_solve_task_prints_the_first(tmp_path):
    text = (Path(__file__).resolve().parents[1] / "scenarios" / "beaver_turn_entry.toml").read_text()
    task = text[text.index("[[task]]") :]
    named = 'name = "beaver_turn_entry"'
    (tmp_path / "two.toml").write_text(
        task.replace(named, 'name = "a"') + "\n" + task.replace(named, 'name = "b"')
    )
    proc = _start(["solve", "two.toml", "--json"], tmp_path)
    seen = _wait_for(proc, b"b: mesh 0")  # the first task done, the second one started
    proc.send_signal(signal.SIGTERM)
    out, err = _finish(proc, seen)
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1] == "ocp: interrupted; kept the 1 of 2 tasks finished"
    results = parse_json(out.decode())
    assert isinstance(results, list) and len(results) == 1 and results[0]["success"] is True


def test_an_interrupted_scenario_prints_the_tasks_it_kept(tmp_path, monkeypatch):
    monkeypatch.setenv("OCP_COMPILED_TRIM", "0")  # the sweep's points at once, seconds of them
    (tmp_path / "s.toml").write_text(
        '[[task]]\nkind = "trim"\nname = "cruise"\nmodel = "beaver"\nspeed = 45\n\n'
        '[[task]]\nkind = "sweep"\nname = "long"\nmodel = "beaver"\ngrid = { speed = "36:54:90000" }\n'
        '[[task]]\nkind = "trim"\nname = "after"\nmodel = "beaver"\nspeed = 50\n'
    )
    proc = _start(["run", "s.toml", "--out", "out", "--json"], tmp_path)
    deadline = time.monotonic() + 60
    while not (tmp_path / "out" / "cruise.json").exists() and time.monotonic() < deadline:
        time.sleep(0.02)
    time.sleep(2.0)  # into the sweep (90,000 points: seconds more)
    proc.send_signal(signal.SIGINT)
    seen = b""
    out, err = _finish(proc, seen)
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1] == "ocp: interrupted; kept the results of 2 of 3 tasks"
    tasks = parse_json(out.decode())
    assert [t["name"] for t in tasks] == ["cruise", "long"] and tasks[0]["success"] is True
    assert tasks[1]["success"] is False and all((tmp_path / f).is_file() for f in tasks[1]["files"])
    assert not (tmp_path / "out" / "after.json").exists()


def _library_loaded(pid: int) -> bool:
    try:
        return "casadi" in Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return False


def test_ctrl_c_while_starting_is_an_interrupt(tmp_path):
    proc = _start(["sweep", "beaver", "--speed", "36:54:200", "--quiet"], tmp_path)
    deadline = time.monotonic() + 30
    while not _library_loaded(proc.pid) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.005)
    proc.send_signal(signal.SIGINT)
    _out, err = proc.communicate(timeout=30)
    assert proc.returncode == 130
    lines = err.decode().strip().splitlines()
    assert "Traceback" not in err.decode() and len(lines) == 1 and lines[0].startswith("ocp: interrupted")


def test_output_into_a_closed_pipe_exits_quietly(tmp_path):
    producer = subprocess.Popen(
        [sys.executable, "-m", "ocp", "simulate", "beaver", "--duration", "100", "--json"],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
    )  # fmt: skip
    head = subprocess.run(["head", "-c", "10"], stdin=producer.stdout, capture_output=True, timeout=60)
    producer.stdout.close()
    err = producer.stderr.read().decode()
    producer.wait(timeout=60)
    assert head.stdout == b'{"model": '  # a long simulation: compact JSON (files.COMPACT_ABOVE)
    assert producer.returncode == 141 and err == ""


def test_output_onto_a_full_disk_is_one_line(monkeypatch, capsys):
    class FullDisk(io.StringIO):  # what writing to a full disk (/dev/full) raises
        def write(self, text):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(sys, "stdout", FullDisk())
    assert ocp.cli.main(["trim", "beaver", "--speed", "45", "--json"]) == 2
    assert (
        capsys.readouterr().err
        == f"ocp: error: cannot write to standard output: {os.strerror(errno.ENOSPC)}\n"
    )


def test_sigterm_during_codegen_leaves_no_staging_folder(tmp_path):
    proc = _start(["codegen", "beaver", "--out", "c", "--compile", "--example"], tmp_path)
    deadline = time.monotonic() + 30
    while not _library_loaded(proc.pid) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.01)
    time.sleep(0.5)  # into the generation
    proc.send_signal(signal.SIGTERM)
    _out, err = proc.communicate(timeout=60)
    if proc.returncode == 0:  # finished before the signal: then it is complete
        assert (tmp_path / "c" / "beaver.c").exists()
    else:
        assert proc.returncode == 130 and "ocp: interrupted" in err.decode()
        assert not (tmp_path / "c").exists()
    assert "Traceback" not in err.decode()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_two_codegens_into_one_new_folder_do_not_both_succeed(tmp_path):
    procs = [_start(["codegen", "beaver", "--out", "c"], tmp_path) for _ in range(2)]
    results = [(p.communicate(timeout=120), p.returncode) for p in procs]
    statuses = sorted(status for _, status in results)
    assert statuses == [0, 2], results
    message = next(err.decode() for (_, err), status in results if status == 2)
    assert "another ocp codegen is writing" in message or "is not empty" in message
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c"]


def test_force_replaces_a_generation_as_one_folder_and_keeps_own_files(tmp_path):
    out = tmp_path / "c"
    ocp.codegen("beaver", out, example=True)
    (out / "notes.txt").write_text("mine")
    inode = out.stat().st_ino
    ocp.codegen("beaver", out, force=True)
    assert out.stat().st_ino != inode, "a new folder, renamed in"
    assert (out / "notes.txt").read_text() == "mine"
    assert not (out / "main.c").exists(), "the old generation's files do not survive"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c"]


# --------------------------------------------------------------------------------------------------
# the machinery: limits, strict JSON, atomic files


def test_every_ipopt_solve_has_a_wall_clock_limit():
    from ocp.core.limits import MANEUVER_WALL_TIME_S, TRIM_WALL_TIME_S
    from ocp.steady.problem import IPOPT_OPTIONS

    assert IPOPT_OPTIONS["ipopt.max_wall_time"] == TRIM_WALL_TIME_S
    from ocp.maneuvers.nlp import ManeuverNLP

    source = Path(sys.modules[ManeuverNLP.__module__].__file__).read_text()
    assert "MANEUVER_WALL_TIME_S" in source and MANEUVER_WALL_TIME_S > 0


def test_json_output_is_strict_and_names_what_was_not_finite():
    from ocp.core.files import json_text

    text = json_text({"a": math.nan, "b": [1.0, math.inf], "c": {"d": np.float64(-np.inf)}})
    data = parse_json(text)
    assert data["a"] is None and data["b"] == [1.0, None] and data["c"]["d"] is None
    assert data["non_finite"] == ["a", "b[1]", "c.d"]


def test_json_is_indented_unless_it_is_large_and_numpy_values_are_plain_numbers():
    from ocp.core.files import COMPACT_ABOVE, json_text

    small = {"a": np.float64(1.5), "b": np.arange(3), "c": np.int64(7), "d": (np.bool_(True), 2.0)}
    text = json_text(small)
    assert "\n  " in text and parse_json(text) == {"a": 1.5, "b": [0, 1, 2], "c": 7, "d": [True, 2.0]}
    large = {"points": [{"x": float(k), "y": [0.25] * 8} for k in range(COMPACT_ABOVE // 40)]}
    text = json_text(large)
    assert "\n" not in text and parse_json(text) == large
    large["points"][3]["y"][2] = math.nan  # large and not finite: still strict, still named
    data = parse_json(json_text(large))
    assert data["points"][3]["y"][2] is None and data["non_finite"] == ["points[3].y[2]"]


def test_a_failed_atomic_write_leaves_nothing(tmp_path):
    from ocp.core.files import atomic_path, atomic_write_text, check_writable

    target = tmp_path / "out.csv"
    check_writable(target, "--csv")
    assert not target.exists(), "checking does not create the file"
    with pytest.raises(RuntimeError), atomic_path(target) as temporary:
        temporary.write_text("half")
        raise RuntimeError("interrupted")
    assert list(tmp_path.iterdir()) == []
    atomic_write_text(target, "old\n")
    with pytest.raises(KeyboardInterrupt), atomic_path(target) as temporary:
        temporary.write_text("new, half")
        raise KeyboardInterrupt
    assert target.read_text() == "old\n" and [p.name for p in tmp_path.iterdir()] == ["out.csv"]


def test_the_sweep_api_keeps_partial_results_on_interrupt(monkeypatch, tmp_path):
    from ocp.steady import batch, sweeping

    monkeypatch.setenv("OCP_COMPILED_TRIM", "0")  # the Python path (the compiled one: next test)
    calls = []
    real = batch.finish

    def interrupted_after_two(model, prepared, newton, method="auto"):
        calls.append(prepared.cond)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(model, prepared, newton, method)

    monkeypatch.setattr(batch, "finish", interrupted_after_two)
    with pytest.raises(sweeping.SweepInterrupted) as info:
        ocp.sweep("beaver", grid={"speed": [40.0, 42.0, 44.0, 46.0]})
    partial = info.value.result
    assert len(calls) == 3, "the interrupted point is not retried, the sweep does not go on"
    assert [v["speed"] for v in partial.grid_values] == [40.0, 42.0]
    assert partial.complete is False and partial.to_dict()["planned_points"] == 4
    assert isinstance(info.value, KeyboardInterrupt)
    assert partial.not_computed() == [{"speed": 44.0}, {"speed": 46.0}]
    partial.to_csv(tmp_path / "partial.csv")
    with (tmp_path / "partial.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [(r["speed [m/s]"], r["status"]) for r in rows] == [
        ("40.0", rows[0]["status"]),
        ("42.0", rows[1]["status"]),
        ("44.0", "not_computed"),
        ("46.0", "not_computed"),
    ]
    assert rows[0]["status"] != "not_computed" and rows[2]["state.alpha [rad]"] == ""


def test_the_sweep_api_keeps_partial_results_on_interrupt_on_the_compiled_path(monkeypatch):
    from ocp.steady import compiled_batch, sweeping

    monkeypatch.setenv("OCP_COMPILED_TRIM", "1")
    calls = []
    real = compiled_batch._judged

    def interrupted_in_the_second_block(model, kind, fast, conditions, *solved):
        calls.append(len(conditions))
        if len(calls) == 2:
            raise KeyboardInterrupt
        points = real(model, kind, fast, conditions, *solved)
        assert all(point is not None and point.compiled for point in points)
        return points

    monkeypatch.setattr(compiled_batch, "_judged", interrupted_in_the_second_block)
    from ocp.steady.batch import BLOCK

    speeds = list(np.linspace(40.0, 47.0, BLOCK + 8))  # two blocks: BLOCK points and 8
    with pytest.raises(sweeping.SweepInterrupted) as info:
        ocp.sweep("beaver", grid={"speed": speeds})
    partial = info.value.result
    assert calls == [BLOCK, 8], "the interrupted block is not retried, the sweep does not go on"
    assert [v["speed"] for v in partial.grid_values] == speeds[:BLOCK]
    assert all(p.compiled for p in partial.points) and partial.complete is False


def test_a_sweep_result_is_strict_json():
    from ocp.core.files import json_text

    result = ocp.sweep("beaver", grid={"speed": [45.0]})
    data = parse_json(json_text(result.to_dict()))
    assert data["complete"] is True and data["interrupted"] is False


def test_a_signal_while_a_sweep_writes_its_outputs_waits_until_they_are_whole(tmp_path, capsys, monkeypatch):
    from ocp.cli.app import main
    from ocp.steady.sweeping import SweepResult

    write_csv = SweepResult.to_csv

    def signalled_while_writing(self, path):
        os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C just as the sweep has finished
        return write_csv(self, path)

    monkeypatch.setattr(SweepResult, "to_csv", signalled_while_writing)
    csv_path = tmp_path / "out.csv"
    code = main(["sweep", "beaver", "--speed", "40,45", "--csv", str(csv_path), "--json", "--quiet"])
    out, err = capsys.readouterr()
    assert code == 130 and "ocp: interrupted" in err
    data = parse_json(out)  # the whole JSON, then the interrupt
    assert data["complete"] is True and data["points"] == 2
    assert len(csv_path.read_text().splitlines()) == 3


def test_a_second_signal_while_a_sweep_writes_its_outputs_stops_it_at_once(tmp_path, capsys, monkeypatch):
    from ocp.cli.app import main
    from ocp.steady.sweeping import SweepResult

    def signalled_twice(self, path):
        os.kill(os.getpid(), signal.SIGINT)  # held: the outputs would be finished
        os.kill(os.getpid(), signal.SIGINT)  # pressed again: stop now
        raise AssertionError("the second signal did not stop the write")

    monkeypatch.setattr(SweepResult, "to_csv", signalled_twice)
    code = main(
        ["sweep", "beaver", "--speed", "40,45", "--csv", str(tmp_path / "out.csv"), "--json", "--quiet"]
    )
    out, err = capsys.readouterr()
    assert code == 130 and "ocp: interrupted" in err and "Traceback" not in err
    assert out == "" and not list(tmp_path.iterdir())  # nothing half-written


def test_a_signal_while_a_command_prints_its_json_waits_until_it_is_whole(tmp_path, capsys, monkeypatch):
    import io

    from ocp.cli import common
    from ocp.cli.app import main

    class SignalledStdout(io.StringIO):
        def write(self, text):
            os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C as the JSON goes out
            half = len(text) // 2
            return super().write(text[:half]) + super().write(text[half:])

    stdout = SignalledStdout()
    monkeypatch.setattr(common.sys, "stdout", stdout)
    code = main(["trim", "beaver", "--speed", "45", "--json"])
    assert code == 130
    assert parse_json(stdout.getvalue())["success"] is True  # the whole JSON, then the interrupt


@pytest.mark.parametrize(
    "argv",
    [["trim", "beaver", "--speed", "45"], ["models", "beaver"], ["models"]],
    ids=["trim", "model card", "models"],
)
def test_a_signal_while_a_command_prints_its_text_report_waits_until_it_is_whole(monkeypatch, argv):
    import io

    from ocp.cli import common
    from ocp.cli.app import main

    class SignalledStdout(io.StringIO):
        def write(self, text):
            os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C as the report goes out
            half = len(text) // 2
            return super().write(text[:half]) + super().write(text[half:])

    whole = io.StringIO()
    monkeypatch.setattr(common.sys, "stdout", whole)
    assert main(argv) == 0
    stdout = SignalledStdout()
    monkeypatch.setattr(common.sys, "stdout", stdout)
    assert main(argv) == 130
    # the whole report, then the interrupt (its solve time apart)
    untimed = [re.sub(r"[\d.]+ (ms|us|s)\b", "TIME", out.getvalue()) for out in (stdout, whole)]
    assert untimed[0] == untimed[1] != ""
