"""One phase of a maneuver's solution: its nodes' states and controls, and the values between them.

Values at the nodes are the NLP's; between nodes the phase is interpolated as its transcription
defines it (:meth:`ocp.maneuvers.collocation.Transcription.interpolate`: Lagrange polynomials within an LGR
interval, the quadratic state and linear control of trapezoidal collocation). Outputs are evaluated
from the model at the interpolated states and controls. All values SI, angles in rad.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ocp.core.errors import InputError, UnknownNameError
from ocp.core.model import Model
from ocp.maneuvers.collocation import Transcription


@dataclass
class PhaseTrajectory:
    """One solved phase: node values ``X`` (states x nodes) and ``U`` (controls x control nodes)."""

    name: str
    model: Model
    transcription: Transcription
    p: np.ndarray
    t0: float
    duration: float
    X: np.ndarray
    U: np.ndarray
    state_scale: np.ndarray
    interval_errors: np.ndarray | None = None

    def __post_init__(self):
        M = self.transcription.num_nodes
        self.U_nodes = self.U @ np.asarray(ca.DM(self.transcription.E))
        P = np.repeat(self.p.reshape(-1, 1), M, axis=1)
        self.F = np.asarray(self.model.dynamics.map(M)(self.X, self.U_nodes, P))
        self.Y = np.asarray(self.model.output_function.map(M)(self.X, self.U_nodes, P))

    def __repr__(self) -> str:
        return (
            f"PhaseTrajectory(name='{self.name}', t0={self.t0:.6g}, tf={self.tf:.6g}, "
            f"transcription='{self.transcription.name}', intervals={self.transcription.intervals})"
        )

    @property
    def tf(self) -> float:
        return self.t0 + self.duration

    @property
    def time(self) -> np.ndarray:
        """Node times (s)."""
        return self.t0 + self.duration * self.transcription.nodes

    @property
    def states(self) -> dict[str, np.ndarray]:
        return dict(zip(self.model.state_names, self.X, strict=True))

    @property
    def controls(self) -> dict[str, np.ndarray]:
        """Controls at the nodes (for LGR, the last node's value extrapolates the last interval)."""
        return dict(zip(self.model.control_names, self.U_nodes, strict=True))

    @property
    def outputs(self) -> dict[str, np.ndarray]:
        return dict(zip(self.model.output_names, self.Y, strict=True))

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(states, state derivatives of the interpolant, controls) at times ``t`` (s), each (n, len(t))."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if np.any(t < self.t0 - 1e-9 * max(1.0, abs(self.t0))) or np.any(
            t > self.tf + 1e-9 * max(1.0, self.tf)
        ):
            raise InputError(
                f"phase '{self.name}' spans [{self.t0:g}, {self.tf:g}] s; asked for t outside it"
            )
        s = (t - self.t0) / self.duration
        return self.transcription.interpolate(self.X, self.U, self.F, s, self.duration)

    def interpolate(self, name: str, t) -> np.ndarray:
        """The state, control or output ``name`` at times ``t`` (s)."""
        x, _, u = self.evaluate(t)
        m = self.model
        if name in m.states:
            return x[m.states.index(name)]
        if name in m.controls:
            return u[m.controls.index(name)]
        if name in m.outputs:
            P = np.repeat(self.p.reshape(-1, 1), x.shape[1], axis=1)
            y = np.asarray(m.output_function.map(x.shape[1])(x, u, P))
            return y[m.outputs.index(name)]
        raise UnknownNameError(
            "state, control or output", name, m.state_names + m.control_names + m.output_names
        )

    def at(self, t: float) -> dict[str, float]:
        """Every state, control and output at time ``t`` (s)."""
        x, _, u = self.evaluate([t])
        y = np.asarray(self.model.output_function(x, u, self.p)).reshape(-1)
        out = self.model.states.to_dict(x[:, 0])
        out.update(self.model.controls.to_dict(u[:, 0]))
        out.update(self.model.outputs.to_dict(y))
        return out

    def sample(self, points_per_interval: int = 10) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Dense times and the interpolated states and controls there (for plots)."""
        tr = self.transcription
        s = np.unique(
            np.concatenate(
                [
                    tr.starts[k] + tr.fractions[k] * np.linspace(0, 1, points_per_interval + 1)
                    for k in range(tr.intervals)
                ]
            )
        )
        t = self.t0 + self.duration * s
        x, _, u = self.evaluate(t)
        return t, x, u

    def mesh_summary(self) -> dict:
        out = {"name": self.name, **self.transcription.summary()}
        if self.interval_errors is not None:
            out["max_error"] = float(np.max(self.interval_errors))
        return out
