"""IPOPT's linear solver runs with one BLAS thread (ocp.core.linear_algebra), unless the user sets
a thread count; checked in fresh processes, on the copy of CasADi's OpenBLAS the solver loaded."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

SCRIPT = r"""
import ctypes, json
import casadi as ca
from ocp.core.linear_algebra import MUMPS_OPTIONS, _loaded, single_blas_thread
single_blas_thread()  # before any solver loads the library: nothing yet, and a later call still acts
x = ca.SX.sym("x", 2)
solver = ca.nlpsol("s", "ipopt", {"x": x, "f": ca.sumsqr(x - 1)},
                   {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                    **{"ipopt." + k: v for k, v in MUMPS_OPTIONS.items()}})
paths = _loaded("libcasadi-tp-openblas")
before = [ctypes.CDLL(p).openblas_get_num_threads() for p in paths]
single_blas_thread()
after = [ctypes.CDLL(p).openblas_get_num_threads() for p in paths]
solution = [float(v) for v in solver(x0=[0, 0])["x"].full().ravel()]
print(json.dumps({"paths": paths, "before": before, "after": after, "x": solution}))
"""


def _run(env: dict) -> dict:
    clean = {
        k: v
        for k, v in os.environ.items()
        if k not in ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS")
    }
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT], capture_output=True, text=True, env={**clean, **env}, timeout=120
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


# the loaded copy is found among the process's mapped files (/proc/self/maps): Linux only
linux_only = pytest.mark.skipif(sys.platform != "linux", reason="reads /proc/self/maps")


@linux_only
def test_solver_runs_one_blas_thread():
    result = _run({})
    assert result["paths"], "CasADi's wheel loads its own OpenBLAS with IPOPT's MUMPS"
    assert result["after"] == [1] * len(result["paths"])
    assert result["x"] == pytest.approx([1.0, 1.0], abs=1e-8)  # MUMPS with the workspace option solves


@linux_only
def test_a_thread_count_the_user_sets_is_kept():
    result = _run({"OPENBLAS_NUM_THREADS": "2"})
    assert result["paths"], "CasADi's wheel loads its own OpenBLAS with IPOPT's MUMPS"
    assert result["after"] == result["before"] == [2] * len(result["paths"])
