"""Irreducible components of a loop from its projection onto n - 2 joints, proved.

`loopmodes.algebra.projection` writes the configuration set V of a revolute loop as the
zero set of a few conditions on the torus T of m = n - 2 kept joints (the other two
joints are polynomial in them). Components of V are then components of that zero set,
and their prime ideals in all the joint variables are the torus primes plus the lift
equations. Three cases are proved here without a Gröbner basis of the whole loop ideal:

Hypersurface (`Projection.hypersurface`: planar and spherical loops of any length, and
chains closed by a spherical joint, `loopmodes.algebra.spherical_projection`, where the
projection is injective and an isomorphism off the lift's denominator: there only the
case of one component is treated, whose equations are the loop equations)
    V is isomorphic to ``F = 0`` in T, a smooth irreducible variety, so V has pure
    dimension m - 1 (n - 3 DOF) and no isolated points. In half-angle coordinates
    ``t_i = tan(theta_i / 2)`` the part of T with no ``theta_i = pi`` is the affine space
    minus ``prod (1 + t_i^2) = 0``, whose coordinate ring is a unique factorisation
    domain: its components of ``F = 0`` are the irreducible factors of ``F(t)`` over the
    mechanism's field (Singular ``factorize``). The others lie in some torus
    ``theta_i = pi`` and, having dimension m - 1, are that whole torus, which happens
    exactly when F vanishes on it (checked exactly by the projection). The prime of a
    factor f comes from exponential coordinates (`torus_prime`).
Four joints and fewer (m <= 2)
    The curves are the factors of the gcd of the conditions in half-angle form (over the
    field); the rest of the zero set off ``theta_i = pi`` is finite: Singular's minimal
    primes of the conditions saturated by that gcd and by ``prod(1 + c_i)`` (a
    zero-dimensional ideal). On each torus ``theta_i = pi`` (a circle) the conditions
    vanish identically (the circle is a component) or have finitely many zeros (their
    minimal primes). A point lying on one of the curves is not a component.
Spatial loops of five or six joints (more than two kept joints)
    One irreducible component and nothing else, proved by a free module over linear forms
    (`loopmodes.algebra.noether`); otherwise declined.

Everything runs in Singular over the mechanism's field (Q or Q(w)); every step is exact.
Each component's prime is returned as its reduced Gröbner basis in the mechanism's ring
(degree reverse lexicographic), with its dimension and degree.
"""

from __future__ import annotations

from loopmodes.algebra.decompose import Component
from loopmodes.algebra.noether import noether_components
from loopmodes.algebra.projection import Projection
from loopmodes.algebra.proved import NotTreated, ProvedComponent
from loopmodes.algebra.singular import SingularFailed, run_singular
from loopmodes.algebra.torus_prime import torus_prime

_FACTORS, _END = "@@FACTORS", "@@END"


def torus_components(
    projection: Projection, *, timeout: float, cancel=None
) -> tuple[tuple[ProvedComponent, ...], tuple[str, ...]]:
    """Every irreducible component of the configuration set, with its proof.

    Parameters
    ----------
    projection : Projection
    timeout : float
        Seconds for each Singular run.
    cancel : threading.Event, optional

    Returns
    -------
    components : tuple of ProvedComponent
        Sorted by decreasing dimension.
    notes : tuple of str
        What was proved for the whole set.

    Raises
    ------
    NotTreated
        If the projection is not a hypersurface, keeps more than two joints and is not
        one component proved by `loopmodes.algebra.noether`.
    SingularError
        From a Singular run.
    """
    if projection.hypersurface:
        return _hypersurface(projection, timeout=timeout, cancel=cancel)
    if len(projection.kept) <= 2:
        return _low_dimensional(projection, timeout=timeout, cancel=cancel)
    try:
        return noether_components(projection, timeout=timeout, cancel=cancel)
    except NotTreated as exc:
        raise NotTreated(
            f"the projection onto joints {', '.join(map(str, projection.kept))} is not a "
            "hypersurface (the loop is neither planar nor spherical) and keeps more than two "
            f"joints; {exc}"
        ) from None


# ----- Singular scripts ----------------------------------------------------------------
def _half_ring(projection: Projection) -> str:
    return projection.half_angle.declaration("T")


def _factor_script(polynomial: str, projection: Projection) -> str:
    """Irreducible factors over the field (without constants), one per line."""
    return "\n".join(
        [
            _half_ring(projection),
            "short=0;",
            f"poly f={polynomial};",
            "list L=factorize(f);",
            "int j;",
            f'print("{_FACTORS}");',
            "for (j=1; j<=ncols(L[1]); j++) {",
            '  if (deg(L[1][j])>0) { print("@@F "+string(L[2][j])+" "+string(L[1][j])); }',
            "}",
            f'print("{_END}");',
        ]
    )


def _read_factors(output: str) -> list[str]:
    lines = [line.strip() for line in output.splitlines()]
    try:
        begin, end = lines.index(_FACTORS), lines.index(_END)
    except ValueError:
        raise SingularFailed("incomplete Singular output (factors)", output=output) from None
    return [line[4:] for line in lines[begin + 1 : end] if line.startswith("@@F ")]


def _low_script(projection: Projection) -> str:
    """Singular script of the case m <= 2 (see the module docstring): the charts
    ``theta_i = pi``, the gcd of the half-angle conditions and its factors, and the
    zero-dimensional rest off ``theta_i = pi`` and off the curves, as torus primes."""
    ring = projection.ring
    kept = projection.kept
    circles = list(projection.kept_circles)
    conditions = ",".join(projection.conditions) or "0"
    lines = [ring.declaration("R"), "short=0;", "option(redSB);", 'LIB "primdec.lib";',
             'LIB "elim.lib";', f"ideal C={conditions};", "ideal P; list L; int i; int j;",
             "proc show(string tag, list L, int free) { int i; int j; ideal P;"
             " for (i=1; i<=size(L); i++) { P=std(L[i]); if (dim(P)>=0) {"
             '  print("@@P "+tag+" "+string(dim(P)-free));'
             '  for (j=1; j<=ncols(P); j++) { if (P[j]!=0) { print("@@G "+string(P[j])); } }'
             '  print("@@E"); } } }']  # fmt: skip
    lines.append(f'print("{_FACTORS}");')
    if len(kept) == 1:
        lines.append(f'L=minAssGTZ(C+ideal({circles[0]})); show("rest",L,4);')
    else:
        for i in kept:
            others = [c for c in circles if not c.startswith(f"c{i}^")]
            lines.append(
                f"P=simplify(reduce(subst(subst(C,c{i},-1),s{i},0),std(ideal({others[0]}))),2);"
            )
            lines.append(
                f'if (size(P)==0) {{ print("@@WHOLE {i}"); }} else {{'
                f' L=minAssGTZ(P+ideal(c{i}+1,s{i},{others[0]})); show("pi{i}",L,4); }}'
            )
        t = projection.half_angle.variables
        half = projection.half_angle
        if half.is_rational:
            lines.append(f"ring T=0,({','.join(t)}),dp;")
        else:
            lines.append(f"ring T=(0,{half.parameter}),({','.join(t)}),dp; minpoly={half.minpoly};")
        lines += [
            "short=0;",
            "ideal CT=" + ",".join(projection.half_angle_conditions) + ";",
            "poly g=CT[1]; int j;",
            "for (j=2; j<=ncols(CT); j++) { g=gcd(g,CT[j]); }",
            "poly D=" + "*".join(f"(1+{v}^2)" for v in t) + ";",
            "int i; poly o; list q;",
            f"for (i=1; i<={len(t)}; i++) {{ o=1+var(i)^2; q=division(g,o);",
            "  while (deg(g)>0 and q[2][1,1]==0) { g=q[1][1,1]; q=division(g,o); } }",
            "if (deg(g)>0) { list F=factorize(g,2);"
            "  for (j=1; j<=ncols(F[1]); j++) {"
            '    if (deg(F[1][j])>0) { print("@@F "+string(F[1][j])); } } }',
            "ideal Q; for (j=1; j<=ncols(CT); j++) { Q=Q,division(CT[j],g)[1][1,1]; }",
            "def S=sat(simplify(Q,2),g*D);",
            'ideal Z; if (typeof(S)=="list") { Z=S[1]; } else { Z=S; }',
        ]
        # the points off theta = pi and off the curves, to the torus by elimination
        names = ",".join(t) + "," + ",".join(f"c{i},s{i}" for i in kept)
        if half.is_rational:
            lines.append(f"ring RT=0,({names}),(dp({len(t)}),dp({2 * len(kept)}));")
        else:
            lines.append(
                f"ring RT=(0,{half.parameter}),({names}),(dp({len(t)}),dp({2 * len(kept)}));"
                f" minpoly={half.minpoly};"
            )
        graph = ",".join(f"c{i}*(1+t{i}^2)-(1-t{i}^2),s{i}*(1+t{i}^2)-2*t{i}" for i in kept)
        lines += [
            "short=0;",
            "ideal Z=imap(T,Z); list LZ; if (dim(std(Z))>=0) { LZ=minAssGTZ(Z); }",
            "list M; ideal G;",
            f"for (i=1; i<=size(LZ); i++) {{ G=LZ[i]+ideal({graph});"
            " M=insert(M,eliminate(G," + "*".join(t) + "),size(M)); }",
            f'show("rest",M,{len(t)});',
        ]
    lines.append(f'print("{_END}");')
    return "\n".join(lines)


def _read_low(output: str):
    """Factors, whole tori theta_i = pi, and zero-dimensional primes (tag, generators)."""
    lines = [line.strip() for line in output.splitlines()]
    try:
        begin, end = lines.index(_FACTORS), lines.index(_END)
    except ValueError:
        raise SingularFailed("incomplete Singular output", output=output) from None
    factors, whole, points = [], [], []
    current = None
    for line in lines[begin + 1 : end]:
        tag, _, rest = line.partition(" ")
        if tag == "@@F":
            factors.append(rest)
        elif tag == "@@WHOLE":
            whole.append(int(rest))
        elif tag == "@@P":
            label, _, dim = rest.partition(" ")
            current = (label, int(dim), [])
        elif tag == "@@G" and current is not None:
            current[2].append(rest)
        elif tag == "@@E" and current is not None:
            points.append(current)
            current = None
    return factors, whole, points


def _containment_script(projection: Projection, curves, points) -> str:
    """For each point set: the indices of the curves it lies on (``@@ON k j``)."""
    lines = [projection.ring.declaration("R"), "short=0;", "ideal P; ideal Q;"]
    for k, (_, _, generators) in enumerate(points):
        lines.append("P=std(ideal(" + ",".join(generators) + "));")
        for j, curve in enumerate(curves):
            lines.append(
                "Q=" + ",".join(curve) + f'; if (size(reduce(Q,P))==0) {{ print("@@ON {k} {j}"); }}'
            )
    lines.append('print("@@DONE");')
    return "\n".join(lines)


# ----- the two cases -------------------------------------------------------------------
def _hypersurface(projection: Projection, *, timeout, cancel):
    kept = projection.kept
    circles = list(projection.kept_circles)
    lifts = list(projection.lift_equations)
    main = projection.half_angle_main
    dimension = len(kept) - 1
    field = projection.ring.field_text()
    found: list[ProvedComponent] = []

    def add(generators, proof, dim=dimension, factor=None, locked=()):
        prime = Component(dimension=dim, generators=tuple([*generators, *circles, *lifts]),
                          ring=projection.ring, degree=None)  # fmt: skip
        on_torus = tuple(generators) if factor is not None else ()
        found.append(ProvedComponent(prime, proof, factor, locked, on_torus))

    if main.strip() == "0" and projection.denominator:
        raise NotTreated("the condition of the spherical projection vanishes identically")
    if main.strip() == "0":
        add([], "the loop equations leave the kept joints free: the whole torus of joints "
            + ", ".join(map(str, kept)), len(kept))  # fmt: skip
    else:
        factors: list[tuple[int, str]] = []
        if any(v in main for v in projection.half_angle.variables):
            run = run_singular(_factor_script(main, projection), timeout=timeout, cancel=cancel)
            factors = [(int(k), f) for k, _, f in
                       (line.partition(" ") for line in _read_factors(run.output))]  # fmt: skip
        alone = len(factors) == 1 and factors[0][0] == 1 and not projection.main_on_pi
        if projection.denominator:
            return _spherical(projection, factors, alone)
        for _, f in factors:
            proof = (f"the irreducible factor {_short(f)} of the hypersurface equation in "
                     f"half-angle coordinates (factorised over {field} by Singular)")  # fmt: skip
            if alone:
                # F has no other factor and vanishes on no torus theta_i = pi: its zero set
                # on the torus is this component, and (F, circles) its prime
                add([projection.main], proof + "; the equation alone, with the circles, is "
                    "its prime (no other factor, no torus theta = pi on it)", factor=f)  # fmt: skip
            else:
                add(torus_prime(f, projection), proof + "; its prime from exponential "
                    "coordinates", factor=f)  # fmt: skip
        for i in projection.main_on_pi:
            rest = [c for c in circles if not c.startswith(f"c{i}^")]
            prime = Component(dimension=dimension, generators=(f"c{i}+1", f"s{i}", *rest, *lifts),
                              ring=projection.ring, degree=None)  # fmt: skip
            found.append(ProvedComponent(
                prime, f"the torus theta{i} = pi, on which the hypersurface equation vanishes "
                "identically (a component of the hypersurface)", None, (i,)))  # fmt: skip
    notes = (
        f"elimination route: {projection.describe()}; checked exactly: this set is the "
        f"hypersurface of one equation in the torus of those {len(kept)} joints, so every "
        f"component has dimension {dimension} (no zero-dimensional component; a component "
        "may still have isolated real points, where its real part does not move)",
    )
    return _sorted(found), notes


def _spherical(projection: Projection, factors: list[tuple[int, str]], alone: bool):
    """The hypersurface case of a spherical closure (`loopmodes.algebra.spherical_projection`):
    one component when the equation has one simple factor and vanishes on no torus
    ``theta_i = pi``; the loop equations are then its equations."""
    if not factors:
        return (), ("elimination route: the spherical projection's condition has no zero "
                    "on the torus",)  # fmt: skip
    if not alone:
        raise NotTreated(
            "the spherical projection's condition has "
            + (f"{len(factors)} factors" if len(factors) > 1 else "a repeated factor")
            + (" and vanishes on a torus theta = pi" if projection.main_on_pi else "")
            + ": each component's prime would need a saturation by the lift's denominator "
            "(not built)"
        )
    ((_, f),) = factors
    dimension = len(projection.kept) - 1
    prime = Component(dimension=dimension, generators=projection.loop_equations,
                      ring=projection.ring, degree=None)  # fmt: skip
    proof = (
        f"the irreducible factor {_short(f)} of the hypersurface equation in half-angle "
        f"coordinates (factorised over {projection.ring.field_text()} by Singular), its only "
        "factor, vanishing on no torus theta = pi: the only component, so the loop "
        "equations are its equations"
    )
    notes = (
        f"elimination route: {projection.describe()}; checked exactly: the loop's projection "
        f"onto those {len(projection.kept)} joints is injective into the hypersurface of "
        "that condition and an isomorphism off the lift's denominator, which vanishes on no "
        f"factor, so every component has dimension {dimension} (no isolated complex "
        "configuration; a component may still have isolated real points)",
    )
    return (ProvedComponent(prime, proof, f, (), (projection.main,)),), notes


def _low_dimensional(projection: Projection, *, timeout, cancel):
    circles = list(projection.kept_circles)
    lifts = list(projection.lift_equations)
    field = projection.ring.field_text()
    run = run_singular(_low_script(projection), timeout=timeout, cancel=cancel)
    factors, whole, points = _read_low(run.output)
    found: list[ProvedComponent] = []

    def add(generators, dimension, proof, factor=None, locked=(), on_torus=()):
        prime = Component(dimension=dimension, generators=tuple([*generators, *lifts]),
                          ring=projection.ring, degree=None)  # fmt: skip
        found.append(ProvedComponent(prime, proof, factor, locked, tuple(on_torus)))

    curves = []
    for f in factors:
        exponential = torus_prime(f, projection)
        generators = [*exponential, *circles]
        curves.append(generators)
        add(generators, 1,
            f"the irreducible factor {_short(f)} of the gcd of the conditions in "
            f"half-angle coordinates (factorised over {field} by Singular); its prime from "
            "exponential coordinates", factor=f, on_torus=exponential)  # fmt: skip
    for i in whole:
        rest = [c for c in circles if not c.startswith(f"c{i}^")]
        generators = [f"c{i}+1", f"s{i}", *rest]
        curves.append(generators)
        add(generators, 1,
            f"the circle theta{i} = pi, on which every condition vanishes identically",
            locked=(i,))  # fmt: skip
    if points:
        check = run_singular(_containment_script(projection, curves, points),
                             timeout=timeout, cancel=cancel)  # fmt: skip
        on = {int(a) for a, _ in (line.split()[1:] for line in check.output.splitlines()
                                   if line.startswith("@@ON"))}  # fmt: skip
        seen: list[tuple[str, ...]] = []
        for k, (label, dimension, generators) in enumerate(points):
            key = tuple(sorted(generators))
            if k in on or key in seen:
                continue
            seen.append(key)
            where = ("off theta = pi and off every curve (the conditions saturated by the "
                     "curves and by theta_i = pi, minimal primes by Singular)"
                     if label == "rest" else
                     f"on the circle theta{label[2:]} = pi (minimal primes of the conditions "
                     "there), on no curve")  # fmt: skip
            add(generators, dimension, f"a set of isolated configurations {where}")
    notes = (
        f"elimination route: {projection.describe()}; checked exactly: the curves are the "
        "factors of the conditions' gcd, the isolated configurations the zero-dimensional "
        "rest, both off and on theta_i = pi",
    )
    return _sorted(found), notes


def _sorted(components):
    return tuple(sorted(components, key=lambda c: (-c.prime.dimension, c.prime.generators)))


def _short(text: str, limit: int = 60) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."
