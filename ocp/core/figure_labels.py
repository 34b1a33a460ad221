"""Labels for points of a plot that never overlap one another nor the points: each label is put at
the nearest free place around its point (searched in the figure's pixels), with a leader line back
to the point when it sits away from it.

Call :func:`place_labels` after the figure is laid out (``tight_layout`` moves the axes and so every
pixel position)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

LABEL_GID = "point-label"
#: distances (points of 1/72 in) from a point to the near side of its label, tried in turn
RADII = (3, 8, 14, 22, 32, 45, 60, 80, 105, 135, 170, 210, 260)
#: directions tried at each distance, in degrees counter-clockwise from +x (up-right first)
ANGLES = (45, 135, -45, -135, 90, -90, 0, 180, 22.5, 157.5, -22.5, -157.5, 67.5, 112.5, -67.5, -112.5)


def _boxes_overlap(a, b) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _overlap_area(a, b) -> float:
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    return max(w, 0.0) * max(h, 0.0)


def _segment_hits_box(p, q, box) -> bool:
    """Whether the segment p-q passes through ``box`` (x0, y0, x1, y1), by sampling."""
    for s in np.linspace(0.15, 0.85, 8):
        x, y = p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])
        if box[0] < x < box[2] and box[1] < y < box[3]:
            return True
    return False


def place_labels(
    ax,
    points: Sequence[tuple[float, float]],
    texts: Sequence[str],
    *,
    obstacles: Sequence[tuple[float, float]] = (),
    keep_out: Sequence[tuple[float, float, float, float]] = (),
    marker_size: float = 9.0,
    fontsize: float = 9.0,
    colors: Sequence[str] | None = None,
) -> list:
    """Annotate each of ``points`` (data coordinates) with its text; returns the annotations.

    Labels avoid one another, every point and every one of ``obstacles`` (markers of ``marker_size``
    points), and ``keep_out`` boxes (pixels, x0 y0 x1 y1), and stay inside the axes. The most crowded
    points are labelled first; a label away from its point gets a thin leader line."""
    fig = ax.figure
    renderer = fig.canvas.get_renderer()
    px_per_pt = fig.dpi / 72.0
    frame = ax.get_window_extent(renderer)
    inner = (frame.x0 + 2, frame.y0 + 2, frame.x1 - 2, frame.y1 - 2)
    pix = [tuple(ax.transData.transform(p)) for p in points]
    half = 0.5 * marker_size * px_per_pt + 1.5
    markers = [(x - half, y - half, x + half, y + half)
               for x, y in pix + [tuple(ax.transData.transform(o)) for o in obstacles]]  # fmt: skip
    blocked = [*markers, *keep_out]
    sizes = []
    for text in texts:
        probe = ax.text(0, 0, text, fontsize=fontsize)
        extent = probe.get_window_extent(renderer)
        probe.remove()
        sizes.append((extent.width + 10, extent.height + 5))  # with a margin: labels stay apart
    crowd = [sum(math.dist(p, q) < 60 * px_per_pt for q in pix) for p in pix]
    order = sorted(range(len(pix)), key=lambda k: (-crowd[k], k))
    placed: list[tuple] = []
    centres: dict[int, tuple[float, float, float]] = {}
    for k in order:
        best = None
        (px, py), (w, h) = pix[k], sizes[k]
        for radius in RADII:
            r = radius * px_per_pt + half
            for angle in ANGLES:
                c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))
                cx, cy = px + r * c + 0.5 * w * c, py + r * s + 0.5 * h * s
                box = (cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2)
                inside = (
                    box[0] >= inner[0] and box[2] <= inner[2] and box[1] >= inner[1] and box[3] <= inner[3]
                )
                if not inside:
                    continue
                cost = sum(_overlap_area(box, b) for b in blocked + placed)
                if radius > RADII[1]:
                    cost += sum(1.0 for b in placed if _segment_hits_box((px, py), (cx, cy), b))
                if best is None or cost < best[0]:
                    best = (cost, box, (cx, cy), radius)
                if cost == 0:
                    break
            if best is not None and best[0] == 0:
                break
        if best is None:  # the axes are smaller than the label: put it above the point
            best = (
                0.0,
                (px - w / 2, py + half, px + w / 2, py + half + h),
                (px, py + half + h / 2),
                RADII[0],
            )
        placed.append(best[1])
        centres[k] = (*best[2], best[3])
    out = []
    for k in range(len(pix)):
        cx, cy, radius = centres[k]
        offset = ((cx - pix[k][0]) / px_per_pt, (cy - pix[k][1]) / px_per_pt)
        leader = {"arrowstyle": "-", "color": "0.45", "lw": 0.7, "shrinkA": 1, "shrinkB": 0.5 * marker_size}
        out.append(ax.annotate(texts[k], xy=points[k], xycoords="data", xytext=offset,
                               textcoords="offset points", ha="center", va="center", fontsize=fontsize,
                               color=(colors[k] if colors else "black"), gid=LABEL_GID,
                               arrowprops=leader if radius > RADII[1] else None))  # fmt: skip
    return out
