"""Initial guesses of a maneuver's phases, on the nodes of their transcriptions.

Sources, in order of precedence for each name: the phase's explicit ``guess(states=..., controls=...)``
entries; a trajectory given to ``guess(trajectory=...)`` (a previous solution or a simulation); and
the default. The default controls are the phase's initial control conditions (a trim point), else
the controls' default values clipped into their bounds. The default states, with ``method="auto"``,
come from a simulation of the model with those controls when the initial state is fully known (given,
or continued from the previous phase's guess), corrected linearly so that they also meet the final
conditions. When the final conditions fix an attitude and the simulation fails, leaves the state
bounds or ends more than 60 deg from that attitude, the states are instead a constant-rate rotation
from the initial attitude to the final one along a constant-speed arc (:mod:`ocp.maneuvers.guess_arc`).
When the simulation fails or leaves the bounds and no attitude is to be reached, the model is
simulated under a linear-quadratic guidance law toward the final conditions
(:mod:`ocp.maneuvers.guess_guidance`), corrected the same way. Failing all (and with
``method="linear"``) states are interpolated linearly between their initial
and final conditions (held constant when only one end is given, at their default when neither is). A previous solution
passed to ``solve(guess=...)`` replaces all of this for the phases it has by name.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable

import numpy as np

from ocp.core.errors import OcpError, SolveError
from ocp.maneuvers.guess_arc import arc_guess, far_from_final_attitude
from ocp.maneuvers.guess_guidance import guided_states

log = logging.getLogger("ocp.maneuvers")
GUESS_STEPS = 200  # fixed RK4 steps of a guess simulation (quiet, cheap, and divergence is caught)


def duration_guess(phase) -> float:
    """The phase's duration guess (s): its ``duration_guess``, the fixed duration, the middle of a
    finite range, or twice the lower bound (10 s) of an open one."""
    if phase.duration_guess is not None:
        return phase.duration_guess
    lo, hi = phase.duration
    if lo == hi or math.isfinite(hi):
        return 0.5 * (lo + hi)
    return 2.0 * lo if lo > 0 else 10.0


def _midpoint(r) -> float | None:
    if r is None:
        return None
    lo, hi = r
    if lo == hi:
        return lo
    if math.isfinite(lo) and math.isfinite(hi):
        return 0.5 * (lo + hi)
    return None


def _spec_values(spec, t: np.ndarray, T: float, what: str) -> np.ndarray:
    """A guess entry (number, (start, end) pair or function of time) at times t in [0, T]."""
    if callable(spec):
        values = np.array([float(spec(float(x))) for x in t])
    elif isinstance(spec, tuple | list):
        a, b = (float(v) for v in spec)
        values = a + (b - a) * t / T
    else:
        values = np.full(t.size, float(spec))
    if not np.all(np.isfinite(values)):
        raise SolveError(f"initial guess of {what}: non-finite values")
    return values


def _series(source, name: str, t: np.ndarray, T: float, phase_name: str) -> np.ndarray | None:
    """Values of ``name`` from a previous solution or a simulation result, mapped onto [0, T]."""
    if hasattr(source, "phases"):
        names = [p.name for p in source.phases]
        ph = source.phases[names.index(phase_name)] if phase_name in names else source.phases[0]
        return ph.interpolate(name, ph.t0 + t / T * ph.duration)
    series = {**source.states, **source.controls}
    if name not in series:
        return None
    span = source.time[-1] - source.time[0]
    return np.interp(source.time[0] + t / T * span, source.time, series[name])


def phase_guess(
    phase, tr, T: float, state_bounds, control_bounds, parameters: dict, previous_end: dict | None
) -> tuple[np.ndarray, np.ndarray]:
    """Guess (X, U) of ``phase`` on transcription ``tr`` for duration ``T``. ``state_bounds`` and
    ``control_bounds`` are (lower, upper) arrays on the nodes (boundary conditions included);
    ``previous_end`` the previous phase's guessed final state (for linked states)."""
    model = phase.model
    spec = phase.guess_spec
    source = spec["trajectory"]
    t_x = tr.nodes * T
    t_u = tr.control_nodes * T

    controls = {}
    for i, var in enumerate(model.controls):
        n = var.name
        lo, hi = control_bounds[0][i, 0], control_bounds[1][i, 0]
        if n in spec["controls"]:
            controls[n] = spec["controls"][n]
            continue
        if source is not None:
            values = _series(source, n, t_u, T, phase.name)
            if values is not None:
                controls[n] = _interp_function(t_u, values)
                continue
        value = _midpoint(phase.initial_conditions.get(n))
        if value is None:
            value = float(np.clip(var.default, lo, hi)) if (lo <= hi) else var.default
        controls[n] = value
    U = np.vstack([_spec_values(controls[n], t_u, T, n) for n in model.control_names])

    x0, x1 = {}, {}
    for n in model.state_names:
        v0 = _midpoint(phase.initial_conditions.get(n))
        if v0 is None and previous_end is not None and n in phase.link:
            v0 = previous_end[n]
        x0[n] = v0
        x1[n] = _midpoint(phase.final_conditions.get(n))

    X = None
    known = all(v is not None for v in x0.values())
    if spec["method"] == "simulate" or (spec["method"] == "auto" and known and source is None):
        X = _simulated(
            phase, T, x0, x1, controls, t_x, state_bounds, parameters, strict=spec["method"] == "simulate"
        )
    if (
        spec["method"] == "auto"
        and known
        and source is None
        and (X is None or far_from_final_attitude(phase, x0, X))
    ):
        arc = arc_guess(phase, T, x0, x1, t_x)
        if arc is not None:
            log.info("phase '%s': guess by a constant-rate rotation to the final attitude", phase.name)
            X = arc
    if spec["method"] == "auto" and known and source is None and X is None:
        X = _guided(phase, T, x0, x1, U[:, 0], t_x, state_bounds, control_bounds, parameters)
    if X is None:
        X = np.zeros((len(model.states), t_x.size))
        for i, var in enumerate(model.states):
            a, b = x0[var.name], x1[var.name]
            if a is not None and b is not None:
                X[i] = a + (b - a) * t_x / T
            elif a is not None or b is not None:
                X[i] = a if a is not None else b
            else:
                X[i] = var.default
    for i, n in enumerate(model.state_names):
        if n in spec["states"]:
            X[i] = _spec_values(spec["states"][n], t_x, T, n)
        elif source is not None and spec["method"] != "simulate":
            values = _series(source, n, t_x, T, phase.name)
            if values is not None:
                X[i] = values
    X = np.clip(X, state_bounds[0], state_bounds[1])
    U = np.clip(U, control_bounds[0], control_bounds[1])
    return X, U


def _guided(phase, T, x0, x1, u0, t_x, state_bounds, control_bounds, parameters):
    """The guidance-law simulation (:mod:`ocp.maneuvers.guess_guidance`), corrected linearly to
    the final conditions as the open-loop one is; None when it does not hold within the bounds."""
    model = phase.model
    try:
        p = model.parameter_array(parameters)
        X = guided_states(model, T, x0, x1, u0, p, t_x, control_bounds)
    except (OcpError, RuntimeError, np.linalg.LinAlgError) as exc:
        log.info("phase '%s': no guidance-law guess (%s)", phase.name, exc)
        return None
    if X is None:
        return None
    X = _corrected(model, X, x1, t_x, T)
    if _outside(model, X, state_bounds) is not None:
        return None
    log.info("phase '%s': guess by a simulation under a guidance law toward the final conditions", phase.name)
    return X


def _corrected(model, X: np.ndarray, x1: dict, t_x: np.ndarray, T: float) -> np.ndarray:
    """A simulated guess shifted linearly in time so that it meets the final conditions ``x1``."""
    for i, n in enumerate(model.state_names):
        if x1[n] is not None:
            X[i] += (x1[n] - X[i, -1]) * t_x / T
    return X


def _outside(model, X: np.ndarray, state_bounds) -> str | None:
    """The first state whose guess leaves its bounds (beyond 1e-6 of its scale), or None."""
    lo, hi = state_bounds
    slack = 1e-6 * np.abs(model.states.nominal).reshape(-1, 1)
    outside = (lo - slack > X) | (hi + slack < X)
    return model.state_names[int(np.where(outside.any(axis=1))[0][0])] if np.any(outside) else None


def _interp_function(t: np.ndarray, values: np.ndarray) -> Callable[[float], float]:
    return lambda x: float(np.interp(x, t, values))


def _simulated(phase, T, x0, x1, controls, t_x, state_bounds, parameters, strict: bool):
    from ocp.simulation.integration import simulate

    model = phase.model
    missing = [n for n, v in x0.items() if v is None]
    if missing:
        if strict:
            raise SolveError(
                f"phase '{phase.name}': a simulated guess needs the initial {', '.join(missing)}"
            )
        return None

    def schedule(t: float) -> dict:
        return {n: (float(_spec_values(c, np.array([t]), T, n)[0])) for n, c in controls.items()}

    try:
        sim = simulate(model, T, x0, schedule, parameters, method="rk4", dt=T / GUESS_STEPS)
    except OcpError as exc:
        if strict:
            raise SolveError(f"phase '{phase.name}': the guess simulation failed: {exc}") from None
        log.info("phase '%s': guess simulation failed (%s); using linear interpolation", phase.name, exc)
        return None
    X = _corrected(model, np.vstack([np.interp(t_x, sim.time, sim.states[n]) for n in model.state_names]),
                   x1, t_x, T)  # fmt: skip
    bad = _outside(model, X, state_bounds)
    if not strict and bad is not None:
        log.info(
            "phase '%s': guess simulation leaves the bounds of %s; using linear interpolation",
            phase.name,
            bad,
        )
        return None
    return X
