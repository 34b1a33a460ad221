"""The compiled node functions (ocp.maneuvers.compiled_nodes): the same values as CasADi's virtual
machine, built in the background after a solve by default and used by the next one, built at once
under OCP_COMPILED_NODES=1, never under 0, and the virtual machine when no compiler works."""

from __future__ import annotations

import shutil
import time

import casadi as ca
import numpy as np
import pytest
from test_maneuver import Rocket

from ocp.core.errors import InputError
from ocp.maneuvers import compiled_nodes
from ocp.maneuvers.node_derivatives import _node_derivatives, node_evaluators, node_function
from ocp.maneuvers.problem import Maneuver

needs_cc = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler 'cc': install gcc")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("OCP_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(compiled_nodes, "_PENDING", {})
    monkeypatch.setattr(compiled_nodes, "_STARTED", set())
    return tmp_path


def _hop() -> Maneuver:
    m = Maneuver(Rocket())
    ph = m.add_phase("hop", duration=(2.0, 20.0), intervals=6)
    ph.initial(h=0.0, v=0.0, mass=100.0).final(h=100.0, v=0.0)
    m.minimize_fuel("mass").minimize_time(0.5)
    return m


def _libraries(folder) -> list:
    return sorted(p.name for p in folder.glob("nodes-*.so"))


@needs_cc
def test_compiled_functions_give_the_virtual_machines_values(cache, monkeypatch):
    monkeypatch.setenv("OCP_COMPILED_NODES", "1")
    model = Rocket()
    rows = [0, 1, 2]
    jac, hess = node_evaluators(model, rows)
    assert jac.is_a("External") and hess.is_a("External")
    vm_jac, vm_hess = _node_derivatives(node_function(model), rows)
    rng = np.random.default_rng(1)
    for _ in range(5):
        v, p, mu = rng.uniform(1, 3, 5), [300.0], rng.normal(size=3)  # v = (h, v, mass, thrust, T)
        for a, b in zip(jac(v, p), vm_jac(v, p), strict=True):
            assert np.allclose(np.array(ca.densify(a)), np.array(ca.densify(b)), rtol=1e-13, atol=1e-13)
        assert np.allclose(np.array(ca.densify(hess(v, p, mu))), np.array(ca.densify(vm_hess(v, p, mu))),
                           rtol=1e-13, atol=1e-13)  # fmt: skip
    assert len(_libraries(cache)) == 2


@needs_cc
def test_by_default_a_solve_compiles_for_the_next_one(cache, monkeypatch):
    monkeypatch.setenv("OCP_COMPILED_NODES", "auto")
    first = _hop().solve()
    assert first.success
    deadline = time.monotonic() + 120
    # the background build: its libraries appear, then it removes its work folders
    while (len(_libraries(cache)) < 2 or list(cache.glob("nodes-*/"))) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert len(_libraries(cache)) == 2
    assert not list(cache.glob("nodes-*/"))  # its work folders are gone
    m = _hop()
    second = m.solve()
    jac, hess = node_evaluators(m.model, [0, 1, 2])
    assert jac.is_a("External") and hess.is_a("External")
    assert second.success and second.objective == pytest.approx(first.objective, rel=1e-10)
    assert second.iterations == first.iterations


def test_off_and_no_compiler_solve_on_the_virtual_machine(cache, monkeypatch):
    monkeypatch.setenv("OCP_COMPILED_NODES", "0")
    model = Rocket()
    assert not any(f.is_a("External") for f in node_evaluators(model, [0, 1, 2]))
    assert _hop().solve().success and not _libraries(cache)
    monkeypatch.setenv("OCP_COMPILED_NODES", "1")
    monkeypatch.setenv("CC", "no-such-compiler-here")
    model = Rocket()
    assert not any(f.is_a("External") for f in node_evaluators(model, [0, 1, 2]))
    assert _hop().solve().success and not _libraries(cache)


@needs_cc
def test_a_failing_compiler_leaves_no_library(cache, monkeypatch):
    monkeypatch.setenv("OCP_COMPILED_NODES", "1")
    monkeypatch.setenv("CFLAGS", "-this-flag-does-not-exist")
    assert not any(f.is_a("External") for f in node_evaluators(Rocket(), [0, 1, 2]))
    assert not _libraries(cache) and not list(cache.glob("nodes-*"))


def test_a_compiler_whose_output_is_no_library_leaves_none(cache, monkeypatch, tmp_path):
    from test_trim_compiled import fake_compiler

    monkeypatch.setenv("OCP_COMPILED_NODES", "1")
    monkeypatch.setenv("CC", str(fake_compiler(tmp_path)))
    assert not any(f.is_a("External") for f in node_evaluators(Rocket(), [0, 1, 2]))
    assert not _libraries(cache)
    # one that is in the cache already (left by an earlier build) is removed, to be built again
    monkeypatch.setenv("OCP_COMPILED_NODES", "auto")
    build = compiled_nodes.plan(node_function(Rocket()))
    build.library.write_text("not a library")
    assert compiled_nodes.evaluator(build.function, build) is build.function
    assert not build.library.exists()


def test_quasi_newton_builds_no_hessian_and_bad_mode_is_an_error(cache, monkeypatch):
    import os

    monkeypatch.setenv("OCP_COMPILED_NODES", "auto")
    solution = _hop().solve(hessian="limited-memory")
    assert solution.success
    assert all("hess" not in key for key in compiled_nodes._PENDING | dict.fromkeys(compiled_nodes._STARTED))
    old = cache / "nodes-abandoned"
    old.mkdir()
    os.utime(old, (0, 0))  # a work folder of a build killed long ago
    monkeypatch.setenv("OCP_COMPILED_NODES", "sometimes")
    with pytest.raises(InputError, match="OCP_COMPILED_NODES must be auto, 1"):
        _hop().solve()
    monkeypatch.setenv("OCP_COMPILED_NODES", "auto")
    compiled_nodes.plan(node_function(Rocket()))
    assert not old.exists()
