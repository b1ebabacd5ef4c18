"""Local mobility at a configuration: first order and a higher-order test.

First order: the rank of the loop Jacobian (`loopmodes.kinematics.jacobian`) with respect
to the n joint variables; the instantaneous DOF is n - rank. It overestimates the DOF at
singular configurations, and along a non-reduced mode everywhere (the paper's folded mode
of the perpendicular architecture is one), so it is never the verdict alone.

Higher order (numerical, independent of any decomposition): the configuration set V near
theta is a cone over its *link*, V intersected with a small sphere of radius r about
theta. Random points of the sphere are pulled onto that intersection by damped
Gauss-Newton (Levenberg-Marquardt on the loop equations plus the sphere equation). A
branch of dimension d through theta leaves a (d - 1)-dimensional trace on the sphere:

- 1-dimensional branches give isolated points, one per direction in which the branch
  leaves theta (a smooth branch: two opposite directions; a cusp: one);
- 2-dimensional branches give closed curves, whose points span a plane through theta;
- where the first-order DOF k >= 3 is the same at theta and at every point found on the
  sphere, the rank is constant there and (constant rank theorem) the configuration set is
  a k-dimensional manifold near theta: one branch of dimension k.

The traces are told apart by the first-order DOF at each point (a 1-dimensional reduced
branch has 1 there; a 2-dimensional one 2) and by their spread (the points of a
1-dimensional non-reduced branch, with first-order DOF 2, still sit at one spot). The
local DOF is the largest branch dimension. Classification: ``transition`` where two or
more branches meet, ``singular`` where one branch passes but the first-order DOF exceeds
the local DOF, ``regular`` otherwise, ``isolated`` where nothing moves.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from loopmodes.errors import InputError
from loopmodes.kinematics.forward import closure_residual
from loopmodes.kinematics.jacobian import first_order_dof, loop_jacobian
from loopmodes.kinematics.projection import project_to_loop
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import CLOSURE_TOLERANCE, PROJECTION_LIMIT, RANK_TOLERANCE

RADIUS = 3e-2
"""Default probing radius, radians (joint-angle space)."""
STARTS = 96
"""Random starting points on the sphere per configuration."""
_SOLVED = 1e-12  # relative residual at which a probe lies on the configuration set
_ITERATIONS = 200
_LINK = 0.35  # single-linkage distance (in radii) of points of one trace
_TIGHT = 0.25  # a trace narrower than this (in radii) is a point
_PLANE = 0.1  # relative singular value above which a direction counts in a trace's span

_ON_SPHERE = 0.01
"""Relative distance from the probe sphere within which a solution lies on it."""
_INITIAL_DAMPING = 1e-3
"""Initial Levenberg-Marquardt damping."""
_POLISHED = _SOLVED * 1e-4
"""Cost (relative residual) at which a probe's polishing stops."""
_NEAR_SOLVED = 1e-5
"""Cost below which Levenberg-Marquardt hands a probe to the Gauss-Newton phase."""
_MIN_DAMPING = 1e-16
"""Smallest Levenberg-Marquardt damping."""
_PSEUDO_INVERSE_CUTOFF = 1e-13
"""Singular values below this times the largest are dropped from the Gauss-Newton step."""


@dataclass(frozen=True)
class LocalBranch:
    """One branch of the configuration set through the configuration.

    Attributes
    ----------
    dimension : int
    tangent : numpy.ndarray, shape (dimension, n)
        Orthonormal basis of the branch's tangent directions (joint space).
    half_branches : int
        For a 1-dimensional branch: 2 if it passes through (directions d and -d), 1 if it
        ends or turns back here (a cusp); 0 for higher dimensions.
    """

    dimension: int
    tangent: np.ndarray
    half_branches: int = 0


@dataclass(frozen=True)
class LocalMobility:
    """Local mobility of a mechanism at one configuration.

    Attributes
    ----------
    theta : numpy.ndarray, shape (n,)
        Joint variables (radians; length units at prismatic joints).
    residual : float
        Loop residual at theta (|O_n - S| for a spherical closure), length units.
    singular_values : numpy.ndarray, shape (min(m, n),)
        Of the loop Jacobian (length units per radian).
    rank : int
    first_order_dof : int
        n - rank: the instantaneous DOF.
    local_dof : int
        Dimension of the configuration set at theta (higher-order test).
    branches : tuple of LocalBranch
    classification : {"regular", "singular", "transition", "isolated"}
    radius : float
        Probing radius, radians.
    probes : int
        Points of the link found (by the plain and the deflated probe, out of 2 `STARTS`).
    """

    theta: np.ndarray
    residual: float
    singular_values: np.ndarray
    rank: int
    first_order_dof: int
    local_dof: int
    branches: tuple[LocalBranch, ...]
    classification: str
    radius: float
    probes: int = 0

    @property
    def branch_dimensions(self) -> list[int]:
        """Dimensions of the branches, largest first."""
        return sorted((b.dimension for b in self.branches), reverse=True)

    def to_json(self) -> dict:
        """Plain dict (radians), the body of ``loopmodes local --json``."""
        return {
            "theta": [float(x) for x in self.theta],
            "theta_deg": [math.degrees(float(x)) for x in self.theta],
            "residual": self.residual,
            "first_order_dof": self.first_order_dof,
            "rank": self.rank,
            "singular_values": [float(x) for x in self.singular_values],
            "local_dof": self.local_dof,
            "classification": self.classification,
            "branches": [
                {
                    "dimension": b.dimension,
                    "tangent": [[float(x) for x in row] for row in b.tangent],
                    "half_branches": b.half_branches,
                }
                for b in self.branches
            ],
            "radius": self.radius,
            "probes": self.probes,
            "method": (
                "first order: rank of the loop Jacobian (closure conditions x joints); higher "
                "order: points of the "
                "configuration set on a sphere of the given radius about theta (its link), "
                "grouped into branches"
            ),
        }

    def __repr__(self) -> str:
        deg = ", ".join(f"{math.degrees(x):.4f}" for x in self.theta)
        return (
            f"LocalMobility(theta = [{deg}] deg: {self.classification}, local DOF "
            f"{self.local_dof}, first-order DOF {self.first_order_dof}, branches of "
            f"dimension {self.branch_dimensions}, radius {self.radius:g} rad)"
        )


def local_mobility(
    mechanism: Mechanism, theta: ArrayLike, *, radius: float = RADIUS, seed: int = 0
) -> LocalMobility:
    """First-order and higher-order local mobility at a configuration.

    Parameters
    ----------
    mechanism : Mechanism
    theta : array_like, shape (n,)
        A configuration that closes the loop (joint variables).
    radius : float, optional
        Probing radius, radians.
    seed : int, optional
        Seed of the random starting points.

    Returns
    -------
    LocalMobility

    Raises
    ------
    InputError
        If theta does not have n finite values or does not close the loop.
    """
    theta = np.asarray(theta, dtype=float)
    if theta.shape != (mechanism.n_joints,):
        raise InputError(
            f"expected {mechanism.n_joints} joint angles, got {theta.size}", field="theta"
        )
    return local_mobilities(mechanism, theta[None, :], radius=radius, seed=seed)[0]


def local_mobilities(
    mechanism: Mechanism, thetas, *, radius: float = RADIUS, seed: int = 0, starts: int = STARTS
) -> list[LocalMobility]:
    """`local_mobility` at many configurations at once (one batched solve).

    Parameters
    ----------
    thetas : array_like, shape (m, n)
        Configurations that close the loop, radians.
    starts : int, optional
        Random starting points on the sphere per configuration.

    Returns
    -------
    list of LocalMobility
    """
    thetas = np.asarray(thetas, dtype=float).reshape(-1, mechanism.n_joints)
    if not np.all(np.isfinite(thetas)):
        raise InputError("joint angles must be finite numbers", field="theta")
    scale = mechanism.length_scale
    thetas, residuals = _onto_loop(mechanism, thetas)
    sv = np.linalg.svd(loop_jacobian(mechanism, thetas), compute_uv=False)
    ranks = (sv > RANK_TOLERANCE * scale).sum(axis=-1)
    rng = np.random.default_rng(seed)
    points, owners = _link_points(mechanism, thetas, radius, rng, starts)
    # Second round: where the tangents found do not span the Jacobian's kernel, start
    # again from the directions of the kernel they miss (a branch with a small basin,
    # e.g. a line leaving a plane).
    extra_dirs = _missed_directions(mechanism, thetas, ranks, points, owners, radius)
    if any(len(d) for d in extra_dirs):
        more, more_owners = _link_points(mechanism, thetas, radius, rng, 16, extra_dirs)
        points = np.concatenate([points, more])
        owners = np.concatenate([owners, more_owners])
    dofs = first_order_dof(mechanism, points) if len(points) else np.zeros(0, dtype=int)
    out = []
    for k, theta in enumerate(thetas):
        mine = owners == k
        first = mechanism.n_joints - int(ranks[k])
        if first >= 3 and mine.sum() >= 4 and np.all(dofs[mine] == first):
            # Constant rank near theta: by the constant rank theorem the configuration set
            # is there a manifold of dimension n - rank (the traces of a branch of
            # dimension >= 3 on the sphere are surfaces the clustering below cannot tell).
            kernel = np.linalg.svd(loop_jacobian(mechanism, theta))[2][ranks[k] :]
            branches: tuple[LocalBranch, ...] = (LocalBranch(first, kernel),)
        else:
            branches = _branches(theta, points[mine], dofs[mine], radius)
        local = max((b.dimension for b in branches), default=0)
        out.append(
            LocalMobility(
                theta=theta,
                residual=float(residuals[k]),
                singular_values=sv[k],
                rank=int(ranks[k]),
                first_order_dof=first,
                local_dof=local,
                branches=branches,
                classification=_classification(local, len(branches), first),
                radius=radius,
                probes=int(mine.sum()),
            )
        )
    return out


def _onto_loop(mechanism: Mechanism, thetas: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The tolerance policy: configurations (m, n) slightly off the loop projected onto
    it, with the loop residuals (m,) (length units) after; `InputError` for one farther
    than `PROJECTION_LIMIT`."""
    residuals = np.linalg.norm(closure_residual(mechanism, thetas), axis=-1)
    off = residuals > CLOSURE_TOLERANCE * mechanism.length_scale
    if not off.any():
        return thetas, residuals
    moved = project_to_loop(mechanism, thetas[off])
    far = ~moved.closed | (moved.moved > PROJECTION_LIMIT)
    if far.any():
        theta, residual = thetas[off][far][0], residuals[off][far][0]
        deg = ", ".join(f"{math.degrees(x):.6g}" for x in theta)
        raise InputError(
            f"theta = [{deg}] deg does not close the loop (residual {residual:.3g}, and "
            f"the nearest closing configuration found is more than {PROJECTION_LIMIT:g} "
            "away); local mobility is defined on configurations of the mechanism (e.g. "
            "from loopmodes.solve)",
            field="theta",
        )
    thetas = thetas.copy()
    thetas[off] = moved.theta
    return thetas, np.linalg.norm(closure_residual(mechanism, thetas), axis=-1)


def _missed_directions(mechanism: Mechanism, thetas: np.ndarray, ranks: np.ndarray,
                       points: np.ndarray, owners: np.ndarray,
                       radius: float) -> list[np.ndarray]:  # fmt: skip
    """Per configuration, the unit directions (j, n) of the Jacobian's kernel that the
    tangents of the branches found from ``points`` (those of ``owners``) do not span."""
    _, _, vt = np.linalg.svd(loop_jacobian(mechanism, thetas))
    extra_dirs = []
    for k, theta in enumerate(thetas):
        kernel = vt[k, ranks[k] :]
        mine = points[owners == k]
        dofs = first_order_dof(mechanism, mine) if len(mine) else np.zeros(0, dtype=int)
        found = _branches(theta, mine, dofs, radius)
        span = np.concatenate([b.tangent for b in found]) if found else np.zeros((0, len(theta)))
        rest = kernel - (kernel @ np.linalg.pinv(span) @ span if len(span) else 0)
        u, weight, _ = np.linalg.svd(rest.T, full_matrices=False)
        missing = u[:, weight > 0.3].T
        extra_dirs.append(missing)
    return extra_dirs


def _classification(local: int, branches: int, first: int) -> str:
    """``isolated`` where nothing moves (local DOF 0), ``transition`` where two or more
    branches meet, ``singular`` where the first-order DOF exceeds the local DOF,
    ``regular`` otherwise."""
    if local == 0:
        return "isolated"
    if branches >= 2:
        return "transition"
    if first > local:
        return "singular"
    return "regular"


def _link_points(
    mechanism: Mechanism, thetas: np.ndarray, radius: float, rng, starts: int, directions=None
):
    """Points of the configuration set on the sphere of radius r about each theta.

    ``directions``, if given, is one array of shape (j, n) per configuration: the starts
    are then drawn around +- those directions only (none where j = 0).
    """
    n = mechanism.n_joints
    m = len(thetas)
    # Every branch leaves theta tangent to the kernel of the Jacobian: most starts are
    # drawn there (with a little noise), the rest anywhere.
    _, s, vt = np.linalg.svd(loop_jacobian(mechanism, thetas))
    rank = (s > RANK_TOLERANCE * mechanism.length_scale).sum(axis=-1)
    v = rng.normal(size=(m, starts, n))
    inside = rng.normal(size=(m, starts, n))
    for k in range(m):
        kernel = vt[k, rank[k] :]
        inside[k] = (inside[k] @ kernel.T) @ kernel + 0.05 * rng.normal(size=(starts, n))
    v[:, : 3 * starts // 4] = inside[:, : 3 * starts // 4]
    if directions is not None:
        for k, d in enumerate(directions):
            if not len(d):
                v[k] = np.nan
                continue
            pick = d[rng.integers(len(d), size=starts)] * rng.choice([-1.0, 1.0], size=(starts, 1))
            v[k] = pick + 0.05 * rng.normal(size=(starts, n))
    valid = np.isfinite(v).all(axis=-1).reshape(-1)
    v = np.nan_to_num(v, nan=1.0)
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    centers = np.repeat(thetas, starts, axis=0)
    x0 = centers + radius * v.reshape(-1, n)

    def sphere(x, idx):
        dx = x - centers[idx]
        r = ((dx * dx).sum(axis=-1) - radius * radius) / radius
        return r[:, None], (2 * dx / radius)[:, None, :]

    owners = np.repeat(np.arange(m), starts)
    x, cost = _solve(mechanism, x0, sphere)
    good = (cost <= _SOLVED) & _on_sphere(x, centers, radius) & valid
    # Deflated probe: the loop equations, the sphere and the maximal minors of the
    # Jacobian. Its solutions are the points where the rank drops; on a non-reduced
    # component (rank deficient everywhere) this system is regular, so Newton converges
    # where the plain probe crawls.
    scale = mechanism.length_scale

    def deflated(x, idx):
        r, jr = sphere(x, idx)
        minors, jm = _minors(mechanism, x, size)
        return np.concatenate([r, minors / scale**size], axis=-1), np.concatenate(
            [jr, jm / scale**size], axis=-2
        )

    size = _minor_size(mechanism)
    deficient = np.repeat(rank < size, starts)  # e.g. first-order DOF >= 2 on an RRRRS
    share = starts if directions is not None else starts // 3
    keep = np.flatnonzero(deficient & valid & (np.arange(len(x0)) % starts < share))
    centers_all = centers

    def deflated_sub(x, idx):
        return deflated(x, keep[idx])

    y, cost_y = (
        _solve(mechanism, x0[keep], deflated_sub, 40) if len(keep) else (x0[:0], np.zeros(0))
    )
    good_y = (cost_y <= _SOLVED) & _on_sphere(y, centers_all[keep], radius)
    owners_y = owners[keep]
    points = np.concatenate([x[good], y[good_y]])
    return points, np.concatenate([owners[good], owners_y[good_y]])


def _on_sphere(x, centers, radius) -> np.ndarray:
    return np.abs(np.linalg.norm(x - centers, axis=-1) - radius) < _ON_SPHERE * radius


def _minor_size(mechanism: Mechanism) -> int:
    """Size of the minors whose vanishing marks a rank drop: the largest rank of the
    Jacobian of a mobile loop, min(conditions, n - 1)."""
    return min(len(mechanism.dh.closure.independent_rows), mechanism.n_joints - 1)


def _minors(mechanism: Mechanism, x: np.ndarray, size: int):
    """The size x size minors of the loop Jacobian (its independent rows) and their
    gradients (central differences).

    Returns
    -------
    values : numpy.ndarray, shape (B, k)
        k = number of minors (4 for an RRRRS: 3 rows, 3 of 4 columns).
    gradient : numpy.ndarray, shape (B, k, n)
    """
    n = x.shape[-1]
    h = 1e-6
    steps = np.concatenate([np.zeros((1, n)), h * np.eye(n), -h * np.eye(n)])  # (2n+1, n)
    points = x[:, None, :] + steps[None, :, :]
    rows = list(mechanism.dh.closure.independent_rows)
    jac = loop_jacobian(mechanism, points)[..., rows, :]  # (B, 2n+1, r, n)
    row_sets = list(itertools.combinations(range(len(rows)), size))
    col_sets = list(itertools.combinations(range(n), size))
    minors = np.stack(
        [np.linalg.det(jac[..., list(r), :][..., list(c)]) for r in row_sets for c in col_sets],
        axis=-1,
    )  # (B, 2n+1, k)
    values = minors[:, 0]
    grads = (minors[:, 1 : n + 1] - minors[:, n + 1 :]) / (2 * h)  # (B, k, minor)
    return values, np.swapaxes(grads, -1, -2)


def _solve(mechanism: Mechanism, x0: np.ndarray, extra, iterations: int = _ITERATIONS):
    """Gauss-Newton with minimum-norm steps and backtracking, batched.

    Solves the closure equations together with extra equations; ``extra(x, idx)`` returns their
    residuals and Jacobian for the batch members ``idx`` at points ``x``. Minimum-norm
    steps (pseudo-inverse) keep converging, linearly, onto non-reduced components where
    the Jacobian is rank deficient on the solution set.

    Returns
    -------
    x : numpy.ndarray, shape (B, n)
    cost : numpy.ndarray, shape (B,)
        Residual norms (loop part relative to the length scale).
    """
    scale = mechanism.length_scale
    x = x0.copy()

    def evaluate(points, idx):
        f = closure_residual(mechanism, points) / scale
        e, je = extra(points, idx)
        return np.concatenate([f, e], axis=-1), je

    r, je = evaluate(x, np.arange(len(x)))
    cost = np.linalg.norm(r, axis=-1)
    n = x.shape[-1]
    # Phase 1: Levenberg-Marquardt, robust far from the solution set.
    mu = np.full(len(x), _INITIAL_DAMPING)
    active = cost > _POLISHED
    for _ in range(iterations // 2):
        idx = np.flatnonzero(active)
        if not len(idx):
            break
        jac = np.concatenate([loop_jacobian(mechanism, x[idx]) / scale, je[idx]], axis=-2)
        jt = np.swapaxes(jac, -1, -2)
        lhs = jt @ jac + mu[idx, None, None] * np.eye(n)
        trial = x[idx] - _damped_step(lhs, jt @ r[idx, :, None])[..., 0]
        r_new, je_new = evaluate(trial, idx)
        cost_new = np.linalg.norm(r_new, axis=-1)
        ok = cost_new < cost[idx]
        take = idx[ok]
        x[take], r[take], je[take], cost[take] = trial[ok], r_new[ok], je_new[ok], cost_new[ok]
        mu[idx] = np.where(ok, np.maximum(mu[idx] / 5, _MIN_DAMPING), mu[idx] * 4)
        active[idx] = (cost[idx] > _POLISHED) & (mu[idx] < 1e4)
    # Phase 2: minimum-norm Gauss-Newton with backtracking, which keeps converging onto
    # non-reduced components (rank-deficient Jacobian on the solution set).
    active = (cost > _POLISHED) & (cost < _NEAR_SOLVED)
    for _ in range(iterations // 2):
        idx = np.flatnonzero(active)
        if not len(idx):
            break
        xa = x[idx]
        jac = np.concatenate([loop_jacobian(mechanism, xa) / scale, je[idx]], axis=-2)
        step = -(np.linalg.pinv(jac, rcond=_PSEUDO_INVERSE_CUTOFF) @ r[idx, :, None])[..., 0]
        improved = np.zeros(len(idx), dtype=bool)
        t = np.ones(len(idx))
        for _ in range(12):
            todo = np.flatnonzero(~improved)
            if not len(todo):
                break
            sub = idx[todo]
            trial = xa[todo] + t[todo, None] * step[todo]
            r_new, je_new = evaluate(trial, sub)
            cost_new = np.linalg.norm(r_new, axis=-1)
            ok = cost_new < cost[sub]
            take = sub[ok]
            x[take], r[take], je[take], cost[take] = trial[ok], r_new[ok], je_new[ok], cost_new[ok]
            improved[todo[ok]] = True
            t[todo[~ok]] *= 0.5
        active[idx] = improved & (cost[idx] > _POLISHED)
    return x, cost


def _damped_step(lhs: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve the damped normal equations ``lhs @ step = rhs`` (batched, symmetric); where
    the damping is below the rounding of ``lhs`` (a matrix singular to working precision,
    e.g. a twist of 1e-100 beside joints of twist 0), the least-squares step instead."""
    try:
        return np.linalg.solve(lhs, rhs)
    except np.linalg.LinAlgError:
        return np.linalg.pinv(lhs, hermitian=True) @ rhs


def _branches(theta, points, dofs, radius) -> tuple[LocalBranch, ...]:
    if not len(points):
        return ()
    halves: list[tuple[np.ndarray, int]] = []  # (direction, first-order DOF)
    planes: list[np.ndarray] = []
    for dof in np.unique(dofs):
        group = points[dofs == dof]
        for cluster in _split_planar(group, theta, radius):
            directions = (cluster - theta) / radius
            spread = np.ptp(cluster, axis=0).max() / radius if len(cluster) > 1 else 0.0
            if dof <= 1 or spread < _TIGHT:
                mean = directions.mean(axis=0)
                halves.append((mean / np.linalg.norm(mean), int(dof)))
                continue
            s, vt = np.linalg.svd(directions / np.sqrt(len(directions)), full_matrices=False)[1:]
            rank = max(2, int((s > _PLANE * s[0]).sum()))
            basis = vt[:rank]
            if not any(_same_span(plane, basis) for plane in planes):
                planes.append(basis)
    # A small trace with first-order DOF >= 2 lying in a plane already found is part of
    # that 2-dimensional branch (a reduced 1-dimensional branch has first-order DOF 1
    # and is kept even when tangent to the plane).
    halves = [
        (d, dof)
        for d, dof in halves
        if dof <= 1 or not any(np.linalg.norm(d - plane.T @ (plane @ d)) < 0.05 for plane in planes)
    ]
    out: list[LocalBranch] = []
    used: set[int] = set()
    for i, (d, _) in enumerate(halves):
        if i in used:
            continue
        used.add(i)
        partner = next(
            (
                j
                for j in range(len(halves))
                if j not in used and np.linalg.norm(halves[j][0] + d) < 0.2
            ),
            None,
        )
        if partner is not None:
            used.add(partner)
        out.append(LocalBranch(1, d[None, :], 2 if partner is not None else 1))
    for plane in planes:
        out.append(LocalBranch(len(plane), plane))
    return tuple(sorted(out, key=lambda b: -b.dimension))


def _split_planar(points: np.ndarray, theta, radius) -> list[np.ndarray]:
    """Single-linkage groups, with groups spanning more than a plane split into the
    points near their dominant plane and the rest (two branches touching on the sphere)."""
    out = []
    todo = _single_linkage(points, _LINK * radius)
    while todo:
        cluster = todo.pop()
        directions = (cluster - theta) / radius
        if len(cluster) < 4:
            out.append(cluster)
            continue
        s, vt = np.linalg.svd(directions, full_matrices=False)[1:]
        if (s > _PLANE * s[0]).sum() <= 2:
            out.append(cluster)
            continue
        plane = vt[:2]
        off = np.linalg.norm(directions - directions @ plane.T @ plane, axis=-1) > 0.1
        if off.all() or not off.any():
            out.append(cluster)
            continue
        out.append(cluster[~off])
        todo += _single_linkage(cluster[off], _LINK * radius)
    return out


def _same_span(a: np.ndarray, b: np.ndarray) -> bool:
    return len(a) == len(b) and np.linalg.svd(a @ b.T, compute_uv=False).min() > 0.98


def _single_linkage(points: np.ndarray, link: float) -> list[np.ndarray]:
    """Groups of points connected by steps shorter than ``link``."""
    n = len(points)
    labels = -np.ones(n, dtype=int)
    current = 0
    distance = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=-1)
    for i in range(n):
        if labels[i] >= 0:
            continue
        stack: list[int] = [i]
        labels[i] = current
        while stack:
            j = stack.pop()
            for k in np.flatnonzero((distance[j] < link) & (labels < 0)):
                labels[k] = current
                stack.append(int(k))
        current += 1
    return [points[labels == c] for c in range(current)]
