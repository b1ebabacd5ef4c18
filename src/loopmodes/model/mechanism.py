"""The mechanism model: a serial chain of revolute and prismatic joints closed to the base.

A `Mechanism` holds its Denavit-Hartenberg table exactly (SymPy expressions over named
parameters) and gives float views for numerics. Standard D-H convention: the transform
from frame i-1 to frame i is ``Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``; joint i acts
along Z_{i-1}: a revolute joint varies theta_i, a prismatic joint varies d_i. The closure
(`loopmodes.model.closures`) says how the last frame is tied back to the base: at a
spherical joint fixed in the base frame, or rigidly (T_1 ... T_n = I).

The joint variables q_i are theta_i (radians) for revolute and d_i (length units) for
prismatic joints; `Mechanism.variable_names` names them (``"theta1"``, ``"d2"``, ...).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from types import MappingProxyType

import numpy as np
import sympy as sp

from loopmodes.errors import InputError
from loopmodes.model.closures import RigidClosure, SphericalClosure
from loopmodes.model.expressions import check_finite_real, parse_value, substitute
from loopmodes.model.file_format import JOINT_KINDS, MAX_JOINTS, MIN_JOINTS

Closure = SphericalClosure | RigidClosure
_ZERO = sp.Integer(0)


@dataclass(frozen=True)
class Joint:
    """One row of a standard D-H table; the joint variable is not stored.

    Attributes
    ----------
    alpha : sympy.Expr
        Twist from Z_{i-1} to Z_i about X_i, radians, over the parameter symbols.
    a : sympy.Expr
        Length from H_{i-1} to O_i along X_i.
    d : sympy.Expr
        Offset from O_{i-1} to H_{i-1} along Z_{i-1} (revolute joints; 0 and unused for
        prismatic joints, whose variable it is).
    theta : sympy.Expr
        Angle from X_{i-1} to X_i about Z_{i-1} (prismatic joints; 0 and unused for
        revolute joints, whose variable it is).
    kind : {"revolute", "prismatic"}
    """

    alpha: sp.Expr
    a: sp.Expr
    d: sp.Expr
    theta: sp.Expr = _ZERO
    kind: str = "revolute"

    def __post_init__(self) -> None:
        if self.kind not in JOINT_KINDS:
            raise InputError(
                f"expected a joint type in {', '.join(JOINT_KINDS)}, got {self.kind!r}"
            )

    @property
    def revolute(self) -> bool:
        """True for a revolute joint (theta varies)."""
        return self.kind == "revolute"


@dataclass(frozen=True)
class DHTable:
    """Float view of a D-H table (n joints) and of the closure.

    ``cos_alpha``, ``sin_alpha``, ``cos_theta`` and ``sin_theta`` are evaluated exactly
    before rounding, so that a twist of pi/2 gives a cosine of exactly 0.0.

    Attributes
    ----------
    alpha, a, d, cos_alpha, sin_alpha : numpy.ndarray, shape (n,)
        ``d`` is 0 at prismatic joints (their variable).
    theta, cos_theta, sin_theta : numpy.ndarray, shape (n,)
        The fixed angle of prismatic joints (0 at revolute joints, their variable).
    revolute : numpy.ndarray of bool, shape (n,)
    closure : SphericalClosure or RigidClosure
        With float values.
    """

    alpha: np.ndarray
    a: np.ndarray
    d: np.ndarray
    cos_alpha: np.ndarray
    sin_alpha: np.ndarray
    theta: np.ndarray
    cos_theta: np.ndarray
    sin_theta: np.ndarray
    revolute: np.ndarray
    closure: Closure

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.alpha)

    @property
    def center(self) -> np.ndarray:
        """Centre of the spherical closure, shape (3,) (spherical closures only)."""
        if self.closure.type != "spherical":
            raise AttributeError("a rigid closure has no centre")
        return np.asarray(self.closure.center, dtype=float)

    @property
    def all_revolute(self) -> bool:
        """True when every joint is revolute."""
        return bool(self.revolute.all())


@dataclass(frozen=True)
class Mechanism:
    """A single-loop mechanism: revolute joints in D-H form plus a closure.

    Attributes
    ----------
    name : str
        Short identifier (file stem for presets), e.g. ``"rrrrs-perpendicular"``.
    title : str
        Human-readable title.
    reference : str
        Where the architecture comes from.
    joints : tuple of Joint
        D-H rows over the parameter symbols, 3 to 7 of them.
    closure : SphericalClosure or RigidClosure
        How the loop closes (values over the parameter symbols).
    parameters : mapping of str to sympy.Expr
        Current exact value of every named parameter.
    notes : str
        Free text shown in reports (e.g. that a table is a reconstruction).
    reconstruction : bool
        True when the D-H table is not the source's own but reconstructed.
    source : str
        Where the mechanism was read from (file path or ``preset:NAME``), for messages.
    """

    name: str
    title: str
    reference: str
    joints: tuple[Joint, ...]
    closure: Closure
    parameters: Mapping[str, sp.Expr] = field(default_factory=dict)
    notes: str = ""
    reconstruction: bool = False
    source: str = "<python>"

    def __post_init__(self) -> None:
        object.__setattr__(self, "parameters", MappingProxyType(dict(self.parameters)))
        if not MIN_JOINTS <= len(self.joints) <= MAX_JOINTS:
            raise InputError(
                f"expected a loop of {MIN_JOINTS} to {MAX_JOINTS} joints, got {len(self.joints)}",
                source=self.source,
                field="joints",
            )
        for i, joint in enumerate(self.joints, start=1):
            for key in ("alpha", "a", "d", "theta"):
                self._check(getattr(joint, key), f"joints[{i}].{key}")
        if self.closure.type == "spherical":
            for k, written in enumerate(self.closure.center, start=1):
                self._check(written, f"closure.center[{k}]")

    def _check(self, written: sp.Expr, field: str) -> None:
        try:
            check_finite_real(self._substitute(written), str(written))
        except InputError as exc:
            raise InputError(exc.message, source=self.source, field=field) from None

    # ----- exact values -------------------------------------------------------------
    @property
    def symbols(self) -> dict[str, sp.Symbol]:
        """The parameter symbols by name."""
        return {name: sp.Symbol(name, real=True) for name in self.parameters}

    def _substitute(self, expr: sp.Expr) -> sp.Expr:
        return substitute(expr, self.parameters)  # bounded, unlike expr.subs

    def exact_joints(self) -> tuple[Joint, ...]:
        """D-H rows with the parameter values substituted (exact numbers)."""
        return tuple(
            Joint(
                self._substitute(j.alpha),
                self._substitute(j.a),
                self._substitute(j.d),
                self._substitute(j.theta),
                j.kind,
            )
            for j in self.joints
        )

    def exact_closure(self) -> Closure:
        """The closure with parameter values substituted (exact numbers)."""
        if self.closure.type == "spherical":
            return SphericalClosure(center=self.exact_center())
        return self.closure

    def exact_center(self) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
        """Centre of the spherical joint with parameter values substituted.

        Raises
        ------
        AttributeError
            For a rigid closure, which has no centre.
        """
        if self.closure.type != "spherical":
            raise AttributeError("a rigid closure has no centre")
        x, y, z = (self._substitute(c) for c in self.closure.center)
        return (x, y, z)

    # ----- float views --------------------------------------------------------------
    @cached_property
    def dh(self) -> DHTable:
        """Float view of the D-H table and the closure point."""
        rows = self.exact_joints()
        closure = self.exact_closure()
        if closure.type == "spherical":
            closure = SphericalClosure(center=tuple(float(v) for v in _floats(closure.center)))
        revolute = np.array([j.revolute for j in rows])
        revolute.setflags(write=False)
        return DHTable(
            alpha=_floats(j.alpha for j in rows),
            a=_floats(j.a for j in rows),
            d=_floats(j.d if j.revolute else 0 for j in rows),
            cos_alpha=_floats(sp.cos(j.alpha) for j in rows),
            sin_alpha=_floats(sp.sin(j.alpha) for j in rows),
            theta=_floats(0 if j.revolute else j.theta for j in rows),
            cos_theta=_floats(1 if j.revolute else sp.cos(j.theta) for j in rows),
            sin_theta=_floats(0 if j.revolute else sp.sin(j.theta) for j in rows),
            revolute=revolute,
            closure=closure,
        )

    @cached_property
    def length_scale(self) -> float:
        """Largest length in the mechanism (|a_i|, |d_i|, |S|); 1.0 if all are zero."""
        dh = self.dh
        lengths = [np.max(np.abs(dh.a)), np.max(np.abs(dh.d))]
        if dh.closure.type == "spherical":
            lengths.append(float(np.linalg.norm(dh.center)))
        scale = max(lengths)
        return float(scale) if scale > 0 else 1.0

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return len(self.joints)

    @property
    def variable_names(self) -> tuple[str, ...]:
        """Names of the joint variables: ``"theta<i>"`` (revolute) or ``"d<i>"`` (prismatic)."""
        return tuple(
            f"theta{i}" if j.revolute else f"d{i}" for i, j in enumerate(self.joints, start=1)
        )

    @property
    def kinds(self) -> tuple[str, ...]:
        """Joint types in order, e.g. ``("revolute",) * 4``."""
        return tuple(j.kind for j in self.joints)

    @property
    def mobility_count(self) -> int:
        """Kutzbach-Grübler count n - conditions: the DOF of a generic loop of this shape."""
        return self.n_joints - self.closure.conditions

    def with_parameters(self, **values: object) -> Mechanism:
        """Return a copy with some parameters changed.

        Parameters
        ----------
        **values : number or str
            New values, numbers or expression strings over the other parameters.

        Raises
        ------
        InputError
            If a name is not a parameter of this mechanism or a value is not usable.
        """
        updated = dict(self.parameters)
        for name, value in values.items():
            if name not in updated:
                known = ", ".join(sorted(updated)) or "none"
                raise InputError(
                    f"unknown parameter {name!r}; this mechanism's parameters: {known}",
                    source=self.source,
                )
            try:
                updated[name] = parse_value(value, self.parameters)
            except InputError as exc:
                raise exc.located(source=self.source, field=f"parameters.{name}") from None
        return Mechanism(
            name=self.name,
            title=self.title,
            reference=self.reference,
            joints=self.joints,
            closure=self.closure,
            parameters=updated,
            notes=self.notes,
            reconstruction=self.reconstruction,
            source=self.source,
        )


def _floats(values) -> np.ndarray:
    out = np.array([float(sp.N(v, 30)) for v in values], dtype=float)
    out.setflags(write=False)
    return out
