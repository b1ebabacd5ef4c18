"""Figures of an analysis: the modes in joint space (any loop) and, for an RRRRS, the
paper's coefficient curves and theta_2(theta_1) branches.

- ``modes``: every joint against the first one along every mode, in the mode's colour
  (`loopmodes.views.palette`), the transitions marked and numbered (any loop);
- ``coefficients``: R_i = phi_i / max |phi_i| against theta_1 (the paper's Figures 3, 8);
- ``theta2``: theta_2 against theta_1 as continuous branches, each labelled with the
  mode it lies on, the modes that are no branch (theta_1 locked) drawn too, and every
  transition marked and numbered (the paper's Figures 4, 9).

Matplotlib `Figure` objects are built directly (no pyplot state, no global style);
legends sit outside the axes, so that they cover no curve. Each figure is written as
PNG and SVG. Angles are shown in degrees in (-180, 180], as in the paper.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib import patheffects
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from loopmodes.analysis.paths import SEAM, degrees_wrapped, joint_symbol, seam_copies
from loopmodes.views.palette import distinct_colors, mode_hex

COEFFICIENT_COLORS = ("#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e")
END_MARKERS = {
    "fold": ("o", "fold"),
    "junction": ("D", "junction"),
    "vanishing": ("s", r"limit at all $\varphi_i = 0$"),
    "end": ("x", "end"),
}
FORMATS = ("png", "svg")


def figure_names(analysis) -> tuple[str, ...]:
    """The figures `write_figures` writes for this analysis."""
    names = ("coefficients", "theta2") if analysis.qme is not None else ()
    return (*names, "modes") if analysis.paths.modes else names


def coefficient_figure(analysis) -> Figure:
    """R_i = phi_i / max|phi_i| against theta_1 (the paper's Figures 3 and 8)."""
    curves = analysis.qme.coefficients
    fig, ax = _figure()
    x = np.degrees(curves.theta1)
    normalized = curves.normalized
    zero = [rf"$\varphi_{i}$" for i in range(5) if curves.identically_zero[i]]
    drawn: list[int] = []
    for i in range(5):
        if curves.identically_zero[i]:
            continue
        same = [j for j in drawn if np.allclose(normalized[:, i], normalized[:, j], atol=1e-9)]
        if same:  # coinciding curves (e.g. phi_0 = phi_4): dashed on top, one label
            ax.plot(
                x,
                normalized[:, i],
                color=COEFFICIENT_COLORS[i],
                lw=1.6,
                ls=(0, (4, 4)),
                label=f"$R_{i} = R_{same[0]}$",
            )
        else:
            ax.plot(x, normalized[:, i], color=COEFFICIENT_COLORS[i], lw=1.6, label=f"$R_{i}$")
        drawn.append(i)
    if zero:
        ax.plot([], [], " ", label=", ".join(zero) + r" $\equiv 0$")
    _mark_vanishing(ax, analysis)
    ax.axhline(0, color="0.3", lw=0.7)
    ax.set_ylim(-1.08, 1.08)
    ax.set_ylabel(r"$R_i = \varphi_i\,/\,\max|\varphi_i|$")
    ax.set_title(_title(analysis, "QME coefficients"), fontsize=10)
    _legend(fig, ax)
    return fig


def theta2_figure(analysis) -> Figure:
    """theta_2 against theta_1: the QME branches, labelled with their modes, the modes
    that are no branch, and every transition (the paper's Figures 4 and 9)."""
    qme = analysis.qme
    fig, ax = _figure(width=8.2)
    _mark_vanishing(ax, analysis, label_free=True)
    branches = qme.branches.branches
    taken = len(analysis.modes.modes) if analysis.modes is not None else 0
    colors = distinct_colors(taken + len(branches))[taken:]  # none is a mode's colour
    on = analysis.paths.branch_modes or ((),) * len(branches)
    for k, (branch, color, modes) in enumerate(zip(branches, colors, on, strict=False)):
        label = f"branch {k + 1}" + (f" · mode {', '.join(map(str, modes))}" if modes else "")
        for x, y in _segments(branch.theta[:, 0], branch.theta[:, 1]):
            ax.plot(x, y, color=color, lw=2.0, label=label, solid_capstyle="round")
            label = None
    shown = set()
    for end in qme.ends():
        marker, name = END_MARKERS[end.kind]
        ax.plot(
            np.degrees(end.theta[0]),
            np.degrees(end.theta[1]),
            marker=marker,
            ms=6,
            mfc="white" if end.kind in ("fold", "vanishing") else "black",
            mec="black",
            ls="none",
            label=None if name in shown else name,
            zorder=5,
        )
        shown.add(name)
    modes = analysis.modes
    if modes is not None:
        covered = {m for ids in on for m in ids}
        for rank, m in enumerate(modes.modes):
            if m.id in covered or "theta1" not in m.locked:
                continue
            x = degrees_wrapped(m.locked["theta1"])
            if "theta2" in m.locked:
                y = degrees_wrapped(m.locked["theta2"])
                free = ", ".join(joint_symbol(f) for f in m.free) or "nothing"
                ax.plot(
                    x,
                    y,
                    marker="*",
                    ms=13,
                    color=mode_hex(m.id),
                    mec="black",
                    ls="none",
                    zorder=6,
                    label=f"mode {m.id}: θ1, θ2 locked ({free} turning)",
                )
            else:
                # dashes offset by mode: modes on one vertical line alternate along it; the
                # legend gets a solid swatch (an offset dash can leave its sample blank)
                ax.plot([x, x], [-180, 180], color=mode_hex(m.id), lw=3.2, zorder=3,
                        ls=(6 * rank, (6, 18)))  # fmt: skip
                ax.plot([], [], color=mode_hex(m.id), lw=3.2,
                        label=f"mode {m.id} ({m.dof}-DOF): θ1 locked, θ2 free")  # fmt: skip
        _mark_transitions(ax, modes.transitions, 0, 1)
        _mark_singular(ax, modes, 0, 1)
    ax.set_ylim(-190, 190)
    ax.set_yticks(np.arange(-180, 181, 45))
    ax.set_ylabel(r"$\theta_2$ (deg)")
    ax.set_title(_title(analysis, r"$\theta_2$ as a function of $\theta_1$"), fontsize=10)
    _legend(fig, ax)
    return fig


def modes_figure(analysis) -> Figure:
    """Every joint against the first one along every mode, transitions numbered."""
    mech = analysis.mechanism
    names = mech.variable_names
    rows = max(1, len(names) - 1)
    fig = Figure(figsize=(8.2, 1.0 + 2.1 * rows), dpi=130, layout="constrained")
    FigureCanvasAgg(fig)
    axes = np.atleast_1d(fig.subplots(rows, 1, sharex=True))
    revolute = mech.dh.revolute
    labelled: set[int] = set()
    count = len(analysis.paths.modes)
    # earlier modes wider and below, so that modes that project onto one another all show
    # (each casing narrower than the gap to the mode below, which stays visible beside it)
    widths = {p.name: 6.5 - 4.9 * k / max(count - 1, 1) for k, p in enumerate(analysis.paths.modes)}
    for row, ax in enumerate(axes, start=1):
        ax.grid(True, color="0.88", lw=0.6)
        if revolute[0]:
            ax.set_xlim(-180, 180)
            ax.set_xticks(np.arange(-180, 181, 45))
        if revolute[row]:
            ax.set_ylim(-190, 190)
            ax.set_yticks(np.arange(-180, 181, 90))
        unit = " (deg)" if revolute[row] else ""
        ax.set_ylabel(f"{joint_symbol(names[row])}{unit}")
        regions = {grid.mode for grid in analysis.paths.grids}
        for grid in analysis.paths.grids:
            label = None
            if grid.mode not in labelled and row == 1:
                label = _mode_label(analysis, grid.mode) + ": region"
                labelled.add(grid.mode)
            _draw_region(ax, grid, 0, row, revolute, mode_hex(grid.mode), label)
        for layer, path in enumerate(analysis.paths.modes):
            mode_id = path.modes[0]
            if mode_id in regions:
                continue  # a mode of 2 DOF or more is drawn as the region its grid covers
            label = None
            if mode_id not in labelled and row == 1:
                label = _mode_label(analysis, mode_id)
                labelled.add(mode_id)
            pieces = _segments(path.theta[:, 0], path.theta[:, row], revolute[0], revolute[row])
            for x, y in _seam_copies(pieces, revolute[0], revolute[row]):
                if len(x) == 1 or np.ptp(x) + np.ptp(y) < 1e-6:
                    ax.plot(
                        x[:1],
                        y[:1],
                        marker="o",
                        ms=2.5 * widths[path.name] + 2,
                        ls="none",
                        color=mode_hex(mode_id),
                        label=label,
                        zorder=4 + 0.01 * layer,
                    )
                else:
                    casing = [
                        patheffects.Stroke(linewidth=widths[path.name] + 0.8, foreground="white"),
                        patheffects.Normal(),
                    ]
                    ax.plot(
                        x,
                        y,
                        color=mode_hex(mode_id),
                        lw=widths[path.name],
                        label=label,
                        zorder=2 + 0.01 * layer,
                        solid_capstyle="butt",
                        path_effects=casing,
                    )
                label = None
        if analysis.modes is not None:
            _mark_transitions(ax, analysis.modes.transitions, 0, row, revolute)
            _mark_singular(ax, analysis.modes, 0, row, revolute)
    unit = " (deg)" if revolute[0] else ""
    axes[-1].set_xlabel(f"{joint_symbol(names[0])}{unit}")
    axes[0].set_title(_title(analysis, "joint values along every mode"), fontsize=10)
    handles, labels = axes[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside right upper", fontsize=7.5, frameon=False)
    return fig


def _draw_region(ax, grid, i: int, j: int, revolute, color: str, label: str | None) -> None:
    """The set a mode of 2 DOF covers in the plane of joints i and j: the image of its
    grid's cells (cells across a +-180 deg seam are left out), edges drawn so that a
    joint locked or tied to joint i still shows as a band."""
    from matplotlib.collections import PolyCollection

    x = _shown(grid.theta[..., i].ravel(), revolute[i]).reshape(grid.theta.shape[:2])
    y = _shown(grid.theta[..., j].ravel(), revolute[j]).reshape(grid.theta.shape[:2])
    corners = [(slice(None, -1), slice(None, -1)), (slice(1, None), slice(None, -1)),
               (slice(1, None), slice(1, None)), (slice(None, -1), slice(1, None))]  # fmt: skip
    xs = np.stack([x[c] for c in corners], axis=-1)
    ys = np.stack([y[c] for c in corners], axis=-1)
    keep = np.isfinite(xs).all(axis=-1) & np.isfinite(ys).all(axis=-1)
    if revolute[i]:
        keep &= np.ptp(np.nan_to_num(xs), axis=-1) < 180
    if revolute[j]:
        keep &= np.ptp(np.nan_to_num(ys), axis=-1) < 180
    quads = np.stack([xs[keep], ys[keep]], axis=-1)
    if not len(quads):
        return
    x, y = quads[..., 0], quads[..., 1]
    area = 0.5 * np.abs(np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1))
    flat = area < 1.0  # deg^2: the joint is locked or tied to joint i there: a band
    if (~flat).any():
        ax.add_collection(PolyCollection(quads[~flat], facecolors=color, edgecolors="none",
                                         alpha=0.3, zorder=1.5, label=label))  # fmt: skip
        label = None
    if flat.any():
        from matplotlib.collections import LineCollection

        segments = [(b[:, 0], b[:, 1]) for b in quads[flat][:, [0, 2]]]
        bands = [np.column_stack(p) for p in _seam_copies(segments, revolute[i], revolute[j])]
        ax.add_collection(LineCollection(bands, colors=color, linewidths=3.0, alpha=0.6,
                                         zorder=1.6, label=label))  # fmt: skip


def write_figures(analysis, folder: Path) -> dict[str, list[Path]]:
    """Write the figures of `figure_names` as PNG and SVG into ``folder``.

    Returns
    -------
    dict
        Figure name to ``[png, svg]``.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    builders = {"coefficients": coefficient_figure, "theta2": theta2_figure, "modes": modes_figure}
    out = {}
    for name in figure_names(analysis):
        fig = builders[name](analysis)
        paths = [_save(fig, folder / f"{name}.{FORMATS[0]}")]
        fig.set_layout_engine("none")  # laid out once: the other formats reuse it
        out[name] = paths + [_save(fig, folder / f"{name}.{fmt}") for fmt in FORMATS[1:]]
    return out


def _mode_label(analysis, mode_id: int) -> str:
    modes = analysis.modes
    if modes is None:
        return f"mode {mode_id}"
    m = modes.mode(mode_id)
    return f"mode {m.id} ({m.dof}-DOF{', singular' if m.singular else ''})"


def _mark_transitions(ax, transitions, i: int, j: int, revolute=None) -> None:
    """A numbered ring at every transition, in the projection on joints i and j."""
    _mark_points(ax, transitions, i, j, revolute, "o", "transition (number)")


def _mark_singular(ax, modes, i: int, j: int, revolute=None) -> None:
    """A numbered diamond at every singular configuration inside a mode (a crossing of
    two of its branches, a cusp, an acnode), in the projection on joints i and j."""
    _mark_points(ax, modes.singular, i, j, revolute, "D", "singular inside a mode (number)",
                 prefix="s")  # fmt: skip


def _mark_points(ax, points, i: int, j: int, revolute, marker: str, label: str,
                 prefix: str = "") -> None:  # fmt: skip
    """A numbered marker at every point (objects with ``id`` and ``theta``); points that
    project to one place share a marker ("3,4")."""
    revolute = (True,) * (max(i, j) + 1) if revolute is None else revolute
    groups: dict[tuple[float, float], list[int]] = {}
    for t in points:
        x = float(_shown(np.array([t.theta[i]]), revolute[i])[0])
        y = float(_shown(np.array([t.theta[j]]), revolute[j])[0])
        for xs in seam_copies(x) if revolute[i] else [x]:
            for ys in seam_copies(y) if revolute[j] else [y]:
                groups.setdefault((round(xs, 6), round(ys, 6)), []).append(t.id)
    for k, ((x, y), ids) in enumerate(groups.items()):
        ax.plot(
            x,
            y,
            marker=marker,
            ms=11 if marker == "o" else 8,
            mfc="none",
            mec="black",
            mew=1.4,
            ls="none",
            zorder=7,
            label=label if k == 0 else None,
        )
        # inside the axes: below a point near the top edge, left of one near the right
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        top = y > y1 - 0.08 * (y1 - y0)
        right = x > x1 - 0.06 * (x1 - x0)
        dy = -13 if top else (5 if marker == "o" else -11)
        ax.annotate(
            ",".join(f"{prefix}{n}" for n in ids),
            (x, y),
            xytext=(-6 if right else 6, dy),
            textcoords="offset points",
            ha="right" if right else "left",
            fontsize=8,
            fontweight="bold",
            color="black",
            zorder=8,
        )


def _figure(width: float = 7.6):
    fig = Figure(figsize=(width, 4.2), dpi=150, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.set_xlim(-180, 180)
    ax.set_xticks(np.arange(-180, 181, 45))
    ax.set_xlabel(r"$\theta_1$ (deg)")
    ax.grid(True, color="0.88", lw=0.6)
    return fig, ax


def _legend(fig: Figure, ax) -> None:
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside right upper", fontsize=7, frameon=False)


def _title(analysis, what: str) -> str:
    mech = analysis.mechanism
    flag = ""
    if mech.reconstruction and "reconstruct" not in mech.title.lower():
        flag = " [reconstructed D-H table]"
    return f"{mech.title or mech.name}{flag}\n{what}"


def _mark_vanishing(ax, analysis, label_free: bool = False, annotate=True) -> None:
    """Vertical bands at the theta_1 where every coefficient vanishes."""
    for k, point in enumerate(analysis.qme.vanishing.points):
        x = np.degrees(point.theta1)
        label = None
        if k == 0:
            label = r"all $\varphi_i = 0$ ($\theta_2$ free)" if label_free else r"all $\varphi_i=0$"
        ax.axvline(x, color="#f0b400", lw=3.0, alpha=0.55, label=label, zorder=1)
        if annotate:
            ax.annotate(
                _degrees_text(point),
                (x, 0.0),
                xycoords=("data", "axes fraction"),
                xytext=(3, 3),
                textcoords="offset points",
                fontsize=7,
                color="0.25",
                va="bottom",
            )


def _degrees_text(point) -> str:
    if point.exact:
        exact = point.exact.replace("pi", "π").replace("-", "−")
        return f"{exact} ({np.degrees(point.theta1):.4g}°)"
    return f"{np.degrees(point.theta1):.6g}°"


def _shown(values: np.ndarray, revolute: bool) -> np.ndarray:
    """Degrees in (-180, 180] for angles, the value itself for lengths."""
    values = np.asarray(values, dtype=float)
    return np.atleast_1d(degrees_wrapped(values)) if revolute else values


def _segments(q1: np.ndarray, q2: np.ndarray, revolute1: bool = True, revolute2: bool = True):
    """Split a curve where an angle wraps, for drawing."""
    x, y = _shown(q1, revolute1), _shown(q2, revolute2)
    jumps = np.zeros(max(len(x) - 1, 0), dtype=bool)
    if revolute1:
        jumps |= np.abs(np.diff(x)) > 180
    if revolute2:
        jumps |= np.abs(np.diff(y)) > 180
    breaks = np.flatnonzero(jumps) + 1
    for xs, ys in zip(np.split(x, breaks), np.split(y, breaks), strict=True):
        if len(xs):
            yield xs, ys


def _seam_copies(pieces, revolute1: bool, revolute2: bool):
    """The pieces, plus a copy at -180 deg of a piece held at +180 deg (and the other way
    round) in either coordinate: a joint locked at pi is drawn on both edges."""
    for x, y in pieces:
        yield x, y
        if revolute1 and _on_seam(x):
            yield -x, y
        if revolute2 and _on_seam(y):
            yield x, -y


def _on_seam(values: np.ndarray) -> bool:
    """True if every value (degrees) lies on the +-180 deg seam (`SEAM`)."""
    return bool(len(values)) and bool(np.all(np.abs(np.abs(values) - 180.0) < SEAM))


def _save(fig: Figure, path: Path) -> Path:
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        fig.savefig(tmp, format=path.suffix[1:])
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)
    return path
