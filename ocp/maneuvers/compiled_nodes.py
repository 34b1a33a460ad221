"""The node functions of a maneuver NLP compiled to C and kept in the cache on disk.

The NLP's derivatives are one node's Jacobian and Lagrangian Hessian mapped over the nodes
(:mod:`ocp.maneuvers.node_derivatives`). Compiled, they evaluate about ten times faster than in
CasADi's virtual machine (the F-16's Hessian at 121 nodes: 1.2 ms against 13 ms), which is much of
an IPOPT iteration. Compiling takes seconds (about 5 s for the F-16's two functions), more than
one solve wins back, and a compiler running beside a solve slows it by as much (the two share the
machine's cores and caches). So by default (``OCP_COMPILED_NODES=auto``) a solve uses the compiled
functions when the cache holds them; when it does not, the solve runs on the virtual machine and,
once it has finished, starts their compilation in a process of its own (at the lowest priority;
it finishes even when this process ends), so that the next solve of the same model, in this
process or another, is the faster one. ``OCP_COMPILED_NODES=1`` compiles first and waits; ``0``
turns compilation off.

A library's file name is a hash of the serialized function (which, for one CasADi version,
determines its C source: the source is generated only to build), of CasADi's version and of the
compiler command,
so a changed model or option compiles anew and nothing stale is loaded; a library is written under
a temporary name and renamed, so a reader never sees a half-written one. Without a compiler, or
when the cache folder is not writable or a build fails, the virtual machine serves.
"""

from __future__ import annotations

import atexit
import contextlib
import hashlib
import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import casadi as ca

from ocp.core.errors import CodegenError, InputError

FLAGS = ["-O1", "-fPIC", "-shared"]  # -O1: most of -O3's speed here at a third of its build time
COMPILE_TIMEOUT_S = 1800  # a background build that takes longer is given up
STALE_S = 3600  # work folders older than this are left from a build that was killed
_LOCK = threading.Lock()
_PENDING: dict[str, Build] = {}  # library path -> what to compile once the solve is done
_STARTED: set[str] = set()


@dataclass(frozen=True)
class Build:
    """What compiling one function takes: the function (its C source generated when it is built)
    and its serialized form (made once, for the library's name, and handed to the build process),
    the library to write, the compiler."""

    function: ca.Function
    library: Path
    compiler: tuple[str, ...]
    serialized: str

    @property
    def source(self) -> str:
        return _source(self.function)


def mode() -> str:
    """``auto`` (the default), ``wait`` or ``off`` from ``OCP_COMPILED_NODES``."""
    text = os.environ.get("OCP_COMPILED_NODES", "auto").strip().lower()
    if text in ("0", "off", "no", "false"):
        return "off"
    if text in ("1", "on", "yes", "true", "wait"):
        return "wait"
    if text in ("", "auto"):
        return "auto"
    raise InputError(f"OCP_COMPILED_NODES must be auto, 1 (compile and wait) or 0 (never), got {text!r}")


def plan(fn: ca.Function) -> Build | None:
    """Where ``fn``'s library lives and how it is built (None: compilation off or impossible)."""
    if mode() == "off":
        return None
    try:
        from ocp.ccode.compiled import find_compiler
        from ocp.steady.trim_cache import cache_dir

        compiler = tuple(find_compiler())
        folder = cache_dir()
        folder.mkdir(parents=True, exist_ok=True)
        # the serialized function determines its C source (for one CasADi version) and is
        # cheaper to make than the source itself, which only a build needs
        serialized = fn.serialize()
    except (CodegenError, OSError, RuntimeError):
        return None
    key = "\0".join([serialized, ca.__version__, repr(compiler), *FLAGS, os.environ.get("CFLAGS", "")])
    digest = hashlib.sha256(key.encode()).hexdigest()[:24]
    _remove_stale(folder)
    return Build(fn, folder / f"nodes-{fn.name()}-{digest}.so", compiler, serialized)


def _writable(folder: Path) -> bool:
    return os.access(folder, os.W_OK | os.X_OK)


def _remove_stale(folder: Path) -> None:
    """Remove the work folders of builds that were killed (older than STALE_S)."""
    now = time.time()
    for work in folder.glob("nodes-*"):
        with contextlib.suppress(OSError):
            if work.is_dir() and now - work.stat().st_mtime > STALE_S:
                shutil.rmtree(work, ignore_errors=True)


def evaluator(fn: ca.Function, build: Build | None) -> ca.Function:
    """``fn`` compiled when its library is in the cache (built now under
    ``OCP_COMPILED_NODES=1``); otherwise ``fn`` itself, and its build is queued for
    :func:`start_pending`."""
    if build is None:
        return fn
    if not build.library.exists():
        if not _writable(build.library.parent):
            return fn  # a read-only cache serves what it holds
        if mode() == "wait":
            try:
                _build_now(build)
            except (CodegenError, OSError):
                return fn
        else:
            with _LOCK:
                if str(build.library) not in _STARTED:
                    _PENDING[str(build.library)] = build
            return fn
    try:
        return ca.external(fn.name(), str(build.library))
    except RuntimeError:  # not a loadable library (a broken compiler's output): built again next time
        with contextlib.suppress(OSError):
            build.library.unlink()
        return fn


def start_pending() -> None:
    """Start compiling the queued libraries in one detached low-priority process."""
    with _LOCK:
        builds = [b for key, b in _PENDING.items() if key not in _STARTED]
        _PENDING.clear()
    if not builds:
        return
    jobs, works = [], []
    for build in builds:
        work = None
        try:
            work = Path(tempfile.mkdtemp(prefix="nodes-", dir=build.library.parent))
            source = work / "nodes.c"  # generated by the build process from the serialized function
            (work / "nodes.casadi").write_text(build.serialized)
        except OSError:
            if work is not None:
                shutil.rmtree(work, ignore_errors=True)
            continue
        built = work / build.library.name
        works.append(work)
        jobs.append([str(work), str(built), str(build.library), *_command(build.compiler, source, built)])
    if not jobs:
        return
    # the C source is generated here, in the detached process, not in the one that is exiting
    script = (
        "import json, os, shutil, subprocess, sys\n"
        "os.nice(19)\n"
        "import casadi\n"
        "for work, built, library, *command in json.loads(sys.argv[1]):\n"
        "    try:\n"
        "        with open(os.path.join(work, 'nodes.casadi')) as serialized:\n"
        "            function = casadi.Function.deserialize(serialized.read())\n"
        "        generator = casadi.CodeGenerator('nodes.c', {'with_header': False})\n"
        "        generator.add(function)\n"
        "        generator.generate(work + os.sep)\n"
        f"        done = subprocess.run(command, cwd=work, capture_output=True, timeout={COMPILE_TIMEOUT_S})\n"
        "        if done.returncode == 0 and os.path.exists(built):\n"
        "            casadi.external(function.name(), built)  # loadable, or RuntimeError\n"
        "            os.replace(built, library)\n"
        "    except (subprocess.TimeoutExpired, OSError, RuntimeError):\n"
        "        pass\n"
        "    finally:\n"
        "        shutil.rmtree(work, ignore_errors=True)\n"
    )
    try:
        subprocess.Popen(
            [sys.executable, "-c", script, json.dumps(jobs, allow_nan=False)],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,  # not interrupted with this process: it only fills the cache
        )
    except OSError:
        for work in works:
            shutil.rmtree(work, ignore_errors=True)
        return
    with _LOCK:
        _STARTED.update(str(b.library) for b in builds)


atexit.register(start_pending)  # what a process queued and did not start (an interrupted solve)


def _source(fn: ca.Function) -> str:
    with tempfile.TemporaryDirectory() as work:
        generator = ca.CodeGenerator(f"{fn.name()}.c", {"with_header": False})
        generator.add(fn)
        return Path(generator.generate(work + os.sep)).read_text()


def _command(compiler, source: Path, output: Path) -> list[str]:
    flags = shlex.split(os.environ.get("CFLAGS", ""))
    return [*compiler, *FLAGS, *flags, "-o", str(output), str(source), "-lm"]


def _build_now(build: Build) -> None:
    """Compile into a temporary file beside the library, then rename it onto the library."""
    from ocp.ccode.compiled import load_library, run_compiler

    with tempfile.TemporaryDirectory(dir=build.library.parent) as work:
        source = Path(work) / "nodes.c"
        source.write_text(build.source)
        built = Path(work) / build.library.name
        command = _command(build.compiler, source, built)
        run_compiler(command, Path(work), built, "the maneuver's node functions")
        load_library(built, "the maneuver's node functions")  # CodegenError when not loadable
        os.replace(built, build.library)
