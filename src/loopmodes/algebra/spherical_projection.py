"""A loop closed by a spherical joint, projected onto its first n - 2 joints, exactly.

A chain of n >= 4 revolute joints whose end ``O_n`` must be the centre S is
``A R_{n-1} w = S`` with ``A = prod_{i <= n-2} Rz(theta_i) M_i`` (standard D-H,
``M_i = Tz(d_i) Tx(a_i) Rx(alpha_i)``), ``R_{n-1} = Rz(theta_{n-1})`` and

    w = M_{n-1} Rz(theta_n) (a_n, 0, d_n)
      = (a_{n-1} + a_n c_n,  cos(alpha_{n-1}) a_n s_n - sin(alpha_{n-1}) d_n,
         d_{n-1} + sin(alpha_{n-1}) a_n s_n + cos(alpha_{n-1}) d_n).

With ``R = A^-1 S`` (the centre seen from frame n - 2; polynomial in the kept joints'
``c_i, s_i``) the loop closes iff ``Rz(theta_{n-1}) w = R``. Since ``Rz`` fixes e_z and
lengths:

- ``R_z = w_z`` gives ``s_n`` (divided by the constant ``a_n sin(alpha_{n-1})``) and
  ``|R|^2 = |w|^2`` then gives ``c_n`` (divided by ``2 a_{n-1} a_n``): joint n is a
  *polynomial* in the kept joints, and ``F = c_n^2 + s_n^2 - 1`` is the one condition
  left on them (the *main* condition, a hypersurface of the kept torus);
- ``(R_x, R_y) = Rz(theta_{n-1}) (w_x, w_y)`` gives ``c_{n-1} = P / N`` and
  ``s_{n-1} = Q / N`` with ``P = R_x w_x + R_y w_y``, ``Q = R_y w_x - R_x w_y`` and
  ``N = R_x^2 + R_y^2`` (equal to ``w_x^2 + w_y^2`` on V): a *rational* lift.

What is checked exactly (so that `Projection.hypersurface` holds):

1. ``(w_x, w_y)`` is never zero, for any complex theta_n on its circle (a condition on
   the constants: ``c_n = -a_{n-1} / a_n`` and ``s_n = sin(alpha_{n-1}) d_n /
   (cos(alpha_{n-1}) a_n)`` is not a point of the circle, or ``cos(alpha_{n-1}) = 0`` and
   ``d_n != 0``). Then at each point of the kept torus the rotation taking ``w_xy`` to
   ``R_xy`` is unique if it exists (a nonzero vector, isotropic or not, fixes the
   rotation), so the projection pi of V onto the kept torus is injective; off ``N = 0``
   its inverse is the lift above, so pi is an isomorphism of ``V - {N = 0}`` onto
   ``{F = 0} - {N = 0}``.
2. N vanishes identically on no irreducible factor of F in half-angle form.

Every component of V has dimension at least n - 3 (three equations on the n-torus), and
pi is injective into the hypersurface ``F = 0`` (pure dimension n - 3): so V is pure of
dimension n - 3, and by 2 its components correspond one to one to the hypersurface's
(the closures of the lifts of their parts off N = 0). Real points of V have ``N > 0``
(``N = 0`` for a real R means ``R_xy = 0``, hence ``w_xy = 0``, excluded by 1), so the
lift is continuous on them and real V is homeomorphic to the real hypersurface.

The lifts of joint n - 1 are stored as their numerators P and Q (``Projection.lifts``),
with N in ``Projection.denominator``: ``atan2(Q, P)`` is theta_{n-1} at every real point.
Everything is computed by Singular over the mechanism's field (Q or Q(w)), in one script.
"""

from __future__ import annotations

from loopmodes.algebra.polynomials import LoopIdeal, field_number_text
from loopmodes.algebra.projection import (
    BEGIN,
    END,
    NoProjection,
    Projection,
    half_angle_ring,
    procedures,
    read_tagged,
)
from loopmodes.algebra.singular import SingularFailed, run_singular

MIN_JOINTS = 4
"""Fewest joints treated: an RRRS would keep one joint, its answer points (rigid), which
msolve's rigidity check proves; not treated here."""


def spherical_constants(ideal: LoopIdeal) -> dict[str, str]:
    """The numbers the projection needs, as Singular number texts.

    Raises
    ------
    NoProjection
        If a joint is prismatic, there are fewer than `MIN_JOINTS` joints, or a lift
        divides by zero (``a_n sin(alpha_{n-1}) = 0`` or ``a_{n-1} a_n = 0``).
    """
    import sympy as sp

    n = ideal.n_joints
    if any(kind != "revolute" for kind in ideal.kinds):
        raise NoProjection("the spherical projection needs revolute joints only")
    if n < MIN_JOINTS:
        raise NoProjection(f"the spherical projection needs {MIN_JOINTS} or more joints")
    value = dict(ideal.in_field)
    if "S_x" not in value:
        raise NoProjection("the closure is not spherical")
    zero = [label for label in (f"a_{n - 1}", f"a_{n}", f"sin(alpha_{n - 1})")
            if sp.sympify(value[label]) == 0]  # fmt: skip
    if zero:
        raise NoProjection(
            f"joint {n} has no polynomial lift from the centre ({', '.join(zero)} = 0)"
        )
    labels = [f"{q}_{i}" for i in range(1, n - 1) for q in ("a", "d")]
    labels += [f"{q}(alpha_{i})" for i in range(1, n) for q in ("cos", "sin")]
    labels += [f"a_{n - 1}", f"d_{n - 1}", f"a_{n}", f"d_{n}", "S_x", "S_y", "S_z"]
    parameter = ideal.ring.parameter
    return {label: field_number_text(value[label], parameter) for label in labels}


def spherical_script(ideal: LoopIdeal) -> str:
    """The Singular script that computes the spherical `Projection` (module docstring)."""
    n = ideal.n_joints
    m = n - 2
    k = spherical_constants(ideal)
    ca, sa = k[f"cos(alpha_{n - 1})"], k[f"sin(alpha_{n - 1})"]
    a1, d1, a2, d2 = k[f"a_{n - 1}"], k[f"d_{n - 1}"], k[f"a_{n}"], k[f"d_{n}"]
    ring = ideal.ring
    kept = range(1, m + 1)
    lines = [ring.declaration("R"), "option(redSB);", "short=0;", *procedures()]

    def chain(rotation: str) -> list[str]:
        out = []
        for i in kept:
            p, q = k[f"cos(alpha_{i})"], k[f"sin(alpha_{i})"]
            a, d = k[f"a_{i}"], k[f"d_{i}"]
            out.append(f"matrix M{i}[4][4]=1,0,0,{a},0,{p},-{q},0,0,{q},{p},{d},0,0,0,1;")
        out.append("matrix E[4][4]=1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1;")
        out += [f"E=rigidinv(M{i})*{rotation.format(i=i)}*E;" for i in kept]
        out.append(f"matrix Sv[4][1]={k['S_x']},{k['S_y']},{k['S_z']},1; matrix Rv=E*Sv;")
        out.append("poly Rx=Rv[1,1]; poly Ry=Rv[2,1]; poly Rz=Rv[3,1]; poly H=Rv[4,1];")
        # H is 1 on the torus, D = prod (1 + t_i^2) in half-angle form
        out.append(f"poly sn=(Rz-({d1}+{ca}*{d2})*H)/({sa}*{a2});")
        out.append(
            f"poly cn=(Rx^2+Ry^2+Rz^2-({a1}^2+{a2}^2+{d1}^2+{d2}^2+2*{d1}*{ca}*{d2})*H^2"
            f"-2*{d1}*{sa}*{a2}*sn*H)/(2*{a1}*{a2});"
        )
        return out

    lines += chain("rzt(c{i},s{i})")
    lines.append("ideal circles=" + ",".join(f"c{i}^2+s{i}^2-1" for i in kept) + ";")
    lines.append("circles=std(circles);")
    lines.append("poly F=reduce(cn^2+sn^2-1,circles);")
    lines.append("poly N=reduce(Rx^2+Ry^2,circles);")
    lines.append(f"poly wx={a1}+{a2}*cn; poly wy={ca}*{a2}*sn-{sa}*{d2};")
    lines.append("poly P=reduce(Rx*wx+Ry*wy,circles); poly Q=reduce(Ry*wx-Rx*wy,circles);")
    lines.append("poly lc=reduce(cn,circles); poly ls=reduce(sn,circles);")
    # 1: (w_x, w_y) never zero on the circle of joint n
    lines.append(
        f"number c0=-({a1})/({a2}); int never;"
        f" if ({ca}==0) {{ never=({d2}!=0); }}"
        f" else {{ number s0=({sa})*({d2})/(({ca})*({a2})); never=(c0^2+s0^2!=1); }}"
    )
    # half-angle form, in its own ring
    lines.append(half_angle_ring(ring, kept).declaration("T"))
    lines.append("short=0;")
    lines += chain("rzth(t{i})")
    lines.append("poly FT=cn^2+sn^2*H^2-H^4; poly NT=Rx^2+Ry^2;")
    lines.append("ideal TV=" + ",".join(f"t{i}" for i in kept) + "; FT=stripunits(FT,TV);")
    # 2: N vanishes identically on no factor of F
    lines.append("list L=factorize(FT); int j; int divides=0;")
    lines.append(
        "for (j=1; j<=ncols(L[1]); j++) {"
        " if (deg(L[1][j])>0) { if (reduce(NT,std(L[1][j]))==0) { divides=1; } } }"
    )
    lines.append("setring R;")
    lines.append(f'print("{BEGIN}");')
    for i in kept:
        lines.append(f'print("@@PI {i} "+string(onpi(F,c{i},s{i},circles)));')
    lines.append('print("@@F "+string(F)); print("@@N "+string(N));')
    lines.append('print("@@L "+string(lc)); print("@@L "+string(ls));')
    lines.append('print("@@L "+string(P)); print("@@L "+string(Q));')
    lines.append('print("@@NEVER "+string(never));')
    lines.append("setring T;")
    lines.append('print("@@FT "+string(FT)); print("@@DIVIDES "+string(divides));')
    lines.append(f'print("{END}");')
    return "\n".join(lines)


def project_spherical(ideal: LoopIdeal, *, timeout: float, cancel=None) -> Projection:
    """The configuration set of a spherically closed chain projected onto joints
    1..n-2 (see the module docstring).

    Parameters
    ----------
    ideal : LoopIdeal
        Of a chain of revolute joints with a spherical closure.
    timeout : float
        Seconds for Singular.
    cancel : threading.Event, optional
        Stops Singular when set.

    Returns
    -------
    Projection
        With ``lift = "spherical"``, ``denominator`` N and ``hypersurface`` True.

    Raises
    ------
    NoProjection
        If the chain has no such projection, or a check of the module docstring fails
        (the message says which).
    SingularError
        From the Singular run.
    """
    script = spherical_script(ideal)
    run = run_singular(script, timeout=timeout, cancel=cancel)
    tagged = read_tagged(run.output, "spherical projection")
    n = ideal.n_joints
    try:
        never = tagged["@@NEVER"][0] == "1"
        divides = tagged["@@DIVIDES"][0] == "1"
        main, denominator, lifted = tagged["@@F"][0], tagged["@@N"][0], tagged["@@L"]
        on_pi = [(int(i), flag) for i, _, flag in
                 (text.partition(" ") for text in tagged.get("@@PI", []))]  # fmt: skip
        half_main = tagged["@@FT"][0]
    except (KeyError, IndexError, ValueError):
        raise SingularFailed("spherical projection: unreadable Singular output",
                             output=run.output) from None  # fmt: skip
    if not never:
        raise NoProjection(
            f"the point (w_x, w_y) of joint {n - 1}'s frame can be zero (joint {n - 1} is "
            "then free), so the projection is not injective"
        )
    if divides:
        raise NoProjection(
            f"the centre lies on axis {n - 1} along a whole factor of the hypersurface "
            f"equation (N = 0 there), so joint {n - 1} is not lifted there"
        )
    kept = tuple(range(1, n - 1))
    ring = ideal.ring
    half = half_angle_ring(ring, kept)
    return Projection(
        ring=ring,
        half_angle=half,
        kept=kept,
        eliminated=(n - 1, n),
        lift="spherical",
        conditions=(main,),
        main=main,
        hypersurface=True,
        main_on_pi=tuple(i for i, flag in on_pi if flag == "1"),
        half_angle_conditions=(half_main,),
        half_angle_main=half_main,
        lifts=tuple(zip((f"c{n}", f"s{n}", f"c{n - 1}", f"s{n - 1}"), lifted, strict=True)),
        denominator=denominator,
        loop_equations=ideal.generators,
    )
