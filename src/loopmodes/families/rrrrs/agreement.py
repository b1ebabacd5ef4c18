"""Do the structured route and Singular find the same components, and the same real pieces?

Each structured component is sampled at random complex points (every piece of it); the
generators of a Singular component (a minimal prime over the same field) vanish at all of
them exactly when the structured component lies in it. Both are irreducible over that
field, so containment with equal dimension is equality; the routes agree on components
when this pairs them one to one.

A prime irreducible over Q (or Q(w)) may split over the complex numbers into several
absolutely irreducible components, each a mode of its own where real (two real curves
that are conjugate over Q(sqrt d), or two elbows over conjugate input angles). Given the
absolute components of each prime (`loopmodes.algebra.absolute`), the pieces are compared
as well: every structured piece must lie in exactly one absolute component of its prime,
one to one, and every piece with real configurations (a mode) in one that is defined over
the reals; its real samples must lie on it too.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from loopmodes.algebra.absolute import AbsoluteComponent
from loopmodes.algebra.decompose import Component as SingularComponent
from loopmodes.families.rrrrs.complex_points import sample_piece
from loopmodes.families.rrrrs.decomposition import StructuredDecomposition

AGREEMENT_TOLERANCE = 1e-8
"""Largest relative residual of a generator at a sample point counted as zero."""

_ON_PART = 1e-6
"""Largest residual of a part's equations at the real samples of a piece it is real on."""


@dataclass(frozen=True)
class Agreement:
    """How the components (and pieces) of the two routes pair up.

    Attributes
    ----------
    pairs : tuple of (int, int)
        (structured index, Singular index) for each structured component lying in a
        Singular component of the same dimension.
    unmatched_structured, unmatched_singular : tuple of int
    worst_residual : float
        Largest relative generator residual over the matched pairs.
    samples : int
        Random complex points per piece.
    piece_pairs : tuple of ((int, int), (int, int))
        ((component, piece), (Singular index, absolute index)) for each structured piece
        lying in one absolute component; empty if absolute components were not given.
    unmatched_pieces : tuple of (int, int)
        Structured pieces in no absolute component of their prime, or in several.
    unmatched_absolute : tuple of (int, int)
        Absolute components of matched primes that no piece lies in.
    unreal_modes : tuple of (int, int)
        Pieces with real configurations whose absolute component is not defined over
        the reals, or whose real samples do not lie on it.
    absolute : bool
        True if the pieces were compared with absolute components.
    real_absolute : int
        Absolute components (of all primes) defined over the reals.
    """

    pairs: tuple[tuple[int, int], ...]
    unmatched_structured: tuple[int, ...]
    unmatched_singular: tuple[int, ...]
    worst_residual: float
    samples: int
    piece_pairs: tuple = ()
    unmatched_pieces: tuple = ()
    unmatched_absolute: tuple = ()
    unreal_modes: tuple = ()
    absolute: bool = False
    real_absolute: int = 0

    @property
    def agree(self) -> bool:
        """True if the components correspond one to one with equal dimensions, and (when
        compared) the pieces with the absolute components, modes with real ones."""
        singular = [j for _, j in self.pairs]
        components = (
            not self.unmatched_structured
            and not self.unmatched_singular
            and len(set(singular)) == len(singular)
        )
        pieces = not (self.unmatched_pieces or self.unmatched_absolute or self.unreal_modes)
        return components and pieces

    def __repr__(self) -> str:
        state = "agree" if self.agree else "DISAGREE"
        extra = ""
        if self.absolute:
            extra = (
                f", {len(self.piece_pairs)} pieces on absolute components, unmatched pieces "
                f"{list(self.unmatched_pieces)}, unmatched absolute "
                f"{list(self.unmatched_absolute)}, modes not on a real one "
                f"{list(self.unreal_modes)}"
            )
        return (
            f"Agreement({state}: {len(self.pairs)} pairs, unmatched structured "
            f"{list(self.unmatched_structured)}, unmatched Singular "
            f"{list(self.unmatched_singular)}, worst residual {self.worst_residual:.1e}{extra})"
        )


def compare_routes(
    structured: StructuredDecomposition,
    singular: tuple[SingularComponent, ...],
    *,
    absolute: Sequence[Sequence[AbsoluteComponent]] | None = None,
    real_samples: Mapping[tuple[int, int], np.ndarray] | None = None,
    samples: int = 6,
    seed: int = 0,
) -> Agreement:
    """Pair the structured components with Singular's minimal primes, and the pieces with
    their absolute components.

    Parameters
    ----------
    structured : StructuredDecomposition
    singular : tuple of loopmodes.algebra.decompose.Component
        From `loopmodes.algebra.minimal_primes` of the mechanism's loop ideal.
    absolute : sequence of sequences of AbsoluteComponent, optional
        For each prime, its absolute components (`loopmodes.algebra.absolute_components`).
    real_samples : mapping of (component, piece) to numpy.ndarray, optional
        Real configurations (radians, shape (N, 4)) of the pieces that are modes.
    samples : int, optional
        Random complex points per piece.
    seed : int, optional

    Returns
    -------
    Agreement
    """
    rng = np.random.default_rng(seed)
    pairs = []
    worst = 0.0
    points_of: dict[tuple[int, int], np.ndarray] = {}
    for component in structured.components:
        for k, piece in enumerate(component.pieces):
            points_of[(component.index, k)] = sample_piece(structured, piece, rng, samples)
        points = np.concatenate([points_of[(component.index, k)]
                                 for k in range(len(component.pieces))])  # fmt: skip
        for j, prime in enumerate(singular):
            if prime.dimension != component.dimension:
                continue
            residual = max(float(g.relative(points).max()) for g in prime.numeric)
            if residual <= AGREEMENT_TOLERANCE:
                pairs.append((component.index, j))
                worst = max(worst, residual)
                break
    matched_s = {i for i, _ in pairs}
    matched_g = {j for _, j in pairs}
    out = dict(
        pairs=tuple(pairs),
        unmatched_structured=tuple(
            c.index for c in structured.components if c.index not in matched_s
        ),
        unmatched_singular=tuple(j for j in range(len(singular)) if j not in matched_g),
        worst_residual=worst,
        samples=samples,
    )
    if absolute is None:
        return Agreement(**out)
    return Agreement(**out, **_pieces(structured, pairs, absolute, points_of, real_samples))


def _pieces(structured, pairs, absolute, points_of, real_samples) -> dict:
    """Pieces against absolute components, within each matched pair."""
    real_samples = real_samples or {}
    piece_pairs, unmatched_pieces, unreal = [], [], []
    used: set[tuple[int, int]] = set()
    for index, j in pairs:
        component = structured.components[index]
        for k in range(len(component.pieces)):
            key = (index, k)
            cs = points_of[key]
            hits = [
                m for m, part in enumerate(absolute[j])
                if part.dimension == component.dimension
                and float(part.residual(cs).max()) <= AGREEMENT_TOLERANCE
            ]  # fmt: skip
            if len(hits) != 1 or (j, hits[0]) in used:
                unmatched_pieces.append(key)
                continue
            used.add((j, hits[0]))
            piece_pairs.append((key, (j, hits[0])))
            theta = real_samples.get(key)
            if theta is not None and len(theta):
                part = absolute[j][hits[0]]
                trig = np.stack([np.cos(theta), np.sin(theta)], axis=-1).reshape(len(theta), 8)
                if not part.real or float(part.residual(trig).max()) > _ON_PART:
                    unreal.append(key)
    unmatched_absolute = [
        (j, m) for _, j in pairs for m in range(len(absolute[j])) if (j, m) not in used
    ]
    return dict(
        piece_pairs=tuple(piece_pairs),
        unmatched_pieces=tuple(unmatched_pieces),
        unmatched_absolute=tuple(unmatched_absolute),
        unreal_modes=tuple(unreal),
        absolute=True,
        real_absolute=sum(1 for parts in absolute for p in parts if p.real),
    )


@dataclass(frozen=True)
class SingularComponents:
    """What the Singular engine found for one mechanism.

    Attributes
    ----------
    primes : tuple of loopmodes.algebra.decompose.Component
    absolute : tuple of tuples of AbsoluteComponent, or None
        The absolute components of each prime; None if they could not be computed in
        time (``note`` says why).
    note : str
    """

    primes: tuple[SingularComponent, ...]
    absolute: tuple[tuple[AbsoluteComponent, ...], ...] | None
    note: str = ""


def singular_components(ideal, *, timeout: float, binary=None) -> SingularComponents:
    """Minimal primes of a loop ideal and the absolute components of each, one budget.

    Raises
    ------
    SingularError
        If the minimal primes cannot be computed (the absolute components failing only
        leaves them out, with a note).
    """
    from loopmodes.algebra.absolute import absolute_components
    from loopmodes.algebra.decompose import minimal_primes
    from loopmodes.algebra.singular import SingularError
    from loopmodes.limits import Deadline

    deadline = Deadline.after(timeout)
    primes = minimal_primes(ideal, timeout=timeout, binary=binary)
    absolute = []
    try:
        for prime in primes:
            left = deadline.remaining()
            if left <= 0:
                raise SingularError(f"did not finish within {timeout:g} s")
            absolute.append(absolute_components(prime, timeout=left, binary=binary))
    except SingularError as exc:
        note = f"absolute components not computed ({exc}); pieces compared over the field only"
        return SingularComponents(primes, None, note)
    return SingularComponents(primes, tuple(absolute))
