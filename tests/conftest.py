"""Shared fixtures: a force-free rigid body for physics invariants; a cache folder of the session.

The tests run against the installed ``ocp`` (``pip install .`` or ``pip install -e .``): the
repository's ``models/`` and ``scenarios/`` folders are the packages ``ocp.models`` and
``ocp.scenarios`` only through the installation, so the repository root, which ``python -m pytest``
puts first on ``sys.path``, is taken off it before anything imports ``ocp``.
"""

from __future__ import annotations

import copy
import json
import os
import sys
from pathlib import Path

_ROOT = Path(__file__).resolve().parent.parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _ROOT]

# The compiled trims of this session live in a folder of its own (inherited by the commands the
# tests start), not in the user's cache.
if "OCP_CACHE_DIR" not in os.environ:
    import tempfile

    os.environ["OCP_CACHE_DIR"] = tempfile.mkdtemp(prefix="ocp-test-cache-")
# Maneuvers solve on CasADi's virtual machine here: by default every solve of a new model would
# start a compilation in the background, which would outlive the tests and share their cores.
# tests/test_compiled_nodes.py tests the compiled node functions in each mode.
os.environ.setdefault("OCP_COMPILED_NODES", "0")

# ruff: noqa: E402
import casadi as ca
import pytest

from ocp.core.model import positive
from ocp.core.variables import Variable
from ocp.physics.aircraft import FlightState, MassProperties, RigidBodyAircraft
from ocp.physics.rigid_body import inertia_tensor
from ocp.scenario import maneuver_task


class FreeBody(RigidBodyAircraft):
    """A rigid body with no aerodynamic force or moment: gravity only, with an optional rotor h.

    Parameter ``gravity`` (m/s^2) may be set to 0 for a torque- and force-free body.
    """

    name = "free_body"
    description = "force-free rigid body (tests)"

    def control_variables(self):
        return [Variable("dummy", "-", "unused control")]

    def parameter_variables(self):
        return [
            positive("mass", "kg", "mass", 1000.0),
            positive("Ixx", "kg m^2", "", 1000.0),
            positive("Iyy", "kg m^2", "", 2000.0),
            positive("Izz", "kg m^2", "", 2500.0),
            Variable("Ixy", "kg m^2", "", default=0.0),
            Variable("Ixz", "kg m^2", "", default=0.0),
            Variable("Iyz", "kg m^2", "", default=0.0),
            Variable("hx", "kg m^2/s", "rotor angular momentum, body x", default=0.0),
            Variable("hy", "kg m^2/s", "rotor angular momentum, body y", default=0.0),
            Variable("hz", "kg m^2/s", "rotor angular momentum, body z", default=0.0),
            Variable("gravity", "m/s^2", "gravitational acceleration", default=9.80665, lower=0.0),
        ]

    def mass_properties(self, fs: FlightState) -> MassProperties:
        p = fs.parameters
        J = inertia_tensor(p["Ixx"], p["Iyy"], p["Izz"], p["Ixy"], p["Ixz"], p["Iyz"])
        return MassProperties(p["mass"], J, ca.vertcat(p["hx"], p["hy"], p["hz"]))

    def gravity(self, h, fs):
        return fs.parameters["gravity"]

    def forces_and_moments(self, fs: FlightState):
        return ca.DM.zeros(3), ca.DM.zeros(3)


@pytest.fixture(scope="session")
def free_body_quaternion():
    return FreeBody(layout="quaternion")


@pytest.fixture(scope="session")
def free_body_wind():
    return FreeBody(layout="wind")


@pytest.fixture(scope="session")
def beaver():
    import ocp

    return ocp.load_model("beaver")


# --- expensive maneuver solves, once per test session ----------------------------------------------
_SOLVED: dict[str, tuple] = {}
_SOLVE_TASK = maneuver_task.solve_task  # the real one, before any test replaces it


def solve_once(task: dict, progress=None):
    """``ocp.scenario.maneuver_task.solve_task``, solved once per distinct task in a test session:
    the scenario-file tests and the maneuver checks share the F-16 loop and reversal solutions."""
    key = json.dumps(task, sort_keys=True, default=str)
    if key not in _SOLVED:
        _SOLVED[key] = _SOLVE_TASK(copy.deepcopy(task), progress)
    return _SOLVED[key]


@pytest.fixture
def shared_solves(monkeypatch):
    """Scenario runs in this test reuse the session's maneuver solutions."""
    monkeypatch.setattr(maneuver_task, "solve_task", solve_once)
    return solve_once


# --- hypothesis: derandomized in CI ----------------------------------------------------------------
try:
    from hypothesis import settings as _hypothesis_settings
except ImportError:  # pragma: no cover - hypothesis is in the test extra
    pass
else:
    _hypothesis_settings.register_profile("ci", derandomize=True, print_blob=True)
    _hypothesis_settings.register_profile("dev")
    _hypothesis_settings.load_profile(
        "ci" if os.environ.get("CI") else os.environ.get("HYPOTHESIS_PROFILE", "dev")
    )
