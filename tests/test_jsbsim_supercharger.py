"""Supercharged piston engines (FGPiston's boost speeds), checked against JSBSim itself.

References: the ``jsbsim`` 1.3.3 wheel: the manifold pressure and brake power JSBSim's piston
engine reaches at its steady state (``FGPropulsion::GetSteadyState``) at random altitudes,
speeds, throttles and mixtures, for the Boeing 314's Wright GR-2600 (one boost speed, a take-off
boost above throttle 0.98) and the P-51D's Packard V-1650-7 (two speeds, manual gear at speed 0)
and a Merlin 61 (two speeds, automatic gear change), the last two run in the Boeing 314 in place
of its own engine, and JSBSim's own trims (the coverage rows).
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from jsbsim_checks import jsbsim, needs_jsbsim

from ocp.jsbsim import coverage, reference
from ocp.jsbsim.files import parse
from ocp.jsbsim.piston import INHGTOPA, Piston

WRIGHT = "engine/WrightGR-2600.xml"
PACKARD = "aircraft/p51d/Engines/Packard-V-1650-7.xml"
MERLIN = "engine/engRRMerlin61.xml"  # two speeds, automatic gear change at 13000 ft, no valve limit


def _root_with_engine(tmp_path: Path, engine: str) -> Path:
    """A JSBSim root folder whose Boeing 314 has the engine file ``engine`` (a path in JSBSim's own
    root) in place of its Wright GR-2600: the P-51D's own systems keep its engine from running
    in a plain initial condition, the flying boat's propellers suit a 1700 hp engine too."""
    jsb = Path(jsbsim.get_default_root_dir())
    root = tmp_path / "root"
    (root / "aircraft").mkdir(parents=True)
    (root / "aircraft" / "Boeing314").symlink_to(jsb / "aircraft" / "Boeing314")
    (root / "systems").symlink_to(jsb / "systems")
    (root / "engine").mkdir()
    for f in (jsb / "engine").iterdir():
        (root / "engine" / f.name).symlink_to(f)
    (root / WRIGHT).unlink()
    (root / WRIGHT).write_text((jsb / engine).read_text())
    return root


def _jsbsim_engine(root: Path, rng):
    """JSBSim's Boeing 314 at a random level state with its engines running at their steady state."""
    fdm = reference.executive(root, "Boeing314")
    altitude = rng.uniform(0.0, 22000.0)
    fdm["ic/vt-kts"], fdm["ic/h-sl-ft"] = rng.uniform(110, 200), altitude
    throttle = rng.choice([rng.uniform(0.3, 0.97), rng.uniform(0.985, 1.0)])
    # leaned with the ambient pressure, as a pilot does (full rich stops the engine up high)
    mixture = min(1.0, rng.uniform(0.8, 1.0) * (1 - 6.8756e-6 * altitude) ** 5.2559)
    commands = {}
    for i in range(fdm.get_propulsion().get_num_engines()):
        commands[f"fcs/throttle-cmd-norm[{i}]"], commands[f"fcs/mixture-cmd-norm[{i}]"] = throttle, mixture
    reference.start_engines(fdm, commands)
    with reference.quiet_jsbsim_output():
        fdm.get_propulsion().get_steady_state()
    return fdm


@needs_jsbsim
@pytest.mark.parametrize("engine_file", [WRIGHT, PACKARD, MERLIN])
def test_boosted_manifold_pressure_and_power_match_jsbsim(engine_file, tmp_path):
    """At JSBSim's steady engine speed, throttle and mixture positions and air data, the
    translated engine's manifold pressure and brake power equal JSBSim's (map-inhg, power-hp) to
    rounding, at and below the boost-control valve's limit and through the take-off boost."""
    root = _root_with_engine(tmp_path, engine_file)
    engine = Piston(parse(root / WRIGHT), 0)
    assert engine.supercharger is not None
    rng = np.random.default_rng(3)
    worst_map = worst_hp = 0.0
    clipped, speeds = 0, set()
    for _ in range(8):
        fdm = _jsbsim_engine(root, rng)
        env = SimpleNamespace(pressure=fdm["atmosphere/P-psf"], total_pressure=fdm["propulsion/pt-lbs_sqft"],
                              temperature=fdm["atmosphere/T-R"])  # fmt: skip
        out = engine.power(fdm["propulsion/engine[0]/engine-rpm"], fdm["fcs/throttle-pos-norm[0]"],
                           fdm["fcs/mixture-pos-norm[0]"], env)  # fmt: skip
        ref_map, ref_hp = fdm["propulsion/engine[0]/map-inhg"], fdm["propulsion/engine[0]/power-hp"]
        worst_map = max(worst_map, abs(float(out["map_inhg"]) - ref_map) / ref_map)
        worst_hp = max(worst_hp, abs(float(out["hp"]) - ref_hp) / abs(ref_hp))
        clipped += float(out["map_inhg"]) * INHGTOPA >= min(engine.supercharger.rated_map) - 1.0
        speeds.add(fdm["propulsion/engine[0]/boost-speed"])
    assert worst_map < 1e-9 and worst_hp < 1e-9, (worst_map, worst_hp)
    if engine.supercharger.override:  # no valve: the boost grows with the speed
        assert speeds == {0, 1}  # both gears were checked, JSBSim having changed to the second
    else:
        assert 0 < clipped < 8  # both sides of the boost-control valve's limit were checked


@needs_jsbsim
def test_supercharger_check_drops_speeds_as_jsbsim_does():
    """The GR-2600 declares two speeds but gives the second no rated boost (its file repeats
    ratedboost1): FGPiston keeps one speed, with the take-off boost; the Packard's manual gear
    stays at speed 0."""
    root = Path(jsbsim.get_default_root_dir())
    wright = Piston(parse(root / WRIGHT), 0).supercharger
    assert wright.count == 1 and wright.takeoff and not wright.manual
    packard = Piston(parse(root / PACKARD), 0).supercharger
    assert packard.count == 2 and packard.manual


@needs_jsbsim
@pytest.mark.parametrize(
    "name",
    [
        "Boeing314",  # four supercharged engines; its aerodynamics read the flight-path angle
        "Camel",  # forces/load-factor in its pitch moment; sense and p-factor in the aircraft's <thruster>
        "OV10",  # its drag reads the throttle position, which no component writes
        "Concorde",  # augmethod 0 and <property> declarations in <propulsion>
    ],
)
def test_aircraft_that_need_these_translations_match_jsbsim(name):
    row = coverage.check_aircraft(name, jsbsim.get_default_root_dir(), True)
    assert all(row[c] for c in coverage.COLUMNS), row["reason"]
