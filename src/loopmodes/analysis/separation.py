"""Real configurations grouped by the component they lie on, for the numerical route.

When no engine decomposes a loop, the numerical route must not call two modes one. On a
fibre where the input joints are held at rational values the configuration set is finite;
the eliminant of a random integer linear form L on it (msolve's elimination basis) has
irreducible factors over Q that are the Galois orbits of the fibre's points, and each real
point belongs to the factor with a real root at its value of L. The points of one
Q-irreducible component form one orbit on all fibres but a thin set (Hilbert's
irreducibility theorem), so points in different orbits lie on different components
(probabilistic: an unlucky fibre can split one component's orbit, never merge two). Several
fibres are taken along one curve (all inputs but the last held at the same values, the
last varied over stratified values) and linked by tracing that curve from every real
fibre point: a traced curve stays on one component, so the orbits it passes through
belong to one component. Each group of linked orbits is one mode of the numerical route.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from loopmodes.algebra.evaluate import joint_equations
from loopmodes.algebra.msolve import (
    MsolveError,
    MsolveSystem,
    elimination_basis,
    ring_system,
    solve_system,
)
from loopmodes.algebra.realpoints import circle_point, joint_of, joint_values, random_fixings
from loopmodes.algebra.terms import scaled_to_integers
from loopmodes.analysis.assembly import fibre_equations, polyline_distance
from loopmodes.kinematics.projection import project_to_loop
from loopmodes.kinematics.tracing import trace_branch
from loopmodes.limits import SHORTEST_WAIT, Deadline, TimeLimitExceeded
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import AT_PARAMETER, ON_LOOP_MOVE

FIBRES = 2
"""Fibres solved along the curve of the last input joint."""
PAIR_FIBRES = 4
"""Fibres added at most to decide whether two circuits lie on one component."""
_ON = 5e-3  # rad: a point this near a traced polyline lies on its curve (steps of 0.04 rad
# turning at most 12 degrees stray at most 0.002 from the curve)


@dataclass(frozen=True)
class Grouping:
    """Real fibre configurations grouped by component.

    Attributes
    ----------
    groups : tuple of numpy.ndarray
        One array (N_k, n) of configurations per group (probably one component each).
    fibres : int
        Fibres solved.
    orbits : int
        Galois orbits with real points, over all fibres.
    inputs : tuple of int
        0-based input joints (the last one varied between fibres).
    unplaced : int
        Configurations on no traced curve when the time ran out (in no group).
    uncompared : int
        Pairs of groups (of curves) neither joined nor kept apart by a fibre of their own,
        because the time or the `PAIR_FIBRES` ran out: each such pair may be one mode.
    """

    groups: tuple[np.ndarray, ...]
    fibres: int
    orbits: int
    inputs: tuple[int, ...]
    unplaced: int = 0
    uncompared: int = 0

    def describe(self) -> str:
        """How the groups were made, for notes."""
        text = (
            f"{len(self.groups)} group(s) of real configurations: {self.orbits} Galois "
            f"orbit(s) with real points on {self.fibres} fibre(s) (msolve, the eliminant of a "
            "random linear form factored over Q), joined where one traced curve or one "
            "orbit passes through both"
        )
        if self.unplaced:
            text += (
                f"; {self.unplaced} configuration(s) on no traced curve when the time ran "
                "out are in no group (a mode through them only would be missing)"
            )
        if self.uncompared:
            text += (
                f"; {self.uncompared} pair(s) of groups not compared by a fibre of their own "
                "(the time or the fibres ran out): the groups of such a pair may be one mode"
            )
        return text


def group_by_orbits(
    mechanism: Mechanism, ideal, independent, *, deadline: Deadline, seed: int = 0, extra=None
) -> Grouping | None:
    """Group real fibre configurations by the component they lie on (module docstring).

    For a configuration set of dimension 1 every real circuit met (by a fibre or through
    one of the ``extra`` configurations, e.g. of a numerical search) is traced, and two
    circuits are one component's when a traced curve or a Galois orbit joins them. Two
    circuits still apart get a fibre of their own (`PAIR_FIBRES` at most): a joint and a
    rational angle that both circuits reach; there, a common orbit joins them, and
    distinct orbits keep them apart (different components, up to an unlucky fibre).

    Parameters
    ----------
    mechanism : Mechanism
    ideal : LoopIdeal
    independent : sequence of str
        A largest independent set of loop variables (its size is the dimension).
    deadline : Deadline
    seed : int
    extra : numpy.ndarray, shape (M, n), optional
        Further configurations where the loop moves (used for dimension 1 only).

    Returns
    -------
    Grouping or None
        None if no fibre was solved.
    """
    kinds = mechanism.kinds
    joints = sorted({joint_of(v) for v in independent})
    held, varied = joints[:-1], joints[-1]
    rng = np.random.default_rng(seed)
    base = random_fixings(kinds, held, rng, mechanism.length_scale)
    found = _FibrePoints(mechanism, ideal, deadline, seed)
    for k in range(FIBRES):
        if deadline.expired():
            break
        values = {**base, **random_fixings(kinds, [varied], rng, mechanism.length_scale,
                                           [(k, FIBRES)])}  # fmt: skip
        found.add_fibre(values, k, joints)
    if not found.solved:
        return None
    curves = len(independent) == 1
    if curves and extra is not None:
        found.add_search(extra)
    equations = joint_equations(ideal.generators, ideal.ring, kinds)
    indices = [j - 1 for j in held]
    values = [_joint_value(base, j) for j in held]
    curve = fibre_equations(equations, indices, values) if held else equations
    links = _CircuitLinks(found, curve, mechanism, varied, deadline)
    links.trace_all()
    uncompared = _link_by_pair_fibres(links, found, deadline) if curves else 0
    groups, left = links.groups()
    return Grouping(
        groups=groups,
        fibres=found.solved,
        orbits=len({label for label in found.labels if label[0] != "search"}),
        inputs=tuple(j - 1 for j in joints),
        unplaced=left,
        uncompared=min(uncompared, len(groups) * (len(groups) - 1) // 2),
    )


class _FibrePoints:
    """Real configurations gathered fibre by fibre, each with its label: (fibre key,
    Galois orbit) for a fibre's points, ("search", k) for the k-th extra configuration.

    Attributes
    ----------
    points : list of numpy.ndarray, shape (n,)
    labels : list of tuple
        One per point.
    solved : int
        Fibres solved.
    """

    def __init__(self, mechanism: Mechanism, ideal, deadline: Deadline, seed: int) -> None:
        self.mechanism, self.ideal, self.deadline, self.seed = mechanism, ideal, deadline, seed
        self.points: list[np.ndarray] = []
        self.labels: list = []
        self.solved = 0

    def add_fibre(self, values: dict, key, fibre_joints) -> bool:
        """Solve the fibre where the loop variables take ``values`` (the joints
        ``fibre_joints`` held) and add its real points; False if it could not be solved."""
        try:
            found, orbits = _fibre(self.mechanism, self.ideal, values, fibre_joints,
                                   self.deadline, self.seed + self.solved)  # fmt: skip
        except (MsolveError, TimeLimitExceeded):
            return False
        self.solved += 1
        self.points.extend(found)
        self.labels.extend((key, j) for j in orbits)
        return True

    def add_search(self, extra) -> None:
        """Add further configurations (e.g. of a numerical search), each its own label."""
        self.points.extend(extra)
        self.labels.extend(("search", k) for k in range(len(extra)))


class _CircuitLinks:
    """Labels of `_FibrePoints` joined where one traced curve passes through their points
    (a union-find over the labels), with the curves traced so far.

    Attributes
    ----------
    branches : list of numpy.ndarray, shape (N_k, n)
        The traced curves.
    owner : list
        The label each branch was traced from.
    meeting : set of int
        Points on circuits of several groups (no evidence, in no group).
    placed : set of int
        Points on a traced curve.
    """

    def __init__(self, found: _FibrePoints, curve, mechanism: Mechanism, varied: int,
                 deadline: Deadline) -> None:  # fmt: skip
        self.found, self.curve, self.deadline = found, curve, deadline
        self.revolute = mechanism.dh.revolute
        self.input_joint = varied - 1
        self.bound = 100 * mechanism.length_scale
        self.parent: dict = {}
        self.branches: list[np.ndarray] = []
        self.owner: list = []
        self.meeting: set[int] = set()
        self.placed: set[int] = set()

    def root(self, x):
        """The representative of label ``x``'s class (with path halving)."""
        parent = self.parent
        parent.setdefault(x, x)
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    def _on(self, point, branch) -> bool:
        return polyline_distance(point[None], branch, self.revolute) < _ON

    def branches_of(self, root) -> list[np.ndarray]:
        """The traced curves of one class."""
        return [b for b, o in zip(self.branches, self.owner, strict=True) if self.root(o) == root]

    def trace_all(self) -> None:
        """Place every point: on a curve already traced (its label joins that curve's
        class), where curves of several classes meet (in `meeting`), or else trace a new
        curve from it, which joins the labels of every point it passes through."""
        points, labels, root = self.found.points, self.found.labels, self.root
        for k, p in enumerate(points):
            if self.deadline.expired():
                return
            lying = {root(o) for b, o in zip(self.branches, self.owner, strict=True)
                     if self._on(p, b)}  # fmt: skip
            if len(lying) > 1:  # where circuits meet: no evidence, and in no group
                self.meeting.add(k)
                continue
            if lying:
                self.parent[root(labels[k])] = lying.pop()
                self.placed.add(k)
                continue
            self._trace_from(k)

    def _trace_from(self, k: int) -> None:
        """Trace the curve through point ``k`` and join the labels of the points on it."""
        points, labels, root = self.found.points, self.found.labels, self.root
        branch = trace_branch(
            self.curve,
            points[k],
            revolute=self.revolute,
            deadline=self.deadline,
            input_joint=self.input_joint,
            bound=self.bound,
        )
        self.branches.append(branch.points)
        self.owner.append(labels[k])
        for j, q in enumerate(points):
            if j == k or self._on(q, branch.points):
                self.parent[root(labels[j])] = root(labels[k])
                self.placed.add(j)

    def groups(self) -> tuple[tuple[np.ndarray, ...], int]:
        """The points by class, one array (N_k, n) per class with a traced curve, and the
        number of points left out: a group needs a traced curve, so points left untraced
        when time ran out join the group of an orbit-mate on one, or none (never a group
        of their own); points in `meeting` are in none."""
        labels, root = self.found.labels, self.root
        evidence = {root(labels[k]) for k in self.placed}
        groups: dict = {}
        left = 0
        for k, (point, label) in enumerate(zip(self.found.points, labels, strict=True)):
            if k in self.meeting:
                continue
            if root(label) in evidence:
                groups.setdefault(root(label), []).append(point)
            else:
                left += 1
        return tuple(np.array(g) for g in groups.values()), left


def _link_by_pair_fibres(links: _CircuitLinks, found: _FibrePoints, deadline: Deadline) -> int:
    """Give two classes still apart a fibre of their own (`PAIR_FIBRES` at most): at a
    joint and an angle both reach (`_common_angle`); the curves traced from its points
    join the classes through a common orbit, else they stay apart. Returns the number of
    pairs of classes (with traced curves) left uncompared."""
    apart: set = set()

    def open_pairs(traced_only: bool) -> list:
        classes = {links.root(label) for label in found.labels}
        if traced_only:
            classes &= {links.root(owner) for owner in links.owner}
        ordered = sorted(classes, key=str)
        return [(a, b) for i, a in enumerate(ordered) for b in ordered[i + 1 :]
                if (a, b) not in apart]  # fmt: skip

    for _ in range(PAIR_FIBRES):
        pairs = open_pairs(False)
        if not pairs or deadline.expired():
            break
        pair = pairs[0]
        common = _common_angle(links.branches_of(pair[0]), links.branches_of(pair[1]),
                               links.revolute)  # fmt: skip
        if common is None:
            apart.add(pair)
            continue
        joint, angle = common
        c, s = circle_point(float(np.tan(angle / 2)), 64)
        if not found.add_fibre({f"c{joint + 1}": c, f"s{joint + 1}": s}, f"pair {len(apart)}",
                               [joint + 1]):  # fmt: skip
            apart.add(pair)
            continue
        links.trace_all()
        if links.root(pair[0]) != links.root(pair[1]):
            apart.add(pair)
    return len(open_pairs(True))


def _common_angle(first, second, revolute, near: float = 0.05, apart: float = 0.3):
    """A joint (0-based) and an angle that curves of both lists reach (their points within
    ``near`` rad of it) at configurations at least ``apart`` rad from each other (so that
    the fibre there does not pass where the curves meet), or None."""
    if not first or not second:
        return None
    a, b = np.concatenate(first), np.concatenate(second)
    for joint in np.flatnonzero(revolute):
        order = np.argsort(b[:, joint])
        y = b[order, joint]
        position = np.clip(np.searchsorted(y, a[:, joint]), 1, len(y) - 1)
        for k in np.argsort(np.abs(y[position] - a[:, joint])):
            nearest = order[position[k]]
            if abs(y[position[k]] - a[k, joint]) >= near:
                break
            gap = np.abs(np.angle(np.exp(1j * (a[k] - b[nearest]))))
            if gap[revolute].max() > apart:
                return int(joint), float(a[k, joint])
    return None


def _joint_value(fixed: dict, joint: int) -> float:
    """The value of a held joint from its fixed loop variables: the angle of (c, s) for a
    revolute joint, d itself for a prismatic one (`random_fixings`)."""
    if f"d{joint}" in fixed:
        return float(fixed[f"d{joint}"])
    return float(np.arctan2(float(fixed[f"s{joint}"]), float(fixed[f"c{joint}"])))


def _fibre(mechanism: Mechanism, ideal, fixed, joints, deadline: Deadline, seed: int = 0):
    """The real points of one fibre (verified, on the loop) and their orbit labels: the
    irreducible factor over Q, of the eliminant of a random linear form L, whose real
    root is L at the point."""
    import flint

    ring = ideal.ring
    system = ring_system(ideal.generators, ring, fixed=fixed)
    seconds = (
        max(SHORTEST_WAIT, deadline.remaining()) if np.isfinite(deadline.remaining()) else 600.0
    )
    answer = solve_system(system, timeout=seconds)
    if not answer.zero_dimensional or not answer.boxes:
        return np.zeros((0, mechanism.n_joints)), []
    rng = np.random.default_rng(seed)
    v = len(ring.variables)
    weights = [int(x) for x in rng.integers(1, 10, size=v)]
    names = (*system.variables, "L")
    form = {tuple([0] * len(system.variables) + [1]): Fraction(1)}
    for k, c in enumerate(weights):
        exponent = [0] * len(names)
        exponent[k] = 1
        form[tuple(exponent)] = Fraction(-c)
    polynomials = [{(*e, 0): c for e, c in p.items()} for p in system.polynomials]
    extended = MsolveSystem(names, (*polynomials, form))
    basis = elimination_basis(extended, len(system.variables), timeout=seconds)
    if len(basis) != 1:
        return np.zeros((0, mechanism.n_joints)), []
    terms = scaled_to_integers(basis[0])
    degree = max(e[0] for e in terms)
    eliminant = flint.fmpz_poly([int(terms.get((k,), 0)) for k in range(degree + 1)])
    factors = [f for f, _ in eliminant.factor()[1]]
    roots = [[float(r.real.mid()) for r, _ in f.complex_roots() if r.imag == 0] for f in factors]
    x = answer.midpoints()
    if not ring.is_rational:
        w = x[:, v]
        keep = np.abs(w - float(ring.parameter_value)) < AT_PARAMETER * max(
            1.0, abs(ring.parameter_value)
        )
        x = x[keep]
    values = x[:, :v] @ np.array(weights, dtype=float)
    labels = [
        int(np.argmin([min((abs(r - value) for r in rs), default=np.inf) for rs in roots]))
        for value in values
    ]
    theta = joint_values(mechanism.kinds, ring.variables, x[:, :v])
    mask = np.zeros(mechanism.n_joints, dtype=bool)
    mask[[j - 1 for j in joints]] = True
    projected = project_to_loop(mechanism, theta, fixed=mask)
    keep = projected.closed & (projected.moved < ON_LOOP_MOVE)
    kept = [label for label, k in zip(labels, keep, strict=True) if k]
    return np.array(projected.theta[keep]), kept
