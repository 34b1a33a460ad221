"""The form of a model's equations that becomes C: for a model with ``indexed_lookups``, the same
equations built once more with MX symbols, so that its tables are looked up by index
(:mod:`ocp.physics.table_index`: O(1) per lookup instead of a sum over the table) in the generated
code; for any other model, its own Functions.

Both forms compute the same function with the same derivatives (checked against the model's own
Functions in the tests, and by every generation against CasADi). The indexed form is built twice:
in full (for the Jacobians) and for values only (:func:`ocp.physics.table_index.values_only`: two
breakpoints weighed per axis instead of three, the same values at a third fewer instructions), for
the functions that give values (dynamics, outputs, the RK4 step). The MX form serves generated code
only: CasADi's virtual machine evaluates the SX form faster, and SX cannot call it.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import casadi as ca

from ocp.core.cache import cached
from ocp.physics.table_index import values_only


@dataclass(frozen=True)
class GeneratedForm:
    """``dynamics(x, u, p) -> xdot``, ``outputs(x, u, p) -> y`` and ``dynamics_and_outputs`` (to
    differentiate), ``value_dynamics`` and ``value_outputs`` (the same values, for functions that
    are not differentiated), and the symbol type that calls them (``ca.MX`` for the indexed form,
    else the model's own)."""

    symbol_type: type
    dynamics: ca.Function
    outputs: ca.Function
    dynamics_and_outputs: ca.Function
    value_dynamics: ca.Function
    value_outputs: ca.Function
    indexed: bool


def generated_form(model) -> GeneratedForm:
    """The equations of ``model`` as generated C should evaluate them (see the module docstring)."""
    return cached(model, "generated_form", lambda: _build(model))


def _build(model) -> GeneratedForm:
    if not getattr(model, "indexed_lookups", False) or model.symbol_type is ca.MX:
        own = (model.dynamics, model.output_function)
        return GeneratedForm(model.symbol_type, *own, model.dynamics_and_outputs, *own, False)
    x, u, p, xdot, y = _mx_equations(model)
    with values_only():
        xv, uv, pv, xdot_v, y_v = _mx_equations(model)
    names, options = ["x", "u", "p"], {"cse": True}

    def function(suffix, inputs, outputs, labels):
        return ca.Function(f"{model.name}_{suffix}", inputs, outputs, names, labels, options)

    return GeneratedForm(
        ca.MX,
        function("dynamics", [x, u, p], [xdot], ["xdot"]),
        function("outputs", [x, u, p], [y], ["y"]),
        function("dynamics_outputs", [x, u, p], [xdot, y], ["xdot", "y"]),
        function("dynamics", [xv, uv, pv], [xdot_v], ["xdot"]),
        function("outputs", [xv, uv, pv], [y_v], ["y"]),
        True,
    )


def _mx_equations(model) -> tuple:
    """(x, u, p, xdot, y) of ``model`` in MX. The builders read the model's symbol type: a twin (the
    model's state without its built Functions, see Model.__getstate__) builds in MX, and the model
    itself is left as it is."""
    twin = copy.copy(model)
    twin.symbol_type = ca.MX
    return twin._symbolic
