"""The sweep figure: alpha and the trim controls against the first swept variable, one line per
combination of the other swept variables (its legend entry gives their values with units).

Points that trimmed inside the model's data envelope are filled dots; points that trimmed outside
it are hollow circles; points that failed to trim (no value to draw) are red crosses along the
bottom of each panel at their grid value. Values are shown in the display unit system in force."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.transforms import blended_transform_factory

from ocp.core.figures import (
    axis_label,
    display,
    draw_flat,
    figure_legend,
    finish_figure,
    label_columns,
    panel_grid,
    save_figure,
    variable_nominal,
)
from ocp.steady.condition import CONDITION_UNITS

FAILED = {"marker": "x", "color": "red", "ms": 7, "mew": 1.8, "ls": "none"}
FAILED_LABEL = "failed to trim (red x)"
OUTSIDE_LABEL = "outside the data envelope (hollow)"


def grid_unit(result, model, name: str) -> str:
    """The SI unit of a swept variable: a flight condition's, a parameter's, or a state's."""
    if name in CONDITION_UNITS:
        return CONDITION_UNITS[name]
    parameters = getattr(model, "parameters", None)
    if parameters is not None and name in getattr(parameters, "names", ()):
        return parameters[name].unit
    first = next((p for p in result.points if p.success), result.points[0])
    return first.units.get(name, "-")


def grid_text(name: str, value: float, unit: str) -> str:
    """``"altitude = 5000 ft"``: a swept value in the display unit."""
    shown, label = display(np.array([value]), unit, name)
    return f"{name} = {shown[0]:.6g}" + ("" if label in ("", "-") else f" {label}")


def sweep_figure(result, controls=None):
    """The figure of :func:`plot_sweep` (returned, not written)."""
    names = list(result.grid)
    x_name, others = names[0], names[1:]
    first = next((p for p in result.points if p.success), result.points[0])
    model = first._model
    controls = list(controls or model.default_trim_controls)
    panels = ["alpha", *controls]
    fig, axes = panel_grid(len(panels), width=4.4, height=3.0, sharex=False)
    groups: dict[tuple, list[int]] = {}
    for k, values in enumerate(result.grid_values):
        groups.setdefault(tuple(values[o] for o in others), []).append(k)
    x_unit = grid_unit(result, model, x_name)
    other_units = [grid_unit(result, model, o) for o in others]
    handles = []
    for g, key in enumerate(groups):
        label = ", ".join(grid_text(o, v, u) for o, v, u in zip(others, key, other_units, strict=True))
        handles.append(Line2D([], [], color=f"C{g}", marker="o", ms=4, label=label or "trim"))
    any_outside = any(p.success and not p.within_envelope for p in result.points)
    any_failed = any(not p.success for p in result.points)
    for ax, panel in zip(axes.flat, panels, strict=False):
        unit = first.units.get(panel, "-")
        drawn = []
        for g, idx in enumerate(groups.values()):
            points = [result.points[k] for k in idx]
            xs = display(np.array([result.grid_values[k][x_name] for k in idx]), x_unit, x_name)[0]
            si = np.array([_value(p, panel) for p in points], dtype=float)
            ys = display(si, unit, panel)[0]
            colour = f"C{g}"
            ax.plot(xs, ys, "-", lw=1.3, color=colour)
            inside = np.array([p.success and p.within_envelope is not False for p in points])
            outside = np.array([p.success and p.within_envelope is False for p in points])
            failed = np.array([not p.success for p in points])
            ax.plot(xs[inside], ys[inside], "o", ms=4, color=colour)
            ax.plot(xs[outside], ys[outside], "o", ms=7, mew=1.5, mfc="white", color=colour)
            if failed.any():  # no value: along the bottom of the panel at the grid value
                bottom = blended_transform_factory(ax.transData, ax.transAxes)
                ax.plot(xs[failed], np.full(int(failed.sum()), 0.04), transform=bottom, **FAILED)
            drawn.append(si[np.isfinite(si)])
        draw_flat(ax, drawn, unit, panel, variable_nominal(model, panel))
        ax.set_ylabel(axis_label(panel, display(np.array([0.0]), unit, panel)[1]))
        ax.grid(alpha=0.3)
    x_label = axis_label(x_name, display(np.array([0.0]), x_unit, x_name)[1])
    label_columns(axes, x_label)
    if any_outside:
        handles.append(Line2D([], [], color="0.3", marker="o", ms=7, mew=1.5, mfc="white", ls="none",
                              label=OUTSIDE_LABEL))  # fmt: skip
    if any_failed:
        handles.append(Line2D([], [], label=FAILED_LABEL, **FAILED))
    legend_bottom = figure_legend(fig, handles if len(handles) > 1 or others else [])
    finish_figure(fig, _title(result), bottom=legend_bottom)
    return fig


def plot_sweep(result, path: str | Path, controls=None) -> Path:
    """Alpha and the trim controls (or ``controls``) against the first swept variable, into
    ``path``."""
    return save_figure(sweep_figure(result, controls), path)


def _value(point, panel: str) -> float:
    if not point.success:
        return np.nan
    return point.state.get(panel, point.controls.get(panel, np.nan))


def _title(result) -> str:
    count = len(result.points)
    parts = [f"{result.succeeded} of {count} points trimmed"]
    failed = count - result.succeeded
    if failed:
        parts.append(f"{failed} failed")
    if result.points_outside_envelope:
        parts.append(f"{result.points_outside_envelope} outside the data envelope")
    if not result.complete:
        parts.append("interrupted")
    return f"{result.model}: trim sweep ({', '.join(parts)})"
