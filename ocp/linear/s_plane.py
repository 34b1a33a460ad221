"""The s-plane figure: every eigenvalue of a modal analysis (1/s), labelled with its mode's name.

Poles close to the origin compared with the fastest ones (the spiral, the phugoid, the zero roots
of heading and position) would sit on top of each other at the scale of the roll and short-period
poles; they are drawn again in a zoomed panel beside the full plane (and a second, closer one when
they still crowd), marked by a rectangle on the plane they come from. Each pole is labelled in the
closest view that holds it, with labels placed apart (:mod:`ocp.core.figure_labels`)."""

from __future__ import annotations

from pathlib import Path

from matplotlib.ticker import MaxNLocator

from ocp.core.figure_labels import place_labels
from ocp.core.figures import finish_figure, plt, save_figure

#: a pole within this fraction of the largest pole's distance from the origin is shown in a zoom
ZOOM_FRACTION = 0.1
#: a lone pole near the origin gets a zoom only closer than this fraction (else it is distinct)
LONE_FRACTION = 0.02
MAX_ZOOMS = 2
STYLES = {
    "stable": {"marker": "x", "color": "C0", "ms": 9, "mew": 2, "ls": "none"},
    "unstable": {"marker": "o", "color": "C3", "ms": 8, "mew": 1.5, "ls": "none", "mfc": "none"},
    "neutral": {"marker": "D", "color": "0.35", "ms": 7, "mew": 1.5, "ls": "none", "mfc": "none"},
}
LABEL_COLOURS = {"stable": "black", "unstable": "C3", "neutral": "0.3"}
SYMBOLS = {"stable": "x", "unstable": "o", "neutral": "\u25c7"}


def _poles(analysis) -> list[tuple[complex, int]]:
    """(eigenvalue, mode index) of every pole, a conjugate pair as two poles."""
    out = []
    for k, m in enumerate(analysis.modes):
        lam = complex(m.eigenvalue)
        out.append((lam, k))
        if abs(lam.imag) > 0:
            out.append((lam.conjugate(), k))
    return out


def _kind(mode) -> str:
    """``stable``, ``unstable`` or ``neutral`` (a zero real part: heading, position)."""
    real = complex(mode.eigenvalue).real
    return "stable" if real < 0 else "neutral" if real == 0 else "unstable"


def _limits(values: list[complex], floor: float) -> tuple[tuple[float, float], tuple[float, float]]:
    """x and y limits around ``values`` and the origin, padded, at least ``floor`` wide."""
    re = [v.real for v in values] + [0.0]
    im = [v.imag for v in values] + [0.0]
    span = max(max(re) - min(re), max(im) - min(im), floor)
    pad = 0.18 * span
    x = (min(re) - pad, max(re) + pad)
    y = (min(im) - pad, max(im) + pad)
    if y[1] - y[0] < 0.5 * span:  # all on the real axis: a little room above and below
        y = (-0.3 * span, 0.3 * span)
    return x, y


def zoom_levels(eigenvalues: list[complex]) -> list[list[int]]:
    """Indices of the poles shown in each view: all of them first, then the poles within
    :data:`ZOOM_FRACTION` of the largest distance from the origin, and so on (at most
    :data:`MAX_ZOOMS` zooms; a zoom is made only when it leaves some pole out, and for a single pole
    only when it is within :data:`LONE_FRACTION` of the origin)."""
    levels = [list(range(len(eigenvalues)))]
    while len(levels) <= MAX_ZOOMS:
        current = levels[-1]
        reach = max(abs(eigenvalues[i]) for i in current)
        if reach == 0:
            break
        near = [i for i in current if abs(eigenvalues[i]) <= ZOOM_FRACTION * reach]
        if not near or len(near) == len(current):
            break
        if len(near) == 1 and abs(eigenvalues[near[0]]) > LONE_FRACTION * reach:
            break  # a single pole this far from the origin reads well where it is
        levels.append(near)
    return levels


def s_plane_figure(analysis):
    """The s-plane of ``analysis`` (an :class:`ocp.linear.modes.ModalAnalysis`), returned."""
    poles = _poles(analysis)
    values = [p for p, _ in poles]
    levels = zoom_levels(values) if values else [[]]
    zooms = len(levels) - 1
    if zooms == 0:
        fig, ax = plt.subplots(figsize=(8.0, 5.6))
        axes = [ax]
    else:
        fig = plt.figure(figsize=(13.0, 6.2 if zooms == 2 else 5.6))
        grid = fig.add_gridspec(zooms, 2, width_ratios=(1.55, 1.0))
        axes = [fig.add_subplot(grid[:, 0])] + [fig.add_subplot(grid[k, 1]) for k in range(zooms)]
    reach = max((abs(v) for v in values), default=1.0) or 1.0
    for level, (ax, members) in enumerate(zip(axes, levels, strict=True)):
        inner = max((abs(values[i]) for i in members), default=reach)
        xlim, ylim = _limits([values[i] for i in members], floor=(inner or reach * 1e-3) * 0.5)
        for lam, k in poles:
            ax.plot([lam.real], [lam.imag], **STYLES[_kind(analysis.modes[k])])
        ax.axvline(0.0, color="k", lw=0.8)
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
        ax.grid(alpha=0.3)
        ax.ticklabel_format(useOffset=False, style="plain")
        ax.xaxis.set_major_locator(MaxNLocator(nbins=7 if level == 0 else 5))
        ax.yaxis.set_major_locator(MaxNLocator(nbins=7))
        ax.set_xlabel("real part [1/s]")
        ax.set_ylabel("imaginary part [rad/s]")
        if level:
            ax.set_title(
                f"zoom {level}: near the origin (x{reach / max(inner, 1e-300):.3g})", fontsize=9, loc="left"
            )
    kinds = [_kind(m) for m in analysis.modes]
    key = ", ".join(f"{SYMBOLS[k]} {k}: {kinds.count(k)}" for k in SYMBOLS if k in kinds)
    title = f"{analysis.model}: modes in the s-plane; {key}"
    finish_figure(fig, title)
    for level in range(1, len(axes)):  # after the layout: the connectors span the figure
        axes[level - 1].indicate_inset_zoom(axes[level], edgecolor="0.35", alpha=0.8)
    for level, (ax, members) in enumerate(zip(axes, levels, strict=True)):
        deeper = set(levels[level + 1]) if level + 1 < len(levels) else set()
        chosen = [i for i in members if i not in deeper and values[i].imag >= 0]
        keep_out = []
        if level + 1 < len(axes):
            lo = ax.transData.transform((axes[level + 1].get_xlim()[0], axes[level + 1].get_ylim()[0]))
            hi = ax.transData.transform((axes[level + 1].get_xlim()[1], axes[level + 1].get_ylim()[1]))
            keep_out.append((lo[0] - 3, lo[1] - 3, hi[0] + 3, hi[1] + 3))
        others = [(values[i].real, values[i].imag) for i in range(len(values)) if i not in chosen]
        place_labels(ax, [(values[i].real, values[i].imag) for i in chosen],
                     [analysis.modes[poles[i][1]].name for i in chosen], obstacles=others, keep_out=keep_out,
                     colors=[LABEL_COLOURS[kinds[poles[i][1]]] for i in chosen])  # fmt: skip
    return fig


def plot_s_plane(analysis, path: str | Path) -> Path:
    """Eigenvalues in the complex plane (1/s), each labelled with its mode name, into ``path``."""
    return save_figure(s_plane_figure(analysis), path)


def label_texts(fig) -> list:
    """The mode labels of an s-plane figure (text artists), for checks."""
    return [t for ax in fig.axes for t in ax.texts if t.get_gid() == "point-label"]
