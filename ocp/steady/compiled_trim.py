"""The compiled trim: the physics guess (:func:`ocp.steady.symbolic_trim.guess_function`), the
Newton loop of the trim NLP (:func:`ocp.steady.newton.newton_function`: every iteration and halving
of the Python path's, on the exact Jacobian and its elimination, in one call), the NLP's IPOPT
derivatives (gradient, constraint Jacobian, Lagrangian Hessian) and the model's outputs, built as C
once per model and kept in a cache on disk, so that ``ocp.trim`` and sweeps run them instead of
CasADi's virtual machine, and IPOPT, where a covered condition needs it, the same iterations on
compiled derivatives.

What it covers: level, climbing and turning flight at a given climb angle (``speed``,
``altitude``, ``climb_angle``, ``turn_rate`` or none, ``heading``, any ``parameters``), with the
model's trim controls free inside their limits. Everything else (sideslip, bank or load factor,
rolls and pull-ups, fixed controls, ``enforce_limits=False``, a warm start) takes the Python path.
Its answer is not trusted by itself: :mod:`ocp.steady.judged` evaluates the steady residuals of
every compiled answer with CasADi and checks its limits, and :mod:`ocp.steady.solver` hands a
condition the compiled solver refuses to the Python path, which gives the diagnosis.

When it is built: the library of a model is compiled (with ``$CC``, default ``cc``; seconds) when a
process has trimmed that model REPEATS_BEFORE_BUILD times, or at the start of a sweep of
SWEEP_POINTS_TO_BUILD points or more, and loaded from the cache after that, also by other
processes. ``OCP_COMPILED_TRIM`` = ``0`` turns it off, ``1`` builds at the first trim;
``OCP_CACHE_DIR`` chooses the cache folder (default ``$XDG_CACHE_HOME/ocp`` or ``~/.cache/ocp``).
Without a compiler, or when a build fails, the Python path serves as before.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import threading
from pathlib import Path

import casadi as ca
import numpy as np

from ocp.core.cache import cached
from ocp.core.errors import CodegenError, InputError, ModelError
from ocp.core.fastcall import BufferedFunction
from ocp.core.model import Model
from ocp.steady.condition import TrimCondition
from ocp.steady.newton import newton_function
from ocp.steady.problem import IPOPT_OPTIONS
from ocp.steady.symbolic_trim import guess_function, nlp_derivative_functions, square_problem, step_function
from ocp.steady.trim_cache import c_name, library_path

NLP_DERIVATIVES = ("grad_f", "jac_g", "hess_l")  # the IPOPT derivatives compiled per kind

KINDS = ("coordinated", "straight")
REPEATS_BEFORE_BUILD = 200
"""Trims of a model a process makes before its library is compiled (the next one compiles): the
build takes seconds (about 8 s for the F-16 here), which a few trims would not win back."""
SWEEP_POINTS_TO_BUILD = 1000
"""Points of a sweep (or of a parallel sweep's piece) from which its start builds the library."""
_LOCK = threading.Lock()


def covered_kind(model: Model, cond: TrimCondition) -> str | None:
    """The compiled solver's kind that solves ``cond`` exactly as the Python path does, or None."""
    if (
        getattr(model, "layout", None) != "wind"
        or cond.climb_angle == "free"
        or cond.sideslip is not None
        or cond.bank is not None
        or cond.load_factor is not None
        or cond.roll_rate is not None
        or cond.pull_up_rate not in (None, 0.0)
        or cond.fix
        or not cond.enforce_limits
    ):
        return None
    return "coordinated" if cond.turn_rate is not None else "straight"


def condition_vector(cond: TrimCondition) -> np.ndarray:
    """(speed, altitude, climb angle, turn rate, heading) in SI."""
    return condition_matrix([cond])[:, 0]


def condition_matrix(conditions) -> np.ndarray:
    """:func:`condition_vector` of each condition, one column each."""
    rows = [(c.speed, c.altitude, c.climb_angle, c.turn_rate or 0.0, c.heading) for c in conditions]
    return np.array(rows, dtype=float).T


class CompiledTrim:
    """The loaded library: per kind the physics guess ``guess(kind, condition, p) -> z0`` (SI),
    the Newton iterations ``newton[kind](z0_scaled, pars) -> (z, norm, iterations, failed)``
    (:func:`ocp.steady.newton.newton_function`) and the IPOPT solver of the kind's NLP with compiled
    derivatives (:meth:`ipopt`), and the model's ``outputs(x, u, p)``, each compiled from the same
    expressions as the Python path's functions."""

    def __init__(self, library: Path, names: dict[str, str], outputs: str):
        self.library = library
        self._names = dict(names)
        self._outputs_name = outputs
        load = lambda name: BufferedFunction(ca.external(name, str(library)))  # noqa: E731
        self._guess = {kind: load(f"{name}_guess") for kind, name in names.items()}
        self.newton = {kind: load(f"{name}_newton") for kind, name in names.items()}
        self._outputs = load(outputs)

    def ipopt(self, kind: str, problem) -> ca.Function:
        """The IPOPT solver of ``problem`` (the kind's trim NLP) with its gradient, constraint
        Jacobian and Lagrangian Hessian from the library (built once per thread)."""
        solvers = self.__dict__.setdefault("_ipopt", {})
        if kind not in solvers:
            name = self._names[kind]
            derivatives = {
                option: ca.external(f"{name}_nlp_{role}", str(self.library))
                for option, role in zip(("grad_f", "jac_g", "hess_lag"), NLP_DERIVATIVES, strict=True)
            }
            solvers[kind] = ca.nlpsol("trim", "ipopt", problem._nlp, {**IPOPT_OPTIONS, **derivatives})
        return solvers[kind]

    def kinds(self) -> tuple[str, ...]:
        return tuple(self._guess)

    def external(self, role: str, kind: str | None = None) -> ca.Function:
        """The library's Function of ``role`` ("guess", "step" or "newton" of a kind, or "outputs")."""
        name = self._outputs_name if role == "outputs" else f"{self._names[kind]}_{role}"
        return ca.external(name, str(self.library))

    def guess(self, kind: str, condition: np.ndarray, p: np.ndarray) -> np.ndarray:
        return self._guess[kind](condition, p)[0].copy()

    def outputs(self, x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
        return self._outputs(x, u, p)[0].copy()


def compiled_trim(model: Model, kind: str, build: bool = True) -> CompiledTrim | None:
    """The model's compiled trim (per thread) if it offers ``kind`` and may be used now: already in
    the cache on disk, or built now when the model has been trimmed often enough in this process.
    With ``build`` False: only if loaded or in the cache, and this call is not counted as a use."""
    mode = _mode()
    if mode == "off":
        return None
    state = cached(model, "compiled_trim_state", dict)
    loaded = state.get(threading.get_ident())
    if loaded is not None:
        return loaded if kind in loaded.kinds() else None
    if state.get("failed"):
        return None
    if build:
        state["uses"] = state.get("uses", 0) + 1
    library = state.get("library")
    if library is None:
        # one thread finds the library (its fingerprint reads the package's sources) and builds it;
        # the others wait for it instead of building it too
        with _LIBRARY_LOCK:
            library = state.get("library")
            if library is None:
                if state.get("failed"):
                    return None
                path = _path(model, state)
                if path is None:
                    state["failed"] = True
                    return None
                if not path.exists():
                    if not build or (mode != "1" and state["uses"] <= REPEATS_BEFORE_BUILD):
                        return None
                    try:
                        _build(model, path)
                    except (CodegenError, ModelError, OSError):
                        state["failed"] = True
                        return None
                state["library"] = library = path
    try:
        loaded = _load(model, library)
    except (RuntimeError, OSError):
        state["failed"] = True
        return None
    state[threading.get_ident()] = loaded  # each thread its own buffers
    return loaded if kind in loaded.kinds() else None


_LIBRARY_LOCK = threading.RLock()


def _mode() -> str:
    """``OCP_COMPILED_TRIM`` as read: ``off`` (0, off, no, false), ``1`` (1, on, yes, true: build at
    the first trim) or ``auto`` (the default, also empty); InputError for anything else, as
    ``OCP_COMPILED_NODES`` reads."""
    text = os.environ.get("OCP_COMPILED_TRIM", "auto").strip().lower()
    if text in ("0", "off", "no", "false"):
        return "off"
    if text in ("1", "on", "yes", "true"):
        return "1"
    if text in ("", "auto"):
        return "auto"
    raise InputError(
        f"OCP_COMPILED_TRIM must be auto, 1 (build at the first trim) or 0 (never), got {text!r}"
    )


def _path(model: Model, state: dict) -> Path | None:
    """:func:`library_path`, found once per model (its fingerprint reads the package's sources)."""
    if "path" not in state:
        state["path"] = library_path(model)
    return state["path"]


def builds_first(model: Model, count: int) -> bool:
    """Whether ``count`` trims of ``model`` (a sweep) start by building its compiled trim: it is
    used, not loaded yet, and its library not in the cache."""
    if _mode() == "off" or count < SWEEP_POINTS_TO_BUILD:
        return False
    state = cached(model, "compiled_trim_state", dict)
    if state.get("library") is not None or state.get("failed"):
        return False
    with _LIBRARY_LOCK:
        path = _path(model, state)
    return path is not None and not path.exists()


def prepare_for_many(model: Model, count: int) -> None:
    """``count`` trims are about to follow: from SWEEP_POINTS_TO_BUILD on, let the next
    :func:`compiled_trim` build at once."""
    if count >= SWEEP_POINTS_TO_BUILD:
        state = cached(model, "compiled_trim_state", dict)
        state["uses"] = max(state.get("uses", 0), REPEATS_BEFORE_BUILD)


def _names(model: Model) -> dict[str, str]:
    c = c_name(model)
    return {"coordinated": f"{c}_trim", "straight": f"{c}_trim_straight"}


def _outputs_name(model: Model) -> str:
    return f"{c_name(model)}_trim_outputs"


def _functions(model: Model) -> tuple[list[ca.Function], list[tuple[ca.Function, ca.Function]]]:
    """The Functions of the library (each square kind's solver, and the outputs) and the pairs
    (compiled name's Function, the Python path's Function) its check compares."""
    functions, pairs = [], []
    for kind, name in _names(model).items():
        straight = kind == "straight"
        try:
            _, _, lbx, ubx = square_problem(model, straight)
        except ModelError:
            continue
        guess = guess_function(model, f"{name}_guess", straight)
        step = step_function(model, f"{name}_step", straight)
        newton = newton_function(step, lbx != ubx, f"{name}_newton")
        derivatives = nlp_derivative_functions(model, name, straight)
        functions += [guess, step, newton, *derivatives]
        pairs += [(guess, guess), (step, step), (newton, newton)]
        pairs += [(f, f) for f in derivatives]  # the compiled against CasADi's own evaluation
    outputs = _renamed(model.output_function, _outputs_name(model))
    functions.append(outputs)
    pairs.append((outputs, model.output_function))
    return functions, pairs


def _renamed(function: ca.Function, name: str) -> ca.Function:
    inputs = function.sx_in() if function.is_a("SXFunction") else function.mx_in()
    return ca.Function(name, inputs, function.call(inputs), {"cse": True})


def _check(library: Path, pairs, model: Model) -> None:
    """The compiled functions against CasADi at points near trims (conditions around the reference
    speed; states near their guesses): the same numbers or no library."""
    rng = np.random.default_rng(7)
    p = model.parameter_array()
    speed = model.reference_speed or 100.0
    guesses = {}
    from ocp.ccode.compiled import load_library

    importer = load_library(library, f"the trim solver of {model.label}")
    for compiled_like, reference in pairs:
        compiled = ca.external(compiled_like.name(), importer)
        for _ in range(12):
            noise = rng.uniform(-1.0, 1.0, 8)
            condition = np.array([speed * (1 + 0.2 * noise[0]), 1000.0 * (1 + noise[1]), 0.03 * noise[2],
                                  0.03 * noise[3], noise[4]])  # fmt: skip
            name = reference.name()
            if name.endswith("_guess"):
                args = [condition, p]
                guesses[name[: -len("_guess")]] = (reference, condition)
            elif name.endswith(("_step", "_newton")) or "_nlp_" in name:
                prefix = (
                    name.rsplit("_", 1)[0] if name.endswith(("_step", "_newton")) else name.split("_nlp_")[0]
                )
                guess, _ = guesses[prefix]
                z0 = np.asarray(guess(condition, p)).ravel()
                scale = np.maximum(np.abs(z0), 1e-3)
                args = [
                    (z0 + 1e-3 * scale * rng.uniform(-1.0, 1.0, z0.size))
                    / _scale_of(model, prefix + "_step"),
                    np.append(p, 1.0),
                ]
                if name.endswith("_nlp_hess_l"):  # multipliers of the objective and the constraints
                    args += [rng.uniform(0.5, 1.5), rng.uniform(-1.0, 1.0, reference.size1_in(3))]
            else:
                args = [model.states.defaults + 0.05 * noise[5], model.controls.defaults + 0.05 * noise[6], p]
            try:
                want = np.concatenate([np.asarray(v).ravel(order="F") for v in _outputs_of(reference(*args))])
            except RuntimeError:
                continue  # CasADi cannot evaluate there (a singular Jacobian): nothing to compare
            got = np.concatenate([np.asarray(v).ravel(order="F") for v in _outputs_of(compiled(*args))])
            with np.errstate(invalid="ignore"):
                bad = ~np.isclose(got, want, rtol=1e-9, atol=1e-12) & np.isfinite(want)
            if np.any(bad):
                raise CodegenError(f"the compiled {compiled_like.name()} differs from CasADi; not used")


def _scale_of(model: Model, step_name: str) -> np.ndarray:
    problem = square_problem(model, straight=step_name.endswith("_straight_step"))[0]
    return problem.scale


def _outputs_of(result) -> list:
    return list(result) if isinstance(result, tuple | list) else [result]


def _build(model: Model, path: Path) -> None:
    """Generate the square kinds and the checks, compile, compare with CasADi, move into place."""
    from ocp.ccode.compiled import find_compiler, run_compiler

    compiler = find_compiler()
    functions, pairs = _functions(model)
    if len(functions) == 1:
        raise ModelError(f"model '{model.name}' has no square trim to compile")
    # the Newton path's functions at -O1; IPOPT's derivatives, large and called less often, at -O0
    # (a quarter of the build time, and still about four times faster than the virtual machine)
    units = {
        "trim": ([f for f in functions if "_nlp_" not in f.name()], "-O1"),
        "nlp": ([f for f in functions if "_nlp_" in f.name()], "-O0"),
    }
    with _LOCK, tempfile.TemporaryDirectory(prefix="ocp-trim-") as work:
        objects = []
        for unit, (members, level) in units.items():
            if not members:
                continue
            cg = ca.CodeGenerator(
                f"{unit}.c", {"with_header": False, "with_mem": False, "casadi_real": "double"}
            )
            for f in members:
                cg.add(f)
            cg.generate(work + os.sep)
            obj = Path(work) / f"{unit}.o"
            command = [*compiler, level, "-fPIC", "-c", "-o", str(obj), str(Path(work) / f"{unit}.c")]
            run_compiler(command, Path(work), obj, f"the trim solver of {model.label}")
            objects.append(str(obj))
        built = Path(work) / "trim.so"
        command = [*compiler, "-shared", "-o", str(built), *objects, "-lm"]
        run_compiler(command, Path(work), built, f"the trim solver of {model.label}")
        _check(built, pairs, model)
        staged = path.with_name(f".{path.name}.{os.getpid()}.{threading.get_ident()}")
        try:
            shutil.copyfile(built, staged)
            os.replace(staged, path)  # readers see the whole library or none
        finally:
            staged.unlink(missing_ok=True)


def _load(model: Model, library: Path) -> CompiledTrim:
    import ctypes

    handle = ctypes.CDLL(str(library))
    names = {kind: name for kind, name in _names(model).items() if hasattr(handle, f"{name}_guess")}
    return CompiledTrim(library, names, _outputs_name(model))
