"""Paths of configurations that close the loop: the result types.

A `ConfigurationPath` is a sequence of configurations meant to be shown one after the
other (animation frames, viewer slider positions); every configuration of a path closes
the loop to ``CLOSURE_TOLERANCE * length_scale`` (`loopmodes.tolerance`). The paths are
computed once, in the analysis (`loopmodes.analysis.path_computation.compute_paths`), and
only shown by the views:

- a 1-DOF mode is traced by continuation, one path per real circuit
  (`loopmodes.analysis.mode_circuits`);
- a mode of 2 or more DOF is driven by as many of its free joints, each turned in turn
  with the others fixed (`loopmodes.analysis.mode_tours`), and a 2-DOF mode also gets a
  grid of configurations over its two driving joints (`ModeGrid`,
  `loopmodes.analysis.mode_grids`, the viewer's two sliders);
- a transition path arrives along one mode at the transition configuration, rests
  there, and leaves along another mode (`loopmodes.analysis.transition_paths`);
- a QME branch of an RRRRS is resampled evenly (`loopmodes.analysis.branch_paths`).

Joint values are radians at revolute and length units at prismatic joints; distances
in joint space weigh prismatic joints by ``1 / length_scale``
(`loopmodes.analysis.path_metric`). Revolute joints along a path are continuous
(unwrapped).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType

import numpy as np

from loopmodes.analysis.path_metric import (
    arc_length,
    interpolate_along,
    joint_distance,
    joint_weights,
)
from loopmodes.kinematics.projection import project_to_loop
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import CLOSURE_TOLERANCE, DIVISOR_FLOOR

HOLD = 8
"""Configurations for which a transition path rests at the transition."""


@dataclass(frozen=True)
class Segment:
    """A stretch of a path with one description.

    Attributes
    ----------
    start, stop : int
        Configurations ``start`` to ``stop - 1`` of the path.
    kind : str
        ``"mode"`` (moving along a mode), ``"hold"`` (resting at a transition) or
        ``"branch"`` (along a QME branch of an RRRRS).
    label : str
        Short human-readable description (shown on animation frames).
    mode : int or None
        The mode moved along (ids of `loopmodes.analysis.result.Mode`).
    fixed : tuple of int
        Joints (0-based) held at their values along the segment (locked joints, and the
        other driving joints of a many-DOF mode).
    """

    start: int
    stop: int
    kind: str
    label: str
    mode: int | None = None
    fixed: tuple[int, ...] = ()


@dataclass(frozen=True)
class ConfigurationPath:
    """Configurations to be shown in order.

    Attributes
    ----------
    name : str
        Identifier, usable in file names (``"mode-2"``, ``"transition-5"``, ``"branch-3"``).
    title : str
        One-line description.
    theta : numpy.ndarray, shape (N, n)
        Joint variables, revolute joints continuous.
    segments : tuple of Segment
        Cover ``0..N`` in order.
    closed : bool
        The last configuration is the first one (up to whole turns): the path loops.
    drive : tuple of int
        The joints that drive the path (0-based), e.g. the free joint stepped along a
        1-DOF mode, or the two driving joints of a 2-DOF mode.
    modes : tuple of int
        The modes the path moves along.
    transitions : tuple of int
        The transitions the path passes through.
    transition : numpy.ndarray or None, shape (n,)
        The transition configuration of a transition path.
    """

    name: str
    title: str
    theta: np.ndarray
    segments: tuple[Segment, ...]
    closed: bool = False
    drive: tuple[int, ...] = ()
    modes: tuple[int, ...] = ()
    transitions: tuple[int, ...] = ()
    transition: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.theta)

    def labels(self) -> list[str]:
        """The segment label of every configuration, length N."""
        out = [""] * len(self.theta)
        for seg in self.segments:
            out[seg.start : seg.stop] = [seg.label] * (seg.stop - seg.start)
        return out

    def kinds(self) -> list[str]:
        """The segment kind of every configuration, length N."""
        out = [""] * len(self.theta)
        for seg in self.segments:
            out[seg.start : seg.stop] = [seg.kind] * (seg.stop - seg.start)
        return out

    def resampled(self, frames: int, *, mechanism: Mechanism) -> ConfigurationPath:
        """The same path with ``frames`` configurations, evenly spaced in joint space.

        ``hold`` segments keep their number of configurations (at most a sixth of the
        frames); the other segments share the remaining frames in proportion to their
        length. Every new configuration is interpolated between stored ones and
        projected onto the loop with the segment's fixed joints and its locally most
        moving joint held; one that does not close is replaced by the nearest stored
        configuration, so that every configuration closes the loop.
        """
        segments = [s for s in self.segments if s.stop > s.start]
        holds = [s for s in segments if s.kind == "hold"]
        hold_each = max(1, min(HOLD, frames // (6 * max(1, len(holds)))))
        moving = [s for s in segments if s.kind != "hold"]
        if frames < len(holds) * hold_each + 2 * len(moving):
            raise ValueError(
                f"expected at least {len(holds) * hold_each + 2 * len(moving)} frames for "
                f"path {self.name!r}, got {frames}"
            )
        weights = joint_weights(mechanism)
        spans = [self.theta[s.start : min(s.stop + 1, len(self.theta))] for s in segments]
        lengths = np.array(
            [
                0.0 if s.kind == "hold" else arc_length(span, weights)[-1]
                for s, span in zip(segments, spans, strict=True)
            ]
        )
        free = frames - len(holds) * hold_each - 2 * len(moving)
        share = free * lengths / max(lengths.sum(), DIVISOR_FLOOR)
        counts = [
            hold_each if s.kind == "hold" else 2 + int(np.floor(x))
            for s, x in zip(segments, share, strict=True)
        ]
        order = np.argsort(-(share - np.floor(share)))
        for k in order[: frames - sum(counts)]:
            counts[k] += 1
        pieces, fixed, new_segments, at = [], [], [], 0
        last = len(segments) - 1
        for k, (seg, span, count) in enumerate(zip(segments, spans, counts, strict=True)):
            mask = np.zeros((count, self.theta.shape[1]), dtype=bool)
            if seg.kind == "hold":
                picked = np.repeat(self.theta[seg.start : seg.start + 1], count, axis=0)
                mask[:] = True
            else:
                s = arc_length(span, weights)
                targets = np.linspace(
                    0.0, s[-1], count, endpoint=k == last or seg.stop >= len(self.theta)
                )
                picked, drive = interpolate_along(span, s, targets, weights)
                mask[np.arange(count), drive] = True
                mask[:, list(seg.fixed)] = True
            pieces.append(picked)
            fixed.append(mask)
            new_segments.append(replace(seg, start=at, stop=at + count))
            at += count
        guess = np.vstack(pieces)
        projected = project_to_loop(mechanism, guess, fixed=np.vstack(fixed))
        theta = np.array(projected.theta)
        bad = np.flatnonzero(~projected.closed)
        if len(bad):
            gap = joint_distance(
                theta[bad][:, None, :] - self.theta[None, :, :], mechanism, weights
            )
            theta[bad] = self.theta[np.argmin(gap, axis=1)]
        return replace(self, theta=readonly(theta), segments=tuple(new_segments))


@dataclass(frozen=True)
class ModeGrid:
    """Configurations of a 2-DOF mode over a grid of its two driving joints.

    Attributes
    ----------
    mode : int
        Mode id.
    drive : tuple of 2 int
        The driving joints (0-based).
    values : tuple of 2 numpy.ndarray, shapes (U,) and (V,)
        Grid values of each driving joint (radians or length units).
    theta : numpy.ndarray, shape (U, V, n)
        The configuration at each node; NaN where no closing configuration was reached.
    """

    mode: int
    drive: tuple[int, int]
    values: tuple[np.ndarray, np.ndarray]
    theta: np.ndarray

    @property
    def closes(self) -> np.ndarray:
        """Nodes with a configuration, shape (U, V) of bool."""
        return np.isfinite(self.theta).all(axis=-1)


@dataclass(frozen=True)
class Paths:
    """Every path of one analysis.

    Attributes
    ----------
    modes : tuple of ConfigurationPath
        Along every mode of 1 DOF or more, in mode order (``mode-<id>``); a mode with
        several real circuits has one path per circuit (``mode-<id>-circuit-<k>``).
    grids : tuple of ModeGrid
        One per 2-DOF mode, and one more per counted circuit of it that the first does
        not reach (from the circuit's configuration; the viewer drives the first).
    transitions : tuple of ConfigurationPath
        One per transition that could be passed (``transition-<id>``).
    branches : tuple of ConfigurationPath
        Along every QME branch of an RRRRS (``branch-<k>``), empty for other loops.
    singular : tuple of ConfigurationPath
        One per crossing inside a 1-DOF mode (``singular-<id>``): in along one branch,
        a rest at the crossing, out along the other (the linkage switching branch).
    branch_modes : tuple of tuple of int
        The modes each branch lies on.
    pictures : mapping of int to numpy.ndarray
        The configuration that shows each mode (a regular sample), by mode id.
    notes : tuple of str
        What could not be traced, and why.
    tolerance : float
        Closure tolerance of every configuration, relative to ``length_scale``.
    length_scale : float
    """

    modes: tuple[ConfigurationPath, ...] = ()
    grids: tuple[ModeGrid, ...] = ()
    transitions: tuple[ConfigurationPath, ...] = ()
    branches: tuple[ConfigurationPath, ...] = ()
    singular: tuple[ConfigurationPath, ...] = ()
    branch_modes: tuple[tuple[int, ...], ...] = ()
    pictures: Mapping[int, np.ndarray] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    tolerance: float = CLOSURE_TOLERANCE
    length_scale: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "pictures", MappingProxyType(dict(self.pictures)))

    def mode(self, mode_id: int) -> ConfigurationPath | None:
        """The (first) path along a mode, or None."""
        return next((p for p in self.modes if p.modes == (mode_id,)), None)

    def grid(self, mode_id: int) -> ModeGrid | None:
        """The grid of a 2-DOF mode, or None."""
        return next((g for g in self.grids if g.mode == mode_id), None)

    def transition(self, transition_id: int) -> ConfigurationPath | None:
        """The path through a transition, or None."""
        return next((p for p in self.transitions if p.transitions == (transition_id,)), None)

    def all(self) -> list[ConfigurationPath]:
        """Every path: modes, transitions, crossings inside modes, branches."""
        return [*self.modes, *self.transitions, *self.singular, *self.branches]


def readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a
