"""Evaluate a CasADi Function on NumPy arrays with no per-call allocation.

A CasADi ``Function`` called from Python costs tens of microseconds (argument conversion, DM
results); bound to preallocated NumPy buffers through ``Function.buffer()`` the same evaluation
costs about a microsecond plus the function's own work. Trim's Newton iteration and its physics
guess, which evaluate small functions many times, use this. A :class:`BufferedFunction` holds one
set of buffers, so it is not shared between threads (build it through ``cached(...,
per_thread=True)``).
"""

from __future__ import annotations

import casadi as ca
import numpy as np


class BufferedFunction:
    """``f(*inputs) -> tuple of outputs`` for a Function whose inputs and outputs are dense; the
    outputs are the internal buffers (column-major for matrices): copy what you keep."""

    def __init__(self, function: ca.Function):
        inputs = function.sx_in() if function.is_a("SXFunction") else function.mx_in()
        dense = [ca.densify(out) for out in function.call(inputs)]
        self.function = ca.Function(function.name() + "_dense", inputs, dense)
        self.inputs = [np.zeros(self.function.nnz_in(i)) for i in range(self.function.n_in())]
        self.outputs = []
        buffer, self._evaluate = self.function.buffer()
        for i, array in enumerate(self.inputs):
            buffer.set_arg(i, memoryview(array))
        for i in range(self.function.n_out()):
            shape = self.function.size_out(i)
            array = np.zeros(shape[0] * shape[1])
            buffer.set_res(i, memoryview(array))
            self.outputs.append(array.reshape(shape, order="F") if shape[1] > 1 else array)
        self._buffer = buffer  # keeps the memory views alive

    def __call__(self, *arrays) -> tuple[np.ndarray, ...]:
        for target, value in zip(self.inputs, arrays, strict=True):
            if type(value) is np.ndarray and value.ndim == 1:
                target[:] = value  # the common case, without a ravel
            else:
                target[:] = np.ravel(value, order="F")
        self._evaluate()
        return tuple(self.outputs)
