"""Real points of the pieces of a structured decomposition, and membership of real points.

Curve pieces are sampled from the continuous branches of theta_2(theta_1) that the QME
solver traces (`branches`): each configuration is assigned to the curve pieces
it lies on. Fibres, theta_3-free points and surfaces are sampled on a grid of their free
angles through the piece's own closed-form lift, and kept only where real; every sample
is then checked by forward kinematics (`loopmodes.kinematics.forward`).

Samples are returned as *runs*: arrays of configurations in order along the piece, so
that the joint ranges can be read as the arcs swept between consecutive samples.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from loopmodes.families.rrrrs.decomposition import StructuredDecomposition
from loopmodes.families.rrrrs.lift import DPS, closure, mp_angle, near_theta2
from loopmodes.families.rrrrs.pieces import (
    LIFTED_KINDS,
    NUMPY,
    Piece,
    configuration_cs,
    lift_cs,
    sheet_residual,
)
from loopmodes.families.rrrrs.subchain import frame2_point, subchain_point, theta3_from
from loopmodes.kinematics.forward import loop_residual
from loopmodes.kinematics.joint_space import wrap_angle
from loopmodes.tolerance import CLOSURE_TOLERANCE, MEMBERSHIP, REAL_ROOT, SAME_ANGLE

if TYPE_CHECKING:  # pragma: no cover
    from loopmodes.families.rrrrs.branches import BranchSet

FOLDED = 1e-6
"""|w_xy| below this times the length scale: the sub-chain is folded (theta_3 free)."""
_FOLDED_LIFT = 1e-7
"""|w_xy| (complex) below this times the length scale: folded at a lifted point."""
_FOLDED_SQUARED = 1e-14
"""|w_xy|^2 below which a point known in double precision is folded (see `lift.closure`)."""


@dataclass(frozen=True)
class PieceSamples:
    """Real configurations on one piece.

    Attributes
    ----------
    key : tuple of (int, int)
        (component index, piece index in the component).
    runs : tuple of numpy.ndarray, each shape (m, 4)
        Configurations in order along the piece (radians, wrapped into (-pi, pi]).
    residual : float
        Largest loop residual |O_4 - S| over all samples (length units).
    """

    key: tuple[int, int]
    runs: tuple[np.ndarray, ...]
    residual: float

    @property
    def points(self) -> np.ndarray:
        """All samples, shape (N, 4)."""
        if not self.runs:
            return np.zeros((0, 4))
        return np.concatenate(self.runs)

    @property
    def count(self) -> int:
        """Number of samples."""
        return sum(len(r) for r in self.runs)


def piece_keys(decomposition: StructuredDecomposition) -> list[tuple[tuple[int, int], Piece]]:
    """Every piece with its key (component index, piece index)."""
    return [((c.index, k), p) for c in decomposition.components for k, p in enumerate(c.pieces)]


def folded_pieces(decomposition: StructuredDecomposition) -> list[Piece]:
    """The pieces on which theta_1 is a real constant and theta_3 turns (fibres and
    surfaces: where the sub-chain beyond joint 2 folds); their ``theta1`` are those angles."""
    pieces = (p for _, p in piece_keys(decomposition) if p.kind in ("fibre", "surface"))
    return [p for p in pieces if p.theta1 is not None and p.theta1.is_real]


def piece_residual(decomposition: StructuredDecomposition, piece: Piece, theta) -> np.ndarray:
    """How far real configurations are from a piece (0 on it), shape (...).

    The residual checks the defining data of the piece: the base curve (bihomogeneous,
    scale-free), the fixed angles (as |e^(i theta) - e^(i theta*)|), the sheet, and for
    curves and fibres the lift: theta_4 and theta_3 as they follow from (theta_1,
    theta_2); where the sub-chain is folded there, theta_3 is compared with its limits
    along the piece (`transitions.closure`).

    Parameters
    ----------
    theta : array_like, shape (..., 4)
        Radians.
    """
    theta = np.asarray(theta, dtype=float)
    out = np.zeros(theta.shape[:-1])
    if piece.curve is not None:
        out = out + piece.curve.normalized(theta[..., 0], theta[..., 1])
    for index, angle in piece.fixed().items():
        if piece.kind == "surface" and index == 1:
            continue
        out = out + np.abs(np.exp(1j * theta[..., index]) - np.exp(1j * complex(angle.value)))
    if piece.sheet is not None:
        out = out + sheet_residual(decomposition.values, decomposition.case, piece.sheet, theta)
    if piece.kind in LIFTED_KINDS:
        out = out + _lift_residual(decomposition, piece, theta, out <= MEMBERSHIP)
    return out


def _lift_residual(decomposition, piece: Piece, theta: np.ndarray, on_base: np.ndarray):
    """|e^(i theta_k) - lift| for k = 3, 4 at points on the base (0 elsewhere)."""
    out = np.zeros(theta.shape[:-1])
    flat = theta.reshape(-1, 4)
    index = np.flatnonzero(on_base.reshape(-1))
    if not len(index):
        return out
    pts = flat[index]
    values, case = decomposition.values, decomposition.case
    t1, t2 = pts[:, 0].astype(complex), pts[:, 1].astype(complex)
    z3, z4 = np.exp(1j * pts[:, 2]), np.exp(1j * pts[:, 3])
    signs = (1, -1) if piece.sheet is not None and piece.sheet.kind == "both" else (1,)
    best = np.full(len(pts), np.inf)
    folded_any = np.zeros(len(pts), dtype=bool)
    with np.errstate(divide="ignore", invalid="ignore"):
        for sign in signs:
            c3, s3, c4, s4 = lift_cs(values, case, piece.sheet, t1, t2, NUMPY)
            if sign < 0:
                if piece.sheet.coordinate == "s4":
                    s4 = -s4
                else:
                    c4 = -c4
                target = frame2_point(values, np.cos(t1), np.sin(t1), np.cos(t2), np.sin(t2))
                w = subchain_point(values, c4, s4)
                c3, s3 = theta3_from(target, w)
            w = subchain_point(values, c4, s4)
            scale = decomposition.mechanism.length_scale
            arm = np.sqrt(np.abs(w[0]) ** 2 + np.abs(w[1]) ** 2)
            folded = arm < _FOLDED_LIFT * scale
            r4 = np.abs(z4 - (c4 + 1j * s4))
            # theta_3 error weighted by the arm it turns (its effect on O_4): theta_3 is
            # ill-conditioned next to a fold, and free at it
            r3 = np.where(folded, 0.0, np.abs(z3 - (c3 + 1j * s3)) * np.minimum(1.0, arm / scale))
            r = np.where(np.isfinite(r4 + r3), r4 + r3, np.inf)
            folded_any |= folded & (r4 <= MEMBERSHIP)
            best = np.minimum(best, r)
    for k in np.flatnonzero(folded_any):
        best[k] = _closure_distance(decomposition, piece, pts[k])
    flat_out = out.reshape(-1)
    flat_out[index] = best
    return flat_out.reshape(out.shape)


def _snap(decomposition, piece: Piece, theta: np.ndarray):
    """The exact (high-precision) folded base point next to a configuration.

    Folded base points are those of the theta_3-free pieces: (theta_1*, theta_2*) of a
    point piece, or theta_1* of a surface with theta_2 on the curve. Limits computed a
    rounding error away from them would be meaningless.
    """
    import mpmath

    t1, t2 = mpmath.mpf(theta[0]), mpmath.mpf(theta[1])
    for other in decomposition.pieces:
        if other.kind not in ("point", "surface") or not other.theta1.is_real:
            continue  # (a sweep's folded base points are not isolated: no snap)
        a1 = mp_angle(other.theta1)
        if abs(complex(mpmath.exp(1j * a1) - mpmath.exp(1j * t1))) > SAME_ANGLE:
            continue
        if other.kind == "point":
            a2 = mp_angle(other.theta2)
            if abs(complex(mpmath.exp(1j * a2) - mpmath.exp(1j * t2))) < SAME_ANGLE:
                return a1, a2
        elif piece.kind in ("fibre", "torus"):
            return a1, t2
        else:
            roots = near_theta2(piece, a1, t2)
            if roots:
                return a1, mpmath.re(min(roots, key=lambda r: abs(r - t2)))
    if piece.theta2 is not None:
        t2 = mp_angle(piece.theta2)
    if piece.theta1 is not None:
        t1 = mp_angle(piece.theta1)
    return t1, t2


def _closure_distance(decomposition, piece: Piece, theta: np.ndarray) -> float:
    """Distance of a configuration over a folded base point from the piece's closure."""
    import mpmath

    with mpmath.workdps(DPS):
        theta1, theta2 = _snap(decomposition, piece, theta)
        points = closure(decomposition, piece, theta1, theta2, folded=_FOLDED_SQUARED)
    if not points:
        return float("inf")
    z = np.exp(1j * theta)
    return float(min(np.abs(z - np.exp(1j * np.asarray(p))).max() for p in points))


def assign_branch_samples(
    decomposition: StructuredDecomposition, branches: BranchSet
) -> dict[tuple[int, int], list[np.ndarray]]:
    """Runs of branch configurations on each curve piece.

    Every configuration of every branch (and branch end) is tested against every curve
    piece; consecutive configurations on the same piece form a run.
    """
    curves = [(key, p) for key, p in piece_keys(decomposition) if p.kind == "curve"]
    runs: dict[tuple[int, int], list[np.ndarray]] = {key: [] for key, _ in curves}
    for branch in branches.branches:
        # Folds and junctions are added; ends at vanishing angles are not (their theta_3
        # is only a limit estimate where the sub-chain folds).
        points = [branch.theta]
        for end, at_start in ((branch.start, True), (branch.stop, False)):
            if end is None or end.theta3_free or end.kind == "vanishing":
                continue
            if at_start:
                points.insert(0, end.theta[None, :])
            else:
                points.append(end.theta[None, :])
        if branch.closed:
            points.append(branch.theta[:1])  # the run goes round: close it
        theta = wrap_angle(np.concatenate(points))
        # where the sub-chain is folded theta_3 is free and the branch gives only an
        # estimate of the limit: such samples are left out
        unfolded = ~_folded(decomposition, theta)
        for key, piece in curves:
            on = np.zeros(len(theta), dtype=bool)
            on[unfolded] = piece_residual(decomposition, piece, theta[unfolded]) <= MEMBERSHIP
            for run in _runs(theta, on):
                runs[key].append(run)
    return runs


def _folded(decomposition: StructuredDecomposition, theta: np.ndarray) -> np.ndarray:
    """True where S lies (nearly) on the axis of joint 3 and the sub-chain folds onto it."""
    v = decomposition.values
    w = subchain_point(v, np.cos(theta[..., 3]), np.sin(theta[..., 3]))
    size = FOLDED * decomposition.mechanism.length_scale
    return np.hypot(w[0], w[1]) < size


def _runs(theta: np.ndarray, on: np.ndarray) -> list[np.ndarray]:
    out = []
    start = None
    for k, flag in enumerate(np.append(on, False)):
        if flag and start is None:
            start = k
        elif not flag and start is not None:
            if k - start >= 1:
                out.append(theta[start:k])
            start = None
    return out


def grid_samples(
    decomposition: StructuredDecomposition, piece: Piece, count: int = 721
) -> list[np.ndarray]:
    """Runs of real configurations of a fibre, point or surface piece on a grid.

    Fibres: theta_2 over the circle (both square roots for a non-split sheet); points:
    theta_3 over the circle; surfaces, sweeps and tori: a grid of their two free angles
    ((theta_2, theta_3), (theta_1, theta_3), (theta_1, theta_2)), runs along each.
    """
    with np.errstate(divide="ignore", invalid="ignore"):  # folded points give NaN: dropped
        return _grid_samples(decomposition, piece, count)


def _grid_samples(decomposition, piece: Piece, count: int) -> list[np.ndarray]:
    values, case = decomposition.values, decomposition.case
    grid = np.linspace(-np.pi, np.pi, count)
    if piece.kind == "fibre":
        runs = []
        signs = (1, -1) if piece.sheet is not None and piece.sheet.kind == "both" else (1,)
        for sign in signs:
            cs = configuration_cs(piece, values, case, (grid,), NUMPY)
            if sign < 0:
                index = 7 if piece.sheet.coordinate == "s4" else 6
                cs[index] = -cs[index]
            runs += _real_runs(cs)
        return runs
    if piece.kind == "point":
        return _real_runs(configuration_cs(piece, values, case, (grid,), NUMPY))
    if piece.kind in ("surface", "sweep", "torus"):
        coarse = np.linspace(-np.pi, np.pi, 49)
        runs = []
        signs = (1, -1) if piece.sheet is not None and piece.sheet.kind == "both" else (1,)
        for t in coarse:
            fixed = np.full_like(coarse, t)
            for params in ((fixed, coarse), (coarse, fixed)):  # runs along each free angle
                cs = configuration_cs(piece, values, case, params, NUMPY)
                for sign in signs:
                    if sign < 0:
                        cs = _other_root(decomposition, piece, cs)
                    runs += _real_runs(cs)
        return runs
    raise ValueError(f"grid samples are for fibres, points and 2-DOF pieces, not {piece.kind}")


def _other_root(decomposition, piece: Piece, cs: list) -> list:
    """The configuration with the other square root of theta_4 over the same base points
    (a non-split sheet), theta_3 recomputed."""
    values = decomposition.values
    c1, s1, c2, s2, _, _, c4, s4 = cs
    if piece.sheet.coordinate == "s4":
        s4 = -s4
    else:
        c4 = -c4
    c3, s3 = theta3_from(frame2_point(values, c1, s1, c2, s2), subchain_point(values, c4, s4))
    return [c1, s1, c2, s2, c3, s3, c4, s4]


def _real_runs(cs) -> list[np.ndarray]:
    cs = np.stack([np.asarray(x, dtype=complex) for x in np.broadcast_arrays(*cs)], axis=-1)
    real = np.all(np.abs(cs.imag) <= REAL_ROOT, axis=-1) & np.all(np.isfinite(cs), axis=-1)
    theta = np.arctan2(cs.real[..., 1::2], cs.real[..., 0::2])
    return _runs(wrap_angle(theta), real)


def sample_pieces(
    decomposition: StructuredDecomposition,
    branches: BranchSet,
    *,
    tolerance: float = CLOSURE_TOLERANCE,
) -> dict[tuple[int, int], PieceSamples]:
    """Real samples of every piece, each closing the loop to ``tolerance`` x length scale.

    Returns
    -------
    dict
        Key (component index, piece index) to `PieceSamples` (no runs: no real point found).
    """
    mechanism = decomposition.mechanism
    limit = tolerance * mechanism.length_scale
    curve_runs = assign_branch_samples(decomposition, branches)
    out = {}
    for key, piece in piece_keys(decomposition):
        if not piece.is_real:
            runs = []
        elif piece.kind == "curve":
            runs = curve_runs[key]
        else:
            runs = grid_samples(decomposition, piece)
        kept, worst = [], 0.0
        for run in runs:
            residual = loop_residual(mechanism, run)
            good = residual <= limit
            for part in _runs(run, good):
                kept.append(part)
            if good.any():
                worst = max(worst, float(residual[good].max()))
        out[key] = PieceSamples(key=key, runs=tuple(kept), residual=worst)
    return out
