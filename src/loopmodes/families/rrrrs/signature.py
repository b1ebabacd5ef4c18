"""The mode signature of an RRRRS, and nothing more: what a sweep needs of its modes
(`loopmodes.analysis.signature.Signature`).

`find_modes` spends most of its time on what a report shows and a signature does not
need: continuous branches of theta_2(theta_1) traced with event refinement (0.35-0.85 s),
readable equations, joint ranges, and the local mobility test at a dozen samples per
mode (0.07-1 s). A signature needs, per piece of the structured decomposition, only
whether it has a real point, and the number of real meetings of those pieces:

- curve pieces: every real configuration at 2048 input angles (`solve`, vectorised,
  about 1 ms), each assigned to the curve pieces it lies on (`piece_residual`, as
  `find_modes` assigns branch samples), leaving out configurations where the sub-chain
  beyond joint 2 is folded (theta_3 is free there, so they prove nothing about a curve);
- fibre, point and surface pieces: their closed-form lift on a grid (`grid_samples`);
- every witness closes the loop to ``CLOSURE_TOLERANCE`` x length scale by forward kinematics;
- transitions: `find_meetings` on the pieces with real points (exact candidates).

The DOF of a mode is its piece's dimension, as in `find_modes`.
"""

from __future__ import annotations

import numpy as np

from loopmodes.analysis.signature import Signature
from loopmodes.families.rrrrs.decomposition import StructuredDecomposition
from loopmodes.families.rrrrs.sampling import (
    FOLDED,
    folded_pieces,
    grid_samples,
    piece_keys,
    piece_residual,
)
from loopmodes.families.rrrrs.solver import solve
from loopmodes.families.rrrrs.structured import structured_decomposition
from loopmodes.families.rrrrs.subchain import subchain_point
from loopmodes.families.rrrrs.transitions import find_meetings
from loopmodes.families.rrrrs.vanishing import VanishingPoint, VanishingSet
from loopmodes.kinematics.forward import loop_residual
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import CLOSURE_TOLERANCE, MEMBERSHIP

GRID = 2048
"""Input angles at which curve pieces are searched for real configurations."""


def rrrrs_signature(mechanism: Mechanism) -> Signature:
    """The mode signature of an RRRRS loop by the structured route.

    Raises
    ------
    InputError
        If the mechanism is not an RRRRS.
    StructuredUnsupported
        If the structured route does not treat the architecture.
    """
    decomposition = structured_decomposition(mechanism, describe=False)
    real, residual = real_pieces(decomposition)
    meetings = find_meetings(decomposition, real)
    pieces = dict(piece_keys(decomposition))
    dimensions = sorted((pieces[key].dimension for key in real), reverse=True)
    residual = max([residual, *(m.residual for m in meetings)])
    return Signature(
        dofs=tuple(d for d in dimensions if d > 0),
        isolated=sum(1 for d in dimensions if d == 0),
        transitions=len(meetings),
        residual=float(residual),
        length_scale=mechanism.length_scale,
        notes=tuple(decomposition.notes),
        route=decomposition.route,
    )


def real_pieces(
    decomposition: StructuredDecomposition, *, grid: int = GRID
) -> tuple[list[tuple[int, int]], float]:
    """Keys of the pieces with a real configuration, and the witnesses' largest residual.

    Parameters
    ----------
    decomposition : StructuredDecomposition
    grid : int
        Input angles searched for real points of curve pieces.

    Returns
    -------
    keys : list of (int, int)
        (component index, piece index) of each piece with real points, in piece order.
    residual : float
        Largest loop residual of the witness configurations kept (length units).
    """
    mechanism = decomposition.mechanism
    limit = CLOSURE_TOLERANCE * mechanism.length_scale
    keys = piece_keys(decomposition)
    curves = _curve_configurations(decomposition, keys)
    real, worst = [], 0.0
    for key, piece in keys:
        if not piece.is_real:
            continue
        if piece.kind == "curve":
            points = curves[piece_residual(decomposition, piece, curves) <= MEMBERSHIP]
        else:
            runs = grid_samples(decomposition, piece)
            points = np.concatenate(runs) if runs else np.zeros((0, 4))
        residual = loop_residual(mechanism, points) if len(points) else np.zeros(0)
        good = residual <= limit
        if good.any():
            real.append(key)
            worst = max(worst, float(residual[good].max()))
    return real, worst


def _curve_configurations(decomposition: StructuredDecomposition, keys) -> np.ndarray:
    """Real configurations at `GRID` input angles with the sub-chain unfolded, (N, 4)."""
    mechanism = decomposition.mechanism
    if not any(p.kind == "curve" for _, p in keys):
        return np.zeros((0, 4))
    free = [float(p.theta1.real) for p in folded_pieces(decomposition)]
    vanishing = VanishingSet(
        points=tuple(
            VanishingPoint(theta1=t, exact=None, u_exact=None, multiplicity=0) for t in free
        ),
        everywhere=False,
        method="structured",
    )
    step = 2 * np.pi / GRID
    theta1 = -np.pi + step * ((3 - np.sqrt(5)) / 2 + np.arange(GRID))  # off the nice angles
    configurations = solve(mechanism, theta1, vanishing=vanishing, workers=1).all_configurations()
    w = subchain_point(
        decomposition.values, np.cos(configurations[:, 3]), np.sin(configurations[:, 3])
    )
    unfolded = np.hypot(w[0], w[1]) >= FOLDED * mechanism.length_scale
    return configurations[unfolded]
