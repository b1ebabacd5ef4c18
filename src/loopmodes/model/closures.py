"""How the chain closes onto the base: one protocol for every closure.

A closure turns the pose of the last frame, T = T_1 ... T_n (a 4 x 4 homogeneous matrix
in the base frame), into a residual vector that is zero exactly when the loop closes.
Kinematics (residual, Jacobian), algebra (polynomial equations), local mobility, paths
and exports use only this protocol and never ask which closure they have:

``residual(pose, scale)``
    the residual vector, shape (..., m), in length units;
``residual_derivative(dpose, scale)``
    the same linear map applied to a derivative dT/dq, shape (..., m);
``equations(inverse_left, right)``
    polynomial equations of the split loop from the exact 4 x 4 matrices
    (T_1 ... T_k)^-1 and T_{k+1} ... T_n (nested lists of any ring elements);
``conditions``
    the number of independent scalar conditions (3 or 6): an n-joint loop has
    n - conditions degrees of freedom in general;
``independent_rows``
    ``conditions`` rows of the residual that are independent at a closed
    configuration (for minors of the Jacobian).

Two closures:

`SphericalClosure`
    the origin O_n of the last frame is the centre S of a spherical joint fixed in the
    base frame (3 conditions; the orientation of frame n is free).
`RigidClosure`
    the last frame coincides with the base frame, T_1 ... T_n = I (6 conditions).

Values (the centre) are exact SymPy expressions in a `Mechanism`'s definition and floats
in its numeric view (`Mechanism.dh.closure`); the methods work on either.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Literal

import numpy as np


@dataclass(frozen=True)
class SphericalClosure:
    """The origin of the last frame is the centre of a spherical joint on the base.

    Attributes
    ----------
    center : tuple of 3 values
        Centre of S in the base frame: SymPy expressions over the parameter symbols, or
        floats in a numeric view.
    """

    center: tuple

    type: ClassVar[Literal["spherical"]] = "spherical"
    conditions = 3
    independent_rows = (0, 1, 2)

    def residual(self, pose: np.ndarray, scale: float = 1.0) -> np.ndarray:
        """O_n - S.

        Parameters
        ----------
        pose : numpy.ndarray, shape (..., 4, 4)
            Pose of the last frame in the base frame.
        scale : float
            Length scale (unused: every entry is a length already).

        Returns
        -------
        numpy.ndarray, shape (..., 3)
            Length units.
        """
        return pose[..., :3, 3] - np.asarray(self.center, dtype=float)

    def residual_derivative(self, dpose: np.ndarray, scale: float = 1.0) -> np.ndarray:
        """Derivative of `residual` along dpose = dT/dq, shape (..., 3)."""
        return dpose[..., :3, 3]

    def equations(self, inverse_left, right) -> list:
        """The 3 equations (T_{k+1} ... T_n) o - (T_1 ... T_k)^-1 S of the split loop.

        Parameters
        ----------
        inverse_left, right : 4 x 4 nested lists
            (T_1 ... T_k)^-1 and T_{k+1} ... T_n, entries in any commutative ring.

        Returns
        -------
        list of 3 ring elements
        """
        x, y, z = self.center
        return [
            right[r][3]
            - (
                inverse_left[r][0] * x
                + inverse_left[r][1] * y
                + inverse_left[r][2] * z
                + inverse_left[r][3]
            )
            for r in range(3)
        ]

    def points(self) -> dict[str, tuple]:
        """Named points of the closure in the base frame (for pictures): ``{"S": centre}``."""
        return {"S": self.center}

    def describe(self) -> str:
        """One line for reports."""
        return "spherical joint S at (" + ", ".join(str(c) for c in self.center) + ")"


@dataclass(frozen=True)
class RigidClosure:
    """The last frame coincides with the base frame: T_1 ... T_n = I."""

    type: ClassVar[Literal["rigid"]] = "rigid"
    conditions = 6
    independent_rows = (0, 1, 2, 10, 5, 6)
    """Position, then the entries (2, 1), (0, 2), (1, 0) of R - I: at R = I the derivative
    of R is skew(omega), whose entries there are omega_x, omega_y, omega_z."""

    def residual(self, pose: np.ndarray, scale: float = 1.0) -> np.ndarray:
        """Position of O_n and ``scale * (R_n - I)``, shape (..., 12), length units.

        The rotation part is scaled by the mechanism's length scale so that the residual
        has one unit; its norm is zero exactly when the pose is the identity.
        """
        rotation = (pose[..., :3, :3] - np.eye(3)) * scale
        return np.concatenate(
            [pose[..., :3, 3], rotation.reshape(*rotation.shape[:-2], 9)], axis=-1
        )

    def residual_derivative(self, dpose: np.ndarray, scale: float = 1.0) -> np.ndarray:
        """Derivative of `residual` along dpose = dT/dq, shape (..., 12)."""
        rotation = dpose[..., :3, :3] * scale
        return np.concatenate(
            [dpose[..., :3, 3], rotation.reshape(*rotation.shape[:-2], 9)], axis=-1
        )

    def equations(self, inverse_left, right) -> list:
        """The 12 entries of T_{k+1} ... T_n - (T_1 ... T_k)^-1 (rotation, then translation).

        Returns
        -------
        list of 12 ring elements
        """
        return [right[r][c] - inverse_left[r][c] for c in range(4) for r in range(3)]

    def points(self) -> dict[str, tuple]:
        """No fixed point: the last link is welded to the base."""
        return {}

    def describe(self) -> str:
        """One line for reports."""
        return "rigid: the last link is the base (T_1 ... T_n = I)"
