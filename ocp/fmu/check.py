"""A small FMI master over ``ctypes``: the calls :func:`~ocp.fmu.export.export_fmu` makes on a
freshly compiled FMU library before the archive is written (derivatives after initialization,
and one co-simulation step, against CasADi), and the binding the tests use to exercise the
library's call-order and value checks."""

from __future__ import annotations

import ctypes
from pathlib import Path

import numpy as np

from ocp.core.errors import CodegenError
from ocp.core.model import Model
from ocp.simulation.rk4 import rk4_step_function

CHECK_TOLERANCE = 1e-10
"""Largest relative difference (per component, on max(1, |value|)) between the FMU and CasADi."""

FMI2_LOGGER = ctypes.CFUNCTYPE(
    None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p
)
FMI3_LOGGER = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)


class Fmi2CallbackFunctions(ctypes.Structure):
    _fields_ = [
        ("logger", FMI2_LOGGER),
        ("allocateMemory", ctypes.c_void_p),
        ("freeMemory", ctypes.c_void_p),
        ("stepFinished", ctypes.c_void_p),
        ("componentEnvironment", ctypes.c_void_p),
    ]


class FmiLibrary:
    """An FMU's shared library with the argument types of the functions used here; ``messages``
    collects what the instance logs as (status, category, message)."""

    def __init__(self, binary: str | Path, fmi_version: int):
        self.version = fmi_version
        self.lib = ctypes.CDLL(str(binary))
        self.messages: list[tuple[int, str, str]] = []
        if fmi_version == 2:
            # an FMI 2.0 message is a printf format: with no arguments, '%%' is a percent sign
            self._logger = FMI2_LOGGER(
                lambda env, name, status, cat, msg: self._log(status, cat, (msg or b"").replace(b"%%", b"%"))
            )
            self._callbacks = Fmi2CallbackFunctions(self._logger, None, None, None, None)
        else:
            self._logger = FMI3_LOGGER(lambda env, status, cat, msg: self._log(status, cat, msg))

    def _log(self, status, category, message) -> None:
        self.messages.append((int(status), (category or b"").decode(), (message or b"").decode()))

    def _name(self, function: str) -> str:
        return f"fmi{self.version}{function}"

    def call(self, function: str, *args) -> int:
        """``fmi<version><function>(*args)``, returning the status."""
        f = self.lib[self._name(function)]
        f.restype = ctypes.c_int
        return int(f(*args))

    def instantiate(self, guid: str, cosimulation: bool, name: str = "check") -> ctypes.c_void_p:
        if self.version == 2:
            f = self.lib.fmi2Instantiate
            f.restype = ctypes.c_void_p
            f.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                          ctypes.POINTER(Fmi2CallbackFunctions), ctypes.c_int, ctypes.c_int]  # fmt: skip
            return f(
                name.encode(), int(cosimulation), guid.encode(), b"", ctypes.byref(self._callbacks), 0, 1
            )
        if cosimulation:
            f = self.lib.fmi3InstantiateCoSimulation
            f.restype = ctypes.c_void_p
            f.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_bool, ctypes.c_bool,
                          ctypes.c_bool, ctypes.c_bool, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p,
                          FMI3_LOGGER, ctypes.c_void_p]  # fmt: skip
            return f(
                name.encode(),
                guid.encode(),
                b"",
                False,
                True,
                False,
                False,
                None,
                0,
                None,
                self._logger,
                None,
            )
        f = self.lib.fmi3InstantiateModelExchange
        f.restype = ctypes.c_void_p
        f.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_bool, ctypes.c_bool,
                      ctypes.c_void_p, FMI3_LOGGER]  # fmt: skip
        return f(name.encode(), guid.encode(), b"", False, True, None, self._logger)

    def initialize(self, instance) -> int:
        if self.version == 2:
            status = self.call("SetupExperiment", ctypes.c_void_p(instance), 0, ctypes.c_double(0.0),
                               ctypes.c_double(0.0), 0, ctypes.c_double(0.0))  # fmt: skip
            status = max(status, self.call("EnterInitializationMode", ctypes.c_void_p(instance)))
        else:
            status = self.call("EnterInitializationMode", ctypes.c_void_p(instance), ctypes.c_bool(False),
                               ctypes.c_double(0.0), ctypes.c_double(0.0), ctypes.c_bool(False),
                               ctypes.c_double(0.0))  # fmt: skip
        return max(status, self.call("ExitInitializationMode", ctypes.c_void_p(instance)))

    def get_real(self, instance, refs) -> tuple[int, np.ndarray]:
        n = len(refs)
        vr = (ctypes.c_uint * n)(*refs)
        out = (ctypes.c_double * n)()
        if self.version == 2:
            status = self.call("GetReal", ctypes.c_void_p(instance), vr, ctypes.c_size_t(n), out)
        else:
            status = self.call(
                "GetFloat64", ctypes.c_void_p(instance), vr, ctypes.c_size_t(n), out, ctypes.c_size_t(n)
            )
        return status, np.array(out[:])

    def set_real(self, instance, refs, values) -> int:
        n = len(refs)
        vr = (ctypes.c_uint * n)(*refs)
        v = (ctypes.c_double * n)(*values)
        if self.version == 2:
            return self.call("SetReal", ctypes.c_void_p(instance), vr, ctypes.c_size_t(n), v)
        return self.call(
            "SetFloat64", ctypes.c_void_p(instance), vr, ctypes.c_size_t(n), v, ctypes.c_size_t(n)
        )

    def derivatives(self, instance, nx: int) -> tuple[int, np.ndarray]:
        out = (ctypes.c_double * max(nx, 1))()
        name = "GetDerivatives" if self.version == 2 else "GetContinuousStateDerivatives"
        status = self.call(name, ctypes.c_void_p(instance), out, ctypes.c_size_t(nx))
        return status, np.array(out[:nx])

    def do_step(self, instance, t: float, h: float) -> int:
        if self.version == 2:
            return self.call("DoStep", ctypes.c_void_p(instance), ctypes.c_double(t), ctypes.c_double(h), 1)
        flags = [ctypes.c_bool() for _ in range(3)]
        last = ctypes.c_double()
        return self.call("DoStep", ctypes.c_void_p(instance), ctypes.c_double(t), ctypes.c_double(h),
                         ctypes.c_bool(True), *[ctypes.byref(f) for f in flags], ctypes.byref(last))  # fmt: skip

    def free(self, instance) -> None:
        f = self.lib[self._name("FreeInstance")]
        f.restype = None
        f(ctypes.c_void_p(instance))


def _relative(got: np.ndarray, expected: np.ndarray) -> float:
    if got.size == 0:
        return 0.0
    return float(np.max(np.abs(got - expected) / np.maximum(1.0, np.abs(expected))))


def check_fmi_calls(
    model: Model, binary: Path, fmi_version: int, kinds, guid: str, x0, u0, p0, dt: float
) -> dict:
    """Initialize the FMU through its FMI functions and compare with CasADi: the derivatives at the
    start values (Model Exchange) and the state after one step of ``dt`` (Co-Simulation). A
    difference above CHECK_TOLERANCE or a failed call is a CodegenError."""
    fmi = FmiLibrary(binary, fmi_version)
    nx = len(model.states)
    result = {"fmi_derivatives_error": 0.0, "fmi_step_error": 0.0}
    expected_xdot = np.asarray(model.dynamics(x0, u0, p0)).ravel()
    if "me" in kinds:
        c = fmi.instantiate(guid, cosimulation=False)
        try:
            if not c or fmi.initialize(c) != 0:
                raise CodegenError(f"the FMU did not initialize as Model Exchange: {_last(fmi)}")
            status, xdot = fmi.derivatives(c, nx)
            if status != 0:
                raise CodegenError(f"the FMU's derivatives failed at the start values: {_last(fmi)}")
            result["fmi_derivatives_error"] = _relative(xdot, expected_xdot)
        finally:
            if c:
                fmi.free(c)
    if "cs" in kinds:
        step = rk4_step_function(model.dynamics, nx, len(model.controls), len(model.parameters))
        expected = np.asarray(step(x0, u0, p0, dt)).ravel()
        c = fmi.instantiate(guid, cosimulation=True)
        try:
            if not c or fmi.initialize(c) != 0 or fmi.do_step(c, 0.0, dt) != 0:
                raise CodegenError(f"the FMU did not take a co-simulation step: {_last(fmi)}")
            status, x1 = fmi.get_real(c, list(range(1, 1 + nx)))
            result["fmi_step_error"] = _relative(x1, expected)
        finally:
            if c:
                fmi.free(c)
    worst = max(result.values())
    if not worst <= CHECK_TOLERANCE:
        raise CodegenError(
            f"the FMU differs from CasADi by {worst:.3g} (relative; limit {CHECK_TOLERANCE:g}): "
            "the compiled library is not the model"
        )
    return result


def _last(fmi: FmiLibrary) -> str:
    return fmi.messages[-1][2] if fmi.messages else "no message"
