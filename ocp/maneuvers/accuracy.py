"""The accuracy verdict of a maneuver solution: does the plan fly, and is its mesh fine enough?

A solution that IPOPT calls optimal is optimal *for its mesh*; it is an answer only when the mesh
resolves it. Two measures, each per state and relative to the state's nominal scale (the
magnitude the NLP scales it by: the maneuver's ``scales`` or the state's ``Variable.nominal``):

* the **re-simulation deviation**: the nonlinear model integrated with the solved controls
  (:mod:`ocp.maneuvers.resimulation`) against the collocation states at every node; it must be at
  most ``tolerance`` (default :data:`RESIMULATION_TOLERANCE`, a tenth of the nominal scale: 0.01 rad
  for an angle of nominal 0.1 rad, 10 m/s for a speed of nominal 100 m/s);
* the **mesh error estimate** (:func:`ocp.maneuvers.mesh.estimate_errors`, the dynamics residual
  integrated over each interval), at most :data:`MESH_ERROR_FACTOR` times ``tolerance``: it bounds
  an interval's local error from above, so it is allowed more than the global deviation.

A solution failing either is ``inaccurate``: ``success`` False, with a message naming the states
that deviate, by how much in their units, and what to try.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ocp.core.errors import InputError

RESIMULATION_TOLERANCE = 0.1  # largest re-simulation deviation, in units of each state's nominal scale
MESH_ERROR_FACTOR = 10.0  # the mesh error estimate may reach this many times the tolerance


def check_tolerance(
    value, what: str = "accuracy tolerance", unit: str = " (a fraction of each state's nominal scale)"
) -> float:
    """A positive finite number (``unit``: what it is, for the message); InputError else."""
    if (
        isinstance(value, bool)
        or not isinstance(value, int | float)
        or not (value > 0 and math.isfinite(value))
    ):
        raise InputError(f"{what} must be a positive number{unit}, got {value!r}")
    return float(value)


@dataclass
class Accuracy:
    """The accuracy check of one solution (see the module docstring)."""

    tolerance: float
    mesh_error: float | None
    deviations: list[dict] = field(default_factory=list)  # name, value, unit, nominal, relative
    resimulation_failure: str | None = None
    resimulated: bool = True

    @property
    def mesh_limit(self) -> float:
        return MESH_ERROR_FACTOR * self.tolerance

    @property
    def deviating(self) -> list[dict]:
        """The states whose re-simulation deviation exceeds the tolerance, worst first."""
        bad = [d for d in self.deviations if not d["relative"] <= self.tolerance]
        return sorted(bad, key=lambda d: -d["relative"] if math.isfinite(d["relative"]) else -math.inf)

    @property
    def mesh_ok(self) -> bool:
        return self.mesh_error is None or self.mesh_error <= self.mesh_limit

    @property
    def passed(self) -> bool:
        return self.mesh_ok and not self.deviating and self.resimulation_failure is None

    def message(self) -> str:
        """Why the solution is inaccurate and what to try ('' when it passed)."""
        if self.passed:
            return ""
        parts = []
        if self.resimulation_failure:
            parts.append(self.resimulation_failure)
        if self.deviating:
            shown = ", ".join(
                f"{d['name']} by {d['value']:.3g} {d['unit']} ({d['relative']:.2g} x its nominal {d['nominal']:g} {d['unit']})"
                for d in self.deviating[:4]
            )
            more = f" and {len(self.deviating) - 4} more" if len(self.deviating) > 4 else ""
            parts.append(
                f"the re-simulation deviates from the plan in {shown}{more} (tolerance {self.tolerance:g} x nominal)"
            )
        if not self.mesh_ok:
            parts.append(f"the mesh error estimate {self.mesh_error:.3g} exceeds {self.mesh_limit:g}")
        return (
            "inaccurate: " + "; ".join(parts) + "; the mesh is too coarse for this answer: try --refine "
            "(refine=True) or more intervals (--intervals N), or a looser --tolerance"
        )

    def to_dict(self) -> dict:
        return {
            "passed": self.passed,
            "tolerance": self.tolerance,
            "mesh_error": self.mesh_error,
            "mesh_error_limit": self.mesh_limit,
            "resimulated": self.resimulated,
            "resimulation_failure": self.resimulation_failure,
            "deviations": [
                {k: (v if not isinstance(v, float) or math.isfinite(v) else None) for k, v in d.items()}
                for d in self.deviations
            ],
        }


def assess(solution, tolerance: float = RESIMULATION_TOLERANCE) -> Accuracy:
    """The accuracy of ``solution`` (a ManeuverSolution, re-simulated or not) at ``tolerance``."""
    errors = [float(p.interval_errors.max()) for p in solution.phases if p.interval_errors is not None]
    resim = solution.resimulation
    deviations = []
    if resim is not None:
        scales = solution.phases[0].state_scale
        for var, scale in zip(solution.model.states, scales, strict=True):
            deviations.append({"name": var.name, "value": resim.max_error[var.name], "unit": var.unit,
                               "nominal": float(scale), "relative": resim.relative_error[var.name]})  # fmt: skip
    return Accuracy(
        tolerance=tolerance,
        mesh_error=max(errors) if errors else None,
        deviations=deviations,
        resimulation_failure=None if resim is None else resim.failure,
        resimulated=resim is not None,
    )
