"""Linearization: exact Jacobians against central finite differences and the published F-16
Jacobian; names, subsets, export; stability derivatives; static criteria; the CLI and scenario."""

from __future__ import annotations

import importlib.util
import json
import math

import numpy as np
import pytest

import ocp
from ocp.core.errors import InputError, UnknownNameError
from ocp.core.units import FT
from ocp.linear.linearization import linearize
from ocp.linear.stability import force_moment_function, reference_geometry, static_criteria


@pytest.fixture(scope="module")
def beaver_model():
    return ocp.load_model("beaver")


@pytest.fixture(scope="module")
def beaver_trims(beaver_model):
    return {
        "level": ocp.trim(beaver_model, speed=45.0, altitude=609.6),
        "turn": ocp.trim(beaver_model, speed=45.0, altitude=609.6, bank=math.radians(30)),
        "climb": ocp.trim(beaver_model, speed=40.0, altitude=609.6, climb_angle=math.radians(3)),
    }


@pytest.fixture(scope="module")
def f16_model():
    from ocp.models.f16 import F16

    return F16()


def central_jacobians(model, point):
    """Central finite differences of f and of the outputs, step scaled by each variable's nominal."""
    x0 = model.state_array(point.state)
    u0 = model.control_array(point.controls)
    p = model.parameter_array(point.parameters)

    def f(x, u):
        return np.asarray(model.dynamics(x, u, p)).ravel()

    def g(x, u):
        return np.asarray(model.output_function(x, u, p)).ravel()

    def jac(fun, z0, which, nominal):
        cols = []
        for i in range(len(z0)):
            h = 1e-6 * max(abs(nominal[i]), 1e-3)
            zp, zm = z0.copy(), z0.copy()
            zp[i] += h
            zm[i] -= h
            if which == "x":
                cols.append((fun(zp, u0) - fun(zm, u0)) / (2 * h))
            else:
                cols.append((fun(x0, zp) - fun(x0, zm)) / (2 * h))
        return np.array(cols).T

    xn, un = model.states.nominal, model.controls.nominal
    return jac(f, x0, "x", xn), jac(f, u0, "u", un), jac(g, x0, "x", xn), jac(g, u0, "u", un)


@pytest.mark.parametrize("case", ["level", "turn", "climb"])
def test_beaver_jacobians_match_central_differences(beaver_model, beaver_trims, case):
    point = beaver_trims[case]
    assert point.success
    lin = linearize(beaver_model, point, outputs="all")
    A, B, C, D = central_jacobians(beaver_model, point)
    for exact, fd in ((lin.A, A), (lin.B, B), (lin.C, C), (lin.D, D)):
        scale = np.maximum(np.abs(fd), 1.0)
        assert np.max(np.abs(exact - fd) / scale) < 1e-6


def test_f16_jacobian_matches_central_differences(f16_model):
    point = ocp.trim(f16_model, speed=502 * FT, parameters={"xcg": 0.35})
    lin = linearize(f16_model, point, outputs=["load_factor", "mach"])
    A, B, _, _ = central_jacobians(f16_model, point)
    oi = f16_model.outputs.indices(["load_factor", "mach"])
    assert np.max(np.abs(lin.A - A) / np.maximum(np.abs(A), 1.0)) < 1e-5
    assert np.max(np.abs(lin.B - B) / np.maximum(np.abs(B), 1.0)) < 1e-5
    assert lin.C.shape == (len(oi), len(f16_model.states))


def test_f16_longitudinal_jacobian_published(f16_model):
    """Stevens & Lewis, Aircraft Control and Simulation, 2nd ed., Example 3.7-3: wings-level trim
    at Vt = 502 ft/s, h = 0, xcg = 0.30, throttle held; states [Vt ft/s, alpha, theta, q]."""
    book = np.array([
        [-2.0244e-2, 7.8763, -3.2170e1, -6.5020e-1],
        [-2.5372e-4, -1.0190, 0.0, 9.0484e-1],
        [0.0, 0.0, 0.0, 1.0],
        [7.9472e-11, -2.4982, 0.0, -1.3861],
    ])  # fmt: skip
    # to SI: rows/columns of Vt scale by ft -> m
    to_si = np.diag([FT, 1.0, 1.0, 1.0])
    book_si = to_si @ book @ np.linalg.inv(to_si)
    point = ocp.trim(f16_model, speed=502 * FT, altitude=0.0, parameters={"xcg": 0.30}, enforce_limits=False)
    ours = linearize(f16_model, point).subset(states=["V", "alpha", "theta", "q"]).A
    assert np.allclose(ours, book_si, rtol=2e-3, atol=2e-4)


def test_names_units_and_subsets(beaver_model, beaver_trims):
    lin = linearize(beaver_model, beaver_trims["level"], outputs=["load_factor", "flight_path_angle"])
    assert lin.states == beaver_model.state_names
    assert lin.inputs == beaver_model.control_names
    assert lin.state_units[:3] == ["m/s", "rad", "rad"]
    assert lin.output_units == ["-", "rad"]
    lon = lin.longitudinal()
    assert lon.states == ["V", "alpha", "q", "theta"]
    assert "elevator" in lon.inputs and "aileron" not in lon.inputs
    lat = lin.lateral()
    assert lat.states == ["beta", "p", "r", "phi"] and lat.inputs == ["aileron", "rudder"]
    assert lat.entry("A", "p", "beta") == lin.entry("A", "p", "beta")
    red = lin.reduce()
    assert red.states == ["V", "alpha", "beta", "p", "q", "r", "phi", "theta"]
    assert lin.reduce(position=True, heading=True).states == lin.states
    with pytest.raises(UnknownNameError, match="allowed: V, alpha"):
        lin.subset(states=["V", "gamma"])
    with pytest.raises(UnknownNameError, match="load_factor"):
        linearize(beaver_model, beaver_trims["level"], outputs=["g_load"])
    with pytest.raises(UnknownNameError, match="matrix"):
        lin.entry("E", "V", "V")


def test_model_states_kept_or_dropped(f16_model):
    point = ocp.trim(f16_model, speed=502 * FT, parameters={"xcg": 0.35})
    lin = linearize(f16_model, point)
    assert "power" in lin.reduce().states
    assert "power" not in lin.reduce(model_states=False).states
    assert lin.longitudinal(model_states=True).states == ["V", "alpha", "q", "theta", "power"]


def test_output_rows_are_physical(beaver_model, beaver_trims):
    """flight_path_angle = theta - alpha in wings-level flight: its row is +1 on theta, -1 on alpha."""
    lin = linearize(beaver_model, beaver_trims["level"], outputs=["flight_path_angle", "mach"])
    assert lin.entry("C", "flight_path_angle", "theta") == pytest.approx(1.0, abs=1e-3)
    assert lin.entry("C", "flight_path_angle", "alpha") == pytest.approx(-1.0, abs=1e-3)
    a = lin.y0["mach"] * 0 + 1.0 / (lin.x0["V"] / lin.y0["mach"])
    assert lin.entry("C", "mach", "V") == pytest.approx(a, rel=1e-9)


def test_export_json_npz_and_statespace(beaver_model, beaver_trims, tmp_path):
    lin = linearize(beaver_model, beaver_trims["level"], outputs=["load_factor"]).reduce()
    d = json.loads(json.dumps(lin.to_dict()))
    assert np.allclose(np.array(d["A"]), lin.A)
    assert d["states"] == lin.states and d["output_units"] == ["-"]
    path = lin.to_npz(tmp_path / "beaver.npz")
    z = np.load(path)
    assert np.allclose(z["B"], lin.B) and list(z["states"]) == lin.states
    if importlib.util.find_spec("control") is None:
        with pytest.raises(InputError, match="pip install control"):
            lin.to_statespace()
    else:
        ss = lin.to_statespace()
        assert list(ss.state_labels) == lin.states


@pytest.mark.skipif(importlib.util.find_spec("control") is None, reason="python-control is not installed")
def test_statespace_keeps_the_dynamic_states_by_default(beaver_model, beaver_trims):
    """Position and heading are integrators: exported by default they would add poles at zero."""
    lin = linearize(beaver_model, beaver_trims["level"], outputs=["load_factor"])
    assert {"north", "east", "h", "psi"} <= set(lin.states)
    ss = lin.to_statespace()
    assert not {"north", "east", "h", "psi"} & set(ss.state_labels)
    assert list(ss.output_labels) == ["load_factor"]
    reduced = lin.reduce()
    assert np.allclose(np.sort_complex(ss.poles()), np.sort_complex(reduced.eigenvalues()), atol=1e-9)
    full = lin.to_statespace(full=True)
    assert list(full.state_labels) == lin.states
    # north, east and psi are pure integrators: three exact zero poles more than the dynamic model
    assert np.sum(np.abs(full.poles()) < 1e-9) == np.sum(np.abs(ss.poles()) < 1e-9) + 3


def test_linear_response_follows_exact_exponential(beaver_model, beaver_trims):
    """Free response is x(t) = expm(A t) x0: check against the eigen-decomposition."""
    from ocp.linear.response import expm

    lin = linearize(beaver_model, beaver_trims["level"]).lateral()
    w, V = np.linalg.eig(lin.A)
    t = 2.5
    ref = (V @ np.diag(np.exp(w * t)) @ np.linalg.inv(V)).real
    assert np.allclose(expm(lin.A * t), ref, atol=1e-10)


def test_rejects_failed_trim_and_other_model(beaver_model, beaver_trims):
    point = beaver_trims["level"]
    with pytest.raises(InputError, match="mapping"):
        linearize(beaver_model, 42)
    other = type(point)(**{**point.__dict__, "model": "f16"})
    with pytest.raises(InputError, match="of model 'f16'"):
        linearize(beaver_model, other)


# --- stability derivatives ------------------------------------------------------------------------


def _coefficients_numeric(model, x, u, p, alpha0, geo):
    """Stability-axis coefficients from the body force and moment, computed with NumPy."""
    F, M, qbar, _, _ = (
        np.asarray(v, dtype=float).ravel() for v in force_moment_function(model)(x, u, p, 0, 0)
    )
    alpha = x[model.state_names.index("alpha")]
    qS = qbar[0] * geo["S"]
    ca, sa, c0, s0 = math.cos(alpha), math.sin(alpha), math.cos(alpha0), math.sin(alpha0)
    return {
        "C_D": -(F[0] * ca + F[2] * sa) / qS,
        "C_Y": F[1] / qS,
        "C_L": -(-F[0] * sa + F[2] * ca) / qS,
        "C_l": (M[0] * c0 + M[2] * s0) / (qS * geo["b"]),
        "C_m": M[1] / (qS * geo["cbar"]),
        "C_n": (-M[0] * s0 + M[2] * c0) / (qS * geo["b"]),
    }


def test_derivatives_match_finite_differences(beaver_model, beaver_trims):
    point = beaver_trims["level"]
    lin = linearize(beaver_model, point)
    der = lin.stability_derivatives()
    geo = reference_geometry(beaver_model)
    x0 = beaver_model.state_array(point.state)
    u0 = beaver_model.control_array(point.controls)
    p = beaver_model.parameter_array(point.parameters)
    a0 = point.state["alpha"]
    V0 = point.state["V"]

    def fd(state, factor, control=None):
        i = (
            beaver_model.state_names.index(state)
            if control is None
            else beaver_model.control_names.index(control)
        )
        h = 1e-6
        xp, xm, up, um = x0.copy(), x0.copy(), u0.copy(), u0.copy()
        if control is None:
            xp[i] += h
            xm[i] -= h
        else:
            up[i] += h
            um[i] -= h
        cp = _coefficients_numeric(beaver_model, xp, up, p, a0, geo)
        cm = _coefficients_numeric(beaver_model, xm, um, p, a0, geo)
        return {k: (cp[k] - cm[k]) / (2 * h) * factor for k in cp}

    checks = {
        "alpha": fd("alpha", 1.0),
        "beta": fd("beta", 1.0),
        "q": fd("q", 2 * V0 / geo["cbar"]),
        "u": fd("V", V0),
        "elevator": fd(None, 1.0, control="elevator"),
        "aileron": fd(None, 1.0, control="aileron"),
    }
    for var, values in checks.items():
        for coef, value in values.items():
            assert der.nondimensional[f"{coef}_{var}"] == pytest.approx(value, rel=1e-5, abs=1e-6), (
                coef,
                var,
            )
    # stability-axis roll rate: p_s = p cos(a0) + r sin(a0)
    dp, dr = fd("p", 1.0), fd("r", 1.0)
    for coef in ("C_l", "C_n", "C_Y"):
        expected = (dp[coef] * math.cos(a0) + dr[coef] * math.sin(a0)) * 2 * V0 / geo["b"]
        assert der.nondimensional[f"{coef}_p"] == pytest.approx(expected, rel=1e-5, abs=1e-6)


def test_derivatives_against_published_beaver_data(beaver_model, beaver_trims):
    """Tjee & Mulder (FDC) data: C_Y is linear in beta with CYb, body y = stability y; C_m depends
    on q through Cmq q cbar/V, i.e. C_m_q = 2 Cmq in the cbar/(2V) convention."""
    der = linearize(beaver_model, beaver_trims["level"]).stability_derivatives()
    aero = beaver_model.data["aero"]
    assert der["C_Y_beta"] == pytest.approx(aero["CY"]["CYb"], rel=1e-12)
    assert der["C_m_q"] == pytest.approx(2 * aero["Cm"]["Cmq"], rel=1e-12)
    # level flight: lift balances weight (thrust inclination small), n_alpha physical
    W = der.trim["mass"] * 9.80665
    assert der.coefficients["C_L"] * der.trim["qbar"] * der.reference["S"] == pytest.approx(W, rel=0.05)


def test_dimensional_derivatives_consistent_with_A(beaver_model, beaver_trims):
    """With p = r = 0 and no cross inertia coupling, q_dot = M / Iyy: M_q and M_alpha are A's entries
    (plus the alpha_dot path, zero for the Beaver); X_u is dV_dot/dV minus the gravity-free part."""
    lin = linearize(beaver_model, beaver_trims["level"])
    der = lin.stability_derivatives()
    assert der.dimensional["M_q"] == pytest.approx(lin.entry("A", "q", "q"), rel=1e-9)
    assert der.dimensional["M_alpha"] == pytest.approx(lin.entry("A", "q", "alpha"), rel=1e-9)
    qS = der.trim["qbar"] * der.reference["S"]
    cbar, V0 = der.reference["cbar"], der.trim["V"]
    assert der.dimensional["M_q"] == pytest.approx(
        qS * cbar * der["C_m_q"] * cbar / (2 * V0) / der.trim["Iyy_s"], rel=1e-9
    )


def test_static_criteria_each_side_of_threshold():
    good = {"C_L_alpha": 5.0, "C_m_alpha": -0.5, "C_n_beta": 0.1, "C_l_beta": -0.1, "C_m_q": -10.0,
            "C_l_p": -0.4, "C_n_r": -0.1, "C_Y_beta": -0.5}  # fmt: skip
    rows = {r["derivative"]: r for r in static_criteria(good)}
    assert all(r["pass"] for r in rows.values())
    assert rows["static_margin"]["value"] == pytest.approx(0.1)
    bad = {k: -v for k, v in good.items()}
    rows = {r["derivative"]: r for r in static_criteria(bad)}
    assert not any(r["pass"] for k, r in rows.items() if k != "static_margin")
    rows = {r["derivative"]: r for r in static_criteria({"C_m_alpha": 1e-6, "C_L_alpha": 5.0})}
    assert rows["C_m_alpha"]["pass"] is False and rows["static_margin"]["pass"] is False
    rows = {r["derivative"]: r for r in static_criteria({"C_m_alpha": -1e-6, "C_L_alpha": 5.0})}
    assert rows["C_m_alpha"]["pass"] is True and rows["static_margin"]["pass"] is True


# --- CLI and scenario -----------------------------------------------------------------------------


def _run_cli(argv):
    from ocp.cli import linearize_command as cmd
    from ocp.cli.parser import OneLineParser

    parser = OneLineParser(prog="ocp")
    sub = parser.add_subparsers(parser_class=OneLineParser)
    cmd.add_parser(sub)
    args = parser.parse_args(argv)
    return args.func(args)


def test_cli_json_fields(capsys, tmp_path):
    status = _run_cli(["linearize", "beaver", "--speed", "45", "--altitude", "2000ft",
                       "--outputs", "load_factor,flight_path_angle", "--class", "I", "--category", "B",
                       "--json", "--plot", str(tmp_path)])  # fmt: skip
    assert status == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("trim", "states", "inputs", "outputs", "A", "B", "C", "D", "modes", "derivatives",
                "criteria", "handling_qualities"):  # fmt: skip
        assert key in data
    assert data["trim"]["success"] and data["trim"]["model"] == "beaver"
    assert data["outputs"] == ["load_factor", "flight_path_angle"]
    assert np.array(data["A"]).shape == (12, 12) and np.array(data["D"]).shape == (2, 6)
    names = [m["name"] for m in data["modes"]]
    assert {"short_period", "phugoid", "dutch_roll", "roll", "spiral"} <= set(names)
    for m in data["modes"]:
        assert {"name", "eigenvalue", "natural_frequency", "damping_ratio", "period_s", "time_constant_s",
                "stable"} <= set(m)  # fmt: skip
        assert len(m["eigenvalue"]) == 2
    assert data["handling_qualities"]["aircraft_class"] == "I"
    assert all(c["paragraph"].startswith("3.") for c in data["handling_qualities"]["criteria"])
    assert sorted(p.rsplit("/", 1)[-1] for p in data["plots"]) == [
        "beaver_linear_doublets.png", "beaver_linear_s_plane.png"]  # fmt: skip


def test_cli_unknown_output_lists_allowed():
    with pytest.raises(UnknownNameError, match=r"allowed: .*load_factor"):
        _run_cli(["linearize", "beaver", "--outputs", "nz"])


def test_scenario_task(tmp_path):
    from ocp.scenario.linear_task import run_linearize_task

    task = {"kind": "linearize", "model": "beaver", "speed": "45m/s", "altitude": "2000ft",
            "outputs": ["load_factor"], "plot": False, "aircraft_class": "I", "category": "B"}  # fmt: skip
    result = run_linearize_task(task, tmp_path, "cruise")
    assert result.success
    data = json.loads((tmp_path / "cruise.json").read_text())
    assert data["outputs"] == ["load_factor"] and "modes" in data
    from ocp.core.errors import ScenarioError

    with pytest.raises(ScenarioError, match="unknown key 'outputz'"):
        run_linearize_task({**task, "outputz": []}, tmp_path, "bad")


def test_a_point_given_by_hand_is_checked_and_judged_as_a_trim_is():
    """A mapping of state and controls: refused where ocp.simulate would refuse it as a start
    (limits, atmosphere, the Euler singularity); outside the data envelope it is linearized and
    says so, as a trim does."""
    import math

    import pytest

    import ocp

    model = ocp.load_model("beaver")
    trim = ocp.trim(model, 45.0)
    for change, message in (
        ({"V": -45.0}, "state V = -45 m/s is outside its limits"),
        ({"h": 1e7}, "outside the atmosphere model"),
        ({"theta": math.pi / 2}, "Euler-angle singularity"),
    ):
        with pytest.raises(ocp.InputError, match=message):
            ocp.linearize(model, {"state": {**trim.state, **change}, "controls": trim.controls})
    with pytest.raises(ocp.InputError, match="control elevator = 5 rad"):
        ocp.linearize(model, {"state": trim.state, "controls": {**trim.controls, "elevator": 5.0}})
    fast = ocp.linearize(model, {"state": {**trim.state, "V": 60.0}, "controls": trim.controls})
    assert fast.success and fast.within_envelope is False
    assert [v.name for v in fast.outside_envelope] == ["V"]
    inside = ocp.linearize(model, {"state": trim.state, "controls": trim.controls})
    assert inside.within_envelope is True and inside.outside_envelope == []
