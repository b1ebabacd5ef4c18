"""Engines that decompose a loop's configuration set, and the order they are tried in.

Each engine says which mechanisms it supports (`Engine.supports` returns None, or the
reason it does not) and runs under a `Deadline`, returning `Components` (the
`loopmodes.analysis.components.Component` list with notes) or raising
`EngineDeclined` when it finds it cannot answer for this mechanism (e.g. msolve finds the
loop mobile, so its rigidity answer does not apply).

Engines:

``msolve``
    rigidity check: msolve on the whole loop ideal. Zero-dimensional: the loop is rigid;
    its real assemblies are listed (certified) and the complex ones counted from the
    rational parametrisation; the eliminant's factors over Q give the degrees of the
    Q-irreducible point sets. Inconsistent: the loop closes nowhere, not even over C.
    Positive-dimensional: declined (the loop moves).
``singular``
    minimal associated primes over Q or the number field (minAssGTZ): exact, first
    class for any loop, but can take minutes on generic parameters.
``modular``
    the same decomposition modulo a large prime (`loopmodes.algebra.modular`), lifted to
    Q by rational reconstruction where Singular confirms the lift; labelled modular (not
    certified).
``witness``
    a witness slice (`loopmodes.algebra.witness`): the number and degrees of the
    top-dimensional components in a fraction of a second; when there is exactly one, it is
    the whole configuration set (its equations are the loop equations), reported as a
    mode not certified (lower-dimensional components are not searched). Run alongside
    Singular, it answers when Singular does not finish.
``elimination``
    the loop projected exactly onto n - 2 joints (`loopmodes.algebra.projection`) and
    decomposed there (`loopmodes.algebra.torus`): proved for planar and spherical loops
    of any length (a hypersurface: the factors of one half-angle polynomial) and for
    loops of four joints; for spatial six-joint loops whose projection is one
    irreducible component (with, for a curve, isolated configurations beside it), proved
    by a free module over linear forms (`loopmodes.algebra.noether`); declined for other
    loops.
a family's engine
    a registered family's own route (`loopmodes.analysis.family.Family.engine`), named
    by its entry point (`loopmodes.analysis.engine_names`); `default_engines` adds the
    families' engines it is given. Its ``supports`` says whether the mechanism belongs to
    the family; its ``run`` may return a finished `ModeAnalysis`.

`loopmodes.analysis.engine_names.auto_order` is the order of ``engine="auto"``; Singular,
the witness slice and the modular outline are raced (`loopmodes.analysis.race`).
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

from loopmodes.algebra.modular import lift_components, modular_primes
from loopmodes.algebra.msolve import MsolveError, ring_real_solutions
from loopmodes.algebra.polynomials import LoopIdeal
from loopmodes.algebra.projection import NoProjection, project
from loopmodes.algebra.proved import NotTreated
from loopmodes.algebra.realpoints import SLICING, RealSampling, every_real_point
from loopmodes.algebra.singular import SingularError, SingularTimeout
from loopmodes.algebra.singular_locus import singular_equations
from loopmodes.algebra.spherical_projection import project_spherical
from loopmodes.algebra.torus import torus_components
from loopmodes.algebra.torus_circuits import exact_circuits
from loopmodes.algebra.torus_samples import sample_component
from loopmodes.algebra.witness import witness_outline
from loopmodes.analysis.components import Component
from loopmodes.analysis.engine_names import auto_order
from loopmodes.errors import AnalysisError
from loopmodes.limits import SHORTEST_WAIT, Deadline, ProcessClock, TimeLimitExceeded
from loopmodes.model.mechanism import Mechanism

if TYPE_CHECKING:
    from loopmodes.analysis.result import ModeAnalysis

NUMERICAL_FAILURES = (np.linalg.LinAlgError, FloatingPointError)
"""Failures of numerical linear algebra (a singular system, an SVD that does not
converge on values that overflowed): a route that meets one has failed like a route that
declines, and the next route answers."""


def numerical_failure(what: str, exc: BaseException) -> str:
    """The note that says a route failed numerically and the next one answers."""
    return f"{what} failed numerically ({type(exc).__name__}: {exc}); the next route answers"


class EngineDeclined(AnalysisError):
    """An engine ran but cannot answer for this mechanism (the reason is the message)."""


class LoopCannotClose(AnalysisError):
    """The loop equations have no solution at all (certified by msolve)."""


@dataclass(frozen=True)
class Components:
    """What an engine found.

    Attributes
    ----------
    engine : str
    components : tuple of Component
    notes : tuple of str
        What the engine did (times, checks, fall-backs).
    certified : bool
        Whether every component is exact.
    field : str
        Coefficient field of the exact computation.
    real : mapping of int to RealSampling
        Real points the engine already computed, by component index (msolve's rigid
        assemblies).
    complex_count : int or None
        Number of complex points of a zero-dimensional loop.
    """

    engine: str
    components: tuple[Component, ...]
    notes: tuple[str, ...]
    certified: bool
    field: str
    real: dict
    complex_count: int | None = None


class Engine(Protocol):
    """An engine of the registry."""

    @property
    def name(self) -> str:
        """The engine's name, one of `loopmodes.analysis.engine_names.auto_order`."""

    def supports(self, mechanism: Mechanism, ideal: LoopIdeal | None) -> str | None:
        """None if the engine can treat the mechanism, else the reason it cannot."""

    def run(
        self, mechanism: Mechanism, ideal: LoopIdeal, deadline: Deadline
    ) -> Components | ModeAnalysis:
        """Decompose the configuration set (raises `EngineDeclined`, `TimeLimitExceeded`).

        An engine that assembles its own modes (a family's route) may return a finished
        `ModeAnalysis` instead; `find_modes_general` then passes it through with its notes.
        """


def _seconds(deadline: Deadline) -> float:
    left = deadline.remaining()
    return 3600.0 if np.isinf(left) else max(left, SHORTEST_WAIT)


NOT_EXACT = "the loop equations are not exact (not algebraic)"
"""Why an engine that works on the loop ideal does not support a mechanism without one."""


def exact_only(ideal: LoopIdeal | None) -> str | None:
    """`Engine.supports` of an engine that needs only the exact loop ideal: None if there
    is one, else `NOT_EXACT`."""
    return NOT_EXACT if ideal is None else None


@contextmanager
def msolve_declines(route: str) -> Iterator[None]:
    """Turn an msolve failure in the block into `EngineDeclined` (``"<route> failed:
    <reason>"``), so that the next route answers; a time limit passes through.

    Raises
    ------
    EngineDeclined
        For a `loopmodes.algebra.msolve.MsolveError` that is no `TimeLimitExceeded`.
    """
    try:
        yield
    except MsolveError as exc:
        if isinstance(exc, TimeLimitExceeded):
            raise
        raise EngineDeclined(f"{route} failed: {exc}") from None


@dataclass(frozen=True)
class MsolveRigidity:
    """The rigidity check by msolve (see the module docstring)."""

    name: str = "msolve"

    def supports(self, mechanism: Mechanism, ideal: LoopIdeal | None) -> str | None:
        return exact_only(ideal)

    def run(
        self, mechanism: Mechanism, ideal: LoopIdeal, deadline: Deadline
    ) -> Components | ModeAnalysis:
        with msolve_declines("msolve"):
            solutions = ring_real_solutions(
                ideal.generators, ideal.ring, timeout=_seconds(deadline), parametrize=True
            )
        if solutions.status == "inconsistent":
            raise LoopCannotClose(
                "the loop equations have no solution, not even complex ones (msolve)"
            )
        if solutions.status == "positive-dimensional":
            raise EngineDeclined(
                f"msolve: the loop ideal is positive-dimensional (the loop moves; "
                f"{solutions.elapsed:.2f} s)"
            )
        count = solutions.complex_count
        degrees = solutions.factor_degrees
        split = (
            "irreducible over Q (one eliminant factor)"
            if len(degrees) == 1
            else f"over Q the eliminant factors with degrees {list(degrees)}"
        )
        notes = [
            f"msolve: the loop ideal is zero-dimensional: the loop is rigid, with {count} "
            f"complex assemblies, {len(solutions.points)} of them real "
            f"({solutions.elapsed:.2f} s; certified real root isolation)"
        ]
        if ideal.ring.is_rational:
            notes.append(f"the set of complex assemblies is {split}")
        component = Component(
            index=1,
            dimension=0,
            generators=ideal.generators,
            ring=ideal.ring,
            degree=count,
            route="msolve",
            certified=True,
            notes=tuple(notes),
            certificate=(
                "msolve: the loop ideal is zero-dimensional; every real point isolated in a "
                "certified box from msolve's rational parametrisation over Q"
            ),
        )
        real = every_real_point(solutions, ideal.ring, mechanism)
        return Components(
            engine=self.name,
            components=(component,),
            notes=tuple(notes),
            certified=True,
            field=ideal.ring.field_text(),
            real={1: real},
            complex_count=count,
        )


def race_minimal_primes(ideal: LoopIdeal, methods, *, timeout: float, cancel=None,
                        clocks=None):  # fmt: skip
    """Minimal primes by several Singular algorithms at once; the first to finish wins and
    the others are stopped (all of them when ``cancel``, a `threading.Event`, is set).
    A `loopmodes.limits.ProcessClock` of each Singular run is appended to ``clocks`` (a
    list) if given.

    Returns
    -------
    primes : tuple of loopmodes.algebra.decompose.Component
    method : str
        The algorithm that answered.

    Raises
    ------
    SingularTimeout
        If none finishes in time; else the first failure if all fail.
    """
    from loopmodes.algebra.decompose import minimal_primes

    timers = {m: ProcessClock() for m in methods}
    if clocks is not None:
        clocks.extend(timers.values())
    if len(methods) == 1:
        method = methods[0]
        primes = minimal_primes(ideal, timeout=timeout, method=method, cancel=cancel,
                                clock=timers[method])  # fmt: skip
        return primes, method
    cancels = {m: threading.Event() for m in methods}
    if cancel is not None:
        threading.Thread(target=_relay, args=(cancel, cancels.values()), daemon=True).start()
    pool = ThreadPoolExecutor(max_workers=len(methods), thread_name_prefix="singular")
    futures = {
        pool.submit(minimal_primes, ideal, timeout=timeout, method=m, cancel=cancels[m],
                    clock=timers[m]): m
        for m in methods
    }  # fmt: skip
    pool.shutdown(wait=False)
    failures: list[BaseException] = []
    try:
        for future in as_completed(futures):
            try:
                primes = future.result()
            except SingularError as exc:
                failures.append(exc)
                continue
            return primes, futures[future]
    finally:
        for event in cancels.values():
            event.set()
    timeouts = [f for f in failures if isinstance(f, SingularTimeout)]
    raise (timeouts or failures)[0]


def _relay(cancel: threading.Event, events) -> None:
    """Set every event once ``cancel`` is set (or all of them are)."""
    events = list(events)
    while not cancel.wait(0.1):
        if all(e.is_set() for e in events):
            return
    for e in events:
        e.set()


@dataclass(frozen=True)
class SingularPrimes:
    """Minimal associated primes over the coefficient field (Singular's minAssGTZ)."""

    name: str = "singular"

    def supports(self, mechanism: Mechanism, ideal: LoopIdeal | None) -> str | None:
        if ideal is None:
            return NOT_EXACT
        from loopmodes.algebra.singular import SingularNotFound, find_singular

        try:
            find_singular()
        except SingularNotFound as exc:
            return str(exc)
        return None

    def run(
        self,
        mechanism: Mechanism,
        ideal: LoopIdeal,
        deadline: Deadline,
        *,
        cancel=None,
        clocks=None,
    ) -> Components:
        """See `Engine.run`; ``cancel`` (a `threading.Event`) stops Singular when set;
        ``clocks`` (a list) receives a `loopmodes.limits.ProcessClock` per Singular run."""
        seconds = _seconds(deadline)
        methods = ("minAssGTZ", "minAssChar") if ideal.ring.is_rational else ("minAssGTZ",)
        try:
            primes, method = race_minimal_primes(ideal, methods, timeout=seconds, cancel=cancel,
                                                 clocks=clocks)  # fmt: skip
        except SingularTimeout:
            raise TimeLimitExceeded("Singular minimal primes", seconds) from None
        except SingularError as exc:
            raise EngineDeclined(f"Singular failed: {exc}") from None
        primes = _nonempty(primes, "Singular")
        drops = rank_drop(mechanism, ideal, {p.dimension for p in primes}, deadline)
        components = tuple(
            Component(
                index=k,
                dimension=p.dimension,
                generators=p.generators,
                ring=ideal.ring,
                degree=p.degree,
                route="singular",
                certified=True,
                certificate=(
                    f"a minimal associated prime of the loop ideal over "
                    f"{ideal.ring.field_text()} (Singular's {method}, exact)"
                ),
                singular_equations=drops.get(p.dimension),
                singular_criterion="twist" if drops.get(p.dimension) is not None else "",
            )
            for k, p in enumerate(primes, start=1)
        )
        note = (
            f"Singular: {len(components)} minimal primes over {ideal.ring.field_text()} "
            f"({method}), dimensions {[c.dimension for c in components]}"
        )
        return Components(self.name, components, (note,), True, ideal.ring.field_text(), {})


def _nonempty(primes, who: str):
    """The primes of positive or zero dimension; `LoopCannotClose` if there are none
    (Singular writes the empty set, the unit ideal, as one prime of dimension -1)."""
    kept = tuple(p for p in primes if p.dimension >= 0)
    if not kept:
        raise LoopCannotClose(
            f"the loop equations have no solution, not even complex ones ({who}: the loop "
            "ideal is the unit ideal)"
        )
    return kept


@dataclass(frozen=True)
class EliminationRoute:
    """Components from the exact projection onto n - 2 joints (see the module docstring)."""

    name: str = "elimination"

    def supports(self, mechanism: Mechanism, ideal: LoopIdeal | None) -> str | None:
        if ideal is None:
            return NOT_EXACT
        if not mechanism.dh.all_revolute:
            return "it treats loops of revolute joints only"
        if mechanism.closure.type not in ("rigid", "spherical"):
            return "it treats rigid and spherical closures only"
        return SingularPrimes().supports(mechanism, ideal)

    def run(
        self, mechanism: Mechanism, ideal: LoopIdeal, deadline: Deadline, *, cancel=None
    ) -> Components:
        """See `Engine.run`; ``cancel`` (a `threading.Event`) stops Singular when set."""
        try:
            if mechanism.closure.type == "spherical":
                projection = project_spherical(ideal, timeout=_seconds(deadline), cancel=cancel)
            else:
                projection = project(ideal, timeout=_seconds(deadline), cancel=cancel)
            proved, notes = torus_components(projection, timeout=_seconds(deadline), cancel=cancel)
        except SingularTimeout:
            raise TimeLimitExceeded("the elimination route", _seconds(deadline)) from None
        except (NoProjection, NotTreated) as exc:
            raise EngineDeclined(f"engine elimination not used: {exc}") from None
        except SingularError as exc:
            raise EngineDeclined(f"elimination route failed: {exc}") from None
        with ThreadPoolExecutor(max_workers=1) as pool:  # two Singular runs side by side
            models = pool.submit(_plane_models, proved, projection, deadline, cancel)
            degrees = _degrees(proved, ideal, deadline, cancel)
            planes = models.result()
        real = {
            k: sample_component(c, projection, mechanism, seed=k,
                                **SLICING.get(c.prime.dimension, SLICING[3]))
            for k, c in enumerate(proved, start=1)
            if c.prime.dimension > 0 and c.sliced
        }  # fmt: skip
        if not proved:
            raise LoopCannotClose(
                "the loop equations have no solution, not even complex ones (elimination "
                "route: " + "; ".join(notes) + ")"
            )
        circuits = [exact_circuits(c, projection, mechanism, plane)
                    for c, plane in zip(proved, planes, strict=True)]  # fmt: skip
        # each component's singular locus: its own torus equations, else (a component known
        # by its prime only) the twist Jacobian's rank drop, as on Singular's route
        own = [_singular_equations(c, projection, ideal) for c in proved]
        drops = rank_drop(mechanism, ideal, {c.prime.dimension for c, e in zip(proved, own,
                          strict=True) if e is None}, deadline)  # fmt: skip
        loci = []  # (equations, criterion) per component
        for c, e in zip(proved, own, strict=True):
            twist = drops.get(c.prime.dimension) if e is None else None
            loci.append((e, "") if twist is None else (twist, "twist"))
        components = tuple(
            Component(
                index=k,
                dimension=c.prime.dimension,
                generators=c.prime.generators,
                ring=ideal.ring,
                degree=degrees[k - 1],
                route="elimination",
                certified=True,
                notes=(f"elimination route, certified: {c.proof}",)
                + ((why,) if why and c.prime.dimension == 1 else ()),
                certificate=f"elimination route: {c.proof}",
                singular_equations=loci[k - 1][0],
                singular_criterion=loci[k - 1][1],
                circuits=counted,
                curve=(c.on_torus[0], projection.kept)
                if c.prime.dimension == 1 and len(projection.kept) == 2 and len(c.on_torus) == 1
                else None,
            )
            for k, (c, (counted, why)) in enumerate(zip(proved, circuits, strict=True), start=1)
        )
        summary = (
            f"elimination route (certified): {len(components)} component(s) over "
            f"{ideal.ring.field_text()}, dimensions {[c.dimension for c in components]}, "
            f"degrees {[d if d is not None else 'not computed' for d in degrees]}"
        )
        return Components(self.name, components, (*notes, summary), True,
                          ideal.ring.field_text(), real)  # fmt: skip


RANK_DROP_DOF = 1
"""Components of this dimension get the twist Jacobian's rank-drop equations on routes
without their own singular locus (the minors of larger sizes are too many)."""


def rank_drop(mechanism: Mechanism, ideal: LoopIdeal, dimensions, deadline: Deadline) -> dict:
    """Dimension -> the loop Jacobian's rank-drop equations
    (`loopmodes.algebra.twist_jacobian`: twists for a rigid closure, the centre's velocity
    for a spherical one) for the 1-DOF components; no entry where they are not written
    (other dimensions, more joints than rows plus one, time)."""
    from loopmodes.algebra.twist_jacobian import loop_rows, rank_drop_equations

    if RANK_DROP_DOF not in dimensions:
        return {}
    if not 1 <= mechanism.n_joints - RANK_DROP_DOF <= loop_rows(mechanism):
        return {}
    share = deadline.share(0.1)
    equations = rank_drop_equations(mechanism, RANK_DROP_DOF, values=ideal.values,
                                    expired=share.expired)  # fmt: skip
    return {} if equations is None else {RANK_DROP_DOF: equations}


def _singular_equations(proved, projection, ideal: LoopIdeal) -> tuple[str, ...] | None:
    """Equations of a proved component's singular locus: from its torus equations; none
    for a torus theta_i = pi (smooth); not given for points."""
    if proved.on_torus:
        return singular_equations(proved.on_torus, projection.kept, ideal.ring)
    return () if proved.locked else None


DEGREE_MAX_DIMENSION = 2
"""Components of the elimination route up to this dimension get their degree (a standard
basis of the whole prime in every joint variable; for higher dimensions it can take
minutes, so it is not computed)."""


DEGREE_PROCESSOR_SECONDS = 2.0
"""Singular's processor time for the degree of a component known by its prime only."""


def _plane_models(proved, projection, deadline: Deadline, cancel) -> list:
    """Per component, its plane model (`loopmodes.algebra.plane_model`) where it has a
    hint (a curve known by its prime only), else None."""
    from loopmodes.algebra.plane_model import plane_model

    lifts = set(projection.lift_equations)
    out = []
    for c in proved:
        if c.plane_hint is None or c.prime.dimension != 1:
            out.append(None)
            continue
        curve = tuple(g for g in c.prime.generators if g not in lifts)
        out.append(plane_model(curve, projection, c.plane_hint, timeout=_seconds(deadline),
                               cancel=cancel))  # fmt: skip
    return out


def _degrees(proved, ideal: LoopIdeal, deadline: Deadline, cancel) -> list[int | None]:
    """Degrees of the elimination route's components (None where not computed: above
    `DEGREE_MAX_DIMENSION`, or Singular did not finish in the share of the time left or,
    for a component known by its prime only, in `DEGREE_PROCESSOR_SECONDS`)."""
    from loopmodes.algebra.decompose import prime_degree

    out: list[int | None] = []
    for k, c in enumerate(proved):
        if c.prime.dimension > DEGREE_MAX_DIMENSION:
            out.append(None)
            continue
        share = deadline.share(min(0.3, 1.0 / (len(proved) - k + 2)))
        # a component known by its prime only (a spatial loop's) can take long: an
        # allowance of processor time, so that whether it is given does not depend on load
        allowance = None if c.sliced else DEGREE_PROCESSOR_SECONDS
        try:
            out.append(prime_degree(c.prime.generators, ideal.ring, timeout=_seconds(share),
                                    cancel=cancel, processor_seconds=allowance))  # fmt: skip
        except SingularError:
            out.append(None)
    return out


@dataclass(frozen=True)
class ModularOutlineEngine:
    """Minimal primes modulo a large prime, lifted to Q where Singular confirms the lift."""

    name: str = "modular"

    def supports(self, mechanism: Mechanism, ideal: LoopIdeal | None) -> str | None:
        return SingularPrimes().supports(mechanism, ideal)

    def run(
        self, mechanism: Mechanism, ideal: LoopIdeal, deadline: Deadline, *, cancel=None
    ) -> Components:
        """See `Engine.run`; ``cancel`` (a `threading.Event`) stops Singular when set."""
        seconds = _seconds(deadline)
        try:
            outline = modular_primes(ideal, timeout=0.8 * seconds, cancel=cancel)
        except SingularTimeout:
            raise TimeLimitExceeded("modular minimal primes", 0.8 * seconds) from None
        except SingularError as exc:
            raise EngineDeclined(f"Singular (modular) failed: {exc}") from None
        field = f"GF({outline.prime})"
        if all(c.dimension < 0 for c in outline.components):
            raise EngineDeclined(
                f"modular outline: the loop ideal is the unit ideal modulo {outline.prime} "
                "(no complex solution; not certified)"
            )
        lift = lift_components(ideal, outline, deadline=deadline.share(0.8), cancel=cancel)
        lifted = lift.generators
        checked = [g is not None for g in lifted]
        components = []
        for k, c in enumerate(outline.components, start=1):
            ok = checked[k - 1]
            notes = [
                f"modular (not certified): a minimal prime modulo {outline.prime}"
                + (f" with w = {outline.root}" if outline.root is not None else "")
                + f", dimension {c.dimension}, degree {c.degree}"
            ]
            if ok:
                notes.append(
                    "lifted to Q by rational reconstruction; checked exactly over Q: it "
                    "contains the loop ideal and has this dimension (primality and "
                    "completeness of the list not proven)"
                )
            else:
                notes.append("not lifted to the mechanism's field: known modulo p only")
            components.append(
                Component(
                    index=k,
                    dimension=c.dimension,
                    generators=lifted[k - 1] if ok else c.generators,
                    ring=ideal.ring if ok else c.ring,
                    degree=c.degree,
                    route="modular",
                    certified=False,
                    notes=tuple(notes),
                    certificate=(
                        "not certified: a minimal prime modulo a large prime"
                        + (
                            ", lifted to Q and checked to contain the loop ideal; its primality "
                            "and the completeness of the list are not proved"
                            if ok
                            else "; known modulo p only"
                        )
                    ),
                )
            )
        note = (
            f"modular outline (not certified): {len(components)} minimal primes modulo "
            f"{outline.prime}, dimensions {[c.dimension for c in components]}, degrees "
            f"{[c.degree for c in components]}; {sum(c.exact for c in components)} lifted to "
            f"{ideal.ring.field_text()}" + (f" ({'; '.join(lift.notes)})" if lift.notes else "")
        )
        if all(c.exact for c in components):
            field = ideal.ring.field_text()
        return Components(self.name, tuple(components), (note,), False, field, {})


@dataclass(frozen=True)
class WitnessSlice:
    """One top-dimensional component found by witness slices (see the module docstring)."""

    name: str = "witness"

    def supports(self, mechanism: Mechanism, ideal: LoopIdeal | None) -> str | None:
        return exact_only(ideal)

    def run(
        self, mechanism: Mechanism, ideal: LoopIdeal, deadline: Deadline
    ) -> Components | ModeAnalysis:
        with msolve_declines("witness slice"):
            outline = witness_outline(ideal, timeout=_seconds(deadline))
        if outline is None:
            raise EngineDeclined("witness slice: the configuration set is not positive-dimensional")
        seen = (
            f"witness slice (not certified): the configuration set has dimension "
            f"{outline.dimension} and {outline.count} top-dimensional component(s) of degree "
            f"{list(outline.degrees)} over {ideal.ring.field_text()} ({outline.slices} random "
            "rational slice(s), eliminant factored over Q)"
        )
        if outline.count != 1:
            raise EngineDeclined(seen + "; their separate equations are not known from it")
        component = Component(
            index=1,
            dimension=outline.dimension,
            generators=ideal.generators,
            ring=ideal.ring,
            degree=outline.degrees[0],
            route="witness",
            certified=False,
            certificate=(
                "not certified: the only top-dimensional component seen by random witness "
                "slices (probabilistic); its own prime ideal and the components of lower "
                "dimension are not known"
            ),
            notes=(
                seen,
                "the mode is the whole configuration set, written by the loop equations; "
                "components of lower dimension (if any) were not searched",
            ),
        )
        return Components(self.name, (component,), (seen,), False, ideal.ring.field_text(), {})


def default_engines(extra: dict[str, Engine] | None = None) -> dict[str, Engine]:
    """The registry: engine name -> engine, in `auto_order`.

    Parameters
    ----------
    extra : dict of str to Engine, optional
        The families' engines (`loopmodes.analysis.family.Family.engine`), by name.
    """
    engines: dict[str, Engine] = {
        "msolve": MsolveRigidity(),
        "elimination": EliminationRoute(),
        "singular": SingularPrimes(),
        "witness": WitnessSlice(),
        "modular": ModularOutlineEngine(),
    }
    engines.update(extra or {})
    return {name: engines[name] for name in auto_order() if name in engines}


def real_of(found: Components, index: int) -> RealSampling | None:
    """Real points an engine already computed for a component, if any."""
    return found.real.get(index)
