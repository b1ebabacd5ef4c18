"""Every real configuration at given values of chosen input joints, for any loop.

The inputs (any joints, as many as the user fixes) are replaced by exact values next to
the given floats (`exact_inputs`: a rational multiple of pi exactly where its cosine and
sine lie in the mechanism's field, else a rational point of the circle, t = tan(q/2) a
fraction with denominator at most 10^9, within ~1e-12 of the given value; a fraction for
an offset). msolve then isolates every real solution of
the loop ideal with those inputs fixed. Each is Newton-polished onto the loop at the
exact float inputs (`loopmodes.kinematics.projection.project_to_loop` holding the
inputs) and verified by forward kinematics. When the inputs leave infinitely many
configurations (the fibre is positive-dimensional: the mechanism still moves), the
answer says so and gives sample configurations of the fibre, and every real configuration
isolated in the fibre (the real points of its 0-dimensional components: Singular's
minimal primes of the fibre ideal, msolve on each), which a kinematotropic loop has
where another motion mode passes through the inputs.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from fractions import Fraction

import numpy as np
import sympy as sp
from numpy.typing import ArrayLike

from loopmodes.algebra.decompose import minimal_primes
from loopmodes.algebra.msolve import (
    MsolveError,
    independent_set,
    ring_real_solutions,
    ring_system,
)
from loopmodes.algebra.realpoints import circle_point, joint_values, sample_real_points
from loopmodes.algebra.ring import Ideal, Ring
from loopmodes.algebra.singular import SingularFailed, SingularNotFound, SingularTimeout
from loopmodes.analysis.general import exact_loop_ideal
from loopmodes.errors import AnalysisError, InputError
from loopmodes.kinematics.forward import loop_residual
from loopmodes.kinematics.projection import project_to_loop
from loopmodes.limits import DEFAULT_TIMEOUT, SHORTEST_WAIT, Deadline, TimeLimitExceeded
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import CLOSURE_TOLERANCE, DUPLICATE_SOLUTION, RATIONAL_PI

DENOMINATOR = 10**9
"""Largest denominator of the rational that replaces a given input value."""


@dataclass(frozen=True)
class GeneralSolutions:
    """The real configurations at given input values.

    Attributes
    ----------
    inputs : dict of str to float
        The given values by joint variable name.
    theta : numpy.ndarray, shape (N, n)
        Configurations (radians; length units at prismatic joints); every one closes the
        loop to ``tolerance * length_scale`` with the inputs at the given values.
    residuals : numpy.ndarray, shape (N,)
        Loop residuals, length units.
    fibre_dimension : int
        0 when these are all the configurations; k > 0 when the inputs leave a k-DOF
        family (``theta`` are then samples of it); -1 when no complex configuration
        exists.
    complete : bool
        True when ``theta`` lists every real configuration (fibre_dimension 0).
    isolated : numpy.ndarray, shape (K, n)
        With a positive-dimensional fibre: the real configurations that are isolated in
        it (0-dimensional components of the fibre: the inputs hold them rigid, e.g. on
        another motion mode), all of them when ``isolated_complete``.
    isolated_residuals : numpy.ndarray, shape (K,)
        Their loop residuals, length units.
    isolated_complete : bool
        True when ``isolated`` is known to hold every such configuration (the fibre's
        minimal primes were computed); False when that search did not finish.
    tolerance : float
        Closure tolerance relative to ``length_scale``.
    length_scale : float
    notes : tuple of str
    """

    inputs: dict
    theta: np.ndarray
    residuals: np.ndarray
    fibre_dimension: int
    complete: bool
    tolerance: float
    length_scale: float
    notes: tuple[str, ...]
    isolated: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    isolated_residuals: np.ndarray = field(default_factory=lambda: np.zeros(0))
    isolated_complete: bool = True

    def __len__(self) -> int:
        return len(self.theta)

    def to_json(self) -> dict:
        """Plain dict (radians)."""
        return {
            "inputs": dict(self.inputs),
            "configurations": [[float(x) for x in row] for row in self.theta],
            "residuals": [float(r) for r in self.residuals],
            "fibre_dimension": self.fibre_dimension,
            "complete": self.complete,
            "isolated_in_fibre": [[float(x) for x in row] for row in self.isolated],
            "isolated_residuals": [float(r) for r in self.isolated_residuals],
            "isolated_complete": self.isolated_complete,
            "tolerance": self.tolerance,
            "length_scale": self.length_scale,
            "notes": list(self.notes),
        }


@dataclass(frozen=True)
class GeneralBatch:
    """The real configurations at each of N input points (`solve_inputs`).

    Attributes
    ----------
    inputs : dict of str to numpy.ndarray
        The given values by joint variable name, each of shape (N,).
    results : tuple of GeneralSolutions
        One per input point, in order.
    tolerance : float
        Closure tolerance relative to ``length_scale``.
    length_scale : float
    n_joints : int
    """

    inputs: dict[str, np.ndarray]
    results: tuple[GeneralSolutions, ...]
    tolerance: float
    length_scale: float
    n_joints: int

    def __len__(self) -> int:
        return len(self.results)

    def __getitem__(self, n: int) -> GeneralSolutions:
        return self.results[n]

    @property
    def count(self) -> np.ndarray:
        """Number of configurations listed at each input point, shape (N,)."""
        return np.array([len(r) for r in self.results], dtype=np.int64)

    def configurations(self, n: int) -> np.ndarray:
        """The configurations listed at input point ``n``, shape (count[n], n_joints)."""
        return self.results[n].theta

    def all_configurations(self) -> np.ndarray:
        """Every configuration listed, input point after input point.

        Returns
        -------
        numpy.ndarray, shape (sum(count), n_joints)
        """
        return np.concatenate([np.zeros((0, self.n_joints)), *(r.theta for r in self.results)])

    def to_json(self) -> list[dict]:
        """One plain dict per input point (radians)."""
        return [r.to_json() for r in self.results]


def solve_inputs(
    mechanism: Mechanism,
    inputs: Mapping[str, ArrayLike],
    *,
    deadline: Deadline | None = None,
    samples: int = 8,
) -> GeneralBatch:
    """`solve_general` at each of N input points, under one deadline.

    Parameters
    ----------
    mechanism : Mechanism
    inputs : mapping of str to array_like
        Joint variable name -> value or values (radians or length units); the values are
        broadcast together to N input points.
    deadline : Deadline, optional
        For all the points together (default `loopmodes.limits.DEFAULT_TIMEOUT` s).
    samples : int
        Sample configurations wanted where a fibre is positive-dimensional.

    Returns
    -------
    GeneralBatch

    Raises
    ------
    InputError
        For no input, an unknown joint name, a non-finite value or values of shapes that
        do not broadcast to one axis.
    AnalysisError
        If the loop equations are not exact.
    """
    if not inputs:
        raise InputError(
            "no input joint given; expected joint values by name, e.g. {'theta1': 0.5}",
            source="inputs",
        )
    names = list(inputs)
    try:
        broadcast = np.broadcast_arrays(*(np.asarray(inputs[k], dtype=float) for k in names))
    except (TypeError, ValueError) as exc:
        raise InputError(
            f"expected numbers, or arrays of one common length, for {', '.join(names)} ({exc})",
            source="inputs",
        ) from None
    values = [np.atleast_1d(v) for v in broadcast]
    if values[0].ndim != 1:
        raise InputError(
            f"expected a number or a 1-D array per joint, got shape {values[0].shape}",
            source="inputs",
        )
    columns = dict(zip(names, values, strict=True))
    check_inputs(mechanism, {k: float(v[0]) if len(v) else 0.0 for k, v in columns.items()})
    for name, column in columns.items():
        if not np.all(np.isfinite(column)):
            raise InputError("expected finite numbers", source="inputs", field=name)
    deadline = deadline or Deadline.after(DEFAULT_TIMEOUT)
    points = range(len(values[0]))
    results = tuple(
        solve_general(mechanism, {k: float(v[n]) for k, v in columns.items()},
                      deadline=deadline, samples=samples)
        for n in points
    )  # fmt: skip
    return GeneralBatch(
        inputs=columns,
        results=results,
        tolerance=CLOSURE_TOLERANCE,
        length_scale=mechanism.length_scale,
        n_joints=mechanism.n_joints,
    )


def check_inputs(mechanism: Mechanism, inputs: Mapping[str, float]) -> dict[str, float]:
    """The inputs as floats by joint variable name.

    Raises
    ------
    InputError
        If a name is not a joint variable or a value is not a finite number.
    """
    names = mechanism.variable_names
    out = {}
    for name, value in inputs.items():
        if name not in names:
            raise InputError(
                f"unknown joint variable {name!r}; this mechanism's are {', '.join(names)}",
                source="inputs",
                field=name,
            )
        try:
            number = float(value)
        except (TypeError, ValueError):
            number = math.nan
        if not math.isfinite(number):
            raise InputError(
                f"expected a finite number, got {value!r}", source="inputs", field=name
            )
        out[name] = number
    return out


def exact_inputs(
    mechanism: Mechanism, inputs: Mapping[str, float], ring: Ring
) -> tuple[list[str], float]:
    """Equations that hold the inputs at exact values next to the given ones.

    An angle that is a rational multiple of pi (denominator <= 48, to 1e-12) whose cosine
    and sine lie in the ring's field is held at exactly that angle (e.g. pi/4 over
    Q(sqrt 2): ``2*c1-w``); any other angle at the rational point of the circle with
    t = tan(q/2) a fraction of denominator <= `DENOMINATOR`; an offset at a fraction.

    Returns
    -------
    equations : list of str
        In Singular syntax over the ring (its parameter w allowed).
    error : float
        Largest difference between an exact input and the given value.

    Raises
    ------
    InputError
        If a name is not a joint variable or a value is not finite.
    """
    names = mechanism.variable_names
    equations: list[str] = []
    worst = 0.0
    for name, value in check_inputs(mechanism, inputs).items():
        joint = names.index(name) + 1
        if not name.startswith("theta"):
            exact = Fraction(value).limit_denominator(DENOMINATOR)
            equations.append(_linear_text(f"d{joint}", exact))
            worst = max(worst, abs(float(exact) - value))
            continue
        angle = math.remainder(value, 2 * math.pi)
        special = _special_angle(angle, ring)
        if special is not None:
            equations += [f"c{joint}-({special[0]})", f"s{joint}-({special[1]})"]
            continue
        c, s = circle_point(math.tan(angle / 2), DENOMINATOR)
        equations += [_linear_text(f"c{joint}", c), _linear_text(f"s{joint}", s)]
        worst = max(worst, abs(math.remainder(math.atan2(float(s), float(c)) - angle, 2 * math.pi)))
    return equations, worst


def _special_angle(angle: float, ring: Ring) -> tuple[str, str] | None:
    """Exact cosine and sine of a rational multiple of pi, as texts over the ring's field."""
    ratio = Fraction(angle / math.pi).limit_denominator(48)
    if abs(float(ratio) * math.pi - angle) > RATIONAL_PI:
        return None
    exact = sp.Rational(ratio.numerator, ratio.denominator) * sp.pi
    out = []
    for value in (sp.cos(exact), sp.sin(exact)):
        if value.is_Rational:
            out.append(f"{value.p}/{value.q}")
            continue
        if ring.is_rational or ring.parameter_expr is None:
            return None
        try:
            coefficients = sp.to_number_field(value, ring.parameter_expr).coeffs()
        except (sp.polys.polyerrors.IsomorphismFailed, NotImplementedError, ValueError):
            return None
        degree = len(coefficients) - 1
        terms = [f"({sp.Rational(c).p}/{sp.Rational(c).q})*{ring.parameter}^{degree - k}"
                 for k, c in enumerate(coefficients) if c != 0]  # fmt: skip
        out.append("+".join(terms) or "0")
    return out[0], out[1]


def _linear_text(variable: str, value: Fraction) -> str:
    sign = "-" if value >= 0 else "+"
    return f"{value.denominator}*{variable}{sign}{abs(value.numerator)}"


def solve_general(
    mechanism: Mechanism,
    inputs: Mapping[str, float],
    *,
    deadline: Deadline | None = None,
    samples: int = 8,
) -> GeneralSolutions:
    """Every real configuration with the given joints at the given values.

    Parameters
    ----------
    mechanism : Mechanism
    inputs : mapping of str to float
        Joint variable name (``"theta1"``, ``"d3"``) -> value (radians or length units).
    deadline : Deadline, optional
    samples : int
        Sample configurations wanted when the fibre is positive-dimensional.

    Returns
    -------
    GeneralSolutions

    Raises
    ------
    InputError
        For an unknown joint name or a non-finite value.
    AnalysisError
        If the loop equations are not exact.
    """
    deadline = deadline or Deadline.after(DEFAULT_TIMEOUT)
    given = check_inputs(mechanism, inputs)
    ideal, notes = exact_loop_ideal(mechanism)
    if ideal is None:
        raise AnalysisError(f"{mechanism.source}: {'; '.join(notes)}")
    fixings, error = exact_inputs(mechanism, given, ideal.ring)
    generators = (*ideal.generators, *fixings)
    names = mechanism.variable_names
    held = np.array([name in given for name in names])
    target = np.array([given.get(name, 0.0) for name in names])
    seconds = _seconds(deadline)
    solutions = ring_real_solutions(generators, ideal.ring, timeout=seconds)
    notes = list(notes)
    if solutions.status == "inconsistent":
        notes.append("no configuration at these inputs, not even a complex one")
        return _answer(mechanism, given, np.zeros((0, len(names))), -1, True, notes)
    if solutions.status in ("real points", "no real points"):
        theta = joint_values(mechanism.kinds, ideal.ring.variables, solutions.points)
        polished = _polish(mechanism, theta, held, target)
        notes.append(
            f"msolve: {len(polished)} real configuration(s), certified; exact inputs within "
            f"{error:.1e} of the given values, then Newton-polished at the given values"
        )
        return _answer(mechanism, given, polished, 0, True, notes)
    system = ring_system(generators, ideal.ring)
    independent = independent_set(system, timeout=_seconds(deadline))
    dimension = len(independent) if independent is not None else -1
    sampled = sample_real_points(generators, ideal.ring, dimension, mechanism, deadline=deadline,
                                 points=samples, slices=2 * samples)  # fmt: skip
    polished = _polish(mechanism, sampled.points, held, target)
    notes.append(
        f"the inputs leave a {dimension}-DOF family of configurations (positive-dimensional "
        f"fibre); {len(polished)} sample(s): {sampled.search}"
    )
    isolated, found_all, note = _isolated_in_fibre(generators, ideal.ring, mechanism, deadline)
    notes.append(note)
    answer = _answer(mechanism, given, polished, dimension, False, notes)
    isolated = _polish(mechanism, isolated, held, target)
    residuals = loop_residual(mechanism, isolated) if len(isolated) else np.zeros(0)
    return replace(answer, isolated=isolated, isolated_residuals=residuals,
                   isolated_complete=found_all)  # fmt: skip


def _isolated_in_fibre(generators, ring: Ring, mechanism: Mechanism, deadline: Deadline):
    """Real configurations isolated in a positive-dimensional fibre: the real points of
    its 0-dimensional components (Singular's minimal primes of the fibre ideal, then
    msolve's certified real roots of each).

    Returns
    -------
    points : numpy.ndarray, shape (K, n)
    complete : bool
        False if the search did not finish (then ``points`` may miss some).
    note : str
    """
    empty = np.zeros((0, mechanism.n_joints))
    try:
        primes = minimal_primes(Ideal(ring, tuple(generators)),
                                timeout=_seconds(deadline.share(0.5)))  # fmt: skip
    except (SingularNotFound, SingularTimeout, SingularFailed) as exc:
        return empty, False, f"configurations isolated in the fibre not searched ({exc})"
    points = []
    for prime in (p for p in primes if p.dimension == 0):
        try:
            solved = ring_real_solutions(prime.generators, ring, timeout=_seconds(deadline))
        except (MsolveError, TimeLimitExceeded) as exc:
            return empty, False, f"configurations isolated in the fibre: {exc}"
        if solved.status == "real points":
            points.append(joint_values(mechanism.kinds, ring.variables, solved.points))
        elif solved.status not in ("no real points", "inconsistent"):
            return empty, False, "configurations isolated in the fibre: msolve did not finish"
    found = np.concatenate(points) if points else empty
    dims = sorted((p.dimension for p in primes), reverse=True)
    return (
        found,
        True,
        (
            f"Singular: the fibre has {len(primes)} component(s) of dimensions {dims} (complex, "
            f"in the c_i, s_i); {len(found)} real configuration(s) isolated in it, certified"
        ),
    )


def _polish(mechanism: Mechanism, theta: np.ndarray, held: np.ndarray, target: np.ndarray):
    if not len(theta):
        return theta
    start = np.where(held, target, theta)
    projected = project_to_loop(mechanism, start, fixed=held)
    kept = projected.theta[projected.closed]
    revolute = mechanism.dh.revolute
    unique: list[np.ndarray] = []
    for row in kept:
        if not any(
            np.linalg.norm(_difference(row, u, revolute)) < DUPLICATE_SOLUTION for u in unique
        ):
            unique.append(row)
    return np.array(unique).reshape(len(unique), mechanism.n_joints)


def _difference(a: np.ndarray, b: np.ndarray, revolute: np.ndarray) -> np.ndarray:
    d = a - b
    d[revolute] = np.angle(np.exp(1j * d[revolute]))
    return d


def _answer(mechanism, given, theta, dimension, complete, notes) -> GeneralSolutions:
    residuals = loop_residual(mechanism, theta) if len(theta) else np.zeros(0)
    return GeneralSolutions(
        inputs=given,
        theta=theta,
        residuals=residuals,
        fibre_dimension=dimension,
        complete=complete,
        tolerance=CLOSURE_TOLERANCE,
        length_scale=mechanism.length_scale,
        notes=tuple(notes),
    )


def _seconds(deadline: Deadline) -> float:
    left = deadline.remaining()
    return 600.0 if math.isinf(left) else max(left, SHORTEST_WAIT)
