"""The deterministic physics guess a cold trim starts from: alpha where lift balances the weight,
the pitch control where the pitching moment vanishes, the thrust control where thrust balances drag
(then the pitch control again), bank and body rates from the kinematics."""

from __future__ import annotations

import contextlib
import math

import casadi as ca
import numpy as np

from ocp.core.cache import cached
from ocp.core.fastcall import BufferedFunction
from ocp.core.model import Model
from ocp.physics.atmosphere import G0
from ocp.steady.condition import TrimCondition


def initial_guess(
    model: Model, cond: TrimCondition, fixed: dict[str, float], p: np.ndarray, climb_control: str | None
):
    """A deterministic initial guess from physics: alpha where lift balances the weight's normal
    component (scan of the model's load factor), the pitch control (:func:`pitch_control`) where
    the pitch acceleration vanishes (scan of q_dot; left at its default without a sign change),
    the thrust control where thrust balances drag (scan of V_dot), the pitch control again at that
    thrust, bank from the turn, body rates from the kinematics."""
    states, controls = model.states, model.controls
    gamma = 0.0 if cond.climb_angle == "free" else cond.climb_angle
    V = cond.speed
    if cond.turn_rate is not None:
        omega = cond.turn_rate
        phi = math.atan(omega * V / G0)
    elif cond.bank is not None:
        phi = cond.bank
        omega = G0 * math.tan(phi) / V
    elif cond.load_factor is not None:
        phi = math.acos(min(1.0, 1.0 / max(cond.load_factor, 1.0)))
        omega = G0 * math.tan(phi) / V
    else:
        phi, omega = 0.0, 0.0
    if cond.roll_rate is not None:
        phi, omega = cond.bank or 0.0, 0.0
    n_required = 1.0 / max(math.cos(phi), 0.2) + (cond.pull_up_rate or 0.0) * V / G0

    u = controls.to_array(fixed)
    x = states.to_array({"V": V, "h": cond.altitude, "psi": cond.heading, "phi": phi})
    ix = states.index
    alphas = np.radians(np.linspace(-4.0, 25.0, SCAN_POINTS))
    n_scan = SCAN_POINTS
    scan_outputs, scan_dynamics, scan_pitch = _scan_functions(model)
    P = np.repeat(p[:, None], n_scan, 1)

    # model states at their steady value for the current controls (e.g. engine power)
    x = _settle_model_states(model, x, u, p)
    X = np.repeat(x[:, None], n_scan, 1)
    X[ix("alpha")] = alphas
    X[ix("theta")] = alphas + gamma
    U = np.repeat(u[:, None], n_scan, 1)
    lift_excess = scan_outputs(X, U, P)[0].reshape(-1) - n_required
    alpha = _first_root(alphas, lift_excess, default=math.radians(4.0))
    x[ix("alpha")] = alpha
    theta = alpha * math.cos(phi) + gamma
    x[ix("theta")] = theta
    q_pull = cond.pull_up_rate or 0.0
    x[ix("p")] = -omega * math.sin(theta)
    x[ix("q")] = omega * math.sin(phi) * math.cos(theta) + q_pull
    x[ix("r")] = omega * math.cos(phi) * math.cos(theta)
    if cond.roll_rate is not None:
        c, s = (math.cos(alpha), math.sin(alpha)) if cond.roll_axis == "stability" else (1.0, 0.0)
        x[ix("p")], x[ix("q")], x[ix("r")] = cond.roll_rate * c, 0.0, cond.roll_rate * s
    if cond.sideslip is not None:
        x[ix("beta")] = cond.sideslip
    pitch = pitch_control(model)
    pitch = pitch if pitch not in fixed else None
    x, u = _trim_pitch(model, x, u, p, pitch, scan_pitch)
    if climb_control is not None and climb_control not in fixed:
        values = _scan_values(controls[climb_control])
        U = np.repeat(u[:, None], n_scan, 1)
        U[controls.index(climb_control)] = values
        X = _settle_model_states(model, np.repeat(x[:, None], n_scan, 1), U, p)
        v_dot = scan_dynamics(X, U, P)[0].reshape(-1).copy()
        u[controls.index(climb_control)] = _first_root(values, v_dot, default=values[n_scan // 3])
        x = _settle_model_states(model, x, u, p)
        x, u = _trim_pitch(model, x, u, p, pitch, scan_pitch)  # again, at the thrust found
    return x, u, np.array([omega, gamma, q_pull, cond.roll_rate or 0.0])


SCAN_POINTS = 16


def _trim_pitch(model: Model, x, u, p, pitch: str | None, scan_pitch):
    """``pitch`` (None: nothing) where q_dot changes sign along its scan (kept without a change),
    then the model states settled."""
    if pitch is None:
        return x, u
    controls = model.controls
    values = _scan_values(controls[pitch])
    U = np.repeat(u[:, None], SCAN_POINTS, 1)
    U[controls.index(pitch)] = values
    X = _settle_model_states(model, np.repeat(x[:, None], SCAN_POINTS, 1), U, p)
    P = np.repeat(p[:, None], SCAN_POINTS, 1)
    q_dot = scan_pitch(X, U, P)[0].reshape(-1).copy()
    u = u.copy()
    u[controls.index(pitch)] = _first_root(values, q_dot, default=u[controls.index(pitch)], nearest=False)
    return _settle_model_states(model, x, u, p), u


def scan_range(var) -> tuple[float, float]:
    """The range a guess scans a control over: its limits, or twice its nominal magnitude."""
    lo = var.lower if math.isfinite(var.lower) else -2 * var.nominal
    hi = var.upper if math.isfinite(var.upper) else 2 * var.nominal
    return lo, hi


def _scan_values(var) -> np.ndarray:
    return np.linspace(*scan_range(var), SCAN_POINTS)


def pitch_control(model: Model) -> str | None:
    """The control the guess scans for a zero pitch acceleration: of the trim controls other than
    the climb control, the one that moves q_dot most (its derivative times its nominal magnitude,
    centred differences at the default state at the reference speed, model states settled); None
    for a model without a pitch rate ``q`` or without such a control (found once per model)."""

    def find() -> str | None:
        states, controls = model.states, model.controls
        candidates = [n for n in model.default_trim_controls if n != model.climb_control]
        if "q" not in states or not candidates:
            return None
        x = states.to_array({"V": model.reference_speed or states["V"].nominal})
        u0, p = controls.to_array({}), model.parameter_array()
        effect = {}
        for name in candidates:
            step = 1e-3 * controls[name].nominal
            U = np.repeat(u0[:, None], 2, 1)
            U[controls.index(name)] += (step, -step)
            X = _settle_model_states(model, np.repeat(x[:, None], 2, 1), U, p)
            q_dot = np.asarray(model.dynamics(X, U, np.repeat(p[:, None], 2, 1)))[states.index("q")]
            effect[name] = abs(q_dot[0] - q_dot[1]) / 2 * 1e3
        best = max(candidates, key=lambda n: effect[n])  # the first of equals
        return best if np.isfinite(effect[best]) and effect[best] > 0 else None

    return cached(model, "trim_pitch_control", find)


def _scan_functions(model: Model):
    """``(x, u, p) -> load factor``, ``-> V_dot`` and ``-> q_dot`` (None without a pitch control)
    over the guess scan's columns: only what the guess needs of the model (CasADi prunes the rest),
    mapped and expanded into one graph, on preallocated buffers (built once per thread)."""

    def scan(function: ca.Function, index: int) -> BufferedFunction:
        inputs = function.sx_in() if function.is_a("SXFunction") else function.mx_in()
        single = ca.Function(f"{function.name()}_{index}", inputs, [function.call(inputs)[0][index]])
        mapped = single.map(SCAN_POINTS)
        with contextlib.suppress(RuntimeError):  # a model that cannot be expanded keeps the mapped graph
            mapped = mapped.expand()
        return BufferedFunction(mapped)

    def build():
        return (
            scan(model.output_function, model.outputs.index("load_factor")),
            scan(model.dynamics, model.states.index("V")),
            scan(model.dynamics, model.states.index("q")) if pitch_control(model) else None,
        )

    return cached(model, "trim_scan", build, per_thread=True)


def _settle_function(model: Model) -> ca.Function | None:
    """``(x, u) -> x`` with the model's own states (engine power) at their steady value for ``u``,
    when the model says how (``steady_model_states``); built once per model."""

    def build() -> ca.Function | None:
        x = ca.SX.sym("x", len(model.states))
        u = ca.SX.sym("u", len(model.controls))
        values = model.steady_model_states(
            model.states.symbols_by_index(x), model.controls.symbols_by_index(u)
        )
        if not values:
            return None  # nothing to settle
        x_out = ca.vertcat(*[values.get(n, x[i]) for i, n in enumerate(model.state_names)])
        return ca.Function("settle", [x, u], [x_out])

    return cached(model, "trim_settle", build)


def _settle_model_states(model: Model, x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Model states at their steady value for the controls; columns of ``x``/``u`` are points."""
    settle = _settle_function(model)
    if settle is None:
        return x
    if x.ndim == 1:
        one = cached(model, "trim_settle_one", lambda: BufferedFunction(settle), per_thread=True)
        return one(x, u)[0].copy()
    if x.shape[1] != SCAN_POINTS:
        return np.asarray(settle.map(x.shape[1])(x, u))
    scan = cached(
        model, "trim_settle_scan", lambda: BufferedFunction(settle.map(SCAN_POINTS)), per_thread=True
    )
    return scan(x, u)[0].reshape(x.shape, order="F").copy()


def _first_root(grid: np.ndarray, values: np.ndarray, default: float, nearest: bool = True) -> float:
    """First sign change of ``values`` along ``grid`` (linearly interpolated), else the grid point
    of the smallest |value| (with ``nearest``) or ``default``."""
    finite = np.isfinite(values)
    for k in range(len(grid) - 1):
        if finite[k] and finite[k + 1] and values[k] * values[k + 1] <= 0 and values[k] != values[k + 1]:
            return float(grid[k] - values[k] * (grid[k + 1] - grid[k]) / (values[k + 1] - values[k]))
    if nearest and np.any(finite):
        return float(grid[np.nanargmin(np.where(finite, np.abs(values), np.nan))])
    return default
