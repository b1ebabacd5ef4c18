"""Real circuits of a 2-DOF mode (its connected pieces), from the fibres of one joint.

A revolute joint k that moves on the mode's component M restricts to a function on its
real points M_R (compact: every joint revolute). Its critical points, where the twist
Jacobian J without column k has rank below n - 2 (every (n - 2)-minor vanishes:
`loopmodes.algebra.joint_limits.limit_equations` with ``dof=2``), include the singular
points of M and where other modes cross it; msolve lists them exactly. Between two
consecutive critical values joint k is a proper submersion of M_R onto the open arc, a
locally trivial fibration (Ehresmann): the circuits of the fibre at the middle level of
each arc stand for all its levels. So every connected piece of M_R contains a critical
point or meets every fibre, and the pieces are the connected parts of a graph:

- nodes: the real critical points, and the circuits of the fibre at each middle level
  (traced by continuation on M's own equations, joint k held);
- edges: paths on M traced by continuation with joint k moving monotonically: from
  points round each critical point (in every direction of M's tangent space there) to
  the middle levels on either side, and from a point of each circuit across the
  critical value to the next middle level in both directions.

The starts are the critical points and, for pieces without one, the points of one fibre
found exactly: at a middle level, the limit positions of a second joint j on that fibre
(`limit_equations` with joint k held) and the slice where j takes one value, which meet
every compact circuit of the fibre.

What this proves: the critical values and the starts are exact (msolve); the fibre
circuits and the paths that join them are traced, so the count is numerical. A path
that fails only leaves two nodes apart, so a failed join can overcount, a path that
jumps sheets could undercount; neither is seen on the loops checked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from loopmodes.algebra.evaluate import joint_equations
from loopmodes.algebra.joint_limits import limit_equations
from loopmodes.algebra.meetings import meeting
from loopmodes.algebra.realpoints import circle_point
from loopmodes.analysis.assembly import fibre_equations, polyline_distance
from loopmodes.analysis.result import ModeCircuit
from loopmodes.kinematics.forward import loop_residual
from loopmodes.kinematics.joint_space import wrap_configuration
from loopmodes.kinematics.tracing import trace_branch
from loopmodes.limits import Deadline
from loopmodes.model.mechanism import Mechanism

ROUND = 0.05
"""Distance (rad) from a critical point of the points round it that start paths."""
DIRECTIONS = 24
"""Directions round a critical point (in its tangent space) that start paths."""
ON_CIRCUIT = 5e-3
"""A path's end this close (rad) to a traced circuit's polyline lies on that circuit."""
SAME_LEVEL = 1e-7
"""Critical values closer than this (rad) are one level."""
MODE_SECONDS = 10.0
"""Wall-clock seconds for the circuits of one 2-DOF mode at most (within the command's
budget); a mode not done by then says its circuits were not counted in time."""
JOINTS_TRIED = 3
"""Joints tried in turn until one has finitely many critical points on the mode."""
SAMPLE_STARTS = 8
"""Real points of the mode that start circuits too when one fibre's points were not all
found exactly."""
_STEP = 0.1  # largest step of a path, joint units
_SMALLEST = 1e-5  # smallest step before a path is given up
_SOLVED = 1e-11  # relative residual of the component's equations on a path
_PATH_POINTS = 4000  # steps of one path at most


@dataclass(frozen=True)
class SurfaceCircuits:
    """The real circuits of a 2-DOF mode, counted from the fibres of one joint.

    Attributes
    ----------
    count : int
        Connected pieces of the mode's real points found.
    configurations : tuple of tuple of float
        One configuration on each piece (radians).
    joint : int
        0-based joint whose fibres were traced.
    critical : int
        Its real critical points on the mode (exact).
    reached : bool
        True when the starts meet every piece (the critical points and one fibre's
        points were found exactly); the joins are traced either way.
    how : str
        How the count was made, for notes.
    """

    count: int
    configurations: tuple[tuple[float, ...], ...]
    joint: int
    critical: int
    reached: bool
    how: str


def surface_circuits(
    mechanism: Mechanism, values, component, samples, deadline: Deadline
) -> SurfaceCircuits | None:
    """The real circuits of an exact 2-DOF component with real points.

    Parameters
    ----------
    mechanism : Mechanism
        Every joint revolute.
    values : tuple of (str, sympy.Expr) or None
        The exact values of the component (``LoopIdeal.values``).
    component : Component
        Exact, of dimension 2.
    samples : numpy.ndarray, shape (S, n)
        Real points of the mode (radians), starts for pieces the exact starts miss.
    deadline : Deadline

    Returns
    -------
    SurfaceCircuits or None
        None when it cannot be counted (time, a prismatic joint, a critical set of
        positive dimension).
    """
    if not bool(np.all(mechanism.dh.revolute)) or component.dimension != 2 or not len(samples):
        return None
    equations = joint_equations(component.generators, component.ring, mechanism.kinds)
    critical, k, j = None, 0, 1
    for k, j in _fibre_joints(equations, np.asarray(samples[0], dtype=float))[:JOINTS_TRIED]:  # noqa: B007
        limits = limit_equations(mechanism, values=values, joints=(k + 1,), dof=2,
                                 expired=deadline.expired)  # fmt: skip
        critical = _solved(mechanism, component, limits, k, deadline)
        if critical is not None or deadline.expired():
            break
    if critical is None:
        return None
    levels = _middle_levels(critical[:, k])
    level = levels[int(np.argmax(_arc_widths(critical[:, k], levels)))]
    fibre_starts, reached = _fibre_points(mechanism, values, component, k, j, level, deadline)
    graph = _Graph(mechanism, equations, k, levels, deadline)
    graph.add_critical(critical)
    graph.add_start(fibre_starts if reached else [*fibre_starts, *samples[:SAMPLE_STARTS]])
    graph.close()
    if deadline.expired():  # a path or a fibre cut short: pieces may not have been joined
        return None
    pieces = graph.pieces()
    configurations = tuple(tuple(float(x) for x in wrap_configuration(mechanism, p))
                           for p in pieces)  # fmt: skip
    name = mechanism.variable_names[k]
    how = (
        f"real circuits from the fibres of {name}: {len(critical)} real critical point(s) "
        f"(exact, msolve), {len(graph.circuits)} fibre circuit(s) traced at "
        f"{len(levels)} level(s) between them and joined by {graph.joins} traced path(s)"
    )
    if not reached:
        how += "; one fibre's points were not found exactly, so a piece may be missed"
    return SurfaceCircuits(len(pieces), configurations, k, len(critical), reached, how)  # fmt: skip


def _fibre_joints(equations, sample: np.ndarray) -> list[tuple[int, int]]:
    """Joints k whose fibres may be traced, largest rate on the tangent plane at the
    sample first, each with the joint j that moves most along its fibre there."""
    _, jac = equations(sample[None])
    kernel = np.linalg.svd(jac[0])[2][-2:]  # rows span the tangent plane (rank n - 2)
    rates = np.linalg.norm(kernel, axis=0)
    out = []
    for k in np.argsort(-rates):
        if rates[k] < 1e-6:
            break
        along = kernel[0] * kernel[1][k] - kernel[1] * kernel[0][k]  # no rate of joint k
        along[k] = 0.0
        out.append((int(k), int(np.argmax(np.abs(along)))))
    return out


def _solved(mechanism, component, equations, k, deadline) -> np.ndarray | None:
    """The real points of the component where the equations of joint k vanish, or None."""
    if equations is None or not equations.get(k + 1):
        return None if equations is None else np.zeros((0, mechanism.n_joints))
    found = meeting(component.generators, equations[k + 1], component.ring, mechanism,
                    pair=(component.index, component.index), deadline=deadline)  # fmt: skip
    if found.dimension is None or found.dimension > 0:
        return None
    if found.real is None:
        return np.zeros((0, mechanism.n_joints))
    return np.asarray(found.real.points, dtype=float).reshape(-1, mechanism.n_joints)


def _middle_levels(values: np.ndarray) -> np.ndarray:
    """The middle level of each arc between consecutive critical values on the circle
    (one level, opposite the critical value or at 0, when there are fewer than two)."""
    c = np.sort(np.mod(values, 2 * np.pi))
    if len(c):
        c = c[np.concatenate([[True], np.diff(c) > SAME_LEVEL])]
    if len(c) == 0:
        return np.array([0.0])
    following = np.concatenate([c[1:], [c[0] + 2 * np.pi]])
    return np.mod(0.5 * (c + following), 2 * np.pi)


def _arc_widths(values: np.ndarray, levels: np.ndarray) -> np.ndarray:
    """Width of each level's arc (the whole circle with fewer than two critical values)."""
    c = np.unique(np.round(np.mod(values, 2 * np.pi), 9))
    if len(c) < 2:
        return np.full(len(levels), 2 * np.pi)
    return np.mod(np.concatenate([c[1:], [c[0] + 2 * np.pi]]) - c, 2 * np.pi)


def _fibre_points(mechanism, values, component, k, j, level, deadline):
    """Exact points of the fibre of joint k at ``level`` that lie on every compact circuit
    of that fibre: the limit positions of joint j on it and a slice of j."""
    fibre = [*component.generators, *_held_at(k, level)]
    limits = limit_equations(mechanism, values=values, joints=(j + 1,), dof=2, held=(k + 1,),
                             expired=deadline.expired)  # fmt: skip
    points = []
    reached = limits is not None
    if limits is not None and limits.get(j + 1):
        found = meeting(fibre, limits[j + 1], component.ring, mechanism,
                        pair=(component.index, component.index), deadline=deadline)  # fmt: skip
        reached = found.dimension is not None and found.dimension <= 0
        if found.real is not None and found.dimension == 0:
            points += list(found.real.points)
    found = meeting(fibre, _held_at(j, 0.5), component.ring, mechanism,
                    pair=(component.index, component.index), deadline=deadline)  # fmt: skip
    reached = reached and found.dimension is not None and found.dimension <= 0
    if found.real is not None and found.dimension == 0:
        points += list(found.real.points)
    return [np.asarray(p, dtype=float) for p in points], reached


def _held_at(joint: int, angle: float) -> list[str]:
    """Equations holding a revolute joint (0-based) at the rational point of the circle
    next to the angle (t = tan(angle / 2) to 3 digits; the level of a fibre need only be
    inside its arc)."""
    c, s = circle_point(math.tan(angle / 2), 1000)
    return [
        f"{c.denominator}*c{joint + 1}-({c.numerator})",
        f"{s.denominator}*s{joint + 1}-({s.numerator})",
    ]


class _Graph:
    """Critical points and fibre circuits, joined by traced paths (union-find)."""

    def __init__(self, mechanism, equations, k, levels, deadline):
        self.mechanism = mechanism
        self.equations = equations
        self.k = k
        self.levels = levels
        self.deadline = deadline
        self.revolute = mechanism.dh.revolute
        self.parent: list[int] = []
        self.where: list[np.ndarray] = []  # a configuration of each node
        self.circuits: list[tuple[int, int, np.ndarray]] = []  # (node, level, polyline)
        self.waiting: list[int] = []  # circuits whose paths to the next levels are due
        self.joins = 0

    def _node(self, at: np.ndarray) -> int:
        self.parent.append(len(self.parent))
        self.where.append(np.asarray(at, dtype=float))
        return len(self.parent) - 1

    def _root(self, a: int) -> int:
        while self.parent[a] != a:
            self.parent[a] = self.parent[self.parent[a]]
            a = self.parent[a]
        return a

    def _join(self, a: int, b: int) -> None:
        self.joins += 1
        self.parent[self._root(a)] = self._root(b)

    def _level_of(self, value: float) -> int:
        """The index of the arc (its middle level) that contains the angle."""
        c = np.mod(value, 2 * np.pi)
        gap = np.abs(np.angle(np.exp(1j * (self.levels - c))))
        return int(np.argmin(gap))

    def _circuit_at(self, point: np.ndarray, level: int) -> int:
        """The node of the traced circuit at ``level`` through the point (traced if new)."""
        for node, at, line in self.circuits:
            if at == level and polyline_distance(point[None], line, self.revolute) < ON_CIRCUIT:
                return node
        fibre = fibre_equations(self.equations, self.k, float(point[self.k]))
        branch = trace_branch(fibre, point, revolute=self.revolute, deadline=self.deadline,
                              input_joint=self.k, step=0.08, max_points=3000)  # fmt: skip
        node = self._node(point)
        self.circuits.append((node, level, branch.points))
        self.waiting.append(len(self.circuits) - 1)
        return node

    def _to_levels(self, points, levels, ways) -> list:
        """Move each point along the mode, joint k monotone, to a middle level: upwards
        (way 1), downwards (-1; a whole turn where it is at that level already) or the
        nearer way within its arc (0). The ends, None where a path failed."""
        if not len(points):
            return []
        now = np.array([float(p[self.k]) for p in points])
        gap = np.mod(self.levels[np.asarray(levels)] - now, 2 * np.pi)
        ways = np.asarray(ways)
        gap = np.where(ways == 0, np.angle(np.exp(1j * gap)), gap)
        gap = np.where((ways > 0) & (gap < SAME_LEVEL), gap + 2 * np.pi, gap)
        gap = np.where(ways < 0, gap - 2 * np.pi, gap)
        return _paths(self.equations, np.array(points), self.k, now + gap, self.deadline)

    def add_critical(self, points: np.ndarray) -> None:
        """The critical points: nodes, each joined to the circuits that paths from round it
        reach."""
        owners, starts, levels, ways = [], [], [], []
        for p in points:
            node = self._node(p)
            value = float(p[self.k])
            for q in _round(self.equations, p, self.k):
                way = 1 if q[self.k] > value else -1
                owners.append(node)
                starts.append(q)
                levels.append(self._level_of(value + 1e-3 * way))
                ways.append(way)
        ends = self._to_levels(starts, levels, ways)
        for node, end, level in zip(owners, ends, levels, strict=True):
            if end is not None:
                self._join(node, self._circuit_at(end, level))

    def add_start(self, points) -> None:
        """Real points of the mode: each moved to its arc's middle level, its circuit a
        node."""
        levels = [self._level_of(float(p[self.k])) for p in points]
        for end, level in zip(self._to_levels(points, levels, [0] * len(levels)), levels,
                              strict=True):  # fmt: skip
            if end is not None:
                self._circuit_at(end, level)

    def close(self) -> None:
        """Paths from each circuit to the next level both ways, until none is new."""
        while self.waiting and not self.deadline.expired():
            due = [self.circuits[w] for w in self.waiting]
            self.waiting = []
            starts, levels, ways, owners = [], [], [], []
            for node, level, line in due:
                for way in (1, -1):
                    owners.append(node)
                    starts.append(line[len(line) // 3])
                    levels.append((level + way) % len(self.levels))
                    ways.append(way)
            for node, end, level in zip(owners, self._to_levels(starts, levels, ways), levels,
                                        strict=True):  # fmt: skip
                if end is not None:
                    self._join(node, self._circuit_at(end, level))

    def pieces(self) -> list[np.ndarray]:
        """One configuration per connected part (a circuit's point where it has one)."""
        out: dict[int, np.ndarray] = {}
        for node in range(len(self.parent)):
            out.setdefault(self._root(node), self.where[node])
        return list(out.values())


def _round(equations, p: np.ndarray, k: int) -> list[np.ndarray]:
    """Points of the component at distance about `ROUND` from p in every direction of its
    tangent space there (wider at a singular point), off the level of p."""
    _, jac = equations(p[None])
    _, sigma, vt = np.linalg.svd(jac[0])
    rank = int(np.sum(sigma > 1e-8 * max(float(sigma[0]), 1.0)))
    kernel = vt[rank:]
    if len(kernel) < 2:
        return []
    if len(kernel) == 2:
        angles = np.linspace(0, 2 * np.pi, DIRECTIONS, endpoint=False)
        directions = np.cos(angles)[:, None] * kernel[0] + np.sin(angles)[:, None] * kernel[1]
    else:
        mix = np.random.default_rng(len(kernel)).standard_normal((4 * DIRECTIONS, len(kernel)))
        directions = mix @ kernel
        directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    q, ok = _newton(equations, p + ROUND * directions)
    far = np.linalg.norm(q - p, axis=1)
    keep = ok & (far > 0.3 * ROUND) & (far < 3 * ROUND) & (np.abs(q[:, k] - p[k]) > SAME_LEVEL)
    return list(q[keep])


def _newton(equations, x: np.ndarray, held: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Minimum-norm Gauss-Newton onto the component from each row of x (shape (B, n)),
    joint ``held`` kept; the points and which converged."""
    x = np.array(x, dtype=float)
    done = np.zeros(len(x), dtype=bool)
    for _ in range(12):
        todo = np.flatnonzero(~done)
        if not len(todo):
            break
        value, jac = equations(x[todo])
        small = np.abs(value).max(axis=1) < _SOLVED
        done[todo[small]] = True
        todo, value, jac = todo[~small], value[~small], jac[~small]
        if held is not None:
            jac[:, :, held] = 0.0
        x[todo] -= (np.linalg.pinv(jac) @ value[..., None])[..., 0]
    if not done.all():
        value, _ = equations(x[~done])
        done[np.flatnonzero(~done)[np.abs(value).max(axis=1) < _SOLVED]] = True
    return x, done


def _paths(equations, x: np.ndarray, k: int, target: np.ndarray, deadline: Deadline) -> list:
    """Continuation along the component from each row of x (shape (B, n)) with joint k
    moving monotonically to its target: tangent predictor (the component's tangent with
    unit rate of joint k, least norm), corrector with joint k held. The ends, None where
    the step fell below `_SMALLEST` (a critical point in the way) or the time ran out."""
    x = np.array(x, dtype=float)
    n = x.shape[1]
    sign = np.where(target > x[:, k], 1.0, -1.0)
    h = np.full(len(x), _STEP)
    alive = np.ones(len(x), dtype=bool)
    done = np.zeros(len(x), dtype=bool)
    others = np.delete(np.arange(n), k)
    for _ in range(_PATH_POINTS):
        left = (target - x[:, k]) * sign
        done |= alive & (left <= 1e-12)
        active = np.flatnonzero(alive & ~done)
        if not len(active) or deadline.expired():
            break
        _, jac = equations(x[active])
        rate = np.zeros((len(active), n))
        rate[:, k] = 1.0
        rate[:, others] = -(np.linalg.pinv(jac[:, :, others]) @ jac[:, :, k, None])[..., 0]
        speed = np.linalg.norm(rate, axis=1)
        dk = sign[active] * np.minimum(h[active] / speed, left[active])
        guess = x[active] + dk[:, None] * rate
        y, ok = _newton(equations, guess, held=k)
        ok &= np.linalg.norm(y - guess, axis=1) < 0.25 * h[active]
        x[active[ok]] = y[ok]
        h[active[ok]] = np.minimum(_STEP, 1.5 * h[active[ok]])
        h[active[~ok]] *= 0.5
        alive[active[~ok][h[active[~ok]] < _SMALLEST]] = False
    return [x[i].copy() if done[i] else None for i in range(len(x))]


def with_surface_circuits(mechanism: Mechanism, values, components, reals, modes,
                          mode_of: dict[int, int],
                          deadline: Deadline) -> tuple[tuple, list[str]]:  # fmt: skip
    """The modes with the real circuits of each exact 2-DOF mode counted (`surface_circuits`).

    Parameters
    ----------
    mechanism : Mechanism
    values : tuple of (str, sympy.Expr) or None
        The exact values of the components (``LoopIdeal.values``).
    components : sequence of Component
    reals : dict of int to RealSampling
        Real points of each component.
    modes : tuple of Mode
    mode_of : dict of int to int
        Component index -> mode id.
    deadline : Deadline

    Returns
    -------
    modes : tuple of Mode
    notes : list of str
    """
    surfaces = [c for c in components if c.dimension == 2 and c.exact
                and c.route != "numerical" and c.index in mode_of]  # fmt: skip
    if not surfaces or not bool(np.all(mechanism.dh.revolute)):
        return tuple(modes), []
    by_id = {m.id: m for m in modes}
    notes: list[str] = []
    for k, c in enumerate(surfaces):
        mode = by_id[mode_of[c.index]]
        samples = np.array([s.theta for s in mode.samples] + list(reals[c.index].points))
        share = deadline.share(1.0 / (len(surfaces) - k), at_most=MODE_SECONDS)
        found = surface_circuits(mechanism, values, c, samples, share)
        if found is None:
            notes.append(f"mode {mode.id}: real circuits not counted (the critical points of "
                         f"the joints tried were not found within {MODE_SECONDS:g} s, or are "
                         "not finitely many)")  # fmt: skip
            continue
        theta = np.array(found.configurations)
        residuals = loop_residual(mechanism, theta)
        listed = tuple(
            ModeCircuit(index=i + 1, configuration=tuple(float(x) for x in p),
                        residual=float(r), isolated=False, ranges={})
            for i, (p, r) in enumerate(zip(theta, residuals, strict=True))
        )  # fmt: skip
        by_id[mode.id] = replace(mode, circuits=found.count, circuits_proof="",
                                 circuits_reached=found.reached, circuit_list=listed,
                                 notes=(*mode.notes, found.how))  # fmt: skip
    return tuple(by_id[m.id] for m in modes), notes
