"""The solution of a maneuver: named time series, interpolation, re-simulation, JSON and CSV.

Each phase is a :class:`ocp.maneuvers.trajectory.PhaseTrajectory` (the NLP's values at the nodes,
the transcription's interpolation between them); the solution joins them. All values SI, angles in
rad.

:meth:`ManeuverSolution.resimulate` checks a solution by integrating the nonlinear model with its
controls (:mod:`ocp.maneuvers.resimulation`).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ocp.core.envelope import EnvelopeViolation, trajectory_violations
from ocp.core.errors import InputError, UnknownNameError
from ocp.core.model import Model
from ocp.maneuvers.accuracy import Accuracy
from ocp.maneuvers.resimulation import Resimulation, resimulate
from ocp.maneuvers.trajectory import PhaseTrajectory


@dataclass
class ManeuverSolution:
    """The result of :meth:`ocp.maneuvers.problem.Maneuver.solve` (SI units).

    ``objective`` is the unscaled objective; ``solve_time_s`` the IPOPT wall time of the last solve
    and ``build_time_s`` that of building its NLP; ``max_defect`` the largest collocation defect in
    units of each state's scale; ``violations`` (failed solves) the most violated constraints at the
    last iterate; ``constraint_series`` the path constraints with their bounds; ``mesh_history`` one
    entry per mesh iteration; ``resimulation`` the check of :meth:`resimulate`.
    """

    model: Model
    phases: list[PhaseTrajectory]
    success: bool
    status: str
    objective: float
    iterations: int
    solve_time_s: float
    build_time_s: float
    max_defect: float
    violations: list[dict] = field(default_factory=list)
    constraint_series: list[dict] = field(default_factory=list)
    mesh_history: list[dict] = field(default_factory=list)
    mesh_converged: bool = False
    mesh_tolerance: float | None = None
    resimulation: Resimulation | None = None
    solver_status: str = ""
    message: str = ""
    accuracy: Accuracy | None = None
    refinement_note: str | None = None
    continuation: str | None = None  # the easier problem the solve started from (continuation)
    outside_envelope: list[EnvelopeViolation] = field(default_factory=list)
    rate_limits: dict[str, dict[str, tuple[float, float]]] = field(default_factory=dict)
    phase_bounds: dict[str, dict[str, tuple[float, float]]] = field(default_factory=dict)
    regularization: float = 0.0  # the rate penalty's value at the solution (not in ``objective``)
    regularization_weight: float = 0.0

    def __repr__(self) -> str:
        return (
            f"ManeuverSolution(model='{self.model.name}', status='{self.status}', "
            f"objective={self.objective:.8g}, final_time={self.final_time:.6g}, phases={len(self.phases)})"
        )

    # --- access ---------------------------------------------------------------------------------
    def phase(self, name: str) -> PhaseTrajectory:
        for p in self.phases:
            if p.name == name:
                return p
        raise UnknownNameError("phase", name, [p.name for p in self.phases])

    @property
    def initial_time(self) -> float:
        return self.phases[0].t0

    @property
    def final_time(self) -> float:
        return self.phases[-1].tf

    @property
    def units(self) -> dict[str, str]:
        m = self.model
        return {v.name: v.unit for s in (m.states, m.controls, m.outputs) for v in s}

    def _concat(self, attr: str) -> dict[str, np.ndarray]:
        series = [getattr(p, attr) for p in self.phases]
        return {k: np.concatenate([s[k] for s in series]) for k in series[0]}

    @property
    def time(self) -> np.ndarray:
        """Node times of every phase in order (a phase boundary appears in both phases)."""
        return np.concatenate([p.time for p in self.phases])

    @property
    def states(self) -> dict[str, np.ndarray]:
        return self._concat("states")

    @property
    def controls(self) -> dict[str, np.ndarray]:
        return self._concat("controls")

    @property
    def outputs(self) -> dict[str, np.ndarray]:
        return self._concat("outputs")

    def final_state(self) -> dict[str, float]:
        return {k: float(v[-1]) for k, v in self.phases[-1].states.items()}

    def final_controls(self) -> dict[str, float]:
        return {k: float(v[-1]) for k, v in self.phases[-1].controls.items()}

    def final_outputs(self) -> dict[str, float]:
        return {k: float(v[-1]) for k, v in self.phases[-1].outputs.items()}

    def _phase_at(self, t: float) -> PhaseTrajectory:
        for p in self.phases:
            if t < p.tf:
                return p
        return self.phases[-1]

    def at(self, t: float) -> dict[str, float]:
        """Every state, control and output at time ``t`` (s); at a phase boundary, the later phase."""
        return self._phase_at(float(t)).at(float(t))

    def interpolate(self, name: str, t) -> np.ndarray:
        """The state, control or output ``name`` at times ``t`` (s), across phases."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.empty(t.size)
        which = np.array([self.phases.index(self._phase_at(x)) for x in t])
        for i in np.unique(which):
            out[which == i] = self.phases[i].interpolate(name, t[which == i])
        return out

    # --- checks ---------------------------------------------------------------------------------
    @property
    def within_envelope(self) -> bool:
        """True when every state, control and output stays inside the model's data envelope at
        every node (see :meth:`check_envelope`)."""
        return not self.outside_envelope

    def check_envelope(self) -> list[EnvelopeViolation]:
        """Each state, control and output's worst excursion outside the model's data envelope over
        the nodes; stored in ``outside_envelope``."""
        series = {**self.states, **self.controls, **self.outputs}
        self.outside_envelope = trajectory_violations(self.model, self.time, series)
        return self.outside_envelope

    def resimulate(self, *, rtol: float = 1e-9, atol: float = 1e-9) -> Resimulation:
        """Integrate the model with the solved controls (see :mod:`ocp.maneuvers.resimulation`); stores and
        returns the :class:`~ocp.maneuvers.resimulation.Resimulation`."""
        self.resimulation = resimulate(self, rtol=rtol, atol=atol)
        return self.resimulation

    # --- output ---------------------------------------------------------------------------------
    def mesh_summary(self) -> dict:
        phases = [p.mesh_summary() for p in self.phases]
        errors = [p["max_error"] for p in phases if "max_error" in p]
        return {
            "intervals": sum(p["intervals"] for p in phases),
            "degree": max(max(p["degrees"]) for p in phases),
            "nodes": sum(p["nodes"] for p in phases),
            "max_error": max(errors) if errors else None,
            "tolerance": self.mesh_tolerance,
            "converged": self.mesh_converged,
            "phases": phases,
            "history": self.mesh_history,
        }

    def to_dict(self, series: bool = True) -> dict:
        """JSON-ready summary (the fields ``ocp solve --json`` prints) and, with ``series``, the node
        time series by name. ``mesh``: total ``intervals`` and ``nodes``, the highest ``degree``
        (1 for trapezoidal collocation), per-phase meshes and the refinement ``history``;
        ``resimulation_max_error``: per state, SI (None when not re-simulated)."""
        resim = self.resimulation
        out = {
            "model": getattr(self.model, "base", self.model).label,  # what load_model takes (actuators aside)
            "success": self.success,
            "status": self.status,
            "solver_status": self.solver_status or self.status,
            "message": self.message,
            "within_envelope": self.within_envelope,
            "outside_envelope": [m.to_dict() for m in self.outside_envelope],
            "accuracy": None if self.accuracy is None else self.accuracy.to_dict(),
            "refinement_note": self.refinement_note,
            "continuation": self.continuation,
            "objective": self.objective,
            "regularization": self.regularization,
            "regularization_weight": self.regularization_weight,
            "initial_time": self.initial_time,
            "final_time": self.final_time,
            "iterations": self.iterations,
            "solve_time_s": self.solve_time_s,
            "build_time_s": self.build_time_s,
            "mesh": self.mesh_summary(),
            "max_defect": self.max_defect,
            "resimulation_max_error": None if resim is None else resim.max_error,
            "resimulation_relative_error": None if resim is None else resim.relative_error,
            "resimulation_failure": None if resim is None else resim.failure,
            "final_state": self.final_state(),
            "final_controls": self.final_controls(),
            "final_outputs": self.final_outputs(),
            "phases": [{"name": p.name, "t0": p.t0, "tf": p.tf} for p in self.phases],
            "violations": self.violations,
            "rate_check": self.rate_check(),
            "chattering": self.chattering(),
            "units": self.units,
        }
        if series:
            out["trajectory"] = {
                "time": self.time.tolist(),
                "phase": [p.name for p in self.phases for _ in range(p.transcription.num_nodes)],
                "states": {k: v.tolist() for k, v in self.states.items()},
                "controls": {k: v.tolist() for k, v in self.controls.items()},
                "outputs": {k: v.tolist() for k, v in self.outputs.items()},
            }
        return out

    def replan(self, initial=None, shift: float = 0.0, **options) -> ManeuverSolution:
        """Re-solve this maneuver from a new initial state, warm-started from this solution
        (:func:`ocp.maneuvers.replan.replan`)."""
        from ocp.maneuvers.replan import replan

        return replan(self, initial, shift, **options)

    def rate_check(self) -> list[dict]:
        """Every rate limit checked on a dense grid of the control polynomials
        (:func:`ocp.maneuvers.smoothness.rate_check`)."""
        from ocp.maneuvers.smoothness import rate_check

        return rate_check(self)

    def chattering(self) -> dict[str, dict]:
        """Each control's total variation against its smoothed version's
        (:func:`ocp.maneuvers.smoothness.chattering`)."""
        from ocp.maneuvers.smoothness import chattering

        return chattering(self)

    def to_csv(self, path: str | Path) -> Path:
        """One row per node: phase, time, states, controls, outputs; the header names units."""
        path = Path(path)
        cols = {"time": self.time, **self.states, **self.controls, **self.outputs}
        phase = [p.name for p in self.phases for _ in range(p.transcription.num_nodes)]
        units = {"time": "s", **self.units}
        try:
            with path.open("w", newline="") as fh:
                writer = csv.writer(fh)
                writer.writerow(["phase", *[f"{k} [{units.get(k, '-')}]" for k in cols]])
                for i, row in enumerate(zip(*cols.values(), strict=True)):
                    writer.writerow([phase[i], *[repr(float(v)) for v in row]])
        except OSError as exc:
            raise InputError(f"cannot write CSV '{path}': {exc.strerror or exc}") from None
        return path

    def plot(self, path: str | Path, names: list[str] | None = None) -> Path:
        """States and controls (or ``names``) against time into an image file."""
        from ocp.maneuvers.plots import plot_maneuver

        return plot_maneuver(self, path, names)

    def plot_flight_path(self, path: str | Path) -> Path:
        from ocp.maneuvers.plots import plot_flight_path

        return plot_flight_path(self, path)

    def plot_constraints(self, path: str | Path) -> Path:
        from ocp.maneuvers.plots import plot_path_constraints

        return plot_path_constraints(self, path)

    def report(self, units: str | None = None) -> str:
        """A short table for people, in the display units ``units`` (``si``, ``imperial``,
        ``aviation``; default the current system)."""
        from ocp.core.display import check_system, difference_to_display, to_display

        system = check_system(units)
        lines = []
        if self.outside_envelope:
            lines.append("WARNING: outside the model's data envelope (extrapolated): "
                         + "; ".join(m.message for m in self.outside_envelope))  # fmt: skip
        solver = (
            f", IPOPT {self.solver_status}"
            if self.solver_status and self.solver_status != self.status
            else ""
        )
        lines += [
            f"{self.model.label}: {'solved' if self.success else 'FAILED'} ({self.status}{solver}), "
            f"objective {self.objective:.8g}, final time {self.final_time:.6g} s"
            + (
                f" (the rate regularization, weight {self.regularization_weight:g}, adds "
                f"{self.regularization:.3g} to what IPOPT minimized)"
                if self.regularization_weight
                else ""
            ),
            f"IPOPT {self.iterations} iterations in {self.solve_time_s:.3g} s; "
            f"{self.mesh_summary()['intervals']} intervals, max defect {self.max_defect:.2e}",
        ]
        for text in (self.message, self.refinement_note):
            if text:
                lines.append(text)
        if self.continuation:
            lines.append(f"continuation: solved from the answer on {self.continuation}")
        if self.accuracy is not None:
            a = self.accuracy
            mesh = "not estimated" if a.mesh_error is None else f"{a.mesh_error:.3g} (limit {a.mesh_limit:g})"
            lines.append(f"accuracy: {'passed' if a.passed else 'FAILED'}; tolerance {a.tolerance:g} x nominal, "
                         f"mesh error estimate {mesh}")  # fmt: skip
        from ocp.maneuvers.smoothness import smoothness_report

        lines.extend(smoothness_report(self))
        lines.append(f"{'state':<14} {'final':>14} {'resim error':>12}  unit")
        resim = self.resimulation.max_error if self.resimulation else {}
        for name, value in self.final_state().items():
            si_unit = self.model.states[name].unit
            shown, unit = to_display(value, si_unit, name, system)
            e = resim.get(name)
            e = None if e is None else difference_to_display(e, si_unit, name, system)[0]
            lines.append(f"{name:<14} {shown:>14.6g} {'' if e is None else f'{e:12.3g}':>12}  {unit}")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.report()
