"""A piece of the configuration set described for people: readable equations in the joint
angles, the real range of each joint, and sample configurations spread along it.
"""

from __future__ import annotations

import math

import numpy as np

from loopmodes.analysis.assembly import away_from, distances, farthest_points
from loopmodes.analysis.description import Description, angle_text, relation_text
from loopmodes.families.rrrrs.complex_points import sample_piece
from loopmodes.families.rrrrs.pieces import Piece
from loopmodes.families.rrrrs.sampling import PieceSamples
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import SAME_ANGLE

JOINTS = ("theta1", "theta2", "theta3", "theta4")
SAMPLES = 3
"""Sample configurations chosen per piece."""
_RELATION = 1e-8  # spread of e^(i angle) at complex points (exact lift) counted as constant
_RELATION_REAL = 1e-5  # the same at real samples (solver accuracy degrades near folds)


def readable_equations(decomposition, piece: Piece, points: np.ndarray, rng) -> Description:
    """Readable equations of a piece: constant joints, and constant sums and differences.

    A candidate holds when it is constant at every real sample (to 1e-5: the solver's
    accuracy next to folds) and at random complex points of the piece from its exact lift
    (to 1e-8); constants are written as rational multiples of pi where they are one to
    1e-9, fixed angles known exactly take their exact text. Relations are kept while they
    are independent; if they number fewer than the codimension, the base equation (and
    the sheet) completes them.

    Parameters
    ----------
    points : numpy.ndarray, shape (N, 4)
        Real samples of the piece, radians.
    """
    dof = piece.dimension
    complex_cs = sample_piece(decomposition, piece, rng, 12)
    z_complex = complex_cs[:, 0::2] + 1j * complex_cs[:, 1::2]  # e^(i theta), complex theta
    z_real = np.exp(1j * points)
    locked, locked_exact, rows, equations = {}, {}, [], []
    fixed = piece.fixed()
    for j, name in enumerate(JOINTS):
        if piece.kind == "surface" and j == 1:
            continue
        if not (_constant(z_real[:, j], _RELATION_REAL) and _constant(z_complex[:, j])):
            continue
        value = float(np.angle(np.mean(z_complex[:, j])))
        value = math.pi if value <= -math.pi + SAME_ANGLE else value
        text = fixed[j].text if j in fixed else angle_text(value)
        locked[name], locked_exact[name] = value, text
        rows.append(np.eye(4)[j])
        equations.append(f"{name} = {text}")
    free = tuple(n for n in JOINTS if n not in locked)
    for i, j in _pairs(free):
        a, b = JOINTS.index(i), JOINTS.index(j)
        for sign in (-1, 1):
            zr = z_real[:, b] * (z_real[:, a] ** sign)
            zc = z_complex[:, b] * (z_complex[:, a] ** sign)
            if not (_constant(zr, _RELATION_REAL) and _constant(zc)):
                continue
            row = np.eye(4)[b] + sign * np.eye(4)[a]
            if np.linalg.matrix_rank(np.array([*rows, row])) == len(rows):
                continue
            constant = float(np.angle(np.mean(zc)))  # exact lift: accurate to ~1e-14
            constant = math.pi if constant <= -math.pi + SAME_ANGLE else constant
            rows.append(row)
            equations.append(relation_text(i, j, sign, constant))
    notes: list[str] = []
    if len(rows) < 4 - dof:
        equations += _base_equations(piece)
        if len(rows) + (piece.curve is not None) < 4 - dof:
            notes.append(_lift_note(piece))
    return Description(tuple(equations), locked, locked_exact, free, tuple(notes))


def _lift_note(piece: Piece) -> str:
    """How theta_3 and theta_4 follow from the base point along a piece."""
    if piece.sheet is not None and piece.sheet.kind == "both":
        return (
            f"theta3 and theta4 follow from theta1 and theta2 up to the sign of "
            f"{piece.sheet.coordinate} (two roots of one irreducible piece, closed form)"
        )
    return "theta3 and theta4 follow uniquely from theta1 and theta2 (closed form)"


def thin(points: np.ndarray, limit: int = 2000) -> np.ndarray:
    return points[:: len(points) // limit + 1] if len(points) > limit else points


def with_meetings(samples: PieceSamples, key, meetings) -> list[np.ndarray]:
    """The piece's runs, with its transitions added where a run ends next to one (the
    exact meeting point closes the gap left where the samples stop short of it)."""
    runs = [r for r in samples.runs]
    for m in meetings:
        if key not in m.keys:
            continue
        point = m.theta[None, :]
        z = np.exp(1j * m.theta)
        for k, run in enumerate(runs):
            if np.linalg.norm(np.exp(1j * run[0]) - z) < 0.1:
                runs[k] = np.concatenate([point, run])
            elif np.linalg.norm(np.exp(1j * run[-1]) - z) < 0.1:
                runs[k] = np.concatenate([run, point])
    return runs


def spread_samples(
    mechanism: Mechanism, points: np.ndarray, others: list[np.ndarray], meetings
) -> list[np.ndarray]:
    """Up to SAMPLES configurations spread along the piece, away from transitions and
    from the other modes (so that the local test sees this mode alone).

    Parameters
    ----------
    mechanism : Mechanism
        The RRRRS (its chordal distances, `loopmodes.analysis.assembly.distances`).
    points : numpy.ndarray, shape (N, 4)
        Real samples of the piece, radians.
    others : list of numpy.ndarray, each shape (M, 4)
        Real samples of the other pieces.
    meetings : sequence of Meeting
        The transitions (``theta``, shape (4,)).

    Returns
    -------
    list of numpy.ndarray, each shape (4,)
        In lexicographic order of the angles.
    """
    points = thin(points, 400)
    special = [m.theta for m in meetings] + [thin(o, 200) for o in others]
    avoid = np.concatenate([np.atleast_2d(x) for x in special]) if special else points[:0]
    candidates = away_from(mechanism, points, avoid, SAMPLES)
    # farthest-point sampling, from the candidate farthest from every transition
    first = 0
    if meetings:
        transitions = np.array([m.theta for m in meetings])
        first = int(np.argmax(distances(mechanism, candidates, transitions).min(1)))
    picked = farthest_points(mechanism, candidates, first, SAMPLES)
    return [candidates[i] for i in sorted(picked, key=lambda i: tuple(candidates[i]))]


def _constant(z: np.ndarray, tolerance: float = _RELATION) -> bool:
    return bool(np.max(np.abs(z - z[0])) <= tolerance * max(1.0, float(np.abs(z[0]))))


def _pairs(free):
    return [(a, b) for k, a in enumerate(free) for b in free[k + 1 :]]


def _base_equations(piece: Piece) -> list[str]:
    out = ["theta1, theta2 free (every pair closes the loop)"] if piece.kind == "torus" else []
    if piece.curve is not None and piece.theta2 is None:
        out.append(f"{piece.curve.text}, u = tan(theta1/2), T = tan(theta2/2)")
    if piece.sheet is not None and piece.sheet.text:
        out.append(piece.sheet.text)
    return out
