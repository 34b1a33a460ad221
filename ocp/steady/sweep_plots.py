"""The sweep figure: alpha and the trim controls against the first swept variable, one line per
combination of the other swept variables (its legend entry gives their values with units). With
more lines than a legend can name (an envelope of speed x altitude x climb angle), a line's colour
gives the other swept variable with the most values (on a colour bar) and its dash the rest (in
the legend).

Points that trimmed inside the model's data envelope are filled dots; points that trimmed outside
it are hollow circles; points that failed to trim (no value to draw) are red crosses along the
bottom of each panel at their grid value. Values are shown in the display unit system in force.
Each panel draws its lines as one collection and its dots as another (a 10,000-point envelope:
hundreds of lines), not an artist per line."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.cm import ScalarMappable
from matplotlib.collections import LineCollection
from matplotlib.colors import Normalize, to_rgba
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
MAX_LEGEND_LINES = 10  # more lines than this: coloured by a swept variable (_line_styles)
LINE_STYLES = ("-", "--", ":", "-.")
COLOUR_BAR_IN = 0.85  # in: the colour bar with its ticks and label, under the panels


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
    styles, handles, scale = _line_styles(list(groups), others, other_units)
    marker_size = 4 if scale is None else 2.5
    # the points line by line; a point's x, verdict and colour are the same in every panel
    order = [k for idx in groups.values() for k in idx]
    sizes = [len(idx) for idx in groups.values()]
    ends = list(itertools.pairwise(np.cumsum([0, *sizes])))
    xs = display(np.array([result.grid_values[k][x_name] for k in order]), x_unit, x_name)[0]
    trimmed = np.array([result.points[k].success for k in order])
    outside = trimmed & np.array([result.points[k].within_envelope is False for k in order])
    inside = trimmed & ~outside
    colours = np.array([to_rgba(colour) for colour, _ in styles])
    point_colours = np.repeat(colours, sizes, axis=0)
    any_outside, any_failed = bool(outside.any()), not trimmed.all()
    for ax, panel in zip(axes.flat, panels, strict=False):
        unit = first.units.get(panel, "-")
        si = np.array([_value(result.points[k], panel) for k in order], dtype=float)
        ys = display(si, unit, panel)[0]
        lines = LineCollection([np.column_stack([xs[a:b], ys[a:b]]) for a, b in ends], colors=colours,
                               linestyles=[style for _, style in styles], linewidths=1.3 if scale is None else 1.0,
                               zorder=2)  # fmt: skip
        ax.add_collection(lines)
        ax.scatter(
            xs[inside], ys[inside], s=marker_size**2, c=point_colours[inside], linewidths=0, zorder=2.1
        )
        ax.scatter(xs[outside], ys[outside], s=49, facecolors="white", edgecolors=point_colours[outside],
                   linewidths=1.5, zorder=2.2)  # fmt: skip
        if any_failed:  # no value: along the bottom of the panel at the grid value
            bottom = blended_transform_factory(ax.transData, ax.transAxes)
            ax.plot(xs[~trimmed], np.full(int((~trimmed).sum()), 0.04), transform=bottom, **FAILED)
        ax.autoscale_view()
        draw_flat(ax, [si[np.isfinite(si)]], unit, panel, variable_nominal(model, panel))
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
    bar = COLOUR_BAR_IN / fig.get_figheight() if scale is not None else 0.0
    finish_figure(fig, _title(result), bottom=legend_bottom + bar)
    if scale is not None:
        mappable, label = scale
        cax = fig.add_axes((0.3, legend_bottom + 0.55 * bar, 0.4, 0.2 * bar))
        fig.colorbar(mappable, cax=cax, orientation="horizontal", label=label)
    return fig


def _line_styles(keys: list[tuple], others: list[str], units: list[str]):
    """(colour, line style) of each line (one per key: the values of the other swept variables),
    the legend handles that name them, and the colour scale (ScalarMappable, label) or None. Up to
    MAX_LEGEND_LINES lines: a colour each, named in the legend. More: the colour gives an other
    variable (on the scale), the one with the most values among those that leave at most four
    combinations of the rest, which the dash then names (in the legend); when none does, the one
    with the most values, and the legend says how many lines share a colour."""

    def label(names, key, key_units):
        return ", ".join(grid_text(o, v, u) for o, v, u in zip(names, key, key_units, strict=True))

    if len(keys) <= MAX_LEGEND_LINES:
        handles = [Line2D([], [], color=f"C{g}", marker="o", ms=4, label=label(others, key, units) or "trim")
                   for g, key in enumerate(keys)]  # fmt: skip
        return [(f"C{g}", "-") for g in range(len(keys))], handles, None
    # the colour's variable: the one with the most values among those whose removal leaves at most
    # four combinations to dash (else among all)
    counts = [len({key[i] for key in keys}) for i in range(len(others))]
    rest_counts = [len({key[:i] + key[i + 1 :] for key in keys}) for i in range(len(others))]
    candidates = [i for i in range(len(others)) if rest_counts[i] <= len(LINE_STYLES)] or list(
        range(len(others))
    )
    c = max(candidates, key=lambda i: (counts[i], -i))
    names, rest_units = others[:c] + others[c + 1 :], units[:c] + units[c + 1 :]
    shown, shown_unit = display(np.array([key[c] for key in keys], dtype=float), units[c], others[c])
    low, high = float(np.min(shown)), float(np.max(shown))
    norm = Normalize(low, high if high > low else low + 1.0)
    cmap = colormaps["viridis"]
    rest_of = [key[:c] + key[c + 1 :] for key in keys]
    rest = list(dict.fromkeys(rest_of))  # in grid order
    dashed = 1 < len(rest) <= len(LINE_STYLES)
    styles = [(cmap(norm(value)), LINE_STYLES[rest.index(r)] if dashed else "-")
              for value, r in zip(shown, rest_of, strict=True)]  # fmt: skip
    if dashed:
        handles = [Line2D([], [], color="0.3", ls=LINE_STYLES[i], label=label(names, key, rest_units))
                   for i, key in enumerate(rest)]  # fmt: skip
    elif len(rest) > 1:
        note = f"{len(rest)} lines of each colour: one per {', '.join(names)}"
        handles = [Line2D([], [], color="0.3", label=note)]
    else:
        handles = []
    mappable = ScalarMappable(norm=norm, cmap=cmap)
    return styles, handles, (mappable, axis_label(others[c], shown_unit))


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
