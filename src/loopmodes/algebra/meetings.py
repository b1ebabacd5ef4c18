"""Where two components meet: the real points of P_i + P_j.

The intersection of two components is the zero set of the sum of their prime ideals.
msolve decides it exactly: no complex solution (they do not meet), finitely many (each
real one is a meeting configuration, listed completely), or infinitely many (the
intersection is sampled by exact slices, `loopmodes.algebra.realpoints`). Every point is
checked by forward kinematics.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from loopmodes.algebra.msolve import (
    MsolveTimeout,
    independent_set,
    ring_real_solutions,
    ring_system,
)
from loopmodes.algebra.realpoints import RealSampling, every_real_point, sample_real_points
from loopmodes.algebra.ring import Ring
from loopmodes.limits import SHORTEST_WAIT, Deadline, TimeLimitExceeded
from loopmodes.model.mechanism import Mechanism


@dataclass(frozen=True)
class Meeting:
    """The intersection of two components.

    Attributes
    ----------
    pair : tuple of int
        The two components' indices.
    dimension : int
        Complex dimension of the intersection; -1 if they do not meet, None if unknown
        (the time ran out).
    real : RealSampling or None
        Its real points (None when they do not meet or the time ran out).
    """

    pair: tuple[int, int]
    dimension: int | None
    real: RealSampling | None

    @property
    def points(self) -> np.ndarray:
        """Real meeting configurations, shape (N, n)."""
        return self.real.points if self.real is not None else np.zeros((0, 0))


def meeting(
    first: Sequence[str],
    second: Sequence[str],
    ring: Ring,
    mechanism: Mechanism,
    *,
    pair: tuple[int, int],
    deadline: Deadline,
    allowance=None,
) -> Meeting:
    """The intersection of two components given by their generators over ``ring``
    (``allowance``: a `loopmodes.limits.ProcessorAllowance` for the zero-dimensional
    solve; a set of positive dimension is then reported as not decided)."""
    generators = tuple(first) + tuple(second)
    seconds = (
        max(deadline.remaining(), SHORTEST_WAIT) if np.isfinite(deadline.remaining()) else 600.0
    )
    try:
        answer = ring_real_solutions(generators, ring, timeout=seconds, allowance=allowance)
    except MsolveTimeout:
        return Meeting(pair, None, None)
    if answer.status == "inconsistent":
        return Meeting(pair, -1, None)
    if answer.status != "positive-dimensional":
        return Meeting(pair, 0, every_real_point(answer, ring, mechanism))
    if allowance is not None:
        return Meeting(pair, None, None)
    try:
        independent = independent_set(
            ring_system(generators, ring), timeout=max(deadline.remaining(), SHORTEST_WAIT)
        )
    except MsolveTimeout:
        return Meeting(pair, None, None)
    dimension = -1 if independent is None else len(independent)
    if dimension < 0:
        return Meeting(pair, -1, None)
    try:
        real = sample_real_points(generators, ring, dimension, mechanism, deadline=deadline,
                                  points=8)  # fmt: skip
    except (MsolveTimeout, TimeLimitExceeded):
        return Meeting(pair, None, None)
    return Meeting(pair, dimension, real)
