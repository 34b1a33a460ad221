"""``ocp codegen MODEL --out DIR ...``: write a model's dynamics as C, optionally compiled, with an
example program; or with ``--fmu`` package it as an FMU."""

from __future__ import annotations

from ocp.cli.common import parse_assignments, positive_seconds, print_json, print_text
from ocp.cli.condition_args import add_condition_arguments, condition_from_args, condition_given
from ocp.core.errors import InputError


def add_parser(sub) -> None:
    p = sub.add_parser(
        "codegen",
        help="write the dynamics, Jacobian, outputs and RK4 step as C",
        description=(
            "Write <model>.c/.h with <model>_dynamics, _jacobian, _outputs and _rk4_step (CasADi calling "
            "convention, reentrant, no allocation), <model>_names.h with index macros, units and "
            "parameter defaults, and a JSON manifest. --compile builds lib<model>.so with $CC (default "
            "cc) and checks it against CasADi; --example adds main.c and a Makefile. --fmu writes an FMU "
            "instead (FMI 2.0 or 3.0, Model Exchange and Co-Simulation). The trim-condition flags "
            "(--speed, --altitude, ... as 'ocp trim' takes them) choose the trim that the example, or "
            "the FMU's start values, start from."
        ),
    )
    p.add_argument("model", help="model name (see 'ocp models')")
    p.add_argument(
        "--out",
        metavar="DIR|FILE.fmu",
        help="output folder (new or empty, or use --force); with --fmu the .fmu file (default <model>.fmu)",
    )
    p.add_argument(
        "--set",
        nargs="+",
        action="extend",
        metavar="PARAM=VALUE",
        help="parameter defaults written to the names header and the example (SI, or with a unit)",
    )
    p.add_argument(
        "--dt", default="0.01", help="RK4 step of the names header and the example, s (default 0.01)"
    )
    p.add_argument("--compile", action="store_true", help="build DIR/lib<model>.so with $CC and check it")
    p.add_argument(
        "--example",
        action="store_true",
        help="add main.c and a Makefile (simulation from a trim point, --bench)",
    )
    p.add_argument(
        "--state",
        nargs="+",
        action="extend",
        metavar="NAME=VALUE",
        help="the example's initial state instead of the trim (SI, or with a unit: 45m/s, 2000ft, 5deg)",
    )
    p.add_argument(
        "--control", nargs="+", action="extend", metavar="NAME=VALUE", help="the example's constant controls"
    )
    p.add_argument(
        "--trim",
        action="store_true",
        help="add the trim solver <model>_trim(condition, p) -> (x, u, status, residual), checked against "
        "ocp.trim with --compile and timed by the example's --bench; with --fmu: start values from a trim",
    )
    p.add_argument("--fmu", action="store_true", help="write an FMU (a .fmu archive) instead of a C folder")
    p.add_argument("--fmi-version", choices=("2", "3"), default="2", help="FMI version of --fmu (default 2)")
    p.add_argument(
        "--kind",
        choices=("me", "cs", "both"),
        default="both",
        help="--fmu: Model Exchange, Co-Simulation or both (default both)",
    )
    p.add_argument(
        "--duration", default="10", help="--fmu: the default experiment's stop time, s (default 10)"
    )
    add_condition_arguments(p, skip=("parameters",))
    p.add_argument(
        "--force",
        action="store_true",
        help="write into a non-empty folder, replacing the earlier generation (your own files in it are kept)",
    )
    p.add_argument("--json", action="store_true", help="print what was written as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from ocp.ccode.generate import codegen
    from ocp.core.registry import load_model

    dt = positive_seconds(args.dt, "--dt")
    if not args.fmu:
        for flag, given in (("--fmi-version", args.fmi_version != "2"), ("--kind", args.kind != "both"),
                            ("--duration", args.duration != "10")):  # fmt: skip
            if given:
                raise InputError(f"{flag} is an option of --fmu; add --fmu to write an FMU")
        if args.out is None:
            raise InputError("give the output folder: --out DIR")
    else:
        for flag, given in (
            ("--compile", args.compile),
            ("--example", args.example),
            ("--force", args.force),
        ):
            if given:
                raise InputError(f"{flag} is for C folders; --fmu builds, checks and writes one .fmu file")
    model = load_model(args.model)
    params = parse_assignments(args.set, model.parameters, "--set")
    if params:
        model = load_model(args.model, **params)
    state = parse_assignments(args.state, model.states, "--state") if args.state else None
    controls = parse_assignments(args.control, model.controls, "--control") if args.control else None
    point = _trim_point(args, model, params)
    if args.fmu:
        return _write_fmu(args, model, dt, point, state, controls, params)
    if point is not None and not args.example:
        raise InputError("the trim-condition flags choose the operating point of --example or --fmu; add one")
    result = codegen(
        model,
        args.out,
        dt=dt,
        compile=args.compile,
        example=args.example,
        force=args.force,
        state=state,
        controls=controls,
        trim=point,
        trim_solver=args.trim,
    )
    if args.json:
        print_json(result.to_dict())
    else:
        print_text(result.report())
    return 0


def _trim_point(args, model, params):
    """The trim at the condition flags (with --fmu also at the default condition for --trim), or None."""
    wanted = condition_given(args) or (args.fmu and args.trim)
    if not wanted:
        return None
    from ocp.core.errors import TrimError
    from ocp.steady.solver import trim

    kwargs, _ = condition_from_args(args, model)
    if params:
        kwargs["parameters"] = params
    try:
        point = trim(model, **kwargs)
    except TrimError as exc:
        raise InputError(f"the start trim failed: {exc}") from None
    if not point.success:
        raise InputError(f"the start trim failed ({point.status}): {point.message}")
    return point


def _write_fmu(args, model, dt, point, state, controls, params) -> int:
    from ocp.ccode.identifiers import c_identifier
    from ocp.fmu.export import export_fmu

    out = args.out if args.out is not None else f"{c_identifier(model.label).lower()}.fmu"
    result = export_fmu(
        model,
        out,
        fmi_version=int(args.fmi_version),
        kind=args.kind,
        dt=dt,
        trim=point,
        state=state,
        controls=controls,
        parameters=params or None,
        duration=positive_seconds(args.duration, "--duration"),
    )
    if args.json:
        print_json(result.to_dict())
    else:
        print_text(result.report())
    return 0
