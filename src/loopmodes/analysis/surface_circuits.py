"""Real circuits of a 2-DOF mode (its connected pieces), from the fibres of one joint.

Between consecutive critical values of a joint k on the mode's component M, its fibres
all look the same (`loopmodes.analysis.surface_fibres`), so every connected piece of the
real points M_R contains a critical point or meets every fibre, and the pieces are the
connected parts of a graph:

- nodes: the real critical points of k (exact), and the circuits of the fibre at the
  middle level of each arc between critical values (traced by continuation on M's own
  equations, joint k held);
- edges: paths on M traced by continuation with joint k moving monotonically: from
  points round each critical point (in every direction of M's tangent space there) to
  the middle levels on either side, and from a point of each circuit across the
  critical value to the next middle level in both directions.

The starts are the critical points and the exact points of one fibre (which meet every
compact circuit of it: pieces without a critical point).

What this proves: the critical values and the starts are exact (msolve); the fibre
circuits and the paths that join them are traced, so the count is numerical. A path
that fails only leaves two nodes apart, so a failed join can overcount, a path that
jumps sheets could undercount; neither is seen on the loops checked.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from loopmodes.analysis.assembly import fibre_equations, polyline_distance
from loopmodes.analysis.local import local_mobility
from loopmodes.analysis.surface_fibres import (
    SAME_LEVEL,
    critical_levels,
    fibre_points,
    held_at,
    middle_levels,
)
from loopmodes.kinematics.joint_space import wrap_configuration
from loopmodes.kinematics.tracing import trace_branch
from loopmodes.limits import ProcessorAllowance
from loopmodes.model.mechanism import Mechanism

ROUND = 0.05
"""Distance (rad) from a critical point of the points round it that start paths."""
DIRECTIONS = 12
"""Directions round a critical point (in its tangent plane; twice as many, at random, in
the wider kernel at a singular point) that start paths, besides the four principal ones."""
ON_CIRCUIT = 5e-3
"""A path's end this close (rad) to a traced circuit's polyline lies on that circuit."""
SAMPLE_STARTS = 8
"""Real points of the mode that start circuits too when one fibre's points were not all
found exactly."""
_STEP = 0.1  # largest step of a path, joint units
_SMALLEST = 1e-5  # smallest step before a path is given up
_SOLVED = 1e-11  # relative residual of the component's equations on a path
_PATH_POINTS = 800  # steps of one path at most


@dataclass(frozen=True)
class SurfaceCircuits:
    """The real circuits of a 2-DOF mode, counted from the fibres of one joint.

    Attributes
    ----------
    count : int
        Connected pieces of the mode's real points found that move (circuits).
    configurations : tuple of tuple of float
        One configuration on each piece (radians), isolated real points included.
    isolated : tuple of bool
        For each configuration: an isolated real point of the mode (a critical point
        that the local test finds rigid and no path reached).
    reached : bool
        True when the starts meet every piece (the critical points and one fibre's
        points were found exactly); the joins are traced either way.
    how : str
        How the count was made, for notes.
    """

    count: int
    configurations: tuple[tuple[float, ...], ...]
    isolated: tuple[bool, ...]
    reached: bool
    how: str


def surface_circuits(
    mechanism: Mechanism,
    values,
    component,
    equations,
    k: int,
    j: int,
    critical: np.ndarray,
    samples,
    budget: ProcessorAllowance,
) -> SurfaceCircuits | None:
    """The real circuits of an exact 2-DOF component with real points, from the fibres of
    joint k (module docstring).

    Parameters
    ----------
    mechanism : Mechanism
        Every joint revolute.
    values : tuple of (str, sympy.Expr) or None
        The exact values of the component (``LoopIdeal.values``).
    component : Component
        Exact, of dimension 2.
    equations : JointEquations
        Its equations.
    k, j : int
        0-based: the joint whose fibres are traced, and a joint that moves along them
        (`loopmodes.analysis.surface_fibres.moving_joints`).
    critical : numpy.ndarray, shape (N, n)
        The real critical points of joint k on the component (exact).
    samples : numpy.ndarray, shape (S, n)
        Real points of the mode (radians), starts for pieces the exact starts miss.
    budget : ProcessorAllowance
        The stage's processor time (and wall-clock deadline).

    Returns
    -------
    SurfaceCircuits or None
        None when the time ran out, or a critical point that moves (local test) was
        joined to no fibre circuit (the paths from it failed: a singular point).
    """
    levels = critical_levels(critical[:, k])
    middles, widths = middle_levels(levels)
    widest = int(np.argmax(widths))
    low = levels[widest] if len(levels) else middles[widest] - np.pi
    held = held_at(k, middles[widest], low, low + widths[widest])
    fibre_starts, reached = (
        fibre_points(mechanism, values, component, k, j, held, budget) if held else ([], False)
    )
    graph = _Graph(mechanism, equations, k, middles, budget)
    graph.add_critical(critical)
    graph.add_start(fibre_starts if reached else [*fibre_starts, *samples[:SAMPLE_STARTS]])
    graph.close()
    if budget.expired():  # a path or a fibre cut short: pieces may not have been joined
        return None
    pieces = graph.pieces()
    alone = [p for p, has_circuit in pieces if not has_circuit]
    if any(local_mobility(mechanism, p).local_dof > 0 for p in alone):
        return None  # a critical point that moves but joined no fibre circuit: not decided
    configurations = tuple(tuple(float(x) for x in wrap_configuration(mechanism, p))
                           for p, _ in pieces)  # fmt: skip
    isolated = tuple(not has_circuit for _, has_circuit in pieces)
    name = mechanism.variable_names[k]
    how = (
        f"real circuits from the fibres of {name}: {len(critical)} real critical point(s) "
        f"(exact, msolve), {len(graph.circuits)} fibre circuit(s) traced at "
        f"{len(middles)} level(s) between them and joined by {graph.joins} traced path(s)"
    )
    if not reached:
        how += "; one fibre's points were not found exactly, so a piece may be missed"
    return SurfaceCircuits(len(pieces) - len(alone), configurations, isolated, reached, how)


class _Graph:
    """Critical points and fibre circuits, joined by traced paths (union-find)."""

    def __init__(self, mechanism, equations, k, levels, budget):
        self.mechanism = mechanism
        self.equations = equations
        self.k = k
        self.levels = levels
        self.budget = budget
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
        branch = trace_branch(fibre, point, revolute=self.revolute, deadline=self.budget,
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
        return _paths(self.equations, np.array(points), self.k, now + gap, self.budget)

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
        while self.waiting and not self.budget.expired():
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

    def pieces(self) -> list[tuple[np.ndarray, bool]]:
        """One configuration per connected part (a circuit's point where it has one), and
        whether the part has a circuit (else it is one critical point alone)."""
        circuit_nodes = {node for node, _, _ in self.circuits}
        out: dict[int, tuple[np.ndarray, bool]] = {}
        for node in range(len(self.parent)):
            root = self._root(node)
            if node in circuit_nodes or root not in out:
                if root not in out or not out[root][1]:
                    out[root] = (self.where[node], node in circuit_nodes)
        return list(out.values())


def _round(equations, p: np.ndarray, k: int) -> list[np.ndarray]:
    """Points of the component at distance about `ROUND` from p in every direction of its
    tangent space there (wider at a singular point), off the level of p. In a tangent
    plane, the principal directions of joint k's Hessian are added (fitted to its values
    at the points): at a saddle they point into the middle of its four sectors."""
    _, jac = equations(p[None])
    _, sigma, vt = np.linalg.svd(jac[0])
    rank = int(np.sum(sigma > 1e-8 * max(float(sigma[0]), 1.0)))
    kernel = vt[rank:]
    if len(kernel) < 2:
        return []
    if len(kernel) == 2:
        angles = np.linspace(0, 2 * np.pi, DIRECTIONS, endpoint=False)
        plane = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    else:
        plane = np.random.default_rng(len(kernel)).standard_normal((2 * DIRECTIONS, len(kernel)))
        plane /= np.linalg.norm(plane, axis=1, keepdims=True)
    q, ok = _newton(equations, p + ROUND * (plane @ kernel))
    if len(kernel) == 2 and ok.sum() >= 3:
        x, y = ((q[ok] - p) @ kernel.T).T
        fit = np.linalg.lstsq(np.stack([x * x, 2 * x * y, y * y], axis=1), q[ok, k] - p[k],
                              rcond=None)[0]  # fmt: skip
        axes = np.linalg.eigh(np.array([[fit[0], fit[1]], [fit[1], fit[2]]]))[1].T
        extra, good = _newton(equations, p + ROUND * (np.concatenate([axes, -axes]) @ kernel))
        q, ok = np.concatenate([q, extra]), np.concatenate([ok, good])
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


def _paths(
    equations, x: np.ndarray, k: int, target: np.ndarray, budget: ProcessorAllowance
) -> list:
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
        if not len(active) or budget.expired():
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
