"""The workbench on an imported JSBSim aircraft (the c172x): its data envelope, linearization against
JSBSim's own (FGLinearization), a sweep, generated C, and a short maneuver.

References: the c172x file's table breakpoints (the envelope), and the ``jsbsim`` 1.3.3 wheel:
``FGLinearization`` about JSBSim's own trim (``do_trim(1)``, 100 kt, 5000 ft, as in
../shared/reference/jsbsim/checks.md).
"""

from __future__ import annotations

import json
import math
import shutil

import jsbsim_checks as checks
import numpy as np
import pytest
from jsbsim_checks import FT, jsbsim, needs_jsbsim

import ocp
from ocp.core.model_card import model_card

SPEED, ALTITUDE = 100 * 1852 / 3600, 5000 * FT  # checks.md: 100 kt, 5000 ft


@pytest.fixture(scope="module")
def c172x():
    return ocp.load_model("jsbsim:c172x")


@pytest.fixture(scope="module")
def jsbsim_trim():
    """JSBSim's trim of checks.md and the ratio of the weight its forces carry to m g0 (the flat,
    non-rotating Earth with g0 makes the aircraft 0.3 % heavier; the mass is scaled to match)."""
    return checks.jsbsim_trim("c172x", 100.0, 5000.0)


@pytest.fixture(scope="module")
def cruise(c172x):
    """checks.md: JSBSim trims the c172x at 100 kt, 5000 ft with alpha 1.195 deg and pitch trim 0.198.
    The default trim (wings level, sideslip free, flat non-rotating Earth) is close; the exact
    comparison is in tests/test_jsbsim_propulsion.py."""
    point = ocp.trim(c172x, speed=SPEED, altitude=ALTITUDE)
    assert point.success
    assert math.degrees(point.state["alpha"]) == pytest.approx(1.195, abs=0.05)
    assert point.controls["elevator"] == pytest.approx(0.198, abs=0.01)
    return point


# --- the data envelope ------------------------------------------------------------------------
def test_envelope_comes_from_the_tables_the_forces_use(c172x):
    """c172x.xml: the narrowest alpha table the forces read is Clr (roll due to yaw rate), 0..0.094
    rad; the side-force and lift tables span beta -10..10 deg; ground effect starts at h/b = 0."""
    assert c172x.states["alpha"].valid_lower == 0.0
    assert c172x.states["alpha"].valid_upper == pytest.approx(0.094)
    assert c172x.states["beta"].valid_upper == pytest.approx(math.radians(10.0))
    assert c172x.states["beta"].valid_lower == pytest.approx(-math.radians(10.0))
    assert c172x.states["h"].valid_lower == 0.0 and math.isinf(c172x.states["h"].valid_upper)
    source = c172x.summary()["data_envelope"]["alpha"]["upper_from"]
    assert "aero/alpha-rad 0..0.094" in source and "c172x.xml:" in source
    # the 737's engine tables end at Mach 1 and 60000 ft (CFM56.xml), its aerodynamics at Mach 1.8
    b737 = ocp.load_model("jsbsim:737")
    assert b737.outputs["mach"].valid_upper == pytest.approx(1.0)
    assert b737.states["h"].valid_upper == pytest.approx(60000 * FT)
    assert "CFM56.xml" in b737.summary()["data_envelope"]["mach"]["upper_from"]


def test_trim_outside_the_alpha_tables_is_flagged(c172x, cruise):
    assert cruise.within_envelope and not cruise.outside_envelope
    slow = ocp.trim(c172x, speed=60 * 1852 / 3600, altitude=ALTITUDE)
    assert slow.success and slow.state["alpha"] > 0.094
    assert slow.within_envelope is False
    assert [v.name for v in slow.outside_envelope] == ["alpha"]


def test_results_name_the_aircraft(c172x, cruise):
    """``"model"`` in every result is what ``load_model`` takes back, not the bare ``jsbsim``."""
    assert cruise.to_dict()["model"] == "jsbsim:c172x"
    assert ocp.linearize(c172x, cruise).to_dict()["model"] == "jsbsim:c172x"
    assert ocp.simulate(c172x, 0.1, cruise.state, cruise.controls).model == "jsbsim:c172x"
    assert ocp.load_model(cruise.model).label == "jsbsim:c172x"


def test_model_card_lists_the_envelope(c172x):
    """The card that ``python -m ocp models jsbsim:c172x --json`` prints (the CLI itself is run by
    tests/test_jsbsim_import.py)."""
    card = json.loads(json.dumps(model_card(c172x)))
    rows = {row["name"]: row for row in card["envelope"]}
    assert rows["alpha"]["lower"] == 0.0 and rows["alpha"]["upper"] == pytest.approx(0.094)
    assert rows["beta"]["upper"] == pytest.approx(math.radians(10.0))
    assert card["data_envelope"]["alpha"]["upper_from"].startswith("aero/alpha-rad")


# --- linearization against JSBSim's -----------------------------------------------------------
def _modes(A: np.ndarray, names: list[str], held: str) -> dict[str, complex]:
    """The modes of ``A`` with the state ``held`` removed: short period, Dutch roll, phugoid (the
    complex pairs by decreasing magnitude), roll and spiral (the two largest real eigenvalues; the
    rest are the near-zero heading, position and altitude eigenvalues)."""
    keep = [i for i, n in enumerate(names) if n != held]
    ev = np.linalg.eigvals(A[np.ix_(keep, keep)])
    pairs = sorted((z for z in ev if z.imag > 1e-3), key=abs, reverse=True)
    real = sorted((z for z in ev if abs(z.imag) <= 1e-3), key=abs, reverse=True)
    return {"short_period": pairs[0], "dutch_roll": pairs[1], "phugoid": pairs[2], "roll": real[0],
            "spiral": real[1]}  # fmt: skip


@needs_jsbsim
def test_modes_match_jsbsim_linearization(c172x, jsbsim_trim):
    """JSBSim's FGLinearization about its own trim against ocp.linearize about the same trim (mass
    scaled to JSBSim's effective gravity). JSBSim's propeller-speed row is nearly zero (d(RPM)/dt by
    RPM 2e-4 /s: its engine is not at its steady state in the zero-time-step frames of the
    linearization), so both are compared with the propeller speed held. Measured |lambda| (JSBSim):
    short period 6.0079 (6.0050), Dutch roll 2.1038 (2.1035), roll 4.4890 (4.4888), spiral 0.019080
    (0.019088), phugoid 0.2077 (0.2113, real part -0.0257 against -0.0270). The phugoid, a slow mode
    of gravity and speed, also carries JSBSim's rotating, round Earth, which the flat-Earth model
    leaves out."""
    fdm, scale = jsbsim_trim
    lin = jsbsim.FGLinearization(fdm)
    reference = _modes(np.asarray(lin.system_matrix, dtype=float), list(lin.x_names), "Rpm0")
    mass = c172x.parameters["mass"].default * scale
    point = ocp.trim(c172x, speed=SPEED, altitude=ALTITUDE, sideslip=0.0, parameters={"mass": mass})
    linear = ocp.linearize(c172x, point)
    named = {m.name: m.eigenvalue for m in linear.modes()}
    assert {"short_period", "phugoid", "dutch_roll", "roll", "spiral", "engine"} <= set(named)
    held = _modes(np.asarray(linear.A, dtype=float), list(linear.states), "rpm")
    for name, rel in (("short_period", 2e-3), ("dutch_roll", 2e-3), ("roll", 2e-3), ("spiral", 2e-3),
                      ("phugoid", 0.025)):  # fmt: skip
        assert abs(held[name]) == pytest.approx(abs(reference[name]), rel=rel), name
    assert held["phugoid"].real == pytest.approx(reference["phugoid"].real, rel=0.1)
    # with the propeller speed free (the engine mode, -1.8 /s) the modes move little
    assert abs(named["short_period"]) == pytest.approx(abs(held["short_period"]), rel=2e-3)
    assert abs(named["phugoid"]) == pytest.approx(abs(held["phugoid"]), rel=0.02)


# --- sweep, generated C, maneuver -------------------------------------------------------------
def test_sweep_over_speed(c172x):
    speeds = [45.0, SPEED, 57.0]
    result = ocp.sweep(c172x, grid={"speed": speeds}, altitude=ALTITUDE)
    assert [p.success for p in result.points] == [True, True, True]
    alphas = [p.state["alpha"] for p in result.points]
    assert alphas[0] > alphas[1] > alphas[2]  # slower: more lift coefficient
    single = ocp.trim(c172x, speed=57.0, altitude=ALTITUDE)
    assert result.points[2].state["alpha"] == pytest.approx(single.state["alpha"], abs=1e-9)


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler 'cc': install gcc")
def test_generated_c_matches_casadi(c172x, cruise, tmp_path, monkeypatch):
    """The c172x's dynamics as C (2.4 MB of C; built at -O1 here to keep the test short), compared
    with the CasADi function at random points around the trim."""
    monkeypatch.setenv("CFLAGS", "-O1")
    result = ocp.codegen("jsbsim:c172x", tmp_path / "c172x", compile=True)
    assert result.c_name == "jsbsim_c172x"  # named after the aircraft: two can be linked together
    compiled = ocp.load_compiled(result.library)
    assert compiled.state_names == c172x.state_names
    rng = np.random.default_rng(3)
    n = 200
    x0 = c172x.state_array(cruise.state)
    u0 = c172x.control_array(cruise.controls)
    spread_x = np.array([0.2 * v.nominal for v in c172x.states])
    X = x0[:, None] + rng.uniform(-1, 1, (len(x0), n)) * spread_x[:, None]
    U = np.clip(
        u0[:, None] + rng.uniform(-0.3, 0.3, (len(u0), n)),
        [[v.lower] for v in c172x.controls],
        [[v.upper] for v in c172x.controls],
    )
    P = np.tile(c172x.parameter_array({})[:, None], (1, n))
    want = np.asarray(c172x.dynamics.map(n)(X, U, P))
    got = np.asarray(compiled.dynamics.map(n)(X, U, P))
    scale = np.max(np.abs(want), axis=1, keepdims=True)
    assert np.max(np.abs(got - want) / (np.abs(want) + scale + 1e-300)) < 1e-12


def test_roll_into_a_banked_turn(c172x, cruise):
    """From the cruise trim into the 20 deg banked turn trim at the same speed in a fixed 5 s, with
    the least control effort; solved, verified by re-simulation, and inside the data envelope."""
    turn = ocp.trim(c172x, speed=SPEED, altitude=ALTITUDE, bank=math.radians(20.0))
    assert turn.success
    maneuver = ocp.Maneuver(c172x)
    phase = maneuver.add_phase("roll_in", duration=5.0, intervals=8, start=cruise, end=turn)
    phase.final(psi=None)
    maneuver.minimize_control_effort(reference=turn.controls)
    solution = maneuver.solve()
    assert solution.success
    assert solution.final_state()["phi"] == pytest.approx(math.radians(20.0), abs=1e-6)
