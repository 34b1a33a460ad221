"""Aircraft models and their registry.

``ocp.load_model(name, **parameter_overrides)`` finds a built-in model or one that an installed
package registers under the entry-point group ``ocp.models``::

    [project.entry-points."ocp.models"]
    my_glider = "my_glider.model:Glider"      # name = "module:Class", Class a subclass of Model

A plug-in may not take a built-in's name (``beaver``, ``f16``, ...), nor a name another plug-in
registered: loading such a name raises :class:`ModelError` naming both registrations (the built-in
stays importable from ``ocp.models``); other names are unaffected. ``ocp models`` lists the
conflict instead of the model.
"""

from __future__ import annotations

import functools
import importlib
import os
import warnings
from collections.abc import Mapping
from importlib.metadata import entry_points

import numpy as np

from ocp.core.errors import InputError, ModelError, UnknownNameError, UnknownParameterError, shorten
from ocp.core.model import Model

GROUP = "ocp.models"

# name -> "module:Class"
BUILT_IN = {
    "beaver": "ocp.models.beaver:Beaver",
    "f16": "ocp.models.f16:F16",
    "f4_climb": "ocp.models.climb:ClimbVehicle",
    "jsbsim": "ocp.jsbsim.model:JSBSimAircraft",
    "linear_aero": "ocp.models.derivatives:DerivativeAircraft",
}
# old name -> new name; the old name still loads, with a DeprecationWarning
RENAMED = {"derivatives": "linear_aero"}


@functools.cache
def _plugins() -> dict[str, list[tuple[str, str]]]:
    """``{name: [(value "module:Class", distribution name), ...]}`` of the entry-point group
    ``ocp.models`` (scanned once per process: the scan reads every installed package's metadata)."""
    found: dict[str, list[tuple[str, str]]] = {}
    for ep in entry_points(group=GROUP):
        dist = getattr(ep, "dist", None)
        found.setdefault(ep.name, []).append((ep.value, str(dist.name) if dist else "unknown"))
    return found


def _registry() -> dict[str, str]:
    return {**{name: entries[0][0] for name, entries in _plugins().items()}, **BUILT_IN}


def _conflict(name: str) -> str | None:
    """Why ``name`` cannot be loaded (a plug-in shadows a built-in or another plug-in), or None."""
    entries = _plugins().get(name, [])
    plugins = ", ".join(f"'{value}' from package '{dist}'" for value, dist in entries)
    if name in BUILT_IN and entries:
        return (
            f"model name '{name}' is built in ({BUILT_IN[name]}) and also registered by the plug-in "
            f"{plugins} under the entry-point group '{GROUP}'; a plug-in may not shadow a built-in "
            f"model: rename its entry point (the built-in stays importable as {BUILT_IN[name]})"
        )
    if len(entries) > 1:
        return (
            f"model name '{name}' is registered by several plug-ins ({plugins}) under the "
            f"entry-point group '{GROUP}'; each name may be registered once: rename one"
        )
    return None


def model_names() -> list[str]:
    return sorted(_registry())


def model_class(name: str) -> type[Model]:
    """The class registered as ``name``. :class:`UnknownNameError` for an unknown name,
    :class:`ModelError` for a conflicting or broken registration (naming the entry point)."""
    if name in RENAMED and name not in _plugins():
        warnings.warn(
            f"the model name '{name}' is now '{RENAMED[name]}'; the old name will be removed",
            DeprecationWarning,
            stacklevel=3,
        )
        name = RENAMED[name]
    reg = _registry()
    if name not in reg:
        raise UnknownNameError("model", name, sorted(reg))
    conflict = _conflict(name)
    if conflict:
        raise ModelError(conflict)
    value = reg[name]
    where = f"model '{name}' (entry point '{value}')"
    module_name, sep, class_name = value.partition(":")
    if not sep or not class_name:
        raise ModelError(f"{where}: the entry point must read 'package.module:Class'")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise ModelError(f"{where}: cannot import module '{module_name}': {exc}") from exc
    try:
        cls = functools.reduce(getattr, class_name.split("."), module)
    except AttributeError:
        raise ModelError(f"{where}: module '{module_name}' has no attribute '{class_name}'") from None
    if not (isinstance(cls, type) and issubclass(cls, Model)):
        raise ModelError(f"{where}: '{class_name}' is not a subclass of ocp.core.model.Model")
    return cls


def load_model(name: str, **options) -> Model:
    """The model registered as ``name`` (see ``ocp models``); keyword arguments override parameter
    defaults (SI units) or set options such as ``layout="quaternion"``.

    ``name:option`` sets the model's :attr:`~ocp.core.model.Model.name_option` keyword:
    ``"linear_aero:b747"`` is ``load_model("linear_aero", data="b747")``. ``name:key=value,...``
    sets any options and parameters, so that the command line reaches them too:
    ``"f16:interpolation=bspline,engine=smooth"``, ``"beaver:layout=quaternion,mass=2400"``
    (``true``/``false`` are booleans, numbers are numbers, anything else a text).
    """
    if not isinstance(name, str):
        raise InputError(f"a model name must be a string, got {type(name).__name__}")
    base, sep, option = name.partition(":")
    cls = model_class(base)
    if sep:
        named = _named_options(name, base, option, cls)
        for keyword in named:
            if keyword in options:
                raise InputError(f"model name '{name}' sets {keyword}; do not give {keyword}= as well")
        options = {**named, **options}
    _check_option_values(base, cls, options)
    try:
        return cls(**options)
    except UnknownParameterError as exc:  # a misspelt option lands here too: name both kinds
        keywords = list(model_options(cls))
        if keywords:
            exc.args = (f"{exc.args[0]}; or a model option: {', '.join(keywords)}",)
        raise


def _check_option_values(name: str, cls: type[Model], options: dict) -> None:
    """Every option and parameter a single value: a number, a text, a boolean or a path (None only
    where the option's own default is None, a mapping only where its annotation names Mapping, as
    the table of ``linear_aero``'s ``data``); InputError naming the first that is not."""
    import inspect

    defaults = model_options(cls)
    signature = inspect.signature(cls.__init__).parameters
    for key, value in options.items():
        if value is None and key in defaults and defaults[key] is None:
            continue
        if isinstance(value, Mapping) and key in signature and "Mapping" in str(signature[key].annotation):
            continue
        if not isinstance(value, str | int | float | os.PathLike | np.integer | np.floating | np.bool_):
            raise InputError(
                f"model '{shorten(name)}': {key} = {shorten(repr(value))}; an option or parameter takes one "
                "number, text or boolean"
            )


def model_options(cls: type[Model]) -> dict[str, object]:
    """The keyword options a model class takes, with their defaults (parameters left out)."""
    import inspect

    out = {}
    for p in inspect.signature(cls.__init__).parameters.values():
        if p.name != "self" and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY):
            out[p.name] = None if p.default is p.empty else p.default
    return out


def _named_options(name: str, base: str, option: str, cls: type[Model]) -> dict[str, object]:
    if not option:
        what = cls.name_option or "key=value options"
        raise InputError(f"model name '{name}': give the {what} after the colon")
    if "=" not in option:
        if cls.name_option is None:
            raise InputError(
                f"model '{base}' takes no ':{option}' in its name; give options as '{base}:key=value,...' "
                f"(options: {', '.join(model_options(cls)) or 'none'})"
            )
        return {cls.name_option: option}
    out: dict[str, object] = {}
    text = _text_options(cls)
    for item in option.split(","):
        key, eq, value = (part.strip() for part in item.partition("="))
        if not eq or not key or not value:
            raise InputError(f"model name '{name}': '{item}' is not key=value")
        if key in out:
            raise InputError(f"model name '{name}' sets {key} twice")
        # a text option stays text even when it reads as a number (jsbsim:aircraft=737)
        out[key] = value if key == cls.name_option or key in text else _option_value(value)
    return out


def _text_options(cls: type[Model]) -> set[str]:
    """The options of ``cls`` that take text or a path (by their annotation, else their default):
    their values stay text even when they read as numbers."""
    import inspect

    out = set()
    for p in inspect.signature(cls.__init__).parameters.values():
        annotation = p.annotation if isinstance(p.annotation, str) else getattr(p.annotation, "__name__", "")
        if "str" in str(annotation) or "PathLike" in str(annotation) or isinstance(p.default, str):
            out.add(p.name)
    return out


def _option_value(text: str) -> object:
    if text in ("true", "false"):
        return text == "true"
    try:
        return float(text)
    except ValueError:
        return text


def available_models() -> list[dict]:
    """Name, one-line description and source of every registered model; a registration that cannot
    be loaded (a conflict, a broken plug-in) is listed with its ``error`` instead."""
    out = []
    for name in model_names():
        try:
            cls = model_class(name)
        except ModelError as exc:
            out.append({"name": name, "description": f"(unavailable) {exc}", "source": "", "error": str(exc)})
            continue
        out.append({"name": name, "description": cls.description, "source": cls.source})
    return out


def as_model(model) -> Model:
    """``model`` itself when it is a :class:`Model`; a registered name (``"beaver"``) is loaded."""
    if isinstance(model, Model):
        return model
    if isinstance(model, str):
        return load_model(model)
    raise InputError(f"model must be an ocp Model or a model name, got {type(model).__name__}")
