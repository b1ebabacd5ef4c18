"""A mode described for people: readable equations in the joint variables.

Every route writes its modes this way (the general assembly,
`loopmodes.analysis.assembly.describe`, and a family's own structured route):
`Description` holds the result, `angle_text` writes a constant angle and `relation_text`
a relation between two joint angles, so that a mode reads the same whichever route
found it.
"""

from __future__ import annotations

from dataclasses import dataclass

from loopmodes.algebra.angles import pi_multiple

PI_TOLERANCE = 1e-9
"""An angle within this (radians) of a rational multiple of pi is written as that multiple."""


@dataclass(frozen=True)
class Description:
    """A mode described in the joint variables.

    Attributes
    ----------
    equations : tuple of str
        Locked joints (``theta1 = pi/4``), relations between two joint angles
        (``theta4 = theta1``, ``theta4 = pi/2 - theta1``, see `relation_text`) and, where
        those do not cut the mode out, further equations (the component's polynomials, or
        a family's own base equations).
    locked : dict of str to float
        Joint variable name -> its constant value along the mode (radians for revolute,
        length units for prismatic joints).
    locked_exact : dict of str to str
        Joint variable name -> the same value as readable text (``"pi/4"``).
    free : tuple of str
        The joint variables not locked, in joint order.
    notes : tuple of str
        How the equations were read (caveats for people).
    """

    equations: tuple[str, ...]
    locked: dict
    locked_exact: dict
    free: tuple[str, ...]
    notes: tuple[str, ...]


def angle_text(value: float) -> str:
    """A constant angle as text.

    Parameters
    ----------
    value : float
        Radians.

    Returns
    -------
    str
        ``"p*pi/q"`` (denominator at most 48) where the value is one to `PI_TOLERANCE`,
        else the value to 12 significant digits.
    """
    return pi_multiple(value, tolerance=PI_TOLERANCE) or f"{value:.12g}"


def relation_text(first: str, second: str, sign: int, constant: float) -> str:
    """The relation ``second + sign * first = constant``, solved for the second joint.

    Parameters
    ----------
    first, second : str
        Joint variable names, the earlier joint first (``"theta1"``, ``"theta4"``).
    sign : {-1, 1}
        -1 for a constant difference, 1 for a constant sum.
    constant : float
        Radians.

    Returns
    -------
    str
        ``theta4 = theta1``, ``theta4 = theta1 + pi/2``, ``theta4 = theta1 - pi/2`` for a
        difference; ``theta4 = -theta1``, ``theta4 = pi/2 - theta1`` for a sum (every
        relation names the later joint alone on the left, as a locked joint does).
    """
    c = angle_text(constant)
    if sign == -1:
        if c == "0":
            return f"{second} = {first}"
        if c.startswith("-"):
            return f"{second} = {first} - {c[1:]}"
        return f"{second} = {first} + {c}"
    if c == "0":
        return f"{second} = -{first}"
    return f"{second} = {c} - {first}"
