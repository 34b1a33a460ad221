"""Aircraft flight dynamics and optimal control on CasADi.

One symbolic model ``f(x, u, p)`` per aircraft; from it trim, linearization, optimal maneuvers,
simulation and generated C code.
"""

from .codegen import CodegenResult, CompiledModel, codegen, load_compiled
from .errors import (
    CodegenError,
    InputError,
    ModelError,
    OcpError,
    ScenarioError,
    SolveError,
    TrimError,
    UnknownNameError,
)
from .linear import LinearModel, linearize
from .maneuver import Maneuver
from .maneuver_dict import maneuver_from_dict
from .mesh import Mesh
from .model import Model
from .modes import ModalAnalysis, Mode
from .simulate import SimulationResult, simulate
from .sweep import SweepResult, sweep
from .trajectory import ManeuverSolution
from .trim import TrimCondition, TrimPoint, trim
from .variables import Schema, Variable


def load_model(name: str, **options) -> Model:
    """The model registered as ``name`` (see ``ocp models``); keyword arguments override parameter
    defaults (SI units) or set options such as ``layout="quaternion"``."""
    from models import load_model as _load

    return _load(name, **options)


def available_models() -> list[dict]:
    """Name, one-line description and source of every registered model."""
    from models import model_class, model_names

    out = []
    for name in model_names():
        cls = model_class(name)
        out.append({"name": name, "description": cls.description, "source": cls.source})
    return out


__all__ = [
    "CodegenError",
    "CodegenResult",
    "CompiledModel",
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
    "linearize",
    "load_compiled",
    "load_model",
    "maneuver_from_dict",
    "simulate",
    "sweep",
    "trim",
]
