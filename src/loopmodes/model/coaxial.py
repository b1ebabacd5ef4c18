"""Two neighbouring revolute joints on one axis, merged into one.

Joints k and k + 1 turn about the same line when the transform between their axes,
``Tz(d_k) Tx(a_k) Rx(alpha_k)``, has ``a_k = 0`` and ``alpha_k = 0`` or ``pi``. Then

    T_k T_{k+1} = Rz(theta_k + sigma theta_{k+1}) Tz(d_k + sigma d_{k+1}) Tx(a_{k+1})
                  Rx(alpha_{k+1} + (pi if sigma = -1))

with ``sigma = cos(alpha_k) = +-1`` (``Rx(pi) Rz(t) = Rz(-t) Rx(pi)``,
``Rx(pi) Tz(d) = Tz(-d) Rx(pi)``): one D-H row in the merged angle
``theta' = theta_k + sigma theta_{k+1}``. The configuration set of the loop is that of
the merged loop (one joint fewer) times the circle of theta_{k+1}, through the
isomorphism ``(theta_k, theta_{k+1}) -> (theta_k + sigma theta_{k+1}, theta_{k+1})`` of the
torus; so each component of the merged loop gives exactly one of the loop, one dimension
higher.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import sympy as sp

from loopmodes.model.mechanism import MIN_JOINTS, Joint, Mechanism


@dataclass(frozen=True)
class MergedJoints:
    """A loop with one pair of coaxial neighbouring joints merged.

    Attributes
    ----------
    merged : Mechanism
        One joint fewer; its joint k is the merged one.
    joint : int
        k (1-based): joints k and k + 1 of the original loop are coaxial.
    sign : int
        sigma = cos(alpha_k): the merged angle is theta_k + sigma theta_{k+1}.
    """

    merged: Mechanism
    joint: int
    sign: int

    def unmerged(self, theta, second) -> np.ndarray:
        """Configurations of the loop from the merged loop's and angles of joint k + 1.

        Parameters
        ----------
        theta : array_like, shape (N, n - 1)
            Configurations of the merged loop (radians; length units at prismatic joints).
        second : array_like, shape (M,)
            Values of theta_{k+1}, radians.

        Returns
        -------
        numpy.ndarray, shape (N * M, n)
            For each configuration and each value: theta_{k+1} the value, theta_k the merged
            angle minus sigma times it, the other joints as in the merged loop.
        """
        theta = np.atleast_2d(np.asarray(theta, dtype=float))
        second = np.asarray(second, dtype=float)
        k = self.joint - 1
        rows = np.repeat(theta, len(second), axis=0)
        turns = np.tile(second, len(theta))
        first = rows[:, k] - self.sign * turns
        return np.column_stack([rows[:, :k], first, turns, rows[:, k + 1 :]])

    def describe(self) -> str:
        """The merge in words, for notes."""
        k = self.joint
        combined = f"theta{k} {'+' if self.sign > 0 else '-'} theta{k + 1}"
        return (
            f"joints {k} and {k + 1} turn about one axis (a_{k} = 0, alpha_{k} = "
            f"{'0' if self.sign > 0 else 'pi'}): only {combined} matters, so the loop was "
            f"analysed with the two merged into one joint, each component times the circle "
            f"of theta{k + 1}"
        )


def coaxial_pair(mechanism: Mechanism) -> int | None:
    """The first k (1-based, k < n) whose revolute joints k and k + 1 are coaxial, or None
    (also None when merging would leave fewer than three joints)."""
    if mechanism.n_joints <= MIN_JOINTS:
        return None
    rows = mechanism.exact_joints()
    for k in range(1, len(rows)):
        first, second = rows[k - 1], rows[k]
        if not (first.revolute and second.revolute):
            continue
        if _vanishes(first.a) and _vanishes(sp.sin(first.alpha)):
            return k
    return None


def _vanishes(value) -> bool:
    """Whether an exact value is zero: a 30-digit evaluation first (a value far from 0 is
    not 0; ``simplify`` on ``sin(7*pi/18)`` takes 0.2 s), ``simplify`` near 0."""
    if abs(complex(sp.N(value, 30))) > 1e-20:
        return False
    return sp.simplify(value) == 0


def merge_coaxial(mechanism: Mechanism, k: int) -> MergedJoints:
    """The loop with the coaxial joints k and k + 1 merged (see the module docstring).

    Raises
    ------
    ValueError
        If the joints are not coaxial revolute joints.
    """
    rows = list(mechanism.exact_joints())
    first, second = rows[k - 1], rows[k]
    sign = int(sp.simplify(sp.cos(first.alpha)))
    if not (first.revolute and second.revolute) or sp.simplify(first.a) != 0 or abs(sign) != 1:
        raise ValueError(f"joints {k} and {k + 1} are not coaxial revolute joints")
    alpha = second.alpha + (sp.pi if sign < 0 else 0)
    row = Joint(alpha=alpha, a=second.a, d=first.d + sign * second.d)
    joints = (*rows[: k - 1], row, *rows[k + 1 :])
    merged = replace(
        mechanism,
        name=f"{mechanism.name} (joints {k} and {k + 1} merged)",
        joints=joints,
        closure=mechanism.exact_closure(),
        parameters={},
    )
    return MergedJoints(merged=merged, joint=k, sign=sign)
