"""Is a solved maneuver flyable? Control rates checked on a dense grid, and a chattering measure.

The NLP bounds each rate-limited control's derivative through the Bernstein coefficients of its
polynomial on every interval, which bounds it on the whole interval; :func:`rate_check` verifies
this after the solve on a dense grid (the interpolating polynomials themselves, not the nodes).

:func:`chattering` compares each control's total variation with that of its smoothed version (a
centred moving average over two control-node spacings, the period of a node-to-node zig-zag,
which it removes): a control that zig-zags from node to node loses most of its variation to that
average and has a ratio of several; a smooth control, even one that swings quickly over a few
intervals as in a roll reversal, keeps it and has a ratio near 1. A control whose total variation
is below :data:`CHATTER_FLOOR` of its nominal magnitude is never called chattering: it hardly
moves. The largest node-to-node jump is given beside it, in the control's unit.
"""

from __future__ import annotations

import math

import numpy as np

DENSE_POINTS = 40  # samples per interval for the checks
RATE_TOLERANCE = 1e-6  # a rate within (1 + this) x its limit holds
CHATTER_RATIO = 2.0  # total variation above this multiple of the smoothed one: chattering
#: a control whose whole total variation is below this fraction of its nominal magnitude moves too
#: little to chatter, whatever its ratio (an interior-point solver's 1e-5 ripple on a lever held at
#: its stop)
CHATTER_FLOOR = 1e-2


def control_rates(phase, points_per_interval: int = DENSE_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """``(t, rates)``: times (s) and the derivatives of every control's interpolating polynomial
    there (controls x times, SI units per second), sampled within each interval."""
    tr = phase.transcription
    times, columns = [], []
    local = np.linspace(0.0, 1.0, points_per_interval + 1)
    from ocp.maneuvers.collocation import lagrange_derivative

    for k in range(tr.intervals):
        nodes, cols = tr.control_polynomial(k)
        h = tr.fractions[k] * phase.duration
        D = lagrange_derivative(nodes, local) / h
        columns.append(phase.U[:, cols] @ D.T)
        times.append(phase.t0 + phase.duration * (tr.starts[k] + tr.fractions[k] * local))
    return np.concatenate(times), np.concatenate(columns, axis=1)


def rate_check(solution, points_per_interval: int = DENSE_POINTS) -> list[dict]:
    """Per phase and rate-limited control: the limits, the extreme rates on the dense grid, and
    ``worst_violation`` (how far the worst rate lies beyond its limit, as a fraction of the limit;
    0 when it holds)."""
    out = []
    for phase in solution.phases:
        limits = solution.rate_limits.get(phase.name, {})
        if not limits:
            continue
        _, rates = control_rates(phase, points_per_interval)
        for name, (lo, hi) in limits.items():
            r = rates[phase.model.controls.index(name)]
            worst = 0.0
            if math.isfinite(hi) and hi != 0:
                worst = max(worst, (float(np.max(r)) - hi) / abs(hi))
            if math.isfinite(lo) and lo != 0:
                worst = max(worst, (lo - float(np.min(r))) / abs(lo))
            out.append(
                {
                    "phase": phase.name,
                    "control": name,
                    "lower": lo,
                    "upper": hi,
                    "min_rate": float(np.min(r)),
                    "max_rate": float(np.max(r)),
                    "worst_violation": max(worst, 0.0),
                    "holds": worst <= RATE_TOLERANCE,
                    "points": int(r.size),
                }
            )
    return out


def _total_variation(values: np.ndarray) -> float:
    return float(np.sum(np.abs(np.diff(values)))) if values.size > 1 else 0.0


def _smoothed(values: np.ndarray, window: int) -> np.ndarray:
    if window < 2 or values.size < 3:
        return values
    pad = window // 2
    padded = np.concatenate([np.full(pad, values[0]), values, np.full(pad, values[-1])])
    kernel = np.ones(2 * pad + 1) / (2 * pad + 1)
    return np.convolve(padded, kernel, mode="valid")


def _node_window(transcription, points_per_interval: int) -> int:
    """Samples in two control-node spacings (odd, so that the average is centred)."""
    nodes_per_interval = float(np.mean(transcription.degrees)) if transcription.name == "lgr" else 1.0
    return 2 * max(1, round(points_per_interval / nodes_per_interval)) + 1


def chattering(solution, points_per_interval: int = 10) -> dict[str, dict]:
    """Per control over the whole maneuver: ``total_variation``, that of the smoothed control,
    their ``ratio`` (1 for a smooth control), ``chattering`` (ratio above :data:`CHATTER_RATIO`
    and a total variation above :data:`CHATTER_FLOOR` of the control's nominal magnitude) and
    ``largest_jump`` (between neighbouring control nodes, SI)."""
    out = {}
    samples = [p.sample(points_per_interval) for p in solution.phases]
    model = solution.model
    for i, name in enumerate(model.control_names):
        tv = tv_smooth = 0.0
        jump = 0.0
        for phase, (_, _, u) in zip(solution.phases, samples, strict=True):
            values = u[i]
            window = _node_window(phase.transcription, points_per_interval)
            tv += _total_variation(values)
            tv_smooth += _total_variation(_smoothed(values, window))
            if phase.U.shape[1] > 1:
                jump = max(jump, float(np.max(np.abs(np.diff(phase.U[i])))))
        scale = abs(model.controls[name].nominal) or 1.0
        ratio = tv / tv_smooth if tv_smooth > 1e-12 * scale else (1.0 if tv <= 1e-12 * scale else math.inf)
        out[name] = {
            "total_variation": tv,
            "smoothed_total_variation": tv_smooth,
            "ratio": ratio,
            "chattering": ratio > CHATTER_RATIO and tv > CHATTER_FLOOR * scale,
            "largest_jump": jump,
        }
    return out


def smoothness_report(solution) -> list[str]:
    """Text lines for the solution report: the dense-grid rate check and the chattering measure."""
    from ocp.core.display import difference_to_display

    lines = []
    checks = rate_check(solution)
    if checks:
        worst = max(checks, key=lambda c: c["worst_violation"])
        verdict = "hold" if all(c["holds"] for c in checks) else "VIOLATED"
        lines.append(
            f"rate limits on a dense grid ({DENSE_POINTS} points per interval): {verdict}; worst "
            f"{worst['control']} in {worst['phase']}, {worst['worst_violation']:.2g} of its limit beyond it"
        )
    measure = chattering(solution)
    parts = []
    for name, c in measure.items():
        unit = solution.model.controls[name].unit
        jump, shown = difference_to_display(c["largest_jump"], unit, name)
        flag = " CHATTERING" if c["chattering"] else ""
        parts.append(f"{name} {c['ratio']:.3g} (largest jump {jump:.3g} {shown}){flag}")
    if parts:
        lines.append("control smoothness (total variation / smoothed; 1 is smooth): " + ", ".join(parts))
    return lines
