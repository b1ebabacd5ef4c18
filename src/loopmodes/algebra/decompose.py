"""Irreducible components of an ideal's zero set: minimal associated primes (Singular).

`minimal_primes` runs ``minAssGTZ`` from ``primdec.lib`` (Gianni-Trager-Zacharias) and
returns one `Component` per minimal prime. For a `LoopIdeal` a component is a motion mode
(possibly without real points): its dimension, as a complex variety in the 2n variables
``c_i, s_i`` (the circle equations are in every prime), is the mode's number of degrees of
freedom; its generators are the mode's equations.

Primes are prime over the coefficient field of the ring (Q or Q(w)); a component may split
further over the complex numbers (absolute irreducibility is not tested here).

Singular prints each prime in a line-oriented form that does not depend on its display
settings::

    @@BEGIN <number of primes>
    @@COMPONENT
    @@DIM <dim(std(P))>
    @@DEG <mult(std(P))>
    <one generator per line, string(P[j]) with short=0>
    ...
    @@END

Each prime is given by its reduced Gröbner basis (``option(redSB)``), so the output is
canonical for a given ring.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import sympy as sp

from loopmodes.algebra.evaluate import NumericPolynomial, numeric_polynomial
from loopmodes.algebra.parse import PolynomialSyntaxError
from loopmodes.algebra.polynomials import trig_point, trig_variables
from loopmodes.algebra.ring import Ideal, Ring
from loopmodes.algebra.singular import (
    SingularFailed,
    run_singular,
    run_singular_processor_limited,
)
from loopmodes.limits import RUN_TIMEOUT
from loopmodes.tolerance import MEMBERSHIP

_BEGIN, _COMPONENT, _DIM, _END = "@@BEGIN", "@@COMPONENT", "@@DIM", "@@END"
_DEGREE = "@@DEG"


@dataclass(frozen=True)
class Component:
    """One irreducible component (minimal prime) of an ideal's zero set.

    Attributes
    ----------
    dimension : int
        Krull dimension of the prime, i.e. the complex dimension of the component in the
        ring's variables (for a loop ideal: the mode's degrees of freedom; -1 if the prime
        is the whole ring, which minAssGTZ never returns).
    generators : tuple of str
        Reduced Gröbner basis (degree reverse lexicographic order) in Singular syntax.
    ring : Ring
        The ring the generators live in.
    degree : int or None
        Degree of the component (``mult`` of its standard basis), when computed.
    """

    dimension: int
    generators: tuple[str, ...]
    ring: Ring
    degree: int | None = None

    def sympy(self) -> tuple[sp.Expr, ...]:
        """The generators as SymPy expressions (the parameter w kept as a symbol)."""
        return tuple(self.ring.to_sympy(g) for g in self.generators)

    @cached_property
    def numeric(self) -> tuple[NumericPolynomial, ...]:
        """The generators with w replaced by its real value, for numerical evaluation."""
        return tuple(numeric_polynomial(g, self.ring) for g in self.generators)

    def involves(self, variable: str) -> bool:
        """True if some generator contains ``variable``."""
        symbol = sp.Symbol(variable)
        return any(symbol in expr.free_symbols for expr in self.sympy())

    def residuals(self, theta) -> np.ndarray:
        """Relative residual of every generator at joint angles theta.

        Parameters
        ----------
        theta : array_like, shape (..., n)
            Joint angles, radians; the ring's variables must be ``c1, s1, ..., cn, sn``.

        Returns
        -------
        numpy.ndarray, shape (..., m)
            For each of the m generators, |g(x)| at x = (cos theta_1, sin theta_1, ...)
            over the sum of the absolute values of g's coefficients; see
            `NumericPolynomial.normalized`.
        """
        n = len(self.ring.variables) // 2
        if self.ring.variables != trig_variables(n):
            raise ValueError(
                f"joint angles need a ring in c1, s1, ..., cn, sn; this ring has "
                f"variables {', '.join(self.ring.variables)}"
            )
        theta = np.asarray(theta, dtype=float)
        if theta.ndim == 0 or theta.shape[-1] != n:
            raise ValueError(f"expected joint angles of shape (..., {n}), got shape {theta.shape}")
        point = trig_point(theta)
        return np.stack([p.normalized(point) for p in self.numeric], axis=-1)

    def contains(self, theta, tolerance: float = MEMBERSHIP) -> np.ndarray:
        """Whether configurations lie on the component, to a relative tolerance.

        Parameters
        ----------
        theta : array_like, shape (..., n)
            Joint angles, radians.
        tolerance : float, optional
            Largest relative residual (see `residuals`) accepted for every generator.

        Returns
        -------
        numpy.ndarray of bool, shape (...)
        """
        return np.all(self.residuals(theta) <= tolerance, axis=-1)

    def __str__(self) -> str:
        body = ", ".join(self.generators)
        return f"dim {self.dimension}: <{body}>"


METHODS = ("minAssGTZ", "minAssChar")
"""Singular's minimal-prime algorithms: Gianni-Trager-Zacharias, characteristic sets (the
latter not over algebraic extensions; each is much faster than the other on some loops)."""


def decomposition_script(ideal: Ideal, method: str = "minAssGTZ") -> str:
    """The Singular script that computes and prints the minimal primes of ``ideal``."""
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    return "\n".join(
        [
            'LIB "primdec.lib";',
            ideal.ring.declaration("R"),
            "short=0;",
            "option(redSB);",
            ideal.singular_definition("I"),
            f"list L={method}(I);",
            "int i; int j; ideal P;",
            f'print("{_BEGIN} "+string(size(L)));',
            "for (i=1; i<=size(L); i++) {",
            "  P=std(L[i]);",
            f'  print("{_COMPONENT}");',
            f'  print("{_DIM} "+string(dim(P)));',
            f'  print("{_DEGREE} "+string(mult(P)));',
            "  for (j=1; j<=ncols(P); j++) {",
            "    if (P[j]!=0) { print(string(P[j])); }",
            "  }",
            "}",
            f'print("{_END}");',
        ]
    )


def minimal_primes(
    ideal: Ideal,
    *,
    timeout: float = RUN_TIMEOUT,
    binary=None,
    method: str = "minAssGTZ",
    cancel=None,
    clock=None,
) -> tuple[Component, ...]:
    """Irreducible components of the zero set of an ideal, by Singular's ``minAssGTZ``.

    Parameters
    ----------
    ideal : Ideal
        E.g. a `LoopIdeal` from `loop_ideal`.
    timeout : float, optional
        Wall-time limit of the Singular run, seconds.
    binary : str or path-like, optional
        Singular binary to use instead of the installed one.
    method : {"minAssGTZ", "minAssChar"}
        Singular's algorithm (`METHODS`).
    cancel : threading.Event, optional
        Stops the run when set (see `loopmodes.algebra.singular.run_singular`).
    clock : loopmodes.limits.ProcessClock, optional
        Reads the processor time of the run (see `run_singular`).

    Returns
    -------
    tuple of Component
        Sorted by decreasing dimension, then by generators.

    Raises
    ------
    SingularNotFound, SingularTimeout, SingularFailed
        See `loopmodes.algebra.singular.run_singular`; SingularFailed also if the output
        cannot be read.
    """
    run = run_singular(
        decomposition_script(ideal, method), timeout=timeout, binary=binary, cancel=cancel,
        clock=clock,
    )  # fmt: skip
    return parse_components(run.output, ideal.ring)


def prime_degree(
    generators, ring: Ring, *, timeout: float, cancel=None, processor_seconds: float | None = None
) -> int:
    """Degree of the zero set of an ideal (``mult`` of its standard basis, Singular).

    Parameters
    ----------
    generators : sequence of str
        Generators in Singular syntax over ``ring``.
    timeout : float
        Seconds.
    processor_seconds : float, optional
        Also stop once Singular has used this much processor time
        (`loopmodes.algebra.singular.SingularProcessorLimit`).

    Returns
    -------
    int

    Raises
    ------
    SingularTimeout, SingularFailed
    """
    script = "\n".join(
        [
            ring.declaration("R"),
            "ideal P=std(ideal(" + ",".join(generators) + "));",
            'print("@@DEG "+string(mult(P)));',
        ]
    )
    if processor_seconds is None:
        run = run_singular(script, timeout=timeout, cancel=cancel)
    else:
        run = run_singular_processor_limited(script, processor_seconds=processor_seconds,
                                             timeout=timeout, cancel=cancel)  # fmt: skip
    for line in run.output.splitlines():
        if line.strip().startswith(_DEGREE):
            try:
                return int(line.strip()[len(_DEGREE) :])
            except ValueError:
                break
    raise SingularFailed("cannot read the degree from Singular's output", output=run.output)


_UNREAD_DIMENSION = -2
"""Dimension of a block whose ``@@DIM`` line has not been read (kept if none follows)."""


@dataclass
class _Block:
    """One ``@@COMPONENT`` block of `decomposition_script`'s output, as read so far."""

    dimension: int = _UNREAD_DIMENSION
    degree: int | None = None
    generators: list[str] = field(default_factory=list)


def _marked_int(line: str, marker: str, output: str) -> int:
    """The integer that follows ``marker`` on a result line such as ``@@DIM 2``.

    Raises
    ------
    SingularFailed
        If the rest of the line is not an integer.
    """
    try:
        return int(line[len(marker) :])
    except ValueError:
        raise SingularFailed(f"cannot read {line!r}", output=output) from None


def _result_section(output: str) -> tuple[int, list[str]]:
    """The announced number of components and the stripped lines between the markers.

    Raises
    ------
    SingularFailed
        If a marker is missing or the number cannot be read.
    """
    lines = [line.strip() for line in output.splitlines()]
    try:
        begin = next(i for i, line in enumerate(lines) if line.startswith(_BEGIN))
        end = next(i for i in range(len(lines) - 1, -1, -1) if lines[i] == _END)
    except StopIteration:
        raise SingularFailed(
            "Singular output is incomplete (no result markers)", output=output
        ) from None
    return _marked_int(lines[begin], _BEGIN, output), lines[begin + 1 : end]


def _read_block_line(line: str, blocks: list[_Block], output: str) -> None:
    """Add one non-empty line of the result section to the blocks read so far.

    A ``@@DEG`` line belongs to the current block while it has no generators, a ``@@DIM``
    line while its dimension is unread; after the dimension every line is a generator.

    Raises
    ------
    SingularFailed
        If the line fits nowhere or its number cannot be read.
    """
    current = blocks[-1] if blocks else None
    if line == _COMPONENT:
        blocks.append(_Block())
    elif current is not None and line.startswith(_DEGREE) and not current.generators:
        current.degree = _marked_int(line, _DEGREE, output)
    elif current is not None and current.dimension == _UNREAD_DIMENSION:
        if not line.startswith(_DIM):
            raise SingularFailed(f"unexpected line in Singular output: {line!r}", output=output)
        current.dimension = _marked_int(line, _DIM, output)
    elif current is not None:
        current.generators.append(line)
    else:
        raise SingularFailed(f"unexpected line in Singular output: {line!r}", output=output)


def _checked_component(block: _Block, ring: Ring, output: str) -> Component:
    """The `Component` of a block, once each generator is known to parse over ``ring``.

    Raises
    ------
    SingularFailed
        If a generator is not a polynomial of the ring.
    """
    for text in block.generators:
        try:
            ring.to_sympy(text)
        except PolynomialSyntaxError as exc:
            raise SingularFailed(f"cannot read a generator: {exc}", output=output) from None
    return Component(
        dimension=block.dimension,
        generators=tuple(block.generators),
        ring=ring,
        degree=block.degree,
    )


def parse_components(output: str, ring: Ring) -> tuple[Component, ...]:
    """Read the components printed by `decomposition_script`.

    Parameters
    ----------
    output : str
        Singular's standard output.
    ring : Ring
        The ring of the ideal.

    Returns
    -------
    tuple of Component
        Sorted by decreasing dimension, then by generators.

    Raises
    ------
    SingularFailed
        If the output is incomplete or malformed.
    """
    expected, section = _result_section(output)
    blocks: list[_Block] = []
    for line in section:
        if line:
            _read_block_line(line, blocks, output)
    if len(blocks) != expected:
        raise SingularFailed(
            f"Singular announced {expected} components but printed {len(blocks)}", output=output
        )
    components = [_checked_component(block, ring, output) for block in blocks]
    return tuple(sorted(components, key=lambda c: (-c.dimension, c.generators)))


def on_component(component: Component, theta, tolerance: float = MEMBERSHIP) -> np.ndarray:
    """Whether configurations lie on a component; see `Component.contains`.

    Parameters
    ----------
    component : Component
    theta : array_like, shape (..., n)
        Joint angles, radians.
    tolerance : float, optional

    Returns
    -------
    numpy.ndarray of bool, shape (...)
    """
    return component.contains(theta, tolerance)
