"""The figures: s-plane labels apart and a zoom on poles crowding the origin; tick labels under
every column and titles clear of the top row; flat signals drawn flat with their value; units in
labels and legends (display units); sweep markers for failed and outside-envelope points;
quaternion-layout trajectories shown as Euler angles; 3-D paths at equal scales."""

from __future__ import annotations

import itertools
import math
import warnings
from dataclasses import dataclass, field

import numpy as np
import pytest
from matplotlib.collections import LineCollection, PathCollection

import ocp
from ocp.core.display import display_units
from ocp.core.figures import CONSTANT_GID, constant_value, plt, time_series_figure
from ocp.linear.modes import ModalAnalysis, Mode
from ocp.linear.plots import doublets_figure
from ocp.linear.s_plane import label_texts, s_plane_figure, zoom_levels
from ocp.maneuvers.plot_series import align_angle
from ocp.maneuvers.plots import flight_path_figure, maneuver_figure, path_constraints_figure
from ocp.simulation.integration import SimulationResult
from ocp.steady.sweep_plots import FAILED_LABEL, OUTSIDE_LABEL, sweep_figure

DEG = math.pi / 180


@pytest.fixture(autouse=True)
def strict_layout():
    """A layout that matplotlib cannot apply (it warns) fails the test; figures are closed."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        yield
    plt.close("all")


# --- checks on a drawn figure ------------------------------------------------------------------------
def drawn(fig):
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def overlap(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def grid_axes(fig):
    """The 2-D panels of a figure as {(row, column): axes} (from their subplot positions)."""
    out = {}
    for ax in fig.axes:
        spec = ax.get_subplotspec()
        if spec is not None and ax.name == "rectilinear":
            out[(spec.rowspan.start, spec.colspan.start)] = ax
    return out


def assert_columns_have_tick_labels(fig):
    renderer = drawn(fig)
    panels = grid_axes(fig)
    columns = {c for _, c in panels}
    for col in columns:
        shown = [panels[rc] for rc in sorted(panels) if rc[1] == col and panels[rc].get_visible()]
        if not shown:
            continue
        lowest = shown[-1]
        texts = [t for t in lowest.get_xticklabels() if t.get_visible() and t.get_text()]
        assert texts, f"column {col}: the lowest panel has no x tick labels"
        assert lowest.get_xlabel(), f"column {col}: the lowest panel has no x label"
        assert all(t.get_window_extent(renderer).height > 0 for t in texts)


def assert_title_clear(fig):
    renderer = drawn(fig)
    title = fig._suptitle.get_window_extent(renderer)
    for ax in fig.axes:
        if ax.get_visible():
            assert ax.get_tightbbox(renderer).y1 + 3 <= title.y0, ax.get_ylabel()  # a clear gap


def constant_texts(ax) -> list[str]:
    return [t.get_text() for t in ax.texts if t.get_gid() == CONSTANT_GID]


def panel(fig, ylabel_start: str):
    matches = [ax for ax in fig.axes if ax.get_visible() and ax.get_ylabel().split(" [")[0] == ylabel_start]
    assert len(matches) == 1, [ax.get_ylabel() for ax in fig.axes]
    return matches[0]


# --- s-plane -----------------------------------------------------------------------------------------
def mode(name, lam):
    return Mode(name, complex(lam), {}, {})


CROWDED = ModalAnalysis("test", [], [
    mode("short_period", -2.44 + 2.45j), mode("phugoid", -0.018 + 0.257j), mode("dutch_roll", -0.54 + 1.0j),
    mode("roll", -5.79), mode("spiral", -0.047), mode("heading", 0), mode("height", 2.4e-4),
    mode("other", 0), mode("other", 0), mode("engine", -0.05 + 0.001j),
])  # fmt: skip


def test_s_plane_labels_never_overlap_and_crowded_poles_get_zooms():
    fig = s_plane_figure(CROWDED)
    renderer = drawn(fig)
    assert len(fig.axes) == 3  # the plane, a zoom on the slow poles, a closer one on the zero roots
    labels = label_texts(fig)
    assert sorted(t.get_text() for t in labels) == sorted(m.name for m in CROWDED.modes)  # each mode once
    for ax in fig.axes:
        mine = [t.get_window_extent(renderer) for t in labels if t.axes is ax]
        frame = ax.get_window_extent(renderer)
        for a, b in itertools.combinations(mine, 2):
            assert not overlap(a, b)
        for box in mine:
            assert frame.x0 <= box.x0 and box.x1 <= frame.x1 and frame.y0 <= box.y0 and box.y1 <= frame.y1
    main, zoom1, zoom2 = fig.axes
    assert np.ptp(zoom1.get_xlim()) < 0.1 * np.ptp(main.get_xlim())
    assert np.ptp(zoom2.get_xlim()) < 0.01 * np.ptp(zoom1.get_xlim())
    # the spiral, 0.8 % of the roll root's distance from the origin, is labelled in a zoom
    spiral = next(t for t in labels if t.get_text() == "spiral")
    assert spiral.axes is not main


def test_zoom_only_when_poles_crowd_the_origin():
    assert zoom_levels([-3 + 3j, -3 - 3j, -1.0, -2.0]) == [[0, 1, 2, 3]]
    # one slow pole at 7.5 % of the fastest reads well without a zoom
    assert len(zoom_levels([-3.6, -1.9, -0.27])) == 1
    assert len(zoom_levels([-3.6, -1.9, -0.27, -0.2 + 0.1j, -0.2 - 0.1j])) == 2
    fig = s_plane_figure(ModalAnalysis("test", [], [mode("short_period", -2 + 2j), mode("roll", -4)]))
    assert len(fig.axes) == 1 and len(label_texts(fig)) == 2


# --- time series: flat signals, columns, titles, units -----------------------------------------------
def simulation(names, values, units, controls=None):
    t = np.linspace(0.0, 10.0, 201)
    states = {n: np.broadcast_to(np.asarray(v(t) if callable(v) else v, dtype=float), t.shape).copy()
              for n, v in zip(names, values, strict=True)}  # fmt: skip
    return SimulationResult("test", t, states, controls or {}, {}, {}, units, "rk4", 0.0)


NOISE = np.random.default_rng(1).standard_normal(201)
TRIM = simulation(
    ["V", "alpha", "p", "h", "phi", "theta", "q"],
    [45.0 + 1e-12 * NOISE, 0.126 + 1e-15 * NOISE, 1e-22 * NOISE, 609.6 + 1e-11 * NOISE,
     lambda t: 0.1 * np.sin(t), 0.126, lambda t: 0.01 * np.cos(t)],
    {"V": "m/s", "alpha": "rad", "p": "rad/s", "h": "m", "phi": "rad", "theta": "rad", "q": "rad/s"},
)  # fmt: skip


def test_flat_signal_is_drawn_flat_with_its_value():
    fig = time_series_figure(TRIM)
    drawn(fig)
    V, p, h, phi = (panel(fig, n) for n in ("V", "p", "h", "phi"))
    assert np.ptp(V.get_ylim()) > 0.5  # not a window of 1e-12 around 45
    assert constant_texts(V) == ["constant 45.000 m/s"]
    assert constant_texts(p) == ["constant 0 deg/s"]
    assert constant_texts(h) == ["constant 609.600 m"]
    assert constant_texts(phi) == []  # a real signal keeps its own scale
    for ax in (V, p, h):
        assert not ax.yaxis.get_offset_text().get_text()  # no "1e-12 + 45" axis


def test_flat_decision_is_relative_to_magnitude_and_nominal():
    assert constant_value([45.0, 45.0 + 1e-12], "m/s") == pytest.approx(45.0, abs=1e-11)
    assert constant_value([45.0, 45.001], "m/s") is None
    assert constant_value([0.0, 1e-20], "rad/s", nominal=0.1) == 0.0
    assert constant_value([0.0, 1e-6], "rad/s", nominal=0.1) is None  # small but real
    assert constant_value([0.0, 1e-6], "rad/s", nominal=1e4) == 0.0  # round-off at this scale


def test_every_column_keeps_tick_labels_and_the_title_clears_the_top_row():
    fig = time_series_figure(TRIM)  # 7 panels: the last row holds one
    assert_columns_have_tick_labels(fig)
    assert_title_clear(fig)


def test_time_series_axes_and_values_follow_the_display_units():
    with display_units("aviation"):
        fig = time_series_figure(TRIM)
        drawn(fig)
    V, h = panel(fig, "V"), panel(fig, "h")
    assert V.get_ylabel() == "V [kt]" and h.get_ylabel() == "h [ft]"
    assert constant_texts(V) == ["constant 87.473 kt"] and constant_texts(h) == ["constant 2000.000 ft"]
    assert V.lines[0].get_ydata()[0] == pytest.approx(45.0 / 0.514444, rel=1e-5)


# --- maneuvers: quaternion layout, 3-D path, constraints ---------------------------------------------
def quaternion_from_euler(phi, theta, psi):
    c = [np.cos(a / 2) for a in (phi, theta, psi)]
    s = [np.sin(a / 2) for a in (phi, theta, psi)]
    return (c[0] * c[1] * c[2] + s[0] * s[1] * s[2], s[0] * c[1] * c[2] - c[0] * s[1] * s[2],
            c[0] * s[1] * c[2] + s[0] * c[1] * s[2], c[0] * c[1] * s[2] - s[0] * s[1] * c[2])  # fmt: skip


@dataclass
class Phase:
    """What the maneuver figures read of a solved phase, from given series (SI)."""

    model: object
    name: str
    t: np.ndarray
    states: dict
    controls: dict
    outputs: dict = field(default_factory=dict)

    @property
    def t0(self):
        return float(self.t[0])

    @property
    def tf(self):
        return float(self.t[-1])

    @property
    def time(self):
        return self.t

    def sample(self):
        x = np.array([self.states[n] for n in self.model.state_names])
        u = np.array([self.controls[n] for n in self.model.control_names])
        return self.t, x, u

    def interpolate(self, name, t):
        return np.interp(t, self.t, {**self.states, **self.controls}[name])


@dataclass
class Solution:
    model: object
    phases: list
    status: str = "Solve_Succeeded"
    resimulation: object = None
    constraint_series: list = field(default_factory=list)

    @property
    def units(self):
        m = self.model
        return {v.name: v.unit for s in (m.states, m.controls, m.outputs) for v in s}


@pytest.fixture(scope="module")
def turning_loop():
    """A quaternion-layout Beaver trajectory: the heading passes 180 deg (the quaternion's Euler
    heading jumps by 360 deg there), the bank holds 30 deg, the flaps stay at zero."""
    model = ocp.load_model("beaver", layout="quaternion")
    phases = []
    for k, (t0, t1) in enumerate(((0.0, 10.0), (10.0, 20.0))):
        t = np.linspace(t0, t1, 41)
        psi = (150 + 4 * t) * DEG
        theta = (5 + np.sin(t / 3)) * DEG
        phi = np.full_like(t, 30 * DEG)
        q = quaternion_from_euler(phi, theta, psi)
        alpha, V = 6 * DEG, 45.0
        states = {"u": V * np.cos(alpha) + 0 * t, "v": 0 * t, "w": V * np.sin(alpha) + 0 * t,
                  "p": 0 * t, "q": 0 * t, "r": np.full_like(t, 4 * DEG),
                  "q0": q[0], "q1": q[1], "q2": q[2], "q3": q[3],
                  "north": 700 * np.sin(psi), "east": -700 * np.cos(psi), "h": 600 + 2 * t}  # fmt: skip
        controls = {n: np.full_like(t, 0.01) for n in model.control_names}
        controls["flaps"] = np.zeros_like(t)
        controls["rpm"] = np.full_like(t, 1800.0)
        phases.append(Phase(model, f"turn_{k}", t, states, controls))
    series = [{"name": "h", "time": phases[0].t, "value": phases[0].states["h"], "lower": 500.0, "upper": 700.0},
              {"name": "flaps", "time": phases[0].t, "value": phases[0].controls["flaps"], "lower": 0.0,
               "upper": 0.0}]  # fmt: skip
    return Solution(model, phases, constraint_series=series)


def test_quaternion_trajectory_shows_euler_angles_and_airflow(turning_loop):
    fig = maneuver_figure(turning_loop)
    drawn(fig)
    shown = [ax.get_ylabel().split(" [")[0] for ax in fig.axes if ax.get_visible()]
    for name in ("V", "alpha", "beta", "phi", "theta", "psi"):
        assert name in shown
    for name in ("q0", "q1", "q2", "q3", "u", "v", "w"):
        assert name not in shown
    psi = np.concatenate(
        [line.get_ydata() for line in panel(fig, "psi").lines if line.get_linestyle() == "-"]
    )
    assert np.max(np.abs(np.diff(psi))) < 2.0  # unwrapped across 180 deg and across the phases
    assert psi.max() > 200
    phi = panel(fig, "phi")
    assert constant_texts(phi) == ["constant 30.000 deg"]
    assert constant_texts(panel(fig, "flaps")) == ["constant 0 deg"]
    assert panel(fig, "V").lines[0].get_ydata() == pytest.approx(45.0)
    assert_columns_have_tick_labels(fig)
    assert_title_clear(fig)


def test_3d_path_has_equal_scales_and_altitude_up(turning_loop):
    with display_units("aviation"):
        fig = flight_path_figure(turning_loop)
    drawn(fig)
    ax3 = next(ax for ax in fig.axes if ax.name == "3d")
    assert ax3.get_zlabel() == "h [ft]" and ax3.get_xlabel() == "east [ft]"
    spans = np.array([np.ptp(ax3.get_xlim()), np.ptp(ax3.get_ylim()), np.ptp(ax3.get_zlim())])
    scale = spans / np.asarray(ax3.get_box_aspect())
    assert scale == pytest.approx(scale[0], rel=1e-6)  # one unit is as long on every axis
    path = ax3.lines[0]
    heights = np.asarray(path.get_data_3d()[2])
    assert heights[0] == pytest.approx(600 / 0.3048)  # altitude (up) on the vertical axis, in ft
    assert_title_clear(fig)


def test_path_constraints_keep_tick_labels_and_draw_flat_bounds(turning_loop):
    fig = path_constraints_figure(turning_loop)
    assert_columns_have_tick_labels(fig)
    assert constant_texts(panel(fig, "flaps")) == ["constant 0 deg"]
    assert_title_clear(fig)


# --- sweeps ------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def f16_sweep():
    """F-16 level trims at 10 km: 60 m/s fails (thrust), 300 m/s trims beyond the data's Mach 1."""
    return ocp.sweep("f16", {"speed": [60.0, 200.0, 300.0], "altitude": [10000.0]})


def test_sweep_marks_failed_and_outside_envelope_points(f16_sweep):
    assert not f16_sweep.points[0].success and f16_sweep.points[1].within_envelope
    assert f16_sweep.points[2].success and not f16_sweep.points[2].within_envelope
    fig = sweep_figure(f16_sweep)
    drawn(fig)
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert legend == ["altitude = 10000 m", OUTSIDE_LABEL, FAILED_LABEL]
    alpha = panel(fig, "alpha")
    dots = [c for c in alpha.collections if isinstance(c, PathCollection) and len(c.get_offsets())]
    hollow = [c for c in dots if tuple(c.get_facecolors()[0]) == (1.0, 1.0, 1.0, 1.0)]
    assert [list(c.get_offsets()[:, 0]) for c in hollow] == [[300.0]]
    assert [list(c.get_offsets()[:, 0]) for c in dots if c not in hollow] == [[200.0]]
    crosses = [ln for ln in alpha.lines if ln.get_marker() == "x"]
    assert [list(ln.get_xdata()) for ln in crosses] == [[60.0]] and crosses[0].get_color() == "red"
    assert constant_texts(panel(fig, "aileron")) == ["constant 0 deg"]  # zero to round-off
    assert_columns_have_tick_labels(fig)
    assert_title_clear(fig)


def test_sweep_legend_and_axes_follow_the_display_units(f16_sweep):
    with display_units("aviation"):
        fig = sweep_figure(f16_sweep)
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert legend[0] == "altitude = 32808.4 ft"
    assert panel(fig, "aileron").get_xlabel() == "speed [kt]"


def test_an_envelope_sweep_is_coloured_by_its_longest_variable_and_dashed_by_the_rest():
    climbs = np.radians([0.0, 2.0, 4.0, 6.0, 8.0, 10.0])
    result = ocp.sweep(
        "f16", {"speed": [150.0, 200.0], "altitude": [0.0, 5000.0], "climb_angle": list(climbs)}
    )
    fig = sweep_figure(result)  # 12 lines: more than a legend names
    renderer = drawn(fig)
    legend = fig.legends[0]
    assert [t.get_text() for t in legend.get_texts()] == ["altitude = 0 m", "altitude = 5000 m"]
    bars = [ax for ax in fig.axes if ax.get_xlabel() == "climb_angle [deg]" and ax.get_subplotspec() is None]
    assert len(bars) == 1 and bars[0].get_xlim() == pytest.approx((0.0, 10.0))
    alpha = panel(fig, "alpha")
    (lines,) = [c for c in alpha.collections if isinstance(c, LineCollection)]
    assert len(lines.get_segments()) == 12
    dashes = [style[1] for style in lines.get_linestyles()]  # (offset, dash pattern or None)
    assert sum(d is None for d in dashes) == 6 and len({tuple(d) for d in dashes if d is not None}) == 1
    assert len({tuple(c) for c in lines.get_colors()}) == 6  # one colour per climb angle
    bar, key = bars[0].get_tightbbox(renderer), legend.get_window_extent(renderer)
    assert not overlap(bar, key)
    for ax in grid_axes(fig).values():
        if ax.get_visible():
            box = ax.get_tightbbox(renderer)
            assert not overlap(box, bar) and not overlap(box, key), ax.get_ylabel()
    assert_title_clear(fig)


def test_euler_angles_follow_the_solution_through_the_vertical():
    """Bank jumps by 180 deg through the vertical, in the re-simulation a little later and the
    other way round: aligned, it follows the solution by whole turns and stays with itself
    inside the jump (no point a turn away)."""
    t = np.linspace(0.0, 8.0, 801)
    solution = np.where(t < 4.0, 0.01 * t, np.pi + 0.01 * (t - 4))
    resimulated = np.where(t < 4.05, 0.01 * t, -np.pi + 0.01 * (t - 4)) + 2 * np.pi * (t > 6)
    aligned = align_angle(resimulated, solution)
    outside = (t < 4.0) | (t >= 4.05)
    assert np.max(np.abs(aligned - solution)[outside]) < 1e-12
    assert np.max(np.abs(np.diff(aligned[t < 4.05]))) < 1e-3  # inside the jump: its own values


def test_doublet_figure_in_display_units_with_a_clear_title():
    model = ocp.load_model("beaver")
    linear = ocp.linearize(model, ocp.trim(model, speed=45.0, altitude=609.6))
    with display_units("aviation"):
        fig = doublets_figure(linear, duration=4.0)
    drawn(fig)
    assert fig.axes[0].get_ylabel() == "V [kt]"
    assert fig.axes[0].get_title(loc="left") == "elevator doublet 1.15 deg, 1 s each way"
    assert_title_clear(fig)


def _panels(count: int, labels: bool = True, **grid):
    """A figure of ``count`` panels with tick labels and axis labels of different widths."""
    if grid:
        fig, axes = plt.subplots(2, 2, figsize=(8, 6), gridspec_kw=grid, squeeze=False)
    else:
        from ocp.core.figures import panel_grid

        fig, axes = panel_grid(count)
    for k, ax in enumerate(axes.flat):
        ax.plot([0, 1], [0, 10.0 ** (k % 4)])
        if labels:
            ax.set_ylabel(f"value {k} [" + "m" * (k % 3 + 1) + "]")
            ax.set_xlabel("time [s]")
    return fig


@pytest.mark.parametrize(
    "count, grid, bottom, top",
    [(17, {}, 0.04, 0.95), (3, {}, 0.1, 0.9), (4, {}, 0.0, 1.0), (4, {"hspace": 0.6}, 0.05, 0.9)],
    ids=["18-panels", "one-row", "no-bands", "own-spacing"],
)
def test_the_one_pass_layout_places_the_panels_as_matplotlibs_rect_layout(count, grid, bottom, top):
    """Laid out inside bands (a title above, a legend below), every panel lands where
    ``fig.tight_layout(rect=...)`` puts it, to a pixel: one pass instead of two."""
    from ocp.core.figures import _tight_layout_in

    ours, theirs = _panels(count, **grid), _panels(count, **grid)
    with warnings.catch_warnings():
        # a grid of its own spacing is one matplotlib warns it cannot lay out: both say so
        warnings.simplefilter("ignore" if grid else "error")
        _tight_layout_in(ours, bottom, top)
        theirs.tight_layout(rect=(0.0, bottom, 1.0, top))
    height = ours.bbox.height
    for a, b in zip(ours.axes, theirs.axes, strict=True):
        assert np.allclose(a.get_position().bounds, b.get_position().bounds, atol=1.0 / height)
    plt.close(ours)
    plt.close(theirs)


def test_the_one_pass_layout_leaves_a_figure_without_room_as_matplotlib_does():
    from ocp.core.figures import _tight_layout_in

    ours, theirs = _panels(17), _panels(17)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _tight_layout_in(ours, 0.9, 0.95)  # the bands leave 5 % for 6 rows of panels
        theirs.tight_layout(rect=(0.0, 0.9, 1.0, 0.95))
    for a, b in zip(ours.axes, theirs.axes, strict=True):
        assert np.allclose(a.get_position().bounds, b.get_position().bounds, atol=1e-9)
    plt.close(ours)
    plt.close(theirs)
