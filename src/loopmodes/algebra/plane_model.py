"""A curve of a loop proved isomorphic to its projection onto the torus of two joints.

The Noether-position check (`loopmodes.algebra.noether`) proves that a loop of five or
six joints has one irreducible curve C, given by its prime E in the kept joints'
variables. Its real circuits can be counted exactly (`loopmodes.algebra.real_circuits`)
on a plane model: the projection D of C onto the torus of two kept joints i, j, when
the projection is an isomorphism. This module proves that it is, from exact Singular
computations over Q:

1. *D.* In a block order ranking the other kept joints' variables above
   ``c_i, s_i, c_j, s_j`` (an elimination order), the elements of E's reduced Gröbner
   basis free of the other variables generate ``E ∩ Q[c_i, s_i, c_j, s_j]``, the prime of
   the closure of D (E is prime).
2. *Its half-angle equation.* The curves' equation F on the two joints (the
   `loopmodes.algebra.torsion_hint`, found by an elimination that is not trusted) is
   checked: both parts of its exponential form on the torus
   (`loopmodes.algebra.torus_prime.torus_prime`, whose ideal with the circles is the
   prime of F's curve) lie in E, so D lies on F's curve; both are irreducible curves, so
   they are equal.
3. *The inverse map.* For every other variable v, the basis elements ``A v + B`` linear
   in v, with A in ``Q[c_i, s_i, c_j, s_j]`` and B free of v and of the variables not yet
   determined, are collected; if the A's have no common zero on D (their ideal with D's
   prime is the unit ideal), v = -B / A is a regular function on D. With every other
   variable so determined (in rounds, until a round determines none), the map
   ``phi: D -> C`` is regular, and ``phi(pi(c)) = c`` on C; as ``pi(C)`` is dense in D and
   C is closed, ``phi(D) = C``: pi is an isomorphism, and so is its restriction to the
   real points (the real circuits of C are those of D on the real torus).

If a check fails (D is not F's curve, or a variable is not determined everywhere on D),
there is no plane model, and the circuits are counted by tracing as before.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from loopmodes.algebra.evaluate import numeric_polynomial
from loopmodes.algebra.projection import Projection
from loopmodes.algebra.singular import SingularError, run_singular_processor_limited
from loopmodes.algebra.torsion_hint import CurveHint

PROCESSOR_SECONDS = 2.0
"""Singular's processor time for the checks (the line-symmetric Bricard's: 0.05 s; the
plane-symmetric's block basis does not finish in 10 s); beyond it there is no plane model
and the circuits are counted by tracing (processor time: the same on a busy machine)."""

_BEGIN, _END = "@@PLANE", "@@END"


@dataclass(frozen=True)
class PlaneModel:
    """A curve isomorphic to its projection onto the torus of two joints (proved).

    Attributes
    ----------
    joints : (int, int)
        The two kept joints (1-based).
    factor : str
        The projection's irreducible equation in their half-angle variables.
    inverse : tuple of (str, tuple of (str, str))
        Per other kept variable, in the order they are determined: its name and the pairs
        (A, B) with ``A v + B`` in the prime (Singular text over the kept variables).
    proof : str
        The checks in words.
    """

    joints: tuple[int, int]
    factor: str
    inverse: tuple[tuple[str, tuple[tuple[str, str], ...]], ...]
    proof: str

    def kept_angles(self, first: float, second: float, projection: Projection) -> dict:
        """The kept joints' angles (radians, joint -> angle) at a point of the model:
        the two joints' angles given, every other kept variable from its inverse (the
        pair whose A is largest there)."""
        ring = projection.ring
        index = {v: k for k, v in enumerate(ring.variables)}
        values = np.zeros(len(ring.variables))
        for joint, angle in zip(self.joints, (first, second), strict=True):
            values[index[f"c{joint}"]] = np.cos(angle)
            values[index[f"s{joint}"]] = np.sin(angle)
        for name, pairs in self.inverse:
            best = max(
                ((float(numeric_polynomial(a, ring)(values)), b) for a, b in pairs),
                key=lambda item: abs(item[0]),
            )
            values[index[name]] = -float(numeric_polynomial(best[1], ring)(values)) / best[0]
        angles = {}
        for joint in projection.kept:
            angles[joint] = float(np.arctan2(values[index[f"s{joint}"]],
                                             values[index[f"c{joint}"]]))  # fmt: skip
        return angles


def plane_model(
    curve: tuple[str, ...],
    projection: Projection,
    hint: CurveHint,
    *,
    timeout: float,
    cancel=None,
) -> PlaneModel | None:
    """The plane model of the curve whose prime is ``curve`` (see the module docstring).

    Parameters
    ----------
    curve : tuple of str
        The prime of the curve in the kept joints' variables (over Q).
    projection : Projection
    hint : CurveHint
        The curves' equation on two kept joints.
    timeout : float
        Wall seconds for Singular.
    cancel : threading.Event, optional

    Returns
    -------
    PlaneModel or None
        None if a check fails or Singular did not finish in `PROCESSOR_SECONDS`.
    """
    if not _irreducible(hint.half_angle, hint.joints):
        return None
    i, j = hint.joints
    plane = [f"c{i}", f"s{i}", f"c{j}", f"s{j}"]
    others = [v for v in projection.kept_variables if v not in plane]
    try:
        run = run_singular_processor_limited(
            _script(curve, others, plane, hint), processor_seconds=PROCESSOR_SECONDS,
            timeout=timeout, cancel=cancel,
        )  # fmt: skip
    except SingularError:  # its processor allowance used up included
        return None
    return _read(run.output, others, plane, hint, timeout)


def _variable_blocks(body: list[str]):
    """Per ``@@V`` block: the variable, its (A, B) pairs, the ``@@DET`` verdict and the
    generators of the A's common zeros (``@@Z``)."""
    blocks = []
    for line in body:
        if line.startswith("@@V "):
            blocks.append([line[4:], [], "", []])
        elif not blocks:
            continue
        elif line.startswith("@@A "):
            blocks[-1][1].append([line[4:], ""])
        elif line.startswith("@@B ") and blocks[-1][1]:
            blocks[-1][1][-1][1] = line[4:]
        elif line.startswith("@@DET "):
            blocks[-1][2] = line[6:]
        elif line.startswith("@@Z "):
            blocks[-1][3].append(line[4:])
    return [(n, tuple((a, b) for a, b in pairs), v, z) for n, pairs, v, z in blocks]


def _no_real_point(generators: list[str], plane: list[str], timeout: float) -> bool:
    """Whether a zero-dimensional ideal in the two joints' variables has no real point
    (msolve's real solutions; False if it is not zero-dimensional or msolve fails)."""
    from loopmodes.algebra.msolve import MsolveError, MsolveSystem, solve_system
    from loopmodes.algebra.terms import polynomial_terms

    polynomials = tuple(polynomial_terms(g, plane) for g in generators)
    try:
        answer = solve_system(MsolveSystem(tuple(plane), polynomials), timeout=timeout)
    except MsolveError:
        return False
    return answer.status == "inconsistent" or (answer.zero_dimensional and not answer.boxes)


def _irreducible(factor: str, joints: tuple[int, int]) -> bool:
    """Whether a half-angle polynomial of two joints is irreducible over Q (flint's
    factorisation)."""
    import flint

    from loopmodes.algebra.terms import polynomial_terms

    names = tuple(f"t{j}" for j in joints)
    terms = polynomial_terms(factor, names)
    context = flint.fmpq_mpoly_ctx.get(tuple(names), "degrevlex")
    polynomial = context.from_dict(
        {e: flint.fmpq(c.numerator, c.denominator) for e, c in terms.items()}
    )
    _, factors = polynomial.factor()
    return len(factors) == 1 and factors[0][1] == 1 and factors[0][0].total_degree() > 0


def _script(curve, others: list[str], plane: list[str], hint: CurveHint) -> str:
    """Singular lines of the three checks: ``@@IN`` (F's exponential form in E), then,
    for each other variable in the order they are determined (rounds until none is
    added): ``@@V name``, its pairs ``@@A``/``@@B`` and ``@@DET`` (``unit`` when the A's
    have no common zero on D, else ``zeros`` and their ideal's ``@@Z`` generators)."""
    lines = [
        f"ring P=0,({','.join([*others, *plane])}),(dp({len(others)}),dp(4));",
        "short=0;",
        "option(redSB);",
        "ideal E=std(ideal(" + ",".join(curve) + "));",
        "int j; int k; int ok; poly g; poly a; ideal D; ideal A; ideal Z; list AL; list BL;",
        "for (j=1; j<=ncols(E); j++) { if (E[j]!=0) { ok=1;",
        f"  for (k=1; k<={len(others)}; k++) {{ if (diff(E[j],var(k))!=0) {{ ok=0; }} }}",
        "  if (ok) { D=D,E[j]; } } }",
        "D=std(D);",
        f"ok=(dim(D)=={len(others) + 1});",  # a curve in the two joints' variables
        *(f"if (reduce({t},E)!=0) {{ ok=0; }}" for t in hint.torus),
        f'print("{_BEGIN}");',
        'print("@@IN "+string(ok));',
    ]
    m = len(others)
    lines += [
        f"intvec done={','.join(['0'] * m)}; int v; int u; int progress=1;",
        "while (progress) { progress=0;",
        f" for (v=1; v<={m}; v++) {{ if (done[v]==0) {{",
        "  A=0; AL=list(); BL=list();",
        "  for (j=1; j<=ncols(E); j++) { g=E[j]; a=diff(g,var(v));",
        "   ok=(a!=0 && diff(a,var(v))==0);",
        f"   for (k=1; k<={m}; k++) {{ if (diff(a,var(k))!=0) {{ ok=0; }}",
        "     if (k!=v && done[k]==0 && diff(g,var(k))!=0) { ok=0; } }",
        "   if (ok) { A=A,a; AL=insert(AL,a,size(AL)); BL=insert(BL,g-a*var(v),size(BL)); } }",
        "  if (size(A)>0) { done[v]=1; progress=1;",
        '   print("@@V "+string(var(v)));',
        "   for (j=1; j<=size(AL); j++) {",
        '    print("@@A "+string(AL[j])); print("@@B "+string(BL[j])); }',
        "   Z=std(D+A);",
        '   if (dim(Z)==-1) { print("@@DET unit"); } else { print("@@DET zeros");',
        '    for (j=1; j<=ncols(Z); j++) { print("@@Z "+string(Z[j])); } } }',
        " } } }",
    ]
    lines.append(f'print("{_END}");')
    return "\n".join(lines)


def _read(output: str, others: list[str], plane: list[str], hint: CurveHint,
          timeout: float) -> PlaneModel | None:  # fmt: skip
    """The plane model from the script's output, or None if a check failed."""
    lines = [line.strip() for line in output.splitlines()]
    try:
        body = lines[lines.index(_BEGIN) + 1 : lines.index(_END)]
    except ValueError:
        return None
    if "@@IN 1" not in body:
        return None
    inverse, complex_only = [], []
    for name, pairs, verdict, zeros in _variable_blocks(body):
        if not pairs or verdict not in ("unit", "zeros"):
            return None
        if verdict == "zeros":
            if not _no_real_point(zeros, plane, timeout):
                return None
            complex_only.append(name)
        inverse.append((name, pairs))
    if len(inverse) != len(others):
        return None
    i, j = hint.joints
    proof = (
        f"the mode is isomorphic to its projection onto joints {i}, {j} (Singular, over "
        f"Q): in a block order eliminating the other kept joints, the projection's prime "
        "is the part of the mode's prime free of them and contains both parts of the "
        "exponential form of the curve's equation (so the projection is that irreducible "
        "curve), and every other kept joint's cosine and sine is A v + B = 0 with "
        "coefficients A that have no common zero on it (a regular inverse)"
        + (
            f", except for {', '.join(complex_only)}, whose A's have finitely many common "
            "zeros on it, none real (msolve): the projection is a homeomorphism of the real "
            "points"
            if complex_only
            else ""
        )
    )
    return PlaneModel(hint.joints, hint.half_angle, tuple(inverse), proof)
