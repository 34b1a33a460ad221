"""Aircraft models and their registry.

``ocp.load_model(name, **parameter_overrides)`` finds a model here or in a third-party package that
registers a factory under the entry-point group ``ocp.models`` (``name = "package.module:Class"``).
"""

from __future__ import annotations

import functools
import importlib
from importlib.metadata import entry_points

from ocp.errors import UnknownNameError
from ocp.model import Model

# name -> "module:Class"
BUILT_IN = {
    "beaver": "models.beaver:Beaver",
    "derivatives": "models.derivatives:DerivativeAircraft",
    "f16": "models.f16:F16",
    "f4_climb": "models.climb:ClimbVehicle",
}


@functools.cache
def _plugins() -> dict[str, str]:
    """Models that installed packages register under the entry-point group ``ocp.models``
    (scanned once per process: the scan reads every installed package's metadata)."""
    return {ep.name: ep.value for ep in entry_points(group="ocp.models")}


def _registry() -> dict[str, str]:
    return {**_plugins(), **BUILT_IN}


def model_names() -> list[str]:
    return sorted(_registry())


def model_class(name: str):
    reg = BUILT_IN if name in BUILT_IN else _registry()
    if name not in reg:
        raise UnknownNameError("model", name, sorted(reg))
    module_name, _, class_name = reg[name].partition(":")
    return getattr(importlib.import_module(module_name), class_name)


def load_model(name: str, **options) -> Model:
    """Build the model ``name``; keyword arguments are parameter overrides or model options
    (e.g. ``layout="quaternion"``)."""
    return model_class(name)(**options)
