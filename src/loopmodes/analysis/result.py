"""The result of a mode analysis, for any loop and any engine.

A *mode* is an irreducible component of the configuration set that has real points:
its DOF (the component's dimension), readable equations, locked and free joints, the
real range of every joint, and sample configurations that close the loop, each with its
local mobility (`loopmodes.analysis.local`). *Transitions* are the configurations where
two or more modes meet; components without real points are listed apart.

Joint values are tuples of n floats (radians; length units at prismatic joints), joints
are named by their variables (``"theta1"``, ``"d2"``, `Mechanism.variable_names`). The
route of a family may add ``details`` (the RRRRS's structured route: its base polynomial
and QME case) and name modes by the kinds of its projection (``surface``/``fibre``/
``point``/``curve``); the general core (`loopmodes.analysis.general`) adds none and names
modes by dimension (`general_kind`). Rigid assemblies of a
mechanism (0-DOF components with real points) are `IsolatedConfiguration` entries.

`ModeAnalysis.to_json` / `ModeAnalysis.from_json` write and read it; keys added for
general loops have defaults, so JSON written before them still reads.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from loopmodes.analysis.local import RADIUS
from loopmodes.kinematics.tracing import TracedBranch

TOLERANCE_MEANING = "loop residual (norm of the closure residual) <= tolerance * length_scale"


def general_kind(dof: int) -> str:
    """Kind of a general mode by its DOF: ``"isolated"`` (0), ``"curve"`` (1),
    ``"surface"`` (2), ``"<k>-fold"`` (k >= 3)."""
    return {0: "isolated", 1: "curve", 2: "surface"}.get(dof, f"{dof}-fold")


@dataclass(frozen=True)
class Sample:
    """A configuration on a mode, with its checks.

    Attributes
    ----------
    theta : tuple of n float
        Joint variables (radians; length units at prismatic joints).
    residual : float
        Loop residual by forward kinematics, length units.
    first_order_dof : int
        n - rank of the loop Jacobian there.
    local_dof : int
        Local DOF by the higher-order test (`loopmodes.analysis.local`).
    classification : str
    """

    theta: tuple[float, ...]
    residual: float
    first_order_dof: int
    local_dof: int
    classification: str


@dataclass(frozen=True)
class ModeCircuit:
    """One real circuit of a 1-DOF or 2-DOF mode (a connected piece of its real points).

    Attributes
    ----------
    index : int
        1-based, within the mode.
    configuration : tuple of float
        A configuration on the circuit (radians; lengths for prismatic joints), from the
        exact count's sample point; empty if it did not close the loop.
    residual : float
        Its loop residual (length units).
    isolated : bool
        True for an isolated real point of the mode (an acnode: the linkage is assembled
        there but cannot move).
    ranges : mapping of str to tuple of (float, float)
        Joint ranges over the traced points of this circuit (radians); empty where no
        traced point lies on it.
    """

    index: int
    configuration: tuple[float, ...]
    residual: float
    isolated: bool
    ranges: Mapping[str, tuple[tuple[float, float], ...]]

    def __post_init__(self) -> None:
        object.__setattr__(self, "ranges", MappingProxyType(dict(self.ranges)))


@dataclass(frozen=True)
class Mode:
    """A motion mode: an irreducible component with real points.

    Attributes
    ----------
    id : int
        1-based.
    dof : int
    kind : str
        RRRRS route: ``"torus"``, ``"surface"``, ``"sweep"``, ``"fibre"``, ``"point"`` or
        ``"curve"`` (how it projects on (theta1, theta2), see
        `loopmodes.families.rrrrs.pieces`); general core: `general_kind` of the DOF.
    equations : tuple of str
        Readable equations in the joint variables (radians); where no joint relation
        says it, the component's polynomial in c_i = cos(theta_i), s_i = sin(theta_i).
    locked : mapping of str to float
        Joints that stay fixed along the mode, and their values (radians).
    locked_exact : mapping of str to str
        The same values as exact text (``"pi/4"``).
    free : tuple of str
        Joints that move.
    ranges : mapping of str to tuple of (float, float)
        Real range of every joint as arcs [lo, hi] (radians, lo in (-pi, pi], hi >= lo);
        ``[(-pi, pi)]`` for the whole circle.
    samples : tuple of Sample
    singular : bool
        First-order DOF exceeds the DOF along the mode (e.g. a non-reduced component).
    first_order_dof : int
        First-order DOF at the samples (the largest).
    component : int
        Index of the component (over the coefficient field) in ``complex`` numbering of
        the decomposition.
    definition : tuple of str
        The component's exact definition (its generators).
    notes : tuple of str
    route : str
        Engine that found the component (``"structured"``, ``"singular"``, ``"modular"``,
        ``"msolve"``); empty in JSON written before it was recorded.
    certified : bool
        False for a modular (not certified) component.
    degree : int or None
        Degree of the component, when known.
    branches : tuple of TracedBranch
        Continuous traced branches (1-DOF modes of the general core), for figures.
    search : str
        How its real points were found.
    circuits : int or None
        Number of real circuits (connected pieces of the real mode) of a 1-DOF mode: its
        traced branches, those that touch counted as one. A mode irreducible over C can
        have two (a Grashof four-bar's two assembly modes). On the RRRRS route: its
        branches of theta2(theta1), joined where they end on one another or cross. Of a
        2-DOF mode of the general core: the pieces of its real points, from the fibres of
        one joint between its exact critical points (`loopmodes.analysis.surface_circuits`,
        numerical). None if not counted (DOF >= 3, an RRRRS mode that is not a curve piece,
        branches that do not join up, a 2-DOF mode not decided in its allowance).
    certificate : str
        How the component was proved (route and check), or what is not proved.
    circuits_proof : str
        How ``circuits`` was counted exactly (empty: by tracing, not proved).
    circuits_reached : bool
        True when tracing started from a point on every compact real circuit (exact limit
        positions of the slice joint; of a 2-DOF mode, its critical points and one exact
        fibre), so that no circuit is missed; the joins of the traced pieces into circuits
        are still numerical.
    circuit_list : tuple of ModeCircuit
        Each real circuit (and isolated real point) with a configuration on it and its
        joint ranges, where the circuits are counted exactly, and of a 2-DOF mode whose
        circuits are counted (from the fibres of one joint: numerical; no ranges).
    """

    id: int
    dof: int
    kind: str
    equations: tuple[str, ...]
    locked: Mapping[str, float]
    locked_exact: Mapping[str, str]
    free: tuple[str, ...]
    ranges: Mapping[str, tuple[tuple[float, float], ...]]
    samples: tuple[Sample, ...]
    singular: bool
    first_order_dof: int
    component: int
    definition: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()
    route: str = ""
    certified: bool = True
    degree: int | None = None
    branches: tuple[TracedBranch, ...] = ()
    search: str = ""
    circuits: int | None = None
    certificate: str = ""
    circuits_proof: str = ""
    circuits_reached: bool = False
    circuit_list: tuple[ModeCircuit, ...] = ()

    def __post_init__(self) -> None:
        for name in ("locked", "locked_exact", "ranges"):
            object.__setattr__(self, name, MappingProxyType(dict(getattr(self, name))))

    def __repr__(self) -> str:
        flag = ", singular" if self.singular else ""
        return f"Mode({self.id}: {self.dof} DOF{flag}: {'; '.join(self.equations)})"


@dataclass(frozen=True)
class Transition:
    """A configuration where two or more modes meet.

    Attributes
    ----------
    id : int
    modes : tuple of int
        Mode ids.
    theta : tuple of n float
        Joint variables (radians; length units at prismatic joints).
    residual : float
        Loop residual by forward kinematics, length units.
    dimension : int
        0 for a transition configuration; k >= 1 when the modes meet in a k-dimensional
        set of configurations, of which ``theta`` is one sample (``samples`` more).
    samples : tuple of tuple of float
        Further real configurations of that set (dimension >= 1).
    certified : bool
        True when the meeting was computed exactly from certified components.
    certificate : str
        How it was found, or what is not proved.
    """

    id: int
    modes: tuple[int, ...]
    theta: tuple[float, ...]
    residual: float
    dimension: int = 0
    samples: tuple[tuple[float, ...], ...] = ()
    certified: bool = True
    certificate: str = ""

    def __repr__(self) -> str:
        deg = ", ".join(f"{math.degrees(t):.4f}" for t in self.theta)
        where = f"a {self.dimension}-dimensional set through" if self.dimension else "at"
        return f"Transition({self.id}: modes {list(self.modes)} {where} [{deg}] deg)"


@dataclass(frozen=True)
class IsolatedConfiguration:
    """A real configuration that cannot move: a 0-DOF component with real points.

    Attributes
    ----------
    id : int
    theta : tuple of n float
    residual : float
        Loop residual, length units.
    first_order_dof : int
    local_dof : int
        0 if the higher-order test confirms it is rigid.
    classification : str
    component : int
        Index of its component.
    dimension : int or None
        Complex dimension of that component: 0 for a rigid assembly (a point of the
        complex configuration set too); k >= 1 for an isolated real point of a
        k-dimensional complex component, which has no real motion through it (e.g. the
        flat four-bar 1, 1, 1, 3): not a k-DOF mode. None if not known.
    note : str
        How it was found and placed, in words.
    certified : bool
        True for a real point of a certified zero-dimensional component listed completely
        (msolve's certified isolation); False for one found by a numerical search.
    certificate : str
        How it was proved, or what is not proved.
    """

    id: int
    theta: tuple[float, ...]
    residual: float
    first_order_dof: int
    local_dof: int
    classification: str
    component: int
    dimension: int | None = None
    note: str = ""
    certified: bool = True
    certificate: str = ""

    def __repr__(self) -> str:
        deg = ", ".join(f"{math.degrees(t):.4f}" for t in self.theta)
        return f"IsolatedConfiguration({self.id}: [{deg}] deg, local DOF {self.local_dof})"


@dataclass(frozen=True)
class SingularConfiguration:
    """A real configuration where a mode is itself singular (inside one mode; a
    transition joins two).

    Attributes
    ----------
    id : int
    mode : int
        Id of the mode.
    theta : tuple of n float
        Joint variables (radians; length units at prismatic joints).
    residual : float
        Loop residual by forward kinematics, length units.
    kind : str
        For a 1-DOF mode: ``"crossing"`` (two or more branches of the mode meet: the
        linkage can switch branch there), ``"cusp"``, ``"acnode"`` (an isolated real
        point of the mode's complex curve, which the real motion does not reach) or
        ``"singular"`` (one branch passes, e.g. two tangent branches the local test does
        not separate); ``"singular"`` for every singular point of a mode of 2 or more DOF.
    branches : int or None
        Real branches through it found by the higher-order local test, or at a
        non-degenerate double point of a curve on two joints by its Hessian (None for a mode
        of 2 or more DOF, or where the test could not examine it).
    first_order_dof : int
        -1 when the local test could not examine it.
    transitions : tuple of int
        Transitions at the same configuration (it is also where other modes meet).
    tangents : tuple of tuple of float
        Unit tangent (joint space, shape (n,)) of each real branch the local test found
        through it (1-DOF modes; empty otherwise).
    certified : bool
        True when it is a point of the mode's singular locus computed exactly and listed
        completely (msolve's certified real roots).
    certificate : str
        How it was found, or what is not proved.
    """

    id: int
    mode: int
    theta: tuple[float, ...]
    residual: float
    kind: str
    branches: int | None
    first_order_dof: int
    transitions: tuple[int, ...] = ()
    tangents: tuple[tuple[float, ...], ...] = ()
    certified: bool = True
    certificate: str = ""

    def to_json(self) -> dict:
        """Plain dict (radians)."""
        return {
            "id": self.id,
            "mode": self.mode,
            "theta": list(self.theta),
            "residual": self.residual,
            "kind": self.kind,
            "branches": self.branches,
            "first_order_dof": self.first_order_dof,
            "transitions": list(self.transitions),
            "tangents": [list(t) for t in self.tangents],
            "certified": self.certified,
            "certificate": self.certificate,
        }

    @classmethod
    def from_json(cls, d: Mapping) -> SingularConfiguration:
        """Read back what `to_json` wrote (KeyError, TypeError, ValueError if malformed)."""
        return cls(int(d["id"]), int(d["mode"]), tuple(float(x) for x in d["theta"]),
                   float(d["residual"]), str(d["kind"]),
                   None if d["branches"] is None else int(d["branches"]),
                   int(d["first_order_dof"]), tuple(int(x) for x in d.get("transitions", ())),
                   tuple(tuple(float(x) for x in t) for t in d.get("tangents", ())),
                   bool(d.get("certified", True)), str(d.get("certificate", "")))  # fmt: skip

    def __repr__(self) -> str:
        deg = ", ".join(f"{math.degrees(t):.4f}" for t in self.theta)
        return f"SingularConfiguration({self.id}: {self.kind} of mode {self.mode} at [{deg}] deg)"


@dataclass(frozen=True)
class JointLimits:
    """How one joint moves along a 1-DOF mode: fully round, or between limit positions
    (on a 2-DOF mode: whether it takes every value, else where its range ends).

    Attributes
    ----------
    mode : int
    joint : str
        Its variable (``"theta3"``).
    crank : bool
        True when it turns fully on every real circuit of the mode (no limit position);
        on a 2-DOF mode, when it takes every value on the mode.
    positions : tuple of tuple of float
        The limit configurations (dead-centre positions of this joint: it stops and turns
        back, or pauses at an inflection; on a 2-DOF mode, the critical points at the
        ends of its range), radians.
    values : tuple of float
        The joint's value at each, radians (length units for a prismatic joint).
    certified : bool
    certificate : str
    """

    mode: int
    joint: str
    crank: bool
    positions: tuple[tuple[float, ...], ...] = ()
    values: tuple[float, ...] = ()
    certified: bool = True
    certificate: str = ""

    def to_json(self) -> dict:
        """Plain dict (radians)."""
        return {
            "mode": self.mode,
            "joint": self.joint,
            "crank": self.crank,
            "positions": [list(p) for p in self.positions],
            "values": list(self.values),
            "certified": self.certified,
            "certificate": self.certificate,
        }

    @classmethod
    def from_json(cls, d: Mapping) -> JointLimits:
        """Read back what `to_json` wrote (KeyError, TypeError, ValueError if malformed)."""
        return cls(int(d["mode"]), str(d["joint"]), bool(d["crank"]),
                   tuple(tuple(float(x) for x in p) for p in d.get("positions", ())),
                   tuple(float(x) for x in d.get("values", ())),
                   bool(d.get("certified", True)), str(d.get("certificate", "")))  # fmt: skip


@dataclass(frozen=True)
class ComplexComponent:
    """A component (or piece of one) without real configurations.

    Attributes
    ----------
    component : int
    dimension : int
    kind : str
    equations : tuple of str
    reason : str
    """

    component: int
    dimension: int
    kind: str
    equations: tuple[str, ...]
    reason: str


@dataclass(frozen=True)
class ModeAnalysis:
    """Every motion mode and transition of one mechanism.

    Attributes
    ----------
    mechanism : str
        Its name.
    engine : str
        Route that produced the components: an engine name
        (`loopmodes.analysis.engine_names.engine_choices` without ``"auto"``), or
        ``"numerical"``.
    engine_notes : tuple of str
        What happened (Singular agreement, fall-backs).
    field : str
        Coefficient field of the exact computation.
    modes : tuple of Mode
    transitions : tuple of Transition
    complex_components : tuple of ComplexComponent
    tolerance : float
        Closure tolerance relative to ``length_scale``.
    length_scale : float
    local_radius : float
        Probing radius of the local tests, radians.
    timings : mapping of str to float
        Seconds per stage.
    route : str
        Which values the exact work used: ``"exact"`` (as given) or ``"rational
        approximation"`` (some replaced by nearby rationals, listed in ``engine_notes``;
        every reported configuration is still checked against the given mechanism).
    isolated : tuple of IsolatedConfiguration
        Real configurations of 0-DOF components.
    variables : tuple of str
        Names of the joint variables (``"theta1"``, ``"d2"``); empty means theta1..theta4.
    certified : bool
        True only when every component (its dimension and equations), every isolated
        assembly and every transition is proved (each one's ``certificate`` says how).
    outline : tuple of str
        What is known and what is not, when an exact route did not finish.
    complex_count : int or None
        Number of complex configurations of a rigid (zero-dimensional) loop.
    unproved : tuple of str
        What the answer rests on without proof even when it is certified (e.g. that a
        component listed without real points has none: a search of slices).
    singular : tuple of SingularConfiguration
        Real configurations where a mode is itself singular (crossings of two of its
        branches, cusps, acnodes).
    singular_known : bool
        True when the singular configurations of every mode were computed (exactly or
        sampled); False when some mode's were not (its route gives no equations for
        them, or the time ran out): then ``singular`` may be incomplete.
    joint_limits : tuple of JointLimits
        For the 1-DOF modes whose route gives them: which joints turn fully (cranks) and
        where the others stop (limit positions).
    details : tuple of (str, str)
        What a family's route adds, name and text (the RRRRS's structured route:
        ``base_polynomial``, ``case``); empty for the general core.
    """

    mechanism: str
    engine: str
    engine_notes: tuple[str, ...]
    field: str
    modes: tuple[Mode, ...]
    transitions: tuple[Transition, ...]
    complex_components: tuple[ComplexComponent, ...]
    tolerance: float
    length_scale: float
    local_radius: float = RADIUS
    # dataclasses.field by its full name: this class has an attribute called field
    timings: Mapping[str, float] = dataclasses.field(default_factory=dict)
    route: str = "exact"
    isolated: tuple[IsolatedConfiguration, ...] = ()
    variables: tuple[str, ...] = ()
    certified: bool = True
    outline: tuple[str, ...] = ()
    complex_count: int | None = None
    unproved: tuple[str, ...] = ()
    singular: tuple[SingularConfiguration, ...] = ()
    singular_known: bool = False
    joint_limits: tuple[JointLimits, ...] = ()
    details: tuple[tuple[str, str], ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "timings", MappingProxyType(dict(self.timings)))

    def mode(self, mode_id: int) -> Mode:
        """The mode with the given id."""
        for m in self.modes:
            if m.id == mode_id:
                return m
        raise KeyError(mode_id)

    def _values_text(self, theta) -> str:
        """Joint values: revolute ones in degrees, prismatic ones in length units."""
        names = self.variables or tuple(f"theta{i}" for i in range(1, len(theta) + 1))
        return ", ".join(
            f"{math.degrees(x):.4f}" if name.startswith("theta") else f"{x:.4g}"
            for name, x in zip(names, theta, strict=True)
        )

    def report_markdown(self) -> str:
        """Markdown section of the modes and transitions (read by `loopmodes.views.report`)."""
        if self.engine == "none":
            return "\n".join(
                [
                    "Motion modes NOT KNOWN: no engine answered within the time limit (each "
                    "declined, ran out of time or failed numerically).",
                    "",
                    *(f"- {note}" for note in self.outline),
                    "",
                ]
            )
        lines = [*self._modes_markdown(), ""]
        lines += self._transitions_markdown()
        lines += self._singular_markdown()
        lines += self._isolated_markdown()
        if self.complex_components:
            lines += ["", f"{len(self.complex_components)} component(s) without real points."]
        if self.outline:
            lines += ["", *self.outline]
        return "\n".join(lines)

    def _modes_markdown(self) -> list[str]:
        """How many modes and which route found them, then the modes table."""
        exactness = "exact" if self.certified else "not certified"
        lines = [
            f"{len(self.modes)} motion modes (components with real points; {self.engine} "
            f"route, {exactness} over {self.field}"
            + ("" if self.route == "exact" else ", on nearby exact values of some values given")
            + ").",
            "",
            "| mode | DOF | singular | equations | free joints |",
            "|---|---|---|---|---|",
        ]
        for m in self.modes:
            equations = "; ".join(m.equations).replace("|", "\\|")
            lines.append(
                f"| {m.id} | {m.dof} | {'yes' if m.singular else 'no'} | {equations} | "
                f"{', '.join(m.free)} |"
            )
        return lines

    def _transitions_markdown(self) -> list[str]:
        """The transitions table, or that no two modes meet."""
        if not self.transitions:
            return ["No transitions: no two modes meet."]
        lines = ["| transition | modes | joint values (deg; lengths for d) |", "|---|---|---|"]
        for t in self.transitions:
            deg = self._values_text(t.theta)
            lines.append(f"| {t.id} | {', '.join(map(str, t.modes))} | {deg} |")
        return lines

    def _singular_markdown(self) -> list[str]:
        """The singular configurations inside the modes, after a blank line (nothing when
        they are not known)."""
        if not self.singular:
            if self.singular_known:
                return ["", "No singular configurations inside the modes: every mode is smooth."]
            return []
        lines = ["", "| singular configuration | mode | kind | branches | joint values "
                 "(deg) |", "|---|---|---|---|---|"]  # fmt: skip
        for c in self.singular:
            branches = "-" if c.branches is None else str(c.branches)
            lines.append(f"| {c.id} | {c.mode} | {c.kind} | {branches} | "
                         f"{self._values_text(c.theta)} |")  # fmt: skip
        return lines

    def _isolated_markdown(self) -> list[str]:
        """The isolated configurations as a list, after a blank line."""
        if not self.isolated:
            return []
        lines = ["", f"{len(self.isolated)} isolated configuration(s) (rigid assemblies):"]
        for iso in self.isolated:
            deg = self._values_text(iso.theta)
            on = (
                f"; an isolated real point of a {iso.dimension}-dimensional complex component"
                if iso.dimension
                else ""
            )
            lines.append(f"- {iso.id}: {deg} deg (local DOF {iso.local_dof}{on})")
        return lines

    def __repr__(self) -> str:
        dofs = ", ".join(str(m.dof) for m in self.modes)
        singular = [m.id for m in self.modes if m.singular]
        flag = f", singular: {singular}" if singular else ""
        isolated = f", {len(self.isolated)} isolated configurations" if self.isolated else ""
        certified = "" if self.certified else ", not certified"
        return (
            f"ModeAnalysis({self.mechanism}: {len(self.modes)} modes (DOF {dofs}{flag}), "
            f"{len(self.transitions)} transitions{isolated}, {len(self.complex_components)} "
            f"complex components; engine {self.engine}{certified}, field {self.field})"
        )

    def _repr_html_(self) -> str:
        """HTML for Jupyter: the modes table (`loopmodes.views.notebook`)."""
        from loopmodes.views.notebook import mode_analysis_html

        return mode_analysis_html(self)

    # ----- JSON ---------------------------------------------------------------------
    def to_json(self) -> dict:
        """Plain dict (radians) with the contract keys ``engine``, ``modes``,
        ``transitions``, ``complex_components``."""
        return {
            "mechanism": self.mechanism,
            "engine": self.engine,
            "engine_notes": list(self.engine_notes),
            "route": self.route,
            "field": self.field,
            "details": dict(self.details),
            "tolerance": self.tolerance,
            "length_scale": self.length_scale,
            "tolerance_meaning": TOLERANCE_MEANING,
            "local_radius": self.local_radius,
            "modes": [_mode_json(m) for m in self.modes],
            "transitions": [
                {
                    "id": t.id,
                    "modes": list(t.modes),
                    "theta": list(t.theta),
                    "residual": t.residual,
                    "dimension": t.dimension,
                    "samples": [list(x) for x in t.samples],
                    "certified": t.certified,
                    "certificate": t.certificate,
                }
                for t in self.transitions
            ],
            "complex_components": [
                {
                    "component": c.component,
                    "dimension": c.dimension,
                    "kind": c.kind,
                    "equations": list(c.equations),
                    "reason": c.reason,
                }
                for c in self.complex_components
            ],
            "timings": dict(self.timings),
            "isolated_configurations": [
                {
                    "id": c.id,
                    "theta": list(c.theta),
                    "residual": c.residual,
                    "first_order_dof": c.first_order_dof,
                    "local_dof": c.local_dof,
                    "classification": c.classification,
                    "component": c.component,
                    "dimension": c.dimension,
                    "note": c.note,
                    "certified": c.certified,
                    "certificate": c.certificate,
                }
                for c in self.isolated
            ],
            "variables": list(self.variables),
            "certified": self.certified,
            "outline": list(self.outline),
            "complex_count": self.complex_count,
            "unproved": list(self.unproved),
            "singular_configurations": [c.to_json() for c in self.singular],
            "singular_configurations_known": self.singular_known,
            "joint_limits": [j.to_json() for j in self.joint_limits],
        }

    @classmethod
    def from_json(cls, data: Mapping) -> ModeAnalysis:
        """Read back what `to_json` wrote.

        Raises
        ------
        ValueError
            If a key is missing or has the wrong type (the message names it).
        """
        try:
            modes = tuple(_mode_from_json(m) for m in data["modes"])
            transitions = tuple(
                Transition(int(t["id"]), tuple(int(x) for x in t["modes"]),
                           tuple(float(x) for x in t["theta"]), float(t["residual"]),
                           int(t.get("dimension", 0)),
                           tuple(tuple(float(x) for x in p) for p in t.get("samples", ())),
                           bool(t.get("certified", True)), str(t.get("certificate", "")))
                for t in data["transitions"]
            )  # fmt: skip
            complex_components = tuple(
                ComplexComponent(int(c["component"]), int(c["dimension"]), str(c["kind"]),
                                 tuple(c["equations"]), str(c["reason"]))
                for c in data["complex_components"]
            )  # fmt: skip
            return cls(
                mechanism=str(data["mechanism"]),
                engine=str(data["engine"]),
                engine_notes=tuple(data.get("engine_notes", ())),
                field=str(data["field"]),
                modes=modes,
                transitions=transitions,
                complex_components=complex_components,
                tolerance=float(data["tolerance"]),
                length_scale=float(data["length_scale"]),
                local_radius=float(data.get("local_radius", RADIUS)),
                timings=dict(data.get("timings", {})),
                route=str(data.get("route", "exact")),
                isolated=tuple(
                    IsolatedConfiguration(
                        int(c["id"]),
                        tuple(float(x) for x in c["theta"]),
                        float(c["residual"]),
                        int(c["first_order_dof"]),
                        int(c["local_dof"]),
                        str(c["classification"]),
                        int(c["component"]),
                        None if c.get("dimension") is None else int(c["dimension"]),
                        str(c.get("note", "")),
                        bool(c.get("certified", True)),
                        str(c.get("certificate", "")),
                    )
                    for c in data.get("isolated_configurations", ())
                ),
                variables=tuple(data.get("variables", ())),
                certified=bool(data.get("certified", True)),
                outline=tuple(data.get("outline", ())),
                complex_count=data.get("complex_count"),
                unproved=tuple(data.get("unproved", ())),
                singular=tuple(
                    SingularConfiguration.from_json(c)
                    for c in data.get("singular_configurations", ())
                ),
                singular_known=bool(data.get("singular_configurations_known", False)),
                joint_limits=tuple(JointLimits.from_json(j) for j in data.get("joint_limits", ())),
                details=tuple((str(k), str(v)) for k, v in data.get("details", {}).items()),
            )
        except KeyError as exc:
            raise ValueError(f"mode analysis JSON: missing key {exc}") from None
        except (TypeError, ValueError) as exc:
            raise ValueError(f"mode analysis JSON: {exc}") from None


def _mode_json(m: Mode) -> dict:
    return {
        "id": m.id,
        "dof": m.dof,
        "kind": m.kind,
        "equations": list(m.equations),
        "locked": dict(m.locked),
        "locked_exact": dict(m.locked_exact),
        "free": list(m.free),
        "ranges": {k: [list(a) for a in v] for k, v in m.ranges.items()},
        "samples": [list(s.theta) for s in m.samples],
        "sample_checks": [
            {
                "residual": s.residual,
                "first_order_dof": s.first_order_dof,
                "local_dof": s.local_dof,
                "classification": s.classification,
            }
            for s in m.samples
        ],
        "singular": m.singular,
        "first_order_dof": m.first_order_dof,
        "component": m.component,
        "definition": list(m.definition),
        "notes": list(m.notes),
        "route": m.route,
        "certified": m.certified,
        "degree": m.degree,
        "branches": [_branch_json(b) for b in m.branches],
        "search": m.search,
        "circuits": m.circuits,
        "certificate": m.certificate,
        "circuits_proof": m.circuits_proof,
        "circuits_reached": m.circuits_reached,
        "circuit_list": [
            {
                "index": c.index,
                "configuration": list(c.configuration),
                "residual": None if c.residual != c.residual else c.residual,
                "isolated": c.isolated,
                "ranges": {k: [list(a) for a in v] for k, v in c.ranges.items()},
            }
            for c in m.circuit_list
        ],
    }


def _branch_json(b: TracedBranch) -> dict:
    return {
        "points": [[float(x) for x in row] for row in b.points],
        "closed": b.closed,
        "input": b.input,
        "max_step": b.max_step,
        "ends": list(b.ends),
    }


def _branch_from_json(d: Mapping) -> TracedBranch:
    points = np.array(d["points"], dtype=float)
    points.setflags(write=False)
    return TracedBranch(
        points=points,
        closed=bool(d["closed"]),
        input=int(d["input"]),
        max_step=float(d["max_step"]),
        ends=(str(d["ends"][0]), str(d["ends"][1])),
    )


def _mode_from_json(d: Mapping) -> Mode:
    checks = d.get("sample_checks") or [{}] * len(d["samples"])
    samples = tuple(
        Sample(
            theta=tuple(float(x) for x in theta),
            residual=float(c.get("residual", float("nan"))),
            first_order_dof=int(c.get("first_order_dof", -1)),
            local_dof=int(c.get("local_dof", -1)),
            classification=str(c.get("classification", "")),
        )
        for theta, c in zip(d["samples"], checks, strict=True)
    )
    return Mode(
        id=int(d["id"]),
        dof=int(d["dof"]),
        kind=str(d["kind"]),
        equations=tuple(d["equations"]),
        locked={k: float(v) for k, v in d["locked"].items()},
        locked_exact={k: str(v) for k, v in d.get("locked_exact", {}).items()},
        free=tuple(d["free"]),
        ranges={k: tuple((float(a[0]), float(a[1])) for a in v) for k, v in d["ranges"].items()},
        samples=samples,
        singular=bool(d["singular"]),
        first_order_dof=int(d.get("first_order_dof", -1)),
        component=int(d.get("component", -1)),
        definition=tuple(d.get("definition", ())),
        notes=tuple(d.get("notes", ())),
        route=str(d.get("route", "")),
        certified=bool(d.get("certified", True)),
        degree=None if d.get("degree") is None else int(d["degree"]),
        branches=tuple(_branch_from_json(b) for b in d.get("branches", ())),
        search=str(d.get("search", "")),
        circuits=None if d.get("circuits") is None else int(d["circuits"]),
        certificate=str(d.get("certificate", "")),
        circuits_proof=str(d.get("circuits_proof", "")),
        circuits_reached=bool(d.get("circuits_reached", False)),
        circuit_list=tuple(
            ModeCircuit(
                index=int(c["index"]),
                configuration=tuple(float(x) for x in c["configuration"]),
                residual=float("nan") if c["residual"] is None else float(c["residual"]),
                isolated=bool(c["isolated"]),
                ranges={
                    k: tuple((float(a[0]), float(a[1])) for a in v) for k, v in c["ranges"].items()
                },
            )
            for c in d.get("circuit_list", ())
        ),
    )


EQUATION_LIMIT = 240
"""Characters of one equation shown in text and reports; JSON always has it whole."""


def equations_text(equations, limit: int = EQUATION_LIMIT) -> str:
    """Equations joined by "; ", each cut to ``limit`` characters with a pointer to JSON."""
    shown = []
    for eq in equations:
        if len(eq) > limit:
            eq = f"{eq[:limit].rstrip()} ... ({len(eq):,} characters; whole in --json)"
        shown.append(eq)
    return "; ".join(shown)
