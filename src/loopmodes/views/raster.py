"""A small, fast software renderer of the solid model (numpy z-buffer), for animations.

`loopmodes.views.picture` draws publication pictures with matplotlib (about a second each);
an animation needs a hundred frames in seconds. This module rasterizes the same solid
model (`loopmodes.geometry.solid.solid_parts`) directly:

- the parts are meshed once in their body frames (`RasterScene`); a frame only moves
  the meshes by the body poses of its configuration;
- orthographic camera (`OrthoCamera`, matplotlib's elevation/azimuth convention, Z_0 up);
- triangles facing away are culled, the others are scan-converted row by row (only the
  covered pixels are visited) and resolved by a z-buffer (``numpy.maximum.at`` on
  depth-and-triangle keys), so that intersecting solids are drawn exactly;
- flat shading with the same lights as `loopmodes.views.picture`, a dark outline where one
  part meets another or the background, supersampled and averaged down (antialiasing).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from loopmodes.geometry.solid import SolidExtent, SolidStyle, solid_parts, solid_scale
from loopmodes.kinematics.forward import frames as dh_frames
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import DIVISOR_FLOOR, EXTENT_FLOOR, FACING

_DEPTH_BITS = 40
_INDEX_BITS = 23

_DEGENERATE_TRIANGLE = 1e-12
"""|det| (pixels^2) of a triangle's edges at most this: the triangle is a line, not filled."""


@dataclass(frozen=True)
class OrthoCamera:
    """Orthographic camera looking at the base frame.

    Attributes
    ----------
    elev, azim : float
        Degrees, as in matplotlib: the camera sits in the direction
        (cos e cos a, cos e sin a, sin e) from the target; Z_0 is up on the image.
    target : numpy.ndarray, shape (3,)
        Base-frame point drawn at the image centre.
    pixels_per_unit : float
        Scale, image pixels per length unit.
    width, height : int
        Image size, pixels.
    """

    elev: float
    azim: float
    target: np.ndarray
    pixels_per_unit: float
    width: int
    height: int

    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unit vectors (right, up, toward the camera) in the base frame."""
        e, a = np.radians(self.elev), np.radians(self.azim)
        toward = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
        right = np.array([-np.sin(a), np.cos(a), 0.0])
        return right, np.cross(toward, right), toward

    def project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Image coordinates and depth of base-frame points.

        Parameters
        ----------
        points : array_like, shape (..., 3)

        Returns
        -------
        pixels : numpy.ndarray, shape (..., 2)
            (column, row): x to the right, y down from the top-left corner.
        depth : numpy.ndarray, shape (...)
            Distance towards the camera (larger is nearer), length units.
        """
        right, up, toward = self.basis()
        p = np.asarray(points, dtype=float) - self.target
        k = self.pixels_per_unit
        x = 0.5 * self.width + k * (p @ right)
        y = 0.5 * self.height - k * (p @ up)
        return np.stack([x, y], axis=-1), p @ toward

    @classmethod
    def fit(
        cls,
        points: np.ndarray,
        width: int,
        height: int,
        *,
        elev: float = 22.0,
        azim: float = -58.0,
        margin: float = 0.06,
    ) -> OrthoCamera:
        """A camera that shows every point, centred, with a margin (fraction of the size).

        Parameters
        ----------
        points : array_like, shape (..., 3)
            E.g. the vertices of the solid model at every configuration to be shown.
        width, height : int
        elev, azim : float
            Degrees.
        margin : float
            Free border on each side, fraction of the image size.
        """
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        probe = cls(elev, azim, np.zeros(3), 1.0, 0, 0)
        right, up, _ = probe.basis()
        u, v = points @ right, points @ up
        center_uv = np.array([u.min() + u.max(), v.min() + v.max()]) / 2
        span = np.array([np.ptp(u), np.ptp(v)])
        free = (1 - 2 * margin) * np.array([width, height], dtype=float)
        scale = float(np.min(free / np.maximum(span, EXTENT_FLOOR)))
        target = center_uv[0] * right + center_uv[1] * up
        return cls(elev, azim, target, scale, int(width), int(height))


@dataclass(frozen=True)
class RasterScene:
    """The solid model of a mechanism as triangles in the body frames, ready to render.

    Attributes
    ----------
    mechanism : Mechanism
    body : numpy.ndarray of int, shape (T,)
        Body carrying each triangle (0 ground, i link i).
    triangles : numpy.ndarray, shape (T, 3, 3)
        Vertices in the body frame.
    normals : numpy.ndarray, shape (T, 3)
        Outward unit normals in the body frame.
    colors : numpy.ndarray, shape (T, 3)
        Base colour, RGB in [0, 1].
    part : numpy.ndarray of int, shape (T,)
        Index of the part each triangle belongs to (outlines are drawn between parts).
    part_names : tuple of str
    """

    mechanism: Mechanism
    body: np.ndarray
    triangles: np.ndarray
    normals: np.ndarray
    colors: np.ndarray
    part: np.ndarray
    part_names: tuple[str, ...]

    @classmethod
    def build(
        cls,
        mechanism: Mechanism,
        style: SolidStyle | None = None,
        *,
        segments: int = 24,
        max_edge: float = 0.25,
        extent: SolidExtent | None = None,
    ) -> RasterScene:
        """Mesh the solid model once.

        Parameters
        ----------
        mechanism : Mechanism
        style : SolidStyle, optional
            Proportions and colours; its ``segments`` is replaced by ``segments``.
        segments : int
            Facets around a cylinder or a sphere.
        max_edge : float
            Longest triangle edge, relative to `loopmodes.geometry.solid.solid_scale` (long thin
            facets are split so that shading and depth stay accurate).
        extent : loopmodes.geometry.solid.SolidExtent, optional
            Where the configurations shown go (base plate below them, rails of the
            prismatic joints).
        """
        style = replace(style or SolidStyle(), segments=segments)
        tris, body, color, part, names = [], [], [], [], []
        for k, p in enumerate(solid_parts(mechanism, style, extent=extent)):
            names.append(p.name)
            for prim in p.primitives:
                v, f = prim.mesh(style.segments)
                t = v[f]
                tris.append(t)
                body.append(np.full(len(t), p.body))
                color.append(np.broadcast_to(np.array(p.color[:3]), (len(t), 3)))
                part.append(np.full(len(t), k))
        tri = np.concatenate(tris)
        index = np.arange(len(tri))
        tri, parent = _split_long(tri, max_edge * solid_scale(mechanism))
        index = index[parent]
        normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), DIVISOR_FLOOR)
        body = np.concatenate(body)[index]
        order = np.argsort(body, kind="stable")  # each body's triangles together
        return cls(
            mechanism=mechanism,
            body=body[order],
            triangles=tri[order],
            normals=normal[order],
            colors=np.concatenate(color)[index][order],
            part=np.concatenate(part)[index][order],
            part_names=tuple(names),
        )

    def world(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Triangles and normals in the base frame at a configuration.

        Parameters
        ----------
        theta : array_like, shape (n,)
            Joint angles, radians.

        Returns
        -------
        triangles : numpy.ndarray, shape (T, 3, 3)
        normals : numpy.ndarray, shape (T, 3)
        """
        poses = dh_frames(self.mechanism.dh, np.asarray(theta, dtype=float))
        tri = np.empty_like(self.triangles)
        normals = np.empty_like(self.normals)
        bounds = np.searchsorted(self.body, np.arange(len(poses) + 1))
        for b in range(len(poses)):  # triangles are grouped by body
            lo, hi = bounds[b], bounds[b + 1]
            if hi > lo:
                rot, shift = poses[b, :3, :3], poses[b, :3, 3]
                tri[lo:hi] = self.triangles[lo:hi] @ rot.T + shift
                normals[lo:hi] = self.normals[lo:hi] @ rot.T
        return tri, normals

    def vertices(self, theta: np.ndarray) -> np.ndarray:
        """All triangle vertices in the base frame, shape (3 T, 3) (to fit a camera)."""
        return self.world(theta)[0].reshape(-1, 3)


def render(
    scene: RasterScene,
    theta: np.ndarray,
    camera: OrthoCamera,
    *,
    supersample: int = 2,
    background: tuple[int, int, int] = (255, 255, 255),
    outline: bool = True,
) -> np.ndarray:
    """Draw the solid model at a configuration.

    Only the window of the image that the model covers is rasterized; the rest is
    background.

    Parameters
    ----------
    scene : RasterScene
    theta : array_like, shape (n,)
        Joint variables.
    camera : OrthoCamera
    supersample : int
        Samples per pixel along each axis (averaged: antialiasing).
    background : tuple of int
        RGB, 0-255.
    outline : bool
        Dark lines where parts meet each other or the background.

    Returns
    -------
    numpy.ndarray of uint8, shape (camera.height, camera.width, 3)
    """
    k = int(supersample)
    out = np.empty((camera.height, camera.width, 3), dtype=np.uint8)
    out[:] = np.asarray(background, dtype=np.uint8)
    tri, normals = scene.world(theta)
    right, _, toward = camera.basis()
    facing = normals @ toward
    keep = np.flatnonzero(facing > FACING)
    pix, depth = camera.project(tri[keep])
    pix = pix * k
    if not len(keep):
        return out
    flat = pix.reshape(-1, 2)
    lo = np.floor(flat.min(axis=0) / k).astype(int) - 1
    hi = np.ceil(flat.max(axis=0) / k).astype(int) + 1
    c0, r0 = max(int(lo[0]), 0), max(int(lo[1]), 0)
    c1, r1 = min(int(hi[0]), camera.width), min(int(hi[1]), camera.height)
    if c1 <= c0 or r1 <= r0:
        return out
    width, height = (c1 - c0) * k, (r1 - r0) * k
    pix = pix - np.array([c0 * k, r0 * k], dtype=float)
    shade = 255.0 * _shade(scene.colors[keep], normals[keep], facing[keep], right, toward)
    part = scene.part[keep]
    keys = np.full(width * height, -1, dtype=np.int64)
    _fill(keys, pix, depth, width, height, (float(depth.min()), float(depth.max())), 0)
    # owner of every sample: a triangle, or the background (index len(shade))
    winner = np.minimum(keys & ((1 << _INDEX_BITS) - 1), len(shade))
    # colours packed 16 bits per channel, so that the k x k samples of a pixel add up in
    # one integer each (at most 255 k^2 < 2^16 per channel: no carry)
    rgb = np.round(np.vstack([shade, np.asarray(background, dtype=float)[None, :]]))
    rgb = rgb.astype(np.uint64)
    packed = rgb[:, 0] | (rgb[:, 1] << np.uint64(16)) | (rgb[:, 2] << np.uint64(32))
    samples = packed[winner].reshape(r1 - r0, k, c1 - c0, k)
    total = samples[:, 0, :, 0].copy()
    for i in range(k):
        for j in range(k):
            if i or j:
                total += samples[:, i, :, j]
    mask = np.uint64(0xFFFF)
    image = np.stack(
        [total & mask, (total >> np.uint64(16)) & mask, (total >> np.uint64(32)) & mask], axis=-1
    ).astype(np.uint16)
    if outline:  # where the part changes between neighbouring pixels
        centre = winner.reshape(r1 - r0, k, c1 - c0, k)[:, k // 2, :, k // 2]
        owner = np.concatenate([part, [-1]]).astype(np.int32)[centre]
        _outline(image, owner, k * k)
    out[r0:r1, c0:c1] = ((image + (k * k) // 2) // (k * k)).astype(np.uint8)
    return out


def visible_parts(scene: RasterScene, theta: np.ndarray, camera: OrthoCamera) -> set[int]:
    """The parts (indices into ``scene.part_names``) that own at least one pixel centre of
    the picture `render` draws: a part hidden behind others, or too thin to show, is not
    among them.

    Parameters
    ----------
    scene : RasterScene
    theta : array_like, shape (n,)
    camera : OrthoCamera
    """
    tri, normals = scene.world(theta)
    _, _, toward = camera.basis()
    keep = np.flatnonzero(normals @ toward > FACING)
    if not len(keep):
        return set()
    pix, depth = camera.project(tri[keep])
    owners = _zbuffer(pix, depth, camera.width, camera.height)
    return {int(p) for p in np.unique(scene.part[keep][owners[owners >= 0]])}


# ----- helpers -------------------------------------------------------------------------
def _shade(color, normal, facing, right, toward) -> np.ndarray:
    """Ambient + key light + head light (as in `loopmodes.views.picture`), hue kept."""
    up = np.cross(toward, right)
    key = toward + 0.9 * up - 0.6 * right
    key /= np.linalg.norm(key)
    diffuse = np.clip(normal @ key, 0.0, None)
    light = np.clip(0.34 + 0.52 * diffuse + 0.22 * facing, 0.0, 1.0)
    return color * light[:, None]


def _zbuffer(pix: np.ndarray, depth: np.ndarray, width: int, height: int) -> np.ndarray:
    """Index of the nearest triangle at every pixel centre, -1 for none; shape (H W,)."""
    keys = np.full(width * height, -1, dtype=np.int64)
    if len(pix):
        _fill(keys, pix, depth, width, height, (float(depth.min()), float(depth.max())), 0)
    return np.where(keys >= 0, keys & ((1 << _INDEX_BITS) - 1), -1)


def _fill(keys, pix, depth, width: int, height: int, depth_range, offset: int) -> None:
    """Resolve triangles into a buffer of depth-and-triangle keys (the largest, nearest,
    wins: ``numpy.maximum.at``).

    Triangles are scan-converted along rows, or along columns where they are taller than
    wide (thin facets of rods then give few long spans, not many short ones); depths are
    quantized over ``depth_range``; triangle t gets index ``offset + t``.

    Parameters
    ----------
    keys : numpy.ndarray of int64, shape (H W,)
        Filled in place.
    pix : numpy.ndarray, shape (T, 3, 2)
        Triangle vertices in (supersampled) pixel coordinates.
    depth : numpy.ndarray, shape (T, 3)
        Larger is nearer.
    """
    if not len(pix):
        return
    x, y = pix[..., 0], pix[..., 1]
    e1x, e1y, e1z = x[:, 1] - x[:, 0], y[:, 1] - y[:, 0], depth[:, 1] - depth[:, 0]
    e2x, e2y, e2z = x[:, 2] - x[:, 0], y[:, 2] - y[:, 0], depth[:, 2] - depth[:, 0]
    det = e1x * e2y - e2x * e1y
    ok = np.abs(det) > _DEGENERATE_TRIANGLE
    safe = np.where(ok, det, 1.0)
    zmin, zmax = depth_range
    unit = (2**_DEPTH_BITS - 1) / max(zmax - zmin, DIVISOR_FLOOR)
    a = (e1z * e2y - e2z * e1y) / safe * unit
    b = (e2z * e1x - e1z * e2x) / safe * unit
    c = (depth[:, 0] - zmin) * unit + 0.5 * (a + b) - a * x[:, 0] - b * y[:, 0]
    index = np.arange(len(pix)) + offset
    tall = np.ptp(y, axis=1) > np.ptp(x, axis=1)
    for pick, transposed in ((ok & ~tall, False), (ok & tall, True)):
        if not pick.any():
            continue
        if transposed:  # scan columns: swap the roles of x and y
            u, v, au, bv, lines, across = y[pick], x[pick], b[pick], a[pick], width, height
        else:
            u, v, au, bv, lines, across = x[pick], y[pick], a[pick], b[pick], height, width
        lin, key = _spans(u, v, au, bv, c[pick], index[pick], lines, across, transposed, width)
        np.maximum.at(keys, lin, key)


def _spans(u, v, au, bv, c, owner, lines, across, transposed, width):
    """Pixels covered by triangles scanned along lines of constant v: their linear
    indices and depth-and-owner keys."""
    r0 = np.clip(np.ceil(v.min(axis=1) - 0.5), 0, lines).astype(np.int64)
    r1 = np.clip(np.ceil(v.max(axis=1) - 0.5), 0, lines).astype(np.int64)
    rows = r1 - r0
    ub, vb = np.roll(u, -1, axis=1), np.roll(v, -1, axis=1)
    dv = vb - v
    flat = dv == 0
    slope = np.where(flat, 0.0, (ub - u) / np.where(flat, 1.0, dv))
    # each edge: its v range, and u = u0 + v * slope along it
    top = np.where(flat, -np.inf, np.maximum(v, vb))
    edges = np.stack([np.minimum(v, vb), top, u - v * slope, slope], axis=-1)
    tri = np.repeat(np.arange(len(u)), rows)
    line = np.arange(len(tri)) + np.repeat(r0 - (np.cumsum(rows) - rows), rows)
    vc = line + 0.5
    e = edges.reshape(len(u), 12)[tri]
    lo = np.full(len(tri), np.inf)
    hi = np.full(len(tri), -np.inf)
    for k in range(3):
        crosses = (e[:, 4 * k] <= vc) & (vc <= e[:, 4 * k + 1])
        us = e[:, 4 * k + 2] + vc * e[:, 4 * k + 3]
        np.minimum(lo, np.where(crosses, us, np.inf), out=lo)
        np.maximum(hi, np.where(crosses, us, -np.inf), out=hi)
    finite = np.isfinite(lo) & np.isfinite(hi)
    c0 = np.clip(np.ceil(np.where(finite, lo, 0.0) - 0.5), 0, across).astype(np.int64)
    c1 = np.clip(np.ceil(np.where(finite, hi, 0.0) - 0.5), 0, across).astype(np.int64)
    cols = np.where(finite, np.maximum(c1 - c0, 0), 0)
    first = np.cumsum(cols) - cols
    at = np.arange(int(cols.sum()))
    shift = c0 - first
    at_u = au[tri]
    if transposed:  # pixel (col = line, row = position along the span)
        lin0, step = line + width * shift, width
    else:
        lin0, step = line * width + shift, 1
    per = np.stack([lin0, at_u, bv[tri] * line + c[tri] + at_u * shift, owner[tri]], axis=1)
    s = np.repeat(per, cols, axis=0)
    z = s[:, 1] * at + s[:, 2]
    key = (np.clip(z, 0, 2**_DEPTH_BITS - 1).astype(np.int64) << _INDEX_BITS) | s[:, 3].astype(
        np.int64
    )
    return (s[:, 0] + at * step).astype(np.int64), key


def _outline(image: np.ndarray, part: np.ndarray, weight: int) -> None:
    """Darken pixels where the part changes to a neighbour (``image`` holds sums of
    ``weight`` samples per channel)."""
    edge = np.zeros(part.shape, dtype=bool)
    dx = part[:, 1:] != part[:, :-1]
    dy = part[1:, :] != part[:-1, :]
    edge[:, 1:] |= dx
    edge[:, :-1] |= dx
    edge[1:, :] |= dy
    edge[:-1, :] |= dy
    ink = np.array([31, 31, 36], dtype=np.uint16) * weight
    image[edge] = (image[edge] * 9 + ink * 7) // 16


def _split_long(tri: np.ndarray, max_edge: float) -> tuple[np.ndarray, np.ndarray]:
    """Halve triangles (T, 3, 3) across their longest edge until no edge exceeds
    ``max_edge``; returns the triangles (orientation kept) and each one's parent index."""
    done_t, done_p = [], []
    parent = np.arange(len(tri))
    while len(tri):
        edges = np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2)  # edge k ends at k
        big = edges.max(axis=1) > max_edge
        done_t.append(tri[~big])
        done_p.append(parent[~big])
        tri, parent = tri[big], parent[big]
        edges = edges[big]
        start = (np.argmax(edges, axis=1) + 2) % 3
        idx = (start[:, None] + np.arange(3)) % 3
        t = np.take_along_axis(tri, idx[:, :, None], axis=1)
        m = 0.5 * (t[:, 0] + t[:, 1])
        tri = np.concatenate(
            [np.stack([t[:, 0], m, t[:, 2]], axis=1), np.stack([m, t[:, 1], t[:, 2]], axis=1)]
        )
        parent = np.concatenate([parent, parent])
    return np.concatenate(done_t), np.concatenate(done_p)
