"""The operating point the example program starts from: a given trim point, given state and
controls, or a trim at the model's default condition computed at generation time."""

from __future__ import annotations

from collections.abc import Mapping

from ocp.core.errors import CodegenError, InputError, OcpError
from ocp.core.model import Model
from ocp.steady.solver import trim as trim_at_default


def operating_point(model: Model, trim, state, controls, parameters) -> dict:
    if trim is None and state is None and controls is None:
        try:
            trim = (
                trim_at_default(model, parameters=dict(parameters)) if parameters else trim_at_default(model)
            )
        except OcpError as exc:
            raise CodegenError(
                f"the example starts from a trim of '{model.label}' at its default condition, which "
                f"failed: {exc}; give the example's state and controls (state=, controls= or "
                "--state/--control) or trim="
            ) from None
        if getattr(trim, "success", True) is False:
            raise CodegenError(
                f"the example needs a trim point, and the trim of '{model.label}' at its default "
                f"condition failed ({getattr(trim, 'status', 'no status')}); give state= and "
                "controls= (--state/--control) or trim="
            )
        source = "trim at the default condition, computed at generation"
    elif trim is not None:
        source = "the given trim point"
    else:
        source = "the given state and controls"
    base_x = base_u = None
    if trim is not None:
        if not (
            isinstance(getattr(trim, "state", None), Mapping)
            and isinstance(getattr(trim, "controls", None), Mapping)
        ):
            raise InputError("trim= needs an object with .state and .controls dicts by name (SI)")
        base_x = model.state_array(trim.state)
        base_u = model.control_array(trim.controls)
    x = model.state_array(state or {}, base_x)
    u = model.control_array(controls or {}, base_u)
    if trim is not None and (state or controls):
        source += ", with the given state and controls"
    return {"source": source, "state": model.states.to_dict(x), "controls": model.controls.to_dict(u)}
