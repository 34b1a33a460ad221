"""Aircraft flight dynamics and optimal control on CasADi.

One symbolic model ``f(x, u, p)`` per aircraft; from it trim, linearization, optimal maneuvers,
simulation and generated C code.

The names below are loaded on first use (``ocp.trim`` imports the trim modules and CasADi then), so
that ``import ocp`` and the start of the ``ocp`` command stay light.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

#: public name -> the module that defines it
_EXPORTS = {
    "CodegenError": "ocp.core.errors",
    "CodegenResult": "ocp.ccode.generate",
    "CompiledModel": "ocp.ccode.generate",
    "InputError": "ocp.core.errors",
    "LinearModel": "ocp.linear.linearization",
    "Maneuver": "ocp.maneuvers.problem",
    "ManeuverSolution": "ocp.maneuvers.solution",
    "Mesh": "ocp.maneuvers.mesh",
    "ModalAnalysis": "ocp.linear.modes",
    "Mode": "ocp.linear.modes",
    "Model": "ocp.core.model",
    "ModelError": "ocp.core.errors",
    "OcpError": "ocp.core.errors",
    "ScenarioError": "ocp.core.errors",
    "Schema": "ocp.core.variables",
    "SimulationResult": "ocp.simulation.integration",
    "SolveError": "ocp.core.errors",
    "SweepResult": "ocp.steady.sweeping",
    "TrimCondition": "ocp.steady.condition",
    "TrimError": "ocp.core.errors",
    "TrimPoint": "ocp.steady.result",
    "UnknownNameError": "ocp.core.errors",
    "Variable": "ocp.core.variables",
    "available_models": "ocp.core.registry",
    "codegen": "ocp.ccode.generate",
    "display_units": "ocp.core.display",
    "set_display_units": "ocp.core.display",
    "export_fmu": "ocp.fmu.export",
    "FmuResult": "ocp.fmu.export",
    "linearize": "ocp.linear.linearization",
    "load_compiled": "ocp.ccode.generate",
    "load_model": "ocp.core.registry",
    "maneuver_from_dict": "ocp.maneuvers.from_dict",
    "run_scenario": "ocp.scenario.loader",
    "simulate": "ocp.simulation.integration",
    "sweep": "ocp.steady.sweeping",
    "trim": "ocp.steady.solver",
}

__all__ = [
    "CodegenError",
    "CodegenResult",
    "CompiledModel",
    "FmuResult",
    "InputError",
    "LinearModel",
    "Maneuver",
    "ManeuverSolution",
    "Mesh",
    "ModalAnalysis",
    "Mode",
    "Model",
    "ModelError",
    "OcpError",
    "ScenarioError",
    "Schema",
    "SimulationResult",
    "SolveError",
    "SweepResult",
    "TrimCondition",
    "TrimError",
    "TrimPoint",
    "UnknownNameError",
    "Variable",
    "available_models",
    "codegen",
    "display_units",
    "export_fmu",
    "inputs",
    "linearize",
    "load_compiled",
    "load_model",
    "maneuver_from_dict",
    "run_scenario",
    "set_display_units",
    "simulate",
    "sweep",
    "trim",
]


#: public submodules, loaded on first use too: ``ocp.inputs.doublet(...)``
_SUBMODULES = {"inputs": "ocp.simulation.inputs"}


def __getattr__(name: str):
    if name in _SUBMODULES:
        value = importlib.import_module(_SUBMODULES[name])
        globals()[name] = value
        return value
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'ocp' has no attribute '{name}'")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS) | set(_SUBMODULES))


if TYPE_CHECKING:  # the same names, for type checkers and editors
    from ocp.ccode.generate import CodegenResult, CompiledModel, codegen, load_compiled
    from ocp.core.display import display_units, set_display_units
    from ocp.core.errors import (
        CodegenError,
        InputError,
        ModelError,
        OcpError,
        ScenarioError,
        SolveError,
        TrimError,
        UnknownNameError,
    )
    from ocp.core.model import Model
    from ocp.core.registry import available_models, load_model
    from ocp.core.variables import Schema, Variable
    from ocp.fmu.export import FmuResult, export_fmu
    from ocp.linear.linearization import LinearModel, linearize
    from ocp.linear.modes import ModalAnalysis, Mode
    from ocp.maneuvers.from_dict import maneuver_from_dict
    from ocp.maneuvers.mesh import Mesh
    from ocp.maneuvers.problem import Maneuver
    from ocp.maneuvers.solution import ManeuverSolution
    from ocp.scenario.loader import run_scenario
    from ocp.simulation import inputs
    from ocp.simulation.integration import SimulationResult, simulate
    from ocp.steady.condition import TrimCondition
    from ocp.steady.result import TrimPoint
    from ocp.steady.solver import trim
    from ocp.steady.sweeping import SweepResult, sweep
