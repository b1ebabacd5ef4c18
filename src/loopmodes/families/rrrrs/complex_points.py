"""Random complex points of the pieces of a structured decomposition, and the check that
they close the loop (forward kinematics from the D-H table, independent of the route's
formulas)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from loopmodes.errors import AnalysisError
from loopmodes.families.rrrrs.decomposition import Component, reindex
from loopmodes.families.rrrrs.pieces import LIFTED_KINDS, NUMPY, Piece, configuration_cs
from loopmodes.families.rrrrs.subchain import subchain_point
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import DIVISOR_FLOOR

if TYPE_CHECKING:  # pragma: no cover
    from loopmodes.families.rrrrs.decomposition import StructuredDecomposition

_CLOSES = 1e-6
"""Largest closure residual (relative to the length scale) of a complex sample of a piece."""
_FOLDED_ARM_SQUARED = 1e-9
"""|w_xy|^2 at most this times the length scale squared: the sample is folded."""

VERIFY_SAMPLES = 4
"""Random complex points per piece at which each piece is checked to close the loop."""


def verified(draft: StructuredDecomposition) -> tuple[tuple[Component, ...], tuple[str, ...]]:
    """Keep the pieces whose random complex points close the loop (forward kinematics).

    A base point can satisfy the necessary conditions while its lift is empty over the
    complex numbers: where S seen from frame 2 is at O_2 and the sub-chain would need an
    isotropic vector (w_x^2 + w_y^2 = 0, w != 0) to reach it. Such pieces are dropped.
    So are lifted pieces along which the sub-chain stays folded (w_x = w_y = 0 at every
    point): theta_3 is free there, and a theta_3-free component (a sweep) contains them.
    """
    rng = np.random.default_rng(20181)
    scale = draft.mechanism.length_scale
    limit = _CLOSES * scale
    kept, notes = [], []
    for component in draft.components:
        pieces, folded = [], 0
        for piece in component.pieces:
            cs = sample_piece(draft, piece, rng, VERIFY_SAMPLES)
            with np.errstate(all="ignore"):
                residual = closure_residual(draft.mechanism, cs)
                w = subchain_point(draft.values, cs[:, 6], cs[:, 7])
                arm = np.abs(w[0] * w[0] + w[1] * w[1])
            if piece.kind in LIFTED_KINDS and np.all(arm <= _FOLDED_ARM_SQUARED * scale * scale):
                folded += 1
            elif np.all(np.isfinite(residual)) and residual.max() <= limit:
                pieces.append(piece)
        if folded and not pieces:
            notes.append(
                f"left out {component}: the sub-chain stays folded onto the axis of joint 3 "
                "along it, so theta3 is free there and a theta3-free component contains it"
            )
            continue
        if len(pieces) == len(component.pieces):
            kept.append(component)
        elif pieces:
            raise AnalysisError(
                "internal error: conjugate pieces of one component differ in closing the loop"
            )
        else:
            notes.append(
                f"dropped {component}: its base points satisfy the necessary conditions but "
                "no configuration lies over them (checked at random complex points)"
            )
    return tuple(reindex(c, k) for k, c in enumerate(kept)), tuple(notes)


def sample_piece(
    decomposition: StructuredDecomposition, piece: Piece, rng: np.random.Generator, count: int
) -> np.ndarray:
    """Random complex points of a piece, trigonometric coordinates, shape (count, 8)."""
    with np.errstate(divide="ignore", invalid="ignore"):  # a folded point gives NaN
        return _sample_piece(decomposition, piece, rng, count)


def _sample_piece(decomposition, piece: Piece, rng, count: int) -> np.ndarray:
    values, case = decomposition.values, decomposition.case
    # imaginary parts of moderate size keep |cos|, |sin| (and rounding errors) small
    z = rng.normal(size=(count, 2)) + 0.5j * rng.normal(size=(count, 2))
    if piece.kind == "curve":
        rows = []
        for t1 in z[:, 0]:
            if piece.theta2 is not None:
                t2 = piece.theta2.value
            elif piece.curve.degree_t == 0:
                raise AnalysisError("internal error: curve without theta2")
            else:
                t2 = _some_root(piece.curve.theta2_polynomial(t1, NUMPY), rng)
            rows.append(
                [complex(x) for x in configuration_cs(piece, values, case, (t1, t2), NUMPY)]
            )
        return np.array(rows)
    if piece.kind in ("fibre", "point"):
        cs = configuration_cs(piece, values, case, (z[:, 1],), NUMPY)
    else:
        cs = configuration_cs(piece, values, case, (z[:, 0], z[:, 1]), NUMPY)
    return np.stack([np.broadcast_to(np.asarray(x, dtype=complex), (count,)) for x in cs], axis=-1)


def _some_root(coeffs, rng) -> complex:
    """theta_2 of a random root of the form sum b_k T1^k T0^(d-k) (T = oo: pi)."""
    coeffs = np.asarray(coeffs, dtype=complex)
    nonzero = np.flatnonzero(np.abs(coeffs) > DIVISOR_FLOOR)
    top = int(nonzero.max()) if len(nonzero) else 0
    if top == 0:
        return complex(np.pi)
    roots = np.roots(coeffs[: top + 1][::-1])
    return complex(2 * np.arctan(roots[rng.integers(len(roots))]))


def closure_residual(mechanism: Mechanism, cs: np.ndarray) -> np.ndarray:
    """|O_4 - S| at points in trigonometric coordinates (complex allowed), shape (...).

    Computed from the D-H table directly (complex conjugate modulus), independently of the
    structured formulas.
    """
    dh = mechanism.dh
    c = [cs[..., 2 * i] for i in range(4)]
    s = [cs[..., 2 * i + 1] for i in range(4)]
    x = y = z = 0
    for i in range(3, -1, -1):
        p, q = dh.cos_alpha[i], dh.sin_alpha[i]
        y, z = p * y - q * z, q * y + p * z + dh.d[i]
        x = x + dh.a[i]
        x, y = c[i] * x - s[i] * y, s[i] * x + c[i] * y
    dx, dy, dz = x - dh.center[0], y - dh.center[1], z - dh.center[2]
    return np.sqrt(np.abs(dx) ** 2 + np.abs(dy) ** 2 + np.abs(dz) ** 2)
