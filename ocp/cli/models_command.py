"""``ocp models [MODEL] [--json]``: the available models, or what one model is (its states,
controls, parameters and outputs with units, limits, defaults and valid ranges, and its sources)."""

from __future__ import annotations

from ocp.cli.common import print_json, print_text


def add_parser(sub) -> None:
    p = sub.add_parser(
        "models",
        help="list the available aircraft models, or describe one",
        description="Without MODEL: every registered model. With MODEL (a name, or name:option such as "
        "linear_aero:b747): its states, controls, parameters and outputs with units, limits, defaults and "
        "the range its data are valid for, and where its data come from.",
    )
    p.add_argument("model", nargs="?", help="a model to describe (see the list)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from ocp.core.registry import available_models

    if args.model is not None:
        from ocp.core.model_card import model_card, model_report
        from ocp.core.registry import load_model

        model = load_model(args.model)
        if args.json:
            print_json(model_card(model))
        else:
            print_text(model_report(model))
        return 0
    models = available_models()
    if args.json:
        print_json(models)
        return 0
    width = max(len(m["name"]) for m in models)
    lines = []
    for m in models:
        lines += [f"{m['name']:<{width}}  {m['description']}", f"{'':<{width}}  source: {m['source']}"]
    print_text(*lines, "\n'ocp models MODEL' describes one (states, controls, parameters, outputs, limits).")
    return 0
