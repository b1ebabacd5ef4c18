"""Animations of the solid model along a path of configurations: GIF (Pillow) and MP4.

A frame shows the solid model (`loopmodes.views.raster`, one fixed camera for the whole
animation) with its joint numbers, axes triad and link legend (`loopmodes.views.still`)
and, beside it, a plot of the second joint against the first with every mode drawn
(`ModePlot`; theta_2(theta_1) for an RRRRS), the path on it and the current
configuration marked, the joint values, what the mechanism is doing (moving along a
mode, resting at a transition), its loop residual and a progress bar. Every
configuration shown closes the loop (`loopmodes.analysis.paths`); the result lists each
frame's configuration and residual so that this can be checked.

A path that returns to its start loops; any other path plays forward and back
(ping-pong), with a pause at either end, so that no animation jumps from its last frame
to its first. GIF frames last ``round(1000 / fps)`` ms, rounded to whole centiseconds
(GIF's unit). The MP4 (the same frame sequence) is written by ffmpeg (H.264, yuv420p)
when an ffmpeg executable is found (on the PATH, or from the ``imageio-ffmpeg``
package); otherwise it is skipped and the result says why.
"""

from __future__ import annotations

import os
import pickle
import shutil
import subprocess
import textwrap
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from loopmodes.analysis.joint_text import degrees_wrapped, joint_symbol, joint_value_text
from loopmodes.analysis.paths import ConfigurationPath
from loopmodes.destination import write_atomically
from loopmodes.kinematics.forward import loop_residual
from loopmodes.limits import fork_call
from loopmodes.tolerance import AXIS_SPAN_FLOOR, CLOSURE_TOLERANCE, DIVISOR_FLOOR, closure_limit
from loopmodes.views.palette import mode_color
from loopmodes.views.raster import OrthoCamera, RasterScene, render
from loopmodes.views.still import INK, MUTED, StillStyle, annotate, font, view_elevation

ENCODE_TIMEOUT = 300.0
"""Time limit of one ffmpeg run that encodes an MP4, seconds."""

FORMATS = ("gif", "mp4")
"""Formats `write_animation` can write."""

PAUSE = 6
"""Frame durations an open path rests at either end (ping-pong)."""

_ACCENT = {"mode": (30, 90, 170), "hold": (190, 30, 45), "branch": (30, 90, 170)}

_AT_AXIS_END = 1e-9
"""A tick this close (value units) to an end of the axis is anchored at that end."""


class EncoderError(RuntimeError):
    """ffmpeg could not write the MP4 (e.g. a full disk or a file-size limit)."""


@dataclass(frozen=True)
class AnimationStyle:
    """Size, timing and camera of an animation.

    Attributes
    ----------
    width, height : int
        Frame size, pixels (even, for MP4). The solid model takes a square of side
        ``height`` on the left; the panel the rest (none if ``width == height``).
    fps : float
        Frames per second.
    elev, azim : float
        Camera angles, degrees (matplotlib's convention; Z_0 up); ``elev`` None: chosen
        for the mechanism (`loopmodes.views.still.view_elevation`).
    supersample : int
        Samples per pixel along each axis (antialiasing).
    """

    width: int = 880
    height: int = 500
    fps: float = 25.0
    elev: float | None = None
    azim: float = -58.0
    supersample: int = 2

    @property
    def frame_ms(self) -> int:
        """Duration of one frame, ms, in whole centiseconds (as a GIF stores it)."""
        return max(10, 10 * round(100.0 / self.fps))


@dataclass(frozen=True)
class AnimationResult:
    """What `write_animation` wrote.

    Attributes
    ----------
    paths : dict of str to pathlib.Path
        File written for each format.
    skipped : dict of str to str
        Formats not written, with the reason (e.g. no ffmpeg).
    theta : numpy.ndarray, shape (N, n)
        The configuration of each rendered frame, in path order.
    residual : numpy.ndarray, shape (N,)
        Loop residual of each frame's configuration, length units.
    frame_ms : int
        Duration of a frame, ms.
    sequence : numpy.ndarray of int
        The rendered frames in the order played (ping-pong for an open path).
    durations : list of int
        Duration of each played frame, ms (longer at the ends of an open path).
    seconds : float
        Wall time taken (rendering and encoding).
    title : str
    """

    paths: dict[str, Path]
    skipped: dict[str, str]
    theta: np.ndarray = field(repr=False)
    residual: np.ndarray = field(repr=False)
    frame_ms: int
    sequence: np.ndarray = field(repr=False)
    durations: list[int] = field(repr=False)
    seconds: float
    title: str

    @property
    def frames(self) -> int:
        """Number of rendered frames."""
        return len(self.theta)


def find_ffmpeg() -> str | None:
    """Path of an ffmpeg executable (PATH first, then ``imageio-ffmpeg``), or None."""
    found = shutil.which("ffmpeg")
    if found:
        return found
    try:
        import imageio_ffmpeg
    except ImportError:
        return None
    try:
        return imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError:
        return None


class ModePlot:
    """The panel's plot: joint 2 against joint 1 with every mode and transition.

    Drawn once with Pillow (axes, the modes in their colours, the transitions numbered)
    and reused by every frame of every animation of an analysis.

    Parameters
    ----------
    analysis : loopmodes.analysis.analyze.Analysis
    width, height : int
        Pixels.
    """

    def __init__(self, analysis, width: int, height: int):
        mech = analysis.mechanism
        self.mechanism = mech
        self.size = (width, height)
        self.names = mech.variable_names[:2]
        self.revolute = [bool(mech.dh.revolute[k]) for k in range(2)]
        self.left, self.right, self.top, self.bottom = 40, 10, 6, 24
        self.limits = [self._limits(analysis, k) for k in range(2)]
        image = Image.new("RGB", self.size, "white")
        draw = ImageDraw.Draw(image)
        self._axes(draw)
        vanishing = analysis.method.vanishing.points if analysis.method is not None else ()
        for point in vanishing:  # theta1 where every QME coefficient vanishes
            x, _ = self.to_pixel(point.theta1, 0.0)
            draw.line([(x, self.top), (x, height - self.bottom)], fill=(246, 214, 128), width=4)
        for path in analysis.paths.modes:
            color = mode_color(path.modes[0])
            for line in self.polylines(path.theta):
                draw.line(line, fill=color, width=2)
        small = font(9, bold=True)
        if analysis.modes is not None:  # coincident transitions share a marker ("3,4")
            groups: dict[tuple[int, int], list[int]] = {}
            for t in analysis.modes.transitions:
                x, y = self.to_pixel(t.theta[0], t.theta[1])
                groups.setdefault((round(x), round(y)), []).append(t.id)
            for (x, y), ids in groups.items():
                draw.ellipse(
                    (x - 3.5, y - 3.5, x + 3.5, y + 3.5), fill=(255, 255, 255), outline=INK
                )
                ty = max(y - 5, self.top + 9)  # inside the plot
                draw.text((x + 5, ty), ",".join(map(str, ids)), font=small, fill=INK, anchor="lb")
        self.image = image

    def to_pixel(self, q1: float, q2: float) -> tuple[float, float]:
        """Pixel (x, y) of joint values (radians or length units)."""
        out = []
        for k, q in enumerate((q1, q2)):
            v = degrees_wrapped(q) if self.revolute[k] else float(q)
            lo, hi = self.limits[k]
            out.append((v - lo) / max(hi - lo, DIVISOR_FLOOR))
        w = self.size[0] - self.left - self.right
        h = self.size[1] - self.top - self.bottom
        return self.left + out[0] * w, self.top + (1.0 - out[1]) * h

    def polylines(self, theta: np.ndarray) -> list[list[tuple[float, float]]]:
        """A path's (q1, q2) as pixel polylines, split where an angle wraps."""
        x = [degrees_wrapped(theta[:, k]) if self.revolute[k] else theta[:, k] for k in range(2)]
        jump = np.zeros(len(theta) - 1, dtype=bool)
        for k in range(2):
            span = self.limits[k][1] - self.limits[k][0]
            jump |= np.abs(np.diff(x[k])) > 0.5 * span
        out = []
        for piece in np.split(np.arange(len(theta)), np.flatnonzero(jump) + 1):
            points = [self.to_pixel(theta[i, 0], theta[i, 1]) for i in piece]
            if len(points) == 1:
                points = points * 2
            out.append(points)
        return out

    def _limits(self, analysis, k: int) -> tuple[float, float]:
        if self.revolute[k]:
            return (-190.0, 190.0) if k else (-180.0, 180.0)
        values = [p.theta[:, k] for p in analysis.paths.all()]
        if not values:
            return (-1.0, 1.0)
        lo = float(min(v.min() for v in values))
        hi = float(max(v.max() for v in values))
        pad = 0.05 * max(hi - lo, AXIS_SPAN_FLOOR)
        return lo - pad, hi + pad

    def _axis_pixel(self, k: int, value: float) -> float:
        """Pixel coordinate of an axis value (degrees or length units), not wrapped."""
        lo, hi = self.limits[k]
        f = (value - lo) / max(hi - lo, DIVISOR_FLOOR)
        if k == 0:
            return self.left + f * (self.size[0] - self.left - self.right)
        return self.top + (1.0 - f) * (self.size[1] - self.top - self.bottom)

    def _axes(self, draw) -> None:
        w, h = self.size
        small = font(9)
        for k in range(2):
            lo, hi = self.limits[k]
            ticks = np.arange(-180, 181, 90) if self.revolute[k] else np.linspace(lo, hi, 5)[1:-1]
            for v in ticks:
                text = f"{v:.0f}" if self.revolute[k] else f"{v:.2g}"
                at = self._axis_pixel(k, float(v))
                if k == 0:
                    draw.line([(at, self.top), (at, h - self.bottom)], fill=(232, 232, 232))
                    anchor = (
                        "lt"
                        if v <= lo + _AT_AXIS_END
                        else ("rt" if v >= hi - _AT_AXIS_END else "mt")
                    )
                    draw.text(
                        (at, h - self.bottom + 3), text, font=small, fill=MUTED, anchor=anchor
                    )
                else:
                    draw.line([(self.left, at), (w - self.right, at)], fill=(232, 232, 232))
                    draw.text((self.left - 3, at), text, font=small, fill=MUTED, anchor="rm")
        draw.rectangle(
            (self.left, self.top, w - self.right, h - self.bottom), outline=(160, 160, 160)
        )
        unit = ["(deg)" if r else "" for r in self.revolute]
        label = f"{joint_symbol(self.names[0])} {unit[0]}"
        draw.text(((self.left + w) / 2, h - 1), label, font=small, fill=INK, anchor="md")
        draw.text(
            (2, (self.top + h - self.bottom) / 2),
            joint_symbol(self.names[1]),
            font=small,
            fill=INK,
            anchor="lm",
        )


def frame_images(
    analysis,
    path: ConfigurationPath,
    style: AnimationStyle | None = None,
    *,
    scene: RasterScene | None = None,
    plot: ModePlot | None = None,
    workers: int = 2,
) -> list[Image.Image]:
    """Render every frame of a path.

    Parameters
    ----------
    analysis : loopmodes.analysis.analyze.Analysis
    path : ConfigurationPath
        One frame per configuration.
    style : AnimationStyle, optional
    scene : RasterScene, optional
        The solid model (built once per report); default: built here.
    plot : ModePlot, optional
        The panel's plot (built once per report); default: built here.
    workers : int
        Threads rendering frames (numpy releases the GIL in the heavy steps).

    Returns
    -------
    list of PIL.Image.Image
        RGB images of ``style.width`` x ``style.height``.
    """
    style = style or AnimationStyle()
    mech = analysis.mechanism
    scene = scene or RasterScene.build(mech)
    side = style.height
    legend = 26
    picks = path.theta[:: max(1, len(path) // 24)]
    every = np.vstack([scene.vertices(t) for t in [*picks, path.theta[-1]]])
    camera = OrthoCamera.fit(
        every,
        side,
        side - legend,
        elev=style.elev if style.elev is not None else view_elevation(mech, path.theta[0]),
        azim=style.azim,
        margin=0.06,
    )
    panel = None
    if style.width > side:
        if plot is None or plot.size[0] != style.width - side - 10:
            plot = ModePlot(analysis, style.width - side - 10, round(0.46 * side))
        panel = _Panel(analysis, path, style, plot)
    residual = loop_residual(mech, path.theta)
    labels, kinds = path.labels(), path.kinds()
    look = StillStyle(legend=True, labels=True, triad=True)

    def one(k: int) -> Image.Image:
        model = render(scene, path.theta[k], camera, supersample=style.supersample)
        frame = Image.new("RGB", (style.width, style.height), "white")
        frame.paste(Image.fromarray(model), (0, 0))
        annotate(frame, scene, path.theta[k], camera, style=look, box=(0, 0, side, side))
        if panel is not None:
            panel.draw(frame, k, labels[k], kinds[k], float(residual[k]))
        return frame

    with ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
        return list(pool.map(one, range(len(path))))


def write_animation(
    analysis,
    path: ConfigurationPath,
    out: str | Path,
    *,
    frames: int | None = None,
    formats: tuple[str, ...] = FORMATS,
    style: AnimationStyle | None = None,
    scene: RasterScene | None = None,
    plot: ModePlot | None = None,
    workers: int = 2,
) -> AnimationResult:
    """Write an animation of a path as GIF and/or MP4.

    Parameters
    ----------
    analysis : loopmodes.analysis.analyze.Analysis
    path : ConfigurationPath
    out : str or pathlib.Path
        Output file; its suffix is replaced by each format's.
    frames : int, optional
        Resample the path to this many frames (evenly in joint-space length); default:
        one frame per configuration of the path.
    formats : tuple of str
        Among ``"gif"`` and ``"mp4"``.
    style : AnimationStyle, optional
    scene : RasterScene, optional
    plot : ModePlot, optional
        Built once per report and shared (see `frame_images`).
    workers : int
        Threads rendering the frames.

    Returns
    -------
    AnimationResult

    Raises
    ------
    ValueError
        If a format is unknown, or a configuration of the path does not close the loop.
    OSError, EncoderError
        If a file cannot be written.
    """
    for fmt in formats:
        if fmt not in FORMATS:
            raise ValueError(f"unknown animation format {fmt!r}; expected one of {FORMATS}")
    begin = time.perf_counter()
    style = style or AnimationStyle()
    mech = analysis.mechanism
    if frames is not None and frames != len(path):
        path = path.resampled(frames, mechanism=mech)
    residual = loop_residual(mech, path.theta)
    limit = closure_limit(mech.length_scale)
    if residual.max() > limit:
        worst = int(np.argmax(residual))
        raise ValueError(
            f"configuration {worst} of path {path.name!r} does not close the loop "
            f"(residual {residual[worst]:.2e}, expected <= {limit:.0e})"
        )
    images = frame_images(analysis, path, style, scene=scene, plot=plot, workers=workers)
    sequence, durations = play_order(len(images), path.closed, style.frame_ms)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    written: dict[str, Path] = {}
    skipped: dict[str, str] = {}
    for fmt in formats:
        target = out.with_suffix("." + fmt)
        if fmt == "gif":
            _write_gif(images, sequence, durations, target)
            written[fmt] = target
        else:
            exe = find_ffmpeg()
            if exe is None:
                skipped[fmt] = "no ffmpeg executable found (PATH or imageio-ffmpeg)"
                continue
            _write_mp4(images, sequence, durations, style, target, exe)
            written[fmt] = target
    theta = np.array(path.theta)
    theta.setflags(write=False)
    return AnimationResult(
        paths=written,
        skipped=skipped,
        theta=theta,
        residual=residual,
        frame_ms=style.frame_ms,
        sequence=sequence,
        durations=durations,
        seconds=time.perf_counter() - begin,
        title=path.title,
    )


@dataclass(frozen=True)
class AnimationJob:
    """One animation to write (see `write_animations`).

    Attributes
    ----------
    path : ConfigurationPath
    out : pathlib.Path
    frames : int or None
    """

    path: ConfigurationPath
    out: Path
    frames: int | None = None


def write_animations(
    analysis,
    jobs: list[AnimationJob],
    *,
    formats: tuple[str, ...] = FORMATS,
    style: AnimationStyle | None = None,
    scene: RasterScene | None = None,
    plot: ModePlot | None = None,
    workers: int = 2,
    meanwhile: Callable[[], object] | None = None,
    meanwhile_frames: int = 0,
) -> list[AnimationResult]:
    """Write several animations, shared among ``workers`` processes.

    The work is split before anything is rendered: ``workers - 1`` forked children
    each write their share (their results come back pickled; an exception raised in a
    child is raised here) while this process first calls ``meanwhile`` (other work of
    about ``meanwhile_frames`` frames, so that its share is smaller by as much) and
    then writes its own share. Where ``fork`` is not available, or with one worker,
    everything is done here, in order.

    Returns
    -------
    list of AnimationResult
        In the order of ``jobs``.
    """
    style = style or AnimationStyle()
    scene = scene or RasterScene.build(analysis.mechanism)
    if plot is None and style.width > style.height:
        plot = ModePlot(analysis, style.width - style.height - 10, round(0.46 * style.height))

    workers = max(1, min(workers, len(jobs)))
    if workers == 1 or not hasattr(os, "fork"):
        if meanwhile is not None:
            meanwhile()
        workers = 1
    threads = 2 if workers == 1 else 1  # one process per core, or two threads in one

    def run(share: list[int]) -> list[AnimationResult]:
        return [
            write_animation(
                analysis,
                jobs[k].path,
                jobs[k].out,
                frames=jobs[k].frames,
                formats=formats,
                style=style,
                scene=scene,
                plot=plot,
                workers=threads,
            )
            for k in share
        ]

    if workers == 1:
        return run(list(range(len(jobs))))
    cost = [len(j.path) if j.frames is None else j.frames for j in jobs]
    results = _run_forked(run, _shares(cost, workers, meanwhile_frames), meanwhile)
    return [results[k] for k in range(len(jobs))]


def _shares(cost: list[int], workers: int, meanwhile_frames: int) -> list[list[int]]:
    """The jobs (by index) each worker writes: the longest first, each to the worker
    with the least work so far, worker 0 starting with ``meanwhile_frames`` frames of
    other work."""
    shares: list[list[int]] = [[] for _ in range(workers)]
    load = [meanwhile_frames] + [0] * (workers - 1)
    for k in sorted(range(len(cost)), key=lambda k: -cost[k]):  # longest first
        w = load.index(min(load))
        shares[w].append(k)
        load[w] += cost[k]
    return shares


def _run_forked(
    run: Callable[[list[int]], list[AnimationResult]],
    shares: list[list[int]],
    meanwhile: Callable[[], object] | None,
) -> dict[int, AnimationResult]:
    """Run every share but the first in a forked child, and here ``meanwhile`` then the
    first share; the results by job index. The first exception (here, else in the
    children in order) is raised once every child is collected."""
    children = [fork_call(run, share) for share in shares[1:]]
    results: dict[int, AnimationResult] = {}
    failure: BaseException | None = None
    try:
        if meanwhile is not None:
            meanwhile()
        results.update(zip(shares[0], run(shares[0]), strict=True))
    except BaseException as exc:  # still collect the children before raising
        failure = exc
    for share, (pid, fd) in zip(shares[1:], children, strict=True):
        ok, value = _collect(pid, fd)
        if ok:
            results.update(zip(share, value, strict=True))
        elif failure is None:
            failure = value
    if failure is not None:
        raise failure
    return results


def _collect(pid: int, fd: int) -> tuple[bool, object]:
    """The result a forked child sends: (True, value) or (False, exception)."""
    chunks = []
    with os.fdopen(fd, "rb") as pipe:
        while chunk := pipe.read(1 << 20):
            chunks.append(chunk)
    os.waitpid(pid, 0)
    if not chunks:
        return False, RuntimeError("an animation worker process died without a result")
    return pickle.loads(b"".join(chunks))


def play_order(count: int, closed: bool, frame_ms: int) -> tuple[np.ndarray, list[int]]:
    """The order in which rendered frames are played, and each one's duration (ms).

    A closed path loops: every frame once. An open path plays forward then back
    (ping-pong, the end frames not repeated) and rests ``PAUSE`` frame durations at
    either end, so that the loop has no jump.
    """
    if closed or count < 3:
        return np.arange(count), [frame_ms] * count
    sequence = np.concatenate([np.arange(count), np.arange(count - 2, 0, -1)])
    durations = [frame_ms] * len(sequence)
    durations[0] = durations[count - 1] = PAUSE * frame_ms
    return sequence, durations


# ----- encoding ------------------------------------------------------------------------
def _write_gif(images, sequence, durations, target: Path) -> None:
    """One adaptive palette for every frame (from a reduced montage of four), no dithering."""
    picks = [im.reduce(2) for im in images[:: max(1, len(images) // 4)][:4]]  # a sample
    width, height = picks[0].size
    montage = Image.new("RGB", (width, height * len(picks)))
    for k, im in enumerate(picks):
        montage.paste(im, (0, k * height))
    palette = montage.quantize(colors=255, method=Image.Quantize.MEDIANCUT)
    colors = palette.getpalette()[: 255 * 3]
    palette.putpalette(colors + [0] * (255 * 3 - len(colors)) + [255, 255, 255])  # exact white
    # Pillow's nearest-colour lookup is coarse: send every near-white entry to exact white
    table = np.arange(256)
    rgb = np.array(palette.getpalette()[: 256 * 3]).reshape(-1, 3)
    table[(rgb >= 248).all(axis=1)] = 255
    table = table.tolist()
    frames = [im.quantize(palette=palette, dither=Image.Dither.NONE).point(table) for im in images]
    played = [frames[k] for k in sequence]
    write_atomically(
        target,
        lambda tmp: played[0].save(
            tmp,
            format="GIF",
            save_all=True,
            append_images=played[1:],
            duration=durations,
            loop=0,
            optimize=False,
            disposal=1,
        ),
    )


def _write_mp4(images, sequence, durations, style: AnimationStyle, target: Path, exe: str) -> None:
    """The played sequence at ``style.fps``, pauses as repeated frames."""
    width, height = images[0].size
    raw = [im.tobytes() for im in images]
    repeats = [max(1, round(d / style.frame_ms)) for d in durations]
    data = b"".join(raw[k] * r for k, r in zip(sequence, repeats, strict=True))

    def encode(tmp: Path) -> None:
        command = [
            exe,
            "-y",
            "-loglevel",
            "error",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgb24",
            "-s",
            f"{width}x{height}",
            "-r",
            f"{style.fps:g}",
            "-i",
            "-",
            "-c:v",
            "libx264",
            "-preset",
            "ultrafast",
            "-pix_fmt",
            "yuv420p",
            "-crf",
            "22",
            "-movflags",
            "+faststart",
            str(tmp),
        ]
        done = subprocess.run(
            command, input=data, capture_output=True, timeout=ENCODE_TIMEOUT, check=False
        )
        if done.returncode != 0:
            reason = done.stderr.decode(errors="replace").strip() or f"exit code {done.returncode}"
            raise EncoderError(f"ffmpeg could not write {target.name}: {reason}")

    write_atomically(target, encode)


# ----- the panel -----------------------------------------------------------------------
class _Panel:
    """The right-hand side of a frame: static parts drawn once, the rest per frame."""

    def __init__(self, analysis, path: ConfigurationPath, style: AnimationStyle, plot: ModePlot):
        self.x0 = style.height
        self.width = style.width - style.height
        self.height = style.height
        self.n = len(path)
        self.theta = path.theta
        self.names = analysis.mechanism.variable_names
        h = style.height / 500.0
        self.scale = h
        self.fonts = {
            "title": font(round(15 * h), bold=True),
            "text": font(round(12 * h)),
            "values": font(round(14 * h), mono=True),
            "small": font(round(11 * h)),
        }
        self.background = Image.new("RGB", (self.width, self.height), "white")
        draw = ImageDraw.Draw(self.background)
        y = round(8 * h)
        mech = analysis.mechanism
        flag = mech.reconstruction and "reconstruct" not in mech.title.lower()
        title = (mech.title or mech.name) + (" (reconstructed table)" if flag else "")
        chars = max(20, int(self.width / (8.2 * h)))
        for line in textwrap.wrap(title, chars)[:2]:
            draw.text((8, y), line, font=self.fonts["title"], fill=INK)
            y += round(19 * h)
        for line in textwrap.wrap(path.title, int(chars * 1.25))[:3]:
            draw.text((8, y), line, font=self.fonts["text"], fill=MUTED)
            y += round(16 * h)
        y += round(4 * h)
        plot_image = plot.image.copy()
        plot_draw = ImageDraw.Draw(plot_image)
        for line in plot.polylines(path.theta):
            plot_draw.line(line, fill=INK, width=3)
        self.background.paste(plot_image, (5, y))
        self.plot = plot
        self.plot_origin = (5, y)
        self.text_y = y + plot.size[1] + round(8 * h)
        self.limit = CLOSURE_TOLERANCE

    def draw(self, frame: Image.Image, k: int, label: str, kind: str, residual: float) -> None:
        frame.paste(self.background, (self.x0, 0))
        draw = ImageDraw.Draw(frame)
        h = self.scale
        px, py = self.plot.to_pixel(self.theta[k, 0], self.theta[k, 1])
        cx, cy = self.x0 + self.plot_origin[0] + px, self.plot_origin[1] + py
        r = 6 * h
        draw.ellipse((cx - r, cy - r, cx + r, cy + r), fill=(255, 255, 255), outline=INK, width=3)
        x, y = self.x0 + 10, self.text_y
        columns = 2 if len(self.names) <= 4 else 3
        for i, (name, value) in enumerate(zip(self.names, self.theta[k], strict=True)):
            col, row = i % columns, i // columns
            draw.text(
                (x + col * round(self.width / columns), y + row * round(20 * h)),
                joint_value_text(name, value),
                font=self.fonts["values"],
                fill=INK,
            )
        y += round(20 * h) * ((len(self.names) + columns - 1) // columns) + round(6 * h)
        accent = _ACCENT.get(kind, INK)
        for line in textwrap.wrap(label, max(20, int(self.width / (6.8 * h))))[:2]:
            draw.text((x, y), line, font=self.fonts["text"], fill=accent)
            y += round(16 * h)
        draw.text(
            (x, self.height - round(34 * h)),
            f"frame {k + 1}/{self.n}   loop residual {residual:.0e} "
            f"(≤ {self.limit:.0e} × length scale)",
            font=self.fonts["small"],
            fill=MUTED,
        )
        bar_y = self.height - round(14 * h)
        x1 = self.x0 + self.width - 12
        draw.rectangle((x, bar_y, x1, bar_y + round(5 * h)), fill=(225, 225, 225))
        done = x + (x1 - x) * (k + 1) / self.n
        draw.rectangle((x, bar_y, done, bar_y + round(5 * h)), fill=accent)
