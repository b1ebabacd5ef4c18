"""Mechanisms whose closure constrains nothing: the model has collapsed.

A spherical closure asks that the end O_n of the chain be the centre S. When O_n is the
same point in every configuration (every length and offset that could move it is zero,
e.g. the RRRRS of the paper with r = 0), the closure holds everywhere or nowhere: where
it holds, every configuration closes the loop and the "motion" found is that of a chain
shrunk to a point, not of a linkage. Zero lengths are legal in D-H tables (intersecting
axes, a spherical linkage under a rigid closure), so this is a warning, not an error; a
rigid closure always constrains its revolute joints (their rotations).
"""

from __future__ import annotations

import numpy as np

from loopmodes.kinematics.jacobian import loop_jacobian
from loopmodes.model.mechanism import Mechanism

PROBES = 4
"""Random configurations at which the Jacobian of the closure is tested (seeded)."""
FLAT = 1e-12
"""Largest Jacobian entry, relative to the length scale, of a closure that constrains
nothing."""


def collapsed_closure(mechanism: Mechanism) -> str | None:
    """Why the closure constrains no joint (the model collapsed), or None.

    The end of the chain does not move when the Jacobian of the closure residual vanishes
    at `PROBES` random configurations (O_n is analytic in the joints: then it is
    constant).

    Returns
    -------
    str or None
        A sentence for the output.
    """
    if mechanism.closure.type != "spherical":
        return None
    theta = np.random.default_rng(0).uniform(-np.pi, np.pi, size=(PROBES, mechanism.n_joints))
    jacobian = loop_jacobian(mechanism, theta)
    if not np.all(np.abs(jacobian) <= FLAT * mechanism.length_scale):
        return None
    return (
        "degenerate mechanism: the end of the chain O_"
        f"{mechanism.n_joints} is the same point in every configuration (the link lengths "
        "and offsets that could move it are zero), so the spherical closure constrains no "
        "joint: the model has collapsed to a point and every joint turns freely wherever "
        "it closes (check the lengths and parameters)"
    )
