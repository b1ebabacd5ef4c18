"""The lean classification of one architecture, under its own time limit.

`classify` (one architecture) and `classify_many` (a task's worth) are the one place where
a sweep calls the analysis: `lean_signature` (a registered family's lean route,
`loopmodes.analysis.family.Family.signature`, or the general core, `general_signature`). The
analysis runs in a forked child that is killed at each architecture's deadline
(`isolation.map_limited`): Dask has no per-task time-out, so the limit lives inside the
task. Routes, in order:

- ``exact``: the analysis on the mechanism's exact values (given half of the budget);
- ``rational approximation``: the same analysis on nearby rational values of some of
  them (e.g. a twist pi/2 - 1/20, whose cosine is not algebraic), as ``loopmodes
  analyze`` labels it (proved for those values, not certified for the given ones); the
  message says which values were replaced;
- ``modular``: reserved for the general core (decomposition modulo a prime);
- ``fallback``: when the exact route cannot finish, the same analysis on values rounded
  to double precision (rational values, and twists with rational cosine and sine, stay
  exact; other twists get the nearest rational tan(alpha/2)): special geometry that
  depends on the exact values can be lost, and the result says so. A twist that is a
  rational multiple of pi with a cosine of high algebraic degree (e.g. 91 degrees,
  degree 48) goes to the fallback at once: the exact route cannot finish on it.

A failure (time-out, an architecture the route does not treat, an error) is a result
like any other, never an exception.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import sympy as sp

from loopmodes.analysis.family import RouteDeclined, family_of
from loopmodes.analysis.modes import TOLERANCE
from loopmodes.analysis.signature import Signature
from loopmodes.errors import AnalysisError, InputError, NotAssemblable
from loopmodes.limits import SHORTEST_WAIT, Deadline, TimeLimitExceeded
from loopmodes.model.closures import SphericalClosure
from loopmodes.model.mechanism import Joint, Mechanism
from loopmodes.sweep.isolation import map_limited

TIMEOUT = 20.0
"""Default time limit of one architecture, seconds."""
EXACT_SHARE = 0.5
"""Share of the time limit given to the exact route before the fallback."""
ROUTES = ("exact", "rational approximation", "modular", "fallback")
STATUSES = ("ok", "timeout", "unsupported", "error")
MAX_CYCLOTOMIC_DEGREE = 8
"""A twist (p/q) pi whose cosine and sine span a field of larger degree skips the exact route."""


def lean_signature(mechanism: Mechanism) -> Signature:
    """The analysis a sweep runs on one architecture: a registered family's lean route
    (for an RRRRS, the structured route), the general core for any other loop
    (`general_signature`)."""
    family = family_of(mechanism)
    signature = family.signature(mechanism) if family is not None else None
    return general_signature(mechanism) if signature is None else signature


def general_signature(mechanism: Mechanism, deadline: Deadline | None = None) -> Signature:
    """The mode signature of any loop by the general core
    (`loopmodes.analysis.general.find_modes_general`). Its time limit is ``deadline``
    (raising `TimeLimitExceeded`), or in a sweep none here: the forked child that runs it
    keeps the sweep's."""
    from loopmodes.analysis.engines import LoopCannotClose, default_engines
    from loopmodes.analysis.general import find_modes_general, raise_if_unanswered

    try:
        found = find_modes_general(
            mechanism, deadline=deadline or Deadline.none(), engines=default_engines()
        )
    except (NotAssemblable, LoopCannotClose) as exc:  # a class of its own, not a failure
        return Signature(dofs=(), isolated=0, transitions=0, residual=0.0,
                         length_scale=mechanism.length_scale, notes=(str(exc),),
                         circuits=(), singular=0)  # fmt: skip
    raise_if_unanswered(found)  # no engine answered: a failure, not "no modes"
    modes = sorted(found.modes, key=lambda m: (-m.dof, m.id))
    residuals = [s.residual for m in found.modes for s in m.samples]
    residuals += [t.residual for t in found.transitions]
    residuals += [c.residual for c in found.isolated]
    notes = list(found.engine_notes)
    if found.route != "exact":
        notes.insert(0, f"{found.engine} route on nearby exact values of some values given "
                        "(not certified for the values given)")  # fmt: skip
    elif not found.certified:
        notes.insert(0, f"{found.engine} outline (not certified)")
    return Signature(
        dofs=tuple(m.dof for m in modes),
        isolated=len(found.isolated),
        transitions=len(found.transitions),
        residual=max(residuals, default=0.0),
        length_scale=mechanism.length_scale,
        notes=tuple(notes),
        certified=found.certified,
        route=found.route,
        circuits=tuple(m.circuits for m in modes),
        singular=len(found.singular) if found.singular_known else None,
    )


@dataclass(frozen=True)
class Classification:
    """The lean classification of one architecture.

    Attributes
    ----------
    status : {"ok", "timeout", "unsupported", "error"}
    route : {"exact", "rational approximation", "modular", "fallback", ""}
        The route that answered ("" when none did).
    dofs : tuple of int
        DOF of each motion mode, descending (empty on failure).
    isolated : int
        Isolated real assemblies (0-DOF components with real points).
    transitions : int
    circuits : tuple of (int or None)
        Real circuits of each mode, in the order of ``dofs`` (None: not counted).
    singular : int or None
        Singular configurations inside the modes (None: not computed).
    seconds : float
        Wall time of the classification.
    residual : float
        Largest loop residual of the witness configurations and transitions (length
        units); NaN on failure.
    tolerance : float
        Witnesses close the loop to ``tolerance * length_scale``.
    length_scale : float
    message : str
        Why it failed, or the route's notes.
    """

    status: str
    route: str
    dofs: tuple[int, ...] = ()
    isolated: int = 0
    transitions: int = 0
    circuits: tuple[int | None, ...] = ()
    singular: int | None = None
    seconds: float = 0.0
    residual: float = math.nan
    tolerance: float = TOLERANCE
    length_scale: float = math.nan
    message: str = ""

    @property
    def ok(self) -> bool:
        """True if a route answered."""
        return self.status == "ok"

    @property
    def modes(self) -> int:
        """Number of motion modes (components with real points, DOF >= 1)."""
        return len(self.dofs)

    @property
    def kinematotropic(self) -> bool:
        """Components of different dimension with real points (isolated ones: dimension 0)."""
        return len(set(self.dofs) | ({0} if self.isolated else set())) > 1

    @property
    def signature(self) -> str:
        """Readable signature, e.g. ``"modes 2,1,1,1,1; transitions 5"`` or ``"modes 1;
        circuits 2; transitions 0"`` ("" on failure)."""
        if not self.ok:
            return ""
        if not self.dofs and not self.isolated:
            return "cannot be assembled"
        parts = [f"modes {','.join(map(str, self.dofs)) or 'none'}"]
        if self.circuits:
            parts.append(f"circuits {_circuits_text(self.circuits)}")
        if self.isolated:
            parts.append(f"isolated {self.isolated}")
        parts.append(f"transitions {self.transitions}")
        if self.singular:
            parts.append(f"singular {self.singular}")
        return "; ".join(parts)

    def row(self) -> dict:
        """The result columns of a results table (see `loopmodes.sweep.store`); what is
        not known (the signature of a failure) is None."""
        ok = self.ok
        return {
            "signature": self.signature,
            "modes": self.modes if ok else None,
            "dofs": ",".join(map(str, self.dofs)) if ok else None,
            "isolated": self.isolated if ok else None,
            "transitions": self.transitions if ok else None,
            "circuits": _circuits_text(self.circuits) if ok and self.circuits else None,
            "singular": self.singular if ok else None,
            "kinematotropic": self.kinematotropic if ok else None,
            "route": self.route,
            "status": self.status,
            "message": self.message,
            "residual": _known(self.residual),
            "tolerance": self.tolerance,
            "length_scale": _known(self.length_scale),
            "seconds": self.seconds,
        }


def _circuits_text(circuits) -> str:
    """``"2"``, ``"1,1"``; ``-`` for a mode whose circuits were not counted."""
    return ",".join("-" if c is None else str(c) for c in circuits)


def _known(value: float) -> float | None:
    """None (a null in the table) for a value that is not known (NaN)."""
    return None if math.isnan(value) else float(value)


def classify(mechanism: Mechanism, *, timeout: float = TIMEOUT) -> Classification:
    """Classify one architecture: mode signature, route, time; failures as data.

    Parameters
    ----------
    mechanism : Mechanism
    timeout : float
        Seconds for the whole classification (exact route and fallback).

    Returns
    -------
    Classification
    """
    [result] = classify_many([mechanism], timeout=timeout)
    return result


def classify_many(
    mechanisms: Sequence[Mechanism], *, timeout: float = TIMEOUT
) -> Iterator[Classification]:
    """`classify` for many architectures, in order; the exact route of consecutive ones
    runs in one forked child (`isolation.map_limited`), each under its own time limit.
    """
    reasons = [_out_of_reach(m) for m in mechanisms]
    exact = map_limited(
        lean_signature,
        [m for m, reason in zip(mechanisms, reasons, strict=True) if reason is None],
        seconds=timeout * EXACT_SHARE,
        stage="exact",
    )
    for mechanism, reason in zip(mechanisms, reasons, strict=True):
        if reason is not None:
            yield _fallback(mechanism, [reason], timeout, 0.0)
            continue
        ok, value, elapsed = next(exact)
        if ok:
            yield exact_classification(value, elapsed)
        elif isinstance(value, TimeLimitExceeded):
            note = f"the exact route did not finish within {value.seconds:.3g} s"
            yield _fallback(mechanism, [note], timeout, elapsed)
        else:
            yield _failure(value, elapsed, [])


def exact_classification(signature: Signature, seconds: float) -> Classification:
    """The classification of an answer of the exact route (`general_signature`)."""
    return _classification(_exact_route(signature), signature, seconds, [])


def _exact_route(signature: Signature) -> str:
    """The route of an answer of the exact stage: `ROUTES` minus the fallback (an answer on
    nearby values is not certified for the given ones, and says so by its route)."""
    if signature.route != "exact":
        return "rational approximation"
    return "exact" if signature.certified else "modular"


def _fallback(mechanism: Mechanism, notes: list[str], timeout: float, spent: float):
    """The fallback route with what is left of the time limit."""
    notes = [
        *notes,
        "fallback: values rounded to double precision (special geometry that depends on "
        "exact values may be lost)",
    ]
    start = time.perf_counter()
    try:
        rounded = rounded_mechanism(mechanism)
    except Exception as exc:
        return _failure(exc, spent + time.perf_counter() - start, notes)
    left = max(timeout - spent - (time.perf_counter() - start), SHORTEST_WAIT)
    [(ok, value, _)] = list(map_limited(lean_signature, [rounded], seconds=left, stage="fallback"))
    total = spent + time.perf_counter() - start
    if ok:
        return _classification("fallback", value, total, notes)
    return _failure(value, total, notes, timeout)


def _classification(route: str, signature: Signature, seconds: float, notes) -> Classification:
    return Classification(
        status="ok",
        route=route,
        dofs=signature.dofs,
        isolated=signature.isolated,
        transitions=signature.transitions,
        circuits=signature.circuits,
        singular=signature.singular,
        seconds=seconds,
        residual=signature.residual,
        length_scale=signature.length_scale,
        message="; ".join([*notes, *signature.notes]),
    )


def _failure(error: BaseException, seconds: float, notes, timeout: float | None = None):
    if isinstance(error, TimeLimitExceeded):
        status, text = "timeout", f"no route finished within {timeout:.3g} s ({error})"
    elif isinstance(error, RouteDeclined):
        status, text = "unsupported", str(error)
    elif isinstance(error, AnalysisError | InputError):
        status, text = "error", str(error)
    else:
        status, text = "error", f"{type(error).__name__}: {error}"
    return Classification(status, "", seconds=seconds, message="; ".join([*notes, text]))


def _out_of_reach(mechanism: Mechanism) -> str | None:
    try:
        return exact_out_of_reach(mechanism)
    except Exception:
        return None  # the exact route will say what is wrong


def exact_out_of_reach(mechanism: Mechanism) -> str | None:
    """Why the exact route cannot finish on this mechanism, or None.

    Today: a twist (p/q) pi (other than the last, which the loop does not use) whose
    cosine and sine span a field of degree phi(n) > `MAX_CYCLOTOMIC_DEGREE`, with n the
    order of the root of unity exp(i alpha).
    """
    for k, joint in enumerate(mechanism.exact_joints()[:-1], start=1):
        ratio = sp.sympify(joint.alpha) / sp.pi
        if not ratio.is_Rational:
            continue
        order = 2 * ratio.q // math.gcd(int(ratio.p), 2 * ratio.q)
        degree = int(sp.totient(order))
        if degree > MAX_CYCLOTOMIC_DEGREE:
            return (
                f"alpha_{k} = {joint.alpha}: its cosine and sine span a field of degree "
                f"{degree}, out of reach of the exact route"
            )
    return None


def rounded_mechanism(mechanism: Mechanism) -> Mechanism:
    """The mechanism with its values rounded to double precision, exactly.

    Rational lengths and centre coordinates stay; others become the rational of their
    double value. Twists with rational cosine and sine stay; others become 2 atan(t)
    with t the double value of tan(alpha/2) as a rational, so cos and sin stay rational.
    """
    joints = tuple(
        Joint(
            alpha=_twist(j.alpha),
            a=_length(j.a),
            d=_length(j.d),
            theta=_twist(j.theta),
            kind=j.kind,
        )
        for j in mechanism.exact_joints()
    )
    closure = mechanism.closure
    if closure.type == "spherical":
        closure = SphericalClosure(center=tuple(_length(c) for c in mechanism.exact_center()))
    return Mechanism(
        name=mechanism.name,
        title=mechanism.title,
        reference=mechanism.reference,
        joints=joints,
        closure=closure,
        parameters={},
        notes=mechanism.notes,
        source=mechanism.source,
    )


def _length(value: sp.Expr) -> sp.Expr:
    value = sp.sympify(value)
    return value if value.is_Rational else sp.Rational(repr(float(sp.N(value, 30))))


def _twist(alpha: sp.Expr) -> sp.Expr:
    alpha = sp.sympify(alpha)
    if sp.cos(alpha).is_Rational and sp.sin(alpha).is_Rational:
        return alpha
    value = float(sp.N(alpha, 30))
    return 2 * sp.atan(sp.Rational(repr(math.tan(value / 2))))
