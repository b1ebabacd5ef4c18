"""Hand-made projections for the tests of the routes on a torus of kept joints."""

from __future__ import annotations

from loopmodes.algebra.projection import Projection
from loopmodes.algebra.ring import Ring


def toy_projection(conditions) -> Projection:
    """A projection onto joints 1, 2, 3 whose conditions are given by hand."""
    ring = Ring(variables=("c1", "s1", "c2", "s2", "c3", "s3"))
    half = Ring(variables=("t1", "t2", "t3"))
    return Projection(ring=ring, half_angle=half, kept=(1, 2, 3), eliminated=(4, 5),
                      lift="twist", conditions=tuple(conditions), main=conditions[0],
                      hypersurface=False, main_on_pi=(), half_angle_conditions=(),
                      half_angle_main="", lifts=())  # fmt: skip
