"""``ocp trim MODEL [condition flags] [--verify SECONDS] [--json]``."""

from __future__ import annotations

from ocp.cli.common import positive_seconds, print_json, print_text
from ocp.cli.condition_args import add_condition_arguments, condition_from_args
from ocp.cli.verdict import add_strict_flag, exit_status
from ocp.core.errors import TrimError


def add_parser(sub) -> None:
    p = sub.add_parser("trim", help="trim a model at a steady flight condition")
    p.add_argument("model", help="model name (see 'ocp models')")
    add_condition_arguments(p)
    p.add_argument("--verify", metavar="SECONDS", help="simulate from the trim and report each state's drift")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_strict_flag(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from ocp.core.limits import check_time_grid
    from ocp.core.registry import load_model
    from ocp.steady.result import VERIFY_DT
    from ocp.steady.solver import trim

    verify = positive_seconds(args.verify, "--verify") if args.verify is not None else None
    if verify is not None:
        check_time_grid(verify, VERIFY_DT, "--verify", None)
    model = load_model(args.model)
    kwargs, _ = condition_from_args(args, model)
    try:
        point = trim(model, **kwargs)
    except TrimError as exc:
        if exc.trim_point is None:
            raise
        point = exc.trim_point
    if verify and point.success:
        point.verify(verify)
    if args.json:
        print_json(point.to_dict())
    else:
        print_text(point.report())
    return exit_status(point.success, point.within_envelope, args.strict, "trim", point.message)
