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

A loop closed by a spherical joint constrains only the position of its centre S (fixed in
the base frame): its loop Jacobian (3 x n) has as column i the velocity of the point at S
moved by joint i alone, ``z x (S - p)`` for a revolute joint (``z``, ``p`` in the base
frame, with the forward products only: the loop identity that the shorter product uses
holds for a rigid closure alone), ``z`` for a prismatic one (`loop_columns`). Everything
above holds for it with 3 rows instead of 6.
"""

from __future__ import annotations

import itertools

from loopmodes.algebra.polynomials import exact_chain, generator_text
from loopmodes.kinematics.chain import product
from loopmodes.model.mechanism import Mechanism

TWIST_ROWS = 6
"""Rows of the twist Jacobian of a rigid closure."""
CENTRE_ROWS = 3
"""Rows of the loop Jacobian of a spherical closure (the centre's velocity)."""


def loop_rows(mechanism: Mechanism) -> int:
    """Rows of the loop Jacobian: 6 for a rigid closure, 3 for a spherical one."""
    return CENTRE_ROWS if mechanism.closure.type == "spherical" else TWIST_ROWS


def loop_columns(mechanism: Mechanism, chain, *, forward: bool = False) -> list[list]:
    """The loop Jacobian's columns, exactly: the joints' twists for a rigid closure
    (`twists`, 6 entries each), the velocity of the spherical joint's centre for a
    spherical one (`centre_velocities`, 3 entries each). ``forward``: the frames by the
    forward products only (the Jacobian of the open chain, off the loop too)."""
    if mechanism.closure.type == "spherical":
        return centre_velocities(mechanism, chain)
    return twists(mechanism, chain, forward=forward)


def centre_velocities(mechanism: Mechanism, chain) -> list[list]:
    """Per joint, the velocity (base frame, per unit joint rate) of the point at the
    spherical joint's centre S moved by that joint alone: ``z x (S - p)`` (revolute),
    ``z`` (prismatic); three python-flint polynomials of ``chain.context`` each."""
    context = chain.context
    one, zero = context.constant(1), context.constant(0)
    centre = [chain.number(f"S_{axis}") for axis in "xyz"]
    out = []
    for i, kind in enumerate(mechanism.kinds):  # joint i + 1 turns about F_i's z-axis
        frame = product(chain.forward[:i]) if i else None
        z = [frame[r][2] for r in range(3)] if frame else [zero, zero, one]
        p = [frame[r][3] for r in range(3)] if frame else [zero, zero, zero]
        if kind == "revolute":
            r = [centre[k] - p[k] for k in range(3)]
            out.append([z[1] * r[2] - z[2] * r[1], z[2] * r[0] - z[0] * r[2],
                        z[0] * r[1] - z[1] * r[0]])  # fmt: skip
        else:
            out.append(list(z))
    return out


def twists(mechanism: Mechanism, chain, *, forward: bool = False) -> list[list]:
    """Twist of every joint in the base frame, six polynomials each (see the module
    docstring), in python-flint polynomials of ``chain.context``; ``forward``: every frame
    by the forward product (equal on the loop, and the open chain's twists off it)."""
    context = chain.context
    one, zero = context.constant(1), context.constant(0)
    identity = [[one if r == k else zero for k in range(4)] for r in range(4)]
    n = mechanism.n_joints
    out = []
    for i, kind in enumerate(mechanism.kinds):  # joint i + 1, frame F_i
        if i == 0:
            frame = identity
        elif forward or i <= n - i:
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
    """Every nonzero ``(n - dof)``-minor of the loop Jacobian (`loop_columns`), as
    Singular text over the loop ideal's ring.

    Parameters
    ----------
    mechanism : Mechanism
        Rigid or spherical closure.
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
        If ``n - dof`` is not between 1 and the Jacobian's rows (6, or 3 for a
        spherical closure).
    """
    n = mechanism.n_joints
    size = n - dof
    height = loop_rows(mechanism)
    if not 1 <= size <= height:
        raise ValueError(f"no minors of size {size} in a {height} x {n} matrix")
    chain = exact_chain(mechanism, values=values)
    minor = minors(loop_columns(mechanism, chain), chain.context)
    out = []
    for rows in itertools.combinations(range(height), size):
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
