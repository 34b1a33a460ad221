"""The optimal maneuver a user declares: phases, boundary conditions, limits and the objective.

The vocabulary is small and every quantity is addressed by name (a state, control or output of the
model, SI units, radians)::

    problem = Maneuver(model)
    climb = problem.add_phase("climb", duration=(50, 400), intervals=20)   # free final time
    climb.initial(V=135.964, gamma=0, h=100, range=0, mass=19030.468)     # equalities
    climb.final(h=20e3, mach=1.0, gamma=0)                                 # outputs too
    climb.bounds(h=(0, 20e3), mach=(0.1, 1.8))                             # path bounds
    climb.subject_to(lambda v: v["h"] - 0.01 * v["range"], lower=0, name="sloping floor")
    problem.minimize_time()
    solution = problem.solve(refine=True)

* ``initial`` / ``final`` (rockit's ``at_t0`` / ``at_tf`` for names): a number fixes a value, a
  ``(lower, upper)`` pair (``None`` for an open side) bounds it, ``None`` frees it again; a trim point
  (any object with ``.state`` and ``.controls`` dicts by name, such as :func:`ocp.trim`'s result)
  fixes the states it names and, unless ``controls=False``, its controls; positions (north, east,
  range) only where the maneuver starts. ``at_t0`` / ``at_tf`` take general expressions.
* ``bounds``: path bounds on states, controls (narrowing the model's own limits, which apply by
  default) and outputs; ``subject_to``: a path constraint on an expression, given as a function of
  the dict of named CasADi symbols (states, controls, outputs, parameters and ``time``) at a node;
  ``rate_limits``: bounds on control rates (rad/s for angles), which make those controls continuous.
* Objectives add up (weighted): :meth:`Maneuver.minimize_time`, :meth:`~Maneuver.minimize_fuel`,
  :meth:`~Maneuver.minimize_control_effort`, :meth:`~Maneuver.minimize_final` /
  :meth:`~Maneuver.maximize_final` (Mayer, any state, control or output, or an expression) and
  :meth:`~Maneuver.minimize_integral` (Lagrange).
* Phases follow one another: each starts when the previous one ends, and its states (all, or the
  names in ``link``) continue from the previous phase's final values. Each phase has its own mesh and
  transcription (``"lgr"``, the default, or ``"trapezoidal"``).
* Scaling: decision variables are divided by the variables' nominal magnitudes;
  ``Maneuver(scales={...})`` overrides them by name without changing the problem.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ocp.core import interrupts
from ocp.core.errors import InputError, UnknownNameError, shorten
from ocp.core.limits import MAX_INTERVALS_PER_PHASE, check_start_time
from ocp.core.model import Model
from ocp.core.registry import as_model
from ocp.maneuvers.accuracy import RESIMULATION_TOLERANCE
from ocp.maneuvers.mesh import Mesh, RefinementSettings, SolveInterrupted, unverified
from ocp.maneuvers.options import _integer, check_solve_options
from ocp.maneuvers.phase import Expression, Phase, _number, as_range, effort_terms, weight_value
from ocp.maneuvers.regularization import DEFAULT_WEIGHT
from ocp.maneuvers.replan import reusable_nlp
from ocp.maneuvers.verdict import judge

if TYPE_CHECKING:
    from ocp.maneuvers.solution import ManeuverSolution

__all__ = ["Expression", "Maneuver", "ObjectiveTerm", "Phase", "as_range"]


@dataclass(frozen=True)
class ObjectiveTerm:
    kind: str  # time, fuel, effort, final, integral
    weight: float
    target: object = None  # name or callable (final, integral), mass state name (fuel)
    phase: str | None = None
    weights: tuple = ()  # (control, weight, reference) triples (effort)


class Maneuver:
    """An optimal maneuver of ``model``: phases, objective, and :meth:`solve`.

    ``parameters`` override the model's parameter values (SI); ``scales`` override the nominal
    magnitudes used to scale states, controls and outputs by name, and ``"time"`` for durations;
    ``t0`` is the start time of the first phase (s).
    """

    def __init__(
        self,
        model: Model,
        *,
        parameters: Mapping[str, float] | None = None,
        scales: Mapping[str, float] | None = None,
        t0: float = 0.0,
    ):
        model = as_model(model)
        self.model = model
        self.parameters = model.parameters.to_dict(model.parameter_array(parameters))
        self.scales: dict[str, float] = {}
        allowed = [*model.state_names, *model.control_names, *model.output_names, "time"]
        for n, v in (scales or {}).items():
            if n not in allowed:
                raise UnknownNameError("scale name", n, allowed)
            x = _number(v, f"scale of {n}")
            if not (x > 0 and math.isfinite(x)):
                raise InputError(f"scale of {n} must be positive and finite, got {v!r}")
            self.scales[n] = x
        self.t0 = check_start_time(_number(t0, "t0"))
        self.phases: list[Phase] = []
        self.objective: list[ObjectiveTerm] = []
        self.objective_scale: float | None = None
        #: weight of the control-rate penalty against chattering (:mod:`ocp.maneuvers.regularization`)
        self.regularization = DEFAULT_WEIGHT
        #: keyword arguments for :meth:`solve` declared with the problem (e.g. by a scenario file)
        self.solve_options: dict = {}

    # --- phases ---------------------------------------------------------------------------------
    def add_phase(
        self,
        name: str = "phase",
        *,
        duration,
        duration_guess: float | None = None,
        intervals: int = 10,
        degree: int = 3,
        transcription: str = "lgr",
        mesh: Mesh | None = None,
        start=None,
        end=None,
        link="all",
        control_continuity: bool = False,
        link_controls="all",
    ) -> Phase:
        """A new phase after the existing ones.

        Parameters
        ----------
        name : str
        duration : float or (lower, upper), s
            fixed, or free within bounds (None for an open side)
        duration_guess : float, s, optional
            the initial guess of a free duration
        intervals, degree : int, default 10 and 3
            a uniform mesh of that many intervals of that collocation degree
        transcription : {"lgr", "trapezoidal"}
        mesh : Mesh, optional
            instead of ``intervals``/``degree``
        start, end : TrimPoint, optional
            boundary conditions from trim points (:meth:`Phase.initial` / :meth:`Phase.final`)
        link : "all" or list of str
            the states continuous with the previous phase
        control_continuity : bool
            make the controls continuous between LGR intervals (rate-limited controls always are)
        link_controls : "all", "none" or list of str
            the controls continuous with the previous phase's end (default all: a surface or a
            throttle does not jump at a phase boundary; "none" for a bang-bang problem whose
            optimum switches there); rate-limited controls are always linked
        """
        if not isinstance(name, str) or not name:
            raise InputError("a phase needs a non-empty name")
        if any(p.name == name for p in self.phases):
            raise InputError(f"a phase named '{shorten(name)}' already exists")
        if mesh is None:
            _integer(intervals, f"phase '{shorten(name)}': intervals", 1, MAX_INTERVALS_PER_PHASE)
            mesh = Mesh.uniform(intervals, degree)
        elif mesh.intervals > MAX_INTERVALS_PER_PHASE:
            _integer(mesh.intervals, f"phase '{shorten(name)}': mesh intervals", 1, MAX_INTERVALS_PER_PHASE)
        phase = Phase(
            self, name, duration, duration_guess, mesh, transcription, link, control_continuity, link_controls
        )
        if start is not None:
            phase.initial(start)
        if end is not None:
            phase.final(end)
        self.phases.append(phase)
        return phase

    def phase(self, name: str) -> Phase:
        for p in self.phases:
            if p.name == name:
                return p
        raise UnknownNameError("phase", name, [p.name for p in self.phases])

    # --- objective ------------------------------------------------------------------------------
    def _add(self, kind, weight, target=None, phase=None, weights=(), sign: float = 1.0) -> Maneuver:
        w = sign * weight_value(weight, "objective weight")
        if phase is not None:
            self.phase(phase)
        self.objective.append(ObjectiveTerm(kind, w, target, phase, weights))
        return self

    def _check_target(self, target, phase):
        if isinstance(target, str):
            (self.phase(phase) if phase else self._any_phase()).kind_of(target)
        elif not callable(target):
            raise InputError(f"objective target must be a name or a function, got {target!r}")

    def _any_phase(self) -> Phase:
        if not self.phases:
            raise InputError("add a phase before declaring the objective")
        return self.phases[-1]

    def minimize_time(self, weight: float = 1.0) -> Maneuver:
        """Minimise the total duration (the final time of the last phase)."""
        return self._add("time", weight)

    def minimize_fuel(self, mass: str = "mass", weight: float = 1.0) -> Maneuver:
        """Minimise the mass burnt: initial mass of the first phase minus final mass of the last."""
        self.model.states.index(mass)
        return self._add("fuel", weight, mass)

    def minimize_final(
        self, target: str | Callable, weight: float = 1.0, phase: str | None = None
    ) -> Maneuver:
        """Minimise a state, control, output or expression at the end of ``phase`` (default last)."""
        self._check_target(target, phase)
        return self._add("final", weight, target, phase)

    def maximize_final(
        self, target: str | Callable, weight: float = 1.0, phase: str | None = None
    ) -> Maneuver:
        """Maximise a state, control, output or expression at the end of ``phase`` (default last)."""
        self._check_target(target, phase)
        return self._add("final", weight, target, phase, sign=-1.0)

    def minimize_integral(
        self, integrand: str | Callable, weight: float = 1.0, phase: str | None = None
    ) -> Maneuver:
        """Minimise the time integral of a name or expression over ``phase`` (default every phase)."""
        self._check_target(integrand, phase)
        return self._add("integral", weight, integrand, phase)

    def minimize_control_effort(
        self,
        weights: Mapping[str, float] | None = None,
        weight: float = 1.0,
        phase: str | None = None,
        reference: Mapping[str, float] | None = None,
    ) -> Maneuver:
        """Minimise ``integral sum_c w_c ((u_c - reference_c) / nominal_c)^2 dt`` (the model's nominal
        magnitudes; every control with weight 1 unless ``weights`` names some; reference 0 unless
        ``reference`` gives it, e.g. a trim point's controls)."""
        return self._add("effort", weight, None, phase, effort_terms(self.model.controls, weights, reference))

    # --- solve ----------------------------------------------------------------------------------
    def solve(
        self,
        *,
        guess=None,
        warm_start=None,
        refine: bool = False,
        tolerance: float = 1e-6,
        max_refinements: int = 5,
        max_degree: int = 8,
        max_intervals: int = 300,
        on_failure: str = "raise",
        resimulate: bool = True,
        callback: Callable[[dict], None] | None = None,
        progress: Callable[[dict], None] | bool | None = None,
        hessian: str = "exact",
        max_iterations: int = 3000,
        solver_tolerance: float = 1e-8,
        expand: bool | None = None,
        ipopt: Mapping | None = None,
        accuracy: float = RESIMULATION_TOLERANCE,
        max_time: float | None = None,
        continuation: bool = True,
    ) -> ManeuverSolution:
        """Transcribe, solve with IPOPT and check by re-simulation; returns a ManeuverSolution.

        ``success`` means IPOPT solved it (``Solve_Succeeded``, or ``Solved_To_Acceptable_Level``,
        reported as such) *and* the answer is accurate (:mod:`ocp.maneuvers.accuracy`): optimal on a
        mesh too coarse for it is status ``inaccurate``, a failure naming the states that deviate.

        Parameters
        ----------
        guess : ManeuverSolution, optional
            a previous solution to start from (otherwise each phase's :meth:`Phase.guess`)
        warm_start : ManeuverSolution, optional
            a solution of this maneuver: its NLP is reused (no rebuild) and IPOPT starts from its
            primal and dual values, for fast re-planning after a change of the initial state
            (:meth:`ManeuverSolution.replan`); without ``refine``. A solution of another problem
            is used as ``guess``
        refine : bool
            refine the meshes until the error estimate is below ``tolerance``
        tolerance : float, default 1e-6
            mesh error estimate (relative, per state) that refinement aims for
        max_refinements, max_degree, max_intervals : int
            limits of the refinement (times, collocation degree, intervals per phase)
        on_failure : {"raise", "return"}
            raise SolveError, or return the last iterate with ``success`` False
        resimulate : bool
            re-simulate the solution with the nonlinear model (CVODES) and report each state's
            deviation
        callback : callable(dict), optional
            receives a dict per event (each mesh iteration)
        progress : callable(dict) or bool, optional
            receives those events and one per IPOPT iteration (see :mod:`ocp.maneuvers.progress`);
            True prints them as a status line on stderr; by default nothing is reported
        hessian : {"exact", "limited-memory"}
        max_iterations : int, default 3000
            IPOPT iterations per mesh
        solver_tolerance : float, default 1e-8
            IPOPT's ``tol``
        expand : bool, optional
            how the NLP's exact derivatives are built. By default (None) they are assembled from
            one node's symbolic Jacobian and Hessian of the model, mapped over the nodes (fast to
            build and to evaluate; :mod:`ocp.maneuvers.node_derivatives`); True expands the whole
            NLP to one SX graph and differentiates it (the same values, seconds to build for a
            large model); False uses CasADi's MX derivatives (also the choice for models that are
            not SX)
        ipopt : dict, optional
            further IPOPT options by name
        accuracy : float, default 0.1
            largest re-simulation deviation of each state in units of its nominal scale (the mesh
            error estimate may reach ten times it); see :mod:`ocp.maneuvers.accuracy`
        max_time : float, optional
            wall-clock budget (s) of the whole solve with refinement; when a mesh exceeds it or
            fails, the most accurate successful mesh so far is returned, and says so (a Ctrl-C
            raises :class:`~ocp.maneuvers.mesh.SolveInterrupted` with it as ``.solution``, once a
            mesh has been solved; a KeyboardInterrupt before)
        continuation : bool, default True
            when the first solve from the automatic guess fails, solve easier problems first (a
            coarse mesh, then relaxed final conditions) and start from their answer
            (:mod:`ocp.maneuvers.continuation`; ``solution.continuation`` says which)
        """
        from ocp.maneuvers import compiled_nodes
        from ocp.maneuvers.continuation import solve_with_continuation
        from ocp.maneuvers.mesh import refine_loop
        from ocp.maneuvers.nlp import ManeuverNLP
        from ocp.maneuvers.progress import Notifier

        check_solve_options(
            refine, tolerance, max_refinements, max_degree, max_intervals, on_failure, resimulate,
            hessian, max_iterations, solver_tolerance, expand, ipopt, accuracy, max_time, continuation,
        )  # fmt: skip
        if not self.phases:
            raise InputError("the maneuver has no phase; add one with add_phase()")
        if not self.objective:
            raise InputError("the maneuver has no objective; call minimize_time(), minimize_final(), ...")
        settings = (
            RefinementSettings(tolerance, max_refinements, max_degree, max_intervals) if refine else None
        )
        solver_options = {
            "hessian": hessian,
            "max_iterations": max_iterations,
            "tolerance": _number(solver_tolerance, "solver_tolerance"),
            "ipopt": dict(ipopt or {}),
            "expand": expand,
        }

        deadline = None if max_time is None else time.perf_counter() + float(max_time)
        meshes = {p.name: p.mesh for p in self.phases}
        kinds = {p.name: p.transcription for p in self.phases}
        notify = Notifier(callback, progress, kinds, settings)

        def solve_once(meshes, previous):
            options = solver_options
            if deadline is not None:
                remaining = max(deadline - time.perf_counter(), 1e-3)
                options = {**solver_options, "ipopt": {**solver_options["ipopt"], "max_wall_time": remaining}}
            index = notify.mesh_start(meshes)
            nlp = ManeuverNLP(self, meshes, options, notify.progress, index)
            return nlp.solve(previous, on_failure="return", callback=notify)

        first_by_continuation = continuation and guess is None and warm_start is None

        def solve_mesh(meshes, previous):  # the first mesh may go through continuation
            nonlocal first_by_continuation
            if first_by_continuation:
                first_by_continuation = False
                return solve_with_continuation(self, solve_once, meshes, notify.continuation)
            return solve_once(meshes, previous)

        nlp = reusable_nlp(self, warm_start, refine)
        if nlp is not None:
            with notify.solving():
                notify.mesh_start(meshes)
                nlp.refresh_bounds()
                solution = nlp.solve(on_failure="return", callback=notify, warm=warm_start._warm)
                notify.verifying(resimulate)
                return notify.done(judge(solution, accuracy, resimulate, on_failure))
        guess = guess if warm_start is None else warm_start
        # recording: a Ctrl-C that IPOPT swallows is raised again, also for a caller of the API
        with interrupts.recording(), notify.solving():
            try:
                try:
                    solution = refine_loop(solve_mesh, meshes, kinds, settings, guess, notify, deadline)
                except (
                    SolveInterrupted
                ) as stopped:  # its best mesh judged as any answer (a second signal stops it)
                    with interrupts.deferred(second_passes=True):
                        judge(stopped.solution, accuracy, resimulate, "return")
                    raise
                notify.verifying(resimulate)
                try:
                    return notify.done(judge(solution, accuracy, resimulate, on_failure))
                except BaseException as exc:  # the check cut short: the answer kept, not verified
                    raise unverified(solution, exc) from None
            finally:  # compile what the solve ran without, for the next one (not beside its meshes or its check)
                compiled_nodes.start_pending()
