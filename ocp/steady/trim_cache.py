"""Where a model's compiled trim library is kept (:mod:`ocp.steady.compiled_trim`): the cache folder
(``OCP_CACHE_DIR``, default ``$XDG_CACHE_HOME/ocp`` or ``~/.cache/ocp``; also the compiled node
functions' of :mod:`ocp.maneuvers.compiled_nodes`) and a fingerprint of everything the generated
code depends on, in the library's name, so that a changed workbench, model or compiler builds anew.
"""

from __future__ import annotations

import hashlib
import os
from functools import lru_cache
from pathlib import Path

import casadi as ca

from ocp.ccode.identifiers import c_identifier
from ocp.core.errors import CodegenError
from ocp.core.model import Model


def cache_dir() -> Path:
    configured = os.environ.get("OCP_CACHE_DIR")
    if configured:
        return Path(configured)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "ocp"


def library_path(model: Model) -> Path | None:
    """Where the model's library is cached: its name and a fingerprint of everything the generated
    code depends on (None when the cache folder cannot be created)."""
    folder = cache_dir()
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    if not os.access(folder, os.W_OK | os.X_OK):
        return None
    return folder / f"trim-{c_name(model)}-{fingerprint(model)[:20]}.so"


def fingerprint(model: Model) -> str:
    """A hash of the workbench's code and data, CasADi's version, the compiler command, and what
    the model declares (its class's source, names, limits, defaults, trim controls)."""
    from ocp.ccode.compiled import find_compiler

    digest = hashlib.sha256(_package_digest().encode())
    digest.update(ca.__version__.encode())
    try:
        digest.update(repr(find_compiler()).encode() + os.environ.get("CFLAGS", "").encode())
    except CodegenError:
        digest.update(b"no compiler")
    digest.update(_class_source(type(model)).encode())
    digest.update(_state_digest(model).encode())
    declared = [model.name, getattr(model, "layout", None), model.default_trim_controls, model.climb_control]
    for schema in (model.states, model.controls, model.parameters, model.outputs):
        declared += [(v.name, v.unit, v.lower, v.upper, v.default, v.nominal, v.valid_lower, v.valid_upper)
                     for v in schema.variables]  # fmt: skip
    digest.update(repr(declared).encode())
    return digest.hexdigest()


@lru_cache(maxsize=1)
def _package_digest() -> str:
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*")):
        if path.suffix in (".py", ".json") and path.is_file():
            digest.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()


def _state_digest(model: Model) -> str:
    """The model's own data (what it pickles: data tables, options, parameter overrides)."""
    import pickle

    try:
        return hashlib.sha256(pickle.dumps(model.__getstate__(), protocol=4)).hexdigest()
    except Exception:  # an attribute that does not pickle: identify the object, build per process
        return f"unpicklable-{id(model)}-{os.getpid()}"


def _class_source(cls) -> str:
    """A digest of the source files of the classes ``cls`` derives from (the whole file of each,
    read as bytes: a millisecond, where parsing it for the class takes tens), or their names."""
    import sys

    digest = hashlib.sha256()
    for klass in cls.__mro__:
        file = getattr(sys.modules.get(klass.__module__), "__file__", None)
        try:
            digest.update(klass.__qualname__.encode() + b"\0" + Path(file).read_bytes())
        except (OSError, TypeError):
            digest.update(klass.__qualname__.encode())
    return digest.hexdigest()


def c_name(model: Model) -> str:
    """The model's name as a C identifier, lower case (the library's and its functions' names)."""
    return c_identifier(model.name).lower()
