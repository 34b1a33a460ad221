"""One phase of a maneuver: boundary conditions, path bounds and expressions, rate limits, initial
guess, all by name (see :mod:`ocp.maneuvers.problem`)."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Protocol

from ocp.core.cache import cached
from ocp.core.errors import InputError, UnknownNameError
from ocp.core.limits import MAX_PHASE_DURATION_S
from ocp.core.model import Model
from ocp.maneuvers.collocation import TRANSCRIPTIONS
from ocp.maneuvers.mesh import Mesh


class PhaseOwner(Protocol):
    """What a phase needs of the maneuver it belongs to (:class:`ocp.maneuvers.problem.Maneuver`)."""

    model: Model
    phases: list
    parameters: dict


INF = math.inf
GUESS_METHODS = ("auto", "linear", "simulate")


def _number(value, what: str) -> float:
    if isinstance(value, bool):
        raise InputError(f"{what}: expected a number, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{what}: expected a number, got {value!r}") from None
    if math.isnan(x):
        raise InputError(f"{what}: expected a number, got NaN")
    return x


def finite(value, what: str) -> float:
    """A finite number; InputError naming ``what`` else."""
    x = _number(value, what)
    if not math.isfinite(x):
        raise InputError(f"{what} must be a finite number, got {value!r}")
    return x


def weight_value(value, what: str, zero: bool = False) -> float:
    """An objective weight: a finite number above zero (``zero``: or zero, a term left out);
    InputError naming ``what`` else."""
    x = _number(value, what)
    if not (math.isfinite(x) and (x >= 0 if zero else x > 0)):
        bound = "zero or more" if zero else "above zero"
        raise InputError(f"{what} must be a finite number {bound}, got {value!r}")
    return x


def effort_terms(controls, weights, reference) -> tuple[tuple[str, float, float], ...]:
    """``(control, weight, reference)`` of a control-effort objective: ``weights`` and ``reference``
    map control names to numbers (default every control with weight 1, reference 0); a weight is
    finite and zero or more, a reference finite."""
    for given, what in ((weights, "weights"), (reference, "reference")):
        if given is not None and not isinstance(given, Mapping):
            raise InputError(f"control effort: {what} must map control names to numbers, got {given!r}")
    weights = dict(weights) if weights is not None else dict.fromkeys(controls.names, 1.0)
    reference = dict(reference or {})
    controls.check_names(weights)
    controls.check_names(reference)
    return tuple(
        (
            n,
            weight_value(v, f"effort weight of {n}", zero=True),
            finite(reference.get(n, 0.0), f"reference {n}"),
        )
        for n, v in weights.items()
    )


def as_range(value, what: str) -> tuple[float, float] | None:
    """A number -> (v, v); a (lower, upper) pair with None for an open side; None -> None (free)."""
    if value is None:
        return None
    if isinstance(value, tuple | list):
        if len(value) != 2:
            raise InputError(f"{what}: a range is (lower, upper), got {value!r}")
        lo = -INF if value[0] is None else _number(value[0], what)
        hi = INF if value[1] is None else _number(value[1], what)
        if lo > hi:
            raise InputError(f"{what}: lower bound {lo:g} is above upper bound {hi:g}")
        return lo, hi
    x = _number(value, what)
    if not math.isfinite(x):
        raise InputError(f"{what}: a fixed value must be finite, got {x}")
    return x, x


@dataclass
class Expression:
    """A user expression ``fn(symbols by name) -> CasADi expression`` with bounds."""

    fn: Callable
    lower: float
    upper: float
    name: str
    scale: float | None = None


def position_states(model) -> list[str]:
    """States the dynamics do not depend on (north, east, range): a trim point leaves them free in
    final conditions and in phases that continue a previous one."""

    def find() -> list[str]:
        colind = model.dynamics.sparsity_jac(0, 0).colind()
        return [n for j, n in enumerate(model.state_names) if colind[j + 1] == colind[j]]

    return list(cached(model, "position_states", find))


class Phase:
    """One phase of a maneuver; create with :meth:`Maneuver.add_phase`. Methods return the phase."""

    def __init__(
        self,
        maneuver: PhaseOwner,
        name: str,
        duration,
        duration_guess,
        mesh: Mesh,
        transcription: str,
        link,
        control_continuity: bool,
        link_controls="all",
    ):
        self.maneuver = maneuver
        self.model = maneuver.model
        self.name = name
        self.duration = as_range(duration, f"phase '{name}' duration")
        if self.duration is None:
            raise InputError(f"phase '{name}': duration is required (seconds, or a (lower, upper) range)")
        lo, hi = self.duration
        if lo < 0 or hi <= 0:
            raise InputError(f"phase '{name}': duration must be positive, got [{lo:g}, {hi:g}] s")
        if lo > MAX_PHASE_DURATION_S or MAX_PHASE_DURATION_S < hi < INF:
            raise InputError(
                f"phase '{name}': duration [{lo:g}, {hi:g}] s is beyond the {MAX_PHASE_DURATION_S:g} s a "
                "phase may last (MAX_PHASE_DURATION_S); an open upper bound is inf"
            )
        self.duration_guess = None if duration_guess is None else _number(duration_guess, "duration_guess")
        guess_hi = min(hi, MAX_PHASE_DURATION_S)
        if self.duration_guess is not None and not (lo <= self.duration_guess <= guess_hi):
            raise InputError(
                f"phase '{name}': duration_guess {self.duration_guess:g} s is outside [{lo:g}, {guess_hi:g}]"
            )
        if transcription not in TRANSCRIPTIONS:
            raise UnknownNameError("transcription", transcription, list(TRANSCRIPTIONS))
        self.transcription = transcription
        self.mesh = mesh
        if link == "all":
            self.link = list(self.model.state_names)
        else:
            if not isinstance(link, list | tuple) or not all(isinstance(n, str) for n in link):
                raise InputError(
                    f"phase '{name}': link must be \"all\" or a list of state names, got {link!r}"
                )
            self.model.states.check_names(link)
            self.link = list(link)
        self.control_continuity = bool(control_continuity)
        if link_controls == "all":
            self.link_controls = list(self.model.control_names)
        elif link_controls in ("none", None):
            self.link_controls = []
        else:
            if isinstance(link_controls, str) or not all(isinstance(n, str) for n in link_controls):
                raise InputError(
                    f'phase \'{name}\': link_controls must be "all", "none" or a list of control names'
                )
            self.model.controls.check_names(link_controls)
            self.link_controls = list(link_controls)
        self.initial_conditions: dict[str, tuple[float, float]] = {}
        self.final_conditions: dict[str, tuple[float, float]] = {}
        self.path_bounds: dict[str, tuple[float, float]] = {}
        self.constraints: list[Expression] = []
        self.boundary_constraints: list[tuple[str, Expression]] = []
        self.rates: dict[str, tuple[float, float]] = {}
        self.guess_spec: dict = {"method": "auto", "states": {}, "controls": {}, "trajectory": None}

    # --- names ----------------------------------------------------------------------------------
    def kind_of(self, name: str) -> str:
        """The kind of ``name``: "state", "control" or "output" (looked up in that order)."""
        for kind, schema in (
            ("state", self.model.states),
            ("control", self.model.controls),
            ("output", self.model.outputs),
        ):
            if name in schema:
                return kind
        allowed = self.model.state_names + self.model.control_names + self.model.output_names
        raise UnknownNameError("state, control or output", name, allowed)

    # --- boundary conditions --------------------------------------------------------------------
    def initial(self, point=None, /, *, controls: bool = True, **conditions) -> Phase:
        """Conditions at the phase start: ``name=value``, ``name=(lower, upper)`` or ``name=None``
        (free); ``point`` a trim point whose states (and controls, with ``controls=True``) are fixed,
        except, in a phase that continues a previous one, the position states (those the dynamics do
        not depend on, such as north and east). Keywords override the point's values."""
        self._conditions(self.initial_conditions, "initial", point, controls, conditions)
        return self

    def final(self, point=None, /, *, controls: bool = True, **conditions) -> Phase:
        """Conditions at the phase end, as :meth:`initial`; a trim point never fixes the final
        position states (north, east, range: a trim does not determine them)."""
        self._conditions(self.final_conditions, "final", point, controls, conditions)
        return self

    def _conditions(self, target: dict, where: str, point, controls: bool, conditions: dict) -> None:
        if point is not None:
            point = self.model.adapt_point(point, controls)
            for attr in ("state", "controls"):
                if not isinstance(getattr(point, attr, None), Mapping):
                    raise InputError(f"phase '{self.name}': a trim point needs a '.{attr}' dict by name")
            self.model.states.check_names(point.state)
            self.model.controls.check_names(point.controls)
            self._check_point_parameters(point)
            skip = set(position_states(self.model))
            if where == "initial" and self.maneuver.phases[:1] in ([], [self]):
                skip = set()  # the first phase starts where the point is
            elif where == "initial":
                skip &= set(self.link)  # later phases continue the previous one's position
            for n, v in point.state.items():
                if n not in skip:
                    target[n] = as_range(v, f"{where} {n}")
            if controls:
                for n, v in point.controls.items():
                    target[n] = as_range(v, f"{where} {n}")
        for n, v in conditions.items():
            self.kind_of(n)
            r = as_range(v, f"phase '{self.name}' {where} {n}")
            if r is None:
                target.pop(n, None)
            else:
                target[n] = r

    def _check_point_parameters(self, point) -> None:
        given = getattr(point, "parameters", None)
        if not isinstance(given, Mapping):
            return
        for n, v in given.items():
            mine = self.maneuver.parameters.get(n)
            if mine is not None and abs(float(v) - mine) > 1e-9 * max(1.0, abs(mine)):
                raise InputError(
                    f"phase '{self.name}': the trim point has {n} = {float(v):g} but the maneuver uses "
                    f"{mine:g}; pass Maneuver(parameters=...) to match"
                )

    def at_t0(
        self,
        expression: Callable,
        lower=None,
        upper=None,
        *,
        name: str | None = None,
        scale: float | None = None,
    ) -> Phase:
        """A general initial condition ``lower <= expression(symbols) <= upper``."""
        self.boundary_constraints.append(("initial", self._expression(expression, lower, upper, name, scale)))
        return self

    def at_tf(
        self,
        expression: Callable,
        lower=None,
        upper=None,
        *,
        name: str | None = None,
        scale: float | None = None,
    ) -> Phase:
        """A general final condition ``lower <= expression(symbols) <= upper``."""
        self.boundary_constraints.append(("final", self._expression(expression, lower, upper, name, scale)))
        return self

    # --- path -----------------------------------------------------------------------------------
    def bounds(self, **ranges) -> Phase:
        """Path bounds ``name=(lower, upper)`` (None for an open side; ``name=None`` removes them)."""
        for n, v in ranges.items():
            self.kind_of(n)
            r = as_range(v, f"phase '{self.name}' bound on {n}")
            if r is None:
                self.path_bounds.pop(n, None)
            else:
                self.path_bounds[n] = r
        return self

    def subject_to(
        self,
        expression: Callable | str,
        lower=None,
        upper=None,
        *,
        name: str | None = None,
        scale: float | None = None,
    ) -> Phase:
        """Path constraint ``lower <= expression <= upper`` at every node. ``expression`` is a name or
        a function of the dict of named symbols (states, controls, outputs, parameters, ``time``)."""
        if isinstance(expression, str):
            self.kind_of(expression)
            return self.bounds(**{expression: (lower, upper)})
        self.constraints.append(self._expression(expression, lower, upper, name, scale))
        return self

    def rate_limits(self, **limits) -> Phase:
        """Control-rate bounds ``control=limit`` (symmetric) or ``control=(lower, upper)``, SI per s;
        ``control=None`` ("free" in a scenario) leaves that control's rate free."""
        for n, v in limits.items():
            if n in self.model.actuated:
                raise InputError(
                    f"phase '{self.name}': {n} is driven through an actuator, whose rate_limit bounds "
                    f"its rate; rate limits are for controls: {', '.join(self.model.control_names)}"
                )
            self.model.controls.index(n)
            if v is None:
                self.rates.pop(n, None)
                continue
            if isinstance(v, tuple | list):
                r = as_range(v, f"rate limit of {n}")
            else:
                lim = _number(v, f"rate limit of {n}")
                if lim < 0:
                    raise InputError(
                        f"phase '{self.name}': rate limit of {n} = {lim:g} per s is negative; a rate "
                        "limit is the largest rate either way (a number >= 0), or (lower, upper)"
                    )
                r = (-lim, lim)
            self.rates[n] = r
        return self

    def _expression(self, fn, lower, upper, name, scale) -> Expression:
        if not callable(fn):
            raise InputError(f"phase '{self.name}': an expression must be a function of the named symbols")
        lo = -INF if lower is None else _number(lower, "lower bound")
        hi = INF if upper is None else _number(upper, "upper bound")
        if lo > hi or (lo == -INF and hi == INF):
            raise InputError(f"constraint '{name or fn}': needs lower <= upper and at least one bound")
        label = name or f"constraint {len(self.constraints) + len(self.boundary_constraints) + 1}"
        return Expression(fn, lo, hi, label, None if scale is None else abs(_number(scale, "scale")))

    # --- initial guess --------------------------------------------------------------------------
    def guess(
        self,
        *,
        method: str = "auto",
        states: Mapping | None = None,
        controls: Mapping | None = None,
        trajectory=None,
    ) -> Phase:
        """How the initial guess of this phase is made.

        ``method``: ``"auto"`` (a simulation from a fully known initial state, corrected linearly to
        the final conditions; linear interpolation between the boundary conditions otherwise),
        ``"linear"`` or ``"simulate"``. ``states`` / ``controls``: by name, a number (constant), a
        ``(start, end)`` pair (linear) or a function of time (s, from the phase start); controls are
        also used by the simulation. ``trajectory``: a previous :class:`ManeuverSolution` or a
        :class:`SimulationResult` to interpolate from (by name).
        """
        if method not in GUESS_METHODS:
            raise UnknownNameError("guess method", method, list(GUESS_METHODS))
        states = dict(states or {})
        controls = dict(controls or {})
        self.model.states.check_names(states)
        self.model.controls.check_names(controls)
        for n, v in {**states, **controls}.items():
            if not callable(v):
                for x in v if isinstance(v, tuple | list) and len(v) == 2 else [v]:
                    _number(x, f"guess of {n} (a number, a (start, end) pair or a function of time)")
        self.guess_spec = {"method": method, "states": states, "controls": controls, "trajectory": trajectory}
        return self
