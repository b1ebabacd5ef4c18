"""Figures of the documentation drawn during the build (``python figures.py NAME FOLDER``).

``dh``: the standard Denavit-Hartenberg convention of loopmodes, drawn from the transform
itself: frame i-1, then ``Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`` with example values,
projected orthographically, with the four parameters marked where they are measured.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from loopmodes.kinematics.chain import dh_matrix

THETA, D, A, ALPHA = np.radians(55.0), 1.3, 2.2, np.radians(50.0)
ELEV, AZIM = np.radians(18.0), np.radians(-62.0)
INK, AXIS, NORMAL, MUTED = "#1f2933", "#1864ab", "#c2255c", "#7b8794"


def _camera() -> np.ndarray:
    """Rows: screen right, screen up (orthographic view from elevation and azimuth)."""
    view = np.array([np.cos(ELEV) * np.cos(AZIM), np.cos(ELEV) * np.sin(AZIM), np.sin(ELEV)])
    right = np.cross([0.0, 0.0, 1.0], view)
    right /= np.linalg.norm(right)
    up = np.cross(view, right)
    return np.array([right, up])


P = _camera()


def _xy(points) -> np.ndarray:
    return np.atleast_2d(np.asarray(points, dtype=float)) @ P.T


def _line(ax, a, b, **style) -> None:
    pts = _xy([a, b])
    ax.plot(pts[:, 0], pts[:, 1], **style)


def _arrow(ax, start, vector, color, label, offset=(0.0, 0.0), width=1.8) -> None:
    a, b = _xy([start, np.asarray(start) + vector])
    ax.annotate(
        "",
        xy=b,
        xytext=a,
        arrowprops={"arrowstyle": "-|>", "color": color, "lw": width, "mutation_scale": 14},
    )
    ax.text(b[0] + offset[0], b[1] + offset[1], label, color=color, fontsize=12)


def _arc(ax, centre, u, v, angle, radius, color, label, label_at=0.5, offset=(0.0, 0.0)):
    """Arc from direction u towards v (orthonormal) through ``angle``, arrow at its end."""
    t = np.linspace(0.0, angle, 40)
    pts = np.asarray(centre) + radius * (np.outer(np.cos(t), u) + np.outer(np.sin(t), v))
    xy = _xy(pts)
    ax.plot(xy[:-3, 0], xy[:-3, 1], color=color, lw=1.6)
    ax.annotate(
        "",
        xy=xy[-1],
        xytext=xy[-4],
        arrowprops={"arrowstyle": "-|>", "color": color, "lw": 1.6, "mutation_scale": 12},
    )
    k = int(label_at * (len(xy) - 1))
    ax.text(xy[k, 0] + offset[0], xy[k, 1] + offset[1], label, color=color, fontsize=13)


def dh_figure() -> Figure:
    """The D-H convention: frames i-1 and i and the parameters theta, d, a, alpha."""
    fig = Figure(figsize=(7.4, 5.6), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_aspect("equal")
    ax.axis("off")
    T = np.array(  # frame i in frame i-1, by the package's own D-H matrix
        dh_matrix(np.cos(THETA), np.sin(THETA), np.cos(ALPHA), np.sin(ALPHA), A, D), dtype=float
    )
    o0, x0, z0 = np.zeros(3), np.array([1.0, 0, 0]), np.array([0, 0, 1.0])
    h = D * z0  # H_{i-1}: foot of the common normal on axis i
    o1, x1, z1 = T[:3, 3], T[:3, 0], T[:3, 2]
    y0 = np.cross(z0, x0)
    # joint axes: joint i along Z_{i-1}, joint i+1 along Z_i
    _line(ax, o0 - 0.9 * z0, o0 + 2.6 * z0, color=AXIS, lw=1.2, ls="-.")
    _line(ax, o1 - 1.5 * z1, o1 + 1.9 * z1, color=AXIS, lw=1.2, ls="-.")
    a = _xy(o0 + 2.6 * z0)[0]
    ax.text(a[0] + 0.05, a[1], "axis of joint i", color=AXIS, fontsize=10, va="bottom")
    b = _xy(o1 - 1.5 * z1)[0]
    ax.text(b[0] + 0.05, b[1], "axis of joint i+1", color=AXIS, fontsize=10, va="top")
    # frame i-1
    _arrow(ax, o0, 1.4 * x0, INK, r"$X_{i-1}$", (-0.35, -0.25))
    _arrow(ax, o0, 0.9 * y0, MUTED, r"$Y_{i-1}$", (0.05, -0.05), width=1.0)
    _arrow(ax, o0, 1.9 * z0, INK, r"$Z_{i-1}$", (-0.55, -0.1))
    p = _xy(o0)[0]
    ax.text(p[0] - 0.45, p[1] - 0.2, r"$O_{i-1}$", color=INK, fontsize=12)
    # the common normal from H_{i-1} to O_i, along X_i
    _line(ax, h, o1, color=NORMAL, lw=3.0)
    _line(ax, h, h + 1.1 * x0, color=MUTED, lw=1.0, ls="--")  # X_{i-1} moved up to H
    q = _xy(h)[0]
    ax.text(q[0] - 0.55, q[1] + 0.05, r"$H_{i-1}$", color=INK, fontsize=12)
    # frame i
    _arrow(ax, o1, 1.2 * x1, INK, r"$X_i$", (0.05, -0.1))
    _arrow(ax, o1, 1.5 * z1, INK, r"$Z_i$", (0.05, 0.0))
    _line(ax, o1, o1 + 1.1 * z0, color=MUTED, lw=1.0, ls="--")  # Z_{i-1} moved to O_i
    r = _xy(o1)[0]
    ax.text(r[0] + 0.08, r[1] - 0.3, r"$O_i$", color=INK, fontsize=12)
    # the parameters
    _arc(ax, h, x0, y0, THETA, 1.05, NORMAL, r"$\theta_i$", 0.35, (0.06, -0.05))
    d_at = _xy([o0, h])
    ax.annotate(
        "",
        xy=d_at[1] + (-0.22, 0),
        xytext=d_at[0] + (-0.22, 0),
        arrowprops={"arrowstyle": "<|-|>", "color": NORMAL, "lw": 1.4},
    )
    d_mid = d_at.mean(axis=0)
    ax.text(d_mid[0] - 0.55, d_mid[1], r"$d_i$", color=NORMAL, fontsize=13)
    mid = _xy((h + o1) / 2)[0]
    ax.text(mid[0] - 0.05, mid[1] + 0.15, r"$a_i$", color=NORMAL, fontsize=13)
    w = np.cross(x1, z0)  # Z_i = cos(alpha) Z_{i-1} + sin(alpha) w, w normal to X_i
    _arc(ax, o1, z0, w, ALPHA, 0.8, NORMAL, r"$\alpha_i$", 0.55, (0.04, 0.04))
    ax.text(
        0.02,
        0.02,
        r"$T_i = R_z(\theta_i)\,T_z(d_i)\,T_x(a_i)\,R_x(\alpha_i)$: frame i-1 to frame i"
        "\n"
        r"$\theta_i$ about $Z_{i-1}$ from $X_{i-1}$ to $X_i$;  $d_i$ along $Z_{i-1}$ from "
        r"$O_{i-1}$ to $H_{i-1}$;"
        "\n"
        r"$a_i$ along $X_i$ from $H_{i-1}$ to $O_i$;  $\alpha_i$ about $X_i$ from $Z_{i-1}$ "
        r"to $Z_i$",
        transform=ax.transAxes,
        fontsize=9.5,
        color=INK,
        va="bottom",
    )
    pts = _xy([o0 - 0.9 * z0, o0 + 2.9 * z0, o1 - 1.5 * z1, o1 + 2.1 * z1, o1 + 1.4 * x1, y0])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    ax.set_xlim(lo[0] - 0.9, hi[0] + 1.3)
    ax.set_ylim(lo[1] - 1.15, hi[1] + 0.3)
    return fig


FIGURES = {"dh": dh_figure}


def main(name: str, folder: Path) -> None:
    """Draw figure ``name`` into ``folder/NAME.png``."""
    folder.mkdir(parents=True, exist_ok=True)
    FIGURES[name]().savefig(folder / f"{name}.png", bbox_inches="tight", pad_inches=0.15)


if __name__ == "__main__":
    main(sys.argv[1], Path(sys.argv[2]))
