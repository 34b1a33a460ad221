"""Every public function or method that takes ``**kwargs`` refuses an unknown keyword with
``UnknownNameError`` naming it (a misspelled option silently ignored, or a bare ``TypeError``, is a
bug), in the way python-control tests its keyword arguments."""

from __future__ import annotations

import inspect

import pytest

import ocp
from ocp.core.errors import UnknownNameError
from ocp.maneuvers.phase import Phase


def _takes_kwargs(f) -> bool:
    try:
        params = inspect.signature(f).parameters.values()
    except (TypeError, ValueError):
        return False
    return any(p.kind is p.VAR_KEYWORD for p in params)


def public_kwargs_callables() -> set[str]:
    """``name`` or ``Class.method`` of everything public in ``ocp`` that takes ``**kwargs``."""
    found = set()
    for name in ocp.__all__:
        obj = getattr(ocp, name)
        if inspect.isclass(obj):
            for member, f in inspect.getmembers(obj, inspect.isfunction):
                if (not member.startswith("_") or member == "__init__") and _takes_kwargs(f):
                    found.add(f"{name}.{member}")
        elif callable(obj) and _takes_kwargs(obj):
            found.add(name)
    for member, f in inspect.getmembers(Phase, inspect.isfunction):
        if not member.startswith("_") and _takes_kwargs(f):
            found.add(f"Phase.{member}")
    return found


@pytest.fixture(scope="module")
def calls(beaver):
    point = ocp.trim(beaver, 45.0)
    maneuver = ocp.Maneuver(beaver)
    phase = maneuver.add_phase("a", duration=(1.0, 10.0), intervals=2)
    variable = beaver.states["V"]
    return {
        "load_model": lambda: ocp.load_model("beaver", bogus_option=1.0),
        "Model.__init__": lambda: type(beaver)(bogus_option=1.0),
        "trim": lambda: ocp.trim(beaver, 45.0, bogus_option=0.0),
        "sweep": lambda: ocp.sweep(beaver, {"speed": [45.0]}, bogus_option=0.0),
        "Variable.with_": lambda: variable.with_(bogus_option=1.0),
        "Phase.bounds": lambda: phase.bounds(bogus_option=(0.0, 1.0)),
        "Phase.initial": lambda: phase.initial(bogus_option=1.0),
        "Phase.final": lambda: phase.final(bogus_option=1.0),
        "Phase.rate_limits": lambda: phase.rate_limits(bogus_option=1.0),
        "ManeuverSolution.replan": lambda: ocp.ManeuverSolution.replan(None, {"V": 50.0}, bogus_option=1.0),
        "_point": point,
    }


def test_every_kwargs_callable_is_covered(calls):
    assert public_kwargs_callables() <= set(calls), public_kwargs_callables() - set(calls)


@pytest.mark.parametrize(
    "name",
    ["load_model", "Model.__init__", "trim", "sweep", "Variable.with_", "Phase.bounds", "Phase.initial",
     "Phase.final", "Phase.rate_limits", "ManeuverSolution.replan"],
)  # fmt: skip
def test_an_unknown_keyword_is_an_unknown_name_error(calls, name):
    if name not in public_kwargs_callables():
        pytest.skip(f"{name} no longer takes **kwargs")
    with pytest.raises(UnknownNameError, match="bogus_option"):
        calls[name]()


def test_the_sweep_misspelling_of_the_issue(beaver):
    with pytest.raises(UnknownNameError, match="altitud"):
        ocp.sweep(beaver, {"speed": [45.0]}, altitud=0)
