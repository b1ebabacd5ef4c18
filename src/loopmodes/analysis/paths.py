"""Paths of configurations that close the loop: along every mode and through every
transition, for any loop (and along the QME branches of an RRRRS).

A `ConfigurationPath` is a sequence of configurations meant to be shown one after the
other (animation frames, viewer slider positions); every configuration of a path closes
the loop to ``CLOSURE_TOLERANCE * length_scale`` (`loopmodes.tolerance`). The paths are
computed once, in the analysis (`compute_paths`), and only shown by the views.

How a mode is driven, for any loop:

- a 1-DOF mode is traced from one of its samples by continuation: the free joint that
  moves most (locally) is stepped, the locked joints are held at their values and the
  other joints are projected onto the loop
  (`loopmodes.kinematics.projection.project_to_loop`); a step is kept only if it closes
  the loop and continues the curve (small correction, no turn back), else it is halved;
  the trace stops where it returns to its start (a closed circuit), at a range end
  (the step cannot be continued) or after a bounded length;
- a mode of 2 or more DOF is driven by as many of its free joints (the pair that
  parametrises it best at a sample): the path turns each of them in turn with the
  others fixed, and a 2-DOF mode also gets a grid of configurations over its two
  driving joints (`ModeGrid`, the viewer's two sliders);
- a transition path arrives along one mode at the transition configuration, rests
  there, and leaves along another mode.

Joint values are radians at revolute and length units at prismatic joints; distances
in joint space weigh prismatic joints by ``1 / length_scale``. Revolute joints along a
path are continuous (unwrapped).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from itertools import combinations
from types import MappingProxyType

import numpy as np

from loopmodes.kinematics.forward import loop_residual
from loopmodes.kinematics.jacobian import loop_jacobian
from loopmodes.kinematics.joint_space import wrap_angle as _wrap
from loopmodes.kinematics.projection import project_to_loop
from loopmodes.limits import Deadline
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import CLOSURE_TOLERANCE, closure_limit

STEP = 0.08
"""Largest continuation step along a mode, joint units (weighted, see the module)."""

APPROACH = 1.2
"""Joint-space length a transition path travels on each mode (at most), joint units."""

GRID_NODES = 49
"""Nodes of a 2-DOF mode's grid along each driving joint (odd: the sample is the middle)."""

BRANCH_SAMPLES = 240
"""Configurations of each QME branch path."""

HOLD = 8
"""Configurations for which a transition path rests at the transition."""

_MIN_STEP = STEP / 256
_MAX_LENGTH = 16 * np.pi  # joint-space length of a trace, at most
_NEAR = 2.5 * STEP  # a transition this close to a traced mode lies on the trace
_GRID_JUMP = 1.0  # joint units: a grid node this far from its prediction is on another sheet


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
                0.0 if s.kind == "hold" else _arc(span, weights)[-1]
                for s, span in zip(segments, spans, strict=True)
            ]
        )
        free = frames - len(holds) * hold_each - 2 * len(moving)
        share = free * lengths / max(lengths.sum(), 1e-300)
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
                s = _arc(span, weights)
                targets = np.linspace(
                    0.0, s[-1], count, endpoint=k == last or seg.stop >= len(self.theta)
                )
                picked, drive = _interpolate(span, s, targets, weights)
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
            gap = _distance(theta[bad][:, None, :] - self.theta[None, :, :], mechanism, weights)
            theta[bad] = self.theta[np.argmin(gap, axis=1)]
        return replace(self, theta=_readonly(theta), segments=tuple(new_segments))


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
        One per 2-DOF mode.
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


# ----- everything at once ---------------------------------------------------------------
def compute_paths(
    mechanism: Mechanism,
    modes=None,
    branches=None,
    *,
    deadline: Deadline | None = None,
) -> Paths:
    """Every path of an analysis: along each mode, through each transition, along each
    QME branch.

    Parameters
    ----------
    mechanism : Mechanism
    modes : loopmodes.analysis.result.ModeAnalysis, optional
    branches : loopmodes.families.rrrrs.branches.BranchSet, optional
        The QME branches (RRRRS only).
    deadline : loopmodes.limits.Deadline, optional
        Paths not computed by then are left out, with a note.

    Returns
    -------
    Paths
    """
    deadline = deadline or Deadline.none()
    notes: list[str] = []
    mode_paths: list[ConfigurationPath] = []
    grids: list[ModeGrid] = []
    pictures: dict[int, np.ndarray] = {}
    transition_list: list[ConfigurationPath] = []
    crossing_list: list[ConfigurationPath] = []
    if modes is not None:
        by_id = {m.id: m for m in modes.modes}
        starts = {m.id: _start_sample(mechanism, m) for m in modes.modes}
        for m in modes.modes:
            if starts[m.id] is not None:
                pictures[m.id] = _readonly(starts[m.id][0])
        curves = [m for m in modes.modes if m.dof == 1 and starts[m.id] is not None]
        traced = _trace_modes(mechanism, curves, starts, deadline)
        for m in modes.modes:
            if starts[m.id] is None:
                notes.append(f"mode {m.id}: no sample configuration to start from")
            elif m.dof == 0:
                notes.append(f"mode {m.id}: an isolated configuration (0 DOF), nothing moves")
            elif m.dof == 1:
                circuits = traced.get(m.id, [])
                if not circuits:
                    notes.append(f"mode {m.id}: the continuation could not leave its sample")
                mode_paths += circuits
            elif deadline.expired():
                notes.append(f"mode {m.id}: not traced (time limit)")
            else:
                path, grid = _many_dof_mode(mechanism, m, starts[m.id])
                mode_paths.append(path)
                if grid is not None:
                    grids.append(grid)
        for t in modes.transitions:
            if deadline.expired():
                notes.append(f"transition {t.id}: no path (time limit)")
                continue
            path, why = _transition_path(mechanism, t, by_id, mode_paths, starts)
            if path is None:
                notes.append(f"transition {t.id}: {why}")
            else:
                transition_list.append(path)
        for c in modes.singular:
            if c.kind != "crossing" or by_id[c.mode].dof != 1:
                continue
            if deadline.expired():
                notes.append(f"singular configuration {c.id}: no path (time limit)")
                continue
            path, why = _crossing_path(mechanism, c, by_id[c.mode])
            if path is None:
                notes.append(f"singular configuration {c.id}: {why}")
            else:
                crossing_list.append(path)
    branch_list: list[ConfigurationPath] = []
    branch_modes: list[tuple[int, ...]] = []
    if branches is not None:
        for k, branch in enumerate(branches.branches, start=1):
            on = _branch_modes(mechanism, branch.theta, modes, mode_paths) if modes else ()
            branch_modes.append(on)
            t1 = np.degrees(branch.theta[[0, -1], 0])
            where = f" (mode {', '.join(map(str, on))})" if on else ""
            label = f"branch {k}{where}: θ1 from {t1[0]:.0f}° to {t1[1]:.0f}°"
            branch_list.append(branch_path(mechanism, branch, name=f"branch-{k}", label=label))
    # every configuration shown closes the loop: a path that does not is left out, said
    limit = closure_limit(mechanism.length_scale)

    def closing(items: list[ConfigurationPath]) -> tuple[ConfigurationPath, ...]:
        kept = []
        for p in items:
            worst = float(loop_residual(mechanism, p.theta).max())
            if worst <= limit:
                kept.append(p)
            else:
                notes.append(f"{p.name}: left out, residual {worst:.1e} > {limit:.1e}")
        return tuple(kept)

    for k, g in enumerate(grids):
        bad = g.closes.copy()
        bad[bad] = loop_residual(mechanism, g.theta[g.closes]) > limit
        if bad.any():
            theta = np.array(g.theta)
            theta[bad] = np.nan
            grids[k] = replace(g, theta=_readonly(theta))
    return Paths(
        modes=closing(mode_paths),
        grids=tuple(grids),
        transitions=closing(transition_list),
        singular=closing(crossing_list),
        branches=closing(branch_list),
        branch_modes=tuple(branch_modes),
        pictures=pictures,
        notes=tuple(notes),
        tolerance=CLOSURE_TOLERANCE,
        length_scale=mechanism.length_scale,
    )


def joint_weights(mechanism: Mechanism) -> np.ndarray:
    """Weight of each joint in joint-space distances: 1 (revolute), 1/length_scale
    (prismatic); shape (n,)."""
    return np.where(mechanism.dh.revolute, 1.0, 1.0 / mechanism.length_scale)


def joint_index(mechanism: Mechanism, name: str) -> int:
    """0-based index of a joint variable by name (``"theta2"``, ``"d3"``)."""
    return mechanism.variable_names.index(name)


# ----- 1-DOF modes: continuation --------------------------------------------------------
def _start_sample(mechanism: Mechanism, mode):
    """(configuration, tangent basis of the unlocked joints, unlocked mask) at the best
    sample of a mode: regular, with as many tangent directions as DOF, then the most open
    (its moving revolute joints farthest from 0 and 180 deg, so that the picture of the mode
    does not show links folded onto each other); None without one."""
    if not mode.samples:
        return None
    locked = _locked_mask(mechanism, mode)
    weights = joint_weights(mechanism)
    moving = np.flatnonzero(~locked & np.asarray(mechanism.dh.revolute, dtype=bool))
    best = None
    for sample in mode.samples:
        theta = np.array(sample.theta, dtype=float)
        if not loop_residual(mechanism, theta) <= closure_limit(mechanism.length_scale):
            continue
        basis = _tangents(mechanism, theta, locked, weights)
        folded = -float(np.abs(np.sin(theta[moving])).min()) if len(moving) else 0.0
        score = (basis.shape[1] != mode.dof, sample.classification != "regular", folded)
        if best is None or score < best[0]:
            best = (score, theta, basis)
    if best is None:
        return None
    return best[1], best[2], locked


def _locked_mask(mechanism: Mechanism, mode) -> np.ndarray:
    names = mechanism.variable_names
    return np.array([name in mode.locked for name in names])


def _tangents(mechanism, theta, locked, weights) -> np.ndarray:
    """Orthonormal basis (n, k) of the loop's tangent directions that keep the locked
    joints, in weighted coordinates (zero at locked joints)."""
    unlocked = np.flatnonzero(~locked)
    jac = loop_jacobian(mechanism, theta)[:, unlocked] / weights[unlocked]
    _, sv, vt = np.linalg.svd(jac)
    tol = 1e-7 * mechanism.length_scale
    rank = int((sv > tol).sum())
    basis = np.zeros((len(theta), len(unlocked) - rank))
    basis[unlocked] = vt[rank:].T
    return basis


def _trace_modes(mechanism, curves, starts, deadline) -> dict[int, list[ConfigurationPath]]:
    """Trace every 1-DOF mode both ways from its start sample (all modes at once)."""
    if not curves:
        return {}
    weights = joint_weights(mechanism)
    x0, t0, locked = [], [], []
    for m in curves:
        theta, basis, mask = starts[m.id]
        tangent = basis[:, 0] if basis.shape[1] else np.zeros(len(theta))
        for sign in (1.0, -1.0):
            x0.append(theta)
            t0.append(sign * tangent)
            locked.append(mask)
    traces = _continue(mechanism, np.array(x0), np.array(t0), np.array(locked), weights, deadline)
    out: dict[int, list[ConfigurationPath]] = {}
    for k, m in enumerate(curves):
        (ahead, closed), (back, _) = traces[2 * k], traces[2 * k + 1]
        if closed:
            theta = ahead
        else:
            theta = np.vstack([back[::-1], ahead[1:]])
        if len(theta) < 2:
            continue
        mask = starts[m.id][2]
        path = _mode_path(mechanism, m, theta, closed, mask, weights)
        out[m.id] = [path]
        # samples (and traced branches) of the mode on no traced circuit: another circuit
        others = [np.array(sample.theta) for sample in m.samples]
        others += [np.array(b.points[0]) for b in m.branches if len(b.points)]
        for s in others:
            if all(_nearest(p.theta, s, mechanism, weights)[1] > _NEAR for p in out[m.id]):
                extra = _continue(
                    mechanism,
                    np.array([s, s]),
                    _two_ways(mechanism, s, mask, weights),
                    np.array([mask, mask]),
                    weights,
                    deadline,
                )
                (a, c), (b, _) = extra
                theta = a if c else np.vstack([b[::-1], a[1:]])
                if len(theta) >= 2:
                    circuit = _mode_path(mechanism, m, theta, c, mask, weights)
                    k2 = len(out[m.id]) + 1
                    out[m.id].append(
                        replace(
                            circuit,
                            name=f"mode-{m.id}-circuit-{k2}",
                            title=circuit.title + f" (circuit {k2})",
                        )
                    )
    return out


def _two_ways(mechanism, theta, mask, weights) -> np.ndarray:
    basis = _tangents(mechanism, theta, mask, weights)
    tangent = basis[:, 0] if basis.shape[1] else np.zeros(len(theta))
    return np.array([tangent, -tangent])


def _continue(mechanism, x0, t0, locked, weights, deadline) -> list[tuple[np.ndarray, bool]]:
    """Batched continuation along curves of configurations.

    The predictor extrapolates the last three configurations (quadratic in joint-space
    length), so that a curve is followed through a point where it touches another mode
    tangentially; a step is refused if it lands where the loop has more tangent
    directions (with the locked joints held) than at the start: there the trace would
    leave its mode for a larger one.

    Parameters
    ----------
    x0 : numpy.ndarray, shape (B, n)
        Closing start configurations.
    t0 : numpy.ndarray, shape (B, n)
        Unit start directions in weighted coordinates (zero at locked joints).
    locked : numpy.ndarray of bool, shape (B, n)

    Returns
    -------
    list of (numpy.ndarray of shape (M, n), bool)
        Each trace from its start, and whether it closed on itself.
    """
    count = len(x0)
    x, t = x0.copy(), t0.copy()
    h = np.full(count, STEP)
    length = np.zeros(count)
    active = np.linalg.norm(t, axis=1) > 0.5
    closed = np.zeros(count, dtype=bool)
    traces = [[x0[b].copy()] for b in range(count)]
    arcs = [[0.0] for _ in range(count)]
    baseline = _null_dims(mechanism, x0, locked, weights)
    revolute = mechanism.dh.revolute
    rows = np.arange(count)
    while active.any() and not deadline.expired():
        idx = rows[active]
        drive = np.argmax(np.abs(t[idx]) * ~locked[idx], axis=1)
        guess = x[idx] + h[idx, None] * t[idx] / weights
        for k, b in enumerate(idx):
            if len(traces[b]) >= 3:
                guess[k] = _extrapolate(traces[b][-3:], arcs[b][-3:], arcs[b][-1] + h[b])
                guess[k, locked[b]] = x0[b, locked[b]]  # held exactly, no rounding drift
        fixed = locked[idx].copy()
        fixed[np.arange(len(idx)), drive] = True
        proj = project_to_loop(mechanism, guess, fixed=fixed)
        y = np.array(proj.theta)
        step = (y - x[idx]) * weights
        move = np.linalg.norm(step, axis=1)
        correction = np.linalg.norm((y - guess) * weights, axis=1)
        along = np.einsum("ij,ij->i", step, t[idx]) / np.maximum(move, 1e-300)
        ok = proj.closed & (correction <= 0.3 * h[idx]) & (along >= 0.9) & (move >= 0.5 * h[idx])
        if ok.any():
            check = np.flatnonzero(ok)
            dims = _null_dims(mechanism, y[check], locked[idx[check]], weights)
            ok[check] = dims <= baseline[idx[check]]
        for k, b in enumerate(idx):
            if not ok[k]:
                h[b] *= 0.5
                if h[b] < _MIN_STEP:
                    active[b] = False
                continue
            x[b] = y[k]
            t[b] = step[k] / move[k]
            length[b] += move[k]
            traces[b].append(y[k].copy())
            arcs[b].append(length[b])
            if correction[k] < 0.05 * h[b]:
                h[b] = min(STEP, 1.5 * h[b])
            back = x0[b] - x[b]
            back[revolute] = _wrap(back[revolute])
            gap = np.linalg.norm(back * weights)
            if length[b] > 4 * STEP and gap < 0.75 * STEP and np.dot(t[b], t0[b]) > 0.5:
                traces[b].append(x[b] + back)  # the start, continued by whole turns
                closed[b] = True
                active[b] = False
            elif length[b] > _MAX_LENGTH:
                active[b] = False
    return [(np.array(traces[b]), bool(closed[b])) for b in range(count)]


def _extrapolate(points, arcs, at: float) -> np.ndarray:
    """Quadratic (Lagrange) extrapolation of three configurations at arc positions."""
    (p0, p1, p2), (s0, s1, s2) = points, arcs
    l0 = (at - s1) * (at - s2) / ((s0 - s1) * (s0 - s2))
    l1 = (at - s0) * (at - s2) / ((s1 - s0) * (s1 - s2))
    l2 = (at - s0) * (at - s1) / ((s2 - s0) * (s2 - s1))
    return l0 * p0 + l1 * p1 + l2 * p2


def _null_dims(mechanism, theta, locked, weights) -> np.ndarray:
    """Number of tangent directions of the loop that keep the locked joints, shape (B,)."""
    jac = loop_jacobian(mechanism, theta) / weights
    jac = jac * ~locked[:, None, :]
    sv = np.linalg.svd(jac, compute_uv=False)
    rank = (sv > 1e-7 * mechanism.length_scale).sum(axis=1)
    return (~locked).sum(axis=1) - rank


def _mode_path(mechanism, mode, theta, closed, locked, weights) -> ConfigurationPath:
    """The path of a traced 1-DOF mode, with its driving joint and labels."""
    names = mechanism.variable_names
    fixed = tuple(int(i) for i in np.flatnonzero(locked))
    moving = [i for i in range(theta.shape[1]) if i not in fixed]
    drive = max(moving, key=lambda i: np.ptp(theta[:, i]) * weights[i]) if moving else 0
    steps = np.diff(theta[:, drive])
    monotone = bool(np.all(steps >= -1e-12) or np.all(steps <= 1e-12))
    symbol = joint_symbol(names[drive])
    how = f"{symbol} driving" if monotone else f"{symbol} driving (back and forth)"
    label = f"mode {mode.id} (1-DOF): {how}"
    title = (
        f"mode {mode.id}: 1-DOF motion, {'a closed circuit' if closed else 'between range ends'}"
    )
    return ConfigurationPath(
        name=f"mode-{mode.id}",
        title=title,
        theta=_readonly(theta),
        segments=(Segment(0, len(theta), "mode", label, mode.id, fixed),),
        closed=closed,
        drive=(int(drive),),
        modes=(mode.id,),
    )


# ----- modes of 2 or more DOF: lines over the driving joints ----------------------------
def _many_dof_mode(mechanism, mode, start):
    """The tour path of a mode of 2+ DOF (each driving joint turned in turn) and, for 2
    DOF, its grid."""
    theta, basis, locked = start
    weights = joint_weights(mechanism)
    drive = _driving_joints(basis, mode.dof, locked)
    names = mechanism.variable_names
    pieces, segments, at = [], [], 0
    fixed = tuple(int(i) for i in np.flatnonzero(locked))
    current = theta.copy()
    for j in drive:
        span = _span(mechanism, mode, j, theta[j])
        line = _tour_line(mechanism, current, locked, drive, j, span, weights)
        others = ", ".join(joint_symbol(names[i]) for i in drive if i != j)
        label = f"mode {mode.id} ({mode.dof}-DOF): {joint_symbol(names[j])} turning, {others} fixed"
        piece = line if not pieces else line[1:]
        pieces.append(piece)
        segments.append(
            Segment(at, at + len(piece), "mode", label, mode.id, tuple(sorted({*fixed, *drive})))
        )
        at += len(piece)
        current = line[-1]
    path_theta = np.vstack(pieces)
    back = path_theta[0] - path_theta[-1]
    back[mechanism.dh.revolute] = _wrap(back[mechanism.dh.revolute])
    closed = bool(np.linalg.norm(back * weights) < 1e-6)
    free = ", ".join(joint_symbol(names[i]) for i in drive)
    path = ConfigurationPath(
        name=f"mode-{mode.id}",
        title=f"mode {mode.id}: {mode.dof}-DOF motion, driven by {free}",
        theta=_readonly(path_theta),
        segments=tuple(segments),
        closed=closed,
        drive=tuple(int(i) for i in drive),
        modes=(mode.id,),
    )
    grid = _grid(mechanism, mode, theta, locked, drive, weights) if mode.dof == 2 else None
    return path, grid


def _driving_joints(basis: np.ndarray, dof: int, locked: np.ndarray) -> tuple[int, ...]:
    """The ``dof`` unlocked joints whose tangent rows are best conditioned."""
    unlocked = [int(i) for i in np.flatnonzero(~locked)]
    if basis.shape[1] < dof:
        return tuple(unlocked[:dof])
    best, picked = -1.0, tuple(unlocked[:dof])
    for combo in combinations(unlocked, dof):
        value = abs(float(np.linalg.det(basis[list(combo), :dof])))
        if value > best + 1e-12:
            best, picked = value, combo
    return tuple(picked)


def _span(mechanism, mode, j: int, value: float) -> tuple[float, float]:
    """The interval of joint j around ``value`` to sweep (a whole turn where free)."""
    name = mechanism.variable_names[j]
    arcs = mode.ranges.get(name, ())
    revolute = bool(mechanism.dh.revolute[j])
    for lo, hi in arcs:
        if revolute and hi - lo >= 2 * np.pi - 1e-9:
            return value - np.pi, value + np.pi
        shift = 2 * np.pi * np.round((value - 0.5 * (lo + hi)) / (2 * np.pi)) if revolute else 0.0
        if lo + shift - 1e-9 <= value <= hi + shift + 1e-9:
            return lo + shift, hi + shift
    if revolute:
        return value - np.pi, value + np.pi
    return value - mechanism.length_scale, value + mechanism.length_scale


def _tour_line(mechanism, start, locked, drive, j, span, weights) -> np.ndarray:
    """Turn joint j from ``start`` through its span and back to its start value (a whole
    turn where the span is the circle), the other driving joints fixed."""
    lo, hi = span
    value = start[j]
    fixed = locked.copy()
    fixed[list(drive)] = True
    step = STEP / weights[j]
    if bool(mechanism.dh.revolute[j]) and hi - lo >= 2 * np.pi - 1e-9:
        targets = value + np.linspace(0.0, 2 * np.pi, int(np.ceil(2 * np.pi / step)) + 1)
        line = _follow(mechanism, start, fixed, j, targets[1:], weights)
        if len(line) == len(targets):
            return line
        up = line
    else:
        up = _follow(mechanism, start, fixed, j, np.arange(value + step, hi, step), weights)
    down = _follow(mechanism, start, fixed, j, np.arange(value - step, lo, -step), weights)
    return np.vstack([up, up[::-1][1:], down[1:], down[::-1][1:]])


def _follow(mechanism, start, fixed, j, targets, weights) -> np.ndarray:
    """Set joint j to each target in turn, the fixed joints held, the others projected
    (secant predictor); stops before the first step that does not close or jumps.

    Returns
    -------
    numpy.ndarray, shape (M, n)
        ``start`` and the configurations reached.
    """
    out = [np.asarray(start, dtype=float)]
    for value in targets:
        guess = out[-1].copy()
        if len(out) > 1:
            guess += out[-1] - out[-2]
        guess[fixed] = start[fixed]
        guess[j] = value
        proj = project_to_loop(mechanism, guess[None], fixed=fixed)
        y = np.array(proj.theta[0])
        if not proj.closed[0] or np.linalg.norm((y - guess) * weights) > 3 * STEP:
            break
        out.append(y)
    return np.array(out)


def _grid(mechanism, mode, theta, locked, drive, weights) -> ModeGrid:
    """Configurations over a grid of the two driving joints, by continuation from the
    sample: along the second driving joint first, then along the first from each node."""
    i, j = drive
    values = []
    for k in (i, j):
        lo, hi = _span(mechanism, mode, k, theta[k])
        if bool(mechanism.dh.revolute[k]) and hi - lo >= 2 * np.pi - 1e-9:
            values.append(theta[k] + np.linspace(-np.pi, np.pi, GRID_NODES))
        else:
            values.append(np.linspace(lo, hi, GRID_NODES))
    vi, vj = values
    ci = int(np.argmin(np.abs(vi - theta[i])))
    cj = int(np.argmin(np.abs(vj - theta[j])))
    fixed = locked.copy()
    fixed[[i, j]] = True
    out = np.full((GRID_NODES, GRID_NODES, len(theta)), np.nan)
    first = theta.copy()
    first[i], first[j] = vi[ci], vj[cj]
    proj = project_to_loop(mechanism, first[None], fixed=fixed)
    if not proj.closed[0]:
        return ModeGrid(mode.id, (int(i), int(j)), (_readonly(vi), _readonly(vj)), _readonly(out))
    out[ci, cj] = proj.theta[0]
    for direction in (1, -1):  # the sample's row, along joint j
        nodes = np.arange(cj + direction, GRID_NODES if direction > 0 else -1, direction)
        line = _follow(mechanism, out[ci, cj], fixed, j, vj[nodes], weights)
        for node, config in zip(nodes, line[1:], strict=False):
            out[ci, node] = config
    row = np.flatnonzero(np.isfinite(out[ci]).all(axis=1))
    for direction in (1, -1):  # every column from that row, along joint i, all at once
        prev = out[ci, row].copy()
        before = prev.copy()
        alive = np.ones(len(row), dtype=bool)
        for k in range(1, GRID_NODES):
            r = ci + direction * k
            if not 0 <= r < GRID_NODES or not alive.any():
                break
            guess = prev + (prev - before)
            guess[:, j] = vj[row]
            guess[:, i] = vi[r]
            guess[:, locked] = theta[locked]
            proj = project_to_loop(mechanism, guess, fixed=np.broadcast_to(fixed, guess.shape))
            y = np.array(proj.theta)
            jump = np.linalg.norm((y - guess) * weights, axis=1)
            good = alive & proj.closed & (jump < _GRID_JUMP)
            out[r, row[good]] = y[good]
            alive &= good
            before, prev = prev, np.where(good[:, None], y, prev)
    return ModeGrid(mode.id, (int(i), int(j)), (_readonly(vi), _readonly(vj)), _readonly(out))


# ----- transitions ------------------------------------------------------------------------
def _transition_path(mechanism, transition, by_id, mode_paths, starts):
    """In along the first mode of the transition, rest there, out along the second."""
    if len(transition.modes) < 2:
        return None, "fewer than two modes meet there"
    weights = joint_weights(mechanism)
    point = np.array(transition.theta, dtype=float)
    if not loop_residual(mechanism, point) <= closure_limit(mechanism.length_scale):
        return None, "the transition configuration does not close the loop"
    ids = transition.modes[:2]
    legs = []
    for mode_id in ids:
        mode = by_id.get(mode_id)
        if mode is None:
            return None, f"mode {mode_id} is unknown"
        leg = _leg(mechanism, mode, point, mode_paths, starts.get(mode_id), weights)
        if leg is None:
            return None, f"no path along mode {mode_id} reaches it"
        legs.append(leg)
    arrive, theta = _in_rest_out(mechanism, legs[0], legs[1], point)
    names = mechanism.variable_names
    a, b = (by_id[i] for i in ids)
    fixed_a = tuple(int(i) for i in np.flatnonzero(_locked_mask(mechanism, a)))
    fixed_b = tuple(int(i) for i in np.flatnonzero(_locked_mask(mechanism, b)))
    n_a, n_h = len(arrive), HOLD
    segments = (
        Segment(
            0,
            n_a,
            "mode",
            f"along mode {a.id} ({a.dof}-DOF) into transition {transition.id}",
            a.id,
            fixed_a,
        ),
        Segment(
            n_a,
            n_a + n_h,
            "hold",
            f"transition {transition.id}: modes {', '.join(map(str, transition.modes))} meet",
        ),
        Segment(
            n_a + n_h, len(theta), "mode", f"out along mode {b.id} ({b.dof}-DOF)", b.id, fixed_b
        ),
    )
    deg = ", ".join(joint_value_text(names[k], v) for k, v in enumerate(point))
    return (
        ConfigurationPath(
            name=f"transition-{transition.id}",
            title=f"transition {transition.id} ({deg}): from mode {a.id} into mode {b.id}",
            theta=_readonly(theta),
            segments=segments,
            closed=False,
            modes=(a.id, b.id),
            transitions=(transition.id,),
            transition=_readonly(arrive[-1]),
        ),
        "",
    )


def _crossing_path(mechanism, crossing, mode):
    """In along one branch of a 1-DOF mode into a crossing, rest, out along another."""
    weights = joint_weights(mechanism)
    point = np.array(crossing.theta, dtype=float)
    if len(crossing.tangents) < 2:
        return None, "the local test does not separate two branches there"
    locked = _locked_mask(mechanism, mode)
    legs = []
    for tangent in crossing.tangents[:2]:
        direction = np.asarray(tangent, dtype=float) * weights
        direction[locked] = 0.0
        direction /= max(float(np.linalg.norm(direction)), 1e-300)
        ((trace, _),) = _continue(
            mechanism, point[None], direction[None], locked[None], weights, Deadline.none()
        )
        if len(trace) < 3:
            return None, "the continuation could not leave the crossing"
        legs.append(_cut(trace[::-1], weights))
    arrive, theta = _in_rest_out(mechanism, legs[0], legs[1], point)
    fixed = tuple(int(i) for i in np.flatnonzero(locked))
    n_a = len(arrive)
    label = f"s{crossing.id}"
    segments = (
        Segment(
            0,
            n_a,
            "mode",
            f"along one branch of mode {mode.id} into crossing {label}",
            mode.id,
            fixed,
        ),
        Segment(n_a, n_a + HOLD, "hold", f"crossing {label}: two branches of mode {mode.id} meet"),
        Segment(
            n_a + HOLD,
            len(theta),
            "mode",
            f"out along the other branch of mode {mode.id}",
            mode.id,
            fixed,
        ),
    )
    names = mechanism.variable_names
    deg = ", ".join(joint_value_text(names[k], v) for k, v in enumerate(point))
    return (
        ConfigurationPath(
            name=f"singular-{crossing.id}",
            title=f"crossing {label} of mode {mode.id} ({deg}): switching branch",
            theta=_readonly(theta),
            segments=segments,
            closed=False,
            modes=(mode.id,),
            transition=_readonly(arrive[-1]),
        ),
        "",
    )


def _in_rest_out(mechanism, first, second, point):
    """One path from two legs that each arrive at ``point`` (last row): in along the
    first, `HOLD` rows at the point, out along the second reversed. Returns the arriving
    part (its last row exactly ``point``) and the whole path, shape (N, n)."""
    arrive = _continue_from(first, point, mechanism)
    leave = _continue_from(second[::-1], arrive[-1], mechanism, first=True)
    hold = np.repeat(arrive[-1:], HOLD, axis=0)
    return arrive, np.vstack([arrive, hold, leave[1:]])


def _leg(mechanism, mode, point, mode_paths, start, weights):
    """Configurations along a mode arriving at ``point`` (last row), about `APPROACH` long."""
    if mode.dof == 1:
        for path in (p for p in mode_paths if p.modes == (mode.id,)):
            k, gap = _nearest(path.theta, point, mechanism, weights)
            if gap > _NEAR:
                continue
            return _before(path, k, weights)
        # not on a traced circuit: trace the mode from the transition itself
        locked = _locked_mask(mechanism, mode)
        basis = _tangents(mechanism, point, locked, weights)
        if basis.shape[1] != 1:
            return None
        ((trace, _),) = _continue(
            mechanism, point[None], basis[:, :1].T, locked[None], weights, Deadline.none()
        )
        if len(trace) < 3:
            return None
        return _cut(trace[::-1], weights)
    if start is None or mode.dof < 1:
        return None
    _, basis, locked = start
    drive = _driving_joints(_tangents(mechanism, start[0], locked, weights), mode.dof, locked)
    fixed = locked.copy()
    fixed[list(drive)] = True
    for signs in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        direction = np.zeros(len(point))
        for s, j in zip(signs, drive[:2], strict=False):
            direction[j] = s / weights[j]
        direction /= np.linalg.norm(direction * weights)
        steps = int(np.ceil(APPROACH / STEP))
        line = [point.copy()]
        for k in range(1, steps + 1):
            guess = line[-1] + STEP * direction
            if len(line) > 1:
                guess = line[-1] + (line[-1] - line[-2])
            guess[fixed] = (point + k * STEP * direction)[fixed]
            proj = project_to_loop(mechanism, guess[None], fixed=fixed)
            if not proj.closed[0] or np.linalg.norm((proj.theta[0] - guess) * weights) > 3 * STEP:
                break
            line.append(np.array(proj.theta[0]))
        if len(line) > steps // 2:
            return np.array(line[::-1])
    return None


def _before(path: ConfigurationPath, k: int, weights) -> np.ndarray:
    """The stretch of a path that arrives at its configuration k, at most `APPROACH` long
    (going round a closed path; from the other side near the start of an open one)."""
    theta = path.theta
    if path.closed:
        period = theta[-1] - theta[0]
        extended = np.vstack([theta[:-1] - period, theta])
        k += len(theta) - 1
        return _cut(extended[: k + 1], weights)
    arc = _arc(theta[: k + 1], weights)
    if arc[-1] >= 0.5 * APPROACH or k == len(theta) - 1:
        return _cut(theta[: k + 1], weights)
    return _cut(theta[k:][::-1], weights)


def _cut(theta: np.ndarray, weights) -> np.ndarray:
    """The last stretch of at most `APPROACH` of a sequence of configurations."""
    arc = _arc(theta[::-1], weights)
    count = int(np.searchsorted(arc, APPROACH, side="right"))
    return theta[len(theta) - max(count, 2) :]


def _continue_from(
    theta: np.ndarray, point: np.ndarray, mechanism, first: bool = False
) -> np.ndarray:
    """Shift a leg by whole turns so that its end (or its first row) meets ``point``,
    and make that row exactly ``point``."""
    theta = np.array(theta, dtype=float)
    row = 0 if first else -1
    gap = point - theta[row]
    revolute = mechanism.dh.revolute
    turns = np.zeros(len(point))
    turns[revolute] = 2 * np.pi * np.round(gap[revolute] / (2 * np.pi))
    theta += turns
    theta[row] = point
    return theta


# ----- QME branches (RRRRS) ------------------------------------------------------------------
def branch_path(
    mechanism: Mechanism,
    branch,
    frames: int = BRANCH_SAMPLES,
    *,
    name: str = "branch",
    label: str | None = None,
) -> ConfigurationPath:
    """Configurations along a QME branch, evenly spaced in joint-space length.

    Parameters
    ----------
    mechanism : Mechanism
    branch : loopmodes.families.rrrrs.branches.Branch
    frames : int
        Number of configurations.
    name : str
    label : str, optional
        Segment label; default: the branch's theta_1 range.

    Returns
    -------
    ConfigurationPath
    """
    weights = joint_weights(mechanism)
    theta = _continuous(branch.theta)
    s = _arc(theta, weights)
    guess, drive = _interpolate(theta, s, np.linspace(0.0, s[-1], frames), weights)
    fixed = np.zeros(guess.shape, dtype=bool)
    fixed[np.arange(frames), drive] = True
    proj = project_to_loop(mechanism, guess, fixed=fixed)
    out = np.array(proj.theta)
    bad = np.flatnonzero(~proj.closed)
    if len(bad):
        out[bad] = theta[
            np.argmin(np.abs(s[None, :] - np.linspace(0.0, s[-1], frames)[bad, None]), axis=1)
        ]
    t1 = np.degrees(branch.theta[[0, -1], 0])
    label = label or f"1-DOF branch, θ1 from {t1[0]:.0f}° to {t1[1]:.0f}°"
    return ConfigurationPath(
        name=name,
        title=label,
        theta=_readonly(out),
        segments=(Segment(0, frames, "branch", label),),
        closed=bool(branch.closed),
    )


def _branch_modes(mechanism, theta, modes, mode_paths) -> tuple[int, ...]:
    """The modes a branch lies on: its locked joints agree with the mode's values and its
    configurations lie on the mode's traced circuit (1-DOF modes)."""
    weights = joint_weights(mechanism)
    picks = theta[np.linspace(0, len(theta) - 1, 5).round().astype(int)]
    found = []
    names = mechanism.variable_names
    for m in modes.modes:
        locked = [(names.index(k), v) for k, v in m.locked.items() if k in names]
        on = True
        for point in picks:
            if any(abs(_wrap(point[i] - v)) > 1e-6 for i, v in locked):
                on = False
                break
            if m.dof == 1:
                circuits = [p for p in mode_paths if p.modes == (m.id,)]
                if (
                    not circuits
                    or min(_nearest(p.theta, point, mechanism, weights)[1] for p in circuits)
                    > _NEAR
                ):
                    on = False
                    break
        if on:
            found.append(m.id)
    return tuple(found)


# ----- helpers ------------------------------------------------------------------------------
def joint_symbol(name: str) -> str:
    """A joint variable's name as shown: ``"theta2"`` -> ``"θ2"``, ``"d3"`` -> ``"d3"``."""
    return name.replace("theta", "θ")


def joint_value_text(name: str, value: float) -> str:
    """``"θ2 = -90.0°"`` (revolute, degrees in (-180, 180]) or ``"d3 = 0.5"``."""
    if name.startswith("theta"):
        return f"{joint_symbol(name)} = {degrees_wrapped(value):.1f}°"
    return f"{name} = {value:.4g}"


def degrees_wrapped(value) -> np.ndarray | float:
    """Radians as degrees in (-180, 180], rounded to 1e-9 (no -0.0, no -180)."""
    deg = np.round(np.degrees(_wrap(value)), 9) + 0.0
    deg = np.where(deg <= -180.0, deg + 360.0, deg)
    return float(deg) if np.ndim(deg) == 0 else deg


SEAM = 1e-3
"""Degrees from +-180 within which a marked angle is drawn at both ends of the axis."""


def seam_copies(degrees: float) -> list[float]:
    """Where to mark an angle (degrees in (-180, 180]) on an axis from -180 to 180: at
    both ends when it lies on the seam (a curve passing there may be drawn at either)."""
    if abs(abs(degrees) - 180.0) < SEAM:
        return [180.0, -180.0]
    return [degrees]


def _nearest(theta: np.ndarray, point: np.ndarray, mechanism, weights) -> tuple[int, float]:
    """Index of the configuration of ``theta`` nearest ``point`` (whole turns ignored),
    and its distance."""
    gap = _distance(theta - point, mechanism, weights)
    k = int(np.argmin(gap))
    return k, float(gap[k])


def _distance(delta: np.ndarray, mechanism, weights) -> np.ndarray:
    delta = np.array(delta, dtype=float)
    revolute = mechanism.dh.revolute
    delta[..., revolute] = _wrap(delta[..., revolute])
    return np.linalg.norm(delta * weights, axis=-1)


def _continuous(theta: np.ndarray) -> np.ndarray:
    """Unwrap the columns of a sample sequence."""
    return np.unwrap(np.array(theta, dtype=float), axis=0)


def _arc(theta: np.ndarray, weights) -> np.ndarray:
    """Cumulative joint-space length, from 0."""
    if len(theta) < 2:
        return np.zeros(len(theta))
    step = np.linalg.norm(np.diff(theta, axis=0) * weights, axis=1)
    return np.concatenate([[0.0], np.cumsum(step)])


def _interpolate(theta, s, targets, weights) -> tuple[np.ndarray, np.ndarray]:
    """Linear interpolation at arc lengths ``targets``, and at each the joint that moves
    most there (to hold while projecting)."""
    keep = np.concatenate([[True], np.diff(s) > 0])
    s, theta = s[keep], theta[keep]
    if len(s) == 1:
        return np.repeat(theta, len(targets), axis=0), np.zeros(len(targets), dtype=int)
    out = np.column_stack([np.interp(targets, s, theta[:, j]) for j in range(theta.shape[1])])
    seg = np.clip(np.searchsorted(s, targets, side="right") - 1, 0, len(s) - 2)
    motion = np.abs(theta[seg + 1] - theta[seg]) * weights
    return out, np.argmax(motion, axis=1)


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a
