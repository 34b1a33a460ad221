"""Figures of a maneuver solution (see :mod:`ocp.core.figures`); each ``*_figure`` function returns
the figure, each ``plot_*`` function writes it.

* :func:`plot_maneuver`: states and controls against time; the interpolated solution as lines, the
  nodes as dots, the re-simulation (if any) dashed, phase boundaries as vertical lines. A model in
  the quaternion layout is shown with Euler angles, V, alpha and beta (:mod:`.plot_series`).
* :func:`plot_flight_path`: the 3-D flight path (equal scales, altitude up) with its ground track
  (models with ``north``, ``east`` and ``h``), or the altitude profile over range (``range``, ``h``).
* :func:`plot_path_constraints`: every path-constrained quantity with its bounds.

Values are shown in the display unit system in force (:mod:`ocp.core.display`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

from ocp.core.errors import InputError
from ocp.core.figures import (
    axis_label,
    display,
    draw_flat,
    figure_legend,
    finish_figure,
    label_columns,
    panel_grid,
    plt,
    save_figure,
    variable_nominal,
)
from ocp.maneuvers import plot_series as ps


def maneuver_figure(solution, names: list[str] | None = None):
    """The figure of :func:`plot_maneuver` (returned, not written)."""
    model = solution.model
    names = list(names or ps.default_names(model))
    allowed = ps.allowed_names(model)
    for n in names:
        if n not in allowed:
            raise InputError(f"cannot plot unknown series '{n}'; allowed: {', '.join(allowed)}")
    dense, nodes = [], []
    for ph in solution.phases:
        t, x, u = ph.sample()
        states = dict(zip(model.state_names, x, strict=True))
        controls = dict(zip(model.control_names, u, strict=True))
        dense.append((t, ps.series(model, names, states, controls, lambda n, ph=ph, t=t: _output(ph, n, t))))
        nodes.append((ph.time, ps.series(model, names, ph.states, ph.controls, ph.outputs)))
    _continue_angles(dense, nodes)
    resim = solution.resimulation
    resimulated = {}
    if resim is not None:
        resimulated = ps.series(model, names, resim.states)
        line_t = np.concatenate([t for t, _ in dense])
        for n in ps.WRAPPED:
            if n in resimulated and n not in model.state_names:
                line = np.concatenate([d[n] for _, d in dense])
                resimulated[n] = ps.align_angle(resimulated[n], np.interp(resim.time, line_t, line))
    fig, axes = panel_grid(len(names))
    for ax, name in zip(axes.flat, names, strict=False):
        unit = ps.unit_of(model, solution.units, name)
        drawn = []
        for k, ((t, line), (tn, node)) in enumerate(zip(dense, nodes, strict=True)):
            ax.plot(t, display(line[name], unit, name)[0], lw=1.4, color="C0")
            ax.plot(tn, display(node[name], unit, name)[0], ".", ms=3, color="C0")
            drawn += [line[name], node[name]]
            if k > 0:
                ax.axvline(solution.phases[k].t0, color="0.6", lw=0.8, ls=":")
        if name in resimulated:
            ax.plot(resim.time, display(resimulated[name], unit, name)[0], "--", lw=1.0, color="C3")
            drawn.append(resimulated[name])
        draw_flat(ax, drawn, unit, name, variable_nominal(model, name))
        if name in model.control_names:
            _control_limits(ax, solution, name, unit)
        ax.set_ylabel(axis_label(name, display(np.array([0.0]), unit, name)[1]))
        ax.grid(alpha=0.3)
    _name_phases(solution, axes)
    label_columns(axes, "time [s]")
    handles = [Line2D([], [], color="C0", lw=1.4, marker=".", ms=5, label="solution (dots: nodes)")]
    if resimulated:
        handles.append(Line2D([], [], color="C3", lw=1.0, ls="--", label="re-simulation"))
    if len(solution.phases) > 1:
        handles.append(Line2D([], [], color="0.6", lw=0.8, ls=":", label="phase boundary"))
    if any(n in model.control_names for n in names):
        handles.append(Line2D([], [], color="0.45", lw=0.9, ls="--", label="control travel"))
    bottom = figure_legend(fig, handles)
    finish_figure(fig, f"{model.label}: optimal maneuver ({solution.status})", bottom=bottom)
    return fig


def plot_maneuver(solution, path: str | Path, names: list[str] | None = None) -> Path:
    """States and controls (or the given names: states, controls, outputs) against time, into
    ``path``."""
    return save_figure(maneuver_figure(solution, names), path)


def _control_limits(ax, solution, name: str, unit: str) -> None:
    """A control's travel (the model's limits and the phases' bounds, the tighter) as dashed lines,
    and its rate limit written on the panel."""
    var = solution.model.controls[name]
    bottom, top = ax.get_ylim()
    for k, ph in enumerate(solution.phases):
        lo, hi = var.lower, var.upper
        bound = getattr(solution, "phase_bounds", {}).get(ph.name, {}).get(name)
        if bound is not None:
            lo, hi = max(lo, bound[0]), min(hi, bound[1])
        for value in (lo, hi):
            if math.isfinite(value):
                shown = float(display(np.array([value]), unit, name)[0][0])
                ax.hlines(shown, ph.t0, ph.tf, colors="0.45", linestyles="--", lw=0.9)
                bottom, top = min(bottom, shown), max(top, shown)
        rates = getattr(solution, "rate_limits", {}).get(ph.name, {}).get(name)
        if rates and k == 0:
            magnitude = max(abs(r) for r in rates if math.isfinite(r))
            rate, rate_unit = display(np.array([magnitude]), unit if unit != "-" else "-", name)
            per_s = f"{rate[0]:.3g} {rate_unit}/s" if rate_unit not in ("-", "") else f"{rate[0]:.3g}/s"
            ax.set_title(f"rate limit {per_s}", fontsize=7, loc="right", color="0.35")
    span = top - bottom or 1.0
    ax.set_ylim(bottom - 0.05 * span, top + 0.05 * span)


def _output(ph, name: str, t):
    return ph.interpolate(name, t) if name in ph.model.output_names else None


def _continue_angles(dense, nodes) -> None:
    """Bank and heading computed from a quaternion continue from one phase to the next, and the
    node values lie on the lines."""
    previous = {}
    for (t, line), (tn, node) in zip(dense, nodes, strict=True):
        for n in ps.WRAPPED:
            if n not in line or n not in ps.DERIVED:
                continue
            if n in previous:
                line[n] = line[n] + 2 * np.pi * np.round((previous[n] - line[n][0]) / (2 * np.pi))
            previous[n] = line[n][-1]
            if n in node:
                node[n] = ps.align_angle(node[n], np.interp(tn, t, line[n]))


def _name_phases(solution, axes) -> None:
    """Phase names above the top row when there is more than one phase."""
    if len(solution.phases) < 2:
        return
    for ax in axes[0]:
        if not ax.get_visible():
            continue
        for ph in solution.phases:
            ax.text(0.5 * (ph.t0 + ph.tf), 1.01, ph.name, transform=ax.get_xaxis_transform(), ha="center",
                    va="bottom", fontsize=7, color="0.35", clip_on=False)  # fmt: skip


def flight_path_figure(solution):
    """The figure of :func:`plot_flight_path` (returned, not written)."""
    names = set(solution.model.state_names)
    if {"north", "east", "h"} <= names:
        fig = plt.figure(figsize=(12.5, 5.4))
        ax3 = fig.add_subplot(1, 2, 1, projection="3d")
        ax2 = fig.add_subplot(1, 2, 2)
        paths = []
        for ph in solution.phases:
            t, _, _ = ph.sample()
            paths.append([display(ph.interpolate(v, t), "m", v) for v in ("east", "north", "h")])
        unit = paths[0][0][1]
        east, north, h = (np.concatenate([p[i][0] for p in paths]) for i in range(3))
        limits = equal_limits((east, north, h))
        floor = limits[2][0]
        for k, (ph, ((e, _), (n, _), (z, _))) in enumerate(zip(solution.phases, paths, strict=True)):
            ax3.plot(e, n, z, lw=1.6, color=f"C{k}", label=ph.name)
            ax3.plot(e, n, np.full_like(z, floor), lw=0.8, color="0.6")
            ax2.plot(e, n, lw=1.6, color=f"C{k}", label=ph.name)
        for ax, z in ((ax3, [h[0], h[-1]]), (ax2, None)):
            args = (east[[0, -1]], north[[0, -1]]) + ((z,) if z is not None else ())
            ax.plot(*(a[:1] for a in args), "o", color="k", ms=5, label="start")
            ax.plot(*(a[1:] for a in args), "s", color="k", ms=5, mfc="none", label="end")
        ax3.set_xlim(*limits[0])
        ax3.set_ylim(*limits[1])
        ax3.set_zlim(*limits[2])
        for axis in (ax3.xaxis, ax3.yaxis, ax3.zaxis):
            axis.set_major_locator(MaxNLocator(nbins=5))
        ax3.set_box_aspect(tuple(hi - lo for lo, hi in limits), zoom=0.9)
        ax3.set_xlabel(f"east [{unit}]")
        ax3.set_ylabel(f"north [{unit}]")
        ax3.set_zlabel(f"h [{unit}]")
        ax3.set_title("3-D path (equal scales, altitude up; grey: ground track)", fontsize=9)
        ax2.set_xlabel(f"east [{unit}]")
        ax2.set_ylabel(f"north [{unit}]")
        ax2.set_title("ground track", fontsize=10)
        ax2.set_aspect("equal", adjustable="datalim")
        ax2.grid(alpha=0.3)
        ax2.legend(fontsize=7)
        finish_figure(fig, f"{solution.model.label}: flight path")
    elif {"range", "h"} <= names:
        fig, ax = plt.subplots(figsize=(8, 4.2))
        for k, ph in enumerate(solution.phases):
            t, _, _ = ph.sample()
            x, x_unit = _distance(ph.interpolate("range", t), "range")
            z, z_unit = _distance(ph.interpolate("h", t), "h")
            ax.plot(x, z, lw=1.5, color=f"C{k}", label=ph.name)
        ax.set_xlabel(f"range [{x_unit}]")
        ax.set_ylabel(f"h [{z_unit}]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        finish_figure(fig, f"{solution.model.label}: flight path")
    else:
        raise InputError(
            f"model '{solution.model.name}' has no north/east/h or range/h states to draw a path"
        )
    return fig


def plot_flight_path(solution, path: str | Path) -> Path:
    """3-D flight path and ground track (north/east/h) or altitude over range (range/h), into
    ``path``."""
    return save_figure(flight_path_figure(solution), path)


def equal_limits(coordinates, margin: float = 0.05) -> list[tuple[float, float]]:
    """Axis limits of the same width for every array of ``coordinates`` (one unit for all): the
    widest range plus ``margin`` on each side, centred on each array, so that a cubic box draws
    every axis at the same scale."""
    spans = [float(np.ptp(c)) if np.size(c) else 0.0 for c in coordinates]
    half = 0.5 * max(max(spans), 1.0) * (1 + 2 * margin)
    middles = [0.5 * (float(np.max(c)) + float(np.min(c))) if np.size(c) else 0.0 for c in coordinates]
    return [(m - half, m + half) for m in middles]


def _distance(values, name: str) -> tuple[np.ndarray, str]:
    """A distance in the display unit, in km when that unit is m and the values are long."""
    shown, unit = display(values, "m", name)
    if unit == "m" and np.max(np.abs(shown)) >= 5000:
        return shown / 1000.0, "km"
    return shown, unit


def path_constraints_figure(solution):
    """The figure of :func:`plot_path_constraints` (returned, not written)."""
    series = solution.constraint_series
    if not series:
        raise InputError("the maneuver has no path constraints to plot")
    labels = list(dict.fromkeys(s["name"] for s in series))
    fig, axes = panel_grid(len(labels))
    units = solution.units
    for ax, label in zip(axes.flat, labels, strict=False):
        unit = units.get(label, "-")
        drawn = []
        for s in (s for s in series if s["name"] == label):
            ax.plot(s["time"], display(s["value"], unit, label)[0], lw=1.4, color="C0")
            drawn.append(s["value"])
            for bound in (s["lower"], s["upper"]):
                if math.isfinite(bound):
                    b = display(np.array([bound]), unit, label)[0][0]
                    ax.hlines(b, s["time"][0], s["time"][-1], colors="C3", linestyles="--", lw=1.0)
        draw_flat(ax, drawn, unit, label, variable_nominal(solution.model, label))
        ax.set_ylabel(axis_label(label, display(np.array([0.0]), unit, label)[1]))
        ax.grid(alpha=0.3)
    label_columns(axes, "time [s]")
    handles = [Line2D([], [], color="C0", lw=1.4, label="value"),
               Line2D([], [], color="C3", lw=1.0, ls="--", label="bound")]  # fmt: skip
    bottom = figure_legend(fig, handles)
    finish_figure(fig, f"{solution.model.label}: path constraints", bottom=bottom)
    return fig


def plot_path_constraints(solution, path: str | Path) -> Path:
    """Every path-constrained quantity against time, with its bounds dashed, into ``path``."""
    return save_figure(path_constraints_figure(solution), path)
