"""``ocp linearize MODEL [trim flags] [--outputs NAMES] [--class C] [--category K] [--json] [--plot DIR]``."""

from __future__ import annotations

from pathlib import Path

from ocp.cli.common import print_json, print_text
from ocp.cli.condition_args import add_condition_arguments, condition_from_args
from ocp.cli.verdict import add_strict_flag, exit_status
from ocp.core.errors import InputError, TrimError, shorten
from ocp.core.files import check_path_name


def add_parser(sub) -> None:
    p = sub.add_parser("linearize", help="linearize a model about a trim: A, B, C, D, modes, derivatives")
    p.add_argument("model", help="model name (see 'ocp models')")
    add_condition_arguments(p)
    p.add_argument("--outputs", nargs="+", action="extend", metavar="NAME",
                   help="outputs for C and D (names of the model's outputs; a,b,c or separate words)")  # fmt: skip
    p.add_argument(
        "--class", dest="aircraft_class", help="MIL-F-8785C aircraft class: I, II-C, II-L, III, IV"
    )
    p.add_argument("--category", help="MIL-F-8785C flight-phase category: A, B, C")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", metavar="DIR", help="write the s-plane and doublet-response figures here")
    add_strict_flag(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from ocp.core.registry import load_model
    from ocp.linear.analysis import analyse
    from ocp.linear.handling import check_class_and_category
    from ocp.steady.solver import trim

    model = load_model(args.model)
    kwargs, _ = condition_from_args(args, model)
    outputs = [name for item in (args.outputs or []) for name in item.split(",") if name]
    model.outputs.check_names(outputs)
    check_class_and_category(args.aircraft_class, args.category)
    if args.plot is not None:
        check_path_name(args.plot, "--plot", "folder", "give a folder, e.g. --plot figures")
        folder = Path(args.plot)
        if folder.exists() and not folder.is_dir():
            raise InputError(f"--plot '{shorten(str(folder))}' is a file; give a folder")
    try:
        point = trim(model, **kwargs)
    except TrimError as exc:
        if exc.trim_point is None:
            raise
        # nothing to linearize about: the failed trim is the result, as ocp trim prints it
        if args.json:
            print_json({"success": False, "within_envelope": None, "trim": exc.trim_point.to_dict()})
        else:
            print_text(exc.trim_point.report())
        return exit_status(False, False, args.strict, "trim", str(exc))
    result = analyse(model, point, outputs, args.aircraft_class, args.category)
    data = result.to_dict()
    if args.plot is not None:
        from ocp.linear.plots import write_plots

        data["plots"] = write_plots(result.linear, result.modes, args.plot, stem=f"{model.name}_linear")
    if args.json:
        print_json(data)
    else:
        print_text(result.report(), *(f"wrote {f}" for f in data.get("plots", [])))
    return exit_status(result.success, result.within_envelope, args.strict, "trim it linearizes about",
                       "the linear model has entries that are not finite")  # fmt: skip
