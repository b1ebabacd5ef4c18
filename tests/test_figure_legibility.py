"""The figures show what the mechanism does, legibly: a mode on the +-180 deg seam lies
inside the frame, coinciding curves all show, no colour makes a branch look like a mode,
no label is hidden by a marker, a closed circuit runs to the seam, and every kind of
mark drawn is in the legend.

Each expectation comes from the mechanism (configurations that close the loop by
forward kinematics, or the solver's configurations at given input angles), not from
the figure code; the figures are inspected through their matplotlib artists.
"""

from __future__ import annotations

import colorsys
import itertools

import numpy as np
import pytest
from matplotlib.colors import to_hex, to_rgb

from loopmodes import load, loop_residual, solve
from loopmodes.analysis.analyze import analyze
from loopmodes.views.palette import mode_hex
from loopmodes.views.plot import modes_figure, theta2_figure


@pytest.fixture(scope="module")
def rhombus():
    return analyze(load("planar-rhombus"))


@pytest.fixture(scope="module")
def parallel():
    return analyze(load("rrrrs-parallel"))


@pytest.fixture(scope="module")
def perpendicular():
    return analyze(load("rrrrs-perpendicular"))


@pytest.fixture(scope="module")
def generic():
    return analyze(load("rrrrs-generic-rational"))


def _drawn(fig):
    fig.canvas.draw()  # the final layout: display coordinates as in the PNG
    return fig


def _lines(ax, white: bool = False):
    """(colour, width, zorder, label, segments) of every line drawn in data coordinates
    (collections and plotted lines); the white rims under lines only if ``white``."""
    out = []
    for c in ax.collections:
        if hasattr(c, "get_segments") and c.get_segments():
            out.append((to_hex(c.get_colors()[0]), float(c.get_linewidths()[0]),
                        c.get_zorder(), c.get_label(), c.get_segments()))  # fmt: skip
    for line in ax.lines:
        if (line.get_transform() == ax.transData and len(line.get_xydata()) > 1
                and line.get_linestyle() not in ("None", "")):  # fmt: skip
            out.append((to_hex(line.get_color()), float(line.get_linewidth()),
                        line.get_zorder(), line.get_label(), [line.get_xydata()]))  # fmt: skip
    return [x for x in out if (x[0] == "#ffffff") == white]


def _markers(ax):
    """(x, y, marker, size, edge width, filled, colour, clipped) of every marker drawn."""
    out = []
    for line in ax.lines:
        if line.get_marker() in ("None", "", None, " "):
            continue
        filled = str(line.get_markerfacecolor()).lower() != "none"
        for x, y in zip(line.get_xdata(), line.get_ydata(), strict=True):
            out.append((float(x), float(y), line.get_marker(), line.get_markersize(),
                        line.get_markeredgewidth(), filled, to_hex(line.get_color()),
                        line.get_clip_on()))  # fmt: skip
    return out


def _distance(segment: np.ndarray, point) -> float:
    """Distance (data units) from a point to a polyline."""
    a, b = segment[:-1], segment[1:]
    if not len(a):
        return float(np.hypot(*(segment[0] - point)))
    d = b - a
    t = np.clip(np.sum((point - a) * d, axis=1) / np.maximum(np.sum(d * d, axis=1), 1e-300), 0, 1)
    return float(np.min(np.hypot(*(a + t[:, None] * d - point).T)))


def _saturation(color: str) -> float:
    return colorsys.rgb_to_hsv(*to_rgb(color))[1]


def test_a_mode_locked_on_the_seam_is_drawn_inside_the_frame(rhombus):
    mech = rhombus.mechanism
    t = np.linspace(-3.0, 3.0, 13)
    theta = np.column_stack([np.full_like(t, np.pi), t, np.full_like(t, np.pi), -t])
    # theta1 = pi with theta2 turning all round closes the rhombus: a whole mode on the seam
    assert np.all(loop_residual(mech, theta) < 1e-9)
    fig = _drawn(modes_figure(rhombus))
    ax = fig.axes[0]  # theta2 against theta1
    box = ax.get_window_extent()
    for edge in (-180.0, 180.0):
        ys = []
        for _, width, _, _, segments in _lines(ax):
            for seg in segments:
                if len(seg) > 1 and np.allclose(seg[:, 0], edge, atol=1e-6):
                    ys.extend(seg[:, 1])
                    px = ax.transData.transform(seg)[:, 0]
                    half = width * fig.dpi / 72 / 2
                    assert box.x0 + half < px.min() and px.max() < box.x1 - half, (
                        f"the line at theta1 = {edge} is clipped by the frame"
                    )
        ys = np.sort(ys)
        assert len(ys) and ys[0] < -175 and ys[-1] > 175 and np.max(np.diff(ys)) < 20, (
            f"no line of theta2 all round at theta1 = {edge}"
        )


def test_nothing_is_cut_by_the_frame(rhombus, parallel):
    # the rhombus has transitions and a mode at theta1 = pi and joints locked at pi: marks
    # and lines on the +-180 deg edges
    for fig in (modes_figure(rhombus), modes_figure(parallel), theta2_figure(parallel)):
        _drawn(fig)
        for ax in fig.axes:
            box = ax.get_window_extent()
            for x, y, marker, size, edge, *_, clipped in _markers(ax):
                px, py = ax.transData.transform((x, y))
                assert box.x0 < px < box.x1 and box.y0 < py < box.y1, (marker, x, y)
                r = (size + edge) * fig.dpi / 72 / 2
                whole = (
                    box.x0 <= px - r and px + r <= box.x1 and box.y0 <= py - r <= py + r <= box.y1
                )
                assert whole or not clipped, f"the {marker!r} marker at ({x}, {y}) is cut"
            lines = [(w, s) for _, w, _, _, segments in _lines(ax) for s in segments]
            for width, seg in lines:
                px = ax.transData.transform(seg)
                half = width * fig.dpi / 72 / 2
                assert box.x0 + half <= px[:, 0].min() and px[:, 0].max() <= box.x1 - half
                assert box.y0 + half <= px[:, 1].min() and px[:, 1].max() <= box.y1 - half


def test_coinciding_branches_all_show_and_none_looks_like_a_mode(parallel):
    mech = parallel.mechanism
    theta1 = 0.3
    found = solve(mech, [theta1]).configurations(0)
    on_zero = found[np.abs(np.angle(np.exp(1j * found[:, 1]))) < 1e-9]
    # two configurations share (theta1, theta2 = 0): two branches run through one point
    assert len(on_zero) == 2 and np.ptp(on_zero[:, 2]) > 0.1
    fig = _drawn(theta2_figure(parallel))
    ax = fig.axes[0]
    point = np.array([np.degrees(theta1), 0.0])
    branches = [line for line in _lines(ax) if line[3].startswith("branch")]
    through = sorted((z, width) for _, width, z, _, segments in branches
                     if min(_distance(s, point) for s in segments) < 0.5)  # fmt: skip
    assert len(through) >= 2
    rims = [(w, z) for _, w, z, _, _ in _lines(ax, white=True)]
    for (z_low, low), (z_high, high) in itertools.pairwise(through):
        # the upper line's white rim, if any, must leave the lower line showing beside it
        rim = max([w for w, z in rims if z_low < z <= z_high], default=high)
        assert low > max(rim, high) + 1.0, "a branch is hidden under the one drawn on it"
    mode_colors = [mode_hex(m.id) for m in parallel.modes.modes]
    assert min(map(_saturation, mode_colors)) > 0.3
    for color, *_ in branches:
        assert _saturation(color) < 0.1, f"branch colour {color} could be read as a mode"


def test_labels_of_the_vanishing_angles_are_not_hidden(parallel):
    mech = parallel.mechanism
    assert solve(mech, [np.pi / 4, -np.pi / 4]).theta2_free.all()  # theta2 free there
    fig = _drawn(theta2_figure(parallel))
    ax = fig.axes[0]
    renderer = fig.canvas.get_renderer()
    labels = [t for t in ax.texts if "45°" in t.get_text()]
    assert len(labels) == 2
    for text in labels:
        box = text.get_window_extent(renderer)
        for x, y, marker, size, edge, *_ in _markers(ax):
            px, py = ax.transData.transform((x, y))
            r = (size + edge) * fig.dpi / 72 / 2
            apart = px + r < box.x0 or px - r > box.x1 or py + r < box.y0 or py - r > box.y1
            assert apart, f"{text.get_text()!r} is under the {marker!r} marker at ({x}, {y})"


def test_a_mode_that_is_a_point_shows_around_a_transition_ring(perpendicular):
    mech = perpendicular.mechanism
    rng = np.random.default_rng(7)
    free = rng.uniform(-np.pi, np.pi, (6, 2))
    theta = np.column_stack([np.full(6, np.pi / 4), free, np.full(6, np.pi / 4)])
    # theta1 = theta4 = pi/4 with theta2, theta3 free closes the loop: in the plane of
    # theta1 and theta4 a whole mode is the point (45, 45)
    assert np.all(loop_residual(mech, theta) < 1e-9)
    fig = _drawn(modes_figure(perpendicular))
    ax = fig.axes[2]  # theta4 against theta1
    here = [m for m in _markers(ax) if np.hypot(m[0] - 45, m[1] - 45) < 1e-6]
    discs = [m for m in here if m[5]]
    rings = [m for m in here if not m[5]]
    colors = {mode_hex(m.id) for m in perpendicular.modes.modes}
    assert discs and any(d[6] in colors for d in discs), "the mode's point is not drawn"
    for ring in rings:
        assert max(d[3] for d in discs) > ring[3] + ring[4], "the point hides under a ring"


def test_a_closed_circuit_runs_to_the_seam(generic):
    mech = generic.mechanism
    near = np.radians([179.95, -179.95])
    found = solve(mech, near)
    assert list(found.count) == [2, 2]  # configurations on both sides of the seam
    fig = _drawn(modes_figure(generic))
    for row, ax in enumerate(fig.axes, start=1):
        lines = [seg for *_, segments in _lines(ax) for seg in segments]
        for k, theta1 in enumerate(near):
            for q in found.configurations(k):
                point = np.degrees([theta1, np.angle(np.exp(1j * q[row]))])
                gap = min(_distance(seg, point) for seg in lines)
                assert gap < 1.5, f"no line reaches {point} in the panel of joint {row + 1}"


def test_one_mode_one_line_style_and_every_mark_in_the_legend(rhombus, parallel, generic):
    for analysis in (rhombus, parallel, generic):
        fig = _drawn(modes_figure(analysis))
        legend = fig.legends[0]
        explained = {(h.get_marker(), str(h.get_markerfacecolor()).lower() != "none")
                     for h in legend.legend_handles if hasattr(h, "get_marker")}  # fmt: skip
        texts = [t.get_text() for t in legend.texts]
        for ax in fig.axes:
            drawn = {(m[2], m[5]) for m in _markers(ax)}
            assert drawn <= explained, f"{drawn - explained} drawn but not in the legend"
            widths: dict[str, set[float]] = {}
            for color, width, *_ in _lines(ax):
                widths.setdefault(color, set()).add(width)
            assert all(len(w) == 1 for w in widths.values()), "one mode, two line widths"
            if len({w for ws in widths.values() for w in ws}) > 1:
                assert any("on one another" in t for t in texts), "widths not explained"
    # the generic RRRRS: one mode of two circuits, one legend entry saying so
    texts = [t.get_text() for t in modes_figure(generic).legends[0].texts]
    assert [t for t in texts if t.startswith("mode 1")] == ["mode 1 (1-DOF), 2 circuits"]


def test_an_isolated_assembly_is_marked_where_it_is():
    # spherical-3r-mixed: a 3R arm reaching its centre has, beside its 1-DOF mode, one
    # rigid assembly (hand derivation in the preset's notes); the modes figure marks it
    # with a numbered square at its joint values in every panel
    analysis = analyze(load("spherical-3r-mixed"), paths=False)
    [point] = analysis.modes.isolated
    assert loop_residual(analysis.mechanism, np.array(point.theta)) < 1e-9
    fig = _drawn(modes_figure(analysis))
    panels = [ax for ax in fig.axes if ax.get_ylabel()]
    for row, ax in enumerate(panels, start=1):
        squares = [line.get_xydata()[0] for line in ax.lines if line.get_marker() == "s"]
        x, y = np.degrees(point.theta[0]), np.degrees(point.theta[row])
        on_seam = abs(abs(y) - 180) < 1e-6  # drawn at both edges

        def here(sy, y=y, on_seam=on_seam):
            return abs(sy - y) < 1e-6 or (on_seam and abs(abs(sy) - 180) < 1e-6)

        assert any(abs(sx - x) < 1e-6 and here(sy) for sx, sy in squares)
        labels = [t.get_text() for t in ax.texts]
        assert "i1" in labels
    assert "isolated configuration (number)" in [t.get_text() for t in fig.legends[0].texts]
