"""Figures of a linear model, written to files: the s-plane with the modes labelled, and the linear
and nonlinear responses to small elevator and aileron doublets from the trim, overlaid."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ocp.core.errors import InputError
from ocp.core.figures import (
    axis_label,
    display,
    draw_flat,
    finish_figure,
    plt,
    save_figure,
    variable_nominal,
)
from ocp.linear.s_plane import plot_s_plane

DOUBLET_INPUTS = ("elevator", "aileron")
RESPONSE_STATES = {
    "elevator": ("V", "alpha", "q", "theta"),
    "aileron": ("beta", "p", "r", "phi"),
}


def doublet(amplitude: float, width: float, start: float = 1.0):
    """A doublet: +amplitude for ``width`` s from ``start``, then -amplitude for ``width`` s."""

    def fn(t: float) -> float:
        if start <= t < start + width:
            return amplitude
        if start + width <= t < start + 2 * width:
            return -amplitude
        return 0.0

    return fn


def doublet_responses(
    linear,
    control: str,
    amplitude: float = 0.02,
    width: float = 1.0,
    duration: float = 10.0,
    dt: float = 0.02,
) -> dict:
    """Linear and nonlinear (ocp.simulate) responses to a doublet of ``control`` (its unit; rad for
    surfaces) from the trim: ``{"time", "linear": {state: array}, "nonlinear": {state: array}}``
    (absolute values: trim plus deviation)."""
    from ocp.simulation.integration import simulate

    model = linear._model
    if model is None:
        raise InputError("doublet responses need the model attached (use ocp.linearize)")
    if control not in linear.inputs:
        raise InputError(f"no input '{control}' in the linear model; inputs: {', '.join(linear.inputs)}")
    times = np.arange(0.0, duration + dt / 2, dt)
    shape = doublet(amplitude, width)
    reduced = linear.reduce(position=False, heading=False, model_states=True)
    lin = reduced.response(times, {control: shape})
    u0 = dict(linear.u0)
    controls = {name: value for name, value in u0.items()}
    controls[control] = lambda t, base=u0[control]: base + shape(t)
    # fixed-step RK4: the doublet's jumps sit on step boundaries (CVODES rejects the discontinuity)
    sim = simulate(model, duration, linear.x0, controls, linear.parameters, dt=dt, method="rk4")
    out_lin = {n: linear.x0[n] + lin[n] for n in reduced.states}
    out_non = {n: np.interp(times, sim.time, sim.states[n]) for n in reduced.states}
    return {
        "time": times,
        "linear": out_lin,
        "nonlinear": out_non,
        "control": control,
        "amplitude": amplitude,
    }


def doublets_figure(linear, amplitude: float = 0.02, duration: float = 10.0, width: float = 1.0):
    """The figure of :func:`plot_doublets` (returned, not written)."""
    controls = [c for c in DOUBLET_INPUTS if c in linear.inputs]
    if not controls:
        raise InputError(
            f"the linear model has no elevator or aileron input; inputs: {', '.join(linear.inputs)}"
        )
    fig, axes = plt.subplots(len(controls), 4, figsize=(15, 3.3 * len(controls)), squeeze=False)
    for row, control in zip(axes, controls, strict=True):
        res = doublet_responses(linear, control, amplitude=amplitude, width=width, duration=duration)
        for ax, name in zip(row, RESPONSE_STATES[control], strict=True):
            unit = linear.units[name]
            non, label = display(res["nonlinear"][name], unit, name)
            lin, _ = display(res["linear"][name], unit, name)
            ax.plot(res["time"], non, lw=1.6, label="nonlinear")
            ax.plot(res["time"], lin, "--", lw=1.4, label="linear")
            nominal = variable_nominal(getattr(linear, "_model", None), name)
            draw_flat(ax, [res["nonlinear"][name], res["linear"][name]], unit, name, nominal)
            ax.set_ylabel(axis_label(name, label))
            ax.set_xlabel("time [s]")
            ax.grid(alpha=0.3)
        size, size_unit = display(np.array([amplitude]), linear.units[control], control)
        row[0].set_title(
            f"{control} doublet {size[0]:.3g} {size_unit}, {width:g} s each way", loc="left", fontsize=10
        )
        row[0].legend(fontsize=8)
    finish_figure(fig, f"{linear.model}: linear and nonlinear responses to doublets from the trim")
    return fig


def plot_doublets(
    linear, path: str | Path, amplitude: float = 0.02, duration: float = 10.0, width: float = 1.0
) -> Path:
    """Elevator and aileron doublet responses, linear (dashed) over nonlinear (solid), into
    ``path``; ``amplitude`` in the control's unit (rad for surfaces), ``duration`` and ``width``
    (each half of the doublet) in s."""
    return save_figure(doublets_figure(linear, amplitude, duration, width), path)


def write_plots(linear, analysis, folder: str | Path, stem: str = "linear") -> list[str]:
    """Both figures into ``folder``; returns the file names."""
    folder = Path(folder)
    files = [str(plot_s_plane(analysis, folder / f"{stem}_s_plane.png"))]
    if any(c in linear.inputs for c in DOUBLET_INPUTS):
        files.append(str(plot_doublets(linear, folder / f"{stem}_doublets.png")))
    return files
