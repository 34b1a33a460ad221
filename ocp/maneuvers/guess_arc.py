"""A kinematic guess of a phase that changes the attitude: a constant-rate rotation and a constant-speed arc.

When a phase's final conditions fix an attitude (quaternion components or Euler angles) that a
simulation with the trim controls does not reach, its states are guessed by rotating the aircraft at a
constant body rate from its initial attitude to the final one (spherical linear interpolation of the
attitude quaternion), keeping the body-axis velocity (or airspeed, alpha and beta) of the start, and
integrating the position along the resulting arc. Body rates are the rotation's rate; every other state
is held at its initial value. States with final conditions are then corrected linearly to meet them.

The final attitude is completed from the final conditions: Euler angles not given keep their initial
value; quaternion components given exactly are kept, those given as a range start at its midpoint, those
not given are zero (or the initial attitude's, when nothing else is left), and the components not given
exactly are scaled so that the quaternion has unit norm, then clipped into their ranges.
"""

from __future__ import annotations

import math

import numpy as np

QUATERNION = ("q0", "q1", "q2", "q3")
EULER = ("phi", "theta", "psi")
ARC_STEPS = 400  # steps of the position integration along the arc
FAR = math.radians(60.0)  # a simulated guess ending further than this from the final attitude is replaced


def _layout(names) -> str | None:
    if all(n in names for n in (*QUATERNION, "u", "v", "w", "p", "q", "r")):
        return "quaternion"
    if all(n in names for n in (*EULER, "V", "alpha", "beta", "p", "q", "r")):
        return "euler"
    return None


def _multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a0, a1, a2, a3 = a
    b0, b1, b2, b3 = b
    return np.array([
        a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
        a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
        a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
        a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0,
    ])  # fmt: skip


def _conjugate(q: np.ndarray) -> np.ndarray:
    return np.array([q[0], -q[1], -q[2], -q[3]])


def _from_euler(phi: float, theta: float, psi: float) -> np.ndarray:
    cph, sph = math.cos(phi / 2), math.sin(phi / 2)
    cth, sth = math.cos(theta / 2), math.sin(theta / 2)
    cps, sps = math.cos(psi / 2), math.sin(psi / 2)
    return np.array([
        cph * cth * cps + sph * sth * sps,
        sph * cth * cps - cph * sth * sps,
        cph * sth * cps + sph * cth * sps,
        cph * cth * sps - sph * sth * cps,
    ])  # fmt: skip


def _to_euler(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    q0, q1, q2, q3 = q / np.linalg.norm(q, axis=0)
    phi = np.arctan2(2 * (q2 * q3 + q0 * q1), q0**2 - q1**2 - q2**2 + q3**2)
    theta = np.arcsin(np.clip(-2 * (q1 * q3 - q0 * q2), -1, 1))
    psi = np.arctan2(2 * (q1 * q2 + q0 * q3), q0**2 + q1**2 - q2**2 - q3**2)
    return phi, theta, psi


def _ned_from_body(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """NED components of body-axis vectors v (3 x n) at attitudes q (4 x n)."""
    q0, q1, q2, q3 = q
    c = np.array([
        [q0**2 + q1**2 - q2**2 - q3**2, 2 * (q1 * q2 + q0 * q3), 2 * (q1 * q3 - q0 * q2)],
        [2 * (q1 * q2 - q0 * q3), q0**2 - q1**2 + q2**2 - q3**2, 2 * (q2 * q3 + q0 * q1)],
        [2 * (q1 * q3 + q0 * q2), 2 * (q2 * q3 - q0 * q1), q0**2 - q1**2 - q2**2 + q3**2],
    ])  # fmt: skip
    return np.einsum("jin,jn->in", c, v)  # C transposed: body to NED


def _rotation_angle(a: np.ndarray, b: np.ndarray) -> float:
    """Angle (rad) of the rotation between attitudes a and b (either sign of each quaternion)."""
    d = abs(float(np.dot(a, b))) / (np.linalg.norm(a) * np.linalg.norm(b))
    return 2.0 * math.acos(min(1.0, d))


def _final_quaternion(conditions: dict, start: np.ndarray) -> np.ndarray | None:
    given = [n for n in QUATERNION if n in conditions]
    if not given:
        return None
    target = np.zeros(4)
    fixed = np.zeros(4, dtype=bool)
    ranges = {}
    for i, n in enumerate(QUATERNION):
        if n not in conditions:
            continue
        lo, hi = conditions[n]
        if lo == hi:
            target[i], fixed[i] = lo, True
        else:
            ranges[i] = (max(lo, -1.0), min(hi, 1.0))
            target[i] = 0.5 * (ranges[i][0] + ranges[i][1])
    for _ in range(3):
        rest = 1.0 - float(np.sum(target[fixed] ** 2))
        if rest < 0:
            return None
        free = ~fixed
        if np.linalg.norm(target[free]) < 1e-9:
            target[free] = start[free]
        norm = np.linalg.norm(target[free])
        if norm < 1e-9:
            break
        target[free] *= math.sqrt(rest) / norm
        clipped = False
        for i, (lo, hi) in ranges.items():
            if not lo <= target[i] <= hi:
                target[i], fixed[i], clipped = min(max(target[i], lo), hi), True, True
        if not clipped:
            break
    norm = np.linalg.norm(target)
    return target / norm if norm > 1e-9 else None


def _final_euler(conditions: dict, x0: dict) -> np.ndarray | None:
    if not any(n in conditions for n in EULER):
        return None
    angles = []
    for n in EULER:
        lo, hi = conditions.get(n, (x0[n], x0[n]))
        angles.append(0.5 * (lo + hi) if math.isfinite(lo) and math.isfinite(hi) else x0[n])
    return np.array(angles)


def attitudes(phase, x0: dict) -> tuple[str, np.ndarray, np.ndarray, np.ndarray | None] | None:
    """(layout, initial quaternion, final quaternion, final Euler angles or None) of a phase whose final
    conditions fix an attitude; None otherwise."""
    layout = _layout(phase.model.state_names)
    if layout is None:
        return None
    if layout == "quaternion":
        start = np.array([x0[n] for n in QUATERNION], dtype=float)
        start /= np.linalg.norm(start)
        end = _final_quaternion(phase.final_conditions, start)
        return None if end is None else (layout, start, end, None)
    start = _from_euler(*(x0[n] for n in EULER))
    euler = _final_euler(phase.final_conditions, x0)
    return None if euler is None else (layout, start, _from_euler(*euler), euler)


def far_from_final_attitude(phase, x0: dict, X: np.ndarray) -> bool:
    """Whether the guess X (states on the nodes) ends more than 60 deg from the phase's final attitude."""
    found = attitudes(phase, x0)
    if found is None:
        return False
    layout, _, end, _ = found
    names = phase.model.state_names
    if layout == "quaternion":
        last = np.array([X[names.index(n), -1] for n in QUATERNION])
    else:
        last = _from_euler(*(X[names.index(n), -1] for n in EULER))
    return _rotation_angle(last, end) > FAR


def arc_guess(phase, T: float, x0: dict, x1: dict, t_x: np.ndarray) -> np.ndarray | None:
    """States (rows in the model's order) on times ``t_x`` of the constant-rate rotation from the
    initial attitude to the final one (see the module docstring); None when the final conditions fix
    no attitude or the model has neither attitude layout."""
    found = attitudes(phase, x0)
    if found is None:
        return None
    layout, start, end, euler_end = found
    if layout == "euler" and np.dot(start, end) < 0:
        end = -end  # Euler angles: the shorter of the two rotations
    relative = _multiply(_conjugate(start), end)
    half = math.atan2(np.linalg.norm(relative[1:]), relative[0])  # half the rotation angle, 0..pi
    axis = relative[1:] / np.linalg.norm(relative[1:]) if half > 1e-9 else np.zeros(3)
    rate = 2.0 * half / T * axis  # constant body rate (p, q, r) of the rotation

    t = np.linspace(0.0, T, ARC_STEPS + 1)
    step = np.vstack([np.cos(half * t / T), np.outer(axis, np.sin(half * t / T))])
    q = np.array([_multiply(start, step[:, k]) for k in range(t.size)]).T

    names = phase.model.state_names
    if layout == "quaternion":
        body_velocity = np.array([x0["u"], x0["v"], x0["w"]], dtype=float)
    else:
        V, a, b = x0["V"], x0["alpha"], x0["beta"]
        body_velocity = np.array(
            [V * math.cos(a) * math.cos(b), V * math.sin(b), V * math.sin(a) * math.cos(b)]
        )
    ned_velocity = _ned_from_body(q, np.repeat(body_velocity[:, None], t.size, axis=1))
    dt = np.diff(t)
    travelled = np.hstack(
        [np.zeros((3, 1)), np.cumsum(0.5 * (ned_velocity[:, 1:] + ned_velocity[:, :-1]) * dt, axis=1)]
    )

    series = {n: np.full(t.size, float(x0[n])) for n in names}
    for n, value in zip(("p", "q", "r"), rate, strict=True):
        series[n] = np.full(t.size, value)
    for n, sign, row in (("north", 1, 0), ("east", 1, 1), ("h", -1, 2)):
        if n in series:
            series[n] = x0[n] + sign * travelled[row]
    if layout == "quaternion":
        for i, n in enumerate(QUATERNION):
            series[n] = q[i]
    else:
        angles = _to_euler(q)
        for i, n in enumerate(EULER):
            unwrapped = np.unwrap(angles[i])
            shift = x0[n] - unwrapped[0]
            unwrapped += 2 * math.pi * round(shift / (2 * math.pi))
            if euler_end is not None:  # end on the final angle's branch (a heading of 180 deg, not -180)
                unwrapped += 2 * math.pi * round((euler_end[i] - unwrapped[-1]) / (2 * math.pi))
            series[n] = unwrapped
    X = np.vstack([np.interp(t_x, t, series[n]) for n in names])
    for i, n in enumerate(names):
        if x1.get(n) is not None:
            X[i] += (x1[n] - X[i, -1]) * t_x / T
    return X
