"""A revolute loop's configuration set projected onto n - 2 of its joints, exactly.

A loop of n revolute joints closed rigidly is ``prod_i Rz(theta_i) M_i = I`` with the
constant transforms ``M_i = Tz(d_i) Tx(a_i) Rx(alpha_i)`` (standard D-H). Cut it at two
neighbouring joints k, k + 1 (cyclically) and call ``E = A^-1 M_{k+1}^-1`` where ``A`` is
the product over the other joints, taken from k + 2 round to k - 1; the loop closes iff

    Rz(theta_k) M_k Rz(theta_{k+1}) = E.

Since ``Rz`` fixes e_z and the origin, ``Rz(theta_k)^T E`` has the third column and the
translation of ``M_k``: with ``x`` and ``y`` the third column and the translation of E,
and ``u``, ``v`` those of ``M_k``,

- ``x_z = u_z`` and ``y_z = v_z`` do not involve theta_k;
- ``Rz(theta_k) (u_x, u_y) = (x_x, x_y)`` gives ``(c_k, s_k)`` as polynomials in the
  other joints' ``c_i, s_i`` when ``(u_x, u_y) != 0`` (axes k and k+1 not parallel: the
  *twist* lift), else ``Rz(theta_k) (v_x, v_y) = (y_x, y_y)`` when ``(v_x, v_y) != 0``
  (the *length* lift, e.g. a planar loop); the other of the two gives two equations;
- then ``Rz(theta_{k+1}) = M_k^-1 Rz(theta_k)^T E`` gives ``(c_{k+1}, s_{k+1})``.

So the configuration set V is isomorphic (both maps polynomial, mutually inverse) to the
zero set of a few *conditions* on the torus of the n - 2 kept joints: ``x_z - u_z``,
``y_z - v_z`` and the two equations of the vector not used for the lift (for the length
lift also ``|y_xy|^2 - |v_xy|^2``, which makes the lifted cosine and sine a point of the
circle; for the twist lift that follows from ``x_z = u_z``). The lifted values satisfy
every loop equation wherever the conditions hold, and every configuration satisfies the
conditions, by the construction above (no Gröbner basis of the loop ideal is needed).

The conditions are also given in half-angle form: with ``t_i = tan(theta_i / 2)``,
``c_i = (1 - t_i^2) / (1 + t_i^2)``, ``s_i = 2 t_i / (1 + t_i^2)``, every transform scaled
by ``1 + t_i^2`` makes every entry a polynomial; a condition times a power of
``D = prod (1 + t_i^2)`` is then a polynomial in the t_i, exact. This chart misses only
``theta_i = pi`` (which `loopmodes.algebra.torus` treats apart).

Everything is computed by Singular over the mechanism's field (Q or Q(w)), in one script.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from loopmodes.algebra.polynomials import LoopIdeal, field_number_text
from loopmodes.algebra.ring import Ring
from loopmodes.algebra.singular import SingularFailed, run_singular

LIFTS = ("twist", "length")

BEGIN, END = "@@BEGIN", "@@END"
"""Lines between these tags of a projection script's output are read (`read_tagged`)."""
# the opening of the procedures `conditions` and `halfconditions`: the third and fourth
# columns (axis z, origin) of M and of E by entry, and the results' declarations
_AXES = (
    " poly u0=M[1,3]; poly u1=M[2,3]; poly u2=M[3,3];"
    " poly v0=M[1,4]; poly v1=M[2,4]; poly v2=M[3,4];"
    " poly x0=E[1,3]; poly x1=E[2,3]; poly x2=E[3,3];"
    " poly y0=E[1,4]; poly y1=E[2,4]; poly y2=E[3,4];"
    " poly lc; poly ls; poly F; ideal C;"
)


class NoProjection(ValueError):
    """No neighbouring pair of joints can be lifted polynomially (every pair coaxial)."""


@dataclass(frozen=True)
class Projection:
    """The configuration set as a set of conditions on the torus of n - 2 kept joints.

    Attributes
    ----------
    ring : Ring
        The mechanism's ring (variables ``c1, s1, ..., cn, sn``); the conditions and lifts
        use only the kept joints' variables.
    half_angle : Ring
        The ring of the half-angle variables ``t_i`` of the kept joints (same field).
    kept : tuple of int
        Joint numbers (1-based) kept, in the loop's order from k + 2 round to k - 1.
    eliminated : tuple of int
        The pair (k, k + 1) lifted.
    lift : str
        ``"twist"`` or ``"length"`` (see the module docstring), or ``"spherical"``
        (`loopmodes.algebra.spherical_projection`).
    conditions : tuple of str
        Torus form: polynomials in the kept ``c_i, s_i`` (reduced modulo the circle
        equations, nonzero), whose zero set on the torus is the projection of V.
    main : str
        The condition that is a hypersurface by itself: ``x_z - u_z`` (twist lift) or
        ``|y_xy|^2 - |v_xy|^2`` (length lift).
    hypersurface : bool
        True when V is isomorphic to the hypersurface ``main = 0`` of the kept torus,
        checked exactly: in half-angle form ``main`` divides every condition (so the two
        zero sets agree off ``theta_i = pi``), and on each torus ``theta_i = pi`` either
        ``main`` does not vanish identically (then no component of the hypersurface lies
        there) or every condition does.
    main_on_pi : tuple of int
        Kept joints i on whose torus ``theta_i = pi`` the main condition vanishes
        identically (that torus is then a component of the hypersurface).
    half_angle_conditions : tuple of str
        The conditions in half-angle form (over ``half_angle``), the same order.
    half_angle_main : str
        ``main`` in half-angle form, with every factor ``1 + t_i^2`` divided out.
    lifts : tuple of (str, str)
        ``(variable, polynomial)`` for ``c_k, s_k, c_{k+1}, s_{k+1}``: each lifted
        variable equals the polynomial in the kept joints' variables on V (the last two
        divided by ``denominator`` when it is set).
    denominator : str
        Empty when every lift is polynomial; for a spherical closure
        (`loopmodes.algebra.spherical_projection`) the polynomial N that divides the
        last two lifts (positive at every real point of V).
    loop_equations : tuple of str
        For a spherical closure, the loop ideal's generators (their zero set is V); empty
        otherwise.
    """

    ring: Ring
    half_angle: Ring
    kept: tuple[int, ...]
    eliminated: tuple[int, int]
    lift: str
    conditions: tuple[str, ...]
    main: str
    hypersurface: bool
    main_on_pi: tuple[int, ...]
    half_angle_conditions: tuple[str, ...]
    half_angle_main: str
    lifts: tuple[tuple[str, str], ...]
    denominator: str = ""
    loop_equations: tuple[str, ...] = ()

    @property
    def lift_equations(self) -> tuple[str, ...]:
        """``variable - polynomial`` for each lifted variable (Singular text), times the
        denominator for the lifts it divides."""
        if not self.denominator:
            return tuple(f"{v}-({p})" for v, p in self.lifts)
        polynomial = self.lifts[:2]
        rational = self.lifts[2:]
        return (*(f"{v}-({p})" for v, p in polynomial),
                *(f"({self.denominator})*{v}-({p})" for v, p in rational))  # fmt: skip

    @property
    def kept_variables(self) -> tuple[str, ...]:
        """``c_i, s_i`` of the kept joints, in order."""
        return tuple(v for i in self.kept for v in (f"c{i}", f"s{i}"))

    @property
    def kept_circles(self) -> tuple[str, ...]:
        """The circle equations of the kept joints."""
        return tuple(f"c{i}^2+s{i}^2-1" for i in self.kept)

    def describe(self) -> str:
        """Which joints were eliminated and how, for notes."""
        k, k1 = self.eliminated
        if self.lift == "spherical":
            return (
                f"joints {k} and {k1} eliminated (theta{k1} from the height and distance of "
                f"the centre seen from frame {k - 1}, a polynomial lift; theta{k} from its "
                f"direction about axis {k}, a rational lift whose denominator, the squared "
                f"distance of the centre from axis {k}, is positive at every real "
                "configuration), the loop written as one condition on joints "
                f"{', '.join(str(i) for i in self.kept)}"
            )
        how = (
            f"axes {k} and {k1} are not parallel, so (c{k}, s{k}) follow from the direction "
            f"of axis {k1}"
            if self.lift == "twist"
            else f"axes {k} and {k1} are parallel, so (c{k}, s{k}) follow from the link "
            f"from axis {k} to axis {k1} (a_{k} != 0)"
        )
        return (
            f"joints {k} and {k1} eliminated ({how}; theta{k1} then from the rotation "
            f"left), the loop written as conditions on joints "
            f"{', '.join(str(i) for i in self.kept)}"
        )


def constant_transforms(ideal: LoopIdeal) -> list[list[list[str]]]:
    """``M_i = Tz(d_i) Tx(a_i) Rx(alpha_i)`` of every joint as 4 x 4 Singular number texts.

    Raises
    ------
    ValueError
        If a joint is prismatic or the closure is not rigid (no ``cos(alpha_n)`` value).
    """
    if any(kind != "revolute" for kind in ideal.kinds):
        raise ValueError("the projection needs revolute joints only")
    value = dict(ideal.in_field)
    parameter = ideal.ring.parameter
    out = []
    for i in range(1, ideal.n_joints + 1):
        try:
            p, q = value[f"cos(alpha_{i})"], value[f"sin(alpha_{i})"]
            a, d = value[f"a_{i}"], value[f"d_{i}"]
        except KeyError as exc:
            raise ValueError(f"no exact value {exc} (a rigid closure is needed)") from None
        p, q, a, d = (field_number_text(x, parameter) for x in (p, q, a, d))
        out.append(
            [
                ["(1)", "(0)", "(0)", a],
                ["(0)", p, f"-{q}", "(0)"],
                ["(0)", q, p, d],
                ["(0)", "(0)", "(0)", "(1)"],
            ]
        )
    return out


def liftable_pairs(ideal: LoopIdeal) -> list[tuple[int, str]]:
    """Joints k (1-based) whose pair (k, k + 1) has a polynomial lift, with its kind,
    preferring the twist lift; k = n - 1 first, then round the loop."""
    value = dict(ideal.in_field)
    n = ideal.n_joints
    twist, length = [], []
    for k in [n - 1, n, *range(1, n - 1)]:
        q, a = sp.sympify(value[f"sin(alpha_{k})"]), sp.sympify(value[f"a_{k}"])
        if q != 0:
            twist.append((k, "twist"))
        elif a != 0:
            length.append((k, "length"))
    return twist + length


def projection_script(ideal: LoopIdeal, k: int, lift: str) -> str:
    """The Singular script that computes the `Projection` eliminating joints k, k + 1."""
    if lift not in LIFTS:
        raise ValueError(f"lift must be one of {', '.join(LIFTS)}, got {lift!r}")
    n = ideal.n_joints
    k1 = k % n + 1
    kept = [(k1 + j) % n + 1 for j in range(n - 2)]
    M = constant_transforms(ideal)
    ring = ideal.ring
    lines = [ring.declaration("R"), "option(redSB);", "short=0;"]
    lines += procedures()
    lines += _chain_lines(M, kept, k1, "rzt(c{i},s{i})")
    lines.append(
        "ideal circles=" + ",".join(f"c{i}^2+s{i}^2-1" for i in kept) + "; circles=std(circles);"
    )
    lines.append(f'list P=conditions(E,M{k},"{lift}",circles);')
    lines.append("ideal C=P[1]; poly F=P[2]; ideal L=P[3];")
    # half-angle form, in its own ring
    lines.append(half_angle_ring(ring, kept).declaration("T"))
    lines.append("short=0;")
    lines += _chain_lines(M, kept, k1, "rzth(t{i})")
    lines.append("poly D=1;")
    for i in kept:
        lines.append(f"D=D*(1+t{i}^2);")
    lines.append(f'list H=halfconditions(E,M{k},"{lift}",D);')
    lines.append("ideal CT=H[1]; poly FT=H[2];")
    lines.append("ideal TV=" + ",".join(f"t{i}" for i in kept) + ";")
    lines.append("int divides=size(reduce(CT,std(FT)))==0;")
    lines.append("FT=stripunits(FT,TV);")
    lines.append("setring R;")
    lines.append("int j;")
    lines.append(f'print("{BEGIN}");')
    for i in kept:
        lines.append(
            f'print("@@PI {i} "+string(onpi(F,c{i},s{i},circles))+" "'
            f"+string(onpi(C,c{i},s{i},circles)));"
        )
    lines.append('for (j=1; j<=ncols(C); j++) { print("@@C "+string(C[j])); }')
    lines.append('print("@@F "+string(F));')
    lines.append('for (j=1; j<=4; j++) { print("@@L "+string(L[j])); }')
    lines.append("setring T;")
    lines.append('for (j=1; j<=ncols(CT); j++) { print("@@CT "+string(CT[j])); }')
    lines.append('print("@@FT "+string(FT));')
    lines.append('print("@@DIVIDES "+string(divides));')
    lines.append(f'print("{END}");')
    return "\n".join(lines)


def _chain_lines(M: list, kept: list[int], k1: int, rotation: str) -> list[str]:
    """Singular lines, in the current ring, that declare the constant transforms M1..Mn
    and multiply out E, the chain from joint k + 1 round the kept joints, inverted.

    Parameters
    ----------
    M : list of n 4 x 4 nested lists of str
        The constant transforms (`constant_transforms`).
    kept : list of int
        The n - 2 kept joints (1-based), in loop order from joint k + 2.
    k1 : int
        Joint k + 1 (1-based).
    rotation : str
        Singular text of Rz(theta_i)^T with ``{i}`` for the joint: ``"rzt(c{i},s{i})"``
        (cosine and sine) or ``"rzth(t{i})"`` (half-angle, scaled by 1 + t^2).

    Returns
    -------
    list of str
    """
    lines = []
    for i in range(1, len(M) + 1):
        entries = ",".join(e for row in M[i - 1] for e in row)
        lines.append(f"matrix M{i}[4][4]={entries};")
    lines.append("matrix E[4][4]=1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1;")
    for i in kept[::-1]:
        lines.append(f"E=E*rigidinv(M{i})*{rotation.format(i=i)};")
    lines.append(f"E=E*rigidinv(M{k1});")
    return lines


def procedures() -> list[str]:
    """Singular procedures of the projection script (see the module docstring)."""
    return [
        # Rz(theta)^T from c, s; the same scaled by 1 + t^2 in half-angle form
        "proc rzt(poly c, poly s) { matrix Z[4][4]=c,s,0,0,-s,c,0,0,0,0,1,0,0,0,0,1; return(Z); }",
        "proc rzth(poly t) { poly o=1+t^2; matrix Z[4][4]=1-t^2,2*t,0,0,-2*t,1-t^2,0,0,"
        "0,0,o,0,0,0,0,o; return(Z); }",
        # [R, p; 0, 1]^-1 = [R^T, -R^T p; 0, 1] for a constant rigid transform
        "proc rigidinv(matrix M) { matrix N[4][4]; int r; int c;"
        " for (r=1; r<=3; r++) { for (c=1; c<=3; c++) { N[r,c]=M[c,r]; } }"
        " for (r=1; r<=3; r++) { N[r,4]=-(M[1,r]*M[1,4]+M[2,r]*M[2,4]+M[3,r]*M[3,4]); }"
        " N[4,4]=1; return(N); }",
        # torus form: conditions (reduced modulo the circles), main condition, lifts,
        # and whether every condition lies in (main, circles)
        "proc conditions(matrix E, matrix M, string how, ideal circles) {"
        + _AXES
        + ' if (how=="twist") { number r=leadcoef(u0^2+u1^2);'
        "   lc=(u0*x0+u1*x1)/r; ls=(u0*x1-u1*x0)/r; F=x2-u2;"
        "   C=F,y2-v2,y0-(lc*v0-ls*v1),y1-(ls*v0+lc*v1); }"
        " else { number r=leadcoef(v0^2+v1^2);"
        "   lc=(v0*y0+v1*y1)/r; ls=(v0*y1-v1*y0)/r; F=y0^2+y1^2-r;"
        "   C=F,y2-v2,x2-u2,x0-(lc*u0-ls*u1),x1-(ls*u0+lc*u1); }"
        " matrix Z[4][4]=lc,ls,0,0,-ls,lc,0,0,0,0,1,0,0,0,0,1;"
        " matrix N=rigidinv(M)*Z*E;"
        " ideal L=reduce(lc,circles),reduce(ls,circles),reduce(N[1,1],circles),"
        "reduce(N[2,1],circles);"
        " F=reduce(F,circles); C=simplify(reduce(C,circles),2);"
        " return(list(C,F,L)); }",
        # half-angle form: each condition times a power of D
        "proc halfconditions(matrix E, matrix M, string how, poly D) {"
        + _AXES
        + ' if (how=="twist") { number r=leadcoef(u0^2+u1^2);'
        "   lc=(u0*x0+u1*x1)/r; ls=(u0*x1-u1*x0)/r; F=x2-u2*D;"
        "   C=F,y2-v2*D,y0-(lc*v0-ls*v1),y1-(ls*v0+lc*v1); }"
        " else { number r=leadcoef(v0^2+v1^2);"
        "   lc=(v0*y0+v1*y1)/r; ls=(v0*y1-v1*y0)/r; F=y0^2+y1^2-r*D^2;"
        "   C=F,y2-v2*D,x2-u2*D,x0-(lc*u0-ls*u1),x1-(ls*u0+lc*u1); }"
        " return(list(C,F)); }",
        # f with every factor 1 + t^2 of the variables in T divided out
        "proc stripunits(poly f, ideal T) { int i; poly o; list q;"
        " for (i=1; i<=ncols(T); i++) { o=1+T[i]^2; q=division(f,o);"
        "   while (f!=0 and q[2][1,1]==0) { f=q[1][1,1]; q=division(f,o); } }"
        " return(f); }",
        # 1 if a polynomial vanishes on the torus with c = -1, s = 0 (theta = pi)
        "proc onpi(ideal C, poly c, poly s, ideal circles) {"
        " ideal H=simplify(reduce(subst(subst(C,c,-1),s,0),circles),2);"
        " return(size(H)==0); }",
    ]


def project(ideal: LoopIdeal, *, timeout: float, pair: tuple[int, str] | None = None,
            cancel=None) -> Projection:  # fmt: skip
    """The configuration set projected onto the torus of n - 2 joints.

    Parameters
    ----------
    ideal : LoopIdeal
        Of a loop of revolute joints with a rigid closure.
    timeout : float
        Seconds for Singular.
    pair : (int, str), optional
        The joint k and the lift to use; default the first of `liftable_pairs`.
    cancel : threading.Event, optional
        Stops Singular when set.

    Returns
    -------
    Projection

    Raises
    ------
    NoProjection
        If no pair of neighbouring joints can be lifted.
    ValueError
        If a joint is prismatic or the closure is not rigid.
    SingularError
        From the Singular run.
    """
    constant_transforms(ideal)  # refuses prismatic joints and spherical closures
    if pair is None:
        pairs = liftable_pairs(ideal)
        if not pairs:
            raise NoProjection("every pair of neighbouring joints is coaxial")
        pair = pairs[0]
    k, lift = pair
    run = run_singular(projection_script(ideal, k, lift), timeout=timeout, cancel=cancel)
    return _parse(run.output, ideal, k, lift)


def half_angle_ring(ring: Ring, kept) -> Ring:
    """The ring of the half-angle variables ``t_i`` of the kept joints, over ``ring``'s field."""
    return Ring(
        variables=tuple(f"t{i}" for i in kept),
        minpoly=ring.minpoly,
        parameter=ring.parameter,
        parameter_value=ring.parameter_value,
        parameter_expr=ring.parameter_expr,
    )


def read_tagged(output: str, what: str) -> dict[str, list[str]]:
    """The lines between `BEGIN` and `END` of a Singular output, by their first word.

    Raises
    ------
    SingularFailed
        If the tags are missing (``what`` names the script in the message).
    """
    lines = [line.strip() for line in output.splitlines()]
    try:
        begin, end = lines.index(BEGIN), lines.index(END)
    except ValueError:
        raise SingularFailed(f"{what}: incomplete Singular output", output=output) from None
    tagged: dict[str, list[str]] = {}
    for line in lines[begin + 1 : end]:
        tag, _, text = line.partition(" ")
        tagged.setdefault(tag, []).append(text.strip())
    return tagged


def _parse(output: str, ideal: LoopIdeal, k: int, lift: str) -> Projection:
    tagged = read_tagged(output, "projection")
    n = ideal.n_joints
    k1 = k % n + 1
    kept = tuple((k1 + j) % n + 1 for j in range(n - 2))
    ring = ideal.ring
    half = half_angle_ring(ring, kept)
    try:
        on_pi = {int(i): tuple(flags.split()) for i, _, flags in
                 (text.partition(" ") for text in tagged.get("@@PI", []))}  # fmt: skip
        lifted = tagged["@@L"]
        return Projection(
            ring=ring,
            half_angle=half,
            kept=kept,
            eliminated=(k, k1),
            lift=lift,
            conditions=tuple(c for c in tagged.get("@@C", []) if c != "0"),
            main=tagged["@@F"][0],
            hypersurface=tagged["@@DIVIDES"][0] == "1"
            and all(c == "1" or f == "0" for f, c in on_pi.values()),
            main_on_pi=tuple(i for i, (f, _) in on_pi.items() if f == "1"),
            half_angle_conditions=tuple(c for c in tagged.get("@@CT", []) if c != "0"),
            half_angle_main=tagged["@@FT"][0],
            lifts=tuple(zip((f"c{k}", f"s{k}", f"c{k1}", f"s{k1}"), lifted, strict=True)),
        )
    except (KeyError, IndexError, ValueError):
        raise SingularFailed("projection: unreadable Singular output", output=output) from None
