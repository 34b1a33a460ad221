"""``ocp.export_fmu``: a model as a Functional Mock-up Unit (FMI 2.0 or 3.0; Model Exchange,
Co-Simulation or both in one archive).

The archive holds ``modelDescription.xml``, ``binaries/<platform>/<model>.so`` compiled from the
generated C, and ``sources/`` with that C and ``buildDescription.xml`` to rebuild it elsewhere. It
is assembled in a temporary folder, the library is compiled and checked against CasADi (and through
its FMI functions) there, and the ``.fmu`` appears under its name only when all of that succeeded.
"""

from __future__ import annotations

import hashlib
import os
import platform
import shlex
import shutil
import tempfile
import time
import uuid
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

from ocp.ccode.compiled import check_library, find_compiler, run_compiler
from ocp.ccode.functions import build_functions, reference_functions, write_sources
from ocp.ccode.identifiers import c_identifier
from ocp.ccode.operating_point import operating_point
from ocp.core.errors import CodegenError, InputError, shorten
from ocp.core.files import atomic_path, check_path_name, check_writable
from ocp.core.limits import check_time_grid
from ocp.core.model import Model
from ocp.core.registry import as_model
from ocp.core.variables import check_within_limits
from ocp.fmu.csource import CORE_FILES, INTERFACE_FILES, build_description, model_header, template
from ocp.fmu.description import fmu_variables, model_description

FMI_VERSIONS = (2, 3)
KINDS = {"me": ("me",), "cs": ("cs",), "both": ("me", "cs")}
FMU_ROLES = ("dynamics", "outputs", "rk4_step")
"""The generated functions an FMU is built from."""


@dataclass
class FmuResult:
    """What :func:`export_fmu` wrote: the archive, its identity, where its start values came from
    and the checks the compiled library passed."""

    path: Path
    model: str
    model_identifier: str
    fmi_version: int
    kinds: tuple[str, ...]
    guid: str
    platform: str
    dt: float
    variables: int
    start: dict = field(default_factory=dict)
    check: dict = field(default_factory=dict)
    wall_time_s: float = 0.0

    def __repr__(self) -> str:
        kinds = "+".join(self.kinds)
        return f"<FmuResult {self.model}: FMI {self.fmi_version}.0 {kinds}, {self.variables} variables, {self.path}>"

    def to_dict(self) -> dict:
        return {
            "path": str(self.path),
            "model": self.model,
            "model_identifier": self.model_identifier,
            "fmi_version": self.fmi_version,
            "kinds": list(self.kinds),
            "guid": self.guid,
            "platform": self.platform,
            "dt": self.dt,
            "variables": self.variables,
            "start": self.start,
            "check": self.check,
            "wall_time_s": self.wall_time_s,
        }

    def report(self) -> str:
        kinds = " and ".join({"me": "Model Exchange", "cs": "Co-Simulation"}[k] for k in self.kinds)
        c = self.check
        return "\n".join(
            [
                f"{self.model}: FMI {self.fmi_version}.0 FMU ({kinds}) in {self.path} ({self.wall_time_s:.2f} s)",
                f"  model identifier {self.model_identifier}, {self.variables} variables, binary for {self.platform}",
                f"  start values     {self.start.get('source', '')}",
                f"  co-simulation    RK4 at a fixed internal step of {self.dt:g} s",
                f"  checked          C against CasADi at {c.get('points')} points (largest relative error "
                f"{c.get('max_error', float('nan')):.2g}); FMI calls against CasADi: derivatives "
                f"{c.get('fmi_derivatives_error', float('nan')):.2g}, one step {c.get('fmi_step_error', float('nan')):.2g}",
            ]
        )

    __str__ = report


def export_fmu(
    model: Model | str,
    path: str | os.PathLike,
    *,
    fmi_version: int = 2,
    kind: str = "both",
    dt: float = 0.01,
    trim=None,
    state: Mapping[str, float] | None = None,
    controls: Mapping[str, float] | None = None,
    parameters: Mapping[str, float] | None = None,
    duration: float = 10.0,
) -> FmuResult:
    """Write ``model`` as an FMU to ``path`` (a ``.fmu`` file, replaced if it exists).

    Parameters
    ----------
    model : Model or str
    path : path of the ``.fmu`` file
    fmi_version : {2, 3}
    kind : {"both", "me", "cs"}
        Model Exchange, Co-Simulation or both
    dt : float, s, default 0.01
        co-simulation's fixed RK4 step (a master's communication step is split into steps of
        ``dt`` and one shorter remainder) and the default experiment's step
    trim : True or TrimPoint, optional
        start values from a trim: ``True`` trims at the model's default condition, a TrimPoint
        gives its state, controls and parameters; without it the start values are the model's
        defaults
    state, controls : dict of name to value (SI), optional
        start values by name (on top of ``trim`` when both are given)
    parameters : dict of name to value (SI), optional
        the parameters' start values
    duration : float, s, default 10
        the default experiment's stop time
    """
    started = time.perf_counter()
    model = as_model(model)
    if fmi_version not in FMI_VERSIONS or isinstance(fmi_version, bool):
        raise InputError(f"fmi_version must be 2 or 3, got {fmi_version!r}")
    if kind not in KINDS:
        raise InputError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
    kinds = KINDS[kind]
    check_time_grid(duration, dt, "duration", "dt")
    path = _fmu_path(path)
    model.parameter_array(parameters)
    x0, u0, p0, start = _start_values(model, trim, state, controls, parameters)
    compiler = find_compiler()
    c_name = c_identifier(model.label).lower()
    plat = _platform(fmi_version)
    functions = {role: f for role, f in build_functions(model, c_name).items() if role in FMU_ROLES}
    variables = fmu_variables(model, x0, u0, p0)
    work = Path(tempfile.mkdtemp(prefix="ocp-fmu-"))
    try:
        src = work / "sources"
        src.mkdir()
        write_sources(src, c_name, functions)
        templates = (*CORE_FILES, *INTERFACE_FILES[fmi_version])
        sources = [f"{c_name}.c", *(name for name in templates if name.endswith(".c"))]
        for name in templates:
            (src / name).write_text(template(name), encoding="utf-8")
        guid = _guid(src, variables, fmi_version, kinds, dt)
        (src / "ocp_fmu_model.h").write_text(
            model_header(model, c_name, functions, guid, dt, kinds, x0, u0, p0), encoding="utf-8"
        )
        (src / "buildDescription.xml").write_text(build_description(c_name, sources, fmi_version))
        binary = work / "binaries" / plat / f"{c_name}{_suffix()}"
        binary.parent.mkdir(parents=True)
        _compile(compiler, [src / s for s in sources], binary)
        check = check_library(model, reference_functions(model, c_name, functions), binary, p0, (x0, u0),
                              roles=FMU_ROLES)  # fmt: skip
        check = {"points": check["points"], "max_error": max(check["max_error"].values())}
        from ocp.fmu.check import check_fmi_calls

        check.update(check_fmi_calls(model, binary, fmi_version, kinds, guid, x0, u0, p0, dt))
        xml = model_description(
            model, variables, fmi_version=fmi_version, identifier=c_name, guid=guid, kinds=kinds, dt=dt,
            sources=sources, generated=datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
            tool=f"ocp {_version()}", duration=duration,
        )  # fmt: skip
        (work / "modelDescription.xml").write_text(xml, encoding="utf-8")
        with atomic_path(path, "FMU") as temporary:
            _zip(work, temporary)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return FmuResult(
        path=path, model=model.label, model_identifier=c_name, fmi_version=fmi_version, kinds=kinds, guid=guid,
        platform=plat, dt=float(dt), variables=len(variables), start=start, check=check,
        wall_time_s=time.perf_counter() - started,
    )  # fmt: skip


def _fmu_path(path) -> Path:
    if not isinstance(path, str | os.PathLike):
        raise InputError(f"path must be a file name ending in .fmu, got {type(path).__name__}")
    path = check_path_name(path, "--out (path)", "FMU file", "give a file name ending in .fmu")
    if path.suffix.lower() != ".fmu":
        raise InputError(
            f"FMU file '{shorten(str(path))}' must end in .fmu (FMI tools open only .fmu archives)"
        )
    return check_writable(path, "FMU")


def _start_values(model: Model, trim, state, controls, parameters):
    if trim is None and state is None and controls is None:
        x0, u0 = model.state_array({}), model.control_array({})
        source = "the model's defaults"
    else:
        point = operating_point(model, None if trim is True else trim, state, controls, parameters)
        x0, u0 = model.state_array(point["state"]), model.control_array(point["controls"])
        source = point["source"].replace("the example", "the FMU")
        condition = getattr(trim, "condition", None)
        if hasattr(condition, "to_dict"):
            given = {k: v for k, v in condition.to_dict().items() if isinstance(v, float)}
            source = "trim at " + ", ".join(f"{k} {v:g}" for k, v in given.items()) + " (SI)"
            if state or controls:
                source += ", with the given state and controls"
        if trim is not None and trim is not True and not parameters:
            parameters = getattr(trim, "parameters", None)
    p0 = model.parameter_array(parameters)  # names and ranges checked
    check_within_limits(model.states, x0, "start value of state", "FMU export")
    check_within_limits(model.controls, u0, "start value of control", "FMU export")
    start = {
        "source": source,
        "state": model.states.to_dict(x0),
        "controls": model.controls.to_dict(u0),
        "parameters": model.parameters.to_dict(p0),
    }
    return x0, u0, p0, start


def _platform(fmi_version: int) -> str:
    system = platform.system()
    machine = platform.machine().lower()
    arch = {"amd64": "x86_64", "x86_64": "x86_64", "arm64": "aarch64", "aarch64": "aarch64"}.get(machine)
    if system not in ("Linux", "Darwin") or arch is None:
        raise CodegenError(
            f"FMU export builds for Linux and macOS on x86_64 and aarch64; this is {system} {machine}"
        )
    if fmi_version == 3:
        return f"{arch}-{'linux' if system == 'Linux' else 'darwin'}"
    return "linux64" if system == "Linux" else "darwin64"


def _suffix() -> str:
    return ".dylib" if platform.system() == "Darwin" else ".so"


def _compile(compiler: list[str], sources: list[Path], binary: Path) -> None:
    # the FMI functions and the model's own generated functions are exported; the core's are not, so
    # that FMUs loaded into one process (also with RTLD_GLOBAL) never bind each other's internals
    command = [
        *compiler,
        "-O2",
        "-fPIC",
        "-shared",
        "-fvisibility=hidden",
        "-DGCC_HASCLASSVISIBILITY",  # CasADi's switch: its generated functions stay exported
        *shlex.split(os.environ.get("CFLAGS", "")),
    ]
    command += ["-o", str(binary), *map(str, sources), "-lm"]
    run_compiler(command, sources[0].parent, binary, "the FMU sources")


def _guid(src: Path, variables, fmi_version: int, kinds, dt: float) -> str:
    digest = hashlib.sha256()
    for item in sorted(src.iterdir()):
        digest.update(item.name.encode() + b"\0" + item.read_bytes())
    digest.update(repr((variables, fmi_version, kinds, dt)).encode())
    return "{" + str(uuid.UUID(digest.hexdigest()[:32])) + "}"


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("ocp-flight")
    except PackageNotFoundError:
        return "unknown"


def _zip(folder: Path, target: Path) -> None:
    files = sorted(p for p in folder.rglob("*") if p.is_file())
    with zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as zf:
        for p in files:
            zf.write(p, p.relative_to(folder).as_posix())


__all__ = ["FMI_VERSIONS", "KINDS", "FmuResult", "export_fmu"]
