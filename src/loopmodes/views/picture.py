"""Static pictures of the solid model at one configuration (PNG, SVG), headless.

The figure is a `matplotlib.figure.Figure` on an Agg canvas; pyplot and the global style
are never touched. Every facet of the solid model (`loopmodes.geometry.solid`) is shaded by its
face normal (ambient + key light + head light; the hue is kept), facets turned away from
the camera are culled, facets inside another primitive are dropped and those crossing
one are refined, long ones are split, and matplotlib's painter's algorithm does the
rest. The 3D box is a cube (equal aspect), its axes hidden, and it is moved and scaled
to fill the space between the title and the legend. PNGs are drawn at twice the
resolution without antialiasing and averaged down (no seams between facets).

`save_picture` returns a `Picture` with the written paths, the raster image and the
`Camera` that maps base-frame points to image pixels, so that tests can compare the
picture with forward kinematics.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.image import imsave
from matplotlib.patches import Patch
from mpl_toolkits.mplot3d import Axes3D
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from loopmodes.geometry.solid import Box, Part, Primitive, SolidStyle, body_poses, placed_parts
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import DIVISOR_FLOOR, EXTENT_FLOOR, FACING
from loopmodes.views.still import joint_label_points

FORMATS = ("png", "svg")
"""File formats `save_picture` writes."""

_MAX_EDGE = 0.08  # longest triangle edge drawn, relative to the scene size (depth sorting)
_MAX_EDGE_FLAT = 0.025  # the same for flat faces (the base plate), which sort worse
_STROKE = 0.4  # points: facet outlines in the facet's colour, hides seams in vector output
_SUPERSAMPLE = 2  # PNG: facets drawn aliased at this many times the resolution, averaged
_MIN_EDGE = 0.01  # facets crossing another solid are split down to this size
_TITLE_HEIGHT = 0.11  # figure fractions reserved for the title and the legend
_LEGEND_HEIGHT = 0.07

_INSIDE_MARGIN = 1e-7
"""Depth (relative to the scene size) a triangle must be inside another solid to be hidden."""


@dataclass(frozen=True)
class View:
    """How to look at the solid model.

    Attributes
    ----------
    elev, azim, roll : float
        Camera angles, degrees (matplotlib's convention; Z_0 is vertical).
    projection : str
        ``"ortho"`` (engineering drawing) or ``"persp"``.
    frames : bool
        Draw the D-H frame triads.
    labels : bool
        Label the joints 1..n and S.
    legend : bool
        Legend of the link colours.
    title : bool or str
        True: the mechanism's title and the joint angles in degrees; a string: that
        string above the joint angles; False: no title.
    size : tuple of float
        Figure size, inches.
    dpi : float
        Pixels per inch of the PNG.
    fill : float
        Fraction of the free area (between title and legend) the model fills.
    """

    elev: float = 22.0
    azim: float = -58.0
    roll: float = 0.0
    projection: str = "ortho"
    frames: bool = False
    labels: bool = True
    legend: bool = True
    title: bool | str = True
    size: tuple[float, float] = (6.0, 6.0)
    dpi: float = 150.0
    fill: float = 0.94


@dataclass(frozen=True)
class Camera:
    """Map from base-frame points to image pixels of a drawn figure.

    Attributes
    ----------
    matrix : numpy.ndarray, shape (4, 4)
        matplotlib's 3D projection (base frame to the axes' 2D data coordinates).
    display : numpy.ndarray, shape (3, 3)
        Affine map from the 2D data coordinates to display pixels (origin bottom left).
    height : int
        Image height, pixels.
    """

    matrix: np.ndarray
    display: np.ndarray
    height: int

    def project(self, points: np.ndarray) -> np.ndarray:
        """Image coordinates of base-frame points.

        Parameters
        ----------
        points : array_like, shape (..., 3)
            Length units.

        Returns
        -------
        numpy.ndarray, shape (..., 2)
            (column, row) in pixels: x to the right, y down from the top-left corner of
            the image; pixel (i, j) covers [i, i + 1) x [j, j + 1).
        """
        p = np.asarray(points, dtype=float)
        h = np.concatenate([p, np.ones((*p.shape[:-1], 1))], axis=-1) @ self.matrix.T
        xy = h[..., :2] / h[..., 3:4]
        disp = np.concatenate([xy, np.ones((*xy.shape[:-1], 1))], axis=-1) @ self.display.T
        return np.stack([disp[..., 0], self.height - disp[..., 1]], axis=-1)


@dataclass(frozen=True)
class Picture:
    """What `save_picture` wrote and drew.

    Attributes
    ----------
    paths : dict of str to pathlib.Path
        File written for each format.
    theta : numpy.ndarray, shape (n,)
        The configuration, radians.
    image : numpy.ndarray of uint8, shape (height, width, 4)
        The PNG's pixels, RGBA.
    camera : Camera
    joint_pixels : numpy.ndarray, shape (n + 1, 2)
        Image coordinates of the D-H origins O_0..O_n (see `Camera.project`).
    center_pixel : numpy.ndarray or None, shape (2,)
        None for a rigid closure (no spherical joint).
        Image coordinates of the centre of S.
    colors : dict of str to RGBA
        Base colour of every drawn part, by part name.
    view : View
    """

    paths: dict[str, Path]
    theta: np.ndarray
    image: np.ndarray = field(repr=False)
    camera: Camera = field(repr=False)
    joint_pixels: np.ndarray
    center_pixel: np.ndarray | None
    colors: dict[str, tuple[float, float, float, float]] = field(repr=False)
    view: View

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) of the image, pixels."""
        return self.image.shape[1], self.image.shape[0]


def make_figure(
    mechanism: Mechanism,
    theta: np.ndarray,
    view: View | None = None,
    style: SolidStyle | None = None,
    **changes: object,
) -> tuple[Figure, Camera, list[Part]]:
    """Draw the solid model at a configuration on a new Agg figure.

    Parameters
    ----------
    mechanism : Mechanism
    theta : array_like, shape (n,)
        Joint angles, radians.
    view : View, optional
        Camera and decorations; defaults to ``View()``.
    style : SolidStyle, optional
        Proportions and colours of the solid model.
    **changes
        Fields of `View` to change, e.g. ``elev=30, frames=True``.

    Returns
    -------
    figure : matplotlib.figure.Figure
        On an Agg canvas, ``view.dpi``; facets stroked with their own colour (no seams
        in vector output). `save_picture` rasterizes it supersampled instead.
    camera : Camera
    parts : list of loopmodes.geometry.solid.Part
        The parts drawn, primitives in the base frame.
    """
    view = dataclasses.replace(view or View(), **changes)
    if view.projection not in ("ortho", "persp"):
        raise ValueError(f"projection must be 'ortho' or 'persp', got {view.projection!r}")
    theta = np.asarray(theta, dtype=float)
    style = style or SolidStyle()
    parts = placed_parts(mechanism, theta, style, frames=view.frames)
    pieces = [
        (k, prim, *prim.mesh(style.segments))
        for k, part in enumerate(parts)
        for prim in part.primitives
    ]

    fig = Figure(figsize=view.size, dpi=view.dpi, facecolor="white")
    canvas = FigureCanvasAgg(fig)
    w_in, h_in = view.size
    side = min(w_in, h_in)  # square axes: the same scale across and up the image
    ax = fig.add_axes((0.0, 0.0, side / w_in, side / h_in), axes_class=Axes3D)
    ax.set_facecolor("white")
    ax.set_proj_type(view.projection)
    ax.view_init(elev=view.elev, azim=view.azim, roll=view.roll)
    points = np.vstack([v for *_, v, _ in pieces])
    lo, hi = points.min(axis=0), points.max(axis=0)
    mid, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo))
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1.0, 1.0, 1.0))
    ax.set_axis_off()
    ax.computed_zorder = False
    canvas.draw()  # empty: fixes the axes' transforms
    _fit(fig, ax, points, view)

    eye = _eye(ax.get_proj(), view, mid)
    tris, colors = _visible_triangles(parts, pieces, eye, view, 2 * half, style.segments)
    coll = Poly3DCollection(
        tris,
        facecolors=colors,
        edgecolors=colors,
        linewidths=_STROKE,
        joinstyle="round",
        zsort="average",
    )
    ax.add_collection3d(coll)
    if view.labels:
        _label_joints(ax, mechanism, theta, half)
    if view.legend:
        _legend(fig, parts)
    if view.title:
        fig.text(
            0.5,
            0.985,
            _title_text(mechanism, theta, view.title),
            ha="center",
            va="top",
            fontsize=11,
            color="#222222",
        )
    height = round(fig.bbox.height)
    camera = Camera(
        matrix=np.array(ax.get_proj(), dtype=float),
        display=np.array(ax.transData.get_affine().get_matrix(), dtype=float),
        height=height,
    )
    return fig, camera, parts


def save_picture(
    mechanism: Mechanism,
    theta: np.ndarray,
    path: str | Path,
    *,
    formats: tuple[str, ...] | None = None,
    view: View | None = None,
    style: SolidStyle | None = None,
    **changes: object,
) -> Picture:
    """Write pictures of the solid model at a configuration.

    Parameters
    ----------
    mechanism : Mechanism
    theta : array_like, shape (n,)
        Joint angles, radians.
    path : str or pathlib.Path
        Output file. With ``formats`` given, its suffix is replaced by each format's.
    formats : tuple of str, optional
        Among ``"png"``, ``"svg"``; default: the suffix of ``path`` (png if none).
    view : View, optional
    style : SolidStyle, optional
    **changes
        Fields of `View` to change.

    Returns
    -------
    Picture
        Paths written, raster image, camera and the projected joint origins.
    """
    path = Path(path)
    if formats is None:
        formats = (path.suffix.lstrip(".").lower() or "png",)
    for fmt in formats:
        if fmt not in FORMATS:
            raise ValueError(f"unknown picture format {fmt!r}; expected one of {FORMATS}")
    view = dataclasses.replace(view or View(), **changes)
    fig, camera, parts = make_figure(mechanism, theta, view, style)
    image = _raster(fig, view)
    paths = {}
    for fmt in formats:
        out = path.with_suffix("." + fmt)
        out.parent.mkdir(parents=True, exist_ok=True)
        if fmt == "png":
            imsave(out, image, format="png", dpi=view.dpi)
        else:
            fig.savefig(out, format=fmt, dpi=view.dpi, facecolor="white")
        paths[fmt] = out
    theta = np.asarray(theta, dtype=float)
    origins = body_poses(mechanism, theta)[:, :3, 3]
    return Picture(
        paths=paths,
        theta=theta,
        image=image,
        camera=camera,
        joint_pixels=camera.project(origins),
        center_pixel=(
            camera.project(mechanism.dh.center)
            if mechanism.dh.closure.type == "spherical"
            else None
        ),
        colors={part.name: part.color for part in parts},
        view=view,
    )


# ----- helpers -------------------------------------------------------------------------
def _raster(fig: Figure, view: View) -> np.ndarray:
    """RGBA pixels (H, W, 4) of the figure at ``view.dpi``, supersampled.

    The facets are drawn without antialiasing and without strokes at ``_SUPERSAMPLE``
    times the resolution, then averaged down: no seams between facets, smooth edges.
    The figure is left as it was.
    """
    (coll,) = (c for c in fig.axes[0].collections if isinstance(c, Poly3DCollection))
    k = _SUPERSAMPLE
    coll.set_linewidth(0.0)
    coll.set_antialiased(False)
    fig.set_dpi(view.dpi * k)
    try:
        fig.canvas.draw()
        big = np.asarray(fig.canvas.buffer_rgba(), dtype=np.float64)
    finally:
        fig.set_dpi(view.dpi)
        coll.set_linewidth(_STROKE)
        coll.set_antialiased(True)
    height, width = round(fig.bbox.height), round(fig.bbox.width)
    big = big[: height * k, : width * k]
    small = big.reshape(height, k, width, k, 4).mean(axis=(1, 3))
    return np.round(small).astype(np.uint8)


def _eye(matrix: np.ndarray, view: View, mid: np.ndarray) -> np.ndarray:
    """Centre of projection, homogeneous (4,): a direction (w = 0) for orthographic views.

    It is the null vector of the rows of the projection giving x, y and w; its sign is
    chosen so that it lies on the viewer's side of the scene.
    """
    _, _, vt = np.linalg.svd(matrix[[0, 1, 3]])
    eye = vt[-1]
    el, az = np.radians(view.elev), np.radians(view.azim)
    toward = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    if np.dot(eye[:3] - eye[3] * mid, toward) < 0:
        eye = -eye
    return eye


def _fit(fig: Figure, ax: Axes3D, points: np.ndarray, view: View) -> None:
    """Move and scale the (square) 3D axes so that the points fill the free area."""
    xy = _project_2d(ax, points)
    frac = fig.transFigure.inverted().transform(ax.transData.transform(xy))
    b0, b1 = frac.min(axis=0), frac.max(axis=0)
    a0 = np.array([0.02, _LEGEND_HEIGHT if view.legend else 0.02])
    a1 = np.array([0.98, 1.0 - (_TITLE_HEIGHT if view.title else 0.02)])
    k = view.fill * float(np.min((a1 - a0) / np.maximum(b1 - b0, EXTENT_FLOOR)))
    pos = ax.get_position()
    origin = 0.5 * (a0 + a1) - k * (0.5 * (b0 + b1) - np.array([pos.x0, pos.y0]))
    ax.set_position((origin[0], origin[1], k * pos.width, k * pos.height))


def _project_2d(ax: Axes3D, points: np.ndarray) -> np.ndarray:
    h = np.column_stack([points, np.ones(len(points))]) @ np.asarray(ax.get_proj()).T
    return h[:, :2] / h[:, 3:4]


def _visible_triangles(
    parts: list[Part],
    pieces: list[tuple[int, Primitive, np.ndarray, np.ndarray]],
    eye: np.ndarray,
    view: View,
    size: float,
    segments: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Visible triangles (T, 3, 3) and their shaded RGBA colours (T, 4).

    Faces turned away from the eye are culled, long facets are split (better depth
    sorting), and facets lying inside another primitive's (convex) mesh are dropped:
    they are hidden, but the painter's algorithm could draw them over the surface that
    hides them.
    """
    el, az = np.radians(view.elev), np.radians(view.azim)
    toward = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    right = np.array([-np.sin(az), np.cos(az), 0.0])
    key = toward + 0.9 * np.cross(toward, right) - 0.6 * right
    key /= np.linalg.norm(key)
    tris, owner = [], []
    for g, (_, _, verts, faces) in enumerate(pieces):
        tri = verts[faces]
        tris.append(tri)
        owner.append(np.full(len(tri), g))
    tri, owner = np.concatenate(tris), np.concatenate(owner)
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), DIVISOR_FLOOR)
    to_eye = eye[:3] - eye[3] * tri.mean(axis=1)
    to_eye /= np.linalg.norm(to_eye, axis=1, keepdims=True)
    facing = np.einsum("ij,ij->i", normal, to_eye)
    keep = facing > FACING
    flat = np.array([isinstance(prim, Box) for _, prim, _, _ in pieces])[owner[keep]]
    limit = np.where(flat, _MAX_EDGE_FLAT, _MAX_EDGE) * size
    tri, parent = _bisect(tri[keep], limit)
    index = np.flatnonzero(keep)[parent]
    solids = [_convex(verts, faces) for _, _, verts, faces in pieces]
    done_t, done_i = [], []
    while len(tri):
        hidden, crossing = _inside(tri, owner[index], solids, _INSIDE_MARGIN * size)
        longest = np.max(np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2), axis=1)
        refine = crossing & (longest > _MIN_EDGE * size)
        final = ~hidden & ~refine
        done_t.append(tri[final])
        done_i.append(index[final])
        # Facets crossing another solid's surface are halved: the intersection gets sharp.
        tri, parent = _halve(tri[refine])
        index = index[refine][parent]
    tri, index = np.concatenate(done_t), np.concatenate(done_i)
    diffuse = np.clip(normal[index] @ key, 0.0, None)
    light = np.clip(0.34 + 0.52 * diffuse + 0.22 * facing[index], 0.0, 1.0)
    base = np.array([parts[pieces[g][0]].color for g in range(len(pieces))])[owner[index]]
    rgba = np.column_stack([base[:, :3] * light[:, None], base[:, 3]])
    return tri, rgba


def _convex(verts: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, ...]:
    """Bounding box and face planes of a convex mesh: (lower, upper, normals, offsets)."""
    lo, hi = verts.min(axis=0), verts.max(axis=0)
    face = verts[faces]
    normal = np.cross(face[:, 1] - face[:, 0], face[:, 2] - face[:, 0])
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), DIVISOR_FLOOR)
    offset = np.einsum("ij,ij->i", normal, face[:, 0])
    scale = float(np.max(hi - lo))
    _, first = np.unique(
        np.round(np.column_stack([normal, offset / scale]), 9), axis=0, return_index=True
    )  # one plane per set of coplanar faces
    return lo, hi, normal[first], offset[first]


def _inside(
    tri: np.ndarray, owner: np.ndarray, solids: list[tuple[np.ndarray, ...]], margin: float
) -> tuple[np.ndarray, np.ndarray]:
    """Which triangles lie inside another convex solid, and which cross one's surface.

    Parameters
    ----------
    tri : numpy.ndarray, shape (T, 3, 3)
    owner : numpy.ndarray of int, shape (T,)
        Index of the solid each triangle belongs to (never tested against itself).
    solids : list of tuple
        `_convex` of every solid.
    margin : float
        A vertex is inside when deeper than this below every face plane.

    Returns
    -------
    hidden, crossing : numpy.ndarray of bool, shape (T,)
        All three vertices inside one other solid; some but not all inside one.
    """
    hidden = np.zeros(len(tri), dtype=bool)
    crossing = np.zeros(len(tri), dtype=bool)
    lo_t, hi_t = tri.min(axis=1), tri.max(axis=1)
    for g, (lo, hi, normal, offset) in enumerate(solids):
        near = np.flatnonzero(np.all((hi_t > lo) & (lo_t < hi), axis=1) & (owner != g))
        if not len(near):
            continue
        points = tri[near].reshape(-1, 3)
        # A few spread-out planes first: most points are outside one of them already.
        step = max(1, len(normal) // 12)
        inside = np.max(points @ normal[::step].T - offset[::step], axis=1) < -margin
        rest = np.flatnonzero(inside)
        inside[rest] = np.max(points[rest] @ normal.T - offset, axis=1) < -margin
        inside = inside.reshape(-1, 3)
        every, some = inside.all(axis=1), inside.any(axis=1)
        hidden[near] |= every
        crossing[near] |= some & ~every
    return hidden, crossing & ~hidden


def _bisect(tris: np.ndarray, max_edge: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Halve triangles (T, 3, 3) until no edge exceeds ``max_edge`` (scalar or (T,)).

    Returns the triangles, orientation kept, and the index of the input triangle each
    comes from.
    """
    done_t, done_p = [], []
    parent = np.arange(len(tris))
    limit = np.broadcast_to(np.asarray(max_edge, dtype=float), (len(tris),))
    while len(tris):
        longest = np.max(np.linalg.norm(tris - np.roll(tris, 1, axis=1), axis=2), axis=1)
        big = longest > limit[parent]
        done_t.append(tris[~big])
        done_p.append(parent[~big])
        tris, half_parent = _halve(tris[big])
        parent = parent[big][half_parent]
    return np.concatenate(done_t), np.concatenate(done_p)


def _halve(tris: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split triangles (T, 3, 3) in two across their longest edge.

    Returns the halves (2 T, 3, 3), orientation kept, and the index of each one's parent.
    """
    edges = np.linalg.norm(tris - np.roll(tris, 1, axis=1), axis=2)  # edge k ends at vertex k
    # Rotate each triangle so that its longest edge is (v0, v1).
    start = (np.argmax(edges, axis=1) + 2) % 3
    idx = (start[:, None] + np.arange(3)) % 3
    t = np.take_along_axis(tris, idx[:, :, None], axis=1)
    m = 0.5 * (t[:, 0] + t[:, 1])
    first = np.stack([t[:, 0], m, t[:, 2]], axis=1)
    second = np.stack([m, t[:, 1], t[:, 2]], axis=1)
    parent = np.arange(len(tris))
    return np.concatenate([first, second]), np.concatenate([parent, parent])


def _label_joints(ax: Axes3D, mechanism: Mechanism, theta: np.ndarray, half: float) -> None:
    """Number the joints at their origins O_0..O_{n-1} and mark S; coincident ones share
    (`loopmodes.views.still.joint_label_points`)."""
    groups: list[tuple[np.ndarray, list[str]]] = []
    for name, p in joint_label_points(mechanism, theta):
        groups.append((p, [name]))
    xy = _project_2d(ax, np.array([p for p, _ in groups]))
    for (x, y), (_, members) in zip(xy, groups, strict=True):
        ax.annotate(
            ",".join(members),
            xy=(x, y),
            xycoords="data",
            xytext=(14, 14),
            textcoords="offset points",
            fontsize=9,
            color="#111111",
            ha="center",
            va="center",
            zorder=10,
            bbox={"boxstyle": "round,pad=0.25", "fc": "white", "ec": "#555555", "lw": 0.6},
            arrowprops={"arrowstyle": "-", "color": "#555555", "lw": 0.6, "shrinkB": 0},
        )


def _legend(fig: Figure, parts: list[Part]) -> None:
    handles = [
        Patch(facecolor=p.color, edgecolor="#333333", linewidth=0.5, label=f"link {p.body}")
        for p in parts
        if p.kind == "link"
    ]
    handles += [
        Patch(facecolor=p.color, edgecolor="#333333", linewidth=0.5, label="ground")
        for p in parts
        if p.kind == "ground"
    ]
    fig.legend(handles=handles, loc="lower center", fontsize=8, frameon=False, ncol=len(handles))


def _title_text(mechanism: Mechanism, theta: np.ndarray, title: bool | str) -> str:
    head = title if isinstance(title, str) else (mechanism.title or mechanism.name)
    deg = np.round(np.degrees(np.angle(np.exp(1j * theta))), 1)
    deg = np.where(deg == -180.0, 180.0, deg) + 0.0  # (-180, 180], no -0.0
    angles = ", ".join(f"θ{i} = {v:.1f}°" for i, v in enumerate(deg, start=1))
    return f"{head}\n{angles}"
