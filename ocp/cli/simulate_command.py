"""``ocp simulate MODEL --duration SECONDS ...``: integrate a model from a named state or from a
trim (``--from-trim`` with the flags of ``ocp trim``), with constant controls or test inputs
(``--input elevator=doublet:2deg:1s:1s``) added to them."""

from __future__ import annotations

from ocp.cli.common import (
    checked_plot_path,
    parse_assignments,
    positive_seconds,
    print_json,
    print_text,
    writable_path,
)
from ocp.cli.condition_args import add_condition_arguments, condition_from_args, condition_given
from ocp.core.errors import InputError


def add_parser(sub) -> None:
    p = sub.add_parser("simulate", help="simulate a model from a named initial state")
    p.add_argument("model", help="model name (see 'ocp models')")
    p.add_argument("--duration", required=True, type=str, help="seconds to simulate (e.g. 60 or 2min)")
    p.add_argument(
        "--state",
        nargs="+",
        action="extend",
        metavar="NAME=VALUE",
        help="initial state (SI, or with a unit: 45m/s, 2000ft, 5deg)",
    )
    p.add_argument("--control", nargs="+", action="extend", metavar="NAME=VALUE", help="constant controls")
    p.add_argument("--set", nargs="+", action="extend", metavar="PARAM=VALUE", help="model parameters")
    p.add_argument(
        "--from-trim",
        action="store_true",
        help="start from a trim at the condition the trim flags give (as 'ocp trim' takes them); "
        "--state and --control then change it",
    )
    p.add_argument(
        "--input",
        nargs="+",
        action="extend",
        metavar="CONTROL=KIND:ARGS",
        help="a test input added to a control: step:AMPLITUDE[:START], pulse:AMPLITUDE:START:WIDTH, "
        "doublet:AMPLITUDE:START:WIDTH, ramp:RATE[:START[:STOP]], sweep:AMPLITUDE:F0:F1:START:DURATION "
        "(amplitudes in the control's unit or with one, 2deg; times in s; frequencies in Hz)",
    )
    p.add_argument(
        "--controls-csv",
        metavar="FILE",
        help="control histories: a CSV with a time column and control columns ('elevator [deg]'), each value "
        "held until the next row; --input signals are added to them",
    )
    add_condition_arguments(p, skip=("parameters",))
    p.add_argument(
        "--method", choices=["cvodes", "rk4"], default="cvodes", help="integrator (default cvodes)"
    )
    p.add_argument("--dt", default="0.01", help="output and control step, s (default 0.01)")
    p.add_argument("--csv", help="write the time series to this CSV file")
    p.add_argument("--json", action="store_true", help="print the time series as JSON")
    p.add_argument("--plot", help="write a plot of the states to this PNG file")
    p.set_defaults(func=run)


def run(args) -> int:
    from ocp.core.limits import check_time_grid
    from ocp.core.registry import load_model
    from ocp.simulation.integration import simulate

    duration = positive_seconds(args.duration, "--duration")
    dt = positive_seconds(args.dt, "--dt")
    check_time_grid(duration, dt, "--duration", "--dt")
    csv_path = writable_path(args.csv, "--csv")
    plot_path = checked_plot_path(args.plot)
    model = load_model(args.model)
    state = parse_assignments(args.state, model.states, "--state")
    controls = parse_assignments(args.control, model.controls, "--control")
    params = parse_assignments(args.set, model.parameters, "--set")
    if args.from_trim:
        point = _trim(args, model, params)
        state = {**point.state, **state}
        controls = {**point.controls, **controls}
    elif condition_given(args):
        raise InputError("the trim flags (--speed, --altitude, ...) set the start of --from-trim; add it")
    if args.controls_csv:
        from ocp.simulation.inputs import from_csv

        controls = {**controls, **from_csv(args.controls_csv, model.controls)}
    controls = _with_inputs(model, controls, args.input)
    result = simulate(model, duration, state, controls, params, method=args.method, dt=dt)
    if csv_path:
        result.to_csv(csv_path)
    if plot_path:
        result.plot(plot_path)
    if args.json:
        print_json(result.to_dict())
    else:
        written = (("csv", csv_path), ("plot", plot_path))
        print_text(result.report(), *(f"{label}: {path}" for label, path in written if path))
    return 0


def _trim(args, model, params):
    from ocp.core.errors import TrimError
    from ocp.steady.solver import trim

    kwargs, _ = condition_from_args(args, model)
    if params:
        kwargs["parameters"] = params
    try:
        return trim(model, **kwargs)
    except TrimError as exc:
        raise InputError(f"--from-trim: {exc}") from None


def _with_inputs(model, controls: dict, specs) -> dict:
    """The controls with each ``--input CONTROL=KIND:ARGS`` added to its value (constant, or the
    trim's), as functions of time."""
    from ocp.simulation.inputs import parse_input

    out = dict(controls)
    seen = set()
    for item in specs or []:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not text.strip():
            raise InputError(
                f"--input: expected CONTROL=KIND:ARGS (e.g. elevator=doublet:2deg:1s:1s), got '{item}'"
            )
        var = model.controls[name]  # an unknown name is an error naming the controls
        if name in seen:
            raise InputError(f"--input: control '{name}' is given twice")
        seen.add(name)
        signal = parse_input(text, var.unit, f"--input {name}")
        base = out.get(name, var.default)
        out[name] = (
            (lambda b, sig: lambda t: b(t) + sig(t))(base, signal) if callable(base) else signal.on(base)
        )
    return out
