"""Building and loading generated C: the system compiler, the check against CasADi, and
:func:`load_compiled` (a library loaded back as ``casadi.external`` Functions with its names)."""

from __future__ import annotations

import atexit
import contextlib
import json
import math
import os
import shlex
import shutil
import signal
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca
import numpy as np

from ocp.core.errors import CodegenError, shorten
from ocp.core.model import Model

ROLES = ("dynamics", "jacobian", "outputs", "rk4_step")
#: functions whose CasADi Jacobian is generated too, so that casadi.external can differentiate them
DIFFERENTIABLE = ("dynamics", "outputs")
MANIFEST_FORMAT = "ocp-codegen/1"
CHECK_POINTS = 256
CHECK_TOLERANCE = 1e-10  # relative, per component scale; see max_scaled_error
INSTALL_HINT = "install gcc (apt-get install gcc) or set CC to your C compiler"

_FIRST_LOADED: dict[str, tuple[int, int, int]] = {}
_PRIVATE_COPIES: dict[tuple[str, tuple[int, int, int]], Path] = {}


@dataclass
class CompiledModel:
    """A generated library loaded back: ``dynamics(x, u, p)``, ``jacobian(x, u, p) -> (A, B)``,
    ``outputs(x, u, p)`` and ``rk4_step(x, u, p, dt)`` are ``casadi.external`` Functions (callable,
    ``map``-able, and differentiable where the library has Jacobians: dynamics and outputs). Names,
    units and the parameter values come from the manifest beside the library (None without it)."""

    library: Path
    name: str
    dynamics: ca.Function
    jacobian: ca.Function
    outputs: ca.Function
    rk4_step: ca.Function
    state_names: list[str] | None = None
    control_names: list[str] | None = None
    parameter_names: list[str] | None = None
    output_names: list[str] | None = None
    units: dict[str, str] = field(default_factory=dict)
    parameter_defaults: dict[str, float] = field(default_factory=dict)
    dt: float | None = None
    manifest: dict | None = None

    def __repr__(self) -> str:
        return f"CompiledModel({self.name!r}, {str(self.library)!r})"


def find_compiler() -> list[str]:
    """The C compiler command: ``$CC`` (split like a shell would), default ``cc``."""
    text = os.environ.get("CC", "").strip()
    origin = "from the CC environment variable" if text else "the default; set CC to choose another"
    command = shlex.split(text or "cc")
    if shutil.which(command[0]) is None:
        raise CodegenError(f"no C compiler: '{command[0]}' ({origin}) was not found; {INSTALL_HINT}")
    return command


def compile_library(source: Path, library: Path, compiler: list[str] | None = None) -> Path:
    """Build a shared library from ``source`` with ``compiler -O3 -fPIC -shared $CFLAGS``."""
    compiler = compiler or find_compiler()
    source, library = Path(source).resolve(), Path(library).resolve()
    command = [*compiler, "-O3", "-fPIC", "-shared", *shlex.split(os.environ.get("CFLAGS", ""))]
    command += ["-o", str(library), str(source), "-lm"]
    run_compiler(command, source.parent, library, source.name)
    return library


def run_compiler(command: list[str], cwd: Path, output: Path, what: str) -> None:
    """Run a compiler command that should produce ``output``; CodegenError naming ``what`` when it
    cannot run or fails. The compiler runs in a process group of its own, which is killed as a
    whole (the driver and cc1 alike) when the caller is interrupted."""
    try:
        process = subprocess.Popen(
            command,
            cwd=cwd,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,
        )
    except OSError as exc:
        raise CodegenError(
            f"C compiler '{command[0]}' could not run: {exc.strerror}; {INSTALL_HINT}"
        ) from None
    try:
        stdout, stderr = process.communicate()
    except BaseException:
        with contextlib.suppress(OSError):
            os.killpg(process.pid, signal.SIGKILL)
        process.wait()
        raise
    if process.returncode != 0 or not Path(output).exists():
        detail = (stderr or stdout).strip().splitlines()[-3:]
        raise CodegenError(
            f"C compiler '{' '.join(command[:1])}' failed on {what} (exit {process.returncode})"
            + (": " + " | ".join(detail) if detail else "")
        )


def load_library(library: Path, what: str) -> ca.Importer:
    """The compiled ``library`` opened for its functions; CodegenError naming ``what`` when it cannot
    be loaded (a compiler that reported success without writing a shared library)."""
    try:
        return ca.Importer(str(library), "dll")
    except RuntimeError:
        import ctypes

        try:  # the loader's own reason (CasADi's message lists every folder it searched)
            ctypes.CDLL(str(library))
            reason = "CasADi cannot import it"
        except OSError as exc:
            reason = str(exc).removeprefix(f"{library}: ")
        raise CodegenError(
            f"the C compiler reported success on {what} but its output cannot be loaded as a shared "
            f"library ({reason}); check the compiler ($CC)"
        ) from None


def check_library(
    model: Model, functions, library: Path, p_values: np.ndarray, center=None, roles: tuple[str, ...] = ROLES
) -> dict:
    """Compare every generated function in ``library`` with its CasADi Function at CHECK_POINTS random
    points around ``center`` (state, controls; default the model's defaults) and the parameters.
    Raises CodegenError above CHECK_TOLERANCE; returns the largest error per function (``roles``:
    the functions to compare, default all of ROLES)."""
    rng = np.random.default_rng(20240601)
    x0, u0 = center if center is not None else (model.states.defaults, model.controls.defaults)
    n = CHECK_POINTS
    X = _perturb(model.states, x0, n, rng)
    U = _perturb(model.controls, u0, n, rng)
    P = _perturb(model.parameters, p_values, n, rng, fraction=0.01)
    DT = rng.uniform(1e-3, 0.05, size=(1, n))
    importer = load_library(library, f"the functions of {model.label}")
    errors = {}
    for role in roles:
        f = functions[role]
        compiled = ca.external(f.name(), importer)
        args = (X, U, P, DT) if role == "rk4_step" else (X, U, P)
        expected = _as_list(f.map(n)(*args))
        got = _as_list(compiled.map(n)(*args))
        errors[role] = max(max_scaled_error(g, e) for g, e in zip(got, expected, strict=True))
        if not errors[role] <= CHECK_TOLERANCE:
            raise CodegenError(
                f"compiled {f.name()} differs from CasADi by {errors[role]:.3g} (relative); "
                f"the C compiler may be using unsafe floating-point options (check CFLAGS)"
            )
    return {"points": n, "tolerance": CHECK_TOLERANCE, "max_error": errors}


def max_scaled_error(got, expected) -> float:
    """``max |got - expected| / (|expected| + s)`` over all entries, ``s`` the largest magnitude of
    that row (one output component) over the sample: relative where a value is large, relative to the
    component's scale where it passes through zero; absolute for a component that is zero throughout.
    Infinite where one side is finite and the other is not."""
    got, expected = np.asarray(got, dtype=float), np.asarray(expected, dtype=float)
    if expected.size == 0:
        return 0.0
    if not np.array_equal(np.isfinite(got), np.isfinite(expected)):
        return math.inf
    finite = np.isfinite(expected)
    got, expected = np.where(finite, got, 0.0), np.where(finite, expected, 0.0)
    scale = np.max(np.abs(expected), axis=-1, keepdims=True)
    denominator = np.abs(expected) + scale
    diff = np.abs(got - expected)
    return float(np.max(diff / np.where(denominator > 0, denominator, 1.0)))


def _as_list(result) -> list[np.ndarray]:
    items = result if isinstance(result, list | tuple) else [result]
    return [np.asarray(r, dtype=float) for r in items]


def _perturb(schema, center, n, rng, fraction=0.1) -> np.ndarray:
    center = np.asarray(center, dtype=float).reshape(-1, 1)
    if center.size == 0:
        return np.zeros((0, n))
    spread = fraction * np.maximum(schema.nominal, np.abs(center.reshape(-1))).reshape(-1, 1)
    values = center + spread * rng.uniform(-1.0, 1.0, size=(center.size, n))
    return np.clip(values, schema.lower.reshape(-1, 1), schema.upper.reshape(-1, 1))


# --------------------------------------------------------------------------------------------------
# names


def load_compiled(path: str | Path) -> CompiledModel:
    """Load a generated library (``lib<model>.so``, or the folder holding it) as ``casadi.external``
    Functions, with the names from the manifest beside it."""
    path = Path(path)
    if path.is_dir():
        libraries = sorted(path.glob("lib*.so"))
        if len(libraries) != 1:
            found = ", ".join(p.name for p in libraries) or "none"
            raise CodegenError(
                f"folder '{path}' should hold one generated library lib<model>.so (found: {found}); "
                "generate it with --compile (compile=True) or give the library's path"
            )
        path = libraries[0]
    if not path.is_file():
        raise CodegenError(
            f"compiled library '{path}' does not exist; generate it with --compile (compile=True)"
        )
    c_name = path.name.removeprefix("lib").removesuffix(".so")
    manifest_path = path.with_name(f"{c_name}_manifest.json")
    manifest = _read_manifest(manifest_path) if manifest_path.is_file() else None
    names = manifest["functions"] if manifest else {role: f"{c_name}_{role}" for role in ROLES}
    try:
        importer = ca.Importer(str(_loadable(path)), "dll")
    except RuntimeError as exc:
        reason = str(exc).strip().splitlines()[-1] if str(exc).strip() else "unknown reason"
        raise CodegenError(f"cannot load '{path}' as a shared library: {reason}") from None
    funcs = {}
    for role in ROLES:
        if not importer.has_function(names[role]):
            raise CodegenError(
                f"'{path}' has no function {names[role]}; is it a library made by ocp codegen?"
            )
        funcs[role] = ca.external(names[role], importer)
    compiled = CompiledModel(library=path, name=manifest["model"] if manifest else c_name, **funcs)
    if manifest:
        _apply_manifest(compiled, manifest, manifest_path)
    return compiled


MANIFEST_KEYS = ("format", "model", "functions", "states", "controls", "parameters", "outputs", "dt")


def _read_manifest(manifest_path: Path) -> dict:
    """The manifest beside a library; CodegenError when it is not a manifest of ocp codegen."""
    shown = shorten(str(manifest_path))
    redo = "regenerate the folder with ocp codegen (--compile)"
    try:
        manifest = json.loads(manifest_path.read_bytes().decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        where = f" (line {exc.lineno})" if isinstance(exc, json.JSONDecodeError) else ""
        raise CodegenError(f"'{shown}' is not valid JSON{where}; {redo}") from None
    except OSError as exc:
        raise CodegenError(f"cannot read '{shown}': {exc.strerror}") from None
    if not isinstance(manifest, dict) or manifest.get("format") != MANIFEST_FORMAT:
        raise CodegenError(f"'{shown}' is not a manifest of ocp codegen ({MANIFEST_FORMAT}); {redo}")
    missing = [k for k in MANIFEST_KEYS if k not in manifest]
    rows_ok = all(
        isinstance(manifest.get(k), list)
        and all(isinstance(r, dict) and "name" in r and "unit" in r for r in manifest[k])
        for k in ("states", "controls", "parameters", "outputs")
    )
    if missing or not rows_ok or not isinstance(manifest["functions"], dict):
        what = f"lacks {', '.join(missing)}" if missing else "has malformed entries"
        raise CodegenError(f"'{shown}' {what}; {redo}")
    if not all(isinstance(manifest["functions"].get(role), str) for role in ROLES):
        raise CodegenError(f"'{shown}' does not name the functions {', '.join(ROLES)}; {redo}")
    return manifest


def _apply_manifest(compiled: CompiledModel, manifest: dict, manifest_path: Path) -> None:
    kinds = {"state_names": "states", "control_names": "controls"}
    kinds.update({"parameter_names": "parameters", "output_names": "outputs"})
    for attr, key in kinds.items():
        setattr(compiled, attr, [row["name"] for row in manifest[key]])
    compiled.units = {row["name"]: row["unit"] for key in kinds.values() for row in manifest[key]}
    compiled.parameter_defaults = {row["name"]: row.get("default") for row in manifest["parameters"]}
    compiled.dt = manifest["dt"]
    compiled.manifest = manifest
    sizes = (compiled.dynamics.numel_in(0), compiled.dynamics.numel_in(1), compiled.dynamics.numel_in(2))
    if sizes != tuple(len(manifest[k]) for k in ("states", "controls", "parameters")):
        raise CodegenError(
            f"'{shorten(str(manifest_path))}' (model '{manifest['model']}') does not describe "
            f"'{shorten(str(compiled.library))}': their dimensions differ; was the library generated for "
            "another model? Regenerate the folder with ocp codegen --compile"
        )


def _loadable(path: Path) -> Path:
    """``path``, or a private copy of it when a different file was loaded from the same path before in
    this process (the dynamic loader would hand back the old code for that path)."""
    stat = path.stat()
    identity = (stat.st_dev, stat.st_ino, stat.st_mtime_ns)
    key = str(path.resolve())
    if _FIRST_LOADED.setdefault(key, identity) == identity:
        return path
    if (key, identity) not in _PRIVATE_COPIES:
        folder = Path(tempfile.mkdtemp(prefix="ocp-compiled-"))
        shutil.copy2(path, folder / path.name)
        _PRIVATE_COPIES[(key, identity)] = folder / path.name
    return _PRIVATE_COPIES[(key, identity)]


@atexit.register
def _remove_private_copies() -> None:
    for copy in _PRIVATE_COPIES.values():
        shutil.rmtree(copy.parent, ignore_errors=True)


# --------------------------------------------------------------------------------------------------
# the example program
