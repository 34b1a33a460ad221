"""The series a maneuver figure shows, by name, from states, controls and outputs.

A model in the body-axis quaternion layout (states ``u, v, w, p, q, r, q0..q3, north, east, h``)
is shown as people read attitude and airflow: Euler angles ``phi, theta, psi`` (3-2-1, rad) from the
quaternion and ``V`` (m/s), ``alpha``, ``beta`` (rad) from the body velocity, computed here with
numpy (the same relations as :mod:`ocp.physics.kinematics`). Bank and heading are unwrapped, so a
turn through 180 deg reads as one curve."""

from __future__ import annotations

import numpy as np

QUATERNION = ("q0", "q1", "q2", "q3")
BODY_VELOCITY = ("u", "v", "w")
#: series computed from the states of the quaternion layout, with their SI units
DERIVED = {"V": "m/s", "alpha": "rad", "beta": "rad", "phi": "rad", "theta": "rad", "psi": "rad"}
WRAPPED = ("phi", "psi")


def is_quaternion_layout(model) -> bool:
    """Whether ``model`` carries its attitude as a quaternion and its velocity in body axes."""
    return set(QUATERNION + BODY_VELOCITY) <= set(model.state_names)


def default_names(model) -> list[str]:
    """The panels of a maneuver figure: the states (in the quaternion layout, ``V, alpha, beta``
    instead of ``u, v, w`` and ``phi, theta, psi`` instead of ``q0..q3``), then the controls."""
    if not is_quaternion_layout(model):
        return model.state_names + model.control_names
    names = []
    for n in model.state_names:
        if n == "u":
            names += ["V", "alpha", "beta"]
        elif n == "q0":
            names += ["phi", "theta", "psi"]
        elif n not in BODY_VELOCITY + QUATERNION:
            names.append(n)
    return names + model.control_names


def euler_from_quaternion(q0, q1, q2, q3) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """3-2-1 Euler angles (phi, theta, psi), rad, of the NED-to-body quaternion (normalised first)."""
    q0, q1, q2, q3 = (np.asarray(c, dtype=float) for c in (q0, q1, q2, q3))
    norm = np.sqrt(q0**2 + q1**2 + q2**2 + q3**2)
    q0, q1, q2, q3 = q0 / norm, q1 / norm, q2 / norm, q3 / norm
    phi = np.arctan2(2 * (q2 * q3 + q0 * q1), q0**2 - q1**2 - q2**2 + q3**2)
    theta = np.arcsin(np.clip(-2 * (q1 * q3 - q0 * q2), -1.0, 1.0))
    psi = np.arctan2(2 * (q1 * q2 + q0 * q3), q0**2 + q1**2 - q2**2 - q3**2)
    return phi, theta, psi


def wind_from_body_velocity(u, v, w) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Airspeed V (m/s), alpha and beta (rad) from the body-axis velocity (m/s)."""
    u, v, w = (np.asarray(c, dtype=float) for c in (u, v, w))
    speed = np.sqrt(u**2 + v**2 + w**2)
    beta = np.arcsin(np.clip(np.divide(v, speed, out=np.zeros_like(speed), where=speed > 0), -1.0, 1.0))
    return speed, np.arctan2(w, u), beta


def derived(states: dict) -> dict[str, np.ndarray]:
    """V, alpha, beta, phi, theta, psi from quaternion-layout ``states`` (arrays by name, SI); bank
    and heading unwrapped."""
    V, alpha, beta = wind_from_body_velocity(*(states[n] for n in BODY_VELOCITY))
    phi, theta, psi = euler_from_quaternion(*(states[n] for n in QUATERNION))
    return {
        "V": V,
        "alpha": alpha,
        "beta": beta,
        "phi": np.unwrap(phi),
        "theta": theta,
        "psi": np.unwrap(psi),
    }


def align_angle(values: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """``values`` (an angle, rad) shifted point by point by whole turns to follow ``reference`` (the
    same angle at the same times from another source): each point takes the turn that keeps it
    nearest both the reference and the point before it. Where Euler angles jump by 180 deg through
    the vertical at slightly different times in the two, the points inside the jump stay with
    their own series instead of being sent a turn away."""
    values = np.asarray(values, dtype=float)
    reference = np.broadcast_to(np.asarray(reference, dtype=float), values.shape)
    out = np.empty_like(values)
    turn = 2 * np.pi
    previous = None
    for i, (v, r) in enumerate(zip(values, reference, strict=True)):
        base = v + turn * np.round((r - v) / turn)
        candidates = (base - turn, base, base + turn)
        costs = [abs(c - r) + (abs(c - previous) if previous is not None else 0.0) for c in candidates]
        out[i] = previous = candidates[int(np.argmin(costs))]
    return out


def series(model, names: list[str], states: dict, controls: dict | None = None, outputs=None) -> dict:
    """The named series from ``states`` and ``controls`` (arrays by name) and ``outputs`` (a dict, or
    a function of a name giving its array); derived quaternion-layout series are computed. Names
    with no data here are left out."""
    controls = controls or {}
    extra = derived(states) if is_quaternion_layout(model) and set(QUATERNION) <= set(states) else {}
    out = {}
    for n in names:
        if n in states:
            out[n] = np.asarray(states[n], dtype=float)
        elif n in extra:
            out[n] = extra[n]
        elif n in controls:
            out[n] = np.asarray(controls[n], dtype=float)
        elif callable(outputs):
            value = outputs(n)
            if value is not None:
                out[n] = np.asarray(value, dtype=float)
        elif outputs is not None and n in outputs:
            out[n] = np.asarray(outputs[n], dtype=float)
    return out


def allowed_names(model) -> list[str]:
    """Every name a maneuver figure can show."""
    names = model.state_names + model.control_names + model.output_names
    if is_quaternion_layout(model):
        names += [n for n in DERIVED if n not in names]
    return names


def unit_of(model, units: dict, name: str) -> str:
    """The SI unit of a series: the model's, or that of a derived series."""
    return units.get(name) or DERIVED.get(name, "-")
