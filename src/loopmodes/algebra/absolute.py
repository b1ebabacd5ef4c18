"""Absolutely irreducible components of a prime, and which of them are real (Singular).

A minimal prime over Q or Q(w) (`loopmodes.algebra.decompose`) may split further over
the complex numbers: x^2 - 2 is prime over Q but its zero set is two points, each a
motion mode of its own when real. `absolute_components` asks Singular's
``absPrimdecGTZ`` (``primdec.lib``) for the absolutely irreducible components of one
prime. Singular does not take an algebraic extension as ground field there, so the
parameter w becomes a variable and its minimal polynomial joins the ideal; the
components with w at the ring's real value are kept.

Each absolute component comes over a number field Q(a) with the minimal polynomial of a
as its first generator; one root a_j of it gives one component over the complex numbers.
(The ideal Singular returns may carry lower-dimensional points besides; its
equidimensional part of top dimension, ``equidimMax``, is used.)
Those with a real a_j are defined over the reals (equal to their complex conjugate):
only they can be motion modes of the prime's dimension. Script output::

    @@BEGIN <number of absolute primes>
    @@COMPONENT <number of conjugates>
    @@DIM <dimension>
    @@W <generators of the elimination ideal in w and a, if w is a variable>
    @@GENS
    <one generator per line>
    @@END
"""

from __future__ import annotations

from dataclasses import dataclass

import mpmath
import numpy as np
import sympy as sp

from loopmodes.algebra.decompose import Component
from loopmodes.algebra.evaluate import NumericPolynomial
from loopmodes.algebra.parse import parse_polynomial
from loopmodes.algebra.singular import (
    SingularFailed,
    SingularProcessorLimit,
    SingularTimeout,
    run_singular_processor_limited,
)
from loopmodes.limits import RUN_TIMEOUT, Deadline

_DIGITS = 50  # working precision of the roots a_j
SEEDS = (1, 2, 3, 5, 8)
"""Seeds of Singular's random choices, tried in turn."""
ATTEMPT = 15.0
"""Processor seconds of Singular one seed may take before the next is tried (a bad draw
can run for minutes); processor time, so that a busy machine does not change which seed
answers."""


@dataclass(frozen=True)
class AbsoluteComponent:
    """One absolutely irreducible component of a prime, over the complex numbers.

    Attributes
    ----------
    dimension : int
    real : bool
        Defined over the reals (its number a_j is real).
    generators : tuple of NumericPolynomial
        In the prime's ring variables, a and w replaced by their values (complex).
    """

    dimension: int
    real: bool
    generators: tuple[NumericPolynomial, ...]

    def residual(self, point) -> np.ndarray:
        """Largest relative generator residual at points (c_i, s_i), shape (...)."""
        point = np.asarray(point, dtype=complex)
        return np.max([g.relative(point) for g in self.generators], axis=0)


def absolute_script(prime: Component, seed: int = 1) -> str:
    """The Singular script printing the absolute components of a prime.

    ``seed`` fixes Singular's random choices (absPrimdecGTZ draws a random primitive
    element; a bad draw can take very long, so `absolute_components` retries others).
    """
    ring = prime.ring
    variables = list(ring.variables)
    generators = list(prime.generators)
    if ring.minpoly is not None:
        variables = [ring.parameter, *variables]
        generators.append(ring.minpoly)
    others = "*".join(ring.variables)
    lines = [
        'LIB "primdec.lib";',
        f'system("random", {int(seed)});',
        f"ring R0=0,({','.join(variables)}),dp;",
        "short=0;",
        f"ideal P={','.join(generators)};",
        "def S=absPrimdecGTZ(P);",
        "setring S;",
        "short=0;",
        "int i; int j; ideal Q; ideal E;",
        'print("@@BEGIN "+string(size(absolute_primes)));',
        "for (i=1; i<=size(absolute_primes); i++) {",
        "  Q=equidimMax(absolute_primes[i][1]);",
        '  print("@@COMPONENT "+string(absolute_primes[i][2]));',
        '  print("@@DIM "+string(dim(std(Q))-0));',
    ]
    if ring.minpoly is not None:
        lines += [
            f"  E=eliminate(Q,{others});",
            '  print("@@W");',
            "  for (j=1; j<=ncols(E); j++) { if (E[j]!=0) { print(string(E[j])); } }",
        ]
    lines += [
        '  print("@@GENS");',
        "  for (j=1; j<=ncols(Q); j++) { if (Q[j]!=0) { print(string(Q[j])); } }",
        "}",
        'print("@@END");',
    ]
    return "\n".join(lines)


def absolute_components(
    prime: Component, *, timeout: float = RUN_TIMEOUT, binary=None
) -> tuple[AbsoluteComponent, ...]:
    """The absolutely irreducible components of a prime, with w at its real value.

    Parameters
    ----------
    prime : loopmodes.algebra.decompose.Component
    timeout : float, optional
        Wall-time limit of all the attempts, seconds (each seed gets `ATTEMPT` seconds of
        Singular's processor time).
    binary : path-like, optional

    Returns
    -------
    tuple of AbsoluteComponent

    Raises
    ------
    SingularNotFound, SingularTimeout, SingularFailed
        (SingularTimeout once every seed in `SEEDS` was tried or the time is spent.)
    """
    deadline = Deadline.after(timeout)
    for seed in SEEDS:
        if deadline.remaining() <= 0:
            raise SingularTimeout(f"absPrimdecGTZ did not finish within {timeout:g} s",
                                  timeout=timeout, elapsed=timeout)  # fmt: skip
        try:
            run = run_singular_processor_limited(
                absolute_script(prime, seed), processor_seconds=ATTEMPT,
                timeout=deadline.remaining(), binary=binary,
            )  # fmt: skip
        except SingularProcessorLimit:  # this seed's draw is slow: the next one
            if seed == SEEDS[-1]:
                raise SingularTimeout(
                    f"absPrimdecGTZ took more than {ATTEMPT:g} s of processor time with "
                    f"each of the seeds {list(SEEDS)}",
                    timeout=ATTEMPT,
                    elapsed=ATTEMPT,
                ) from None
            continue
        return parse_absolute(run.output, prime)
    raise AssertionError("unreachable")


def parse_absolute(output: str, prime: Component) -> tuple[AbsoluteComponent, ...]:
    """Read the output of `absolute_script` (see the module docstring)."""
    lines = [line.strip() for line in output.splitlines() if line.strip()]
    try:
        begin = next(i for i, x in enumerate(lines) if x.startswith("@@BEGIN"))
        end = max(i for i, x in enumerate(lines) if x == "@@END")
    except (StopIteration, ValueError):
        raise SingularFailed("absPrimdecGTZ output is incomplete", output=output) from None
    blocks: list[dict] = []
    section = None
    for line in lines[begin + 1 : end]:
        if line.startswith("@@COMPONENT"):
            blocks.append({"dim": None, "w": [], "gens": []})
        elif line.startswith("@@DIM") and blocks:
            blocks[-1]["dim"] = int(line.split()[1])
        elif line == "@@W":
            section = "w"
        elif line == "@@GENS":
            section = "gens"
        elif blocks and section:
            blocks[-1][section].append(line)
        else:
            raise SingularFailed(
                f"unexpected line in absPrimdecGTZ output: {line!r}", output=output
            )
    out: list[AbsoluteComponent] = []
    for block in blocks:
        out += _components(block, prime)
    return tuple(out)


def _components(block: dict, prime: Component) -> list[AbsoluteComponent]:
    ring = prime.ring
    names = {v: sp.Symbol(v) for v in ring.variables}
    a, w = sp.Symbol("a"), sp.Symbol(ring.parameter)
    names["a"] = a
    if ring.minpoly is not None:
        names[ring.parameter] = w
    gens = [parse_polynomial(text, names) for text in block["gens"]]
    minpoly = next((g for g in gens if g.free_symbols <= {a} and g.has(a)), None)
    variables = {names[v] for v in ring.variables}
    rest = [g for g in gens if g.free_symbols & variables]  # (the others fix a and w)
    # a context of its own: mpmath.workdps changes one precision for every thread, and
    # this runs beside the structured route (which sets its own) while Singular is checked
    ctx = mpmath.MPContext()
    ctx.dps = _DIGITS
    if minpoly is None:
        roots = [ctx.mpf(0)]
    else:
        coeffs = [ctx.mpf(sp.Rational(c).p) / sp.Rational(c).q
                  for c in sp.Poly(minpoly, a).all_coeffs()]  # fmt: skip
        roots = ctx.polyroots(coeffs, maxsteps=500, extraprec=500)
    w_value = None if ring.minpoly is None else ctx.mpf(str(sp.N(ring.parameter_expr, 60)))
    out = []
    for root in roots:
        if w_value is not None and not _w_matches(block["w"], names, a, w, root, w_value, ctx):
            continue
        values = {a: root} if w_value is None else {a: root, w: w_value}
        numeric = tuple(_numeric(g, values, ring, ctx) for g in rest)
        real = abs(ctx.im(root)) < ctx.mpf(10) ** (-_DIGITS // 3) * (1 + abs(root))
        out.append(AbsoluteComponent(block["dim"], bool(real), numeric))
    return out


def _w_matches(texts, names, a, w, root, w_value, ctx) -> bool:
    """True if the elimination ideal in (w, a) vanishes at (w_value, root)."""
    for text in texts:
        g = parse_polynomial(text, names)
        value = _evaluate(g, {a: root, w: w_value}, ctx)
        size = abs(_evaluate(_absolute(g), {a: abs(root), w: abs(w_value)}, ctx))
        if abs(value) > ctx.mpf(10) ** (-_DIGITS // 3) * max(size, 1):
            return False
    return True


def _absolute(expr: sp.Expr) -> sp.Expr:
    """The polynomial with every coefficient replaced by its absolute value."""
    poly = sp.Poly(expr, *sorted(expr.free_symbols, key=str))
    return sum((abs(c) * sp.Mul(*(s**e for s, e in zip(poly.gens, m, strict=True)))
                for m, c in poly.terms()), sp.Integer(0))  # fmt: skip


def _evaluate(expr: sp.Expr, values: dict, ctx):
    poly = sp.Poly(expr, *sorted(expr.free_symbols, key=str)) if expr.free_symbols else None
    if poly is None:
        return ctx.mpf(sp.Rational(expr).p) / sp.Rational(expr).q
    total = ctx.mpc(0)
    for monom, c in poly.terms():
        term = ctx.mpf(sp.Rational(c).p) / sp.Rational(c).q
        for s, e in zip(poly.gens, monom, strict=True):
            term *= values[s] ** e
        total += term
    return total


def _numeric(expr: sp.Expr, values: dict, ring, ctx) -> NumericPolynomial:
    """A generator with a (and w) replaced by numbers, as a complex NumericPolynomial."""
    symbols = [sp.Symbol(v) for v in ring.variables]
    keep = set(symbols)
    poly = sp.Poly(expr, *symbols, *sorted(expr.free_symbols - keep, key=str))
    n = len(symbols)
    terms: dict[tuple, object] = {}
    for monom, c in poly.terms():
        coefficient = ctx.mpf(sp.Rational(c).p) / sp.Rational(c).q
        for s, e in zip(poly.gens[n:], monom[n:], strict=True):
            coefficient *= values[s] ** e
        key = tuple(monom[:n])
        terms[key] = terms.get(key, 0) + coefficient
    monomials = list(terms) or [(0,) * n]
    scale = max((abs(x) for x in terms.values()), default=1) or 1  # no float overflow
    return NumericPolynomial(
        exponents=np.array(monomials, dtype=int).reshape(len(monomials), n),
        coefficients=np.array([complex(terms.get(m, 0) / scale) for m in monomials]),
    )
