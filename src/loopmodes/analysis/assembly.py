"""Mode assembly for any engine: from components and their real points to the result types.

For each component with real points of dimension k >= 1 (a motion mode):

- continuous runs: 1-DOF modes are traced as branches on the component's own equations
  (`loopmodes.kinematics.tracing`), 2-DOF modes as 1-DOF fibres with one input joint held
  at sample values; higher-DOF modes keep their samples;
- readable equations: locked joints (the tangent space of the component has no component
  along the joint, and the value is the same at every sample) and relations
  ``theta_i +- theta_j = constant`` (the same test on the pair), written with rational
  multiples of pi where they are one to 1e-9, kept while independent; where they do not
  cut the mode out, the component's own polynomials follow (``... = 0`` in c_i, s_i);
- ranges of every joint over the runs (`loopmodes.analysis.ranges`);
- samples spread along the mode (away from transitions), each checked by forward
  kinematics and by the local mobility test (`loopmodes.analysis.local`): its local DOF
  must be k; the mode is *singular* where the first-order DOF exceeds k.

0-DOF components with real points give isolated configurations; components without real
points are listed apart with the search that was made. Transitions are the real points
where two modes meet (`loopmodes.algebra.meetings`), merged where several pairs meet at
one configuration.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from loopmodes.algebra.evaluate import JointEquations, joint_equations
from loopmodes.algebra.realpoints import RealSampling, joint_of
from loopmodes.algebra.terms import polynomial_terms
from loopmodes.analysis.components import Component
from loopmodes.analysis.description import Description, angle_text, relation_text
from loopmodes.analysis.local import local_mobilities
from loopmodes.analysis.ranges import joint_ranges
from loopmodes.analysis.result import (
    ComplexComponent,
    IsolatedConfiguration,
    Mode,
    ModeCircuit,
    Sample,
    Transition,
    general_kind,
)
from loopmodes.kinematics.forward import loop_residual
from loopmodes.kinematics.joint_space import wrap_configuration
from loopmodes.kinematics.tracing import TracedBranch, splice_onto, trace_branch
from loopmodes.limits import Deadline
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import DIVISOR_FLOOR, SAME_ANGLE, SAME_CONFIGURATION, closure_limit

SAMPLES = 3
"""Sample configurations per mode (checked by the local test)."""
LOCAL_STARTS = 32
"""Random starts of the local test at each sample."""
AWAY = 0.15
"""Samples are at least this far (chordal distance) from transitions where possible."""
_CONSTANT = 1e-7  # spread of a joint value (or sum, difference) counted as constant
_TANGENT = 1e-6  # tangent component counted as zero

_RELATIVE_RANK = 1e-8
"""Singular values below this times the largest (or the largest entry) count as 0."""
_AT_MINUS_PI = 1e-12
"""Radians: a mean angle this close above -pi is written as pi."""


def features(mechanism: Mechanism, theta: np.ndarray) -> np.ndarray:
    """Chordal coordinates: cos and sin of angles, offsets over the length scale; the
    Euclidean distance between them is the distance on the configuration torus."""
    theta = np.atleast_2d(theta)
    revolute = mechanism.dh.revolute
    parts = [np.cos(theta[:, revolute]), np.sin(theta[:, revolute])]
    parts.append(theta[:, ~revolute] / mechanism.length_scale)
    return np.concatenate(parts, axis=-1)


def distances(mechanism: Mechanism, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Chordal distances between configurations a (p, n) and b (q, n), shape (p, q)."""
    fa, fb = features(mechanism, a), features(mechanism, b)
    square = (fa * fa).sum(-1)[:, None] + (fb * fb).sum(-1)[None, :] - 2 * fa @ fb.T
    return np.sqrt(np.maximum(square, 0.0))


def away_from(
    mechanism: Mechanism, points: np.ndarray, avoid: np.ndarray, count: int
) -> np.ndarray:
    """The points farther than `AWAY` (chordal) from every configuration of ``avoid``, if
    there are at least ``count`` of them; else all the points.

    Parameters
    ----------
    mechanism : Mechanism
    points : numpy.ndarray, shape (N, n)
    avoid : numpy.ndarray, shape (K, n)
        Configurations to keep away from (transitions, other modes); K may be 0.
    count : int

    Returns
    -------
    numpy.ndarray, shape (M, n)
    """
    if len(avoid):
        far = distances(mechanism, points, avoid).min(axis=1) > AWAY
        if far.sum() >= count:
            return points[far]
    return points


def farthest_points(
    mechanism: Mechanism, candidates: np.ndarray, first: int, count: int
) -> list[int]:
    """Farthest-point sampling: from ``candidates[first]``, each next the candidate
    farthest (chordal) from those picked, until ``count`` or until the rest coincide with
    the picked ones.

    Parameters
    ----------
    mechanism : Mechanism
    candidates : numpy.ndarray, shape (N, n)
        N >= 1 configurations.
    first : int
        Index of the first pick.
    count : int

    Returns
    -------
    list of int
        Indices into ``candidates``, in the order picked.
    """
    picked = [first]
    gap = distances(mechanism, candidates, candidates[first : first + 1])[:, 0]
    while len(picked) < min(count, len(candidates)):
        nxt = int(np.argmax(gap))
        if gap[nxt] <= 0:
            break
        picked.append(nxt)
        gap = np.minimum(gap, distances(mechanism, candidates, candidates[nxt : nxt + 1])[:, 0])
    return picked


def spread_samples(mechanism: Mechanism, points: np.ndarray, avoid: np.ndarray, count: int):
    """Up to ``count`` of the points, spread out (farthest-point sampling) and away from
    the configurations ``avoid`` (transitions) where possible."""
    if not len(points):
        return points
    points = points[:: len(points) // 400 + 1]
    candidates = away_from(mechanism, points, avoid, count)
    first = 0
    if len(avoid):
        first = int(np.argmax(distances(mechanism, candidates, avoid).min(axis=1)))
    return candidates[sorted(farthest_points(mechanism, candidates, first, count))]


def _tangent_spaces(equations: JointEquations, points: np.ndarray, dof: int) -> list[np.ndarray]:
    """Tangent bases (n, dof) at the points where the component is smooth (rank n - dof)."""
    if not len(points):
        return []
    _, jac = equations(points)
    n = points.shape[1]
    _, s, vt = np.linalg.svd(jac)
    out = []
    for k in range(len(points)):
        scale = max(float(s[k, 0]), DIVISOR_FLOOR)
        rank = int((s[k] > _RELATIVE_RANK * scale).sum())
        if rank == n - dof:
            out.append(vt[k, n - dof :].T)
    return out


def _circular_spread(values: np.ndarray) -> float:
    z = np.exp(1j * values)
    return float(np.max(np.abs(z - z.mean()))) if len(z) else 0.0


def _constant_to_first_order(vector: np.ndarray, tangents: list[np.ndarray]) -> bool:
    """Whether ``vector . theta`` does not change along the mode to first order: the
    vector (n,) is orthogonal to every tangent basis (n, dof)."""
    return all(np.linalg.norm(vector @ t) < _TANGENT for t in tangents)


def describe(
    component: Component, points: np.ndarray, mechanism: Mechanism, equations: JointEquations
) -> Description:
    """Readable equations, locked and free joints of a mode (see the module docstring).

    Parameters
    ----------
    points : numpy.ndarray, shape (N, n)
        Real configurations on the component (N >= 1).
    """
    dof = component.dimension
    names = mechanism.variable_names
    n = len(names)
    probe = spread_samples(mechanism, points, np.zeros((0, n)), 6)
    tangents = _tangent_spaces(equations, probe, dof)
    notes = []
    if not tangents:
        notes.append("no smooth sample: locked joints and relations read from samples only")
    locked, locked_exact, rows = _locked_joints(points, mechanism, tangents)
    equations_text = [f"{name} = {text}" for name, text in locked_exact.items()]
    free = tuple(name for name in names if name not in locked)
    codimension = n - dof
    equations_text += _relations(points, mechanism, locked, rows, codimension, tangents)
    rank = np.linalg.matrix_rank(np.array(rows)) if rows else 0
    if rank < codimension:
        polynomial = _cutting(component, equations, probe, dof, rows)
        equations_text += [f"{readable_polynomial(g, component.ring)} = 0" for g in polynomial]
        if len(polynomial) < len([g for g in component.generators if not _trivial(g, component)]):
            notes.append(
                "the polynomial equations shown cut the mode out near its samples (with the "
                "relations above); the whole prime is in its definition"
            )
        notes.append(_variables_note(component, mechanism))
    return Description(tuple(equations_text), locked, locked_exact, free, tuple(notes))


def _locked_joints(
    points: np.ndarray, mechanism: Mechanism, tangents: list[np.ndarray]
) -> tuple[dict[str, float], dict[str, str], list[np.ndarray]]:
    """The joints at one value on every point (within `_CONSTANT`) that are also constant
    to first order along the mode.

    Returns
    -------
    locked : dict of str to float
        Joint name -> its value (radians, in (-pi, pi]; length units).
    locked_exact : dict of str to str
        Joint name -> the value as written (rational multiples of pi where they are one).
    rows : list of numpy.ndarray, shape (n,)
        One unit row per locked joint (the normals of the equations found so far).
    """
    revolute = mechanism.dh.revolute
    n = len(mechanism.variable_names)
    locked, locked_exact, rows = {}, {}, []
    for j, name in enumerate(mechanism.variable_names):
        values = points[:, j]
        spread = _circular_spread(values) if revolute[j] else float(np.ptp(values))
        scale = 1.0 if revolute[j] else mechanism.length_scale
        if spread > _CONSTANT * scale or not _constant_to_first_order(np.eye(n)[j], tangents):
            continue
        if revolute[j]:
            value = float(np.angle(np.exp(1j * values).mean()))
            value = math.pi if value <= -math.pi + _AT_MINUS_PI else value
            text = angle_text(value)
        else:
            value = float(values.mean())
            text = f"{value:.12g}"
        locked[name], locked_exact[name] = value, text
        rows.append(np.eye(n)[j])
    return locked, locked_exact, rows


def _relations(points: np.ndarray, mechanism: Mechanism, locked, rows: list, codimension: int,
               tangents: list[np.ndarray]) -> list[str]:  # fmt: skip
    """Relations ``theta_b +- theta_a = constant`` between revolute joints not locked, each
    kept while independent of ``rows`` (extended in place by its normal), until the rows
    reach the codimension."""
    names = mechanism.variable_names
    revolute = mechanism.dh.revolute
    n = len(names)
    texts = []
    for a in range(n):
        for b in range(a + 1, n):
            if len(rows) and np.linalg.matrix_rank(np.array(rows)) >= codimension:
                break
            if names[a] in locked or names[b] in locked or not (revolute[a] and revolute[b]):
                continue
            for sign in (-1, 1):
                relation = _relation(points, a, b, sign, rows, tangents)
                if relation is None:
                    continue
                vector, constant = relation
                rows.append(vector)
                texts.append(relation_text(names[a], names[b], sign, constant))
    return texts


def _relation(points: np.ndarray, a: int, b: int, sign: int, rows: list,
              tangents: list[np.ndarray]) -> tuple[np.ndarray, float] | None:  # fmt: skip
    """The normal (n,) and the constant (radians, in (-pi, pi]) of ``theta_b + sign *
    theta_a = constant`` if it holds on every point, to first order along the mode, and
    is independent of ``rows``; else None."""
    n = points.shape[1]
    vector = np.eye(n)[b] + sign * np.eye(n)[a]
    combined = points[:, b] + sign * points[:, a]
    if _circular_spread(combined) > _CONSTANT or not _constant_to_first_order(vector, tangents):
        return None
    trial = np.array([*rows, vector])
    if np.linalg.matrix_rank(trial) <= len(rows):
        return None
    constant = float(np.angle(np.exp(1j * combined).mean()))
    constant = math.pi if constant <= -math.pi + SAME_ANGLE else constant
    return vector, constant


def _variables_note(component: Component, mechanism: Mechanism) -> str:
    """What the variables of the polynomial equations are, and over which field."""
    return (
        "equations in c_i = cos(theta_i), s_i = sin(theta_i)"
        + (", d_i" if not all(mechanism.dh.revolute) else "")
        + f" over {component.field}"
        + (
            " (w = " + str(component.ring.parameter_expr) + ")"
            if not component.ring.is_rational
            else ""
        )
    )


def _cutting(component, equations: JointEquations, probe, dof, rows) -> list[str]:
    """Generators (shortest first) whose gradients, with the relation rows, reach the
    codimension at a smooth sample: a readable subset that cuts the mode out locally."""
    generators = component.generators
    candidates = sorted(
        (k for k, g in enumerate(generators) if not _trivial(g, component)),
        key=lambda k: len(generators[k]),
    )
    # then the linear ones in two joints (usually what the relations say, but not always:
    # a trammel's d1 + 2*c3), the rank test below keeps only those that cut
    candidates += sorted(
        (
            k
            for k, g in enumerate(generators)
            if _trivial(g, component) and not _circle(g, component)
        ),
        key=lambda k: len(generators[k]),
    )
    n = probe.shape[1]
    _, jac = equations(probe)
    ranks = np.linalg.matrix_rank(jac, tol=_RELATIVE_RANK * max(1.0, float(np.abs(jac).max())))
    smooth = [k for k in range(len(probe)) if ranks[k] == n - dof]
    if not smooth:
        return [component.generators[k] for k in candidates]
    gradient = jac[smooth[0]]
    chosen, stack = [], [np.asarray(r) for r in rows]
    current = np.linalg.matrix_rank(np.array(stack)) if stack else 0
    for k in candidates:
        trial = [*stack, gradient[k] / max(float(np.linalg.norm(gradient[k])), DIVISOR_FLOOR)]
        r = np.linalg.matrix_rank(np.array(trial), tol=_RELATIVE_RANK)
        if r > current:
            chosen.append(component.generators[k])
            stack, current = trial, r
        if current >= n - dof:
            break
    return chosen


BIG = 10**6
"""Coefficients beyond this are shown rounded (relative to the largest), exact in JSON."""


def readable_polynomial(text: str, ring) -> str:
    """The polynomial as written, or with huge integer coefficients (from rational
    approximations of transcendental values) scaled by the largest and rounded to 6
    digits, marked with a leading "~"."""
    if ring.is_modular or not ring.is_rational:
        return _unit_coefficients(text)
    terms = polynomial_terms(text, ring.variables)
    largest = max(abs(c) for c in terms.values())
    if largest <= BIG:
        return _unit_coefficients(text)
    pieces = []
    for monomial in sorted(terms, key=lambda m: (-sum(m), tuple(-e for e in m))):
        value = float(terms[monomial] / largest)
        factors = [
            v if e == 1 else f"{v}^{e}" for v, e in zip(ring.variables, monomial, strict=True) if e
        ]
        body = "*".join([f"{abs(value):.6g}", *factors])
        pieces.append(("-" if value < 0 else "+") + body)
    joined = "".join(pieces)
    return "~" + (joined[1:] if joined.startswith("+") else joined)


def _unit_coefficients(text: str) -> str:
    """``-1*c1*c2+1*s1`` written ``-c1*c2+s1`` (the form msolve needs, read by people)."""
    return re.sub(r"(^|[+\-(])1\*(?=[A-Za-z(])", r"\1", text)


def _trivial(generator: str, component: Component) -> bool:
    """A circle equation, or a generator of degree 1 in the variables of at most two
    joints (what locked joints and relations usually already say)."""
    _, used, degree = _shape(generator, component)
    return _circle(generator, component) or (degree == 1 and len({joint_of(v) for v in used}) <= 2)


def _circle(generator: str, component: Component) -> bool:
    """A circle equation c_i^2 + s_i^2 - 1 (up to a factor)."""
    terms, used, degree = _shape(generator, component)
    joints = {joint_of(v) for v in used}
    return len(joints) == 1 and degree == 2 and len(terms) == 3 and all(v[0] in "cs" for v in used)


def _shape(generator: str, component: Component):
    """The generator's terms, the loop variables it uses and its total degree in them."""
    ring = component.ring
    names = list(ring.variables) + ([] if ring.is_rational else [ring.parameter])
    terms = polynomial_terms(generator, names)
    width = len(ring.variables)
    used = {ring.variables[k] for m in terms for k in range(width) if m[k]}
    return terms, used, max(sum(m[:width]) for m in terms)


def fibre_equations(equations: JointEquations, joint, value):
    """The component's equations with joints held at values (one extra equation each).

    Parameters
    ----------
    equations : JointEquations
    joint : int or sequence of int
        Held joints.
    value : float or sequence of float
        Their values.
    """
    joints = np.atleast_1d(np.asarray(joint, dtype=int))
    values = np.atleast_1d(np.asarray(value, dtype=float))

    def fibre(q):
        residual, jac = equations(q)
        extra = q[:, joints] - values
        rows = np.zeros((len(q), len(joints), q.shape[1]))
        rows[:, np.arange(len(joints)), joints] = 1.0
        return np.concatenate([residual, extra], axis=-1), np.concatenate([jac, rows], axis=-2)

    return fibre


def _held_joints(equations: JointEquations, point: np.ndarray, dof: int) -> list[int]:
    """dof joints in which the mode's tangent space at ``point`` is parametrised (pivoted
    QR of its basis): holding all of them but one leaves a curve through the point."""
    _, jac = equations(point[None, :])
    vt = np.linalg.svd(jac[0])[2]
    tangent = vt[-dof:]  # (dof, n): rows span the null space where the rank is n - dof
    _, _, pivots = scipy.linalg.qr(tangent, pivoting=True)
    return [int(j) for j in pivots[:dof]]


def mode_runs(
    component: Component,
    real: RealSampling,
    mechanism: Mechanism,
    equations: JointEquations,
    deadline: Deadline,
) -> tuple[tuple[TracedBranch, ...], list[np.ndarray], str]:
    """Continuous runs of a mode: traced branches (1 DOF), traced fibres (2 DOF).

    Returns
    -------
    branches : tuple of TracedBranch
        The mode's branches (1-DOF modes only).
    runs : list of numpy.ndarray
        Every run, for ranges (branches, fibres, and each sample alone).
    how : str
        How the runs were made, for notes.
    """
    revolute = mechanism.dh.revolute
    names = mechanism.variable_names
    dof = component.dimension
    inputs = [names.index(v) for v in real.inputs] if real.inputs else [0]
    bound = 100 * mechanism.length_scale
    singles = [p[None, :] for p in real.points]
    if dof == 1:
        branches: list[TracedBranch] = []
        left = []  # points neither on a traced branch nor traced from (time)
        for p in real.points:
            if deadline.expired():
                left.append(p[None, :])
                continue
            if splice_onto(branches, p, revolute, 0.1):  # its ranges reach the point
                continue
            branches.append(
                trace_branch(equations, p, revolute=revolute, deadline=deadline,
                             input_joint=inputs[0], bound=bound)
            )  # fmt: skip
        closed = sum(b.closed for b in branches)
        how = f"{len(branches)} branch(es) traced ({closed} closed circuit(s))"
        return tuple(branches), [b.points for b in branches] + left, how
    if dof == 2:
        fibres = []
        starts = spread_samples(mechanism, real.points, np.zeros((0, len(names))), 6)
        held_joints = inputs if len(inputs) > 1 else [inputs[0]]
        for k, p in enumerate(starts):
            if deadline.expired():
                break
            held = held_joints[k % len(held_joints)]
            fibre = fibre_equations(equations, held, float(p[held]))
            branch = trace_branch(fibre, p, revolute=revolute, deadline=deadline,
                                  input_joint=held, bound=bound, max_points=1500)  # fmt: skip
            fibres.append(branch.points)
        held_names = ", ".join(names[j] for j in held_joints)
        how = f"{len(fibres)} fibre(s) with {held_names} held in turn traced, and the samples"
        return (), fibres + singles, how
    # 3 DOF and more: curves through the samples with all but one of dof well-chosen
    # joints held, each joint left free in turn
    curves = []
    starts = spread_samples(mechanism, real.points, np.zeros((0, len(names))), 2 * dof)
    for k, p in enumerate(starts):
        if deadline.expired():
            break
        chosen = _held_joints(equations, p, dof)
        free = chosen[k % dof]
        held = [j for j in chosen if j != free]
        fibre = fibre_equations(equations, held, p[held])
        branch = trace_branch(fibre, p, revolute=revolute, deadline=deadline,
                              input_joint=free, bound=bound, max_points=1500)  # fmt: skip
        curves.append(branch.points)
    how = f"{len(curves)} curve(s) with {dof - 1} joints held traced, and the samples"
    return (), curves + singles, how


def merge_transitions(
    mechanism: Mechanism, meetings, mode_of: dict[int, int], certified=None
) -> tuple:
    """Transitions from meetings: one per distinct real configuration where modes meet
    in isolated points, with every mode that meets there; one per pair of modes that
    meet in a set of positive dimension (``dimension`` > 0, its real samples kept).

    Parameters
    ----------
    meetings : sequence of Meeting
    mode_of : dict of int to int
        Component index -> mode id (components with real points only).
    certified : set of int, optional
        Indices of the certified components (a transition is certified when both
        components are and their meeting was computed exactly); default all.
    """
    found: list[tuple[np.ndarray, set[int]]] = []
    exact: dict[tuple[int, ...], bool] = {}
    sets: list[tuple[tuple[int, ...], int, np.ndarray]] = []
    for m in meetings:
        if m.real is None or not m.real.count:
            continue
        if m.pair[0] not in mode_of or m.pair[1] not in mode_of:
            continue
        ids = {mode_of[m.pair[0]], mode_of[m.pair[1]]}
        proved = certified is None or (m.pair[0] in certified and m.pair[1] in certified)
        exact[tuple(sorted(ids))] = proved
        if m.dimension:
            sets.append((tuple(sorted(ids)), m.dimension, m.real.points))
            continue
        for theta in m.real.points:
            for point, modes in found:
                if distances(mechanism, point[None], theta[None])[0, 0] < SAME_CONFIGURATION:
                    modes |= ids
                    break
            else:
                found.append((theta, set(ids)))
    rows = [(tuple(sorted(modes)), 0, theta[None]) for theta, modes in found] + sets
    rows.sort(key=lambda item: (item[1], item[0], tuple(item[2][0])))

    def proved(modes) -> bool:
        return all(exact.get(pair, False) for pair in _pairs(modes))

    return tuple(
        Transition(
            id=k,
            modes=modes,
            theta=tuple(float(x) for x in wrap_configuration(mechanism, points[0])),
            residual=float(loop_residual(mechanism, points[0])),
            dimension=dimension,
            samples=tuple(
                tuple(float(x) for x in wrap_configuration(mechanism, p)) for p in points[1:]
            ),
            certified=proved(modes),
            certificate=_meeting_certificate(modes, dimension, proved(modes)),
        )
        for k, (modes, dimension, points) in enumerate(rows, start=1)
    )


def _pairs(modes) -> list[tuple[int, int]]:
    return [(a, b) for k, a in enumerate(modes) for b in modes[k + 1 :]]


def _meeting_certificate(modes, dimension: int, proved: bool) -> str:
    """How a transition was found (see `merge_transitions`)."""
    names = ", ".join(str(m) for m in modes)
    how = (
        f"a real solution of the equations of modes {names} together (msolve: "
        "zero-dimensional, certified isolation)"
        if dimension == 0
        else f"a sample of the {dimension}-dimensional set where modes {names} meet (their "
        "equations together, msolve)"
    )
    if proved:
        return how
    return f"not certified: {how}, but some of these modes are not certified"


def circuit_count(branches, revolute: np.ndarray, touch: float = 1e-3) -> int:
    """Real circuits of a 1-DOF mode: its traced branches, grouped where they touch (a
    branch that ends at a singular point lies within ``touch`` of another's polyline)."""
    if not branches:
        return 0
    group = list(range(len(branches)))

    def root(k: int) -> int:
        while group[k] != k:
            k = group[k]
        return k

    for a, first in enumerate(branches):
        ends = first.points[[0, -1]] if not first.closed else first.points[:0]
        for b, second in enumerate(branches):
            if a == b or not len(ends):
                continue
            if polyline_distance(ends, second.points, revolute) < touch:
                group[root(a)] = root(b)
    return len({root(k) for k in range(len(branches))})


def polyline_distance(points: np.ndarray, line: np.ndarray, revolute: np.ndarray) -> float:
    """Smallest distance from the points (P, n) to the segments of a polyline (N, n),
    angles compared modulo 2 pi."""
    start, step = line[:-1], np.diff(line, axis=0)
    best = np.inf
    for p in points:
        offset = p - start
        offset[:, revolute] = np.angle(np.exp(1j * offset[:, revolute]))
        length = np.maximum((step * step).sum(-1), DIVISOR_FLOOR)
        t = np.clip((offset * step).sum(-1) / length, 0.0, 1.0)
        gap = np.linalg.norm(offset - t[:, None] * step, axis=-1)
        best = min(best, float(gap.min()) if len(gap) else np.inf)
    return best


def build_modes(
    mechanism: Mechanism,
    components,
    reals: dict[int, RealSampling],
    transitions_at: np.ndarray,
    deadline: Deadline,
) -> tuple[tuple[Mode, ...], dict[int, int], list[str]]:
    """Modes of the components of dimension >= 1 with real points.

    Returns
    -------
    modes : tuple of Mode
    mode_of : dict of int to int
        Component index -> mode id.
    notes : list of str
    """
    mobile = [
        c
        for c in components
        if c.dimension >= 1
        and reals.get(c.index) is not None
        and reals[c.index].count
        and not reals[c.index].isolated
    ]
    mobile.sort(key=lambda c: (-c.dimension, c.index))
    mode_of = {c.index: k for k, c in enumerate(mobile, start=1)}
    prepared = []
    notes: list[str] = []
    for c in mobile:
        equations = joint_equations(c.generators, c.ring, mechanism.kinds)
        real = reals[c.index]
        branches, runs, how = mode_runs(c, real, mechanism, equations, deadline.share(0.5))
        dense = np.concatenate(runs)
        description = describe(c, dense, mechanism, equations)
        # samples are reported as closing the loop: only traced points that close it
        # within the stated tolerance (the component's equations, scaled by their
        # coefficients, can hold to rounding where the loop is off by far more)
        closing = dense[loop_residual(mechanism, dense) <= closure_limit(mechanism.length_scale)]
        picked = spread_samples(mechanism, closing if len(closing) else real.points,
                                transitions_at, SAMPLES)  # fmt: skip
        prepared.append((c, real, branches, runs, how, description, picked))
    flat = [p for item in prepared for p in item[-1]]
    checks = local_mobilities(mechanism, np.array(flat), starts=LOCAL_STARTS) if flat else []
    modes, position = [], 0
    for c, real, branches, runs, how, description, picked in prepared:
        local = checks[position : position + len(picked)]
        position += len(picked)
        samples = tuple(
            Sample(
                theta=tuple(float(x) for x in wrap_configuration(mechanism, theta)),
                residual=float(loop_residual(mechanism, theta)),
                first_order_dof=check.first_order_dof,
                local_dof=check.local_dof,
                classification=check.classification,
            )
            for theta, check in zip(picked, local, strict=True)
        )
        first = max((s.first_order_dof for s in samples), default=c.dimension)
        circuits = circuit_count(branches, mechanism.dh.revolute) if c.dimension == 1 else None
        circuit_list, circuits_proof, disagreement = (), "", []
        if c.circuits is not None:  # counted exactly: it replaces the traced count
            traced, circuits = circuits, c.circuits.count
            circuits_proof = c.circuits.curve.proof
            circuit_list = mode_circuits(c.circuits, runs, mechanism, description.locked)
            if traced != circuits:
                disagreement.append(f"tracing joined its branches into {traced} circuit(s); "
                                    f"the exact count ({circuits}) is reported")  # fmt: skip
        mode_notes = [*c.notes, *description.notes, f"real points: {real.search}; {how}",
                      *disagreement]  # fmt: skip
        if any(s.local_dof != c.dimension for s in samples):
            mode_notes.append(
                f"local test disagrees at some samples: local DOF "
                f"{[s.local_dof for s in samples]} for a {c.dimension}-DOF mode"
            )
        if first > c.dimension:
            mode_notes.append(
                f"first-order DOF {first} exceeds the DOF {c.dimension} all along the mode: "
                "singular everywhere (first-order analysis alone would overstate its mobility)"
            )
        modes.append(
            Mode(
                id=mode_of[c.index],
                dof=c.dimension,
                kind=general_kind(c.dimension),
                equations=description.equations,
                locked=description.locked,
                locked_exact=description.locked_exact,
                free=description.free,
                ranges=joint_ranges(
                    runs, mechanism.variable_names, mechanism.dh.revolute, description.locked
                ),
                samples=samples,
                singular=first > c.dimension,
                first_order_dof=first,
                component=c.index,
                definition=c.generators,
                notes=tuple(mode_notes),
                route=c.route,
                certified=c.certified,
                degree=c.degree,
                branches=branches,
                search=real.search,
                circuits=circuits,
                certificate=c.certificate,
                circuits_proof=circuits_proof,
                circuits_reached=real.every_circuit,
                circuit_list=circuit_list,
            )
        )
    return tuple(modes), mode_of, notes


def mode_circuits(exact, runs, mechanism, locked) -> tuple[ModeCircuit, ...]:
    """The exactly counted circuits of a mode, each with its configuration and the
    joint ranges of the traced points that lie on it (`ExactCircuits.locate`)."""
    where = [np.array([exact.locate(p) for p in run]) for run in runs]
    out = []
    for k, circuit in enumerate(exact.curve.circuits):
        mine = [run[at == k] for run, at in zip(runs, where, strict=True) if np.any(at == k)]
        ranges = (
            joint_ranges(mine, mechanism.variable_names, mechanism.dh.revolute, locked)
            if mine else {}
        )  # fmt: skip
        out.append(
            ModeCircuit(
                index=k + 1,
                configuration=exact.configurations[k],
                residual=exact.residuals[k],
                isolated=circuit.isolated,
                ranges=ranges,
            )
        )
    return tuple(out)


@dataclass(frozen=True)
class RigidPoints:
    """Rigid real configurations on a component with real motion elsewhere (or none).

    Attributes
    ----------
    component : int
        Index of the component they lie on.
    dimension : int
        Its complex dimension.
    points : numpy.ndarray, shape (N, n)
    how : str
        How they were found and placed, in words.
    """

    component: int
    dimension: int
    points: np.ndarray
    how: str


def isolated_configurations(mechanism: Mechanism, components, reals, extra=()) -> tuple:
    """Isolated configurations, each checked by the local test: the real points of 0-DOF
    components, the real points of components whose real part is only isolated points
    (`RealSampling.isolated`), and ``extra`` `RigidPoints` (isolated real points of
    components that move elsewhere)."""
    points, owners, dimensions, how, proofs = [], [], [], [], []
    for c in components:
        real = reals.get(c.index)
        if real is not None and (c.dimension == 0 or real.isolated):
            points += list(real.points)
            owners += [c.index] * real.count
            dimensions += [c.dimension] * real.count
            how += [_placed(c.dimension, real.search)] * real.count
            proofs += [_isolated_certificate(c, real.complete)] * real.count
    for rigid in extra:
        points += list(rigid.points)
        owners += [rigid.component] * len(rigid.points)
        dimensions += [rigid.dimension] * len(rigid.points)
        how += [_placed(rigid.dimension, rigid.how)] * len(rigid.points)
        proofs += [(False, "not certified: found by a numerical search (verified by forward "
                    "kinematics, rigid by the local test); other such points may exist")] * len(
            rigid.points
        )  # fmt: skip
    if not points:
        return ()
    checks = local_mobilities(mechanism, np.array(points), starts=LOCAL_STARTS)
    return tuple(
        IsolatedConfiguration(
            id=k,
            theta=tuple(float(x) for x in wrap_configuration(mechanism, theta)),
            residual=float(loop_residual(mechanism, theta)),
            first_order_dof=check.first_order_dof,
            local_dof=check.local_dof,
            classification=check.classification,
            component=owner,
            dimension=dimension,
            note=text,
            certified=proof[0],
            certificate=proof[1],
        )
        for k, (theta, owner, dimension, text, proof, check) in enumerate(
            zip(points, owners, dimensions, how, proofs, checks, strict=True), 1
        )
    )


def _isolated_certificate(component: Component, complete: bool) -> tuple[bool, str]:
    """Whether the real points of a component listed as isolated are proved, and how."""
    if component.dimension == 0 and component.certified and complete:
        return True, (
            f"a real point of a certified zero-dimensional component ({component.certificate}); "
            "all its real points listed (msolve, certified isolation)"
        )
    if component.dimension == 0:
        text = component.certificate or component.label
        return False, text if text.startswith("not certified") else f"not certified: {text}"
    return False, (
        f"an isolated real point of component {component.index} (of dimension "
        f"{component.dimension}; the component itself "
        f"{'proved' if component.certified else 'not proved'}),"
        " found by a numerical search, verified by forward kinematics, rigid by the local "
        "test; that there are no others is not proved"
    )


def _placed(dimension: int | None, search: str) -> str:
    """What an isolated configuration is, and how it was found."""
    if dimension == 0:
        what = "a rigid assembly: a point of a zero-dimensional component"
    elif dimension is None:
        what = "a rigid configuration on a component of positive dimension (which one unknown)"
    else:
        what = (
            f"an isolated real point of a {dimension}-dimensional complex component: no real "
            f"motion through it (not a {dimension}-DOF mode here)"
        )
    return f"{what}; {search}"


def without_real_points(components, reals) -> tuple[ComplexComponent, ...]:
    """Components with no real point found, with the reason."""
    out = []
    for c in components:
        real = reals.get(c.index)
        if real is not None and real.count:
            continue
        if not c.exact:
            reason = f"known modulo p only ({c.label}): its real points were not computed"
        elif real is None:
            reason = "its real points were not searched (time limit)"
        elif real.complete:
            reason = f"no real points (certified: {real.search})"
        else:
            reason = f"no real point found: {real.search} (a search, not a proof that none exists)"
        shown = tuple(g for g in c.generators if not _trivial(g, c)) if c.exact else c.generators
        out.append(ComplexComponent(c.index, c.dimension, general_kind(c.dimension),
                                    shown or c.generators, reason))  # fmt: skip
    return tuple(out)


def unproved_claims(components, reals, meetings, isolated) -> tuple[str, ...]:
    """What a certified answer still rests on without proof: components without real
    points found by a search (not a proof that they have none), meetings not decided in
    time, and isolated real points found by a numerical search."""
    out = []
    for c in components:
        real = reals.get(c.index)
        if c.exact and c.dimension > 0 and real is not None and not real.count:
            out.append(
                f"component {c.index} (dimension {c.dimension}) has no real point on "
                f"{real.slices} exact slice(s) and none in a numerical search; that it has "
                "none is not proved"
            )
    for m in meetings:
        if m.dimension is None:
            out.append(f"whether components {m.pair[0]} and {m.pair[1]} meet was not decided")
    numerical = [c.id for c in isolated if not c.certified and c.dimension]
    if numerical:
        out.append(
            f"isolated configurations {numerical} (isolated real points of components that "
            "move elsewhere over C) were found by a numerical search; others may exist"
        )
    return tuple(out)


def meeting_notes(meetings) -> list[str]:
    """One line per pair of components whose meeting is not a finite real point set."""
    out = []
    for m in meetings:
        if m.dimension is None:
            out.append(f"components {m.pair[0]} and {m.pair[1]}: meeting not decided (time)")
        elif m.dimension > 0:
            out.append(
                f"components {m.pair[0]} and {m.pair[1]} meet in a set of dimension "
                f"{m.dimension}; {m.real.count if m.real else 0} sample(s) of it listed"
            )
    return out
