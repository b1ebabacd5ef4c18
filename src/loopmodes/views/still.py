"""Pictures of the solid model drawn by the fast renderer, with their annotations.

`still` renders one configuration (`loopmodes.views.raster`) and draws over it, with
Pillow: the joint numbers 1..n at their origins O_0..O_{n-1} (and S at the centre of a
spherical closure), an axes triad of the base frame (X_0 red, Y_0 green, Z_0 blue), a
legend of the link colours and a title with the joint values. Animations draw the same
annotations on every frame (`annotate`). `loopmodes.views.picture` draws the same solid
model with matplotlib, slower, also as SVG.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
from matplotlib import font_manager
from PIL import Image, ImageDraw, ImageFont

from loopmodes.analysis.joint_text import joint_value_text
from loopmodes.destination import write_atomically
from loopmodes.geometry.solid import AXIS_COLORS, joint_anchor
from loopmodes.kinematics.forward import frames
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import EXTENT_FLOOR, ZERO_LENGTH
from loopmodes.views.raster import OrthoCamera, RasterScene, render, visible_parts

INK = (34, 34, 34)
MUTED = (110, 110, 110)

_SQUARED_AXIS_FLOOR = 1e-24
"""Smallest squared length (pixels^2) of a post's drawn axis that divides."""
_SAME_LABEL_POINT = 1e-6
"""Points closer than this (relative to the length scale) share one label."""
_ARROW_FLOOR = 1e-9
"""Smallest length (pixels) of an arrow's direction that divides."""


@dataclass(frozen=True)
class StillStyle:
    """Size and decorations of a picture.

    Attributes
    ----------
    width, height : int
        Pixels.
    elev, azim : float
        Camera angles, degrees (matplotlib's convention; Z_0 up); ``elev`` None: chosen
        for the configuration shown (`view_elevation`).
    supersample : int
        Samples per pixel along each axis.
    labels, legend, triad : bool
        Joint numbers, link legend, axes triad.
    """

    width: int = 560
    height: int = 520
    elev: float | None = None
    azim: float = -58.0
    supersample: int = 3
    labels: bool = True
    legend: bool = True
    triad: bool = True


def still(
    scene: RasterScene,
    theta: np.ndarray,
    *,
    title: str = "",
    style: StillStyle | None = None,
    camera: OrthoCamera | None = None,
) -> Image.Image:
    """A picture of the solid model at one configuration.

    Parameters
    ----------
    scene : RasterScene
    theta : array_like, shape (n,)
        Joint variables.
    title : str
        First line of the title; the joint values follow on a second line.
    style : StillStyle, optional
    camera : OrthoCamera, optional
        Default: fitted to this configuration, below the title and above the legend.

    Returns
    -------
    PIL.Image.Image
        RGB.
    """
    style = style or StillStyle()
    mech = scene.mechanism
    theta = np.asarray(theta, dtype=float)
    values = _value_lines(
        [joint_value_text(name, v) for name, v in zip(mech.variable_names, theta, strict=True)],
        font(12),
        style.width - 20,
    )
    top = 6 + (20 if title else 0) + 16 * len(values) + 4
    bottom = 30 if style.legend else 8
    if camera is None:
        elev = style.elev if style.elev is not None else view_elevation(mech, theta)
        inner = OrthoCamera.fit(
            scene.vertices(theta),
            style.width,
            style.height - top - bottom,
            elev=elev,
            azim=view_azimuth(mech, theta, elev, style.azim),
            margin=0.07,
        )
        camera = OrthoCamera(
            inner.elev,
            inner.azim,
            inner.target,
            inner.pixels_per_unit,
            style.width,
            style.height - top - bottom,
        )
    model = Image.fromarray(render(scene, theta, camera, supersample=style.supersample))
    image = Image.new("RGB", (style.width, style.height), "white")
    image.paste(model, (0, top))
    draw = ImageDraw.Draw(image)
    y = 6
    if title:
        draw.text((10, y), title, font=font(15, bold=True), fill=INK)
        y += 20
    for line in values:
        draw.text((10, y), line, font=font(12), fill=MUTED)
        y += 16
    annotate(image, scene, theta, camera, offset=(0, top), style=style)
    return image


SPATIAL_ELEVATION = 22.0
"""Camera elevation of pictures, degrees: a three-quarter view."""
PLANAR_ELEVATION = 55.0
"""Camera elevation for a configuration whose joints lie in a roughly horizontal plane (a
planar loop, a slider-crank, a folded RRRRS): seen more from above, its links show close
to their true lengths (at 22 degrees the longest link of a four-bar could look the
shortest, and a slider line could point at the viewer)."""
FLAT = 0.02
"""Joints lie in a plane when the smallest spread of their positions is below this share
of the largest."""


def view_elevation(mechanism: Mechanism, theta) -> float:
    """The camera elevation for a picture of a configuration (degrees):
    `PLANAR_ELEVATION` when the joints (and S) lie in one plane whose normal is within 45
    degrees of Z_0, else `SPATIAL_ELEVATION`."""
    points = np.array([p for _, p in joint_label_points(mechanism, np.asarray(theta, dtype=float))])
    if len(points) < 3:
        return SPATIAL_ELEVATION
    _, spread, axes = np.linalg.svd(points - points.mean(axis=0))  # three of each
    if spread[2] <= FLAT * spread[0] and abs(axes[2][2]) >= np.sqrt(0.5):
        return PLANAR_ELEVATION
    return SPATIAL_ELEVATION


AZIMUTHS = (-30.0, -120.0, -150.0, 30.0, 60.0, 120.0, 150.0)
"""Other camera azimuths a picture may use instead of its style's (degrees); none looks
along a base axis (at -90 the axes triad's Y lay on its Z)."""
CLEARER = 1.25
"""Another azimuth is used only if it keeps the joints this much farther apart."""


def view_azimuth(mechanism: Mechanism, theta: np.ndarray, elev: float, preferred: float) -> float:
    """The camera azimuth (degrees) at which the joints of one configuration lie farthest
    apart on the image, from ``preferred`` and `AZIMUTHS`: the smallest distance between
    two joints' projections, and between a joint and a ground post (below joint 1, and
    below S with a spherical closure), relative to the picture's extent. ``preferred`` wins unless
    another azimuth is `CLEARER` (so that joints do not sit on one another or on the
    post, e.g. an RRRRS whose joint 4 is drawn on joint 1's post)."""
    points = np.array([p for _, p in joint_label_points(mechanism, theta)], dtype=float)
    if len(points) < 2:
        return preferred
    low = float(points[:, 2].min()) - 0.3 * float(np.ptp(points, axis=0).max())
    posts = [np.zeros(3)]
    if mechanism.dh.closure.type == "spherical":
        posts.append(np.asarray(mechanism.dh.center, dtype=float))

    def clearance(azim: float) -> float:
        camera = OrthoCamera(elev, azim, np.zeros(3), 1.0, 0, 0)
        pixels, _ = camera.project(points)
        extent = max(float(np.ptp(pixels, axis=0).max()), EXTENT_FLOOR)
        gaps = [np.linalg.norm(pixels[i] - pixels[j]) for i in range(len(pixels))
                for j in range(i + 1, len(pixels))]  # fmt: skip
        for base in posts:  # joint 1's post, and S's with a spherical closure
            top, foot = camera.project(np.array([base, [base[0], base[1], low]]))[0]
            axis = foot - top
            for k, p in enumerate(pixels):
                if np.linalg.norm(points[k, :2] - base[:2]) < ZERO_LENGTH * mechanism.length_scale:
                    continue  # the post's own joint, and joints on its line itself
                s = float(
                    np.clip(
                        (p - top) @ axis / max(float(axis @ axis), _SQUARED_AXIS_FLOOR), 0.0, 1.0
                    )
                )
                gaps.append(float(np.linalg.norm(p - (top + s * axis))))
        return min(gaps) / extent

    other = max(AZIMUTHS, key=clearance)
    return other if clearance(other) > CLEARER * clearance(preferred) else preferred


def _value_lines(texts: list[str], face, width: int) -> list[str]:
    """The joint values, three spaces apart, broken into lines of at most ``width``
    pixels (a seven-joint loop's values do not fit on one)."""
    lines = [texts[0]] if texts else [""]
    for text in texts[1:]:
        longer = f"{lines[-1]}   {text}"
        if face.getlength(longer) <= width:
            lines[-1] = longer
        else:
            lines.append(text)
    return lines


def save_still(image: Image.Image, path: str | Path) -> Path:
    """Write a picture as PNG (through a temporary file next to it)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_atomically(path, lambda tmp: image.save(tmp, format="PNG", optimize=False))


def annotate(
    image: Image.Image,
    scene: RasterScene,
    theta: np.ndarray,
    camera: OrthoCamera,
    *,
    offset: tuple[int, int] = (0, 0),
    style: StillStyle | None = None,
    box: tuple[int, int, int, int] | None = None,
) -> None:
    """Draw the joint numbers, the axes triad and the link legend over a rendered model.

    Parameters
    ----------
    image : PIL.Image.Image
        Drawn on in place.
    scene : RasterScene
    theta : array_like, shape (n,)
    camera : OrthoCamera
        The camera of the rendered model.
    offset : (int, int)
        Where the model's image sits in ``image``, pixels.
    style : StillStyle, optional
        Which annotations.
    box : (x0, y0, x1, y1), optional
        The region of ``image`` the annotations stay in (default: all of it).
    """
    style = style or StillStyle()
    x0, _, x1, y1 = box or (0, 0, image.size[0], image.size[1])
    draw = ImageDraw.Draw(image)
    if style.labels:
        _joint_labels(draw, scene.mechanism, np.asarray(theta, dtype=float), camera, offset)
    if style.triad:
        _triad(draw, camera, (x0 + 34, y1 - (40 if style.legend else 14) - 8))
    if style.legend:
        shown = visible_parts(scene, np.asarray(theta, dtype=float), camera)
        hidden = {scene.part_names[k] for k in range(len(scene.part_names)) if k not in shown}
        _legend(draw, scene, (x0 + 10, y1 - 24), x1 - x0 - 20, hidden)


def joint_label_points(mechanism: Mechanism, theta: np.ndarray) -> list[tuple[str, np.ndarray]]:
    """Labels and base-frame points: joint i at O_{i-1}, S at the centre of a spherical
    closure; labels of coincident points are joined (``"1,S"``)."""
    poses = frames(mechanism.dh, np.asarray(theta, dtype=float))
    # joint i is drawn at O_{i-1} + anchor Z_{i-1} (`loopmodes.geometry.solid.joint_anchor`)
    anchored = poses[:-1, :3, 3] + joint_anchor(mechanism) * poses[:-1, :3, 2]
    points = list(anchored)
    names = [str(i) for i in range(1, mechanism.n_joints + 1)]
    if mechanism.dh.closure.type == "spherical":
        points.append(mechanism.dh.center)
        names.append("S")
    groups: list[tuple[str, np.ndarray]] = []
    tol = _SAME_LABEL_POINT * mechanism.length_scale
    for name, p in zip(names, points, strict=True):
        for k, (label, q) in enumerate(groups):
            if np.linalg.norm(p - q) < tol:
                groups[k] = (f"{label},{name}", q)
                break
        else:
            groups.append((name, np.asarray(p, dtype=float)))
    return groups


def link_colors(scene: RasterScene, hidden=frozenset()) -> list[tuple[str, tuple[int, int, int]]]:
    """Legend entries: each link's name and colour (0-255), then the ground; a part named in
    ``hidden`` (not visible in the picture: behind others, or of zero length) is labelled so."""
    out = []
    mech = scene.mechanism
    base = f"link{mech.n_joints}" if mech.dh.closure.type == "rigid" else None
    for k, name in enumerate(scene.part_names):
        if not name.startswith(("link", "ground")):
            continue
        color = scene.colors[np.flatnonzero(scene.part == k)[0]]
        rgb = tuple(round(255 * float(c)) for c in color)
        label = f"link {name[4:]}" if name.startswith("link") else "ground"
        if name == base:
            label += " (base)"
        if name in hidden:
            label += " (hidden)"
        out.append((label, rgb))
    links = [e for e in out if e[0] != "ground"]
    ground = [e for e in out if e[0] == "ground"]
    return links + ground


@lru_cache(maxsize=32)
def font(size: int, mono: bool = False, bold: bool = False) -> ImageFont.FreeTypeFont:
    """DejaVu Sans (or Mono) at ``size`` pixels, found through matplotlib."""
    family = "DejaVu Sans Mono" if mono else "DejaVu Sans"
    prop = font_manager.FontProperties(family=family, weight="bold" if bold else "normal")
    return ImageFont.truetype(font_manager.findfont(prop, fallback_to_default=True), size)


def _joint_labels(draw, mechanism, theta, camera, offset) -> None:
    groups = joint_label_points(mechanism, theta)
    pixels, _ = camera.project(np.array([p for _, p in groups]))
    small = font(12, bold=True)
    for (label, _), (px, py) in zip(groups, pixels, strict=True):
        x, y = px + offset[0], py + offset[1]
        tx, ty = x + 14, y - 16
        draw.line([(x, y), (tx, ty)], fill=(85, 85, 85), width=1)
        left, top, right, bottom = draw.textbbox((tx, ty), label, font=small, anchor="mm")
        draw.rounded_rectangle(
            (left - 4, top - 2, right + 4, bottom + 2),
            radius=4,
            fill=(255, 255, 255),
            outline=(85, 85, 85),
        )
        draw.text((tx, ty), label, font=small, fill=INK, anchor="mm")


def _triad(draw, camera: OrthoCamera, at: tuple[float, float], length: float = 24.0) -> None:
    """X_0, Y_0, Z_0 as seen by the camera, from the point ``at`` (pixels)."""
    right, up, _ = camera.basis()
    small = font(11, bold=True)
    for k, label in enumerate("XYZ"):
        e = np.zeros(3)
        e[k] = 1.0
        dx, dy = length * float(e @ right), -length * float(e @ up)
        color = tuple(round(255 * c) for c in AXIS_COLORS[k][:3])
        tip = (at[0] + dx, at[1] + dy)
        draw.line([at, tip], fill=color, width=3)
        norm = max(np.hypot(dx, dy), _ARROW_FLOOR)
        draw.text(
            (tip[0] + 8 * dx / norm, tip[1] + 8 * dy / norm),
            label,
            font=small,
            fill=color,
            anchor="mm",
        )
    draw.ellipse((at[0] - 2, at[1] - 2, at[0] + 2, at[1] + 2), fill=INK)


def _legend(draw, scene: RasterScene, at: tuple[float, float], width: float,
            hidden: set[str]) -> None:  # fmt: skip
    entries = link_colors(scene, hidden)
    small = font(11)
    x, y = at
    covered = [label.removesuffix(" (hidden)").removeprefix("link ") for label, _ in entries
               if label.endswith(" (hidden)")]  # fmt: skip
    for label, rgb in entries:
        if label.endswith(" (hidden)"):
            continue
        w = draw.textlength(label, font=small) + 26
        if x + w > at[0] + width:
            break
        draw.rectangle((x, y + 2, x + 13, y + 13), fill=rgb, outline=(60, 60, 60))
        draw.text((x + 18, y), label, font=small, fill=INK)
        x += w
    if covered:  # links behind others (or of zero length): named, without a swatch
        text = f"hidden: link{'s' if len(covered) > 1 else ''} {', '.join(covered)}"
        if x + draw.textlength(text, font=small) <= at[0] + width:
            draw.text((x, y), text, font=small, fill=MUTED)
