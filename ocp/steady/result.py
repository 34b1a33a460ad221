"""The trim result: named states, controls, outputs and residuals, its verification by simulation,
and its report."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field, replace

import numpy as np

from ocp.core.envelope import EnvelopeViolation
from ocp.core.errors import InputError, UnknownNameError
from ocp.core.model import Model
from ocp.physics import kinematics as kin
from ocp.steady.condition import TrimCondition

_WIND_ONLY = ("V", "alpha", "beta", "p", "q", "r", "phi", "theta", "psi")
VERIFY_DT = 0.05  # s, the output step of a verification simulation


@dataclass
class TrimPoint:
    """A trim result: named states, controls, parameters, outputs and residuals (SI, rad).

    ``success`` means solved and verified (IPOPT converged, every steady residual below tolerance);
    ``within_envelope`` says whether the answer also lies where the model's data is valid, and
    ``outside_envelope`` lists what does not (value, unit and range of each).
    """

    model: str
    condition: TrimCondition
    success: bool
    status: str
    iterations: int
    solve_time_s: float
    state: dict[str, float]
    controls: dict[str, float]
    parameters: dict[str, float]
    outputs: dict[str, float]
    residuals: dict[str, float]
    max_residual: float
    message: str = ""
    outside_envelope: list[EnvelopeViolation] = field(default_factory=list)
    verification: dict | None = None
    units: dict[str, str] = field(default_factory=dict)
    method: str = "ipopt"  # "newton" or "ipopt": the path that solved it (ocp.steady.newton); "none" if no solver started
    compiled: bool = (
        False  # solved by the compiled Newton (ocp.steady.compiled_trim); it counts no iterations
    )
    _model: Model | None = field(default=None, repr=False, compare=False)

    def __repr__(self) -> str:
        verdict = "success" if self.success else "FAILED"
        if self.success and self.within_envelope is False:
            verdict += ", outside the envelope"
        how = f"{self.method}, compiled" if self.compiled else self.method
        return (
            f"<TrimPoint {self.model} at {self.condition.describe()}: {verdict} ({self.status}, {how}), "
            f"max residual {self.max_residual:.2g}>"
        )

    @classmethod
    def made(cls, fields: dict) -> TrimPoint:
        """A TrimPoint whose attributes are ``fields``, a new dict of every field (start it from
        :meth:`plain_defaults`), without ``__init__``: for a sweep's blocks, a third of the time."""
        point = object.__new__(cls)
        point.__dict__ = fields
        return point

    @staticmethod
    def plain_defaults() -> dict:
        """The fields that have a plain default (not a factory), with it."""
        return dict(_PLAIN_DEFAULTS)

    @property
    def within_envelope(self) -> bool | None:
        """True when every state, control and output lies inside the model's data envelope; None
        for a failed trim (its last iterate is no answer to judge)."""
        if not self.success:
            return None
        return not self.outside_envelope

    @property
    def envelope_warning(self) -> str:
        """One warning line naming what lies outside the data envelope ('' inside or failed)."""
        if not self.success or not self.outside_envelope:
            return ""
        return "WARNING: outside the model's data envelope (extrapolated): " + "; ".join(
            m.message for m in self.outside_envelope
        )

    @property
    def turn_rate(self) -> float:
        return self.outputs.get("turn_rate", 0.0)

    def to_dict(self) -> dict:
        out = {
            "model": self.model,
            "condition": self.condition.to_dict(),
            "success": self.success,
            "status": self.status,
            "method": self.method,
            "compiled": self.compiled,
            "iterations": self.iterations,
            "solve_time_s": self.solve_time_s,
            "state": self.state,
            "controls": self.controls,
            "parameters": self.parameters,
            "outputs": self.outputs,
            "residuals": self.residuals,
            "max_residual": self.max_residual,
            "within_envelope": self.within_envelope,
            "outside_envelope": [m.to_dict() for m in self.outside_envelope] if self.success else [],
        }
        if self.message:
            out["message"] = self.message
        if self.verification is not None:
            out["verification"] = self.verification
        return out

    def verify(self, duration: float = 10.0, dt: float = VERIFY_DT) -> dict:
        """Simulate from the trim with the trim controls (CVODES) and report each state's drift.

        The steady states (V, alpha, beta, p, q, r, phi, theta and model states) should stay at
        their trim values; psi should grow at the turn rate and h at the climb rate. The drift of
        each is its largest deviation from that, in the state's own unit: ``drift`` is a list of
        ``{"name", "value", "unit"}``; ``largest`` names the state whose drift is largest relative to
        its nominal scale (``relative`` = drift / nominal). Pull-ups and steady rolls are
        instantaneous conditions, so their drift grows by nature.
        """
        from ocp.simulation.integration import simulate

        if self._model is None:
            raise InputError("this trim point has no model attached; use ocp.trim(...) to make one")
        sim = simulate(self._model, duration, self.state, self.controls, self.parameters, dt=dt)
        t = sim.time
        expected = {name: np.full_like(t, value) for name, value in self.state.items()}
        expected["psi"] = self.state["psi"] + self.turn_rate * t
        expected["h"] = self.state["h"] + self.outputs["climb_rate"] * t
        drift = []
        for var in self._model.states:
            if var.name in ("north", "east"):
                continue
            delta = sim.states[var.name] - expected[var.name]
            if var.name in ("phi", "psi"):
                delta = np.angle(np.exp(1j * delta))
            value = float(np.max(np.abs(delta)))
            drift.append(
                {"name": var.name, "value": value, "unit": var.unit, "relative": value / var.nominal}
            )
        worst = max(drift, key=lambda d: d["relative"])
        self.verification = {"duration_s": duration, "drift": drift, "largest": worst}
        return self.verification

    def in_layout(self, layout: str) -> TrimPoint:
        """This trim with its state in another layout ("quaternion": body velocities and the
        attitude quaternion), e.g. to start a maneuver of the quaternion-layout model from it."""

        if layout == "wind":
            return self
        if layout != "quaternion":
            raise UnknownNameError("state layout", layout, ["wind", "quaternion"])
        s = self.state
        u, v, w = (float(c) for c in kin.body_velocity_from_wind(s["V"], s["alpha"], s["beta"]))
        q = [float(c) for c in kin.quaternion_from_euler(s["phi"], s["theta"], s["psi"])]
        state = {"u": u, "v": v, "w": w, "p": s["p"], "q": s["q"], "r": s["r"]}
        state.update(zip(("q0", "q1", "q2", "q3"), q, strict=True))
        state.update({k: val for k, val in s.items() if k not in _WIND_ONLY})
        return replace(self, state=state, _model=None)

    def report(self, units: str | None = None) -> str:
        """A table for people: states, controls and outputs in the display units ``units``
        (``si``, ``imperial``, ``aviation``; default the current system, see
        :mod:`ocp.core.display`)."""
        from ocp.core.display import check_system, difference_to_display, value_row

        system = check_system(units)
        lines = [self.envelope_warning] if self.envelope_warning else []
        lines += [
            f"{self._model.label if self._model is not None else self.model} trim ({self.condition.kind}): "
            f"{'success' if self.success else 'FAILED'}"
            f" — {self.status} ({self.method}{', compiled' if self.compiled else ''}), "
            f"{self.iterations} iterations, {self.solve_time_s * 1e3:.3g} ms,"
            f" max residual {self.max_residual:.2e}"
        ]
        if self.message:
            lines.append(self.message)
        for title, values in (("state", self.state), ("controls", self.controls), ("outputs", self.outputs)):
            lines.append(f"{title}:")
            for name, value in values.items():
                lines.append(value_row(name, value, self.units.get(name, ""), system))
        if self.envelope_warning:
            lines.append("outside the model's data envelope (extrapolated):")
            lines.extend(f"  {m}" for m in self.outside_envelope)
        if self.verification:
            v = self.verification
            w = v["largest"]

            def drift(d: dict) -> str:
                shown, unit = difference_to_display(d["value"], d["unit"], d["name"], system)
                return f"{shown:.3g} {unit}"

            lines.append(
                f"verification over {v['duration_s']:g} s: largest drift {w['name']} {drift(w)}"
                f" ({w['relative']:.2g} of its nominal scale)"
            )
            lines.extend(f"  {d['name']:<10} {drift(d)}" for d in v["drift"])
        return "\n".join(lines)

    __str__ = report


_PLAIN_DEFAULTS = {
    f.name: f.default for f in dataclasses.fields(TrimPoint) if f.default is not dataclasses.MISSING
}
