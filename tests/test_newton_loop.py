"""The Newton loop of generated code (``ocp.steady.newton.newton_function``: iterations and halvings
as nested branches) makes exactly the iterations of the loop written in Python on the same step:
the same point to the bit, the same iteration count, the same stops, from conditions that converge,
need halvings, fail or run out of iterations."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ocp
from ocp.core.fastcall import BufferedFunction
from ocp.steady.condition import make_condition
from ocp.steady.newton import MAX_HALVINGS, MAX_ITERATIONS, TARGET, newton_function
from ocp.steady.solver import compiled_setups
from ocp.steady.symbolic_trim import guess_function, square_problem, step_function


def python_loop(step, z0, free, pars):
    """The damped Newton iteration, written plainly: ``(z, iterations, failed, norm, halvings)``."""
    z = z0.copy()
    norm, dz = step(z, pars)
    norm, dz = float(norm[0]), dz.copy()
    iterations = halvings = 0
    while norm > TARGET and iterations < MAX_ITERATIONS:
        iterations += 1
        if not np.all(np.isfinite(dz)):
            return z, iterations, True, norm, halvings
        scale = 1.0
        for _ in range(MAX_HALVINGS):
            trial = z.copy()
            trial[free] += scale * dz
            trial_norm, trial_dz = step(trial, pars)
            trial_norm = float(trial_norm[0])
            if math.isfinite(trial_norm) and trial_norm < norm:
                break
            scale *= 0.5
            halvings += 1
        else:
            return z, iterations, True, norm, halvings
        z, norm, dz = trial, trial_norm, trial_dz.copy()
    return z, iterations, False, norm, halvings


@pytest.mark.parametrize("straight", [True, False], ids=["straight", "coordinated"])
def test_the_generated_loop_makes_the_python_iterations(straight):
    model = ocp.load_model("beaver")
    problem, _, lbx, ubx = square_problem(model, straight)
    free = lbx != ubx
    step = BufferedFunction(step_function(model, "step", straight))
    loop = BufferedFunction(newton_function(step.function, free, "newton"))
    guess = guess_function(model, "guess", straight)
    kind = "straight" if straight else "coordinated"
    rng = np.random.default_rng(11)
    V = model.reference_speed
    seen = {"converged": 0, "failed": 0, "halved": 0, "many": 0}
    for _ in range(60):
        speed, altitude = rng.uniform(0.3 * V, 3.0 * V), rng.uniform(0.0, 15000.0)
        gamma, omega, psi = rng.uniform(-0.6, 0.6), rng.uniform(-0.5, 0.5), rng.uniform(-3.0, 3.0)
        cond = make_condition(model, speed=speed, altitude=altitude, climb_angle=gamma, heading=psi,
                              turn_rate=None if straight else omega)  # fmt: skip
        _, LB, UB, P = compiled_setups(model, kind, [cond])
        c = np.array([speed, altitude, gamma, 0.0 if straight else omega, psi])
        z0 = np.clip(np.asarray(guess(c, P[:, 0])).ravel(), LB[:, 0], UB[:, 0]) / problem.scale
        pars = np.append(P[:, 0], 1.0)
        z_py, it_py, failed_py, norm_py, halvings = python_loop(step, z0, free, pars)
        z, norm, iterations, failed = (v.copy() for v in loop(z0, pars))
        assert np.array_equal(z, z_py, equal_nan=True)
        assert (int(iterations[0]), bool(failed[0])) == (it_py, failed_py)
        assert norm[0] == norm_py or (math.isnan(norm[0]) and math.isnan(norm_py))
        seen["converged" if norm_py <= TARGET else "failed"] += 1
        seen["halved"] += halvings > 0
        seen["many"] += it_py >= 8
    assert all(count > 0 for count in seen.values()), seen  # every kind of stop was met
