"""Solid model of a single-loop mechanism as triangle meshes, independent of any renderer.

The model is described once per rigid body, in the body's own D-H frame (frame 0 for the
ground, frame i for link i), as a few primitives (`Cylinder`, `Sphere`, `Box`, `Cone`):

- revolute joint i: a cylinder along Z_{i-1}, centred at O_{i-1}, carried by body i-1;
- prismatic joint i (a slider): a square sleeve along Z_{i-1} at O_{i-1}, carried by body
  i-1, through which link i's rail slides;
- link i: a rod from O_{i-1} to H_{i-1} along Z_{i-1} (offset d_i; at a prismatic joint
  the rail, long enough for the travel shown) and a rod from H_{i-1} to O_i along X_i
  (length a_i), with a sphere at the elbow; zero-length rods are skipped;
- a spherical closure: a ball at O_n, carried by the last link; a rigid closure
  (T_1 ... T_n = I): the last link is part of the base and is drawn in its colour;
- the ground: a bracket from the foot of joint 1 down (along -Z_0), across and up to S
  (spherical closure), on a thin base plate below everything shown (`SolidExtent`).

All sizes are fractions of the mechanism's typical length (`solid_scale`: the median
of its non-zero lengths), so that any mechanism is drawn with the same proportions.
`solid_parts` gives the body-frame description (used by the MJCF export); `solid_model`
places it at a configuration and returns one closed, outward-oriented triangle mesh per
part, in the base frame.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from loopmodes.kinematics.forward import frames
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import DIVISOR_FLOOR, ZERO_LENGTH

RGBA = tuple[float, float, float, float]

LINK_COLORS: tuple[RGBA, ...] = (
    (0.16, 0.42, 0.78, 1.0),  # blue
    (0.93, 0.52, 0.10, 1.0),  # orange
    (0.20, 0.62, 0.36, 1.0),  # green
    (0.58, 0.32, 0.72, 1.0),  # purple
    (0.80, 0.66, 0.12, 1.0),  # ochre
    (0.10, 0.62, 0.66, 1.0),  # teal
)
"""Default link colours, RGBA in [0, 1], cycled for link 1, 2, ..."""

AXIS_COLORS: tuple[RGBA, RGBA, RGBA] = (
    (0.85, 0.10, 0.10, 1.0),
    (0.10, 0.70, 0.10, 1.0),
    (0.10, 0.20, 0.90, 1.0),
)
"""Colours of the X, Y, Z arrows of a frame triad."""

_SAME_DIRECTION = 1e-6
"""Radians: directions this close (or this close to opposite) count as equal (opposite)."""
_MEETING_HINGES = 1e-6
"""|sin alpha| above which two hinges meet at an angle (a corner plate)."""
_PARALLEL_HINGES = 1e-9
"""|sin alpha| at most which two hinges are parallel."""


@dataclass(frozen=True)
class SolidStyle:
    """Proportions and colours of the solid model.

    Every length is a fraction of the mechanism's typical length, `solid_scale`.

    Attributes
    ----------
    joint_radius, joint_half_length : float
        Revolute joint cylinder.
    link_radius : float
        Link rods, on average: link i of n has radius
        ``link_radius * max(0.5, 1 + link_taper * ((n + 1) / 2 - i))``, so that links lying on one
        another (folded configurations) stay distinguishable.
    link_taper : float
        Relative change of the rod radius from one link to the next.
    ball_radius : float
        Spherical joint.
    ground_radius : float
        Rods of the ground bracket.
    ground_drop : float
        Distance of the bracket below the lower of O_0 and S, along -Z_0, beyond the foot
        of joint 1.
    plate_thickness, plate_margin : float
        Base plate under the bracket.
    frame_length, frame_radius : float
        Arrows of the frame triads.
    rail_margin : float
        Rail of a prismatic joint beyond its travel, at each end.
    link_colors : tuple of RGBA
        Cycled over the links.
    joint_color, ball_color, ground_color : RGBA
    segments : int
        Facets around a cylinder or a sphere.
    """

    joint_radius: float = 0.09
    joint_half_length: float = 0.18
    link_radius: float = 0.042
    link_taper: float = 0.12
    ball_radius: float = 0.12
    ground_radius: float = 0.05
    ground_drop: float = 0.3
    plate_thickness: float = 0.035
    plate_margin: float = 0.22
    frame_length: float = 0.4
    frame_radius: float = 0.013
    rail_margin: float = 0.25
    link_colors: tuple[RGBA, ...] = LINK_COLORS
    joint_color: RGBA = (0.33, 0.35, 0.38, 1.0)
    ball_color: RGBA = (0.50, 0.52, 0.56, 1.0)
    ground_color: RGBA = (0.80, 0.80, 0.82, 1.0)
    segments: int = 32


@dataclass(frozen=True)
class SolidExtent:
    """Where the mechanism goes in the configurations shown, for the fixed parts.

    Attributes
    ----------
    floor : float or None
        Height (base-frame z) below which nothing shown reaches: the base plate goes
        below it. None: below O_0 and S only.
    travel : mapping of int to (float, float)
        Range of d_i of each prismatic joint i (1-based) shown, length units: its rail
        covers it. Joints not given: 0 to twice the typical length.
    crowded : bool
        True when a joint of a configuration shown comes onto the Z_0 axis below joint 1,
        where the ground post stands (it then stands beside, so that it does not run
        through that joint).
    """

    floor: float | None = None
    travel: Mapping[int, tuple[float, float]] = field(default_factory=dict)
    crowded: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "travel", MappingProxyType(dict(self.travel)))

    @classmethod
    def of(cls, mechanism: Mechanism, theta: np.ndarray) -> SolidExtent:
        """The extent of a set of configurations, shape (N, n)."""
        theta = np.atleast_2d(np.asarray(theta, dtype=float))
        poses = frames(mechanism.dh, theta)
        points = poses[..., :3, 3]
        lowest = float(points[..., 2].min())
        dh = mechanism.dh
        # the elbows H_{i-1} = O_{i-1} + d_i Z_{i-1} and the joints' reach along Z
        d = np.where(dh.revolute, dh.d, theta)
        elbows = points[:, :-1, :] + d[..., None] * poses[:, :-1, :3, 2]
        lowest = min(lowest, float(elbows[..., 2].min()))
        travel = {
            i + 1: (float(theta[:, i].min()), float(theta[:, i].max()))
            for i in range(dh.n)
            if not dh.revolute[i]
        }
        near = 0.1 * solid_scale(mechanism)
        moving = points[:, 1:-1, :] if dh.closure.type == "rigid" else points[:, 1:, :]
        crowded = bool(np.any((np.linalg.norm(moving[..., :2], axis=-1) < near)
                              & (moving[..., 2] < -near)))  # fmt: skip
        return cls(floor=lowest, travel=travel, crowded=crowded)


# ----- primitives ----------------------------------------------------------------------
@dataclass(frozen=True)
class Cylinder:
    """Solid cylinder between two points.

    Attributes
    ----------
    p0, p1 : numpy.ndarray, shape (3,)
        Centres of the two end faces, length units.
    radius : float
    """

    p0: np.ndarray
    p1: np.ndarray
    radius: float

    def mesh(self, segments: int) -> tuple[np.ndarray, np.ndarray]:
        """Closed mesh: vertices (2 segments + 2, 3) and faces (4 segments, 3)."""
        u, v, _ = _basis(self.p1 - self.p0)
        ring = _ring(u, v, self.radius, segments)
        verts = np.vstack([self.p0 + ring, self.p1 + ring, self.p0, self.p1])
        k = np.arange(segments)
        k1 = (k + 1) % segments
        n = segments
        c0 = np.full(n, 2 * n)
        c1 = np.full(n, 2 * n + 1)
        faces = np.concatenate(
            [
                np.stack([k, k1, n + k1], axis=1),
                np.stack([k, n + k1, n + k], axis=1),
                np.stack([c0, k1, k], axis=1),
                np.stack([c1, n + k, n + k1], axis=1),
            ]
        )
        return verts, faces

    def transformed(self, pose: np.ndarray) -> Cylinder:
        """The cylinder moved by a 4x4 rigid transform."""
        return Cylinder(_apply(pose, self.p0), _apply(pose, self.p1), self.radius)


@dataclass(frozen=True)
class Cone:
    """Solid cone from a base disc to a tip.

    Attributes
    ----------
    p0 : numpy.ndarray, shape (3,)
        Centre of the base disc.
    p1 : numpy.ndarray, shape (3,)
        Tip.
    radius : float
        Base radius.
    """

    p0: np.ndarray
    p1: np.ndarray
    radius: float

    def mesh(self, segments: int) -> tuple[np.ndarray, np.ndarray]:
        """Closed mesh: vertices (segments + 2, 3) and faces (2 segments, 3)."""
        u, v, _ = _basis(self.p1 - self.p0)
        verts = np.vstack([self.p0 + _ring(u, v, self.radius, segments), self.p1, self.p0])
        k = np.arange(segments)
        k1 = (k + 1) % segments
        tip = np.full(segments, segments)
        base = np.full(segments, segments + 1)
        faces = np.concatenate([np.stack([k, k1, tip], axis=1), np.stack([base, k1, k], axis=1)])
        return verts, faces

    def transformed(self, pose: np.ndarray) -> Cone:
        """The cone moved by a 4x4 rigid transform."""
        return Cone(_apply(pose, self.p0), _apply(pose, self.p1), self.radius)


@dataclass(frozen=True)
class Sphere:
    """Solid ball.

    Attributes
    ----------
    center : numpy.ndarray, shape (3,)
    radius : float
    """

    center: np.ndarray
    radius: float

    def mesh(self, segments: int) -> tuple[np.ndarray, np.ndarray]:
        """Closed UV-sphere mesh with ``segments`` meridians and ``segments // 2`` zones."""
        n_lon, n_lat = segments, max(segments // 2, 2)
        polar = np.pi * np.arange(1, n_lat) / n_lat
        lon = 2 * np.pi * np.arange(n_lon) / n_lon
        st, ct = np.sin(polar)[:, None], np.cos(polar)[:, None]
        rings = np.stack(
            [st * np.cos(lon), st * np.sin(lon), np.broadcast_to(ct, (n_lat - 1, n_lon))], axis=-1
        ).reshape(-1, 3)
        verts = self.center + self.radius * np.vstack([rings, [0, 0, 1], [0, 0, -1]])
        top, bottom = len(rings), len(rings) + 1
        k = np.arange(n_lon)
        k1 = (k + 1) % n_lon
        faces = [np.stack([np.full(n_lon, top), k, k1], axis=1)]
        for j in range(n_lat - 2):
            a, b = j * n_lon, (j + 1) * n_lon
            faces.append(np.stack([a + k, b + k, b + k1], axis=1))
            faces.append(np.stack([a + k, b + k1, a + k1], axis=1))
        last = (n_lat - 2) * n_lon
        faces.append(np.stack([np.full(n_lon, bottom), last + k1, last + k], axis=1))
        return verts, np.concatenate(faces)

    def transformed(self, pose: np.ndarray) -> Sphere:
        """The ball moved by a 4x4 rigid transform."""
        return Sphere(_apply(pose, self.center), self.radius)


@dataclass(frozen=True)
class Box:
    """Solid rectangular box.

    Attributes
    ----------
    center : numpy.ndarray, shape (3,)
    rotation : numpy.ndarray, shape (3, 3)
        Columns are the box axes.
    half_extents : numpy.ndarray, shape (3,)
        Half sizes along the box axes.
    """

    center: np.ndarray
    rotation: np.ndarray
    half_extents: np.ndarray

    def mesh(self, segments: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Closed mesh: 8 vertices, 12 faces (``segments`` is ignored)."""
        corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
        verts = self.center + (corners * self.half_extents) @ self.rotation.T
        # Corner index = 4 * (x > 0) + 2 * (y > 0) + (z > 0).
        quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
        faces = [(a, b, c) for a, b, c, _ in quads] + [(a, c, d) for a, _, c, d in quads]
        return verts, np.array(faces, dtype=np.int64)

    def transformed(self, pose: np.ndarray) -> Box:
        """The box moved by a 4x4 rigid transform."""
        return Box(_apply(pose, self.center), pose[:3, :3] @ self.rotation, self.half_extents)


Primitive = Cylinder | Cone | Sphere | Box


# ----- parts and meshes ----------------------------------------------------------------
@dataclass(frozen=True)
class Part:
    """One coloured part of the solid model, described in the frame of its body.

    Attributes
    ----------
    name : str
        ``"ground"``, ``"joint1"``.., ``"link1"``.., ``"spherical"``, ``"frame0.x"``..
    kind : str
        ``"ground"``, ``"joint"``, ``"link"``, ``"spherical"`` or ``"frame"``.
    body : int
        Rigid body carrying the part: 0 for the ground, i for link i (D-H frame i).
    color : RGBA
    primitives : tuple of Cylinder, Cone, Sphere or Box
        In the body frame, length units.
    """

    name: str
    kind: str
    body: int
    color: RGBA
    primitives: tuple[Primitive, ...]

    def triangulated(self, segments: int) -> Mesh:
        """The part as a `Mesh`, in the frame its primitives are given in (the body's, or
        the base frame after `placed_parts`)."""
        vertices, faces = self.mesh(segments)
        return Mesh(self.name, self.kind, self.body, self.color, vertices,
                    faces.astype(np.int64))  # fmt: skip

    def mesh(self, segments: int) -> tuple[np.ndarray, np.ndarray]:
        """All primitives as one mesh: vertices (V, 3) and faces (F, 3), part frame."""
        verts, faces, offset = [], [], 0
        for prim in self.primitives:
            v, f = prim.mesh(segments)
            verts.append(v)
            faces.append(f + offset)
            offset += len(v)
        return np.vstack(verts), np.vstack(faces)


@dataclass(frozen=True)
class Mesh:
    """Triangle mesh of one part, in the base frame.

    Attributes
    ----------
    name, kind : str
        As in `Part`.
    body : int
        Rigid body carrying the part (0 ground, i link i).
    color : RGBA
        Red, green, blue, alpha in [0, 1].
    vertices : numpy.ndarray, shape (V, 3)
        Base-frame coordinates, length units of the mechanism.
    faces : numpy.ndarray of int64, shape (F, 3)
        Vertex indices; counter-clockwise seen from outside (outward normals). Every
        primitive is a closed surface: each edge is shared by exactly two faces.
    """

    name: str
    kind: str
    body: int
    color: RGBA
    vertices: np.ndarray = field(repr=False)
    faces: np.ndarray = field(repr=False)

    def face_normals(self) -> np.ndarray:
        """Unit outward normals, shape (F, 3)."""
        tri = self.vertices[self.faces]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), DIVISOR_FLOOR)


def solid_parts(
    mechanism: Mechanism,
    style: SolidStyle | None = None,
    *,
    frames: bool = False,
    extent: SolidExtent | None = None,
) -> list[Part]:
    """The solid model of a mechanism, each part in the frame of the body carrying it.

    Parameters
    ----------
    mechanism : Mechanism
        A serial chain of revolute and prismatic joints, closed by a spherical joint at
        ``dh.center`` or rigidly (the last frame is the base frame).
    style : SolidStyle, optional
        Proportions (relative to `solid_scale`) and colours.
    frames : bool
        Add a triad (X, Y, Z arrows) at every D-H frame 0..n.
    extent : SolidExtent, optional
        Where the configurations shown go: the base plate below them, the rails of the
        prismatic joints over their travel.

    Returns
    -------
    list of Part
        Ground, joints 1..n, links 1..n, the spherical joint (spherical closure), then
        the frame arrows. With a rigid closure link n is fixed to the base (body n is
        frame n = frame 0) and drawn in the ground colour.
    """
    style = style or SolidStyle()
    extent = extent or SolidExtent()
    dh = mechanism.dh
    n = dh.n
    scale = solid_scale(mechanism)
    eps = ZERO_LENGTH * mechanism.length_scale
    spherical = dh.closure.type == "spherical"
    anchor = joint_anchor(mechanism)
    parts = [_ground(dh.center if spherical else None, style, scale, extent.floor, anchor,
                     beside=not dh.revolute[0] or extent.crowded)]  # fmt: skip
    parts += [_joint(dh, i, style, scale, anchor) for i in range(1, n + 1)]
    for i in range(1, n + 1):
        prims = _link_primitives(dh, i, style, scale, anchor, extent, eps)
        color = style.link_colors[(i - 1) % len(style.link_colors)]
        if i == n and not spherical:
            color = style.ground_color
        parts.append(Part(f"link{i}", "link", i, color, tuple(prims)))
    if spherical:
        ball = Sphere(_vec(0, 0, 0), style.ball_radius * scale)
        parts.append(Part("spherical", "spherical", n, style.ball_color, (ball,)))
    if frames:
        parts.extend(_triads(n, style, scale))
    return parts


def placed_parts(
    mechanism: Mechanism,
    theta: np.ndarray,
    style: SolidStyle | None = None,
    *,
    frames: bool = False,
    extent: SolidExtent | None = None,
) -> list[Part]:
    """The parts of `solid_parts` with their primitives moved to the base frame.

    Parameters
    ----------
    mechanism : Mechanism
    theta : array_like, shape (n,)
        Joint angles, radians.
    style : SolidStyle, optional
    frames : bool
        Add the D-H frame triads.
    extent : SolidExtent, optional

    Returns
    -------
    list of Part
        Same parts, ``primitives`` in base-frame coordinates.
    """
    poses = body_poses(mechanism, theta)
    return [
        dataclasses.replace(
            part, primitives=tuple(p.transformed(poses[part.body]) for p in part.primitives)
        )
        for part in solid_parts(mechanism, style, frames=frames, extent=extent)
    ]


def solid_model(
    mechanism: Mechanism,
    theta: np.ndarray,
    style: SolidStyle | None = None,
    *,
    frames: bool = False,
    extent: SolidExtent | None = None,
) -> list[Mesh]:
    """Triangle meshes of the solid model at one configuration, in the base frame.

    Parameters
    ----------
    mechanism : Mechanism
    theta : array_like, shape (n,)
        Joint angles theta_1..theta_n, radians. The loop need not close: the ball then
        sits at O_n and the ground's post still ends at S.
    style : SolidStyle, optional
    frames : bool
        Add the D-H frame triads.
    extent : SolidExtent, optional

    Returns
    -------
    list of Mesh
        One mesh per part (see `solid_parts`); each is the union of the closed meshes of
        the part's primitives.
    """
    style = style or SolidStyle()
    parts = placed_parts(mechanism, theta, style, frames=frames, extent=extent)
    return [part.triangulated(style.segments) for part in parts]


def joint_anchor(mechanism: Mechanism) -> float:
    """Where along its axis each joint is drawn, from the frame origin O_{i-1}.

    0 for most loops. When every joint axis passes through one point (a spherical linkage:
    revolute joints, every a_i = d_i = 0, a rigid closure or S at that point) the links
    would all collapse onto it; the joints are then drawn on a sphere of radius
    `solid_scale` about it, and the links as arcs of great circles between them.

    Parameters
    ----------
    mechanism : Mechanism

    Returns
    -------
    float
        Length units.
    """
    dh = mechanism.dh
    tol = ZERO_LENGTH * mechanism.length_scale
    concurrent = (
        all(dh.revolute)
        and np.abs(dh.a).max() <= tol
        and np.abs(dh.d).max() <= tol
        and (dh.closure.type == "rigid" or np.linalg.norm(dh.center) <= tol)
    )
    return solid_scale(mechanism) if concurrent else 0.0


def _arc(start: np.ndarray, end: np.ndarray, radius: float, style: SolidStyle) -> list:
    """Rods along the great-circle arc from ``start`` to ``end`` (same length, about the
    origin), with rounded joins; a ball if the two points coincide."""
    angle = float(np.arccos(np.clip(start @ end / (start @ start), -1.0, 1.0)))
    if angle < _SAME_DIRECTION:
        return [Sphere(start, 1.5 * radius)]
    steps = max(2, int(np.ceil(angle / (np.pi / 12))))
    if np.pi - angle < _SAME_DIRECTION:  # antipodal: any great circle; take the one through +x
        middle = np.linalg.norm(start) * _basis(start)[0]
        return _arc(start, middle, radius, style) + _arc(middle, end, radius, style)
    t = np.linspace(0.0, 1.0, steps + 1)[:, None]
    points = (np.sin((1 - t) * angle) * start + np.sin(t * angle) * end) / np.sin(angle)
    rods: list = [Cylinder(p, q, radius) for p, q in itertools.pairwise(points)]
    rods += [Sphere(p, _corner(radius, style)) for p in points[1:-1]]
    return rods


def solid_scale(mechanism: Mechanism) -> float:
    """Typical length of a mechanism, the unit of the solid model's proportions.

    The median of the non-zero |a_i|, |d_i| (revolute joints) and of |S - O_0| (the ground
    link of a spherical closure): unlike
    the largest length it is not dominated by one long link, so that joints stay in
    proportion to most links.

    Parameters
    ----------
    mechanism : Mechanism

    Returns
    -------
    float
        Length units; ``mechanism.length_scale`` if every length is zero.
    """
    dh = mechanism.dh
    ground = [np.linalg.norm(dh.center)] if dh.closure.type == "spherical" else []
    lengths = np.abs(np.concatenate([dh.a, dh.d, ground]))
    lengths = lengths[lengths > ZERO_LENGTH * mechanism.length_scale]
    return float(np.median(lengths)) if len(lengths) else mechanism.length_scale


def body_poses(mechanism: Mechanism, theta: np.ndarray) -> np.ndarray:
    """Poses of the bodies (ground, links 1..n) in the base frame.

    Parameters
    ----------
    mechanism : Mechanism
    theta : array_like, shape (n,)
        Joint angles, radians.

    Returns
    -------
    numpy.ndarray, shape (n + 1, 4, 4)
        D-H frames 0..n.
    """
    theta = np.asarray(theta, dtype=float)
    if theta.shape != (mechanism.dh.n,):
        raise ValueError(
            f"expected one configuration of shape ({mechanism.dh.n},), got shape {theta.shape}"
        )
    return frames(mechanism.dh, theta)


# ----- helpers -------------------------------------------------------------------------
def _ground(
    center,
    style: SolidStyle,
    scale: float,
    floor: float | None,
    anchor: float = 0.0,
    beside: bool = False,
) -> Part:
    """Bracket from the foot of joint 1 (drawn at ``anchor`` along Z_0) down, across and up
    to S (none without S), on a base plate below ``floor``. With ``beside`` (joint 1
    prismatic: its rail slides along Z_0 through the sleeve) the post stands beside the
    rail, joined to the sleeve by an arm along X_0, instead of on the rail's line."""
    origin = _vec(0, 0, 0) if center is None else np.asarray(center, dtype=float)
    eps = ZERO_LENGTH * max(scale, float(np.linalg.norm(origin)))
    r = style.ground_radius * scale
    lowest = min(0.0, float(origin[2]))
    if floor is not None:
        lowest = min(lowest, float(floor) - style.joint_half_length * scale)
    level = lowest - (style.joint_half_length + style.ground_drop) * scale
    foot0 = _vec(0, 0, level)
    foot_s = _vec(origin[0], origin[1], level)
    top0 = _vec(0, 0, anchor - style.joint_half_length * scale)
    prims: list[Primitive] = []
    if beside:
        arm = _vec(4 * style.joint_radius * scale, 0, 0)
        prims += [Cylinder(_vec(0, 0, anchor), _vec(0, 0, anchor) + arm, r),
                  Sphere(_vec(0, 0, anchor) + arm, _corner(r, style))]  # fmt: skip
        top0 = _vec(0, 0, anchor) + arm
        foot0 = foot0 + arm
        if center is None:
            foot_s = foot0
    posts = [(top0, foot0)] if center is None else [(top0, foot0), (origin, foot_s)]
    for top, foot in posts:
        if np.linalg.norm(top - foot) > eps:
            prims.append(Cylinder(top, foot, r))
        prims.append(Sphere(foot, _corner(r, style)))
    span = foot_s - foot0
    length = float(np.linalg.norm(span))
    if length > eps:
        prims.append(Cylinder(foot0, foot_s, r))
        x = span / length
    else:
        x = _vec(1, 0, 0)
    rot = np.column_stack([x, np.cross(_vec(0, 0, 1), x), _vec(0, 0, 1)])
    margin = style.plate_margin * scale
    half_t = 0.5 * style.plate_thickness * scale
    plate = Box(
        center=0.5 * (foot0 + foot_s) - _vec(0, 0, 0.5 * r + half_t),  # bar half sunk in
        rotation=rot,
        half_extents=_vec(0.5 * length + margin, margin, half_t),
    )
    prims.append(plate)
    return Part("ground", "ground", 0, style.ground_color, tuple(prims))


def _joint(dh, i: int, style: SolidStyle, scale: float, anchor: float) -> Part:
    """Joint i (1-based), carried by body i - 1: a cylinder along Z_{i-1} (centred at
    ``anchor`` along it) for a revolute joint, a sleeve of square section around the
    rail for a prismatic one."""
    h = style.joint_half_length * scale
    if dh.revolute[i - 1]:
        axis: Primitive = Cylinder(
            _vec(0, 0, anchor - h), _vec(0, 0, anchor + h), style.joint_radius * scale
        )
    else:  # a sleeve of square section around the rail
        side = 1.25 * style.joint_radius * scale
        axis = Box(_vec(0, 0, 0), np.eye(3), _vec(side, side, h))
    return Part(f"joint{i}", "joint", i - 1, style.joint_color, (axis,))


def _link_primitives(
    dh, i: int, style: SolidStyle, scale: float, anchor: float, extent: SolidExtent, eps: float
) -> list[Primitive]:
    """Link i (1-based) in frame i: along Z_{i-1} an arc (concurrent axes), the rail of a
    prismatic joint, a corner plate (`_is_plate`) or a rod of length d_i; then a rod of
    length a_i along X_i, rounded at the elbow; a ball where the link has no length."""
    a, d = dh.a[i - 1], dh.d[i - 1]
    p, q = dh.cos_alpha[i - 1], dh.sin_alpha[i - 1]
    # Points of link i in frame i: O_{i-1}, H_{i-1} and O_i; Z_{i-1} in frame i.
    o_prev, h_prev, o_i = _vec(-a, -d * q, -d * p), _vec(-a, 0, 0), _vec(0, 0, 0)
    z_prev = _vec(0, q, p)
    taper = max(0.5, 1 + style.link_taper * ((dh.n + 1) / 2 - i))
    r_link = style.link_radius * scale * taper
    prims: list[Primitive] = []
    if anchor:  # concurrent axes: an arc on the sphere of radius `anchor`
        prims += _arc(anchor * z_prev, anchor * _vec(0, 0, 1), r_link, style)
    elif not dh.revolute[i - 1]:  # the rail slides through the sleeve at O_{i-1}
        travel = extent.travel.get(i, (0.0, 2.0 * scale))
        prims.append(_rail(h_prev, z_prev, travel, r_link, style, scale))
    elif _is_plate(dh, i, eps):
        # a corner between two groups of parallel hinges: the axes meet (a = 0) at an
        # angle, so the link is a plate in their plane carrying both (a Sarrus's plates)
        h = style.joint_half_length * scale
        prims.append(_plate(o_prev, z_prev, h, style.joint_radius * scale, r_link))
    elif abs(d) > eps:
        prims.append(Cylinder(o_prev, h_prev, r_link))
    if abs(a) > eps and not anchor:
        prims.append(Cylinder(h_prev, o_i, r_link))
    if len(prims) == 2 and not anchor:
        prims.append(Sphere(h_prev, _corner(r_link, style)))
    if not prims:  # coincident joint axes: keep the link visible and massive
        prims.append(Sphere(o_i, 1.5 * r_link))
    return prims


def _rail(h_prev: np.ndarray, z_prev: np.ndarray, travel: tuple[float, float], radius: float,
          style: SolidStyle, scale: float) -> Cylinder:  # fmt: skip
    """The rail of a prismatic joint along ``z_prev``, ending at the elbow ``h_prev`` (link
    frame): long enough that the sleeve stays on it over ``travel`` (d from, d to)."""
    lo, hi = travel
    margin = (style.joint_half_length + style.rail_margin) * scale
    # from beyond the sleeve's farthest position to the elbow H_{i-1} (or past it)
    far = h_prev - (hi + margin) * z_prev
    near = h_prev - min(0.0, lo - margin) * z_prev
    return Cylinder(far, near, radius)


def _is_plate(dh, i: int, eps: float) -> bool:
    """Link i (1-based) is a corner plate: its hinges meet at an angle (a_i = 0,
    alpha_i != 0, d_i != 0), and each is one of a group of parallel hinges (alpha = 0 on
    the links either side, cyclically): the plates of a Sarrus linkage."""
    n = dh.n
    before, after = (i - 2) % n, i % n
    return bool(
        abs(dh.a[i - 1]) <= eps and abs(dh.d[i - 1]) > eps
        and abs(dh.sin_alpha[i - 1]) > _MEETING_HINGES
        and dh.revolute[i - 1] and dh.revolute[after]
        and abs(dh.sin_alpha[before]) <= _PARALLEL_HINGES
        and abs(dh.sin_alpha[after]) <= _PARALLEL_HINGES
    )  # fmt: skip


def _plate(o_prev: np.ndarray, z_prev: np.ndarray, half: float, radius: float,
           thickness: float) -> Box:  # fmt: skip
    """A flat plate in the plane of two meeting hinge axes, covering both hinges: the
    previous hinge through ``o_prev`` along ``z_prev`` and this link's hinge along z at
    the origin (link frame), each ``half`` long either side, plus the joint radius."""
    u = z_prev / np.linalg.norm(z_prev)
    v = _vec(0, 0, 1) - u * u[2]
    v /= np.linalg.norm(v)
    w = np.cross(u, v)
    ends = np.array([o_prev - half * z_prev, o_prev + half * z_prev,
                     _vec(0, 0, -half), _vec(0, 0, half)])  # fmt: skip
    cu, cv = ends @ u, ends @ v
    center = u * (cu.max() + cu.min()) / 2 + v * (cv.max() + cv.min()) / 2
    extents = _vec((np.ptp(cu) / 2) + radius, (np.ptp(cv) / 2) + radius, thickness)
    return Box(center, np.column_stack([u, v, w]), extents)


def _triads(n: int, style: SolidStyle, scale: float) -> list[Part]:
    length, radius = style.frame_length * scale, style.frame_radius * scale
    tip = 0.22 * length
    parts = []
    for i in range(n + 1):
        for k, label in enumerate("xyz"):
            e = np.zeros(3)
            e[k] = 1.0
            shaft = Cylinder(np.zeros(3), (length - tip) * e, radius)
            head = Cone((length - tip) * e, length * e, 2.6 * radius)
            parts.append(Part(f"frame{i}.{label}", "frame", i, AXIS_COLORS[k], (shaft, head)))
    return parts


def _corner(radius: float, style: SolidStyle) -> float:
    """Radius of the ball rounding a corner between rods of ``radius``.

    Slightly below the rods' inscribed radius, so that the rods' facets hide the ball's
    band where they meet (no two facets nearly coincide, which would flicker in a
    painter's-algorithm picture).
    """
    return 0.99 * radius * np.cos(np.pi / style.segments)


def _apply(pose: np.ndarray, point: np.ndarray) -> np.ndarray:
    return pose[:3, :3] @ point + pose[:3, 3]


def _vec(x: float, y: float, z: float) -> np.ndarray:
    return np.array([x, y, z], dtype=float)


def _basis(direction: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Right-handed orthonormal (u, v, w) with w along ``direction``."""
    w = np.asarray(direction, dtype=float)
    w = w / np.linalg.norm(w)
    helper = np.array([1.0, 0.0, 0.0]) if abs(w[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(helper, w)
    u /= np.linalg.norm(u)
    return u, np.cross(w, u), w


def _ring(u: np.ndarray, v: np.ndarray, radius: float, segments: int) -> np.ndarray:
    phi = 2 * np.pi * np.arange(segments) / segments
    return radius * (np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v)
