"""theta_2 as a function of theta_1: continuous branches over the whole circle.

The input circle is sampled on a grid (the vanishing angles are grid nodes), every node
is solved (`solver`), and configurations of consecutive nodes are linked by
an optimal assignment on the predicted configuration. Where the number of real
configurations changes between two nodes, the change is located by bisection (to about
1e-13 rad) and two nodes are inserted on either side, so that the roots that meet and
leave the real domain end exactly there. A branch is a piece along which theta_1 only
increases; its ends are:

- ``fold``: two real roots meet and leave (or enter) the real domain; the two branches
  that end there continue each other;
- ``junction``: the end lies on another branch that goes on (roots merge with a root
  that stays real: where modes may meet);
- ``vanishing``: every QME coefficient vanishes at this theta_1 (theta_2 free); the end is
  the limit of the branch, from the QME reduced by the vanishing factor.

A branch that goes round the whole circle without ends is closed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from loopmodes.families.rrrrs.chunk_solve import solve_chunk
from loopmodes.families.rrrrs.qme import chain_values, reduced_forms, trig_coefficients
from loopmodes.families.rrrrs.solutions import Solutions
from loopmodes.families.rrrrs.solver import complete, prepare
from loopmodes.families.rrrrs.vanishing import (
    VanishingSet,
    find_vanishing,
    limit_quartics,
    wrap_angle,
)
from loopmodes.kinematics.forward import loop_residual
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import CLOSURE_TOLERANCE, DIVISOR_FLOOR, NEGLIGIBLE_COEFFICIENT, SAME_ANGLE

GRID = 1440
_LINK = 0.6  # rad: largest jump of a predicted configuration accepted as continuation
_SAME = 1e-3  # rad: configurations this close are the same point of the curve
_OFFSET = (3 - np.sqrt(5)) / 2  # golden-section fraction of a grid step
_NEAR = 2e-2  # rad: an end this close to another branch, and approaching it, lies on it

_BISECTED = 1e-13
"""Radians: a count change is bisected down to an interval this wide."""
_NEARLY_REAL = 1e-6
"""Imaginary part (relative to 1 + |root|) up to which a root in T counts as real."""
_CLUSTER = 1e-5
"""Relative gap below which real roots in T form one cluster (a multiple root)."""
_FAR = 0.008
"""Radians of theta_1 from the end from which a point shows a branch's direction."""
_JOIN = 1e-6
"""Radians of theta_1 within which one branch starts where another stops."""
_OVERLAP = 1e-12
"""Radians of theta_1 by which a branch may start behind where another stops."""
_MAX_NEWTON_STEP = 1e-4
"""Radians: a Newton step larger than this does not converge."""
_THROUGH = 1e-7
"""Radians: how far past the point the other branch must go on both sides."""
_AT_NODE = 1e-12
"""Radians of theta_1 within which a node of another branch is at the end."""


@dataclass(frozen=True)
class BranchEnd:
    """Where a branch starts or stops.

    Attributes
    ----------
    theta : numpy.ndarray, shape (4,)
        The configuration at the end (radians, theta_1 in (-pi, pi]).
    kind : str
        ``"fold"``, ``"junction"`` or ``"vanishing"`` (see module docstring).
    residual : float
        Loop residual of ``theta`` (length units).
    theta3_free : bool
        theta_3 is arbitrary at this point (the sub-chain beyond joint 2 is folded onto
        S); ``theta[2]`` is then the limit along the branch, as far as the grid shows it.
    """

    theta: np.ndarray
    kind: str
    residual: float
    theta3_free: bool = False

    @property
    def theta1(self) -> float:
        """Input angle of the end, radians."""
        return float(self.theta[0])


@dataclass(frozen=True)
class Branch:
    """A piece of the configuration curve along which theta_1 increases.

    Attributes
    ----------
    theta : numpy.ndarray, shape (M, 4)
        Configurations in order; column 0 is theta_1 unwrapped (increasing; it may pass
        pi), columns 1-3 are in (-pi, pi].
    start, stop : BranchEnd or None
        None for a closed branch (it goes round the circle).
    """

    theta: np.ndarray
    start: BranchEnd | None
    stop: BranchEnd | None

    @property
    def closed(self) -> bool:
        """True if the branch goes round the whole theta_1 circle without ends."""
        return self.start is None and self.stop is None


@dataclass(frozen=True)
class BranchSet:
    """All branches of an RRRRS loop.

    Attributes
    ----------
    branches : tuple of Branch
    vanishing : VanishingSet
    grid : int
        Number of grid nodes on the theta_1 circle.
    tolerance : float
        Closure tolerance relative to ``length_scale`` (every stored configuration meets it).
    length_scale : float
    """

    branches: tuple[Branch, ...]
    vanishing: VanishingSet
    grid: int
    tolerance: float
    length_scale: float

    def ends(self) -> list[BranchEnd]:
        """Distinct branch ends (a fold shared by two branches is listed once)."""
        out: list[BranchEnd] = []
        for branch in self.branches:
            for end in (branch.start, branch.stop):
                if end is not None and not any(_same_end(end, e) for e in out):
                    out.append(end)
        return sorted(out, key=lambda e: (e.theta1, e.theta[1]))


def trace_branches(
    mechanism: Mechanism,
    *,
    grid: int = GRID,
    vanishing: VanishingSet | None = None,
) -> BranchSet:
    """Trace theta_2(theta_1) over the whole circle as continuous branches.

    Parameters
    ----------
    mechanism : Mechanism
        An RRRRS loop.
    grid : int, optional
        Number of equispaced grid nodes on the theta_1 circle.
    vanishing : VanishingSet, optional
        Precomputed vanishing angles.

    Returns
    -------
    BranchSet
    """
    vanishing = vanishing if vanishing is not None else find_vanishing(mechanism)
    setup = prepare(mechanism, CLOSURE_TOLERANCE, vanishing)
    # The grid is offset by an irrational fraction of a step so that its nodes miss the
    # special angles of symmetric architectures (where branches cross, roots coincide and
    # are listed once); the vanishing angles are added as nodes of their own.
    step = 2 * np.pi / grid
    regular = -np.pi + step * (np.arange(grid) + _OFFSET)
    nodes = _refine_steep(setup, np.union1d(regular, vanishing.theta1))
    sol = solve_chunk(setup, nodes)
    nodes, configs, folded, free, inserted = _insert_event_nodes(setup, nodes, sol)
    limits = _vanishing_limits(mechanism, vanishing)
    chains = _attach_to_events(_link(nodes, configs, free, folded), nodes, configs, inserted)
    pieces = [
        _piece(c, closed, nodes, configs, free, folded, limits, mechanism) for c, closed in chains
    ]
    pieces = _join_crossings([p for p in pieces if len(p.theta) > 1 or p.closed])
    return BranchSet(
        branches=tuple(_finalize(pieces, mechanism)),
        vanishing=vanishing,
        grid=grid,
        tolerance=setup.tolerance,
        length_scale=setup.length_scale,
    )


# ----- events between grid nodes --------------------------------------------------------
def _refine_steep(setup, nodes: np.ndarray, rounds: int = 4, parts: int = 8) -> np.ndarray:
    """Subdivide grid steps across which a configuration moves more than half the link
    limit (steep branches), so that consecutive nodes can be linked reliably."""
    for _ in range(rounds):
        sol = solve_chunk(setup, nodes)
        nxt = np.roll(np.arange(len(nodes)), -1)
        steep = []
        for k in range(len(nodes)):
            a, b = sol.configurations(k), sol.configurations(nxt[k])
            if len(a) != len(b) or not len(a) or sol.theta2_free[k] or sol.theta2_free[nxt[k]]:
                continue
            cost = np.abs(_angle_diff(a[:, None, 1:], b[None, :, 1:])).max(axis=-1)
            rows, cols = linear_sum_assignment(cost)
            if cost[rows, cols].max() > 0.5 * _LINK:
                steep.append(k)
        if not steep:
            break
        width = np.mod(nodes[nxt[steep]] - nodes[steep], 2 * np.pi)
        fractions = np.arange(1, parts) / parts
        extra = wrap_angle(nodes[steep][:, None] + width[:, None] * fractions[None, :])
        nodes = np.union1d(nodes, extra.ravel())
    return nodes


def _insert_event_nodes(setup, nodes: np.ndarray, sol: Solutions):
    """Bisect every interval where the count changes; add nodes just either side.

    Repeated until every count change lies between two nodes less than 1e-12 rad
    apart, so that several events in one grid step are each bracketed.

    Returns
    -------
    nodes, configs, folded, free, inserted
        Sorted node angles; per node the configurations (k, 4), their theta3-free flags
        and whether theta2 is free there; and which nodes were inserted at events.
    """
    configs = [sol.configurations(k) for k in range(len(nodes))]
    folded = [sol.theta3_free[k, : sol.count[k]] for k in range(len(nodes))]
    free = sol.theta2_free.copy()
    count = sol.count.copy()
    inserted = np.zeros(len(nodes), dtype=bool)
    for _ in range(6):
        nxt = np.roll(np.arange(len(nodes)), -1)
        width = np.mod(nodes[nxt] - nodes, 2 * np.pi)
        changes = np.flatnonzero((count != count[nxt]) & ~free & ~free[nxt] & (width > SAME_ANGLE))
        if not len(changes):
            break
        lo = nodes[changes].copy()
        hi = lo + width[changes]
        left_count = count[changes]
        for _ in range(60):
            if np.all(hi - lo <= _BISECTED):
                break
            mid = 0.5 * (lo + hi)
            same = solve_chunk(setup, wrap_angle(mid)).count == left_count
            lo = np.where(same, mid, lo)
            hi = np.where(same, hi, mid)
        extra = wrap_angle(np.concatenate([lo, hi]))
        extra_sol = solve_chunk(setup, extra)
        configs += [extra_sol.configurations(k) for k in range(len(extra))]
        folded += [extra_sol.theta3_free[k, : extra_sol.count[k]] for k in range(len(extra))]
        free = np.concatenate([free, extra_sol.theta2_free])
        count = np.concatenate([count, extra_sol.count])
        inserted = np.concatenate([inserted, np.ones(len(extra), dtype=bool)])
        nodes = np.concatenate([nodes, extra])
        order = np.argsort(nodes, kind="stable")
        nodes, free, count, inserted = nodes[order], free[order], count[order], inserted[order]
        configs = [configs[k] for k in order]
        folded = [folded[k] for k in order]
    return nodes, configs, folded, free, inserted


# ----- linking ------------------------------------------------------------------------
@dataclass
class _Piece:
    """A branch under construction: configurations and how each end was reached."""

    theta: np.ndarray  # (M, 4), theta_1 unwrapped
    start_kind: str | None  # "vanishing" or None (to be typed)
    stop_kind: str | None
    closed: bool = False


def _link(nodes: np.ndarray, configs: list[np.ndarray], free: np.ndarray, folded) -> list:
    """Chains of (node index, config index) linked across consecutive nodes (cyclic).

    theta_3 is ignored in the cost where it is arbitrary (``folded``: the sub-chain beyond
    joint 2 is folded onto S).
    """
    n = len(nodes)
    typical = 2 * np.pi / max(n, 1)
    successor: dict[tuple[int, int], tuple[int, int]] = {}
    predecessor: dict[tuple[int, int], tuple[int, int]] = {}
    for k in range(n):
        j = (k + 1) % n
        a, b = configs[k], configs[j]
        if free[k] or free[j] or not len(a) or not len(b):
            continue
        gap_now = _gap(nodes[k], nodes[j])
        regular = gap_now >= 0.5 * typical
        predicted = a.copy()
        if regular:
            predicted = _predicted(k, gap_now, nodes, configs, predecessor, folded, typical)
        diff = np.abs(_angle_diff(predicted[:, None, 1:], b[None, :, 1:]))
        ignore3 = folded[k][:, None] | folded[j][None, :]
        diff[..., 1] = np.where(ignore3, 0.0, diff[..., 1])
        cost = diff.max(axis=-1)
        rows, cols = linear_sum_assignment(cost)
        limit = _LINK if regular else 2 * _LINK  # into an event node: sqrt-fast motion
        for r, c in zip(rows, cols, strict=True):
            if cost[r, c] <= limit:
                successor[(k, r)] = (j, c)
                predecessor[(j, c)] = (k, r)
    return _chains(n, configs, successor, predecessor)


def _predicted(k: int, gap_now: float, nodes, configs, predecessor, folded, typical: float):
    """The configurations at node k moved on by their slope from their predecessors, to
    the next node (a gap ``gap_now`` away); those without a reliable slope (no
    predecessor, or one across an event node) stay where they are."""
    a = configs[k]
    predicted = a.copy()
    for i in range(len(a)):
        prev = predecessor.get((k, i))
        if prev is None:
            continue
        gap_before = _gap(nodes[prev[0]], nodes[k])
        if gap_before < 0.5 * typical:
            continue  # just after an event node: no reliable slope
        step = _angle_diff(a[i], configs[prev[0]][prev[1]])
        if folded[k][i] or folded[prev[0]][prev[1]]:
            step[2] = 0.0  # theta_3 is arbitrary at one of the two points
        predicted[i] = a[i] + step * min(gap_now / gap_before, 2.0)
    return predicted


def _chains(n: int, configs: list[np.ndarray], successor: dict, predecessor: dict) -> list:
    """The linked chains over the first n nodes, each with whether it is closed: first
    those from every configuration without a predecessor, then the closed loops left."""
    chains = []
    seen: set[tuple[int, int]] = set()
    for k in range(n):
        for i in range(len(configs[k])):
            if (k, i) not in predecessor:
                chains.append((_follow((k, i), successor, seen), False))
    for k in range(n):  # what is left are closed loops
        for i in range(len(configs[k])):
            if (k, i) not in seen:
                chains.append((_follow((k, i), successor, seen), True))
    return chains


def _attach_to_events(chains, nodes, configs, inserted) -> list:
    """Let chains that start just after (or stop just before) an event node share its
    configuration: at a fold the two roots are one there and are listed once, so only
    one chain was linked to it."""
    n = len(nodes)
    out = []
    for chain, closed in chains:
        if closed:
            out.append((chain, closed))
            continue
        chain = list(chain)
        for at_start in (True, False):
            k, i = chain[0] if at_start else chain[-1]
            other = (k - 1) % n if at_start else (k + 1) % n
            if not inserted[other] or not len(configs[other]) or len(chain) < 1:
                continue
            gap = np.abs(_angle_diff(configs[other][:, 1:], configs[k][i, 1:])).max(axis=1)
            best = int(np.argmin(gap))
            if gap[best] <= 2 * _LINK and (other, best) not in chain:
                if at_start:
                    chain.insert(0, (other, best))
                else:
                    chain.append((other, best))
        out.append((chain, closed))
    return out


def _follow(start, successor, seen) -> list:
    chain = [start]
    seen.add(start)
    here = start
    while here in successor and successor[here] not in seen:
        here = successor[here]
        chain.append(here)
        seen.add(here)
    return chain


def _piece(chain, closed, nodes, configs, free, folded, limits, mechanism) -> _Piece:
    """Configurations of a chain with unwrapped theta_1, arbitrary theta_3 interpolated,
    and the limit points added where the chain reaches a vanishing angle."""
    theta = np.array([configs[k][i] for k, i in chain])
    theta[:, 0] = np.unwrap(np.array([nodes[k] for k, _ in chain]))
    free3 = np.array([folded[k][i] for k, i in chain])
    if free3.any() and not free3.all():
        theta[free3, 2] = wrap_angle(
            np.interp(theta[free3, 0], theta[~free3, 0], np.unwrap(theta[~free3, 2]))
        )
    if closed:
        return _Piece(theta=theta, start_kind=None, stop_kind=None, closed=True)
    n = len(nodes)
    first, last = chain[0][0], chain[-1][0]
    before, after = (first - 1) % n, (last + 1) % n
    start_kind = stop_kind = None
    if free[before] and len(theta) >= 2:
        point = _limit_end(theta[:2][::-1], nodes[before], limits, mechanism)
        if point is not None:
            point[0] = theta[0, 0] - _gap(nodes[before], nodes[first])
            theta = np.vstack([point, theta])
            start_kind = "vanishing"
    if free[after] and len(theta) >= 2:
        point = _limit_end(theta[-2:], nodes[after], limits, mechanism)
        if point is not None:
            point[0] = theta[-1, 0] + _gap(nodes[last], nodes[after])
            theta = np.vstack([theta, point])
            stop_kind = "vanishing"
    return _Piece(theta=theta, start_kind=start_kind, stop_kind=stop_kind)


def _limit_end(last_two, theta1_star, limits, mechanism) -> np.ndarray | None:
    """Configuration at a vanishing angle that continues a branch (from the limit QME)."""
    roots = limits.get(round(float(theta1_star), 12))
    if roots is None or not len(roots):
        return None
    towards = last_two[-1]
    slope = _angle_diff(last_two[-1], last_two[0])
    guess = towards[1] + slope[1]
    theta2 = roots[np.argmin(np.abs(_angle_diff(roots, guess)))]
    done = complete(mechanism, [theta1_star], [theta2])
    candidates = done.configurations(0)
    if not len(candidates):
        return None
    extrapolated = towards + slope
    best = candidates[np.argmin(np.abs(_angle_diff(candidates[:, 1:], extrapolated[1:])).max(1))]
    point = best.copy()
    if done.theta3_free[0, 0]:
        point[2] = wrap_angle(extrapolated[2])  # theta_3 is arbitrary there: continue it
    return point


def _vanishing_limits(mechanism: Mechanism, vanishing: VanishingSet) -> dict[float, np.ndarray]:
    """Real theta_2 roots of the limit QME at each vanishing angle."""
    if not vanishing.points:
        return {}
    quartics = limit_quartics(mechanism, vanishing)
    out = {}
    for point, coeffs in zip(vanishing.points, quartics, strict=True):
        out[round(point.theta1, 12)] = real_theta2_roots(coeffs)
    return out


def real_theta2_roots(coeffs: np.ndarray) -> np.ndarray:
    """Distinct real theta_2 roots of a QME given by phi_0..phi_4 (theta_2 = pi for T = oo).

    Parameters
    ----------
    coeffs : numpy.ndarray, shape (5,)

    Returns
    -------
    numpy.ndarray, shape (k,), radians in (-pi, pi]
    """
    scale = np.abs(coeffs).max()
    if scale == 0:
        return np.zeros(0)
    trimmed = np.trim_zeros(
        np.where(np.abs(coeffs) > NEGLIGIBLE_COEFFICIENT * scale, coeffs, 0.0), "b"
    )
    roots = np.roots(trimmed[::-1]) if len(trimmed) > 1 else np.zeros(0)
    real = np.sort(roots[np.abs(roots.imag) <= _NEARLY_REAL * (1 + np.abs(roots))].real)
    # a multiple root comes out as a cluster spread by rounding: use the cluster's mean
    clusters = np.split(real, np.flatnonzero(np.diff(real) > _CLUSTER * (1 + np.abs(real[1:]))) + 1)
    out = [2 * np.arctan(c.mean()) for c in clusters if len(c)]
    if len(trimmed) < 5:
        out.append(np.pi)
    return np.array(sorted(out))


# ----- joining and typing ends ---------------------------------------------------------
def _direction(theta: np.ndarray, at_stop: bool) -> np.ndarray:
    """Unit tangent (d theta / d theta_1 normalised) at an end, from a sample ~0.5 deg in."""
    ordered = theta[::-1] if at_stop else theta
    end = ordered[0]
    far = np.abs(ordered[:, 0] - end[0]) >= _FAR
    other = ordered[np.argmax(far)] if far.any() else ordered[-1]
    step = _angle_diff(other, end) * (-1 if at_stop else 1)
    step[0] = abs(other[0] - end[0])
    return step / max(np.linalg.norm(step), DIVISOR_FLOOR)


def _join_crossings(pieces: list[_Piece]) -> list[_Piece]:
    """Join a branch that stops where another starts, going on in the same direction.

    This happens where two branches cross exactly at a grid node: there the two
    configurations coincide and are listed once, so both branches seem to end.
    """
    joined = True
    while joined:
        joined = False
        for a in pieces:
            if a.closed or a.stop_kind is not None:
                continue
            best = _continuation(a, pieces)
            if best is None:
                continue
            pieces = [p for p in pieces if p is not a and p is not best] + [_joined(a, best)]
            joined = True
            break
    return pieces


def _continuation(a: _Piece, pieces: list[_Piece]) -> _Piece | None:
    """The open branch that starts where ``a`` stops (within 1e-6 rad of theta_1 ahead)
    and turns least from its direction (less than 0.2 rad), or None."""
    best, best_angle = None, 0.2
    for b in pieces:
        if b is a or b.closed or b.start_kind is not None:
            continue
        gap = b.theta[0, 0] - a.theta[-1, 0]
        gap = (gap + np.pi) % (2 * np.pi) - np.pi
        if not -_OVERLAP <= gap <= _JOIN or not _same_point(a.theta[-1], b.theta[0]):
            continue
        da, db = _direction(a.theta, True), _direction(b.theta, False)
        angle = float(np.arccos(np.clip(da @ db, -1, 1)))
        if angle < best_angle:
            best, best_angle = b, angle
    return best


def _joined(a: _Piece, b: _Piece) -> _Piece:
    """Branch ``a`` followed by ``b`` (theta_1 of ``b`` shifted by whole turns to go on
    from ``a``); closed if it comes back onto its start one turn later."""
    tail = b.theta.copy()
    tail[:, 0] += np.round((a.theta[-1, 0] - tail[0, 0]) / (2 * np.pi)) * 2 * np.pi
    theta = np.vstack([a.theta, tail[1:]])
    merged = _Piece(theta=theta, start_kind=a.start_kind, stop_kind=b.stop_kind)
    if _wraps_onto_itself(merged):
        merged = _Piece(theta=theta[:-1], start_kind=None, stop_kind=None, closed=True)
    return merged


def _wraps_onto_itself(piece: _Piece) -> bool:
    first, last = piece.theta[0], piece.theta[-1]
    return bool(abs(last[0] - first[0] - 2 * np.pi) < _JOIN and _same_point(first, last))


def _finalize(pieces: list[_Piece], mechanism: Mechanism) -> list[Branch]:
    """Type the remaining ends and build immutable branches.

    An end that converges onto another branch is a junction and is put on it: roots
    that merge with a root that stays real are ill-conditioned (to eps^(1/m) for an
    m-fold root), the branch that goes on through the point is not.
    """
    loose = [p.theta[-1] for p in pieces if not p.closed and p.stop_kind is None]
    loose += [p.theta[0] for p in pieces if not p.closed and p.start_kind is None]
    branches = []
    for piece in pieces:
        if piece.closed:
            branches.append(Branch(theta=_readonly(piece.theta), start=None, stop=None))
            continue
        theta = piece.theta.copy()
        typed = []
        for stop, kind in ((False, piece.start_kind), (True, piece.stop_kind)):
            index = -1 if stop else 0
            point = theta[index]
            if kind is None:
                snapped = _onto_other_branch(theta, stop, piece, pieces)
                if snapped is not None:
                    kind, point = "junction", snapped
                    theta[index, 1:] = snapped[1:]
                else:
                    partners = [q for q in loose if q is not point and _near(point, q)]
                    kind = "fold" if partners else "end"
                    if kind == "fold":
                        point = _polish_fold(mechanism, point)
                        theta[index] = point
            residual = float(loop_residual(mechanism, wrap_angle(point)))
            typed.append(
                BranchEnd(
                    theta=_readonly(wrap_angle(point)),
                    kind=kind,
                    residual=residual,
                    theta3_free=bool(complete(mechanism, [point[0]], [point[1]]).theta3_free[0, 0])
                    if kind == "vanishing"
                    else False,
                )
            )
        branches.append(Branch(theta=_readonly(theta), start=typed[0], stop=typed[1]))
    return sorted(branches, key=lambda b: (b.theta[0, 0], b.theta[0, 1]))


def _polish_fold(mechanism: Mechanism, point: np.ndarray) -> np.ndarray:
    """Newton steps on g(theta1, theta2) = dg/dtheta2 = 0 (a double root of the QME),
    where g is the QME in trigonometric form; returns the completed configuration, or the
    point unchanged if the steps do not converge to one that closes the loop."""
    values = chain_values(mechanism)
    t1, t2 = float(point[0]), float(point[1])
    h = 1e-6
    for _ in range(4):
        g, g2, g22 = _trig_value(values, t1, t2)
        gp, g2p, _ = _trig_value(values, t1 + h, t2)
        gm, g2m, _ = _trig_value(values, t1 - h, t2)
        jac = np.array([[(gp - gm) / (2 * h), g2], [(g2p - g2m) / (2 * h), g22]])
        try:
            step = np.linalg.solve(jac, [g, g2])
        except np.linalg.LinAlgError:
            return point
        if not np.all(np.isfinite(step)) or np.abs(step).max() > _MAX_NEWTON_STEP:
            return point
        t1, t2 = t1 - step[0], t2 - step[1]
    done = complete(mechanism, [t1], [t2])
    candidates = done.configurations(0)
    if not len(candidates):
        return point
    best = candidates[np.argmin(np.abs(_angle_diff(candidates[:, 1:], point[1:])).max(axis=1))]
    if np.abs(_angle_diff(best[1:], point[1:])).max() > _NEAR:
        return point
    out = point.copy()
    out[0] = point[0] + float(_angle_diff(t1, point[0]))
    out[1:] = best[1:]
    return out


def _trig_value(values, theta1: float, theta2: float):
    """g, dg/dtheta2 and d2g/dtheta2^2 of the QME's trigonometric form (Equation (9))."""
    zeta, b0, b1, b2, b3, b4 = trig_coefficients(
        values, reduced_forms(values, np.cos(theta1), np.sin(theta1))
    )
    c, s = np.cos(theta2), np.sin(theta2)
    g = b0 * s * s + b1 * c * c + b2 * c * s + b3 * s + b4 * c + zeta
    g2 = 2 * (b0 - b1) * s * c + b2 * (c * c - s * s) + b3 * c - b4 * s
    g22 = 2 * (b0 - b1) * (c * c - s * s) - 4 * b2 * s * c - b3 * s - b4 * c
    return float(g), float(g2), float(g22)


def _onto_other_branch(theta, stop: bool, piece: _Piece, pieces: list[_Piece]):
    """The point of another branch where this end converges, or None."""
    end = theta[-1] if stop else theta[0]
    inner = _direction_sample(theta, stop)
    for other in pieces:
        if other is piece:
            continue
        if not other.closed:
            # the other branch must go on through the point, on both sides
            before = float(_angle_diff(end[0], other.theta[0, 0]))
            after = float(_angle_diff(other.theta[-1, 0], end[0]))
            if before < _THROUGH or after < _THROUGH:
                continue
        at = np.flatnonzero(np.abs(_angle_diff(other.theta[:, 0], end[0])) < _AT_NODE)
        for k in at:
            candidate = other.theta[k]
            gap = np.abs(_angle_diff(candidate[1:], end[1:])).max()
            if gap > _NEAR:
                continue
            near_inner = np.abs(_angle_diff(other.theta[:, 0], inner[0]))
            before = np.abs(_angle_diff(other.theta[np.argmin(near_inner), 1:], inner[1:])).max()
            if gap < 0.5 * before or gap <= _SAME:
                point = end.copy()
                point[1:] = candidate[1:]
                return point
    return None


def _direction_sample(theta: np.ndarray, stop: bool) -> np.ndarray:
    """A sample about 1 degree in from an end (or the farthest one)."""
    ordered = theta[::-1] if stop else theta
    far = np.abs(ordered[:, 0] - ordered[0, 0]) >= 0.0175
    return ordered[np.argmax(far)] if far.any() else ordered[-1]


def _near(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.abs(_angle_diff(a, b)).max() <= _NEAR)


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def _same_end(a: BranchEnd, b: BranchEnd) -> bool:
    """Same configuration, ignoring theta_3 where it is arbitrary."""
    joints = [0, 1, 3] if (a.theta3_free or b.theta3_free) else [0, 1, 2, 3]
    return bool(np.abs(_angle_diff(a.theta[joints], b.theta[joints])).max() <= _SAME)


def _same_point(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.abs(_angle_diff(a, b)).max() <= _SAME)


def _angle_diff(a, b):
    return wrap_angle(np.asarray(a) - np.asarray(b))


def _gap(a: float, b: float) -> float:
    """Positive step from theta_1 = a to the next node b on the circle."""
    g = b - a
    return float(g + 2 * np.pi if g <= 0 else g)
