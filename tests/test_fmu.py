"""FMU export checked with FMPy: the archive validates, Model Exchange under FMPy's CVODE matches
``ocp.simulate`` (CVODES), Co-Simulation matches ``ocp.simulate``'s RK4 with the same step, and the
model description says what the model is (variables, units, limits, start values, structure)."""

from __future__ import annotations

import zipfile

import numpy as np
import pytest

import ocp
from ocp.core.registry import load_model

fmpy = pytest.importorskip("fmpy")
from fmpy.validation import validate_fmu  # noqa: E402

RELATIVE = 1e-9
MODELS = ("beaver", "f16", "linear_aero")


@pytest.fixture(scope="session")
def fmus(tmp_path_factory):
    """Each model exported once per session (FMI 2.0, both kinds, from a trim at its default
    condition), and the Beaver as FMI 3.0."""
    folder = tmp_path_factory.mktemp("fmus")
    out = {}
    for name in MODELS:
        out[(name, 2)] = ocp.export_fmu(name, folder / f"{name}.fmu", trim=True)
    out[("beaver", 3)] = ocp.export_fmu("beaver", folder / "beaver3.fmu", fmi_version=3, trim=True)
    return out


CASES = [(name, 2) for name in MODELS] + [("beaver", 3)]


def _deviation(model, got: dict, expected: dict) -> float:
    """Largest |got - expected| / max(|expected|, nominal) over the states and samples."""
    worst = 0.0
    for v in model.states.variables:
        a, b = np.asarray(got[v.name]), np.asarray(expected[v.name])
        worst = max(worst, float(np.max(np.abs(a - b) / np.maximum(np.abs(b), v.nominal))))
    return worst


def _start(result, model):
    return result.start["state"], result.start["controls"], result.start["parameters"]


def _perturbed(model, controls):
    """The trim controls with a small step on the first surface, so that the flight is unsteady."""
    u = dict(controls)
    first = "elevator" if "elevator" in u else model.controls.names[0]
    u[first] += 0.01
    return u


@pytest.mark.parametrize("case", CASES, ids=[f"{n}-fmi{v}" for n, v in CASES])
def test_fmu_validates_with_fmpy(fmus, case):
    assert validate_fmu(str(fmus[case].path)) == []


@pytest.mark.parametrize("case", CASES, ids=[f"{n}-fmi{v}" for n, v in CASES])
def test_model_exchange_matches_simulate(fmus, case):
    result = fmus[case]
    model = load_model(case[0])
    x0, u0, p0 = _start(result, model)
    u = _perturbed(model, u0)
    changed = {k: v for k, v in u.items() if v != u0[k]}
    duration = 2.0  # the F-16's open-loop instability grows any integration error: keep it short
    got = fmpy.simulate_fmu(
        str(result.path), fmi_type="ModelExchange", stop_time=duration, relative_tolerance=1e-12,
        output_interval=0.1, start_values=changed, output=model.states.names,
    )  # fmt: skip
    ref = ocp.simulate(model, duration, state=x0, controls=u, parameters=p0, dt=0.1, rtol=1e-12, atol=1e-12)
    assert len(got) == len(ref.time)
    assert np.allclose(got["time"], ref.time, rtol=0, atol=1e-9)
    moved = max(
        abs(ref.states[n][-1] - ref.states[n][0]) / model.states[n].nominal for n in model.states.names
    )
    assert moved > 1e-3  # the comparison is of a flight that changes
    assert _deviation(model, got, ref.states) <= RELATIVE


@pytest.mark.parametrize("case", CASES, ids=[f"{n}-fmi{v}" for n, v in CASES])
def test_co_simulation_matches_rk4(fmus, case):
    result = fmus[case]
    model = load_model(case[0])
    x0, u0, p0 = _start(result, model)
    u = _perturbed(model, u0)
    changed = {k: v for k, v in u.items() if v != u0[k]}
    got = fmpy.simulate_fmu(
        str(result.path), fmi_type="CoSimulation", stop_time=2.0, output_interval=0.1,
        start_values=changed, output=model.states.names,
    )  # fmt: skip
    ref = ocp.simulate(model, 2.0, state=x0, controls=u, parameters=p0, dt=result.dt, method="rk4")
    every = round(0.1 / result.dt)
    assert _deviation(model, got, {n: v[::every] for n, v in ref.states.items()}) <= RELATIVE


def test_co_simulation_splits_a_step_into_rk4_steps_and_a_remainder(fmus):
    """A communication step of 0.025 s with dt = 0.01 s is two RK4 steps of 0.01 s and one of
    0.005 s, as the docs say."""
    result = fmus[("beaver", 2)]
    model = load_model("beaver")
    x0, u0, p0 = _start(result, model)
    got = fmpy.simulate_fmu(
        str(result.path), fmi_type="CoSimulation", stop_time=0.1, output_interval=0.025,
        start_values={"elevator": u0["elevator"] + 0.02}, output=model.states.names,
    )  # fmt: skip
    from ocp.simulation.rk4 import rk4_step_function

    step = rk4_step_function(model.dynamics, len(model.states), len(model.controls), len(model.parameters))
    u = model.control_array({**u0, "elevator": u0["elevator"] + 0.02})
    x = model.state_array(x0)
    p = model.parameter_array(p0)
    expected = [x.copy()]
    for _ in range(4):
        for h in (0.01, 0.01, 0.005):
            x = np.asarray(step(x, u, p, h)).ravel()
        expected.append(x.copy())
    expected = {n: [e[i] for e in expected] for i, n in enumerate(model.states.names)}
    assert _deviation(model, got, expected) <= 1e-12


@pytest.mark.parametrize("case", CASES, ids=[f"{n}-fmi{v}" for n, v in CASES])
def test_model_description_names_every_variable_with_unit_and_limits(fmus, case):
    result = fmus[case]
    model = load_model(case[0])
    md = fmpy.read_model_description(str(result.path))
    by_name = {v.name: v for v in md.modelVariables}
    units = {u.name for u in md.unitDefinitions}
    for schema, causality in (
        (model.states, "local"),
        (model.controls, "input"),
        (model.parameters, "parameter"),
        (model.outputs, "output"),
    ):
        for v in schema.variables:
            fv = by_name[v.name]
            assert fv.causality == causality
            if v.unit not in ("-", ""):
                assert fv.unit == v.unit and v.unit in units
            assert fv.description == v.description
    for v in model.controls.variables:  # the model's control travel as min/max
        assert float(by_name[v.name].min) == pytest.approx(v.lower)
        assert float(by_name[v.name].max) == pytest.approx(v.upper)
    for name, value in result.start["state"].items():  # start values are the trim's
        assert float(by_name[name].start) == value
    assert len(md.derivatives) == len(model.states)
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.defaultExperiment.stepSize is not None


def test_dependencies_follow_the_physics(fmus):
    """From the Jacobian's sparsity: the altitude rate depends on the speed and the attitude but on
    no control; the speed rate depends on the throttle-like and surface controls."""
    md = fmpy.read_model_description(str(fmus[("f16", 2)].path))
    deps = {d.variable.name: {x.name for x in d.dependencies} for d in md.derivatives}
    assert {"V", "alpha", "beta", "phi", "theta"} <= deps["der(h)"]
    assert not deps["der(h)"] & {"throttle", "elevator", "aileron", "rudder"}
    assert "north" not in deps["der(V)"] and "elevator" in deps["der(V)"]
    assert deps["der(north)"] <= {"V", "alpha", "beta", "phi", "theta", "psi"}


def test_archive_layout_and_rebuild_from_sources(fmus, tmp_path):
    """The archive holds the description, the binary and sources with a build description; the
    sources it lists compile into a library that behaves as the shipped one."""
    import subprocess
    import xml.etree.ElementTree as ET

    from ocp.fmu.check import FmiLibrary

    result = fmus[("beaver", 2)]
    with zipfile.ZipFile(result.path) as zf:
        names = set(zf.namelist())
        zf.extractall(tmp_path / "fmu")
    assert {"modelDescription.xml", "binaries/linux64/beaver.so", "sources/buildDescription.xml"} <= names
    build = ET.parse(tmp_path / "fmu/sources/buildDescription.xml").getroot()
    sources = [e.get("name") for e in build.iter("SourceFile")]
    lib = tmp_path / "rebuilt.so"
    subprocess.run(
        ["cc", "-O2", "-fPIC", "-shared", "-o", str(lib), *sources, "-lm"],
        cwd=tmp_path / "fmu/sources", check=True, capture_output=True,
    )  # fmt: skip
    model = load_model("beaver")
    x0, u0, p0 = (model.state_array(result.start["state"]), model.control_array(result.start["controls"]),
                  model.parameter_array(result.start["parameters"]))  # fmt: skip
    fmi = FmiLibrary(lib, 2)
    c = fmi.instantiate(result.guid, cosimulation=False)
    assert c and fmi.initialize(c) == 0
    status, xdot = fmi.derivatives(c, len(model.states))
    fmi.free(c)
    assert status == 0
    assert np.allclose(xdot, np.asarray(model.dynamics(x0, u0, p0)).ravel(), rtol=1e-12, atol=1e-12)
