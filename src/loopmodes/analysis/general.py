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
from loopmodes.algebra.witness import on_positive_dimensional
from loopmodes.analysis.assembly import (
    RigidPoints,
    build_modes,
    distances,
    isolated_configurations,
    meeting_notes,
    merge_transitions,
    unproved_claims,
    without_real_points,
)
from loopmodes.analysis.components import Component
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
from loopmodes.analysis.local import RADIUS, local_mobilities
from loopmodes.analysis.race import race_exact
from loopmodes.analysis.result import ModeAnalysis
from loopmodes.analysis.separation import group_by_orbits
from loopmodes.analysis.singularities import singular_configurations
from loopmodes.errors import AnalysisError, InputError, NotAssemblable
from loopmodes.kinematics.forward import loop_residual
from loopmodes.kinematics.jacobian import first_order_dof
from loopmodes.kinematics.joint_space import wrap_angle as wrap
from loopmodes.kinematics.projection import project_to_loop
from loopmodes.limits import DEFAULT_TIMEOUT, Deadline, TimeLimitExceeded
from loopmodes.model.coaxial import coaxial_pair, merge_coaxial
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import CLOSURE_TOLERANCE, MEMBERSHIP, SAME_CONFIGURATION

_SHARES = {"msolve": 0.25, "elimination": 0.5, "singular": 0.9,
           "witness": 0.2, "modular": 0.6}  # fmt: skip
"""Share of the time left that each engine gets when run alone (no fixed caps: a step's
time comes from the command's budget, so the route does not depend on the load)."""
_NUMERIC_STARTS = 400

_SAME_START = 1e-5
"""Chordal distance at most which two projected random starts found the same configuration."""
_SNAP = 1e-3
"""Radians: an angle this close to a multiple of the step is snapped onto it."""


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
    timings: dict[str, float] = {}
    ideal, notes = exact_loop_ideal(mechanism)
    failed: set[str] = set()  # routes tried whose answer failed (and engines that declined)
    while True:
        route, found = _next_route(mechanism, ideal, engine, registry, deadline, say, notes,
                                   timings, seed, failed)  # fmt: skip
        if found is None:
            return _unanswered(mechanism, ideal, notes, deadline, timings, start, seed)
        if isinstance(found, ModeAnalysis):  # an engine that assembles its own modes
            return replace(found, engine_notes=(*notes, *found.engine_notes))
        try:
            return _assemble(mechanism, ideal, found, list(notes), timings, deadline, say,
                             seed, start)  # fmt: skip
        except NUMERICAL_FAILURES as exc:  # decompose has put the engine in ``failed``
            notes.append(numerical_failure(f"the {route} route", exc))
            failed.add(route)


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
              deadline: Deadline, say, seed: int, start: float) -> ModeAnalysis:  # fmt: skip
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
    numeric, hits, smallest = _closure_search(mechanism, _NUMERIC_STARTS, seed)
    notes += _numeric_real_points(mechanism, components, reals, numeric)
    components, rigid = _rigid_points(mechanism, ideal, found, components, reals, numeric,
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
            components, rigid = _rigid_points(mechanism, ideal, found, components, reals,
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
    timings["circuits"] = sum(c.circuits.seconds for c in components if c.circuits is not None)
    certified = (
        found.certified
        and all(t.certified for t in transitions)
        and all(c.certified for c in isolated if c.dimension == 0)
        and all(m.dimension is not None for m in meetings)
    )
    timings["total"] = time.perf_counter() - start
    outline = route_outline(found, components)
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


def _cannot_close(mechanism: Mechanism, exc: LoopCannotClose) -> InputError:
    """The error for a loop that an engine proved cannot close anywhere."""
    return InputError(f"the loop cannot close anywhere: {exc}", source=mechanism.source,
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


def numerical_route(
    mechanism: Mechanism, ideal, deadline: Deadline, seed: int = 0
) -> Components | None:
    """The last route, when no engine answered: modes from configurations found
    numerically, grouped by component.

    Taken only when the dimension d >= 1 of the configuration set is known (msolve,
    modulo a prime) and some configuration found by projecting random starts onto the
    loop has first-order DOF d: there the loop moves with d DOF (a point of a
    d-dimensional component where the Jacobian has its smallest rank). The real points of
    a few fibres are grouped by the component they lie on (Galois orbits, linked by
    tracing: `loopmodes.analysis.separation`), one mode per group; modes are then traced
    like any other's and verified by forward kinematics. If no fibre can be solved, every
    configuration found is one set.

    Parameters
    ----------
    mechanism : Mechanism
    ideal : LoopIdeal or None
    deadline : Deadline
    seed : int

    Returns
    -------
    Components or None
        One component per group (route ``"numerical"``, not certified) with its real
        points.
    """
    if ideal is None or deadline.expired():
        return None
    try:
        independent = independent_set(
            ring_system(ideal.generators, ideal.ring),
            timeout=max(1.0, deadline.share(0.25).remaining()),
        )
    except (MsolveError, TimeLimitExceeded):
        return None
    if not independent:
        return None
    dimension = len(independent)
    closed, _ = numerical_closure_search(mechanism, seed=seed)
    if not len(closed):
        return None
    found = len(closed)
    dofs = first_order_dof(mechanism, closed)
    smooth = int((dofs == dimension).sum())
    if not smooth:
        return None
    # a point of a d-dimensional component has first-order DOF >= d: the others lie on
    # components of lower dimension only (e.g. isolated assemblies) and are left out
    closed = closed[dofs >= dimension]
    seen = (
        f"numerical route (not certified): the configuration set has dimension {dimension} "
        f"(msolve modulo a prime); {found} configuration(s) found by projecting "
        f"{_NUMERIC_STARTS} random starts onto the loop, {smooth} of them with first-order "
        f"DOF {dimension} (the loop moves there); those of lower first-order DOF left out"
    )
    moving = closed[dofs[dofs >= dimension] == dimension]
    grouping = group_by_orbits(mechanism, ideal, independent, deadline=deadline.share(0.6),
                               seed=seed, extra=moving)  # fmt: skip
    if grouping is not None and grouping.groups:
        groups = list(grouping.groups)
        how = grouping.describe()
        certificate = (
            "not certified: the real configurations of one group of Galois orbits on fibres "
            "(one component by Hilbert's irreducibility theorem, probabilistic), traced; its "
            "own equations are not known (the loop equations are shown)"
        )
        search = f"real points of fibres ({how})"
    else:
        groups = [closed]
        how = "every configuration found numerically, as one set (no fibre was solved)"
        certificate = (
            "not certified: configurations found numerically where the loop moves with "
            f"{dimension} DOF, traced; how many components they lie on and their equations "
            "are not known"
        )
        search = (f"{len(closed)} configuration(s) of a numerical search "
                  f"({_NUMERIC_STARTS} random starts projected onto the loop)")  # fmt: skip
    components, reals = [], {}
    for k, points in enumerate(groups, start=1):
        components.append(Component(
            index=k, dimension=dimension, generators=ideal.generators, ring=ideal.ring,
            degree=None, route="numerical", certified=False,
            notes=(seen, how, "the mode is written by the loop equations"),
            certificate=certificate))  # fmt: skip
        reals[k] = RealSampling(points=points, residuals=loop_residual(mechanism, points),
                                inputs=(), slices=grouping.fibres if grouping else 0,
                                complete=False, search=search)  # fmt: skip
    return Components("numerical", tuple(components), (seen, how), False,
                      ideal.ring.field_text(), reals)  # fmt: skip


def numerical_closure_search(
    mechanism: Mechanism, *, starts: int = _NUMERIC_STARTS, seed: int = 0
) -> tuple[np.ndarray, float]:
    """Project random configurations onto the loop (minimum-norm Gauss-Newton).

    Returns
    -------
    closed : numpy.ndarray, shape (K, n)
        The distinct configurations reached that close the loop.
    smallest : float
        The smallest loop residual reached, length units.
    """
    closed, _, smallest = _closure_search(mechanism, starts, seed)
    return closed, smallest


def _closure_search(mechanism: Mechanism, starts: int, seed: int):
    """`numerical_closure_search` with the number of starts that reached each point (an
    isolated configuration attracts several; points of a curve are reached once each)."""
    rng = np.random.default_rng(seed)
    n = mechanism.n_joints
    theta = rng.uniform(-np.pi, np.pi, size=(starts, n))
    prismatic = ~mechanism.dh.revolute
    scale = 2 * mechanism.length_scale
    theta[:, prismatic] = rng.normal(scale=scale, size=(starts, int(prismatic.sum())))
    projected = project_to_loop(mechanism, theta, iterations=80)
    closed = np.array(projected.theta[projected.closed])
    closed[:, ~prismatic] = wrap(closed[:, ~prismatic])
    closed = np.array([snap_angles(mechanism, row) for row in closed]).reshape(-1, n)
    distinct: list[np.ndarray] = []
    hits: list[int] = []
    for row in closed:
        if distinct:
            gap = distances(mechanism, np.array(distinct), row[None])[:, 0]
            k = int(np.argmin(gap))
            if gap[k] <= _SAME_START:
                hits[k] += 1
                continue
        distinct.append(row)
        hits.append(1)
    out = np.array(distinct).reshape(len(distinct), n)
    return out, np.array(hits, dtype=int), float(projected.residual.min())


def snap_angles(mechanism: Mechanism, theta: np.ndarray, step: float = np.pi / 12) -> np.ndarray:
    """The configuration with every angle within 1e-3 rad of a multiple of ``step``
    moved onto it, if that closes the loop at least as well (a numerical point at a
    singular configuration is only accurate to about the square root of the residual)."""
    revolute = mechanism.dh.revolute
    candidate = theta.copy()
    nearest = np.round(theta / step) * step
    close = revolute & (np.abs(theta - nearest) < _SNAP)
    candidate[close] = nearest[close]
    if loop_residual(mechanism, candidate) <= loop_residual(mechanism, theta):
        return wrap(candidate) * revolute + candidate * ~revolute
    return theta


def _numeric_real_points(mechanism: Mechanism, components, reals, numeric: np.ndarray) -> list[str]:
    """Give components on which the exact slices found no real point the configurations
    of the numerical search that lie on them: real points off the generic slices (e.g. a
    real isolated point of a complex curve). Returns notes."""
    notes: list[str] = []
    empty = [c for c in components if c.exact and reals.get(c.index) is not None
             and not reals[c.index].count and c.dimension > 0]  # fmt: skip
    if not empty or not len(numeric):
        return notes
    point = variable_point(mechanism.kinds, numeric)
    for c in empty:
        residual = np.max([p.normalized(point) for p in c.numeric], axis=0)
        on = numeric[residual < MEMBERSHIP]
        if not len(on):
            continue
        rigid = all(m.local_dof == 0 for m in local_mobilities(mechanism, on, starts=32))
        before = reals[c.index]
        reals[c.index] = RealSampling(
            points=on,
            residuals=loop_residual(mechanism, on),
            inputs=before.inputs,
            slices=before.slices,
            complete=False,
            search=(
                f"{before.search}; {len(on)} real configuration(s) on it found by a numerical "
                f"search ({_NUMERIC_STARTS} random starts projected onto the loop), off every "
                "generic slice: its real points form a set of lower dimension"
                + (" (isolated: the local test finds each rigid)" if rigid else "")
            ),
            isolated=rigid,
        )
        notes.append(
            f"component {c.index} (dimension {c.dimension}) has real points only off the "
            "generic slices (numerical search)"
        )
    return notes


def route_outline(found: Components, components) -> list[str]:
    """What is known and what is not, for a route that is not certified.

    Parameters
    ----------
    found : Components
        The engine's answer.
    components : sequence of Component
        The components used (with any point set added by the numerical search).

    Returns
    -------
    list of str
        Empty for a certified route.
    """
    if found.certified:
        return []
    if found.engine == "modular":
        lifted = sum(c.exact for c in found.components)
        total = len(found.components)
        return [
            "modular route (not certified): the exact decomposition did not finish in time",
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
            "witness route (not certified): the exact decomposition did not finish in time",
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


def _rigid_points(mechanism: Mechanism, ideal, found, components, reals, numeric, hits,
                  notes) -> tuple[tuple, list[RigidPoints]]:  # fmt: skip
    """Rigid configurations of the numerical search not listed yet: those with first-order
    DOF 0, above the top dimension, or reached by several starts, that the local test
    finds rigid (local DOF 0).

    Each is placed on its component: with exact components, the one whose generators
    vanish there (an isolated real point of a mode's complex component: an acnode); on the
    witness route, where only the top-dimensional component is known, by
    `loopmodes.algebra.witness.on_positive_dimensional`: on a complex component of positive
    dimension, or isolated over C too (a lower-dimensional component, listed as one extra
    point set, not complete).

    Returns
    -------
    components : tuple of Component
        With the extra point set (witness route) if any.
    rigid : list of RigidPoints
        Isolated real points of components of positive dimension.
    """
    if not len(numeric):
        return tuple(components), []
    rigid = _rigid_unlisted(mechanism, components, reals, numeric, hits)
    if not len(rigid):
        return tuple(components), []
    # the witness and numerical routes know only the whole set (the loop equations): a
    # rigid point is placed by complex probes, not by the generators vanishing there
    witness = found.engine in ("witness", "numerical")
    on_curves, alone = _rigid_by_component(mechanism, ideal, components, rigid, witness)
    search = f"numerical search ({_NUMERIC_STARTS} random starts projected onto the loop)"
    top = max(c.dimension for c in components)
    out = []
    for index, thetas in on_curves.items():
        c = next(c for c in components if c.index == index)
        dimension = c.dimension if not witness or top == 1 else None
        how = (
            f"found by a {search}; rigid by the local test; "
            + ("on a complex curve through it (complex probes)" if witness else
               "its component's generators vanish there")
        )  # fmt: skip
        out.append(RigidPoints(index, dimension, np.array(thetas), how))
        notes.append(
            f"{len(thetas)} rigid real configuration(s) on component {index} (complex "
            f"dimension {c.dimension}): isolated real points, no real motion through them"
        )
    if not alone:
        return tuple(components), out
    extra = _off_top_point_set(mechanism, components, alone, search, reals)
    notes.append(extra.notes[0])
    return (*components, extra), out


def _rigid_unlisted(mechanism: Mechanism, components, reals, numeric: np.ndarray,
                    hits: np.ndarray) -> np.ndarray:  # fmt: skip
    """The configurations of the numerical search (N, n) that may be rigid (first-order
    DOF 0, above the top dimension, or reached by ``hits`` >= 2 starts), not among the
    isolated real points already listed, and rigid by the local test (local DOF 0);
    shape (M, n)."""
    top = max(c.dimension for c in components)
    first = first_order_dof(mechanism, numeric)
    candidates = (first == 0) | (hits >= 2) | (first > top)
    listed = [
        reals[c.index].points
        for c in components
        if c.index in reals and (c.dimension == 0 or reals[c.index].isolated)
    ]
    listed = [points for points in listed if len(points)]
    if listed:
        candidates &= (
            distances(mechanism, numeric, np.concatenate(listed)).min(axis=1) > SAME_CONFIGURATION
        )
    if not candidates.any():
        return numeric[candidates]
    checks = local_mobilities(mechanism, numeric[candidates], starts=16)
    return numeric[candidates][[c.local_dof == 0 for c in checks]]


def _rigid_by_component(mechanism: Mechanism, ideal, components, rigid: np.ndarray,
            witness: bool) -> tuple[dict[int, list[np.ndarray]], list[np.ndarray]]:  # fmt: skip
    """The rigid configurations (M, n) by the component of positive dimension they lie on
    (component index -> configurations) and those on none: with ``witness``, by complex
    probes (on the top-dimensional component, else alone); else on the first exact
    component whose generators vanish there (else dropped)."""
    point = variable_point(mechanism.kinds, rigid)
    on_curves: dict[int, list[np.ndarray]] = {}
    alone: list[np.ndarray] = []
    on_curve = on_positive_dimensional(ideal.generators, ideal.ring, point) if witness else None
    for k, (theta, x) in enumerate(zip(rigid, point, strict=True)):
        if witness:
            if on_curve[k]:
                on_curves.setdefault(components[0].index, []).append(theta)
            else:
                alone.append(theta)
            continue
        on = [c for c in components if c.exact and c.dimension > 0
              and max(float(p.normalized(x)) for p in c.numeric) < MEMBERSHIP]  # fmt: skip
        if on:
            on_curves.setdefault(on[0].index, []).append(theta)
    return on_curves, alone


def _off_top_point_set(mechanism: Mechanism, components, alone: list[np.ndarray], search: str,
                       reals: dict) -> Component:  # fmt: skip
    """The extra point set (a 0-dimensional component, not certified) of the rigid
    configurations off the top-dimensional component; its real points are added to
    ``reals``."""
    index = max(c.index for c in components) + 1
    base = components[0]
    extra = Component(
        index=index,
        dimension=0,
        generators=base.generators,
        ring=base.ring,
        degree=None,
        route=base.route,
        certified=False,
        certificate=(
            "not certified: rigid configurations found by a numerical search, off the "
            "top-dimensional component; other lower-dimensional components may exist"
        ),
        notes=(
            f"{len(alone)} rigid configuration(s) (local DOF 0) found by the {search}, off "
            "the top-dimensional component (isolated over C too, by complex probes): "
            "lower-dimensional components, not necessarily all their real points",
        ),
    )
    reals[index] = RealSampling(
        points=np.array(alone),
        residuals=loop_residual(mechanism, np.array(alone)),
        inputs=(),
        slices=0,
        complete=False,
        search=search,
    )
    return extra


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
        f"slices), and {_NUMERIC_STARTS} random starts projected onto the loop reach a "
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
            f"({_NUMERIC_STARTS} random starts projected onto it), first-order DOF {dofs} "
            "there (an upper bound of the local DOF)"
        )
    else:
        outline.append(
            f"numerically: no configuration closes the loop ({_NUMERIC_STARTS} random starts; "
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
