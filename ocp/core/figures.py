"""Matplotlib figures written to files (the Agg backend; never shown interactively).

Every figure of the workbench is built by a function that returns it (so that it can be checked
before it is written) and written by :func:`save_figure`. The pieces shared by all of them live here:

* :func:`display`: SI values in the display unit system in force (:mod:`ocp.core.display`);
* :func:`panel_grid`, :func:`label_columns`, :func:`finish_figure`: a grid of panels whose every
  column keeps its x tick labels and whose title never covers the top row;
* :func:`draw_flat`: a panel whose signal is constant to round-off is drawn flat, with its value
  written on it, instead of magnifying the round-off;
* :func:`time_series_figure` / :func:`plot_time_series`: the panels of a simulation result.
"""

from __future__ import annotations

import contextlib
import math
import warnings
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from ocp.core.display import to_display
from ocp.core.errors import InputError, shorten
from ocp.core.files import atomic_path

#: a signal whose peak-to-peak range is at most this fraction of its scale (the larger of its
#: magnitude and its variable's nominal value) is constant to round-off
FLAT_RELATIVE = 1e-8

#: typical magnitudes (SI) of quantities of a unit, used as the nominal scale of a series whose
#: variable declares none (the series of a simulation result); a unit not listed uses 1
TYPICAL_SCALE = {
    "m": 100.0,
    "m/s": 10.0,
    "m/s^2": 1.0,
    "rad": 0.1,
    "rad/s": 0.1,
    "N": 1000.0,
    "Pa": 1000.0,
    "-": 1.0,
}

TITLE_SIZE = 12  # points
CONSTANT_GID = "constant-value"  # the gid of the text that states a flat panel's value


def display(values: np.ndarray, unit: str, name: str | None = None) -> tuple[np.ndarray, str]:
    """``values`` (SI) in the display unit of the current unit system (:mod:`ocp.core.display`:
    angles in degrees, and ft, kt, ... in the imperial and aviation systems), and that unit."""
    shown, label = to_display(np.asarray(values, dtype=float), unit, name)
    return np.asarray(shown), label


def display_span(span: float, unit: str, name: str | None = None) -> float:
    """The width ``span`` (SI) in the display unit (a difference, so offsets of units cancel)."""
    ends = display(np.array([0.0, float(span)]), unit, name)[0]
    return abs(float(ends[1] - ends[0]))


def axis_label(name: str, unit: str) -> str:
    """``"V [kt]"``; a dimensionless quantity (unit ``-`` or empty) has no brackets."""
    return name if unit in ("", "-") else f"{name} [{unit}]"


def image_format(path: str | Path) -> str:
    """The image format of a plot file from its suffix (PNG without one); InputError for a suffix
    matplotlib cannot write."""
    from matplotlib.backend_bases import FigureCanvasBase

    path = Path(path)
    formats = FigureCanvasBase.get_supported_filetypes()
    suffix = path.suffix.lower().lstrip(".")
    if suffix and suffix not in formats:
        raise InputError(
            f"cannot write plot '{shorten(str(path))}': unknown image format '.{shorten(suffix, 20)}'; "
            f"allowed: {', '.join('.' + f for f in sorted(formats))}"
        )
    return suffix or "png"


def save_figure(fig, path: str | Path) -> Path:
    """Write ``fig`` to ``path`` (format from the suffix, PNG without one) atomically: a failure
    leaves no file behind. The figure is closed."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        kind = image_format(path)
        with atomic_path(path, "plot") as temporary:
            fig.savefig(temporary, dpi=110, format=kind)
    except OSError as exc:
        raise InputError(f"cannot write plot '{shorten(str(path))}': {exc.strerror or exc}") from None
    finally:
        plt.close(fig)
    return path


# --- flat signals ------------------------------------------------------------------------------------
def nominal_scale(unit: str, nominal: float | None = None) -> float:
    """The nominal magnitude (SI) of a variable: ``nominal`` when given, else the typical
    magnitude of its unit (:data:`TYPICAL_SCALE`)."""
    if nominal is not None and math.isfinite(nominal) and nominal > 0:
        return float(nominal)
    return TYPICAL_SCALE.get(unit, 1.0)


def variable_nominal(model, name: str) -> float | None:
    """The nominal magnitude (SI) ``model`` declares for its state, control or output ``name``
    (None without a model or such a variable)."""
    for kind in ("states", "controls", "outputs"):
        schema = getattr(model, kind, None) if model is not None else None
        if schema is not None and name in getattr(schema, "names", ()):
            return float(schema[name].nominal)
    return None


def constant_value(values, unit: str = "-", nominal: float | None = None) -> float | None:
    """The value of a series (SI) that is constant to round-off, else None. Constant means a
    peak-to-peak range of at most :data:`FLAT_RELATIVE` times the larger of the series' magnitude and
    its nominal scale; a value that small against the nominal scale is zero."""
    v = np.asarray(values, dtype=float).ravel()
    v = v[np.isfinite(v)]
    if v.size == 0:
        return None
    nominal = nominal_scale(unit, nominal)
    scale = max(float(np.max(np.abs(v))), nominal)
    if float(np.ptp(v)) > FLAT_RELATIVE * scale:
        return None
    value = float(np.median(v))
    return 0.0 if abs(value) <= FLAT_RELATIVE * nominal else value


def format_constant(value: float) -> str:
    """A constant's value for a panel: ``"45.000"``, ``"0"``, ``"1.2346e-05"``."""
    if value == 0.0:
        return "0"
    if 1e-2 <= abs(value) < 1e6:
        return f"{value:.3f}"
    return f"{value:.5g}"


def draw_flat(
    ax,
    series: Sequence,
    unit: str,
    name: str | None = None,
    nominal: float | None = None,
    min_span: float | None = None,
) -> float | None:
    """After a panel's lines are drawn from ``series`` (SI arrays of one quantity): if they are
    together constant to round-off (:func:`constant_value`), fix the vertical range around the
    value and write ``"constant 45.000 m/s"`` on the panel; else keep a range at least ``min_span``
    (SI) wide. Never an offset on the axis. Returns the constant (SI) or None."""
    arrays = [np.asarray(s, dtype=float).ravel() for s in series if np.size(s)]
    joined = np.concatenate(arrays) if arrays else np.array([])
    value = constant_value(joined, unit, nominal)
    shown_unit = display(np.array([0.0]), unit, name)[1]
    if value is not None:
        shown = float(display(np.array([value]), unit, name)[0][0])
        half = 0.05 * max(abs(shown), display_span(nominal_scale(unit, nominal), unit, name))
        if min_span:
            half = max(half, 0.5 * display_span(min_span, unit, name))
        ax.set_ylim(shown - half, shown + half)
        text = f"constant {format_constant(shown)}" + ("" if shown_unit in ("", "-") else f" {shown_unit}")
        ax.text(0.03, 0.93, text, transform=ax.transAxes, ha="left", va="top", fontsize=8, gid=CONSTANT_GID,
                bbox={"boxstyle": "round,pad=0.25", "fc": "white", "ec": "0.7", "alpha": 0.9})  # fmt: skip
    elif min_span and joined.size:
        shown = display(joined[np.isfinite(joined)], unit, name)[0]
        half = 0.5 * display_span(min_span, unit, name)
        if shown.size and np.ptp(shown) < 2 * half:
            middle = 0.5 * (float(np.max(shown)) + float(np.min(shown)))
            ax.set_ylim(middle - half, middle + half)
    with contextlib.suppress(AttributeError):  # not a scalar axis
        ax.ticklabel_format(axis="y", useOffset=False)
    return value


# --- panel grids -------------------------------------------------------------------------------------
def panel_grid(count: int, columns: int = 3, width: float = 4.2, height: float = 2.5, sharex: bool = True):
    """``(fig, axes)``: ``count`` panels in rows of at most ``columns`` (``width`` x ``height`` in
    each, plus room for a title and a legend); panels past ``count`` are hidden. ``axes`` is 2-D."""
    cols = max(1, min(columns, count))
    rows = max(1, math.ceil(count / cols))
    size = (width * cols, height * rows + 0.7)
    fig, axes = plt.subplots(rows, cols, figsize=size, sharex=sharex, squeeze=False)
    for ax in list(axes.flat)[count:]:
        ax.set_visible(False)
    return fig, axes


def label_columns(axes, xlabel: str) -> None:
    """The lowest visible panel of each column carries the x tick labels and ``xlabel`` (also
    when the last row is incomplete)."""
    for col in range(axes.shape[1]):
        shown = [axes[r][col] for r in range(axes.shape[0]) if axes[r][col].get_visible()]
        if shown:
            shown[-1].set_xlabel(xlabel)
            shown[-1].xaxis.set_tick_params(which="both", labelbottom=True)


def figure_legend(fig, handles, columns: int | None = None) -> float:
    """A legend of ``handles`` centred under the panels; returns the fraction of the figure height
    it takes (pass it as ``bottom`` to :func:`finish_figure`). No handles: no legend, 0."""
    if not handles:
        return 0.0
    legend = fig.legend(handles=handles, loc="lower center", ncol=columns or min(len(handles), 5),
                        fontsize=8, frameon=False, bbox_to_anchor=(0.5, 0.0))  # fmt: skip
    legend.set_in_layout(False)
    height = legend.get_window_extent(fig.canvas.get_renderer()).height
    return (height + 4) / fig.bbox.height


def finish_figure(fig, title: str | None = None, bottom: float = 0.0) -> None:
    """Add the title and lay the panels out below it (above ``bottom``, a fraction of the figure
    height kept free, e.g. for a figure legend), so that the title never covers the top row."""
    top = 1.0
    if title:
        text = fig.suptitle(title, fontsize=TITLE_SIZE, y=0.995, va="top")
        text.set_in_layout(False)  # its room is reserved here, exactly
        height = text.get_window_extent(fig.canvas.get_renderer()).height
        top = 1.0 - (height + 0.012 * fig.bbox.height) / fig.bbox.height - 0.005
    _tight_layout_in(fig, bottom, top)


def _tight_layout_in(fig, bottom: float, top: float) -> None:
    """``fig.tight_layout(rect=(0, bottom, 1, top))`` in one pass instead of matplotlib's two (the
    second measures every label again, a third of a second on a figure of 18 panels): the layout of
    the whole figure, then its margins moved in by the bands, the gaps between the panels kept the
    same in inches. A figure whose panels are not on one grid of the figure's own parameters, or
    whose first pass warns (no room), takes matplotlib's own path from where it started."""
    rect = (0.0, bottom, 1.0, top)
    specs = [ax.get_subplotspec() for ax in fig.axes]
    grids = {spec.get_topmost_subplotspec().get_gridspec() for spec in specs if spec is not None}
    if None in specs or len(grids) != 1 or next(iter(grids)).locally_modified_subplot_params():
        fig.tight_layout(rect=rect)
        return
    before = {k: getattr(fig.subplotpars, k) for k in ("left", "right", "bottom", "top", "wspace", "hspace")}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fig.tight_layout()
    rows = next(iter(grids)).nrows
    sp = fig.subplotpars
    height = (sp.top - sp.bottom) / (rows + (rows - 1) * sp.hspace)  # of one panel, figure fraction
    gap = sp.hspace * height
    new_top, new_bottom = top - (1.0 - sp.top), bottom + sp.bottom
    new_height = (new_top - new_bottom - (rows - 1) * gap) / rows
    if caught or new_height <= 0:  # no room: matplotlib lays it out (and says so) its own way
        fig.subplots_adjust(**before)
        fig.tight_layout(rect=rect)
        return
    if bottom != 0.0 or top != 1.0:
        fig.subplots_adjust(
            bottom=new_bottom, top=new_top, hspace=gap / new_height if rows > 1 else sp.hspace
        )


# --- time series of a simulation ---------------------------------------------------------------------
def time_series_figure(
    result,
    names: list[str] | None = None,
    min_span: dict | None = None,
    title: str | None = None,
    nominal: dict | None = None,
):
    """The figure of :func:`plot_time_series` (returned, not written)."""
    series = {**result.states, **result.controls, **result.outputs}
    if not names:
        varying = [n for n, v in result.controls.items() if len(v) and np.ptp(np.asarray(v, dtype=float)) > 0]
        names = list(result.states) + varying
    for n in names:
        if n not in series:
            raise InputError(f"cannot plot unknown series '{n}'; allowed: {', '.join(series)}")
    fig, axes = panel_grid(len(names))
    for ax, name in zip(axes.flat, names, strict=False):
        unit = result.units.get(name, "-")
        values, shown = display(series[name], unit, name)
        if name in result.controls and name not in result.states:
            ax.plot(result.time[: len(values)], values, lw=1.4, color="tab:orange", drawstyle="steps-post")
            ax.set_title("input", fontsize=8, loc="right", color="tab:orange")
        else:
            ax.plot(result.time[: len(values)], values, lw=1.4)
        draw_flat(ax, [series[name]], unit, name, (nominal or {}).get(name), (min_span or {}).get(name))
        ax.set_ylabel(axis_label(name, shown))
        ax.grid(alpha=0.3)
    label_columns(axes, "time [s]")
    finish_figure(fig, title or f"{result.model}: simulation")
    return fig


def plot_time_series(
    result,
    path: str | Path,
    names: list[str] | None = None,
    min_span: dict | None = None,
    title: str | None = None,
    nominal: dict | None = None,
) -> Path:
    """One panel per named series of a simulation or trajectory result, into ``path``: by default
    the states, then the controls that change during the run (the inputs, drawn as held steps in
    another colour).

    A series constant to round-off (a verified trim) is drawn flat with its value written on the
    panel; ``nominal`` ({name: SI value}) gives the scale that decides it (default: a typical
    magnitude of the series' unit). ``min_span`` ({name: SI value}) keeps a panel's vertical range
    at least that wide, so that a small drift is not magnified either."""
    return save_figure(time_series_figure(result, names, min_span, title, nominal), path)
