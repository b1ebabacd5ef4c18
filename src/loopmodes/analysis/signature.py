"""What a sweep records of one loop's configuration set: its mode signature.

Every route that classifies a loop returns a `Signature`: the general core
(`loopmodes.sweep.classify.general_signature`) and a family's lean route
(`loopmodes.analysis.family.Family.signature`).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Signature:
    """What a sweep records of one architecture's configuration set.

    Attributes
    ----------
    dofs : tuple of int
        DOF of each motion mode (component with real points, dimension >= 1), descending.
    isolated : int
        Isolated real assemblies (0-DOF components with real points).
    transitions : int
        Real configurations where two or more modes meet.
    residual : float
        Largest loop residual |O_4 - S| of the witnesses and transitions, length units.
    length_scale : float
        The mechanism's length scale; witnesses close to ``TOLERANCE`` times it.
    notes : tuple of str
        Notes of the exact route (e.g. values replaced by nearby algebraic ones).
    certified : bool
        False when the answer is a modular or witness outline.
    route : {"exact", "rational approximation"}
        As `loopmodes.analysis.analyze` says it: ``rational approximation`` when some
        values were replaced by nearby rational ones (listed in `notes`).
    circuits : tuple of (int or None)
        Real circuits of each mode, in the order of ``dofs`` (None where not counted:
        modes of 3 or more DOF, 2-DOF modes whose critical points were not found);
        empty when the route does not count them.
    singular : int or None
        Singular configurations inside the modes (crossings of two branches of one mode,
        cusps, acnodes); None when not computed.
    """

    dofs: tuple[int, ...]
    isolated: int
    transitions: int
    residual: float
    length_scale: float
    notes: tuple[str, ...] = ()
    certified: bool = True
    route: str = "exact"
    circuits: tuple[int | None, ...] = ()
    singular: int | None = None
