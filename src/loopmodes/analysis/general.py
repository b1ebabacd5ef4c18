"""Motion modes of any single loop of 3 to 7 joints: engines, real points, assembly.

`find_modes_general` runs the engines of `loopmodes.analysis.engines` in order until one
answers (``engine="auto"``: msolve's rigidity check, the families' engines where they
apply and are given, then Singular's minimal primes raced against the witness slice and
the modular outline lifted to Q, `loopmodes.analysis.race.race_exact`), then,
independently of the engine: real points of every component by exact
slices (`loopmodes.algebra.realpoints`), meetings of the modes (`loopmodes.algebra.
meetings`), and the assembly of modes, transitions, isolated configurations and
components without real points (`loopmodes.analysis.assembly`). Every stage runs under
the one `Deadline`; what did not finish is said in ``outline`` and ``engine_notes``.

A loop that cannot close anywhere is bad input: `InputError` naming the file and the
field ``joints`` (exactly so when msolve finds no complex or no real solution of a rigid
loop; by the search made when every component is positive-dimensional without a real
point found and a numerical search of the configuration space finds none either).
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace

import numpy as np

from loopmodes.algebra.decompose import minimal_primes
from loopmodes.algebra.fields import MAX_FIELD_DEGREE, field_values
from loopmodes.algebra.meetings import meeting
from loopmodes.algebra.msolve import MsolveError, independent_set, ring_system
from loopmodes.algebra.polynomials import (
    LoopIdeal,
    NotAlgebraicError,
    loop_ideal,
    variable_point,
)
from loopmodes.algebra.realpoints import (
    SLICING,
    WORKERS,
    RealSampling,
    closed_configurations,
    sample_real_points,
)
from loopmodes.algebra.singular import SingularError
from loopmodes.algebra.unmerge import unmerged_generators
from loopmodes.analysis.assembly import (
    build_modes,
    isolated_configurations,
    meeting_notes,
    merge_transitions,
    unproved_claims,
    without_real_points,
)
from loopmodes.analysis.cranks import joint_limits, reach_every_circuit, with_limit_positions
from loopmodes.analysis.engine_names import auto_order, engine_choices
from loopmodes.analysis.engines import (
    NUMERICAL_FAILURES,
    Components,
    Engine,
    EngineDeclined,
    LoopCannotClose,
    default_engines,
    numerical_failure,
)
from loopmodes.analysis.local import RADIUS
from loopmodes.analysis.numerical_route import (
    NUMERIC_STARTS,
    closure_search,
    numeric_real_points,
    numerical_closure_search,
    numerical_route,
)
from loopmodes.analysis.race import race_exact
from loopmodes.analysis.result import ModeAnalysis
from loopmodes.analysis.rigid_points import rigid_points
from loopmodes.analysis.singularities import singular_configurations
from loopmodes.analysis.surfaces import allowance, with_surfaces
from loopmodes.errors import AnalysisError, InputError, NotAssemblable
from loopmodes.kinematics.jacobian import first_order_dof
from loopmodes.limits import DEFAULT_TIMEOUT, Deadline, TimeLimitExceeded, processor_seconds
from loopmodes.model.coaxial import coaxial_pair, merge_coaxial
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import CLOSURE_TOLERANCE, MEMBERSHIP

_SHARES = {"msolve": 0.25, "elimination": 0.75, "singular": 0.9,
           "witness": 0.2, "modular": 0.6}  # fmt: skip
"""Share of the time left that each engine gets when run alone (no fixed caps: a step's
time comes from the command's budget, so the route does not depend on the load). The
elimination route's steps that can take long are limited by Singular's processor time
(`loopmodes.algebra.noether.EXACT_PROCESSOR_SECONDS`, 45 s), so that whether it answers
does not depend on the load; its wall-clock share must then not be below that allowance
at the default ``--timeout 60`` (45 s), else a busy machine, not the allowance, decides
(at 0.5 the line-symmetric Bricard's 28 s fell back to the witness slice under a load of
about 1 on 2 cores)."""


def exact_loop_ideal(mechanism: Mechanism) -> tuple[LoopIdeal | None, list[str]]:
    """The loop ideal, over the mechanism's number field when it is small enough, else
    with the values that make it too large (or are not algebraic) replaced by nearby
    exact ones (`loopmodes.algebra.fields.field_values`); the notes say what was replaced.

    Returns
    -------
    ideal : LoopIdeal or None
        None if no exact form could be made.
    notes : list of str
    """
    attempts = (
        {"max_degree": MAX_FIELD_DEGREE},  # exact where the field stays small
        {"rationalize": True},  # the route of last resort: exact work over Q
    )
    error = None
    for options in attempts:
        try:
            values = field_values(mechanism, **options)
            return loop_ideal(mechanism, values=values.values), list(values.notes)
        except NotAlgebraicError as exc:
            error = exc
    return None, [f"no exact loop ideal: {error}"]


def find_modes_general(
    mechanism: Mechanism,
    *,
    engine: str = "auto",
    deadline: Deadline | None = None,
    engines: dict[str, Engine] | None = None,
    seed: int = 0,
    progress=None,
) -> ModeAnalysis:
    """Every motion mode, transition and isolated configuration of a single loop.

    Parameters
    ----------
    mechanism : Mechanism
        3 to 7 revolute or prismatic joints, spherical or rigid closure.
    engine : str
        One of `loopmodes.analysis.engine_names.engine_choices`: ``auto`` tries
        `loopmodes.analysis.engine_names.auto_order`; a named engine is used alone.
    deadline : Deadline, optional
        Time budget of the whole analysis (default `DEFAULT_TIMEOUT` seconds).
    engines : dict of str to Engine, optional
        The registry (default `default_engines()`; pass ``default_engines(extra=...)``
        to plug the families' engines in).
    seed : int
        Seed of the random slices.
    progress : callable, optional
        Called with a short message before each stage.

    Returns
    -------
    ModeAnalysis
        ``engine`` names the route that answered, ``certified`` says whether it is exact;
        when no engine answered, no modes and ``outline`` says what is known.

    Raises
    ------
    InputError
        If the loop cannot close anywhere (field ``joints``).
    ValueError
        If ``engine`` is unknown.
    """
    choices = engine_choices()
    if engine not in choices:
        raise ValueError(f"engine must be one of {', '.join(choices)}, got {engine!r}")
    say = progress or (lambda message: None)
    deadline = deadline or Deadline.after(DEFAULT_TIMEOUT)
    registry = engines if engines is not None else default_engines()
    start = time.perf_counter()
    cpu_start = processor_seconds()
    timings: dict[str, float] = {}
    ideal, notes = exact_loop_ideal(mechanism)
    approximated = bool(notes)  # each note is a value replaced by a nearby exact one
    failed: set[str] = set()  # routes tried whose answer failed (and engines that declined)
    while True:
        route, found = _next_route(mechanism, ideal, engine, registry, deadline, say, notes,
                                   timings, seed, failed)  # fmt: skip
        if found is None:
            return _unanswered(mechanism, ideal, notes, deadline, timings, start, seed)
        if isinstance(found, ModeAnalysis):  # an engine that assembles its own modes
            answer = replace(found, engine_notes=(*notes, *found.engine_notes))
            return on_approximations(answer) if approximated else answer
        try:
            answer = _assemble(mechanism, ideal, found, list(notes), timings, deadline, say,
                               seed, start, asked=engine, cpu_start=cpu_start)  # fmt: skip
        except NUMERICAL_FAILURES as exc:  # decompose has put the engine in ``failed``
            notes.append(numerical_failure(f"the {route} route", exc))
            failed.add(route)
            continue
        return on_approximations(answer) if approximated else answer


def on_approximations(answer: ModeAnalysis) -> ModeAnalysis:
    """An answer whose exact work ran on nearby exact values of some of the given ones:
    proved for those, so not certified for the mechanism given (a change point, a folded
    or kinematotropic member can be lost by a change of 1e-16)."""
    return replace(answer, route="rational approximation", certified=False)


def _next_route(mechanism: Mechanism, ideal, engine: str, registry, deadline: Deadline, say,
                notes: list, timings: dict, seed: int, failed: set):  # fmt: skip
    """The first route not in ``failed`` that answers: coaxial joints merged (``auto``),
    the engines in order, the numerical route.

    Returns
    -------
    route : str
        ``"coaxial"``, the engine's name or ``"numerical"``.
    found : Components or ModeAnalysis or None
        None when no route answers.
    """
    if "numerical" in failed:  # the last route
        return "numerical", None
    if engine == "auto" and "coaxial" not in failed:
        try:
            found = merged_components(mechanism, ideal, registry, deadline, say, notes, timings)
        except NUMERICAL_FAILURES as exc:
            notes.append(numerical_failure("the merged loop's route", exc))
            failed.add("coaxial")
            found = None
        if found is not None:
            return "coaxial", found
    found = decompose(mechanism, ideal, engine, registry, deadline, say, notes, timings,
                      skip=failed)  # fmt: skip
    if found is not None:
        return found.engine, found
    say("numerical route")
    t = time.perf_counter()
    try:
        found = numerical_route(mechanism, ideal, deadline, seed)
    except NUMERICAL_FAILURES as exc:
        notes.append(numerical_failure("the numerical route", exc))
        found = None
    timings["numerical"] = time.perf_counter() - t
    return "numerical", found


def _assemble(mechanism: Mechanism, ideal, found: Components, notes: list, timings: dict,
              deadline: Deadline, say, seed: int, start: float,
              asked: str = "auto", cpu_start: float = 0.0) -> ModeAnalysis:  # fmt: skip
    """The modes, transitions and isolated configurations of a route's components: real
    points, rigid points of the numerical search, meetings, traced modes."""
    notes += list(found.notes)
    components = found.components
    reals: dict[int, RealSampling] = dict(found.real)
    say("real points of every component")
    t = time.perf_counter()
    exact = [c for c in components if c.exact and c.index not in reals]
    limits_solved: dict = {}  # (component, joint) -> its limit positions
    for k, c in enumerate(exact):
        share = deadline.share(min(0.5, 1.0 / (len(exact) - k + 1)))
        try:
            reals[c.index] = sample_real_points(
                c.generators, c.ring, c.dimension, mechanism, deadline=share,
                seed=seed + c.index, **SLICING.get(c.dimension, SLICING[3]),
            )  # fmt: skip
        except (MsolveError, TimeLimitExceeded) as exc:
            notes.append(f"component {c.index}: real points not searched ({exc})")
            continue
        if (
            c.dimension == 1
            and mechanism.closure.type == "rigid"
            and len(reals[c.index].inputs) == 1
        ):
            reals[c.index], solved = reach_every_circuit(
                mechanism, ideal.values if ideal is not None else None, c, reals[c.index], share
            )
            limits_solved.update(solved)
    numeric, hits, smallest = closure_search(mechanism, NUMERIC_STARTS, seed)
    notes += numeric_real_points(mechanism, components, reals, numeric)
    components, rigid = rigid_points(mechanism, ideal, found, components, reals, numeric,
                                      hits, notes)  # fmt: skip
    moving = [c for c in components if c.dimension >= 1 and reals.get(c.index) is not None
              and reals[c.index].count and not reals[c.index].isolated]  # fmt: skip
    if not found.certified and found.engine != "numerical" and len(numeric) and not moving:
        # e.g. a modular outline none of whose components could be lifted: no real points
        # were searched on them, yet configurations close the loop
        fallback = numerical_route(mechanism, ideal, deadline, seed)
        if fallback is not None:
            notes.append(
                f"the {found.engine} route gave no component with real points to move on, "
                "but configurations found numerically move: the numerical route answers"
            )
            found, components, reals = fallback, fallback.components, dict(fallback.real)
            notes += list(found.notes)
            components, rigid = rigid_points(mechanism, ideal, found, components, reals,
                                              numeric, hits, notes)  # fmt: skip
    timings["real_points"] = time.perf_counter() - t
    if not any(r.count for r in reals.values()):
        _refuse(mechanism, components, reals, smallest)
    say("meetings of the modes")
    t = time.perf_counter()
    # numerical components are all written by the loop equations: no meeting to compute
    real_components = [c for c in components if c.dimension >= 1 and c.exact
                       and c.route != "numerical"
                       and reals.get(c.index) is not None and reals[c.index].count]  # fmt: skip
    pairs = [(first, second) for k, first in enumerate(real_components)
             for second in real_components[k + 1 :]]  # fmt: skip
    share = deadline.share(0.3)

    def meet(pair):
        first, second = pair
        return meeting(first.generators, second.generators, first.ring, mechanism,
                       pair=(first.index, second.index), deadline=share)  # fmt: skip

    with ThreadPoolExecutor(max_workers=WORKERS) as pool:
        meetings = list(pool.map(meet, pairs))
    timings["meetings"] = time.perf_counter() - t
    notes += meeting_notes(meetings)
    meeting_points = [m.real.points for m in meetings if m.real is not None and m.real.count]
    at = np.concatenate(meeting_points) if meeting_points else np.zeros((0, mechanism.n_joints))
    say("modes: runs, equations, ranges, local mobility at the samples")
    t = time.perf_counter()
    modes, mode_of, more = build_modes(mechanism, components, reals, at, deadline)
    notes += more
    proved = {c.index for c in components if c.certified}
    transitions = merge_transitions(mechanism, meetings, mode_of, proved)
    isolated = isolated_configurations(mechanism, components, reals, rigid)
    timings["modes_local"] = time.perf_counter() - t
    say("singular configurations inside the modes")
    t = time.perf_counter()
    singular, singular_known, more = singular_configurations(
        mechanism, components, mode_of, transitions, deadline.share(0.5)
    )
    notes += more
    limits, more = joint_limits(mechanism, ideal.values if ideal is not None else None,
                                components, mode_of, singular, transitions,
                                {m.id: tuple(m.locked) for m in modes},
                                deadline.share(0.5), limits_solved)  # fmt: skip
    notes += more
    modes = with_limit_positions(mechanism, modes, limits)
    timings["singular"] = time.perf_counter() - t
    t = time.perf_counter()
    values = ideal.values if ideal is not None else None
    modes, surface_limits, more = with_surfaces(
        mechanism,
        values,
        components,
        reals,
        modes,
        mode_of,
        deadline.share(0.5),
        allowance(processor_seconds() - cpu_start),
    )
    limits = tuple(sorted((*limits, *surface_limits), key=lambda j: j.mode))
    notes += more
    timings["surfaces"] = time.perf_counter() - t
    timings["circuits"] = sum(c.circuits.seconds for c in components if c.circuits is not None)
    certified = (
        found.certified
        and all(t.certified for t in transitions)
        and all(c.certified for c in isolated if c.dimension == 0)
        and all(m.dimension is not None for m in meetings)
    )
    timings["total"] = time.perf_counter() - start
    outline = route_outline(found, components, asked=asked)
    return ModeAnalysis(
        mechanism=mechanism.name,
        engine=found.engine,
        engine_notes=tuple(notes),
        field=found.field,
        modes=modes,
        transitions=transitions,
        complex_components=without_real_points(components, reals),
        tolerance=CLOSURE_TOLERANCE,
        length_scale=mechanism.length_scale,
        local_radius=RADIUS,
        timings=timings,
        isolated=isolated,
        variables=mechanism.variable_names,
        certified=certified,
        outline=tuple(outline),
        complex_count=found.complex_count,
        unproved=unproved_claims(components, reals, meetings, isolated) if certified else (),
        singular=singular,
        singular_known=singular_known,
        joint_limits=limits,
    )


def merged_components(mechanism: Mechanism, ideal, registry, deadline: Deadline, say,
                      notes: list, timings: dict) -> Components | None:  # fmt: skip
    """The components of a loop with two coaxial neighbouring joints, from those of the
    loop with the two merged (`loopmodes.model.coaxial`; each component times the circle
    of the second joint, `loopmodes.algebra.unmerge`).

    Returns
    -------
    Components or None
        None when the loop has no coaxial pair, or the merged loop cannot be used (its
        exact ideal is over another field, or no engine decomposes it into primes); the
        caller then decomposes the loop itself.

    Raises
    ------
    InputError
        If the merged loop, hence the loop, cannot close anywhere.
    """
    k = coaxial_pair(mechanism)
    if k is None or ideal is None:
        return None
    merge = merge_coaxial(mechanism, k)
    merged_ideal, _ = exact_loop_ideal(merge.merged)
    if merged_ideal is None or merged_ideal.ring.minpoly != ideal.ring.minpoly:
        notes.append(f"{merge.describe()}: not used (the merged loop's field differs)")
        return None
    inner: list[str] = []
    try:
        found = merged_components(merge.merged, merged_ideal, registry, deadline, say, inner,
                                  timings)  # fmt: skip
        if found is None:
            found = decompose(merge.merged, merged_ideal, "auto", registry, deadline.share(0.7),
                              say, inner, timings)  # fmt: skip
    except InputError as exc:
        raise InputError(f"{exc.message} ({merge.describe()})", source=mechanism.source,
                         field="joints") from None  # fmt: skip
    if found is None or isinstance(found, ModeAnalysis):
        notes.append(f"{merge.describe()}: the merged loop was not decomposed; the loop is")
        return None
    parts = list(found.components)
    split = ""
    if len(parts) == 1 and parts[0].dimension == 0 and (parts[0].degree or 0) > 1:
        # msolve lists the merged loop's assemblies as one point set; split it into primes
        try:
            primes = minimal_primes(merged_ideal, timeout=max(1.0, deadline.share(0.3).remaining()))
        except SingularError as exc:
            notes.append(f"{merge.describe()}: its assemblies not split into primes ({exc})")
            return None
        parts = [replace(parts[0], index=j, generators=p.generators, degree=p.degree,
                         certificate=f"{parts[0].certificate}; split into minimal primes by "
                         "Singular's minAssGTZ")
                 for j, p in enumerate(primes, start=1)]  # fmt: skip
        split = f"; its {len(parts)} prime point set(s) by Singular's minAssGTZ"
    try:
        images = unmerged_generators([c.generators for c in parts], merged_ideal.ring,
                                     ideal.ring, merge.joint, merge.sign,
                                     timeout=max(1.0, deadline.share(0.3).remaining()))  # fmt: skip
    except (SingularError, ValueError) as exc:
        notes.append(f"{merge.describe()}: not used ({exc})")
        return None
    how = merge.describe()
    components = tuple(
        replace(c, index=j, dimension=c.dimension + 1, generators=g, ring=ideal.ring,
                degree=None, notes=(*c.notes, how),
                certificate=f"{c.certificate}; {how}")
        for j, (c, g) in enumerate(zip(parts, images, strict=True), start=1)
    )  # fmt: skip
    summary = (
        f"{how}: the merged loop answered by the {found.engine} route{split}; "
        f"{len(components)} component(s) of dimensions {[c.dimension for c in components]}"
    )
    reals = _unmerged_real_points(mechanism, merge, parts, found)
    return Components(found.engine, components, (*inner, *found.notes, summary),
                      found.certified, found.field, reals)  # fmt: skip


_TURNS = 8
"""Angles of the second of two merged joints at which the merged loop's real points are
turned back into the loop's."""


def _unmerged_real_points(mechanism: Mechanism, merge, parts, found) -> dict:
    """Real points of the loop's components from those the merged loop's engine found:
    each turned about the common axis (`_TURNS` angles), verified by forward kinematics.
    Where the merged loop's point set was split into primes, each point goes to the prime
    whose generators vanish there."""
    known = [found.real[i].points for i in sorted(found.real) if found.real[i].count]
    if not known:
        return {}
    points = np.concatenate(known)
    turns = -np.pi + 2 * np.pi * (np.arange(_TURNS) + 0.5) / _TURNS
    x = variable_point(merge.merged.kinds, points)
    residual = np.array([np.max([q.normalized(x) for q in c.numeric], axis=0) for c in parts])
    owner = np.argmin(residual, axis=0)
    out = {}
    for j in range(len(parts)):
        mine = points[(owner == j) & (residual[j] < MEMBERSHIP)]
        if not len(mine):
            continue
        theta, res = closed_configurations(mechanism, merge.unmerged(mine, turns),
                                           np.zeros(mechanism.n_joints, dtype=bool))  # fmt: skip
        if not len(theta):
            continue
        out[j + 1] = RealSampling(
            points=theta, residuals=res, inputs=(), slices=0, complete=False,
            search=(f"{len(mine)} real point(s) of the merged loop, each turned about the "
                    f"common axis (theta{merge.joint + 1} at {_TURNS} angles), verified"),
        )  # fmt: skip
    return out


def decompose(mechanism: Mechanism, ideal, engine: str, registry, deadline: Deadline, say,
              notes: list, timings: dict, skip: set | None = None):  # fmt: skip
    """The components by the engines of ``registry`` in order (``engine="auto"``:
    `auto_order`, with Singular raced against the witness slice and the modular outline),
    the first that answers; None if none does. Appends to ``notes`` and ``timings``. The
    engines named in ``skip`` (a set) are not run, and every engine run is added to it (so
    that a second call, after the answer failed, goes on with the next engine); an engine
    that fails numerically (`NUMERICAL_FAILURES`) is passed over like one that declines.

    Returns
    -------
    Components or ModeAnalysis or None

    Raises
    ------
    InputError
        If an engine proves that the loop cannot close anywhere.
    """
    order = auto_order() if engine == "auto" else (engine,)
    found: Components | None = None
    tried: set[str] = skip if skip is not None else set()
    for name in order:
        candidate = registry.get(name)
        if name in tried:
            continue
        tried.add(name)
        if candidate is None:
            if engine != "auto":
                notes.append(f"engine {name}: not available")
            continue
        reason = candidate.supports(mechanism, ideal)
        if reason is not None:
            notes.append(f"engine {name} not used: {reason}")
            continue
        if name == "singular" and engine == "auto":
            found = _raced(registry, order, mechanism, ideal, deadline, say, notes, timings, tried)
        else:
            fraction = _SHARES.get(name, 0.5)
            share = deadline.share(fraction if name != order[-1] else 0.9)
            found = _run_engine(name, candidate, mechanism, ideal, share, say, notes, timings)
        if found is not None:
            break
    return found


def _cannot_close(mechanism: Mechanism, exc: LoopCannotClose) -> NotAssemblable:
    """The error for a loop that an engine proved cannot close anywhere (a sweep's or a
    family's member: "cannot be assembled")."""
    return NotAssemblable(f"the loop cannot close anywhere: {exc}", source=mechanism.source,
                          field="joints")  # fmt: skip


def _raced(registry, order, mechanism: Mechanism, ideal, deadline: Deadline, say, notes: list,
           timings: dict, tried: set[str]):  # fmt: skip
    """The answer of `race_exact` (None if no raced engine answered); the engines it ran
    are added to ``tried``."""
    try:
        outcome = race_exact(registry, order, mechanism, ideal, deadline, say=say)
    except LoopCannotClose as exc:
        raise _cannot_close(mechanism, exc) from None
    tried.update(outcome.tried)
    notes += list(outcome.notes)
    timings.update(outcome.timings)
    return outcome.found


def _run_engine(name: str, engine, mechanism: Mechanism, ideal, share: Deadline, say,
                notes: list, timings: dict):  # fmt: skip
    """One engine's answer in its share of the time; None (and a note) if it declines,
    runs out of time or fails numerically. Its time goes to ``timings``."""
    say(f"components ({name})")
    t = time.perf_counter()
    try:
        return engine.run(mechanism, ideal, share)
    except LoopCannotClose as exc:
        raise _cannot_close(mechanism, exc) from None
    except EngineDeclined as exc:
        notes.append(str(exc))
    except TimeLimitExceeded as exc:
        notes.append(f"engine {name}: {exc}; falling back")
    except NUMERICAL_FAILURES as exc:
        notes.append(numerical_failure(f"engine {name}", exc))
    finally:
        timings[name] = time.perf_counter() - t
    return None


def route_outline(found: Components, components, asked: str = "auto") -> list[str]:
    """What is known and what is not, for a route that is not certified.

    Parameters
    ----------
    found : Components
        The engine's answer.
    components : sequence of Component
        The components used (with any point set added by the numerical search).
    asked : str, optional
        The engine asked for: ``auto`` (the exact routes ran first), or the outline's
        own engine (the exact routes were not asked for, and the outline says so).

    Returns
    -------
    list of str
        Empty for a certified route.
    """
    if found.certified:
        return []
    why = (
        f"no exact route was run (engine {asked} was asked for)"
        if asked == found.engine
        else "the exact decomposition did not finish in time"
    )
    if found.engine == "modular":
        lifted = sum(c.exact for c in found.components)
        total = len(found.components)
        return [
            f"modular route (not certified): {why}",
            "known: the number of components, their dimensions and degrees (Singular modulo a "
            "large prime; they hold unless the prime is unlucky); "
            f"{lifted} of {total} component(s) lifted to Q and checked exactly (each contains "
            "the loop ideal and has its dimension), their real points, modes, transitions "
            "and samples verified by forward kinematics",
            "not known: whether each lift is prime and whether the list is complete"
            + (
                f"; {total - lifted} component(s) known modulo p only, without real points"
                if lifted < total
                else ""
            ),
        ]
    if found.engine == "witness":
        top = found.components[0]
        extra = len(components) - len(found.components)
        return [
            f"witness route (not certified): {why}",
            f"known: the configuration set has dimension {top.dimension} and a single "
            f"top-dimensional component of degree {top.degree} (witness slices, "
            "probabilistic): the mode, written by the loop equations; its real points, "
            "branches and samples verified by forward kinematics",
            "not known: the mode's own prime ideal (equations beyond the loop equations), "
            "and components of lower dimension except the rigid configurations a "
            "numerical search found"
            + (f" ({extra} point set(s), listed as isolated configurations)" if extra else ""),
        ]
    if found.engine == "numerical":
        top = found.components[0]
        return [
            "numerical route (not certified): no exact or probabilistic engine finished in time",
            f"known: the configuration set has dimension {top.dimension} (modulo a prime); "
            f"the loop moves with {top.dimension} DOF at configurations found numerically; "
            "the mode shown is all of them, traced and verified by forward kinematics",
            "not known: how many modes there are, their equations and degrees, where they "
            "meet, and components of lower dimension",
        ]
    return [f"{found.engine} route (not certified): exact routes did not finish"]


def _refuse(mechanism: Mechanism, components, reals, smallest: float) -> None:
    """Raise `InputError`: no component has a real point (exactly so for zero-dimensional
    components) and the numerical search reached none either."""
    if any(not c.exact for c in components) or any(c.index not in reals for c in components):
        return
    certified = all(reals[c.index].complete for c in components)
    how = (
        "certified by msolve: no real solution"
        if certified
        else f"no real point on any of the {len(components)} complex component(s) (exact "
        f"slices), and {NUMERIC_STARTS} random starts projected onto the loop reach a "
        f"residual of {smallest:.3g} at best"
    )
    raise NotAssemblable(
        f"the loop cannot close anywhere ({how}); check the link lengths and offsets",
        source=mechanism.source,
        field="joints",
    )


def _unanswered(mechanism, ideal, notes, deadline, timings, start, seed) -> ModeAnalysis:
    """What is known when no engine answered: the dimension (modular), real samples of the
    whole configuration set, and that its decomposition is unknown."""
    outline = ["no engine finished: the decomposition into modes is unknown"]
    if ideal is not None:
        try:
            independent = independent_set(
                ring_system(ideal.generators, ideal.ring),
                timeout=max(1.0, deadline.share(0.25).remaining()),
            )
            if independent is not None:
                outline.append(
                    f"the configuration set has dimension {len(independent)} (msolve leading "
                    "ideal modulo 65521: modular, not certified)"
                )
                try:
                    sampled = sample_real_points(ideal.generators, ideal.ring, len(independent),
                                                 mechanism, deadline=deadline.share(0.25),
                                                 seed=seed)  # fmt: skip
                    outline.append(f"real configurations of the whole set: {sampled.search}")
                except (MsolveError, TimeLimitExceeded, ValueError) as exc:
                    outline.append(f"real configurations not sampled ({exc})")
        except (MsolveError, TimeLimitExceeded) as exc:
            outline.append(f"exact dimension unknown ({exc})")
    try:
        closed, smallest = numerical_closure_search(mechanism, seed=seed)
    except NUMERICAL_FAILURES as exc:
        closed, smallest = np.zeros((0, mechanism.n_joints)), float("nan")
        outline.append(f"numerical search failed ({type(exc).__name__}: {exc})")
    if len(closed):
        dofs = sorted({int(d) for d in first_order_dof(mechanism, closed)})
        outline.append(
            f"numerically: {len(closed)} distinct configuration(s) close the loop "
            f"({NUMERIC_STARTS} random starts projected onto it), first-order DOF {dofs} "
            "there (an upper bound of the local DOF)"
        )
    else:
        outline.append(
            f"numerically: no configuration closes the loop ({NUMERIC_STARTS} random starts; "
            f"smallest residual {smallest:.3g})"
        )
    timings["total"] = time.perf_counter() - start
    return ModeAnalysis(
        mechanism=mechanism.name,
        engine="none",
        engine_notes=tuple(notes),
        field=ideal.ring.field_text() if ideal is not None else "",
        modes=(),
        transitions=(),
        complex_components=(),
        tolerance=CLOSURE_TOLERANCE,
        length_scale=mechanism.length_scale,
        timings=timings,
        variables=mechanism.variable_names,
        certified=False,
        outline=tuple(outline),
    )


def raise_if_unanswered(analysis: ModeAnalysis) -> None:
    """Raise `AnalysisError` with the outline when no engine answered (for callers that
    need the modes)."""
    if analysis.engine == "none":
        raise AnalysisError(f"{analysis.mechanism}: " + "; ".join(analysis.outline))
