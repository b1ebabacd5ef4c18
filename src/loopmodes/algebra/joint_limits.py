"""Where a joint stops along a 1-DOF mode of a loop: its limit positions.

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

Every column is written in the frame that keeps its entries of lowest degree
(`loopmodes.algebra.twist_jacobian.twists`: for four joints the columns depend on joints 1
and 2 only, and a planar four-bar's joint stops where the other three joints are
collinear). For seven joints there is one minor per joint (6 x 6), for six joints six.
A loop closed by a spherical joint has the 3 x n Jacobian of its centre's velocity
instead (`loopmodes.algebra.twist_jacobian.loop_columns`): one 3 x 3 minor per joint for
four joints.
"""

from __future__ import annotations

import itertools

from loopmodes.algebra.polynomials import exact_chain, generator_text
from loopmodes.algebra.twist_jacobian import loop_columns, loop_rows, minors
from loopmodes.model.mechanism import Mechanism


def limit_equations(mechanism: Mechanism, *, values=None, joints=None, expired=None,
                    dof: int = 1, held=()) -> dict[int, tuple[str, ...]] | None:  # fmt: skip
    """Per joint, equations whose common zeros on a 1-DOF component are that joint's limit
    positions (and the points where the twist Jacobian drops rank further).

    On a component of ``dof`` dimensions with the joints ``held`` fixed (a curve when
    ``len(held) == dof - 1``, a surface's critical points of the joint when ``held`` is
    empty and ``dof == 2``) the same reasoning gives the ``(n - dof)``-minors of J without
    the joint's and the held joints' columns: the joint's rate vanishes on every motion
    there, or J drops rank.

    Parameters
    ----------
    mechanism : Mechanism
        Rigid or spherical closure, 3 to 7 joints.
    values : tuple of (str, sympy.Expr), optional
        The exact values the components were computed with (``LoopIdeal.values``).
    joints : sequence of int, optional
        The joints (1-based) to write equations for; all if omitted.
    dof : int
        The component's dimension (``n - dof`` between 1 and the Jacobian's rows).
    held : sequence of int
        Joints (1-based) held fixed: their columns are left out too.
    expired : callable, optional
        Returns True when the time is up: the computation then stops and returns None.

    Returns
    -------
    dict of int to tuple of str, or None
        Joint (1-based) -> the non-zero minors, over the loop ideal's ring (integer
        coefficients); None when time ran out.
    """
    n = mechanism.n_joints
    chain = exact_chain(mechanism, values=values)
    minor = minors(loop_columns(mechanism, chain), chain.context)
    out = {}
    size = n - dof
    for joint in range(1, n + 1) if joints is None else joints:
        others = tuple(i for i in range(n) if i != joint - 1 and i + 1 not in held)
        found = []
        for rows in itertools.combinations(range(loop_rows(mechanism)), size):
            for cols in itertools.combinations(others, size):
                if expired is not None and expired():
                    return None
                text = generator_text(minor(rows, cols), chain.names, chain.field.minpoly)
                if text != "0":
                    found.append(text)
        out[joint] = tuple(dict.fromkeys(found))
    return out
