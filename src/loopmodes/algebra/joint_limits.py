"""Where a joint stops along a 1-DOF mode of a four-joint loop: its limit positions.

Along a 1-DOF component the joint rates are the null vector of the loop's twist Jacobian
J (6 x n, column i the twist of joint i in the base frame: ``(z, p x z)`` for a revolute
joint about the axis z through p, ``(0, z)`` for a prismatic one). At a point where J
has rank n - 1 the rate of joint k vanishes exactly where the other n - 1 columns are
dependent: where every (n - 1) x (n - 1) minor of J without column k vanishes (Cramer).
These equations, with the component's prime, cut out the joint's limit positions (where
it stops and turns back, the dead-centre positions of a crank-rocker's rocker, or pauses)
and the points where J drops rank further (singular configurations, transitions), which
are told apart afterwards. A joint without such a real point turns fully on every real
circuit (a crank): on a closed circuit its angle is then a local diffeomorphism onto the
circle.

For four joints every column is written in the joint variables of joints 1 and 2 only:
the axis of joint 1 is the base's z, those of joints 2 and 3 follow from T_1 and T_1 T_2,
and the axis of joint 4 is fixed in the base (its frame is T_4^-1 on the loop), so the
minors are small (a planar four-bar's joint stops where the other three joints are
collinear).
"""

from __future__ import annotations

from loopmodes.algebra.polynomials import exact_chain, generator_text
from loopmodes.algebra.twist_jacobian import twists
from loopmodes.model.mechanism import Mechanism

JOINTS = 4
"""Loops of this many joints (rigid closure) get their limit equations."""


def limit_equations(mechanism: Mechanism, *, values=None) -> dict[int, tuple[str, ...]]:
    """Per joint, equations whose common zeros on a 1-DOF component are that joint's limit
    positions (and the points where the twist Jacobian drops rank further).

    Parameters
    ----------
    mechanism : Mechanism
        Four joints, rigid closure.
    values : tuple of (str, sympy.Expr), optional
        The exact values the components were computed with (``LoopIdeal.values``).

    Returns
    -------
    dict of int to tuple of str
        Joint (1-based) -> the non-zero minors, over the loop ideal's ring (integer
        coefficients).

    Raises
    ------
    ValueError
        If the loop does not have four joints and a rigid closure.
    """
    if mechanism.n_joints != JOINTS or mechanism.closure.type != "rigid":
        raise ValueError("limit equations are written for four-joint loops with a rigid closure")
    chain = exact_chain(mechanism, values=values)
    columns = twists(mechanism, chain)
    minpoly = chain.field.minpoly
    out = {}
    for joint in range(1, JOINTS + 1):
        others = [columns[i] for i in range(JOINTS) if i != joint - 1]
        minors = []
        for rows in _triples(6):
            minor = _determinant([[others[c][r] for c in range(3)] for r in rows])
            text = generator_text(minor, chain.names, minpoly)
            if text != "0":
                minors.append(text)
        out[joint] = tuple(dict.fromkeys(minors))
    return out


def _triples(n: int) -> list[tuple[int, int, int]]:
    return [(a, b, c) for a in range(n) for b in range(a + 1, n) for c in range(b + 1, n)]


def _determinant(m) -> object:
    return (
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    )
