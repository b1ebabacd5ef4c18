"""The loop's twist Jacobian, exactly: where the first-order DOF rises along a mode.

Column i of the twist Jacobian J (6 x n) is the twist of joint i in one common frame:
``(z, p x z)`` for a revolute joint about the axis z through p, ``(0, z)`` for a
prismatic one; a velocity of the loop is a null vector of J, so the first-order DOF at a
configuration is ``n - rank J``. Any common frame gives the same rank; joint i's axis is
the z-axis of ``F_{i-1} = T_1 ... T_{i-1}``, which on the loop equals
``T_n^-1 ... T_i^-1``: the shorter of the two products is used (for four joints the
frames I, T_1, T_1 T_2, T_4^-1), so the entries stay of low degree.

Along a component of dimension d (the DOF of its mode) the rank is at most ``n - d``, and
equal to it at its generic points unless the mode is singular all along. The points
where the rank drops further (all ``(n - d) x (n - d)`` minors vanish) are where the
first-order analysis sees more mobility than the mode has: where the mode is itself
singular (branches crossing, cusps), where it meets another mode, and where the loop is
first-order singular on a smooth branch. With the component's prime they are a set of
dimension below d (`loopmodes.analysis.singularities` solves and examines it).
"""

from __future__ import annotations

import itertools

from loopmodes.algebra.polynomials import exact_chain, generator_text
from loopmodes.kinematics.chain import product
from loopmodes.model.mechanism import Mechanism

TWIST_ROWS = 6


def twists(mechanism: Mechanism, chain) -> list[list]:
    """Twist of every joint in the base frame, six polynomials each (see the module
    docstring), in python-flint polynomials of ``chain.context``."""
    context = chain.context
    one, zero = context.constant(1), context.constant(0)
    identity = [[one if r == k else zero for k in range(4)] for r in range(4)]
    n = mechanism.n_joints
    out = []
    for i, kind in enumerate(mechanism.kinds):  # joint i + 1, frame F_i
        if i == 0:
            frame = identity
        elif i <= n - i:
            frame = product(chain.forward[:i])
        else:
            frame = product(chain.inverse[i:][::-1])
        z = [frame[r][2] for r in range(3)]
        p = [frame[r][3] for r in range(3)]
        if kind == "revolute":
            moment = [p[1] * z[2] - p[2] * z[1], p[2] * z[0] - p[0] * z[2],
                      p[0] * z[1] - p[1] * z[0]]  # fmt: skip
            out.append([*z, *moment])
        else:
            out.append([zero, zero, zero, *z])
    return out


def rank_drop_equations(mechanism: Mechanism, dof: int, *, values=None,
                        expired=None) -> tuple[str, ...] | None:  # fmt: skip
    """Every nonzero ``(n - dof)``-minor of the twist Jacobian, as Singular text over the
    loop ideal's ring.

    Parameters
    ----------
    mechanism : Mechanism
        Rigid closure.
    dof : int
        The component's dimension.
    values : tuple, optional
        The exact values the components were computed with (``LoopIdeal.values``).
    expired : callable, optional
        Returns True when the time is up: the computation then stops and returns None.

    Returns
    -------
    tuple of str, or None
        None when time ran out.

    Raises
    ------
    ValueError
        If the closure is not rigid or ``n - dof`` is not between 1 and 6.
    """
    n = mechanism.n_joints
    size = n - dof
    if mechanism.closure.type != "rigid":
        raise ValueError("the twist Jacobian is written for rigid closures")
    if not 1 <= size <= TWIST_ROWS:
        raise ValueError(f"no minors of size {size} in a 6 x {n} matrix")
    chain = exact_chain(mechanism, values=values)
    minor = minors(twists(mechanism, chain), chain.context)
    out = []
    for rows in itertools.combinations(range(TWIST_ROWS), size):
        for cols in itertools.combinations(range(n), size):
            if expired is not None and expired():
                return None
            text = generator_text(minor(rows, cols), chain.names, chain.field.minpoly)
            if text != "0":
                out.append(text)
    return tuple(dict.fromkeys(out))


def minors(columns: list[list], context):
    """The minors of a matrix given by its columns, by cofactor expansion along the last
    column with every smaller minor computed once.

    Parameters
    ----------
    columns : list of list
        ``columns[c][r]``: the entry in row r of column c (python-flint polynomials of
        ``context``, e.g. `twists`).
    context
        The polynomials' context (its ``constant(0)`` is the zero).

    Returns
    -------
    callable
        ``minor(rows, cols)`` for tuples of row and column indices of the same length.
    """
    memo: dict = {}

    def minor(rows: tuple[int, ...], cols: tuple[int, ...]):
        key = (rows, cols)
        if key in memo:
            return memo[key]
        if len(rows) == 1:
            value = columns[cols[0]][rows[0]]
        else:
            last, rest = cols[-1], cols[:-1]
            value = context.constant(0)
            for k, r in enumerate(rows):
                entry = columns[last][r]
                if entry != 0:
                    term = entry * minor(rows[:k] + rows[k + 1 :], rest)
                    value = value + term if (len(rows) - 1 - k) % 2 == 0 else value - term
        memo[key] = value
        return value

    return minor
