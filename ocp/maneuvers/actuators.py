"""Controls driven through an actuator model that becomes part of the dynamics.

``with_actuators(model, {"elevator": Actuator(time_constant=0.0495, rate_limit=1.047)})`` is the
model with the elevator's deflection a state that follows its command ``elevator_command`` (the new
control) as a first-order lag with a rate limit, as a servo does:

    d(delta)/dt = r tanh(((delta_c - delta) / tau) / r)        (without a rate limit: (delta_c - delta) / tau)

``tau`` the time constant (s), ``r`` the rate limit (the control's unit per second). Below about a
third of the limit the rate is the lag's within 4 %; far beyond it, the limit (the tanh is the
smooth saturation, so the NLP keeps exact derivatives). The deflection keeps the control's name,
unit and travel (as a state bound) and the command has the same travel, so bounds, outputs and
plots that name ``elevator`` still mean the surface; ``elevator_rate`` is an output. The command
carries the control-rate penalty of :mod:`ocp.maneuvers.regularization` (against the actuator's
rate limit), so that it does not chatter behind the lag. The lag's time constant sets a time scale
the mesh must resolve (intervals of a few time constants); the accuracy check says when it does
not. A trim point of
the original model starts a maneuver of the actuated one: each actuated deflection and its command
take the trim's control value (the actuator's steady state). The deflection's rate then holds its
limit at every instant of the flight by construction, not only on the mesh.

In TOML, a solve task takes ``actuators = { elevator = { time_constant = "0.0495s", rate_limit =
"60deg/s" } }``.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from ocp.core.errors import InputError
from ocp.core.model import Model
from ocp.core.variables import Schema, Variable
from ocp.maneuvers.options import positive_number


@dataclass(frozen=True)
class Actuator:
    """A first-order lag of ``time_constant`` (s) with an optional symmetric ``rate_limit`` (the
    control's unit per second)."""

    time_constant: float
    rate_limit: float | None = None

    def __post_init__(self):
        positive_number(self.time_constant, "actuator time_constant", "s")
        if self.rate_limit is not None:
            positive_number(self.rate_limit, "actuator rate_limit", "the control's unit per second")


class _ActuatedPoint:
    """A trim point of the base model seen by the actuated one: the deflections in ``fixed`` take
    the trim's control values as states; every actuated control's value is its command's."""

    def __init__(self, point, fixed: list[str], actuated: list[str]):
        self.state = {**point.state, **{n: point.controls[n] for n in fixed if n in point.controls}}
        self.controls = {(f"{n}_command" if n in actuated else n): v for n, v in point.controls.items()}
        parameters = getattr(point, "parameters", None)
        if parameters is not None:
            self.parameters = parameters


class ActuatedModel(Model):
    """``base`` with the controls in ``actuators`` driven through their actuator models (states
    appended after the base's, commands in the controls' places)."""

    def __init__(self, base: Model, actuators: dict[str, Actuator]):
        if not actuators:
            raise InputError("with_actuators needs at least one control and its Actuator")
        for n, a in actuators.items():
            if n not in base.controls:
                raise InputError(
                    f"actuator for '{n}': not a control of {base.label}; its controls are "
                    + ", ".join(base.control_names)
                )
            if not isinstance(a, Actuator):
                raise InputError(f"actuator for '{n}' must be an Actuator, got {type(a).__name__}")
        taken = set(base.state_names) | set(base.control_names) | set(base.output_names)
        for n in actuators:
            for new_name in (f"{n}_command", f"{n}_rate"):
                if new_name in taken:
                    raise InputError(
                        f"actuator for '{n}': {base.label} already has a variable named '{new_name}', "
                        "the name the actuator's command or rate would take"
                    )
        self.base = base
        self.actuators = dict(actuators)
        self.name = base.name
        self.layout = base.layout
        self.description = f"{base.description} (actuators on {', '.join(actuators)})".strip()
        for attribute in (
            "reference_speed",
            "source",
            "symbol_type",
            "handling_class",
            "flight_phase_category",
        ):
            setattr(self, attribute, getattr(base, attribute))
        super().__init__()
        controls = base.controls
        self._states = Schema("state", tuple(base.states.variables) + tuple(controls[n] for n in actuators))
        self._controls = Schema(
            "control",
            tuple(
                v.with_(name=f"{v.name}_command", description=f"{v.name} command")
                if v.name in actuators
                else v
                for v in controls.variables
            ),
        )
        rates = tuple(
            Variable(f"{n}_rate", f"{controls[n].unit}/s", f"rate of the {n} actuator",
                     nominal=(a.rate_limit or abs(controls[n].nominal) / a.time_constant))
            for n, a in actuators.items()
        )  # fmt: skip
        self._outputs = Schema("output", tuple(base.model_outputs.variables) + rates)

    @property
    def actuated(self) -> tuple[str, ...]:
        """The names of the controls behind actuators (states of this model)."""
        return tuple(self.actuators)

    @property
    def command_rate_scales(self) -> dict[str, float]:
        """The rate (unit/s) each command's rate penalty is measured against
        (:mod:`ocp.maneuvers.regularization`): the rate limit, else the nominal over the time constant."""
        c = self.base.controls
        return {
            f"{n}_command": a.rate_limit or abs(c[n].nominal or 1.0) / a.time_constant
            for n, a in self.actuators.items()
        }

    @property
    def label(self) -> str:
        return f"{self.base.label} with actuators ({', '.join(self.actuators)})"

    def parameter_schema_base(self) -> Schema:
        return self.base.parameters

    def _command(self, name: str) -> str:
        return f"{name}_command" if name in self.actuators else name

    # --- the base model's hooks, in this model's names --------------------------------------------
    @property
    def default_trim_controls(self) -> tuple[str, ...]:
        return tuple(self._command(n) for n in self.base.default_trim_controls)

    @property
    def climb_control(self) -> str | None:
        c = self.base.climb_control
        return None if c is None else self._command(c)

    @property
    def extra_state_names(self) -> list[str]:
        return [*self.base.extra_state_names, *self.actuators]

    def reference_geometry(self):
        return self.base.reference_geometry()

    def steady_model_states(self, state, controls) -> dict:
        """The base model's own states, and each deflection at its command."""
        base_controls = {n: controls.get(self._command(n), self.base.controls[n].default)
                         for n in self.base.control_names}  # fmt: skip
        settled = dict(self.base.steady_model_states(state, base_controls))
        settled.update({n: base_controls[n] for n in self.actuators})
        return settled

    def __getstate__(self) -> dict:
        return {k: v for k, v in super().__getstate__().items() if k != "_base_excess"}

    def adapt_point(self, point, controls: bool = True):
        """A trim point of the base model as this model's (deflections and commands at the trim's
        control values; with ``controls=False`` the deflections are left free too, as the controls
        they are); a point of this model as it is."""
        if any(n in point.state for n in self.actuators):
            return point
        return _ActuatedPoint(point, list(self.actuators) if controls else [], list(self.actuators))

    def singularity(self, X):
        return self.base.singularity(X[: len(self.base.states)])

    def build(self, x, u, p):
        nb = len(self.base.states)
        deflection = {n: x[nb + i] for i, n in enumerate(self.actuators)}
        command = {}
        effective = []
        for j, n in enumerate(self.base.control_names):
            if n in self.actuators:
                command[n] = u[j]
                effective.append(deflection[n])
            else:
                effective.append(u[j])
        u_base = ca.vertcat(*effective) if effective else u
        xdot, y = self.base.dynamics_and_outputs(x[:nb], u_base, p)
        outputs = {n: y[i] for i, n in enumerate(self.base.output_names)}
        self._base_excess = outputs.pop("envelope_excess", 0)
        rates = []
        for n, a in self.actuators.items():
            lag = (command[n] - deflection[n]) / a.time_constant
            rate = lag if a.rate_limit is None else a.rate_limit * ca.tanh(lag / a.rate_limit)
            rates.append(rate)
            outputs[f"{n}_rate"] = rate
        return ca.vertcat(xdot, *rates), outputs

    def _envelope_excess(self, x, u, outputs: dict):
        return self._base_excess  # the base model's own measure of its data envelope


def with_actuators(model: Model, actuators: dict) -> ActuatedModel:
    """``model`` with the named controls driven through actuator models: ``{name: Actuator}`` or
    ``{name: {"time_constant": s, "rate_limit": unit/s}}``."""
    specs = {}
    for n, a in actuators.items():
        if isinstance(a, dict):
            unknown = set(a) - {"time_constant", "rate_limit"}
            if unknown:
                raise InputError(
                    f"actuator for '{n}': unknown key(s) {sorted(unknown)}; allowed: time_constant, rate_limit"
                )
            if "time_constant" not in a:
                raise InputError(f"actuator for '{n}' needs a time_constant (s)")
            try:
                a = Actuator(a["time_constant"], a.get("rate_limit"))
            except InputError as exc:
                raise InputError(f"actuator for '{n}': {exc}") from None
        specs[n] = a
    return ActuatedModel(model, specs)
