"""The NLP's derivatives assembled from one node's (ocp.maneuvers.node_derivatives) against CasADi's
own automatic differentiation of the same NLP, and the same optimum as the whole NLP expanded."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from test_maneuver import DoubleIntegrator, Rocket

import ocp
from ocp.maneuvers.nlp import ManeuverNLP
from ocp.maneuvers.problem import Maneuver

OPTIONS = {"hessian": "exact", "max_iterations": 50, "tolerance": 1e-8, "ipopt": {}, "expand": None}


def _rocket_two_phases() -> Maneuver:
    """Integral (fuel, effort) and time objective, an output-free model, a nonlinear path
    expression of states and controls, two phases with free durations."""
    m = Maneuver(Rocket())
    up = m.add_phase("up", duration=(1.0, 20.0), intervals=4)
    up.initial(h=0.0, v=0.0, mass=100.0)
    up.subject_to(lambda v: v["thrust"] * v["v"] / v["mass"], lower=-1e4, upper=1e4, name="power")
    coast = m.add_phase("coast", duration=(1.0, 20.0), intervals=3)
    coast.final(h=100.0, v=0.0)
    m.minimize_fuel("mass").minimize_control_effort(weight=0.01).minimize_time(0.5)
    return m


def _beaver_turn() -> Maneuver:
    """An aircraft: output path bounds (nonlinear outputs), an expression of outputs, a final
    condition on an output, an integral of an output, rate limits (and their penalty)."""
    model = ocp.load_model("beaver")
    point = ocp.trim(model, speed=45.0, altitude=1000.0)
    m = Maneuver(model)
    ph = m.add_phase("turn", duration=(3.0, 12.0), intervals=4, start=point)
    ph.bounds(alpha=(-0.1, 0.25), load_factor=(0.5, 2.5))
    ph.subject_to(lambda v: v["alpha"] ** 2 + v["beta"] ** 2, upper=0.1, name="angles")
    ph.final(flight_path_angle=0.0)
    ph.rate_limits(aileron=0.5, rudder=0.5)
    m.minimize_time().minimize_integral(lambda v: v["load_factor"] ** 2, weight=0.1)
    return m


def _derivative_mismatch(m: Maneuver) -> dict[str, float]:
    nlp = ManeuverNLP(m, {p.name: p.mesh for p in m.phases}, OPTIONS)
    assert nlp.derivatives == "nodes"
    given = nlp._derivative_options
    w, p, f, g = (nlp._nlp[k] for k in ("x", "p", "f", "g"))
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", g.numel())
    reference = {  # CasADi's MX derivatives of the NLP as IPOPT evaluates it
        "grad_f": ca.Function("g", [w, p], [ca.gradient(f, w)]),
        "jac_g": ca.Function("j", [w, p], [ca.jacobian(g, w)]),
        "hess_lag": ca.Function(
            "h", [w, p, lam_f, lam_g], [ca.triu(ca.hessian(lam_f * f + ca.dot(lam_g, g), w)[0])]
        ),
    }
    rng = np.random.default_rng(3)
    w0 = nlp.initial_guess() * (1 + 0.05 * rng.standard_normal(w.numel())) + 0.01 * rng.standard_normal(
        w.numel()
    )
    args = {
        "grad_f": (w0, nlp.p_value),
        "jac_g": (w0, nlp.p_value),
        "hess_lag": (w0, nlp.p_value, 0.8, rng.standard_normal(g.numel())),
    }
    out = {}
    for name, fn in reference.items():
        mine = given[name].call(list(args[name]))[-1]
        ref = fn.call(list(args[name]))[0]
        a, b = np.array(ca.densify(mine)), np.array(ca.densify(ref))
        assert a.shape == b.shape
        out[name] = float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))
    return out


@pytest.mark.parametrize("build", [_rocket_two_phases, _beaver_turn], ids=["rocket", "beaver"])
def test_assembled_derivatives_equal_automatic_differentiation(build):
    mismatch = _derivative_mismatch(build())
    assert all(v < 1e-9 for v in mismatch.values()), mismatch


def test_the_same_optimum_as_the_whole_nlp_expanded():
    m = Maneuver(DoubleIntegrator())
    ph = m.add_phase("move", duration=(0.5, 10.0), intervals=10)
    ph.initial(x=0.0, v=0.0).final(x=1.0, v=0.0).bounds(speed=(-0.8, 0.8))
    m.minimize_time()
    nodes = m.solve(expand=None)
    whole = m.solve(expand=True)
    assert nodes.success and whole.success
    assert nodes.objective == pytest.approx(whole.objective, rel=1e-9)
    # v_max + 1 / v_max, to the mesh: the switches fall between nodes
    assert nodes.objective == pytest.approx(0.8 + 1 / 0.8, rel=1e-3)
    assert np.allclose(nodes.phases[0].X, whole.phases[0].X, atol=1e-7)


class SqrtDrag(DoubleIntegrator):
    """x' = v, v' = u - 0.1 sqrt(v): the second derivative is infinite at v = 0, where the last LGR
    node (whose derivatives are not collocated) ends."""

    name = "sqrt_drag"

    def build(self, x, u, p):
        return ca.vertcat(x[1], u[0] - 0.1 * ca.sqrt(x[1])), {"speed": x[1], "energy": 0.5 * x[1] ** 2}


def test_a_node_output_no_constraint_reads_is_not_differentiated_there():
    """No 0 x inf: the last node's derivatives enter no defect, so their Hessian is not formed."""
    m = Maneuver(SqrtDrag())
    ph = m.add_phase("stop", duration=(0.5, 10.0), intervals=8)
    ph.initial(x=0.0, v=1.0).final(x=1.0, v=0.0)
    m.minimize_time()
    nlp = ManeuverNLP(m, {"stop": ph.mesh}, OPTIONS)
    hess = nlp._derivative_options["hess_lag"]
    w0 = nlp.initial_guess()
    value = np.array(ca.densify(hess(w0, nlp.p_value, 1.0, np.ones(nlp._nlp["g"].numel()))))
    assert np.all(np.isfinite(value))
    nodes, whole = m.solve(), m.solve(expand=True)
    assert nodes.success and nodes.objective == pytest.approx(whole.objective, rel=1e-9)
