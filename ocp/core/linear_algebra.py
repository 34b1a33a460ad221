"""How IPOPT's linear solver (MUMPS, with the OpenBLAS that CasADi ships) is run.

The KKT systems of a collocation NLP have many small dense fronts. OpenBLAS splits each kernel
over its threads (one per core by default), and between kernels those threads wait by spinning:
on the F-16 loop (3,270 variables, on CasADi's virtual machine) two thirds of the linear solver's
time were spent in the kernel that way, and the node evaluations that run beside them took 5.5-5.9 s
instead of 3.3-3.5 s. One BLAS thread makes that solve about a quarter faster. MUMPS' default workspace of ten times
its estimate (``mumps_mem_percent`` 1000) is fresh memory at every factorization, whose first touch
costs page faults; twice the estimate removes them (IPOPT enlarges it should a factorization need
more).

A user who sets the thread count (``OPENBLAS_NUM_THREADS``, ``GOTO_NUM_THREADS`` or
``OMP_NUM_THREADS``) keeps it.
"""

from __future__ import annotations

import ctypes
import os
from pathlib import Path

#: IPOPT options for MUMPS (see the module docstring)
MUMPS_OPTIONS = {"mumps_mem_percent": 200}
_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS")
_done = False


def single_blas_thread() -> None:
    """Run CasADi's OpenBLAS on one thread (once per process, after an IPOPT solver has been built,
    which loads it). Nothing when a thread count is set in the environment or the loaded library
    is not found (it is looked up among the process's mapped files, on Linux)."""
    global _done
    if _done:
        return
    if any(os.environ.get(name) for name in _THREAD_VARIABLES):
        _done = True
        return
    # the copy the solver uses: a wheel holds the library under several names, each its own file,
    # and loading another name would load another copy (not loaded yet, e.g. for another linear
    # solver: the next solver's build looks again)
    for path in _loaded("libcasadi-tp-openblas"):
        try:
            ctypes.CDLL(path).openblas_set_num_threads(ctypes.c_int(1))
        except (OSError, AttributeError):
            continue
        _done = True


def _loaded(stem: str) -> list[str]:
    """The paths of the mapped files of this process whose names start with ``stem``."""
    try:
        lines = Path("/proc/self/maps").read_text().splitlines()
    except OSError:
        return []
    paths = {line.split(maxsplit=5)[-1] for line in lines if stem in line}
    return sorted(p for p in paths if Path(p).name.startswith(stem))
