"""A guess from a simulation under a simple guidance law toward the final conditions.

When the model, flown open loop with the start's controls, diverges or leaves the state bounds
(an unstable mode, a spiral), the guess simulates it under a linear-quadratic state feedback
instead: the model linearized at the start (A, B), weights of one over each variable's squared
nominal magnitude (states with a final condition weighed ten times), the algebraic Riccati
equation solved through the stable invariant subspace of its Hamiltonian, and the controls

    u(t) = clip(u_0 - K (x(t) - r(t)))

toward the reference ``r(t)`` that blends the start into the final conditions (a smoothstep in
time; states without a final condition are held at their start). It is a guess only: the solve
decides what is optimal. None when the feedback cannot be computed (an uncontrollable mode) or the
simulation still diverges or leaves the bounds.
"""

from __future__ import annotations

import numpy as np

from ocp.core.cache import cached
from ocp.linear.linearization import jacobian_function
from ocp.simulation.rk4 import rk4_step_function

STEPS = 200  # RK4 steps over the phase
FINAL_WEIGHT = 10.0


def riccati(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray) -> np.ndarray | None:
    """The stabilizing solution P of A'P + PA - PBR^-1B'P + Q = 0 (from the stable invariant
    subspace of the Hamiltonian), or None when there is none (an unstabilizable mode)."""
    n = A.shape[0]
    H = np.block([[A, -B @ np.linalg.solve(R, B.T)], [-Q, -A.T]])
    values, vectors = np.linalg.eig(H)
    stable = vectors[:, values.real < 0]
    if stable.shape[1] != n:
        return None
    U1, U2 = stable[:n], stable[n:]
    if np.linalg.cond(U1) > 1e12:
        return None
    P = np.real(U2 @ np.linalg.inv(U1))
    return 0.5 * (P + P.T) if np.all(np.isfinite(P)) else None


def lqr_gain(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray) -> np.ndarray | None:
    """The gain K = R^-1 B' P of the continuous algebraic Riccati equation, or None."""
    P = riccati(A, B, Q, R)
    return None if P is None else np.linalg.solve(R, B.T @ P)


def guided_states(model, T: float, x0: dict, x1: dict, u0: np.ndarray, p: np.ndarray, t_x: np.ndarray,
                  control_bounds) -> np.ndarray | None:  # fmt: skip
    """States at times ``t_x`` (s) of the model flown under the feedback of the module docstring
        from ``x0`` toward ``x1`` (dicts by name; None: no final condition), or None when the feedback
    cannot be computed or the simulation diverges (the caller checks the bounds)."""
    names = model.state_names
    xs = np.array([x0[n] for n in names], dtype=float)
    target = np.array([x1[n] if x1[n] is not None else x0[n] for n in names], dtype=float)
    A, B = (np.array(m) for m in jacobian_function(model)(xs, u0, p)[:2])
    sx = np.abs(model.states.nominal) + 1e-12
    su = np.abs(model.controls.nominal) + 1e-12
    weights = np.where([x1[n] is not None for n in names], FINAL_WEIGHT, 1.0)
    K = lqr_gain(A, B, np.diag(weights / sx**2), np.diag(1.0 / su**2))
    if K is None:
        return None
    # the controls' range over the phase (the first node's may be fixed by an initial condition)
    lo_u, hi_u = control_bounds[0].min(axis=1), control_bounds[1].max(axis=1)
    dt = T / STEPS
    step = cached(model, "guidance_rk4_step", lambda: rk4_step_function(
        model.dynamics, len(names), len(model.controls), len(model.parameters)))  # fmt: skip
    times, X = [0.0], [xs.copy()]
    x = xs.copy()
    for k in range(STEPS):  # the feedback held over each step, as the guess simulation holds controls
        s = k / STEPS
        r = xs + (target - xs) * s * s * (3 - 2 * s)
        u = np.clip(u0 - K @ (x - r), lo_u, hi_u)
        x = np.asarray(step(x, u, p, dt)).reshape(-1)
        if not np.all(np.isfinite(x)):
            return None
        times.append((k + 1) * dt)
        X.append(x.copy())
    X = np.array(X).T
    return np.vstack([np.interp(t_x, times, row) for row in X])
