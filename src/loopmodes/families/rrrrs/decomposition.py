"""The result types of the structured route: its components over the coefficient field and
the whole decomposition."""

from __future__ import annotations

from dataclasses import dataclass, field

from loopmodes.analysis.family import RouteDeclined
from loopmodes.families.rrrrs.pieces import KINDS, Piece
from loopmodes.families.rrrrs.qme import ChainValues
from loopmodes.model.mechanism import Mechanism


class StructuredUnsupported(RouteDeclined):
    """The structured route does not cover this architecture (the general core answers)."""


@dataclass(frozen=True)
class Component:
    """One irreducible component over the coefficient field: conjugate pieces together.

    Attributes
    ----------
    index : int
    dimension : int
        Degrees of freedom (complex dimension).
    kind : str
        Kind of its pieces (see `pieces`).
    pieces : tuple of Piece
        Its components over the complex numbers (several when the defining factor has
        several roots).
    equations : tuple of str
        How it is defined, exactly (base factor, fixed angles, sheet).
    multiplicity : int
        Multiplicity of its factor in the base polynomial (0 for theta_3-free pieces).
    """

    index: int
    dimension: int
    kind: str
    pieces: tuple[Piece, ...]
    equations: tuple[str, ...]
    multiplicity: int = 1

    def __str__(self) -> str:
        return f"dim {self.dimension} {self.kind}: " + "; ".join(self.equations)


@dataclass(frozen=True)
class StructuredDecomposition:
    """Result of the structured route.

    Attributes
    ----------
    mechanism : Mechanism
    case : {"quartic", "parallel34", "a3zero"}
    field : str
        The coefficient field, e.g. ``"QQ"`` or ``"QQ<sqrt(2)>"``.
    base : str
        The base polynomial B(u, T) as a product of its factors (without 1 + u^2, 1 + T^2).
    components : tuple of Component
        Sorted by decreasing dimension.
    values : ChainValues
        Float values of the chain.
    values_mp : ChainValues
        The same at `loopmodes.families.rrrrs.setting.PRECISION` digits.
    elapsed : float
        Seconds.
    notes : tuple of str
        Values replaced by nearby rational ones (see `loopmodes.algebra.fields`), time
        limits met, pieces dropped.
    route : {"exact", "rational approximation"}
        ``exact``: every value as given; else some values were replaced by nearby
        rationals (listed in `notes`) and the pieces are those of that nearby mechanism,
        every real configuration reported being checked against the given one.
    route_fell_back : bool
        True if the exact work did not finish in time and every irrational value was
        replaced.
    """

    mechanism: Mechanism
    case: str
    field: str
    base: str
    components: tuple[Component, ...]
    values: ChainValues = field(repr=False)
    values_mp: ChainValues = field(repr=False)
    elapsed: float = 0.0
    notes: tuple[str, ...] = ()
    route: str = "exact"
    route_fell_back: bool = False

    @property
    def pieces(self) -> tuple[Piece, ...]:
        """Every piece of every component."""
        return tuple(p for c in self.components for p in c.pieces)

    def __repr__(self) -> str:
        dims = ", ".join(f"{c.dimension}" for c in self.components)
        return (
            f"StructuredDecomposition({self.mechanism.name}: {len(self.components)} components "
            f"of dimensions [{dims}] over {self.field}, {self.case}, {self.elapsed:.2f} s)"
        )


def component_order(c: Component):
    first = c.pieces[0]
    theta1 = first.theta1.real if first.theta1 is not None else 9.0
    return (-c.dimension, KINDS.index(c.kind), theta1, c.equations)


def reindex(component: Component, index: int) -> Component:
    pieces = tuple(
        Piece(kind=p.kind, dimension=p.dimension, component=index, curve=p.curve,
              theta1=p.theta1, theta2=p.theta2, theta4=p.theta4, sheet=p.sheet,
              description=p.description)
        for p in component.pieces
    )  # fmt: skip
    return Component(index, component.dimension, component.kind, pieces, component.equations,
                     component.multiplicity)  # fmt: skip
