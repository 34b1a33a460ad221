"""The point a linearization is taken about: a trim (``ocp.trim``), or a state and controls given
by hand, which are checked as ``ocp.simulate`` checks an initial state (limits, atmosphere, the
Euler singularity) and judged against the model's data envelope as a trim is."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ocp.core.errors import InputError, UnknownNameError
from ocp.core.model import Model
from ocp.core.variables import check_within_limits
from ocp.physics.atmosphere import check_altitude


@dataclass(frozen=True)
class GivenPoint:
    """A state and controls given by hand (SI, rad), not a trim, and what of them lies outside the
    model's data envelope."""

    state: dict
    controls: dict
    parameters: dict
    outside_envelope: list = field(default_factory=list)
    success: bool = True

    @property
    def within_envelope(self) -> bool:
        return not self.outside_envelope


def operating_point(model: Model, trim_point) -> tuple[np.ndarray, np.ndarray, np.ndarray, object]:
    """``(x, u, p, point)`` of ``trim_point``: a TrimPoint as it is, a mapping checked and wrapped
    in a :class:`GivenPoint` (InputError where ``ocp.simulate`` would refuse it as a start)."""
    state, controls, parameters = _given(model, trim_point)
    x, u, p = model.state_array(state), model.control_array(controls), model.parameter_array(parameters)
    if not isinstance(trim_point, Mapping):
        return x, u, p, trim_point
    check_within_limits(model.states, x, "state", "linearize")
    check_within_limits(model.controls, u, "control", "linearize")
    if "h" in model.states and model.states["h"].unit == "m":
        check_altitude(float(x[model.states.index("h")]), "linearize: altitude h")
    hit = model.singularity(x.reshape(-1, 1))
    if hit is not None:
        raise InputError(f"linearize: {hit[1]}")
    point = GivenPoint(
        model.states.to_dict(x), model.controls.to_dict(u), model.parameters.to_dict(p),
        model.envelope_violations(x, u, p),
    )  # fmt: skip
    return x, u, p, point


def _given(model: Model, trim_point):
    if isinstance(trim_point, Mapping):
        for key in trim_point:
            if key not in ("state", "controls", "parameters"):
                raise UnknownNameError("operating point key", key, ["state", "controls", "parameters"])
        return trim_point.get("state", {}), trim_point.get("controls", {}), trim_point.get("parameters")
    for attr in ("state", "controls", "parameters"):
        if not hasattr(trim_point, attr):
            raise InputError(
                "linearize: give a TrimPoint (ocp.trim) or a mapping with 'state', 'controls', "
                f"'parameters'; got {type(trim_point).__name__}"
            )
    point_model = getattr(trim_point, "model", model.label)
    # the label names the aircraft (jsbsim:c172x); a point saved with the bare name still serves
    if isinstance(point_model, str) and point_model not in (model.label, model.name):
        raise InputError(f"linearize: the trim point is of model '{point_model}', not '{model.label}'")
    if getattr(trim_point, "success", True) is False:
        raise InputError(
            f"linearize: the trim point did not converge ({getattr(trim_point, 'status', '')}); "
            "linearize about a successful trim"
        )
    return trim_point.state, trim_point.controls, trim_point.parameters
