"""Linearization about a trim: exact Jacobians of ``f(x, u, p)`` and of the output functions.

``linearize(model, trim_point, outputs=[...])`` returns a :class:`LinearModel`

    dx/dt = A dx + B du,    dy = C dx + D du

(deviations from the trim, SI units and radians) whose every row and column carries a name and a
unit. The Jacobians come from CasADi's automatic differentiation of the same ``f`` that trim and
simulation evaluate; no finite differences.

A linear model is reduced by name: :meth:`LinearModel.subset`, :meth:`LinearModel.reduce` (drop
position, heading or a model's own states such as engine power), :meth:`LinearModel.longitudinal`
(``V, alpha, q, theta``) and :meth:`LinearModel.lateral` (``beta, p, r, phi``). Dropping a state
removes its row and column: the remaining model holds that state at its trim value (for ``north``,
``east`` and ``psi``, which feed nothing back, this is exact; for ``h`` it neglects the density
gradient; for engine power it is the "throttle held, power frozen" model of the textbooks).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca
import numpy as np

from ocp.core.cache import cached
from ocp.core.errors import InputError, UnknownNameError
from ocp.core.files import write_json
from ocp.core.model import Model
from ocp.core.registry import as_model
from ocp.linear.operating_point import operating_point

LONGITUDINAL_STATES = ("V", "alpha", "q", "theta")
LATERAL_STATES = ("beta", "p", "r", "phi")
POSITION_STATES = ("north", "east", "h")
HEADING_STATES = ("psi",)
LONGITUDINAL_INPUTS = ("elevator", "throttle", "manifold_pressure", "rpm", "flaps")
LATERAL_INPUTS = ("aileron", "rudder")


def jacobian_function(model: Model) -> ca.Function:
    """CasADi Function ``(x, u, p) -> (A, B, C, D)`` of ``model`` (built once per model object)."""

    def build() -> ca.Function:
        sym = model.symbol_type
        x = sym.sym("x", len(model.states))
        u = sym.sym("u", len(model.controls))
        p = sym.sym("p", len(model.parameters))
        xdot = model.dynamics(x, u, p)
        y = model.output_function(x, u, p)
        return ca.Function(
            f"{model.name}_linearization",
            [x, u, p],
            [ca.jacobian(xdot, x), ca.jacobian(xdot, u), ca.jacobian(y, x), ca.jacobian(y, u)],
            ["x", "u", "p"],
            ["A", "B", "C", "D"],
        )

    return cached(model, "linearization_jacobians", build)


@dataclass
class LinearModel:
    """A linear model about a trim (SI, rad). ``A`` is d(xdot)/dx, rows and columns ``states``;
    ``B`` d(xdot)/du, columns ``inputs``; ``C`` dy/dx and ``D`` dy/du, rows ``outputs``."""

    model: str
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: list[str]
    inputs: list[str]
    outputs: list[str]
    units: dict[str, str]
    nominal: dict[str, float]
    x0: dict[str, float]
    u0: dict[str, float]
    y0: dict[str, float]
    parameters: dict[str, float]
    extra_states: list[str] = field(default_factory=list)
    trim_point: object = field(default=None, repr=False, compare=False)
    _model: Model | None = field(default=None, repr=False, compare=False)

    # --- names ---------------------------------------------------------------------------------
    @property
    def state_units(self) -> list[str]:
        return [self.units[n] for n in self.states]

    @property
    def input_units(self) -> list[str]:
        return [self.units[n] for n in self.inputs]

    @property
    def output_units(self) -> list[str]:
        return [self.units[n] for n in self.outputs]

    def entry(self, matrix: str, row: str, column: str) -> float:
        """One entry by names, e.g. ``entry("A", "q", "alpha")`` = d(q_dot)/d(alpha)."""
        if matrix not in ("A", "B", "C", "D"):
            raise UnknownNameError("matrix", matrix, ["A", "B", "C", "D"])
        rows = self.states if matrix in ("A", "B") else self.outputs
        cols = self.states if matrix in ("A", "C") else self.inputs
        kind_r = "state" if matrix in ("A", "B") else "output"
        kind_c = "state" if matrix in ("A", "C") else "input"
        i = _index(rows, row, kind_r)
        j = _index(cols, column, kind_c)
        return float(getattr(self, matrix)[i, j])

    # --- reductions ----------------------------------------------------------------------------
    def subset(
        self,
        states: Sequence[str] | None = None,
        inputs: Sequence[str] | None = None,
        outputs: Sequence[str] | None = None,
    ) -> LinearModel:
        """The model restricted to the named states, inputs and outputs, in the order given
        (``None`` keeps all). Dropped states are held at their trim values."""
        states = list(self.states if states is None else states)
        inputs = list(self.inputs if inputs is None else inputs)
        outputs = list(self.outputs if outputs is None else outputs)
        si = [_index(self.states, n, "state") for n in states]
        ii = [_index(self.inputs, n, "input") for n in inputs]
        oi = [_index(self.outputs, n, "output") for n in outputs]
        for kind, names in (("state", states), ("input", inputs), ("output", outputs)):
            if len(set(names)) != len(names):
                raise InputError(f"subset: {kind} names repeated in {names}")
        return LinearModel(
            model=self.model,
            A=self.A[np.ix_(si, si)],
            B=self.B[np.ix_(si, ii)],
            C=self.C[np.ix_(oi, si)],
            D=self.D[np.ix_(oi, ii)],
            states=states,
            inputs=inputs,
            outputs=outputs,
            units=self.units,
            nominal=self.nominal,
            x0=self.x0,
            u0=self.u0,
            y0=self.y0,
            parameters=self.parameters,
            extra_states=[n for n in self.extra_states if n in states],
            trim_point=self.trim_point,
            _model=self._model,
        )

    def reduce(
        self, *, position: bool = False, heading: bool = False, model_states: bool = True
    ) -> LinearModel:
        """Keep (True) or drop (False) ``north, east, h``, ``psi`` and the model's own states."""
        drop = set()
        if not position:
            drop |= set(POSITION_STATES)
        if not heading:
            drop |= set(HEADING_STATES)
        if not model_states:
            drop |= set(self.extra_states)
        return self.subset(states=[n for n in self.states if n not in drop])

    def longitudinal(self, model_states: bool = False) -> LinearModel:
        """States ``V, alpha, q, theta`` (plus the model's own states if asked) and the symmetric
        inputs (elevator, thrust and flap settings the model has)."""
        states = [n for n in LONGITUDINAL_STATES if n in self.states]
        if model_states:
            states += [n for n in self.extra_states if n in self.states]
        return self.subset(states=states, inputs=[n for n in self.inputs if n in LONGITUDINAL_INPUTS])

    def lateral(self) -> LinearModel:
        """States ``beta, p, r, phi`` and the inputs aileron and rudder."""
        states = [n for n in LATERAL_STATES if n in self.states]
        return self.subset(states=states, inputs=[n for n in self.inputs if n in LATERAL_INPUTS])

    # --- analysis ------------------------------------------------------------------------------
    def eigenvalues(self) -> np.ndarray:
        return np.linalg.eigvals(self.A)

    def modes(self, *, keep_all: bool = False, approximations: bool = True):
        """Modal analysis (see :func:`ocp.linear.modes.modes`): by default of the model without
        ``north, east, h, psi``; ``keep_all=True`` analyses every state present; ``approximations``
        adds the textbook approximations beside the exact modes."""
        from ocp.linear.modes import modes

        if not np.all(np.isfinite(self.A)):
            raise InputError(
                "modes: the linear model's A has entries that are not finite (its point lies where the "
                "model's equations are not defined); linearize about a successful trim"
            )
        return modes(self, keep_all=keep_all, approximations=approximations)

    def stability_derivatives(self):
        """Stability and control derivatives at the trim (see :mod:`ocp.linear.stability`)."""
        from ocp.linear.stability import stability_derivatives

        if self._model is None:
            raise InputError("this linear model has no model attached; use ocp.linearize(model, trim)")
        return stability_derivatives(self._model, self)

    def derivatives(self):
        """Deprecated name of :meth:`stability_derivatives`."""
        warnings.warn(
            "LinearModel.derivatives() is now LinearModel.stability_derivatives()",
            DeprecationWarning,
            stacklevel=2,
        )
        return self.stability_derivatives()

    def response(self, times: np.ndarray, inputs: Mapping[str, object]) -> dict[str, np.ndarray]:
        """Deviation responses ``{state or output: array}`` to input deviations, each a function
        of time (s) held over each step (zero-order hold, exact matrix exponential)."""
        from ocp.linear.response import zero_order_hold_response

        for name in inputs:
            _index(self.inputs, name, "input")
        return zero_order_hold_response(self, np.asarray(times, dtype=float), inputs)

    # --- verdict -------------------------------------------------------------------------------
    @property
    def success(self) -> bool:
        """The trim it was taken about succeeded and every matrix is finite."""
        trimmed = getattr(self.trim_point, "success", True)
        return bool(trimmed and all(np.all(np.isfinite(M)) for M in (self.A, self.B, self.C, self.D)))

    @property
    def outside_envelope(self) -> list:
        """What of its trim lies outside the model's data envelope (see ``TrimPoint``)."""
        return list(getattr(self.trim_point, "outside_envelope", []))

    @property
    def within_envelope(self) -> bool | None:
        """Whether its trim lies inside the data envelope (None when that trim failed)."""
        return getattr(self.trim_point, "within_envelope", True)

    # --- export --------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {
            "model": self.model,
            "states": self.states,
            "inputs": self.inputs,
            "outputs": self.outputs,
            "state_units": self.state_units,
            "input_units": self.input_units,
            "output_units": self.output_units,
            "A": self.A.tolist(),
            "B": self.B.tolist(),
            "C": self.C.tolist(),
            "D": self.D.tolist(),
            "x0": {n: self.x0[n] for n in self.states},
            "u0": {n: self.u0[n] for n in self.inputs},
            "y0": {n: self.y0[n] for n in self.outputs},
            "parameters": self.parameters,
            "success": self.success,
            "within_envelope": self.within_envelope,
            "outside_envelope": [m.to_dict() for m in self.outside_envelope],
        }

    def to_json(self, path: str | Path) -> Path:
        return write_json(Path(path), self.to_dict(), "JSON file")

    def to_npz(self, path: str | Path) -> Path:
        """NumPy archive with A, B, C, D, the names, units and the trim values."""
        path = Path(path)
        try:
            np.savez(
                path,
                A=self.A, B=self.B, C=self.C, D=self.D,
                states=np.array(self.states), inputs=np.array(self.inputs), outputs=np.array(self.outputs),
                state_units=np.array(self.state_units), input_units=np.array(self.input_units),
                output_units=np.array(self.output_units),
                x0=np.array([self.x0[n] for n in self.states]),
                u0=np.array([self.u0[n] for n in self.inputs]),
                y0=np.array([self.y0[n] for n in self.outputs]),
            )  # fmt: skip
        except OSError as exc:
            raise InputError(f"cannot write '{path}': {exc.strerror}") from None
        return path if path.suffix == ".npz" else path.with_name(path.name + ".npz")

    def to_statespace(self, full: bool = False):
        """A python-control ``StateSpace`` with the state, input and output names.

        By default only the dynamic states are kept: ``north, east, h`` and ``psi`` are dropped (held
        at their trim values, as in :meth:`reduce`), since they are integrators of the others and
        would add poles at or near zero to every transfer function. ``full=True`` keeps every state
        of this model."""
        if not full:
            return self.reduce(position=False, heading=False, model_states=True).to_statespace(full=True)
        try:
            import control
        except ImportError:
            raise InputError(
                "to_statespace needs the optional package python-control: pip install control"
            ) from None
        return control.ss(
            self.A, self.B, self.C, self.D,
            states=list(self.states), inputs=list(self.inputs), outputs=list(self.outputs),
            name=self.model,
        )  # fmt: skip

    def report(self) -> str:
        lines = [f"{self.model} linear model: {len(self.states)} states, {len(self.inputs)} inputs, "
                 f"{len(self.outputs)} outputs"]  # fmt: skip
        for title, mat, rows, cols in (
            ("A", self.A, self.states, self.states),
            ("B", self.B, self.states, self.inputs),
        ):
            lines.append(f"{title}: rows {', '.join(rows)}; columns {', '.join(cols)}")
            lines.extend("  " + " ".join(f"{v:11.4g}" for v in row) for row in mat)
        return "\n".join(lines)

    __str__ = report


def linearize(
    model: Model,
    trim_point,
    outputs: Sequence[str] | None = None,
    *,
    inputs: Sequence[str] | None = None,
) -> LinearModel:
    """Exact linearization of ``model`` about ``trim_point``: named A, B, C, D (SI, rad).

    Parameters
    ----------
    model : Model or str
    trim_point : TrimPoint or mapping
        a trim, or a mapping with ``state``, ``controls`` and optionally ``parameters`` (SI, rad)
    outputs : list of str or "all", optional
        the model's outputs for C and D (default none)
    inputs : list of str, optional
        the controls kept as inputs (default all)
    """
    model = as_model(model)
    x, u, p, trim_point = operating_point(model, trim_point)
    if outputs is None:
        outputs = []
    elif isinstance(outputs, str):
        outputs = model.output_names if outputs == "all" else [outputs]
    outputs = list(outputs)
    oi = model.outputs.indices(outputs)
    inputs = model.control_names if inputs is None else [inputs] if isinstance(inputs, str) else list(inputs)
    for names, what in ((inputs, "inputs"), (outputs, "outputs")):
        repeated = next((n for k, n in enumerate(names) if n in names[:k]), None)
        if repeated is not None:
            raise InputError(f"linearize: {what} give {repeated} twice; give each once")
    ii = model.controls.indices(inputs)
    A, B, C, D = (np.asarray(m, dtype=float) for m in jacobian_function(model)(x, u, p))
    y = np.asarray(model.output_function(x, u, p), dtype=float).reshape(-1)
    units = {v.name: v.unit for s in (model.states, model.controls, model.outputs) for v in s}
    nominal = {v.name: float(v.nominal) for s in (model.states, model.controls, model.outputs) for v in s}
    return LinearModel(
        model=model.label,
        A=A,
        B=B[:, ii],
        C=C[oi, :],
        D=D[np.ix_(oi, ii)],
        states=list(model.state_names),
        inputs=inputs,
        outputs=outputs,
        units=units,
        nominal=nominal,
        x0=model.states.to_dict(x),
        u0=model.controls.to_dict(u),
        y0=model.outputs.to_dict(y),
        parameters=model.parameters.to_dict(p),
        extra_states=list(model.extra_state_names),
        trim_point=trim_point,
        _model=model,
    )


def _index(names: Sequence[str], name: str, kind: str) -> int:
    try:
        return list(names).index(name)
    except ValueError:
        raise UnknownNameError(kind, name, list(names)) from None
