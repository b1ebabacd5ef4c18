"""What the exact routes on the torus of the kept joints (`loopmodes.algebra.torus`,
`loopmodes.algebra.noether`) return: a component with how it was proved, or
`NotTreated` when a route does not treat a projection."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from loopmodes.algebra.decompose import Component

if TYPE_CHECKING:
    from loopmodes.algebra.torsion_hint import CurveHint


class NotTreated(ValueError):
    """A route on the torus of the kept joints does not treat this projection (the
    message says which check failed)."""


@dataclass(frozen=True)
class ProvedComponent:
    """A component of the configuration set with how it was proved.

    Attributes
    ----------
    prime : Component
        Its prime ideal (reduced Gröbner basis in the mechanism's ring), dimension and
        degree.
    proof : str
        One sentence: which factor or zero set it comes from and why it is a component.
    factor : str or None
        The irreducible polynomial in the kept joints' half-angle variables whose zero set
        is dense in the component (None for a torus ``theta_i = pi`` and for points).
    locked : tuple of int
        Kept joints held at pi on the component (a torus ``theta_i = pi``).
    on_torus : tuple of str
        For a component of codimension 1 on the torus of the kept joints (a factor's
        zero set): the equations there whose ideal is radical (the hypersurface equation
        or the two parts of its exponential form), for its singular locus
        (`loopmodes.algebra.singular_locus`). Empty for tori ``theta_i = pi`` (smooth)
        and points.
    sliced : bool
        Whether its real points come from slices of the projection
        (`loopmodes.algebra.torus_samples`: a factor, a torus ``theta_i = pi`` or the
        whole torus); False for a component known by its prime only.
    plane_hint : CurveHint or None
        For a curve known by its prime only: its equation on two kept joints (not
        proved; `loopmodes.algebra.plane_model` proves a plane model from it).
    """

    prime: Component
    proof: str
    factor: str | None = None
    locked: tuple[int, ...] = ()
    on_torus: tuple[str, ...] = ()
    sliced: bool = True
    plane_hint: CurveHint | None = None
