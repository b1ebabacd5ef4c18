"""The irreducible components of a configuration set, as every engine returns them.

A `Component` is one irreducible piece of the complex configuration set of a loop in the
variables of its loop ideal (``c_i, s_i`` per revolute joint, ``d_i`` per prismatic
one): its dimension (the DOF of the motion mode it gives, if it has real points), its
generators as exact text in the ring of the ideal, its degree, and how it was obtained:

``route``
    ``"singular"`` (minimal primes over Q or the number field), ``"elimination"`` (the
    factors of the loop's projection onto n - 2 joints, `loopmodes.analysis.engines`),
    ``"modular"`` (minimal
    primes over a large prime field, lifted to Q where possible), ``"msolve"`` (the
    points of a zero-dimensional loop ideal, split by factoring the eliminant over Q),
    ``"witness"`` (the whole configuration set, when a witness slice finds a single
    top-dimensional component), ``"numerical"`` (the whole configuration set, from
    configurations found numerically, when no engine answered), or the name of a
    family's engine (`loopmodes.analysis.engine_names.family_engine_names`);
``certified``
    True when the engine's answer is exact (a Gröbner-basis decomposition over the
    coefficient field, or msolve's certified solutions); False for a modular outline,
    whose count, dimensions and degrees hold unless the prime is unlucky, and for a
    witness slice (probabilistic).

Mode assembly (`loopmodes.analysis.assembly`) uses only this type, so it does not depend
on the engine.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

from loopmodes.algebra.evaluate import NumericPolynomial, numeric_polynomial
from loopmodes.algebra.ring import Ring
from loopmodes.algebra.torus_circuits import ExactCircuits

ROUTES = ("singular", "elimination", "modular", "msolve", "witness", "numerical")
"""The general core's routes (a family's engine adds its own name)."""


@dataclass(frozen=True)
class Component:
    """One irreducible component of the configuration set.

    Attributes
    ----------
    index : int
        1-based number in the engine's list.
    dimension : int
        Complex dimension (DOF of the mode).
    generators : tuple of str
        Exact generators of its prime ideal in Singular syntax, over ``ring`` (over
        F_p for a modular component that could not be lifted to Q).
    ring : Ring
        The ring of the generators.
    degree : int or None
        Degree of the component (for a point set: its number of complex points).
    route : str
        One of `ROUTES`, or a family's engine name (an identifier).
    certified : bool
        Whether the engine's answer is exact.
    notes : tuple of str
        How it was obtained and checked.
    certificate : str
        One sentence: how the component is proved (route and check), or, if it is not,
        what is missing.
    singular_equations : tuple of str or None
        Equations over ``ring`` that, with the generators, cut out exactly the points
        where the component itself is singular (`loopmodes.algebra.singular_locus`);
        ``()`` for a component known to be smooth; None where the route does not give
        them.
    singular_criterion : str
        How ``singular_equations`` were obtained: ``""`` (the component's own singular
        locus, Jacobian criterion) or ``"twist"`` (where the loop's twist Jacobian drops
        below the rank the component's dimension allows: its singular points, its meetings
        with other components and the points where the first-order DOF rises on a smooth
        branch, `loopmodes.algebra.twist_jacobian`).
    circuits : ExactCircuits or None
        The real circuits of a 1-DOF component counted exactly
        (`loopmodes.algebra.torus_circuits`); None where they are not (then they are
        counted by tracing).
    curve : (str, tuple of int) or None
        For a 1-DOF component isomorphic near its real points to a curve on the torus of
        two joints (the elimination route's four-joint loops and spherically closed
        chains): that curve's one equation (over ``ring``) and the two joints (1-based);
        None otherwise.
    """

    index: int
    dimension: int
    generators: tuple[str, ...]
    ring: Ring
    degree: int | None
    route: str
    certified: bool
    notes: tuple[str, ...] = ()
    certificate: str = ""
    singular_equations: tuple[str, ...] | None = None
    singular_criterion: str = ""
    circuits: ExactCircuits | None = None
    curve: tuple[str, tuple[int, ...]] | None = None

    def __post_init__(self) -> None:
        if self.route not in ROUTES and not self.route.isidentifier():
            raise ValueError(f"route must be one of {', '.join(ROUTES)} or a family's engine "
                             f"name, got {self.route!r}")  # fmt: skip

    @property
    def field(self) -> str:
        """Coefficient field of the generators (``"Q"``, ``"Q(sqrt(2))"``, ``"GF(p)"``)."""
        return self.ring.field_text()

    @property
    def exact(self) -> bool:
        """True if the generators are over the mechanism's own field (not only mod p)."""
        return not self.ring.is_modular

    @property
    def label(self) -> str:
        """How the component is known, for outputs: e.g. ``"singular, certified"`` or
        ``"modular (not certified)"``."""
        if self.route == "modular" or not self.certified:
            return f"{self.route} (not certified)"
        return f"{self.route}, certified"

    @cached_property
    def numeric(self) -> tuple[NumericPolynomial, ...]:
        """The generators with w replaced by its real value (exact components only)."""
        if not self.exact:
            raise ValueError("a component known only modulo p cannot be evaluated")
        return tuple(numeric_polynomial(g, self.ring) for g in self.generators)

    def __repr__(self) -> str:
        degree = "?" if self.degree is None else self.degree
        return (
            f"Component({self.index}: dim {self.dimension}, degree {degree}, "
            f"{len(self.generators)} generators over {self.field}; {self.label})"
        )
