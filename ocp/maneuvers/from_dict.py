"""Build a :class:`~ocp.maneuvers.problem.Maneuver` from a plain dict, as parsed from a TOML scenario.

Schema (every key optional unless marked; numbers are SI, or strings with a unit such as ``"20km"``,
``"8deg"``, ``"250kt"``, ``"30deg/s"``, parsed by :func:`ocp.core.units.parse_quantity` against the
variable's unit; ``"inf"`` / ``"-inf"``, or TOML's own ``inf`` / ``-inf``, for an open side of a range)::

    parameters = {mass = 2200}             # model parameter overrides
    scales = {h = "5km", time = 100}       # nominal magnitudes for scaling, by name
    t0 = 0                                 # start time of the first phase, s
    objective = "time"                     # or a table, or a list of tables (summed):
    #   {kind = "time" | "fuel" | "control_effort" | "final" | "integral",
    #    name = "h" (final, integral), sense = "minimize" | "maximize", weight = 1.0,
    #    phase = "climb", mass = "mass" (fuel), weights = {elevator = 1} (control_effort),
    #    reference = {elevator = -0.02} or "trim point name" (control_effort)}

    [mesh]                                 # defaults for every phase
    intervals = 10
    degree = 3
    transcription = "lgr"                  # or "trapezoidal"

    [solve]                                # keyword arguments of Maneuver.solve
    refine = true
    tolerance = 1e-6                       # also max_refinements, max_degree, max_intervals,
                                           # max_iterations, solver_tolerance, hessian,
                                           # on_failure, resimulate, expand
    regularization = 1e-4                  # weight of the control-rate penalty (0: none)

    [[phases]]                             # at least one
    name = "climb"
    duration = [50, 400]                   # required: seconds, "5min", or [lower, upper] (free)
    duration_guess = 350
    intervals = 20                         # degree, transcription: as [mesh]
    start = "cruise"                       # a trim point name (given to maneuver_from_dict)
    end = "cruise"
    initial = {V = "135.964m/s", h = 100, gamma = 0}   # number, [lower, upper], or "free"
    final = {h = "20km", mach = 1.0}
    bounds = {h = [0, "20km"], alpha = ["-8deg", "8deg"], mach = [0.1, 1.8]}
    rate_limits = {elevator = "30deg/s"}   # symmetric, or [lower, upper]
    link = "all"                           # or a list of state names
    link_controls = "all"                  # controls continuous from the previous phase: "none" or a list
    control_continuity = false
    guess = {method = "auto", states = {h = [100, 20000]}, controls = {alpha = "2deg"}}

Unknown keys raise :class:`ocp.core.errors.ScenarioError` naming the key and the allowed ones; unknown
variable names raise :class:`ocp.core.errors.UnknownNameError` listing the model's names.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping

from ocp.core.errors import InputError, ScenarioError, UnknownNameError, shorten
from ocp.core.model import Model
from ocp.core.units import parse_quantity
from ocp.maneuvers.problem import Maneuver
from ocp.maneuvers.regularization import check_weight

TOP_KEYS = ("parameters", "scales", "t0", "objective", "mesh", "solve", "phases")
MESH_KEYS = ("intervals", "degree", "transcription")
PHASE_KEYS = (
    "name",
    "duration",
    "duration_guess",
    *MESH_KEYS,
    "start",
    "end",
    "initial",
    "final",
    "bounds",
    "rate_limits",
    "link",
    "control_continuity",
    "link_controls",
    "guess",
)
GUESS_KEYS = ("method", "states", "controls")
OBJECTIVE_KEYS = ("kind", "name", "sense", "weight", "phase", "mass", "weights", "reference")
OBJECTIVE_KINDS = ("time", "fuel", "control_effort", "final", "integral")
SENSES = ("minimize", "maximize")
SOLVE_KEYS = (
    "refine",
    "tolerance",
    "max_refinements",
    "max_degree",
    "max_intervals",
    "max_iterations",
    "solver_tolerance",
    "hessian",
    "on_failure",
    "resimulate",
    "expand",
    "accuracy",
    "max_time",
    "regularization",
    "continuation",
)
FREE = ("free", "none")
OPEN = {"inf": math.inf, "+inf": math.inf, "-inf": -math.inf}


def _check_keys(table, allowed, where: str) -> dict:
    if not isinstance(table, Mapping):
        raise ScenarioError(f"{where} must be a table, got {type(table).__name__}")
    for key in table:
        if key not in allowed:
            raise ScenarioError(f"unknown key '{shorten(key)}' in {where}; allowed: {', '.join(allowed)}")
    return dict(table)


def _unit(model: Model, name: str) -> str:
    for schema in (model.states, model.controls, model.outputs, model.parameters):
        if name in schema:
            return schema[name].unit
    allowed = model.state_names + model.control_names + model.output_names
    raise UnknownNameError("state, control or output", name, allowed)


def _quantity(text, unit: str | None, what: str) -> float:
    if isinstance(text, str) and text.strip().lower() in OPEN:
        return OPEN[text.strip().lower()]
    if isinstance(text, float) and math.isinf(text):  # TOML's own inf, as "inf"
        return text
    if isinstance(text, bool) or not isinstance(text, int | float | str):
        raise ScenarioError(f"{what}: expected a number or a quantity string, got {shorten(text)}")
    return parse_quantity(text, unit, what=what)


def _value(text, unit, what: str):
    """A number, a [lower, upper] pair, or "free" (None)."""
    if isinstance(text, str) and text.strip().lower() in FREE:
        return None
    if isinstance(text, list | tuple):
        if len(text) != 2:
            raise ScenarioError(f"{what}: a range is [lower, upper], got {shorten(text)}")
        return tuple(_quantity(t, unit, what) for t in text)
    return _quantity(text, unit, what)


def _named(model: Model, table, where: str, rate: bool = False) -> dict:
    if not isinstance(table, Mapping):
        raise ScenarioError(f"{where} must be a table of name = value")
    out = {}
    for name, text in table.items():
        unit = _unit(model, name)
        if rate:
            unit = f"{unit}/s"
        out[name] = _value(text, unit, f"{where}.{name}")
    return out


def actuated_model(model: Model, table) -> Model:
    """``model`` with the actuators of a task's ``actuators`` table (name = { time_constant = "50ms",
    rate_limit = "60deg/s" }), or ``model`` itself when there is none."""
    if table is None:
        return model
    from ocp.maneuvers.actuators import with_actuators

    specs = {}
    for name, spec in _check_keys(table, model.control_names, "actuators").items():
        spec = _check_keys(spec, ("time_constant", "rate_limit"), f"actuators.{name}")
        if "time_constant" not in spec:
            raise ScenarioError(f'actuators.{name} needs a time_constant (e.g. "50ms")')
        unit = model.controls[name].unit
        specs[name] = {
            "time_constant": _quantity(spec["time_constant"], "s", f"actuators.{name}.time_constant")
        }
        if "rate_limit" in spec:
            specs[name]["rate_limit"] = _quantity(
                spec["rate_limit"], f"{unit}/s", f"actuators.{name}.rate_limit"
            )
    if not specs:
        raise ScenarioError(
            'actuators: name at least one control, e.g. { elevator = { time_constant = "50ms" } }'
        )
    try:
        return with_actuators(model, specs)
    except InputError as exc:
        raise ScenarioError(str(exc)) from None


def _trim(trim_points: Mapping, name, where: str):
    if not isinstance(name, str) or name not in trim_points:
        raise UnknownNameError(f"trim point ({where})", str(name), sorted(trim_points))
    return trim_points[name]


def maneuver_from_dict(model: Model, table: Mapping, trim_points: Mapping | None = None) -> Maneuver:
    """The maneuver declared by ``table`` (see the module docstring). ``trim_points`` maps the names
    used by ``start``, ``end`` and ``reference`` to trim points (objects with ``.state`` and
    ``.controls`` dicts). The ``[solve]`` table is returned as ``problem.solve_options``, to be
    passed as ``problem.solve(**problem.solve_options)``."""
    table = _check_keys(table, TOP_KEYS, "the maneuver table")
    trim_points = dict(trim_points or {})
    params = {
        n: _quantity(v, model.parameters[n].unit if n in model.parameters else None, f"parameters.{n}")
        for n, v in _check_keys(table.get("parameters", {}), model.parameter_names, "[parameters]").items()
    }
    scales = {}
    for n, v in _check_keys(table.get("scales", {}), [*model.state_names, *model.control_names,
                            *model.output_names, "time"], "[scales]").items():  # fmt: skip
        scales[n] = _quantity(v, "s" if n == "time" else _unit(model, n), f"scales.{n}")
    problem = Maneuver(model, parameters=params, scales=scales, t0=_quantity(table.get("t0", 0.0), "s", "t0"))
    mesh = _check_keys(table.get("mesh", {}), MESH_KEYS, "[mesh]")
    phases = table.get("phases")
    if not isinstance(phases, list) or not phases:
        raise ScenarioError("the maneuver needs a [[phases]] list with at least one phase")
    for i, raw in enumerate(phases):
        _phase(problem, model, _check_keys(raw, PHASE_KEYS, f"[[phases]] #{i + 1}"), mesh, trim_points, i)
    objective = table.get("objective")
    if objective is None:
        raise ScenarioError('the maneuver needs an objective (e.g. objective = "time")')
    for entry in objective if isinstance(objective, list) else [objective]:
        _objective(problem, model, {"kind": entry} if isinstance(entry, str) else entry, trim_points)
    problem.solve_options = dict(_check_keys(table.get("solve", {}), SOLVE_KEYS, "[solve]"))
    if "regularization" in problem.solve_options:  # a property of the problem, not of one solve
        try:
            problem.regularization = check_weight(problem.solve_options.pop("regularization"))
        except InputError as exc:
            raise ScenarioError(f"[solve] regularization: {exc}") from None
    if isinstance(problem.solve_options.get("max_time"), str):  # a duration with its unit, "10min"
        problem.solve_options["max_time"] = parse_quantity(
            problem.solve_options["max_time"], "s", what="[solve] max_time"
        )
    return problem


def _phase(problem: Maneuver, model: Model, t: dict, mesh: dict, trim_points, index: int) -> None:
    name = t.get("name", f"phase{index + 1}")
    if not isinstance(name, str) or not name:
        raise ScenarioError(f"[[phases]] #{index + 1}: name must be a non-empty text, got {shorten(name)}")
    where = f"phase '{shorten(name)}'"
    if "duration" not in t:
        raise ScenarioError(f"{where}: 'duration' is required (seconds or [lower, upper])")
    duration = _value(t["duration"], "s", f"{where}.duration")
    settings = {k: t.get(k, mesh.get(k)) for k in MESH_KEYS if k in t or k in mesh}
    link = t.get("link", "all")
    if link != "all" and not (isinstance(link, list) and all(isinstance(n, str) for n in link)):
        raise ScenarioError(f'{where}.link: give "all" or a list of state names, got {shorten(link)}')
    link_controls = t.get("link_controls", "all")
    if link_controls not in ("all", "none") and not (
        isinstance(link_controls, list) and all(isinstance(n, str) for n in link_controls)
    ):
        raise ScenarioError(
            f'{where}.link_controls: give "all", "none" or a list of control names, got {shorten(link_controls)}'
        )
    continuity = t.get("control_continuity", False)
    if not isinstance(continuity, bool):
        raise ScenarioError(f"{where}.control_continuity: expected true or false, got {shorten(continuity)}")
    phase = problem.add_phase(
        name,
        duration=duration,
        duration_guess=None
        if "duration_guess" not in t
        else _quantity(t["duration_guess"], "s", "duration_guess"),
        link=link,
        control_continuity=continuity,
        link_controls=link_controls,
        **settings,
    )
    if "start" in t:
        phase.initial(_trim(trim_points, t["start"], f"{where}.start"))
    if "end" in t:
        phase.final(_trim(trim_points, t["end"], f"{where}.end"))
    phase.initial(**_named(model, t.get("initial", {}), f"{where}.initial"))
    phase.final(**_named(model, t.get("final", {}), f"{where}.final"))
    phase.bounds(**_named(model, t.get("bounds", {}), f"{where}.bounds"))
    phase.rate_limits(**_named(model, t.get("rate_limits", {}), f"{where}.rate_limits", rate=True))
    if "guess" in t:
        g = _check_keys(t["guess"], GUESS_KEYS, f"{where}.guess")
        phase.guess(
            method=g.get("method", "auto"),
            states=_named(model, g.get("states", {}), f"{where}.guess.states"),
            controls=_named(model, g.get("controls", {}), f"{where}.guess.controls"),
        )


def _objective(problem: Maneuver, model: Model, entry, trim_points) -> None:
    e = _check_keys(entry, OBJECTIVE_KEYS, "an objective entry")
    kind = e.get("kind")
    if not isinstance(kind, str) or kind not in OBJECTIVE_KINDS:
        raise UnknownNameError("objective kind", shorten(str(kind)), list(OBJECTIVE_KINDS))
    sense = e.get("sense", "minimize")
    if not isinstance(sense, str) or sense not in SENSES:
        raise UnknownNameError("objective sense", str(sense), list(SENSES))
    weight = _quantity(e.get("weight", 1.0), None, "objective weight")  # above zero: the term checks it
    phase = e.get("phase")
    extra = [
        k
        for k in e
        if k
        not in {
            "time": (),
            "fuel": ("mass",),
            "control_effort": ("weights", "reference"),
            "final": ("name",),
            "integral": ("name",),
        }[kind]
        and k not in ("kind", "sense", "weight", "phase")
    ]
    if extra:
        raise ScenarioError(f"objective kind '{kind}' takes no key '{extra[0]}'")
    if kind in ("time", "fuel") and phase is not None:
        raise ScenarioError(f"objective kind '{kind}' spans the whole maneuver; remove 'phase'")
    if kind == "time":
        problem.minimize_time(weight)
    elif kind == "fuel":
        problem.minimize_fuel(e.get("mass", "mass"), weight)
    elif kind == "control_effort":
        reference = e.get("reference")
        if isinstance(reference, str):
            point = _trim(trim_points, reference, "objective reference")
            reference = dict(model.adapt_point(point).controls)  # actuators: the commands' values
        elif reference is not None:
            reference = _named(model, reference, "objective.reference")
        problem.minimize_control_effort(e.get("weights"), weight, phase, reference)
    else:
        if "name" not in e:
            raise ScenarioError(f"objective kind '{kind}' needs 'name' (a state, control or output)")
        if kind == "final":
            problem.minimize_final(e["name"], weight, phase)
        else:
            problem.minimize_integral(e["name"], weight, phase)
    if sense == "maximize":  # the term as declared (its weight checked), then its sign turned
        term = problem.objective[-1]
        problem.objective[-1] = dataclasses.replace(term, weight=-term.weight)
