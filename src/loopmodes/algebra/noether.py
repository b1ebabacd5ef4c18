"""A projected configuration set proved irreducible through a free module over linear forms.

`loopmodes.algebra.projection` writes the configuration set V of a revolute loop as the
zero set V' of the conditions and circle equations (the ideal I') on the torus of the
kept joints; the two other joints follow polynomially, so V and V' are isomorphic. When
V' is neither a hypersurface nor a set of curves on a torus of two joints (a spatial
loop of five or six joints), the other cases of `loopmodes.algebra.torus` do not apply.
This module proves, without a primary decomposition, that V' is one irreducible
component of dimension d (with, for d = 1, finitely many isolated configurations beside
it) and gives its prime ideal, from exact computations by Singular
over K = Q (a number field of twists in whole degrees is declined: there the Gröbner
bases take minutes):

1. *Noether position.* With d new variables ``X_k = l_k(y)`` (fixed linear forms in
   the kept joints' variables y), the reduced Gröbner basis G of
   ``I' + (X_k - l_k)`` in a block order that ranks every y-monomial above the X's is
   computed. If no leading monomial of G involves an X and every y-variable has a pure
   power among them, then the normal forms are the K[X]-combinations of the finitely
   many standard y-monomials, uniquely: the coordinate ring ``M = K[y, X] / I'_X`` is a
   *free* K[X]-module of finite rank r (r standard monomials). Finite: V' -> K^d (by the
   l_k) is finite and onto on every component, so every component has dimension d.
   Free, hence torsion-free: no associated prime meets K[X] \\ 0, so there is no
   component of smaller dimension and no embedded one.
   *Torsion* (d = 1 only): if leading monomials involve X, let h in K[X] be the product
   of those elements' leading coefficients. Over K[X, 1/h] the basis has unit leading
   coefficients, so M[1/h] is free and all torsion lies over the roots of h:
   ``E = I'_X : h^infinity`` is the part of every component that dominates X (Gianni,
   Trager and Zacharias), and the checks above and below are made on E (it must be
   free). Every configuration off V(E) lies over a root of h: the isolated ones are
   ``V((I'_X + (h)) : E^infinity)``, a zero-dimensional set whose minimal primes Singular
   gives. None of this depends on the monomial order, or on where h comes from (any
   nonzero h in K[X] whose E passes the checks will do), so the checks also run in a
   *degree order* (`noether_script` with a hint: the variable of the form's last term
   ranked first, so that ``X - l`` eliminates it, X last), raced against the block order
   (`_first_certificate`): its basis is often much faster (the line-symmetric Bricard:
   3.5 s against 15-22 s), sometimes much slower (the plane-symmetric Bricard: more than
   100 s against 3 s). There h is the eliminant of X of ``I'_X : f^infinity``, f a
   polynomial that vanishes on the curves' projection onto two joints
   (`loopmodes.algebra.torsion_hint`); a wrong f only makes a check fail.
2. *A reduced fibre.* At a rational point x of K^d, ``M / (X - x) M`` is the fibre's
   ring (dimension r, as M is free); its Gröbner basis gives its dimension (``vdim``),
   and the minimal polynomial m of a linear form u on it (the univariate element of a
   Gröbner basis with u as the last variable). If deg m = vdim and m is square-free,
   the fibre is r distinct reduced points separated by u. A free module with a reduced
   fibre is étale over K^d near x, so I' is reduced along every component (each meets
   the fibre, being finite and onto), and with no embedded component it is radical.
3. *One Galois orbit.* Each fibre point lies on exactly one component (étale), and a
   component defined over K is Galois-stable, so the irreducible factors of m over K
   bound the number of components. One factor: V' is irreducible over K, and I' (radical
   with one minimal prime) is prime.

If any check fails (a leading monomial with an X after the torsion is split off; a
missing pure power; no square-free minimal polynomial at the points tried; several
orbits, i.e. possibly several components), the route declines (`NotTreated`) and says
which check failed.
"""

from __future__ import annotations

import threading
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from dataclasses import dataclass

from loopmodes.algebra.decompose import Component
from loopmodes.algebra.projection import Projection
from loopmodes.algebra.proved import NotTreated, ProvedComponent
from loopmodes.algebra.singular import (
    SingularFailed,
    SingularProcessorLimit,
    run_singular_processor_limited,
)
from loopmodes.algebra.torsion_hint import curve_hint

_BEGIN, _END = "@@NOETHER", "@@END"
MODULAR_PRIME = 536870909
"""The prime of the dimension guess (the largest below 2^29); the dimension is then
proved by the free module over exactly that many forms."""
MAX_KEPT = 4
"""The most kept joints the check is tried on (six-joint loops)."""
EXACT_PROCESSOR_SECONDS = 45.0
"""Singular's processor time for the exact check (processor time, so that whether the
route answers does not depend on how busy the machine is); beyond it the route declines.
The line-symmetric Bricard's exact basis takes 25-31 s of it on 2 shared cores (at 30 s
the check declined on one run in three)."""
HINT_SECONDS = 20.0
"""Wall seconds for the elimination that gives the degree order its hint
(`loopmodes.algebra.torsion_hint`; 0.07 s on the line-symmetric Bricard). Without the
hint only the block order runs: the route is the same exact one, perhaps slower."""
FILTER_PROCESSOR_SECONDS = 10.0
"""Singular's processor time for the dimension and for each modular filter run."""
FORM_STYLES = (0, 1, 2)
"""The styles of linear forms tried (`linear_forms`), sparsest first."""
FIBRES = ((1, 3), (2, 7), (-3, 5))
"""Rational fibre coordinates tried, as (numerator, denominator) seeds: the k-th form is
held at ``numerator * (k + 1) / denominator`` (a fibre where the minimal polynomial is
not square-free, or the form does not separate, is followed by the next)."""


@dataclass(frozen=True)
class NoetherCertificate:
    """What the three checks found (see the module docstring).

    Attributes
    ----------
    dimension : int
        d, the number of linear forms the module is free over.
    rank : int
        r, the number of standard monomials (the degree of V' over K^d).
    degree : int
        The degree of V' in the kept joints' variables (Singular's ``mult``).
    fibre : tuple of str
        The fibre point, one rational per form.
    orbits : tuple of int
        Degrees of the irreducible factors of the minimal polynomial at that fibre.
    forms : tuple of str
        The linear forms l_k.
    torsion : int
        Basis elements whose leading monomial involved the form (one form only): their
        leading coefficients' product h was saturated away; 0 if M itself is free.
    curve : tuple of str
        The torsion-free part ``I' : h^infinity`` in the kept joints' variables (the
        checks above are of it); empty when there was no torsion (it is I').
    points : tuple of tuple of str
        The minimal primes of the isolated configurations (kept joints' variables).
    substituted : str
        The variable that ``X1 - form`` eliminated in the degree order (`noether_script`
        with a hint); empty for the block order.
    """

    dimension: int
    rank: int
    degree: int
    fibre: tuple[str, ...]
    orbits: tuple[int, ...]
    forms: tuple[str, ...]
    torsion: int = 0
    curve: tuple[str, ...] = ()
    points: tuple[tuple[str, ...], ...] = ()
    substituted: str = ""


def linear_forms(variables, count: int, style: int = 0) -> tuple[str, ...]:
    """``count`` linear forms in the kept joints' variables, of `FORM_STYLES` ``style``.

    Style 0 is the sparsest (cheapest Gröbner basis): the k-th form sums the cosine or
    the sine of every kept joint, alternating along the loop and with k (``c1+s2+c3+s4``,
    ``s1+c2+s3+c4``, then with coefficients k - 1 on every other term). Style 1 weighs
    the j-th term by j + k; style 2 uses every variable with coefficients 1 to 5. The
    checks say whether the forms are general enough.
    """
    joints = [variables[i : i + 2] for i in range(0, len(variables), 2)]
    forms = []
    for k in range(1, count + 1):
        if style == 2:
            terms = [f"{(3 * k + j) % 5 + 1}*{v}" for j, v in enumerate(variables)]
        else:
            scale = [(j + k) if style == 1 else (1 if k <= 2 or j % 2 else k - 1)
                     for j in range(len(joints))]  # fmt: skip
            terms = [f"{scale[j]}*{pair[(j + k + 1) % 2]}" for j, pair in enumerate(joints)]
        forms.append("+".join(terms))
    return tuple(forms)


def separating_form(variables) -> str:
    """A dense linear form with distinct small coefficients (the fibres' separating u)."""
    return "+".join(f"{(7 * j) % 11 + 1}*{v}" for j, v in enumerate(variables))


def _ring(projection: Projection, name: str, extra: list[str], characteristic: int = 0) -> str:
    """A Singular ring of the kept joints' variables and ``extra`` (a block after them)."""
    variables = ",".join([*projection.kept_variables, *extra])
    order = f"(dp({len(projection.kept_variables)}),dp({len(extra)}))" if extra else "dp"
    return f"ring {name}={characteristic},({variables}),{order};"


def substituted_variable(form: str) -> str:
    """The variable of a linear form's last term (``1*c1+1*s2+1*c3+1*s4``: ``s4``), which
    the degree order ranks first so that ``X - form`` eliminates it (`noether_script`)."""
    return form.split("+")[-1].split("*")[-1]


def _degree_ring(projection: Projection, first: str) -> list[str]:
    """The variables of the degree order's ring: ``first``, the other kept joints'
    variables, X1 (one degree reverse lexicographic block). Its reduced basis is
    ``first - (X1 - ...)`` and the basis of the ideal with ``first`` substituted, in the
    degree order of the others with X1 last."""
    others = [v for v in projection.kept_variables if v != first]
    return [first, *others, "X1"]


def dimension_script(projection: Projection) -> str:
    """The dimension of V' modulo `MODULAR_PRIME` (a guess that the checks then prove)."""
    return "\n".join([
        _ring(projection, "R", []),
        "ideal I=" + ",".join([*projection.conditions, *projection.kept_circles]) + ";",
        _ring(projection, "P", [], MODULAR_PRIME),
        "ideal I=imap(R,I);",
        'print("@@DIM "+string(dim(std(I))));',
    ])  # fmt: skip


def _torsion_lines(
    variables: list[str], form: str, ring: str, hint: str | None = None
) -> list[str]:
    """Singular lines that split off the torsion of M over one form X1 (see
    `noether_components`): h in K[X1]; E = I' : h^infinity (the curves, printed ``@@C``
    with X1 written as its form); the points of the fibres over the roots of h that are
    not on E (``@@P``/``@@G``/``@@E`` blocks, minimal primes); G becomes E.

    In the block order (no ``hint``) h is the product of the leading coefficients of the
    basis elements whose leading monomial involves X1. In the degree order h is the
    eliminant of X1 of ``I' : f^infinity``, f the ``hint`` (`loopmodes.algebra.
    torsion_hint`); ``@@HINT 0`` if that is not a finite set. ``variables`` are the
    ring's variables before X1, ``ring`` declares the ring K of the kept joints'
    variables."""
    names = ",".join(variables)
    product = "*".join(variables)
    if hint is None:
        split = [
            "  C=coef(G[j]," + product + "); h=h*C[2,1]; } }",
            'print("@@TORSION "+string(torsion));',
        ]
    else:
        split = [
            "} }",
            'print("@@TORSION "+string(torsion));',
            f"if (torsion>0) {{ poly f=reduce({hint},G); def Hs=sat(G,f); ideal Hz;",
            '  if (typeof(Hs)=="list") { Hz=Hs[1]; } else { Hz=Hs; } Hz=std(Hz);',
            f"  if (dim(Hz)==0) {{ h=eliminate(Hz,{product})[1]; }} else {{ h=0; }}",
            '  if (h==0) { torsion=0; print("@@HINT 0"); } }',
        ]
    return [
        "int torsion=0; poly h=1; matrix C;",
        "for (j=1; j<=ncols(G); j++) { m=leadmonom(G[j]); if (m/X1!=0) { torsion++;",
        *split,
        "ideal E=G; list LZ; ideal Z;",
        'if (torsion>0) { def Es=sat(G,h); if (typeof(Es)=="list") { E=Es[1]; } else { E=Es; }',
        "  E=std(E); ideal J=std(G+ideal(h)); def Zs=sat(J,E);",
        '  if (typeof(Zs)=="list") { Z=Zs[1]; } else { Z=Zs; } Z=std(Z);',
        '  print("@@ZDIM "+string(dim(Z))); if (dim(Z)==0) { LZ=minAssGTZ(Z); } }',
        "int nz=size(LZ);",
        ring,
        f"map value=R,{names},{form};",
        "option(redSB); ideal H=std(simplify(value(E),2));",  # one basis, whichever order won
        'for (j=1; j<=ncols(H); j++) { print("@@C "+string(H[j])); }',
        "list LK; if (nz>0) { LK=value(LZ); }",
        "for (k=1; k<=size(LK); k++) { H=std(simplify(LK[k],2));",
        '  print("@@P"); for (j=1; j<=ncols(H); j++) { print("@@G "+string(H[j])); }',
        '  print("@@E"); }',
        "setring R; G=E;",
    ]


def noether_script(
    projection: Projection,
    d: int,
    characteristic: int = 0,
    style: int = 0,
    hint: str | None = None,
) -> str:
    """The Singular script of the three checks over d forms (tagged lines, `_read`), over
    the mechanism's field or, as a quick filter, modulo a prime (``characteristic``).

    Without ``hint`` the basis is in the block order (joint variables above the X); with
    one (d = 1 only: f of `loopmodes.algebra.torsion_hint`) in the degree order of
    `_degree_ring`, whose torsion is split off with f."""
    y = list(projection.kept_variables)
    xs = [f"X{k}" for k in range(1, d + 1)]
    forms = linear_forms(y, d, style)
    if hint is None:
        declaration, before = _ring(projection, "R", xs, characteristic), y
    else:
        if d != 1:
            raise ValueError(f"the degree order is for one linear form, got {d}")
        variables = _degree_ring(projection, substituted_variable(forms[0]))
        declaration = f"ring R={characteristic},({','.join(variables)}),dp;"
        before = variables[:-1]
    lines = [
        "short=0;",
        "option(redSB);",
        'LIB "elim.lib";',
        'LIB "primdec.lib";',
        declaration,
        "ideal I="
        + ",".join([*projection.conditions, *projection.kept_circles])
        + ","
        + ",".join(f"{x}-({f})" for x, f in zip(xs, forms, strict=True))
        + ";",
        "ideal G=std(I);",
        f'print("{_BEGIN}");',
        "int j; int k; int v; int bad=0; int pure; poly m;",
        *(
            _torsion_lines(before, forms[0], _ring(projection, "K", [], characteristic), hint)
            if d == 1
            else ['print("@@TORSION 0");']
        ),
        'print("@@MULT "+string(mult(G))); print("@@DIMX "+string(dim(G)));',
        "for (j=1; j<=ncols(G); j++) { m=leadmonom(G[j]);",
        f"  for (k=1; k<={d}; k++) {{ if (m/var({len(y)}+k)!=0) {{ bad++; }} }} }}",
        'print("@@XLEAD "+string(bad));',
        f"for (v=1; v<={len(y)}; v++) {{ pure=0;",
        "  for (j=1; j<=ncols(G); j++) { m=leadmonom(G[j]);",
        "    if (deg(m)>0 && subst(m,var(v),1)==1) { pure=1; } }",
        '  print("@@PURE "+string(var(v))+" "+string(pure)); }',
        "ideal F;",
        _ring(projection, "S", ["T"], characteristic),
        "ideal F; poly mT; list Fa;",
    ]
    u = separating_form(y)
    for numerator, denominator in FIBRES:
        point = [f"{numerator * (k + 1)}/{denominator}" for k in range(d)]
        held = "".join(f"F=subst(F,{x},{p});" for x, p in zip(xs, point, strict=True))
        lines += [
            "setring R; F=G;" + held,
            "setring S; F=imap(R,F); F=std(F+ideal(T-(" + u + "))); mT=0;",
            "for (j=1; j<=ncols(F); j++) {"
            " if (F[j]!=0 && subst(leadmonom(F[j]),T,1)==1) { mT=F[j]; } }",
            'print("@@FIBRE ' + ";".join(point) + ' "+string(vdim(F))+" "+string(deg(mT))'
            '+" "+string(deg(gcd(mT,diff(mT,T)))));',
            "if (deg(mT)>0) { Fa=factorize(mT,2); for (j=1; j<=ncols(Fa[1]); j++) {"
            ' print("@@ORBIT "+string(deg(Fa[1][j]))); } }',
        ]
    lines.append(f'print("{_END}");')
    return "\n".join(lines)


def noether_components(
    projection: Projection, *, timeout: float, cancel=None
) -> tuple[tuple[ProvedComponent, ...], tuple[str, ...]]:
    """V' as one irreducible component with its prime, proved (see the module docstring):
    the third case of `loopmodes.algebra.torus.torus_components`, with its parameters and
    results (one `ProvedComponent`, not sliced: the projected ideal with the lifts).

    Raises
    ------
    NotTreated
        If a check fails (the reason says which).
    SingularError
        From a Singular run.
    """
    if len(projection.kept) > MAX_KEPT:
        raise NotTreated(
            f"the Noether-position check is tried up to {MAX_KEPT} kept joints (six-joint "
            "loops); with more its Gröbner basis takes minutes (a generic 7R: more than "
            "120 s modulo a prime)"
        )
    if not projection.ring.is_rational:
        raise NotTreated(
            f"the Noether-position check runs over Q (here {projection.ring.field_text()}: "
            "its Gröbner bases over a number field take minutes)"
        )
    run = _limited(dimension_script(projection), FILTER_PROCESSOR_SECONDS, timeout, cancel)
    d = _tagged_int(run.output, "@@DIM")
    if d < 1:
        raise NotTreated(f"the configuration set has dimension {d} (rigid or empty)")
    found_hint = curve_hint(projection, timeout=min(timeout, HINT_SECONDS)) if d == 1 else None
    hint = found_hint.torus[0] if found_hint is not None else None
    style = _general_forms(projection, d, hint, timeout=timeout, cancel=cancel)
    certificate = _first_certificate(projection, d, style, hint, timeout=timeout,
                                     cancel=cancel)  # fmt: skip
    if len(certificate.orbits) > 1:
        raise NotTreated(
            f"at X = ({', '.join(certificate.fibre)}) the fibre has "
            f"{len(certificate.orbits)} Galois orbits (degrees {list(certificate.orbits)}): "
            "possibly several components, not separated by this route"
        )
    kept = ", ".join(map(str, projection.kept))
    field = projection.ring.field_text()
    if certificate.substituted:
        order = (
            f"in the degree reverse lexicographic order with {certificate.substituted} "
            "ranked first (so that X1 - form eliminates it) and X last"
        )
        source = (
            "h, the eliminant of X of the configurations off the curves' equation on two "
            "joints (an equation from an elimination by msolve, a hint: the checks that "
            "follow do not rely on it), was saturated away"
        )
    else:
        order = "in a block order ranking the joint variables above X"
        source = "have leading coefficients in Q[X] whose product h was saturated away"
    split = (
        f"; {certificate.torsion} basis element(s) have a leading monomial that involves X: "
        f"{source} (Singular sat: the part of every component that dominates X, every "
        "configuration off it lying over a root of h); what remains"
        if certificate.torsion
        else ", and it"
    )
    proof = (
        f"the projection onto joints {kept} has one irreducible component of dimension {d}, "
        f"proved without a decomposition: Singular's Gröbner basis over {field} with "
        f"{', '.join(f'X{k + 1} = {f}' for k, f in enumerate(certificate.forms))} added, "
        f"{order}, has a pure power of every joint variable{split} has no X in a leading "
        "term, so its coordinate ring is a free "
        f"module of rank {certificate.rank} over the X (finite and torsion-free: every "
        f"component has dimension {d}, none is embedded); at X = "
        f"({', '.join(certificate.fibre)}) the fibre is {certificate.rank} distinct reduced "
        f"points (a square-free minimal polynomial of degree {certificate.rank}), "
        f"irreducible over {field}: one Galois orbit, so one component, and that ideal is "
        "its prime"
    )
    lifts = projection.lift_equations
    generators = certificate.curve or (*projection.conditions, *projection.kept_circles)
    prime = Component(dimension=d, generators=(*generators, *lifts), ring=projection.ring,
                      degree=None)  # fmt: skip
    found = [ProvedComponent(prime, proof, sliced=False, plane_hint=found_hint)]
    for point in certificate.points:
        found.append(ProvedComponent(
            Component(dimension=0, generators=(*point, *lifts), ring=projection.ring,
                      degree=None),
            "a set of isolated configurations: a minimal prime (Singular, zero-dimensional) "
            "of the fibres over the roots of h that are not on the curve (those fibres "
            "saturated by the curve's prime); every configuration off the curve lies over a "
            "root of h, as the rest of the coordinate ring is free over X",
            sliced=False,
        ))  # fmt: skip
    isolated = (
        f"{len(certificate.points)} set(s) of isolated configurations from the torsion"
        if certificate.torsion
        else "no isolated configuration"
    )
    notes = (
        f"elimination route: {projection.describe()}; checked exactly: the projected set is "
        f"in Noether position over {d} linear form(s) (a free module of rank "
        f"{certificate.rank}, degree {certificate.degree} in the kept joints' variables"
        + (", once its torsion is split off" if certificate.torsion else "")
        + f") with a reduced fibre of one Galois orbit: one component, {isolated}",
    )
    return tuple(found), notes


def _first_certificate(
    projection: Projection,
    d: int,
    style: int,
    hint: str | None,
    *,
    timeout: float,
    cancel,
    characteristic: int = 0,
) -> NoetherCertificate:
    """The checks in the block order and, with a ``hint``, in the degree order, run at the
    same time: the first that passes. Over the mechanism's field each run has
    `EXACT_PROCESSOR_SECONDS` of Singular's processor time; modulo a prime (the filter,
    ``characteristic``) `FILTER_PROCESSOR_SECONDS`. Both orders prove the same statement;
    which basis is fast depends on the loop (the line-symmetric Bricard's: 3.5 s in the
    degree order, 15-22 s in the block order; the plane-symmetric's: 3 s in the block
    order, more than 100 s in the degree order).

    Raises
    ------
    NotTreated
        If every order declines (the reasons say why).
    """
    variants = [None] if hint is None else [None, hint]
    stop, reasons = threading.Event(), []
    with ThreadPoolExecutor(max_workers=len(variants)) as pool:
        pending = {
            pool.submit(_one_order, projection, d, style, v, characteristic, timeout, stop)
            for v in variants
        }
        try:
            while pending:
                done, pending = wait(pending, timeout=0.1, return_when=FIRST_COMPLETED)
                if cancel is not None and cancel.is_set():
                    stop.set()
                for future in done:
                    try:
                        return future.result()
                    except NotTreated as exc:
                        reasons.append(str(exc))
        finally:
            stop.set()
    raise NotTreated("; ".join(reasons))


def _one_order(
    projection: Projection,
    d: int,
    style: int,
    hint: str | None,
    characteristic: int,
    timeout: float,
    cancel,
) -> NoetherCertificate:
    """One run of the checks (block order, or degree order with ``hint``)."""
    script = noether_script(projection, d, characteristic, style, hint)
    allowance = FILTER_PROCESSOR_SECONDS if characteristic else EXACT_PROCESSOR_SECONDS
    order = "block order" if hint is None else "degree order"
    try:
        run = _limited(script, allowance, timeout, cancel)
        return _read(run.output, projection, d, style=style, hint=hint)
    except NotTreated as exc:
        raise NotTreated(f"in the {order}: {exc}") from None


def _limited(script: str, processor_seconds: float, timeout: float, cancel):
    """One Singular run of the route within ``processor_seconds`` of its processor time
    (beyond it the route declines: whether it answers does not depend on the load)."""
    try:
        return run_singular_processor_limited(script, processor_seconds=processor_seconds,
                                              timeout=timeout, cancel=cancel)  # fmt: skip
    except SingularProcessorLimit:
        raise NotTreated(
            f"a Gröbner basis of the Noether-position check did not finish in "
            f"{processor_seconds:g} s of Singular's processor time"
        ) from None


def _general_forms(
    projection: Projection, d: int, hint: str | None, *, timeout: float, cancel
) -> int:
    """The first style of forms (`FORM_STYLES`) that passes the structural checks modulo
    `MODULAR_PRIME` in either order: a quick filter (declining is no claim; the exact run
    decides)."""
    reasons = []
    for style in FORM_STYLES:
        try:
            _first_certificate(projection, d, style, hint, timeout=timeout, cancel=cancel,
                               characteristic=MODULAR_PRIME)  # fmt: skip
        except NotTreated as exc:
            reasons.append(str(exc))
            continue
        return style
    raise NotTreated(f"modulo {MODULAR_PRIME}, with each style of linear forms: {reasons[-1]}")


def _tagged_int(output: str, tag: str) -> int:
    for line in output.splitlines():
        if line.strip().startswith(tag + " "):
            return int(line.split()[1])
    raise SingularFailed(f"incomplete Singular output ({tag})", output=output)


def _read(
    output: str, projection: Projection, d: int, *, style: int = 0, hint: str | None = None
) -> NoetherCertificate:
    """The checks' verdict from the script's output (raises `NotTreated` on a failure of
    the free module or of the reduced fibre; the Galois orbits are read, not judged)."""
    lines = [line.strip() for line in output.splitlines()]
    try:
        begin, end = lines.index(_BEGIN), lines.index(_END)
    except ValueError:
        raise SingularFailed("incomplete Singular output (Noether position)",
                             output=output) from None  # fmt: skip
    body = lines[begin + 1 : end]
    y = projection.kept_variables
    values = {line.split()[0]: line.split()[1:] for line in body if line.startswith("@@")}
    torsion = _checked_torsion(values, d)
    curve = tuple(line[4:] for line in body if line.startswith("@@C ")) if torsion else ()
    points = _isolated_points(body)
    missing = [v for v, ok in (line.split()[1:] for line in body
               if line.startswith("@@PURE")) if ok == "0"]  # fmt: skip
    if missing:
        raise NotTreated(f"not finite over the linear forms (no pure power of {missing})")
    point, rank, orbits = _separated_fibre(body)
    forms = linear_forms(y, d, style)
    substituted = substituted_variable(forms[0]) if hint is not None else ""
    return NoetherCertificate(d, rank, int(values["@@MULT"][0]), tuple(point.split(";")),
                              orbits, forms, torsion, curve, points,
                              substituted)  # fmt: skip


def _checked_torsion(values: dict, d: int) -> int:
    """The torsion count (``@@TORSION``), once the output shows the dimension d, finitely
    many torsion points and leading monomials free of the linear forms.

    Raises
    ------
    NotTreated
        If one of these fails.
    """
    if int(values["@@DIMX"][0]) != d:
        raise NotTreated(f"the dimension modulo a prime ({d}) is not the dimension over Q")
    torsion = int(values["@@TORSION"][0])
    if "@@HINT" in values:
        raise NotTreated(
            "the configurations off the curves' equation on two joints (from an "
            "elimination) are not a finite set: the torsion was not split off"
        )
    if "@@ZDIM" in values and int(values["@@ZDIM"][0]) != 0:
        raise NotTreated("the torsion's points are not a finite set")
    if int(values["@@XLEAD"][0]):
        raise NotTreated(
            "not in Noether position over the linear forms: a leading monomial involves "
            "them (the coordinate ring has torsion: isolated or embedded points, or the "
            "forms are not general enough)"
        )
    return torsion


def _isolated_points(body: list[str]) -> tuple[tuple[str, ...], ...]:
    """The generators of each isolated configuration's prime (``@@P``, ``@@G`` lines,
    ``@@E``)."""
    points, current = [], None
    for line in body:
        if line == "@@P":
            current = []
        elif line.startswith("@@G ") and current is not None:
            current.append(line[4:])
        elif line == "@@E" and current is not None:
            points.append(tuple(current))
            current = None
    return tuple(points)


def _separated_fibre(body: list[str]) -> tuple[str, int, tuple[int, ...]]:
    """The first fibre (``@@FIBRE``) that is reduced and separated: its point (rationals
    joined by ';'), its rank and the degrees of its Galois orbits (``@@ORBIT`` lines).

    Raises
    ------
    NotTreated
        If no fibre is, with the reasons.
    """
    reasons = []
    for k, line in enumerate(body):
        if not line.startswith("@@FIBRE"):
            continue
        _, point, vdim, degree, common = line.split()
        orbits = []
        for after in body[k + 1 :]:
            if not after.startswith("@@ORBIT"):
                break
            orbits.append(int(after.split()[1]))
        rank = int(vdim)
        if int(degree) != rank or int(common) != 0:
            reasons.append(f"at X = ({point.replace(';', ', ')}) the fibre is not separated")
            continue
        return point, rank, tuple(orbits)
    raise NotTreated("; ".join(reasons) or "no fibre was examined")
