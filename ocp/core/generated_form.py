"""The form of a model's equations that becomes C: for a model with ``indexed_lookups``, the same
equations built once more with MX symbols, so that its tables are looked up by index
(:mod:`ocp.physics.table_index`: O(1) per lookup instead of a sum over the table) in the generated
code; for any other model, its own Functions.

Both forms compute the same function with the same derivatives (checked against the model's own
Functions in the tests, and by every generation against CasADi). The MX form serves generated code
only: CasADi's virtual machine evaluates the SX form faster, and SX cannot call it.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import casadi as ca

from ocp.core.cache import cached


@dataclass(frozen=True)
class GeneratedForm:
    """``dynamics(x, u, p) -> xdot``, ``outputs(x, u, p) -> y`` and ``dynamics_and_outputs``, and
    the symbol type that calls them (``ca.MX`` for the indexed form, else the model's own)."""

    symbol_type: type
    dynamics: ca.Function
    outputs: ca.Function
    dynamics_and_outputs: ca.Function
    indexed: bool


def generated_form(model) -> GeneratedForm:
    """The equations of ``model`` as generated C should evaluate them (see the module docstring)."""
    return cached(model, "generated_form", lambda: _build(model))


def _build(model) -> GeneratedForm:
    if not getattr(model, "indexed_lookups", False) or model.symbol_type is ca.MX:
        return GeneratedForm(
            model.symbol_type, model.dynamics, model.output_function, model.dynamics_and_outputs, False
        )
    # the builders read the model's symbol type: a twin (the model's state without its built
    # Functions, see Model.__getstate__) builds in MX, and the model itself is left as it is
    twin = copy.copy(model)
    twin.symbol_type = ca.MX
    x, u, p, xdot, y = twin._symbolic
    names, options = ["x", "u", "p"], {"cse": True}

    def function(suffix, outputs, labels):
        return ca.Function(f"{model.name}_{suffix}", [x, u, p], outputs, names, labels, options)

    return GeneratedForm(
        ca.MX,
        function("dynamics", [xdot], ["xdot"]),
        function("outputs", [y], ["y"]),
        function("dynamics_outputs", [xdot, y], ["xdot", "y"]),
        True,
    )
