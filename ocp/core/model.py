"""The contract every model fulfils, whatever its equations.

A :class:`Model` has named state, control, parameter and output schemas, and two CasADi Functions
built once from its equations: ``dynamics`` (x, u, p) -> xdot and ``output_function`` (x, u, p) -> y.
Trim, linearization, collocation, simulation and generated C all evaluate these two Functions.
Rigid-body aircraft build them from forces and moments (:mod:`ocp.physics.aircraft`); point-mass vehicles
write their derivatives directly.
"""

from __future__ import annotations

import math
import warnings
from abc import ABCMeta, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np

from ocp.core.cache import CACHE_ATTRIBUTE, cached
from ocp.core.envelope import ENVELOPE_EXCESS, EnvelopeViolation, envelope_excess, envelope_violations
from ocp.core.errors import ModelError, UnknownNameError, UnknownParameterError
from ocp.core.limits import PLAUSIBLE_FACTOR
from ocp.core.variables import Schema, SchemaError, Variable, describe

#: the optional hooks of :class:`Model`, each declared below with its default (docs/models.md)
OPTIONAL_HOOKS = (
    "description", "source", "layout", "symbol_type", "indexed_lookups", "reference_speed", "default_trim_controls",
    "climb_control", "steady_model_states", "handling_class", "flight_phase_category",
    "extra_state_names", "reference_geometry", "summary",
)  # fmt: skip


@dataclass(frozen=True)
class ReferenceGeometry:
    """Reference wing area ``S`` (m^2), span ``b`` (m) and mean aerodynamic chord ``cbar`` (m) that
    a model's non-dimensional coefficients refer to. ``b`` and ``cbar`` may be None for a vehicle
    that only has an area (a point mass); stability derivatives need all three."""

    S: float
    b: float | None = None
    cbar: float | None = None

    def to_dict(self) -> dict[str, float | None]:
        return {"S": self.S, "b": self.b, "cbar": self.cbar}


class _ModelMeta(ABCMeta):
    """Checks a model's declaration once its constructor has run, so that a malformed schema or hook
    is a :class:`ModelError` naming the model rather than a failure deep inside trim or CasADi."""

    def __call__(cls, *args, **kwargs):
        try:
            model = super().__call__(*args, **kwargs)
        except SchemaError as exc:
            raise ModelError(f"model '{cls.name}' ({cls.__name__}): {exc}") from None
        model._check_declaration()
        return model


class Model(metaclass=_ModelMeta):
    """Base class of all models. Subclasses define the schemas and :meth:`build`; every optional
    hook below has a default (the guide ``docs/models.md`` shows complete examples)."""

    name: str = "model"
    """Registry name (e.g. ``"beaver"``): results, generated C and error messages carry it; a
    plug-in's entry-point name should equal it."""
    description: str = ""
    """One line for ``ocp models``."""
    source: str = ""
    """Where the data and equations come from (``ocp models``, result files)."""
    layout: str = "custom"
    """State layout: ``"wind"`` (V, alpha, beta, p, q, r, phi, theta, psi, north, east, h, then the
    model's own states), ``"quaternion"`` or a model's own name (e.g. ``"point_mass"``). Trim and
    stability derivatives need ``"wind"``; maneuver scenarios convert trims to it; the C manifest
    records it. :class:`~ocp.physics.aircraft.RigidBodyAircraft` sets it from its ``layout`` option."""
    symbol_type = ca.SX
    """CasADi symbol type used to build the Functions: ``ca.SX`` (default, fastest) or ``ca.MX`` for
    equations that SX cannot express (e.g. calls to an MX-only Function)."""
    indexed_lookups: bool = False
    """Whether the model's tables are looked up by index when it is built with MX
    (:mod:`ocp.physics.table_index`): the dynamics, Jacobian, outputs and RK4 step that
    :func:`ocp.codegen` and FMUs generate then build it in MX (:mod:`ocp.core.generated_form`),
    with the same values and derivatives."""
    name_option: str | None = None
    """The keyword that ``name:option`` sets when the model is loaded by name (``"data"`` makes
    ``"linear_aero:b747"`` mean ``data="b747"``); None: the model takes no option in its name."""
    reference_speed: float | None = None
    """True airspeed (m/s) that ``ocp.trim``, sweeps and ``ocp trim``/``ocp linearize`` use when no
    speed is given; None makes the speed required."""
    handling_class: str | None = None
    """MIL-F-8785C aircraft class ("I", "II-C", "II-L", "III", "IV") that handling qualities
    (:func:`ocp.linear.handling.handling_qualities`, ``ocp linearize``, linearize tasks) use when none
    is given; None: the caller must give one."""
    flight_phase_category: str | None = None
    """MIL-F-8785C flight-phase category ("A", "B", "C"), the default for handling qualities; None:
    the caller must give one."""

    def __init__(self, **parameter_overrides: float):
        schema = self.parameter_schema_base()
        for name in parameter_overrides:
            if name not in schema:
                raise UnknownParameterError("parameter", name, schema.names)
        values = schema.to_array(parameter_overrides)
        self._check_parameter_ranges(schema, values)
        self._parameters = Schema(
            "parameter",
            tuple(v.with_(default=float(x)) for v, x in zip(schema, values, strict=True)),
        )

    # --- schemas ------------------------------------------------------------------------------
    @abstractmethod
    def parameter_schema_base(self) -> Schema:
        """Parameters with their published defaults (before user overrides)."""

    # A subclass sets ``_states``, ``_controls`` and ``_outputs`` (Schemas) in its constructor.
    @property
    def states(self) -> Schema:
        """The state vector x, in order (``Schema("state", ...)``)."""
        return self._declared("_states", "state")

    @property
    def controls(self) -> Schema:
        """The control vector u, in order (``Schema("control", ...)``, may be empty)."""
        return self._declared("_controls", "control")

    @property
    def parameters(self) -> Schema:
        return self._parameters

    @property
    def model_outputs(self) -> Schema:
        """The model's own outputs (air data, load factors, ...)."""
        return self._declared("_outputs", "output")

    @cached_property
    def outputs(self) -> Schema:
        """The model's outputs, then ``envelope_excess``: 0 inside the range where the model's data
        is valid, else the summed distance outside it, each in units of the variable's nominal
        scale (a flag for trim and optimization results; it never bounds anything)."""
        if ENVELOPE_EXCESS.name in self.model_outputs:
            raise ModelError(
                f"model '{self.name}' declares an output '{ENVELOPE_EXCESS.name}'; that name is "
                "reserved (the base class computes it): rename the output"
            )
        return self.model_outputs + Schema("output", (ENVELOPE_EXCESS,))

    def _declared(self, attribute: str, kind: str) -> Schema:
        try:
            return getattr(self, attribute)
        except AttributeError:
            raise ModelError(
                f"model '{self.name}' declares no {kind} schema: set self.{attribute} = "
                f"Schema('{kind}', (Variable(...), ...)) in __init__ (or override the property)"
            ) from None

    @property
    def state_names(self) -> list[str]:
        return self.states.names

    @property
    def control_names(self) -> list[str]:
        return self.controls.names

    @property
    def parameter_names(self) -> list[str]:
        return self.parameters.names

    @property
    def output_names(self) -> list[str]:
        return self.outputs.names

    # --- optional hooks (defaults; a model overrides what applies to it) ------------------------
    @property
    def default_trim_controls(self) -> tuple[str, ...]:
        """Controls that ``ocp.trim`` solves for; the others stay at their defaults unless fixed.
        Also the controls a sweep plot and a trim task's summary show. Default: every control; a
        model overrides it with a class attribute, e.g. ``("throttle", "elevator", "aileron",
        "rudder")``."""
        return tuple(self.control_names)

    @property
    def climb_control(self) -> str | None:
        """The control ``ocp.trim`` holds at its default when the climb angle is left free (the power
        setting, so that the trim finds the climb angle it gives). Default: the first of
        :attr:`default_trim_controls` (None for a model without controls)."""
        controls = tuple(self.default_trim_controls)
        return controls[0] if controls else None

    def singularity(self, X: np.ndarray) -> tuple[int, str] | None:
        """Where a trajectory reaches a singularity of the model's equations: ``(column, message)``
        for the first column of ``X`` (states x times, SI) at or too near one, else None. Simulation
        stops there, and trims and maneuvers that reach it fail, with the message. Default: none."""
        return None

    def steady_model_states(self, state: Mapping, controls: Mapping) -> dict:
        """The model's own states at their equilibrium for ``controls`` (``{state name: value}``,
        numbers or CasADi expressions of the given values), e.g. engine power for a throttle
        setting; trim's physics guess settles them before solving. Default ``{}``: nothing to
        settle (states not returned keep their value)."""
        return {}

    @property
    def extra_state_names(self) -> list[str]:
        """The model's own states that follow the canonical rigid-body states (engine power, ...);
        linearization reports them apart (``LinearModel.extra_states``) and the mode analysis
        leaves them out of the rigid-body modes. Default: none; a rigid-body aircraft lists its
        ``extra_state_variables()``."""
        return []

    def adapt_point(self, point, controls: bool = True):
        """A trim point of another model (one without this model's own additions) as a start or
        end of this model's maneuvers; ``controls`` as in ``Phase.initial``. Default: the point
        itself. :class:`ocp.maneuvers.actuators.ActuatedModel` moves actuated controls into states."""
        return point

    @property
    def actuated(self) -> tuple[str, ...]:
        """Controls of a base model that this model drives through actuator states (their rates
        are the actuators', not rate limits). Default: none."""
        return ()

    @property
    def command_rate_scales(self) -> dict[str, float]:
        """Controls that carry the control-rate penalty without a rate limit (actuator commands),
        with the rate (unit/s) it is measured against. Default: none."""
        return {}

    def reference_geometry(self) -> ReferenceGeometry | None:
        """Reference area (m^2), span (m) and mean chord (m) of the coefficients, as a
        :class:`ReferenceGeometry`; stability derivatives (``LinearModel.stability_derivatives()``, ``ocp
        linearize``) refer to it. Default None: the model states no geometry."""
        return None

    def _check_declaration(self) -> None:
        """Called once the constructor has run: the schemas exist, hooks name existing controls."""
        for attribute, kind in (("states", "state"), ("controls", "control"), ("model_outputs", "output")):
            schema = getattr(self, attribute)
            if not isinstance(schema, Schema) or schema.kind != kind:
                raise ModelError(
                    f"model '{self.name}': {attribute} must be a Schema('{kind}', ...), got {schema!r:.80}"
                )
        if not len(self.states):
            raise ModelError(f"model '{self.name}' declares no states; a model needs at least one")
        self.outputs  # noqa: B018 - a reserved output name is an error now, not at the first build
        if isinstance(self.default_trim_controls, str):
            raise ModelError(f"model '{self.name}': default_trim_controls must be a tuple of control names")
        for hook in ("default_trim_controls", "climb_control"):
            names = getattr(self, hook)
            names = () if names is None else (names,) if isinstance(names, str) else tuple(names)
            for n in names:
                if n not in self.controls:
                    raise ModelError(
                        f"model '{self.name}': {hook} names '{n}', which is not a control; "
                        f"controls: {', '.join(self.control_names) or 'none'}"
                    )
        speed = self.reference_speed
        if speed is not None and not (isinstance(speed, int | float | np.floating) and 0 < speed < math.inf):
            raise ModelError(f"model '{self.name}': reference_speed = {speed!r}; expected m/s > 0 or None")

    # --- the equations ------------------------------------------------------------------------
    @abstractmethod
    def build(self, x, u, p) -> tuple[object, dict]:
        """``(xdot, {output name: expression})`` for the symbols x, u, p (column vectors in
        ``state_names``, ``control_names``, ``parameter_names`` order): ``xdot`` one column with a
        derivative per state (SI per second), and an expression for every declared output."""

    @cached_property
    def _symbolic(self):
        sym = self.symbol_type
        x = ca.vertcat(*[sym.sym(n) for n in self.state_names])
        u = ca.vertcat(*[sym.sym(n) for n in self.control_names]) if len(self.controls) else sym(0, 1)
        p = ca.vertcat(*[sym.sym(n) for n in self.parameter_names]) if len(self.parameters) else sym(0, 1)
        result = self.build(x, u, p)
        if not (isinstance(result, tuple) and len(result) == 2 and isinstance(result[1], Mapping)):
            second = (
                f" whose second item is {describe(result[1])}" if isinstance(result, tuple | list) else ""
            )
            raise ModelError(
                f"model '{self.name}': build must return (xdot, {{output name: expression}}), got "
                f"{describe(result)}{second}"
            )
        where = f"model '{self.name}': build"
        xdot = self.states.column(result[0], f"{where} returns the state derivative", sym)
        outputs = self.model_outputs.scalars(result[1], where, sym)
        outputs[ENVELOPE_EXCESS.name] = self._envelope_excess(x, u, outputs)
        y = ca.vertcat(*[outputs[n] for n in self.output_names])
        return x, u, p, xdot, y

    def _function(self, suffix: str, outputs: list, names: list[str]) -> ca.Function:
        x, u, p, *_ = self._symbolic
        try:
            return ca.Function(f"{self.name}_{suffix}", [x, u, p], outputs, ["x", "u", "p"], names)
        except RuntimeError as exc:
            free = [
                str(v) for v in ca.symvar(ca.vertcat(*outputs)) if not ca.depends_on(ca.vertcat(x, u, p), v)
            ]
            detail = f"symbols {free} that are not states, controls or parameters" if free else str(exc)
            raise ModelError(f"model '{self.name}': the equations from build depend on {detail}") from None

    @cached_property
    def dynamics(self) -> ca.Function:
        """CasADi Function ``dynamics(x, u, p) -> xdot`` (SI units, states in ``state_names`` order)."""
        return self._function("dynamics", [self._symbolic[3]], ["xdot"])

    @cached_property
    def dynamics_and_outputs(self) -> ca.Function:
        """``(x, u, p) -> (xdot, y)`` in one Function; their common subexpressions are shared."""
        return self._function("dynamics_outputs", list(self._symbolic[3:]), ["xdot", "y"])

    @cached_property
    def output_function(self) -> ca.Function:
        """CasADi Function ``outputs(x, u, p) -> y`` in ``output_names`` order."""
        return self._function("outputs", [self._symbolic[4]], ["y"])

    # --- numeric convenience ------------------------------------------------------------------
    def state_array(self, state: Mapping[str, float] | np.ndarray, defaults=None) -> np.ndarray:
        return self.states.to_array(state, defaults)

    def control_array(self, controls: Mapping[str, float] | np.ndarray | None, defaults=None) -> np.ndarray:
        return self.controls.to_array(controls, defaults)

    def parameter_array(self, parameters: Mapping[str, float] | np.ndarray | None = None) -> np.ndarray:
        if parameters is None or (isinstance(parameters, Mapping) and not parameters):
            return cached(self, "default_parameters", lambda: self._checked_parameters(None)).copy()
        return self._checked_parameters(parameters)

    def _checked_parameters(self, parameters) -> np.ndarray:
        values = self.parameters.to_array(parameters)
        self._check_parameter_ranges(self.parameters, values)
        return values

    def xdot(
        self,
        state: Mapping[str, float],
        controls: Mapping[str, float],
        parameters: Mapping[str, float] | None = None,
    ) -> dict[str, float]:
        """The state derivative ``{state name: value}`` (SI per second) at a named state, controls
        and parameters (missing names take their defaults)."""
        return self.states.to_dict(self.dynamics(*self.arrays(state, controls, parameters)))

    def derivatives(self, state, controls, parameters=None) -> dict[str, float]:
        """Deprecated name of :meth:`xdot`."""
        warnings.warn("Model.derivatives() is now Model.xdot()", DeprecationWarning, stacklevel=2)
        return self.xdot(state, controls, parameters)

    @property
    def units(self) -> dict[str, str]:
        """``{name: unit}`` of every state, control, parameter and output (a new dict each time)."""

        def build():
            schemas = (self.states, self.controls, self.parameters, self.outputs)
            return {v.name: v.unit for schema in schemas for v in schema}

        return dict(cached(self, "units", build))

    def evaluate_outputs(
        self,
        state: Mapping[str, float],
        controls: Mapping[str, float],
        parameters: Mapping[str, float] | None = None,
    ) -> dict[str, float]:
        """Outputs ``{output name: value}`` (SI) at a named state, controls and parameters."""
        return self.outputs.to_dict(self.output_function(*self.arrays(state, controls, parameters)))

    def arrays(self, state, controls, parameters=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x, u, p) arrays from named values, checked (names, finite numbers, parameter ranges);
        missing names take their defaults."""
        return self.state_array(state), self.control_array(controls), self.parameter_array(parameters)

    def _envelope_excess(self, x, u, outputs: dict):
        return envelope_excess(self, x, u, outputs)

    def envelope_violations(
        self, x: np.ndarray, u: np.ndarray, p: np.ndarray, y: np.ndarray | None = None
    ) -> list[EnvelopeViolation]:
        """Every state, control or output outside the range where the model's data is valid
        (``Variable.valid_lower``/``valid_upper``; a control's travel limits it too), each with its
        value, unit and range (``str()`` gives a message). Empty inside the envelope."""
        return envelope_violations(self, x, u, p, y)

    def __getstate__(self) -> dict:
        # CasADi graphs and solvers are rebuilt on demand in the receiving process
        drop = {"_symbolic", "dynamics", "output_function", "dynamics_and_outputs", CACHE_ATTRIBUTE}
        # a snapshot first (one call): another thread may be adding a built Function meanwhile
        return {k: v for k, v in dict(self.__dict__).items() if k not in drop}

    @property
    def label(self) -> str:
        """The model's name in titles and messages; a model whose name alone does not say which
        aircraft it is adds that (``jsbsim:c172x``)."""
        return self.name

    def __repr__(self) -> str:
        layout = getattr(self, "layout", None)
        where = f", {layout} layout" if layout else ""
        return (
            f"<{type(self).__name__} '{self.label}': {len(self.states)} states, {len(self.controls)} controls, "
            f"{len(self.parameters)} parameters, {len(self.outputs)} outputs{where}>"
        )

    def summary(self) -> dict:
        """What results record about the model (name, description, source); a model adds its
        options (data set, variant)."""
        return {"name": self.name, "description": self.description, "source": self.source}

    # --- helpers --------------------------------------------------------------------------------
    def _check_parameter_ranges(self, schema: Schema, values: np.ndarray) -> None:
        for var, value in zip(schema, values, strict=True):
            if not (var.lower <= value <= var.upper):
                raise ModelError(
                    f"parameter '{var.name}' = {value:g} {var.unit} is out of range; "
                    f"allowed [{var.lower:g}, {var.upper:g}] {var.unit}"
                )

    def symbols_by_name(self, vector, schema: Schema) -> dict:
        return {n: vector[i] for i, n in enumerate(schema.names)}

    def check_control_names(self, names) -> None:
        for n in names:
            if n not in self.controls:
                raise UnknownNameError("control", n, self.control_names)


def positive(
    name: str, unit: str, description: str, default: float, nominal: float | None = None
) -> Variable:
    """A parameter that must be strictly positive (mass, inertia, area): its bounds are its nominal
    magnitude (default: the default value) divided and multiplied by
    :data:`~ocp.core.limits.PLAUSIBLE_FACTOR`, so that a slip such as ``mass=1e-300`` is refused
    with the range instead of sending a solver into overflow."""
    scale = nominal if nominal is not None else abs(default) or 1.0
    return Variable(
        name,
        unit,
        description,
        lower=scale / PLAUSIBLE_FACTOR,
        upper=scale * PLAUSIBLE_FACTOR,
        nominal=scale,
        default=default,
    )
