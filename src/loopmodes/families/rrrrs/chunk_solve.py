"""One chunk of input angles solved: candidates from the QME roots and the degenerate
cases, completed to configurations, polished where needed, checked by forward kinematics,
de-duplicated and packed into `Solutions` rows; free fibres sampled where every QME
coefficient vanishes."""

from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass, field

import numpy as np

from loopmodes.families.rrrrs.candidates import (
    largest_magnitude,
    theta2_from_quartic,
    theta2_theta4_planar,
    theta3_rotation,
    theta4_from_forms,
    theta4_planar,
)
from loopmodes.families.rrrrs.polish import newton_polish
from loopmodes.families.rrrrs.qme import (
    ReducedForms,
    quartic_from_trig,
    reduced_forms,
    s_in_frame1,
    trig_coefficients,
)
from loopmodes.families.rrrrs.solutions import (
    FIBRE_SAMPLES,
    FIBRE_SLOTS,
    MAX_SOLUTIONS,
    Solutions,
    SolverSetup,
    allocate,
)
from loopmodes.families.rrrrs.vanishing import (
    wrap_angle,
)
from loopmodes.kinematics.forward import end_position_joints
from loopmodes.tolerance import (
    DUPLICATE_SOLUTION,
    NEGLIGIBLE_COEFFICIENT,
    POLISH_GOAL,
)

POLISH_ABOVE = 1e-11  # relative residual above which a candidate is polished


_FIBRE_GRID = 64  # theta_2 values tried where the QME vanishes


_DEFER_AT_MOST = 16  # polishing is deferred for at most one input angle in this many


_NEAR_VANISHING = 1e-8
"""|sin(theta_1 - value)| at most this: theta_1 is at a vanishing angle."""


@dataclass
class _Candidates:
    """The valid candidates of one chunk of n input angles, listed by k, then by j.

    Attributes
    ----------
    kind : numpy.ndarray of int, shape (m,)
        Candidate number k (0 <= k < C: 4 per generator), non-decreasing.
    row : numpy.ndarray of int, shape (m,)
        Input angle j of each candidate (0 <= j < n), increasing within each k.
    c1, s1, c2, s2, c3, s3, c4, s4 : numpy.ndarray, shape (m,)
        Cosines and sines of the joint angles (theta_3 filled by `_complete`).
    folded : numpy.ndarray of bool, shape (m,)
        theta_3 is free (filled by `_complete`).
    residual : numpy.ndarray, shape (m,)
        Forward-kinematics residual |O_4 - S|, length units (filled by `_complete`).
    """

    kind: np.ndarray
    row: np.ndarray
    c1: np.ndarray
    s1: np.ndarray
    c2: np.ndarray
    s2: np.ndarray
    c4: np.ndarray
    s4: np.ndarray
    c3: np.ndarray = field(default_factory=lambda: np.zeros(0))
    s3: np.ndarray = field(default_factory=lambda: np.zeros(0))
    folded: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    residual: np.ndarray = field(default_factory=lambda: np.zeros(0))


def solve_chunk(
    setup: SolverSetup,
    theta1: np.ndarray,
    theta2: np.ndarray | None = None,
    out: Solutions | None = None,
    defer: list[np.ndarray] | None = None,
) -> Solutions:
    """Solve one chunk of input angles (or complete given theta_2 pairs).

    With ``defer`` (a list), input angles with candidates to polish are not polished when
    they are few (at most one in `_DEFER_AT_MOST` of the chunk): their row indices are
    appended to ``defer`` and their rows are left unpolished, for the caller to solve
    them again together with those of other chunks (`fill_range`).
    """
    v = setup.values
    n = len(theta1)
    c1, s1 = np.cos(theta1), np.sin(theta1)
    forms = ReducedForms(*(_column(x, n) for x in vars(reduced_forms(v, c1, s1)).values()))
    trig = [_column(x, n) for x in trig_coefficients(v, forms)]
    phi = [_column(x, n) for x in quartic_from_trig(*trig)]
    scale = largest_magnitude(phi)
    blocks = [
        _candidates(setup, generator, forms, trig, phi, scale, theta2)
        for generator in setup.generators
    ]
    cand = _collect(blocks, c1, s1)
    cand.c3, cand.s3, cand.folded, cand.residual = _complete(
        setup, cand.c1, cand.s1, cand.c2, cand.s2, cand.c4, cand.s4
    )
    polished = ~(cand.residual <= POLISH_ABOVE * setup.length_scale)
    if polished.any() and defer is not None:
        rows = np.unique(cand.row[polished])
        if len(rows) * _DEFER_AT_MOST <= n:
            defer.append(rows)
            polished[:] = False
    if polished.any():
        _polish(setup, theta1, theta2 is None, np.flatnonzero(polished), cand)
    valid = cand.residual <= setup.tolerance * setup.length_scale
    if len(blocks) == 1:
        rows = np.zeros(n, dtype=bool)
        rows[cand.row[polished]] = True
    else:
        rows = np.ones(n, dtype=bool)
    if rows.any():
        _drop_duplicates(valid, rows, cand, 4 * len(blocks), setup.length_scale)
    free = np.zeros(n, dtype=bool)
    if theta2 is None:
        vanish = _vanishes(setup, theta1, c1, s1) | (
            scale <= NEGLIGIBLE_COEFFICIENT * setup.phi_scale
        )
        if vanish.any():
            rows = np.flatnonzero(vanish)
            closing = _fibre_grid(setup, theta1[rows])[1].count.reshape(len(rows), -1)
            free[rows] = (closing > 0).sum(axis=1) >= 2
            valid &= ~free[cand.row]
    return _pack(setup, theta1, cand, valid, free, phi, 4 * len(blocks), out)


def _column(x, n: int) -> np.ndarray:
    """``x`` (an array of shape (n,) or a number) as an array of shape (n,)."""
    if isinstance(x, np.ndarray) and x.shape == (n,):
        return x
    return np.broadcast_to(x, (n,))


def _candidates(setup: SolverSetup, generator: str, forms, trig, phi, scale, theta2):
    """The valid candidates of one generator at n input angles.

    Returns
    -------
    kind, row : numpy.ndarray of int, shape (m,)
        Candidate number (0..3) and input angle of each, listed by kind, then by row.
    c2, s2, c4, s4 : numpy.ndarray, shape (m,)
    """
    v = setup.values
    n = len(trig[0])
    seeds = generator != setup.case
    if generator == "quartic":
        if theta2 is None:
            kind, row, c2, s2 = theta2_from_quartic(trig, phi, setup.phi_scale, scale)
            forms = ReducedForms(*(x[row] for x in vars(forms).values()))
        else:
            kind, row = np.zeros(n, dtype=np.intp), np.arange(n)
            c2, s2 = np.cos(theta2), np.sin(theta2)
        c4, s4 = theta4_from_forms(v, forms, c2, s2)
        return kind, row, c2, s2, c4, s4
    if theta2 is None:
        c2, s2, c4, s4, valid = theta2_theta4_planar(v, forms, generator, seeds=seeds)
    else:
        c2 = np.broadcast_to(np.cos(theta2), (4, n))
        s2 = np.broadcast_to(np.sin(theta2), (4, n))
        c4, s4, valid = theta4_planar(v, forms, generator, c2, s2, seeds=seeds)
        valid[2:] = False
    rows = [np.flatnonzero(valid[k]) for k in range(4)]
    kind = np.repeat(np.arange(4), [len(x) for x in rows])
    values = [np.concatenate([x[k, j] for k, j in enumerate(rows)]) for x in (c2, s2, c4, s4)]
    return kind, np.concatenate(rows), *values


def _collect(blocks, c1: np.ndarray, s1: np.ndarray) -> _Candidates:
    """The candidates of all generators (`_candidates`) as one `_Candidates`; those of
    generator b are numbered 4 b to 4 b + 3. theta_1's cosine and sine of each, from the
    (n,) arrays ``c1``, ``s1``."""
    if len(blocks) == 1:
        kind, row, c2, s2, c4, s4 = blocks[0]
    else:
        parts = [(b[0] + 4 * number, *b[1:]) for number, b in enumerate(blocks)]
        kind, row, c2, s2, c4, s4 = (np.concatenate(x) for x in zip(*parts, strict=True))
    return _Candidates(kind, row, c1[row], s1[row], c2, s2, c4, s4)


def _complete(setup: SolverSetup, c1, s1, c2, s2, c4, s4):
    """theta_3 by rotation and the forward-kinematics residual.

    Parameters
    ----------
    setup : SolverSetup
    c1, s1, c2, s2, c4, s4 : numpy.ndarray, shape (m,)
        Cosines and sines of theta_1, theta_2 and theta_4 of m candidates.

    Returns
    -------
    c3, s3 : numpy.ndarray, shape (m,)
    folded : numpy.ndarray of bool, shape (m,)
        theta_3 is free (0 is given).
    residual : numpy.ndarray, shape (m,)
        |O_4 - S| by forward kinematics, length units.
    """
    v = setup.values
    xt, yt, zt = s_in_frame1(v, c1, s1)
    c3, s3, folded = theta3_rotation(v, xt, yt, zt, c2, s2, c4, s4, setup.length_scale)
    position = end_position_joints(setup.dh, [c1, c2, c3, c4], [s1, s2, s3, s4])
    x, y, z = (position[k] - setup.dh.center[k] for k in range(3))
    return c3, s3, folded, np.sqrt(x * x + y * y + z * z)


def _polish(setup, theta1, theta2_moves, where, cand: _Candidates) -> None:
    """Newton-polish the candidates ``where`` (indices into ``cand``), in place."""
    theta = np.stack(
        [
            theta1[cand.row[where]],
            np.arctan2(cand.s2[where], cand.c2[where]),
            np.arctan2(cand.s3[where], cand.c3[where]),
            np.arctan2(cand.s4[where], cand.c4[where]),
        ]
    )
    theta, _ = newton_polish(
        setup.values,
        theta,
        free=(False, theta2_moves, True, True),
        target=POLISH_ABOVE * setup.length_scale,
        good_enough=POLISH_GOAL * setup.tolerance * setup.length_scale,
    )
    cos, sin = np.cos(theta), np.sin(theta)
    # theta_3 again by rotation: the best theta_3 for the polished theta_2 and theta_4.
    done = _complete(setup, cos[0], sin[0], cos[1], sin[1], cos[3], sin[3])
    cand.c2[where], cand.s2[where] = cos[1], sin[1]
    cand.c4[where], cand.s4[where] = cos[3], sin[3]
    cand.c3[where], cand.s3[where], cand.folded[where], cand.residual[where] = done


def _drop_duplicates(valid, rows, cand: _Candidates, count: int, length_scale: float):
    """Keep one of the valid candidates that are one configuration (``valid`` in place).

    Two candidates are one when every joint agrees to `DUPLICATE_SOLUTION` rad, or to ten times
    their spread: at a double root a residual r leaves the angles uncertain by about
    sqrt(r / length scale). Of coinciding candidates the one with the lowest candidate
    number k is kept.

    Parameters
    ----------
    valid : numpy.ndarray of bool, shape (m,)
    rows : numpy.ndarray of bool, shape (n,)
        Input angles to check.
    cand : _Candidates
    count : int
        Candidates per input angle, C.
    length_scale : float
    """
    where = np.flatnonzero(rows[cand.row] & valid)
    column = (np.cumsum(rows) - 1)[cand.row[where]]
    width = int(rows.sum())
    # the candidates of those rows as (C, width) tables
    flat = cand.kind[where] * width + column
    ok = np.zeros((count, width), dtype=bool)
    ok.ravel()[flat] = True

    def table(values, empty=0.0):
        out = np.full((count, width), empty, dtype=values.dtype)
        out.ravel()[flat] = values[where]
        return out

    fold = table(cand.folded, False)
    spread = table(np.sqrt(cand.residual / length_scale))
    cs = [(table(cand.c2), table(cand.s2)), (table(cand.c3), table(cand.s3))]
    cs.append((table(cand.c4), table(cand.s4)))
    for a in range(count):
        for b in range(a + 1, count):
            both = ok[a] & ok[b]
            if not both.any():
                continue
            same = both
            limit = np.maximum(DUPLICATE_SOLUTION, 10 * np.maximum(spread[a], spread[b])) ** 2
            for joint, (c, s) in enumerate(cs):
                chord = (c[a] - c[b]) ** 2 + (s[a] - s[b]) ** 2 <= limit
                if joint == 1:  # theta_3: arbitrary where folded
                    chord |= fold[a] & fold[b]
                same = same & chord
            ok[b] &= ~same
    valid[where] = ok.ravel()[flat]


def _vanishes(setup: SolverSetup, theta1, c1, s1) -> np.ndarray:
    """``setup.vanishing.contains(theta1)``, tested only near the vanishing angles.

    |sin(theta_1 - value)| <= 1e-8 holds wherever theta_1 is within 1e-9 rad of
    ``value`` (the default tolerance of `contains`), so the exact test (with a remainder,
    several times as costly) is run only on those input angles.

    Parameters
    ----------
    setup : SolverSetup
    theta1, c1, s1 : numpy.ndarray, shape (n,)
        Input angles and their cosines and sines.

    Returns
    -------
    numpy.ndarray of bool, shape (n,)
    """
    vanishing = setup.vanishing
    if vanishing.everywhere or not vanishing.points:
        return vanishing.contains(theta1)
    near = np.zeros(len(theta1), dtype=bool)
    for value in vanishing.theta1:
        near |= np.abs(s1 * np.cos(value) - c1 * np.sin(value)) <= _NEAR_VANISHING
    where = np.flatnonzero(near)
    mask = np.zeros(len(theta1), dtype=bool)
    mask[where] = vanishing.contains(theta1[where])
    return mask


def _fibre_grid(setup: SolverSetup, theta1: np.ndarray) -> tuple[np.ndarray, Solutions]:
    """Complete a grid of theta_2 at each input angle (where theta_2 may be free).

    Returns
    -------
    grid : numpy.ndarray, shape (G,)
        theta_2 values, radians.
    solutions : Solutions
        Of the M * G pairs, input angle major.
    """
    grid = -np.pi + 2 * np.pi * (np.arange(_FIBRE_GRID) + 0.5) / _FIBRE_GRID
    pairs1 = np.repeat(theta1, len(grid))
    pairs2 = np.tile(grid, len(theta1))
    return grid, solve_chunk(setup, pairs1, pairs2)


def with_fibres(setup: SolverSetup, solutions: Solutions) -> Solutions:
    """``solutions`` with verified sample configurations on every free fibre.

    At each sample with ``theta2_free``, up to `FIBRE_SAMPLES` theta_2 spread evenly
    over those of a grid where the loop closes are completed (`complete`).
    """
    rows = np.flatnonzero(solutions.theta2_free)
    if not len(rows):
        return solutions
    grid, done = _fibre_grid(setup, solutions.theta1[rows])
    samples = np.full((len(rows), FIBRE_SLOTS, 4), np.nan)
    residual = np.full((len(rows), FIBRE_SLOTS), np.nan)
    folded = np.zeros((len(rows), FIBRE_SLOTS), dtype=bool)
    counts = np.zeros(len(rows), dtype=np.int64)
    for m in range(len(rows)):
        closing = np.flatnonzero(done.count[m * len(grid) : (m + 1) * len(grid)])
        if not len(closing):
            continue
        spread = np.unique(np.linspace(0, len(closing) - 1, FIBRE_SAMPLES).round().astype(int))
        for g in closing[spread]:
            row = m * len(grid) + g
            take = min(int(done.count[row]), FIBRE_SLOTS - counts[m])
            slots = slice(counts[m], counts[m] + take)
            samples[m, slots] = done.theta[row, :take]
            residual[m, slots] = done.residual[row, :take]
            folded[m, slots] = done.theta3_free[row, :take]
            counts[m] += take
    return dataclasses.replace(
        solutions,
        fibre_rows=rows,
        fibre_samples=samples,
        fibre_residual=residual,
        fibre_count=counts,
        fibre_theta3_free=folded,
    )


def _pack(setup, theta1, cand: _Candidates, valid, free, phi, count: int, out=None):
    """The configurations of each input angle as rows of `Solutions`, shape (n, 4, 4).

    Of the C candidates per input angle the first `MAX_SOLUTIONS` valid ones, in
    candidate order, are kept (an RRRRS has at most four isolated configurations at one
    theta_1); rows are padded with NaN. With ``out`` (a `Solutions` of preallocated
    arrays) the results are written there.

    Parameters
    ----------
    setup : SolverSetup
    theta1 : numpy.ndarray, shape (n,)
    cand : _Candidates
        With m candidates.
    valid : numpy.ndarray of bool, shape (m,)
        Verified and not a duplicate.
    free : numpy.ndarray of bool, shape (n,)
        theta_2 is free.
    phi : sequence of 5 arrays, shape (n,)
    count : int
        Candidates per input angle, C.
    out : Solutions, optional
    """
    n = len(theta1)
    if out is None:
        out = allocate(theta1, setup)
    kept = np.flatnonzero(valid)
    row = cand.row[kept]
    # slot of each kept candidate: the number of kept ones of lower k at its input angle
    # (the candidates are listed by k, each input angle at most once per k)
    bounds = np.searchsorted(cand.kind[kept], np.arange(count + 1))
    below = np.zeros(n, dtype=np.int64)
    slot = np.empty(len(kept), dtype=np.int64)
    for lo, hi in itertools.pairwise(bounds):
        part = row[lo:hi]
        slot[lo:hi] = below[part]
        below[part] += 1
    np.minimum(below, MAX_SOLUTIONS, out=out.count)
    if count > MAX_SOLUTIONS:
        fits = np.flatnonzero(slot < MAX_SOLUTIONS)
        kept, row, slot = kept[fits], row[fits], slot[fits]
    at = row * MAX_SOLUTIONS + slot  # row-major index into the (n, 4) table of slots
    # The output arrays are C-contiguous (`allocate`, `row_slice`): reshape gives views.
    theta = out.theta.reshape(-1, 4)
    theta.fill(np.nan)
    theta[:, 0][at] = _in_range(theta1)[row]
    for k, (c, s) in enumerate(((cand.c2, cand.s2), (cand.c3, cand.s3), (cand.c4, cand.s4))):
        theta[:, k + 1][at] = _angle(c, s)[kept]  # (nearly all candidates are kept)
    residual = out.residual.reshape(-1)
    residual.fill(np.nan)
    residual[at] = cand.residual[kept]
    folded = out.theta3_free.reshape(-1)
    folded.fill(False)
    folded[at] = cand.folded[kept]
    out.theta2_free[:] = free
    np.stack(phi, axis=-1, out=out.coefficients)
    return out


def _angle(c: np.ndarray, s: np.ndarray) -> np.ndarray:
    """The angle in (-pi, pi] of a unit vector (c, s): ``arctan2(s, c)`` in less time.

    From the half-angle tangent ``s / (1 + |c|)`` of the vector (c >= 0) or of its
    opposite (c < 0), which is at most 1 in magnitude: one arctan, about 60 % of the time
    of arctan2 (the angles are the most expensive step of `_pack`), to 1 ulp of pi. For a
    vector of length 1 + e the angle is off by about e; every (cos, sin) pair of the
    solver has length 1 up to rounding.

    Parameters
    ----------
    c, s : numpy.ndarray, shape (m,)

    Returns
    -------
    numpy.ndarray, shape (m,)
    """
    half = np.arctan(s / (1 + np.abs(c)))
    back = (c < 0).astype(float)  # 1 where the opposite vector's angle is used
    # +-2 half exactly, then +-pi added in one rounding (blends: np.where is slower)
    angle = (half + half) * (1 - 2 * back)
    angle += np.copysign(np.pi, s) * back
    angle[angle == -np.pi] = np.pi  # (-1, -0.0) gives -pi
    return angle


def _in_range(theta1: np.ndarray) -> np.ndarray:
    """theta1 in (-pi, pi]; unchanged (no copy) when it already is."""
    if np.all((theta1 > -np.pi) & (theta1 <= np.pi)):
        return theta1
    return wrap_angle(theta1)
