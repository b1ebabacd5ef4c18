"""One member of a family analysed exactly: its signature by the general core."""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import sympy as sp

from loopmodes.limits import Deadline
from loopmodes.model.mechanism import Mechanism


@dataclass(frozen=True)
class Member:
    """The exact analysis of one member of the family.

    Attributes
    ----------
    value : str
        The parameter's exact value (e.g. ``"5"``, ``"sqrt(2)"``, ``"2*atan(1/3)*180/pi"``).
    decimal : float
        The same value in decimals.
    signature : str
        As a sweep writes it (`loopmodes.sweep.classify.Classification.signature`).
    dofs, circuits : tuple of int
        DOF and real circuits of each mode (None where not counted).
    isolated, transitions : int
    singular : int or None
        Singular configurations inside the modes (None: not computed).
    certified : bool
        True when the member's analysis is certified (every step exact).
    route : str
        The route that answered.
    seconds : float
    """

    value: str
    decimal: float
    signature: str
    dofs: tuple[int, ...]
    circuits: tuple[int | None, ...]
    isolated: int
    transitions: int
    singular: int | None
    certified: bool
    route: str
    seconds: float

    def to_json(self) -> dict:
        """Plain data for JSON."""
        return {
            "value": self.value,
            "decimal": self.decimal,
            "signature": self.signature,
            "dofs": list(self.dofs),
            "circuits": list(self.circuits),
            "isolated": self.isolated,
            "transitions": self.transitions,
            "singular": self.singular,
            "certified": self.certified,
            "route": self.route,
            "seconds": round(self.seconds, 3),
        }


def analyse_member(mechanism: Mechanism, values: dict, deadline: Deadline) -> Member:
    """The exact core's signature of the member of ``mechanism``'s family whose free
    parameters have ``values`` (exact).

    Raises
    ------
    loopmodes.limits.TimeLimitExceeded
        When the deadline passes.
    """
    from loopmodes.sweep.classify import exact_classification, general_signature

    member = replace(mechanism, parameters={**mechanism.parameters, **values})
    text = ", ".join(f"{k} = {v}" for k, v in values.items())
    deadline.check(f"the member {text}")
    start = time.perf_counter()
    signature = general_signature(member, deadline)
    seconds = time.perf_counter() - start
    row = exact_classification(signature, seconds)
    first = next(iter(values.values()))
    return Member(
        value=str(first) if len(values) == 1 else text,
        decimal=float(sp.N(first, 20)),
        signature=row.signature,
        dofs=row.dofs,
        circuits=row.circuits,
        isolated=row.isolated,
        transitions=row.transitions,
        singular=row.singular,
        certified=signature.certified,
        route=signature.route,
        seconds=seconds,
    )


MEMBER_DEGREE = 2
"""A special value that is an algebraic number of a larger degree is not analysed at its
own value: a mechanism's values are written with radicals and trigonometric functions, and
a root of degree 3 or more is not (the intervals beside it are analysed)."""
NOT_ANALYSED = "not analysed"
"""The route of a member that was not analysed at its own value (`not_analysed`)."""


def not_analysed(value: str, decimal: float, reason: str) -> Member:
    """A member the exact core was not run on (``reason``: why), e.g. at an algebraic
    number of too large a degree; its signature says so."""
    return Member(
        value=value,
        decimal=decimal,
        signature=f"not analysed ({reason})",
        dofs=(),
        circuits=(),
        isolated=0,
        transitions=0,
        singular=None,
        certified=False,
        route=NOT_ANALYSED,
        seconds=0.0,
    )
