"""Families of spatial four-joint loops that are rigid for all but finitely many values.

A spatial 4R closed rigidly is cut at joints k, k + 1 as a spherical four-bar is
(`loopmodes.special.family_curve.cut_matrix`, ``sin(alpha_k) != 0``: the *twist* lift):
with x, y the third column and the translation of ``E = A^-1 M_{k+1}^-1`` and ``u``,
``v`` those of ``M_k = Tz(d_k) Tx(a_k) Rx(alpha_k)``, the loop closes iff

    x_z = cos(alpha_k),   y_z = d_k,   a_k x_y + sin(alpha_k) y_x = 0,
    a_k x_x - sin(alpha_k) y_y = 0,

(``(c_k, s_k) = (-x_y, x_x) / sin(alpha_k)`` lifts joint k, the rest of ``E`` joint
k + 1), so each member's configuration set is isomorphic to the common zeros ``W_u`` of
these four *conditions*, forms of bidegree (2, 2) in the half-angles x, y of the kept
joints, on P^1 x P^1 (theta = pi included).

The proof. Let W be their common zeros in (x, y, u) on each of the four charts of
P^1 x P^1, and P its minimal primes over Q (Singular's ``minAssGTZ``; three variables).

- A prime with ``P ∩ Q[u] != 0`` lies over the roots of that polynomial (a *vertical*
  prime: a mode or an assembly that exists for those values only, the mobile members of
  the family);
- a prime with ``P ∩ Q[u] = 0`` must be a curve (else the members move for all values:
  not treated here); its *critical* values are the u of its points where the 2 x 2
  minors of its generators' Jacobian in (x, y) vanish (where the curve is singular or
  tangent to a fibre);
- two primes meet over finitely many values.

All three are polynomials in u (``eliminate``), and so are the lift's ``sin(alpha_k)``
and the denominators. On an open interval J free of their roots, W over J is a disjoint
union of smooth curves, each a local graph over u; their real points over the closure of
J are compact, so projecting them onto J is a finite covering: every member over J has
the same number of real configurations, each isolated (rigid), and no motion mode. The
member's signature is therefore constant on J (`loopmodes.special.special_values`
analyses one rational member in each interval, and each root exactly).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from loopmodes.algebra.parametric import (
    Coordinate,
    NotTreated,
    OneParameter,
    U,
    X,
    Y,
    family_data,
    u_numerators,
)
from loopmodes.algebra.parse import parse_polynomial
from loopmodes.algebra.singular import BEGIN, END, SingularFailed, between_markers, run_singular
from loopmodes.model.mechanism import Mechanism
from loopmodes.special.candidates import (
    CHARTS,
    FLIPS,
    Exceptional,
    chart_text,
    irreducible_factors,
)
from loopmodes.special.family_curve import cut_joint, cut_matrix

BIDEGREE = (2, 2)
"""Bidegree of every condition as a form on P^1 x P^1."""


@dataclass(frozen=True)
class RigidFamily(OneParameter):
    """The conditions of a spatial four-joint family (see the module docstring).

    Attributes
    ----------
    coordinates : tuple of Coordinate
        The free parameter and its coordinate u.
    conditions : tuple of sympy.Poly
        The four conditions in x, y, u over QQ (denominators in u cleared).
    kept : (int, int)
        The joints whose half-angles are x and y.
    lifted : int
        The joint k lifted (with k + 1).
    exceptional : tuple of sympy.Poly
        Polynomials in u whose zeros are values where the construction changes
        (``sin(alpha_k)``, denominators).
    """

    coordinates: tuple[Coordinate, ...]
    conditions: tuple[sp.Poly, ...]
    kept: tuple[int, int]
    lifted: int
    exceptional: tuple[sp.Poly, ...]

    def describe(self) -> str:
        """One sentence for the proof: the coordinates and the construction."""
        i, j = self.kept
        k = self.lifted
        return (
            f"spatial 4R; x = tan(theta{i}/2), y = tan(theta{j}/2), "
            f"{self.coordinates[0].text()}; joints {k} and {k % 4 + 1} lifted (twist lift, "
            f"sin(alpha_{k}) != 0); four conditions of bidegree {BIDEGREE} on P1 x P1"
        )


def rigid_family(mechanism: Mechanism, parameter: str) -> RigidFamily:
    """The conditions of a one-parameter family of spatial four-joint loops.

    Raises
    ------
    loopmodes.algebra.parametric.NotTreated
        For two parameters, or fixed values outside Q (not written yet), or a loop without
        a joint whose twist can be lifted.
    """
    if not isinstance(parameter, str):
        raise NotTreated("the special curves of two parameters are computed for planar and "
                         "spherical four-bars only")  # fmt: skip
    data = family_data(mechanism, parameter)
    symbols = {c.symbol for c in data.coordinates}
    k = cut_joint(data.cos_sin, data.lengths, "spherical", symbols)
    e, kept = cut_matrix(data.cos_sin, data.lengths, k)
    cos_k, sin_k = data.cos_sin[k - 1]
    a, d = data.lengths[k - 1]
    scale = (1 + X**2) * (1 + Y**2)
    raw = (e[2, 2] - cos_k * scale, e[2, 3] - d * scale, a * e[1, 2] + sin_k * e[0, 3],
           a * e[0, 2] - sin_k * e[1, 3])  # fmt: skip
    conditions, denominators = [], []
    for expr in raw:
        numerator, denominator = sp.fraction(sp.together(sp.expand(expr)))
        try:
            poly = sp.Poly(sp.expand(numerator), X, Y, U, domain=sp.QQ)
        except (sp.PolynomialError, sp.CoercionFailed):
            raise NotTreated("the special values of a spatial four-joint family are computed "
                             "for fixed values in Q (cos and sin of the twists included)"
                             ) from None  # fmt: skip
        if not poly.is_zero:
            conditions.append(poly)
        denominators.append(denominator)
    exceptional = u_numerators([*denominators, sin_k, *data.denominators])
    return RigidFamily(data.coordinates, tuple(conditions), kept, k, tuple(exceptional))


def rigid_exceptional(family: RigidFamily, *, timeout: float, cancel=None) -> Exceptional:
    """The exceptional set of a rigid family (module docstring), as irreducible factors.

    Raises
    ------
    NotTreated
        If a prime dominating u is a surface (the members move for all values) or is
        critical everywhere.
    SingularError
        From the Singular run (a time-out included).
    """
    charts = [[chart_text(c, BIDEGREE, flip) for c in family.conditions] for flip in FLIPS]
    run = run_singular(_script(charts), timeout=timeout, cancel=cancel)
    found = _read(run.output, len(charts))
    pieces = []
    for chart, lines in zip(CHARTS, found, strict=True):
        for tag, polynomial in lines:
            if tag == "SURFACE":
                raise NotTreated(
                    f"on the chart {chart} the members move for every value of the parameter "
                    "(a family of mobile spatial loops): its special values are not computed"
                )
            if polynomial is None or polynomial.is_zero:
                raise NotTreated(
                    f"on the chart {chart} a component of the family is critical (or two meet) "
                    "for every value: its special values are not computed"
                )
            pieces.append(polynomial)
    pieces += list(family.exceptional)
    return Exceptional(factors=irreducible_factors(pieces), singular=())


def _script(charts: list[list[str]]) -> str:
    lines = ['LIB "primdec.lib";', "ring R=0,(x,y,u),dp;", "short=0;",
             "ideal W, J, E; list L; int i, j, k;", f'print("{BEGIN}");']  # fmt: skip
    for conditions in charts:
        lines += [
            f"W=ideal({','.join(conditions)});",
            'print("@@CHART");',
            "L=minAssGTZ(W);",
            "for (i=1; i<=size(L); i++) {",
            "  E=eliminate(L[i],x*y);",
            '  if (E[1]!=0) { print("@@V "+string(E)); }',
            "  else {",
            '    if (dim(std(L[i]))>1) { print("@@SURFACE 0"); }',
            "    else {",
            "      J=L[i]+minor(submat(jacob(L[i]),1..ncols(L[i]),1..2),2);",
            '      print("@@C "+string(eliminate(J,x*y)));',
            "    }",
            "  }",
            "  for (j=i+1; j<=size(L); j++) {",
            '    print("@@M "+string(eliminate(L[i]+L[j],x*y)));',
            "  }",
            "}",
        ]
    lines.append(f'print("{END}");')
    return "\n".join(lines)


def _read(output: str, count: int) -> list[list[tuple[str, sp.Poly | None]]]:
    """Per chart: (tag, the gcd of the printed polynomials in u) for each line."""
    body = between_markers(output, "special values")
    out: list[list[tuple[str, sp.Poly | None]]] = []
    for line in body:
        if line == "@@CHART":
            out.append([])
            continue
        if not line.startswith("@@") or not out:
            continue
        tag, _, text = line[2:].partition(" ")
        if tag == "SURFACE":
            out[-1].append((tag, None))
            continue
        g = sp.Integer(0)
        for generator in text.split(","):
            g = sp.gcd(g, parse_polynomial(generator, {"u": U}))
        out[-1].append((tag, sp.Poly(g, U, domain=sp.QQ)))
    if len(out) != count:
        raise SingularFailed("special values: unreadable Singular output", output=output)
    return out
