"""Matplotlib figures written to files (the Agg backend; never shown interactively)."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from ocp.core.display import to_display
from ocp.core.errors import InputError, shorten
from ocp.core.files import atomic_path



def display(values: np.ndarray, unit: str, name: str | None = None) -> tuple[np.ndarray, str]:
    """``values`` (SI) in the display unit of the current unit system (:mod:`ocp.core.display`:
    angles in degrees, and ft, kt, ... in the imperial and aviation systems), and that unit."""
    shown, label = to_display(np.asarray(values, dtype=float), unit, name)
    return np.asarray(shown), label


def save_figure(fig, path: str | Path) -> Path:
    """Write ``fig`` to ``path`` (format from the suffix, PNG without one) atomically: a failure
    leaves no file behind. The figure is closed."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        formats = fig.canvas.get_supported_filetypes()
        suffix = path.suffix.lower().lstrip(".")
        if suffix and suffix not in formats:
            raise InputError(
                f"cannot write plot '{shorten(str(path))}': unknown image format '.{shorten(suffix, 20)}'; "
                f"allowed: {', '.join('.' + f for f in sorted(formats))}"
            )
        with atomic_path(path, "plot") as temporary:
            fig.savefig(temporary, dpi=110, format=suffix or "png")
    except OSError as exc:
        raise InputError(f"cannot write plot '{shorten(str(path))}': {exc.strerror or exc}") from None
    finally:
        plt.close(fig)
    return path


def plot_time_series(
    result,
    path: str | Path,
    names: list[str] | None = None,
    min_span: dict | None = None,
    title: str | None = None,
) -> Path:
    """One panel per named series of a simulation or trajectory result: by default the states, then
    the controls that change during the run (the inputs, drawn as held steps in another colour).

    ``min_span`` ({name: SI value}) keeps a panel's vertical range at least that wide, so that a
    series that stays constant (a verified trim) is drawn flat instead of magnifying round-off."""
    series = {**result.states, **result.controls, **result.outputs}
    if not names:
        varying = [n for n, v in result.controls.items() if len(v) and np.ptp(np.asarray(v, dtype=float)) > 0]
        names = list(result.states) + varying
    for n in names:
        if n not in series:
            raise InputError(f"cannot plot unknown series '{n}'; allowed: {', '.join(series)}")
    cols = 3
    rows = math.ceil(len(names) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 2.4 * rows), sharex=True, squeeze=False)
    for ax, name in zip(axes.flat, names, strict=False):
        values, unit = display(series[name], result.units.get(name, "-"), name)
        if name in result.controls and name not in result.states:
            ax.plot(result.time[: len(values)], values, lw=1.4, color="tab:orange", drawstyle="steps-post")
            ax.set_title("input", fontsize=8, loc="right", color="tab:orange")
        else:
            ax.plot(result.time, values, lw=1.4)
        if min_span and name in min_span:
            ends = display(np.array([0.0, min_span[name]]), result.units.get(name, "-"), name)[0]
            half = 0.5 * abs(ends[1] - ends[0])
            middle = 0.5 * (np.max(values) + np.min(values))
            if np.max(values) - np.min(values) < 2 * half:
                ax.set_ylim(middle - half, middle + half)
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.set_ylabel(f"{name} [{unit}]")
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(names) :]:
        ax.set_visible(False)
    for col in range(cols):  # the lowest panel of each column carries the time axis
        shown = [axes[r][col] for r in range(rows) if axes[r][col].get_visible()]
        if shown:
            shown[-1].set_xlabel("time [s]")
            shown[-1].xaxis.set_tick_params(labelbottom=True)
    fig.suptitle(title or f"{result.model}: simulation")
    fig.tight_layout()
    return save_figure(fig, path)
