"""Plain-text views of results for the terminal (angles in degrees)."""

from __future__ import annotations

import math
import textwrap

import numpy as np

from loopmodes.analysis.analyze import Analysis
from loopmodes.analysis.local import LocalMobility
from loopmodes.analysis.result import ModeAnalysis, equations_text
from loopmodes.families.rrrrs.solutions import Solutions
from loopmodes.kinematics.joint_space import wrap_configuration
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import SAME_ANGLE, WHOLE_CIRCLE_ARCS
from loopmodes.views.certificate import certificate_text

CASES = {
    "quartic": "quartic in T = tan(theta2/2)",
    "parallel34": "square of a quadratic (sin alpha3 = 0: joints 3 and 4 parallel; two elbows)",
    "a3zero": "square of a quadratic (a3 = 0; two elbows)",
}

_ONE_LENGTH = 1e-12
"""Length units: an interval of a prismatic joint shorter than this is one value."""
_ONE_ANGLE = 1e-6
"""Radians: an arc shorter than this is one value (to the precision shown)."""


def deg(values) -> str:
    """Angles (radians) as a bracketed list in degrees."""
    return "[" + ", ".join(f"{np.degrees(v):9.4f}" for v in np.atleast_1d(values)) + "]"


def mechanism_text(mechanism: Mechanism) -> list[str]:
    """Header lines: title, reference, the D-H table."""
    lines = [f"{mechanism.title}  ({mechanism.name}, {mechanism.source})"]
    if mechanism.reference:
        lines.append(f"reference: {mechanism.reference}")
    if mechanism.reconstruction:
        lines.append("NOTE: this D-H table is a RECONSTRUCTION, not the source's own table.")
    lines.append("   i  type       alpha_i              a_i                  d_i / theta_i")
    for i, row in enumerate(mechanism.exact_joints(), start=1):
        last = f"d = {row.d}" if row.revolute else f"theta = {row.theta} (d{i} varies)"
        lines.append(f"   {i}  {row.kind:<10} {row.alpha!s:<20} {row.a!s:<20} {last}")
    if mechanism.closure.type == "spherical":
        center = ", ".join(str(c) for c in mechanism.exact_center())
        lines.append(f"   S at ({center})")
    else:
        lines.append("   closure: rigid (T_1 ... T_n = I: the last link is the base)")
    return lines


def values_label(mechanism: Mechanism) -> str:
    """What `configuration_text` shows: ``"theta (deg)"``, or with prismatic joints the
    variables in joint order, e.g. ``"d1, theta2, theta3, d4 (theta deg, d length)"``."""
    if all(mechanism.dh.revolute):
        return "theta (deg)"
    return f"{', '.join(mechanism.variable_names)} (theta deg, d length)"


def _values_prefix(mechanism: Mechanism) -> str:
    """``theta =`` before a configuration of revolute joints only, ``q =`` otherwise."""
    return "theta =" if all(mechanism.dh.revolute) else "q ="


def configuration_text(mechanism: Mechanism, q) -> str:
    """Joint values: degrees in (-180, 180] for revolute joints, length units for
    prismatic ones."""
    q = wrap_configuration(mechanism, np.atleast_1d(np.asarray(q, dtype=float)))
    parts = [
        f"{np.round(np.degrees(v), 4) + 0.0:9.4f}" if rev else f"{v:9.4g}"
        for v, rev in zip(q, mechanism.dh.revolute, strict=True)
    ]
    return "[" + ", ".join(parts) + "]"


def solutions_text(mechanism: Mechanism, solutions: Solutions) -> str:
    """One block per input angle: coefficients and configurations in degrees."""
    lines = mechanism_text(mechanism)
    lines.append(
        f"tolerance: residual <= {solutions.tolerance:g} x {solutions.length_scale:g} "
        "(length scale)"
    )
    for n in range(len(solutions)):
        phi = " ".join(f"{c: .6g}" for c in solutions.coefficients[n])
        lines.append("")
        lines.append(f"theta1 = {np.degrees(solutions.theta1[n]):.6g} deg")
        lines.append(f"  phi_0..phi_4 = {phi}")
        if solutions.theta2_free[n]:
            lines.append("  all coefficients vanish: theta2 is free (every theta2 closes the loop)")
            (where,) = np.nonzero(solutions.fibre_rows == n)
            for m in where:
                for k, theta in enumerate(solutions.fibre_configurations(n)):
                    note = "  (theta3 free too)" if solutions.fibre_theta3_free[m, k] else ""
                    lines.append(
                        f"  sample theta = {deg(theta)} deg  "
                        f"residual {solutions.fibre_residual[m, k]:.1e}{note}"
                    )
            continue
        count = int(solutions.count[n])
        if count == 0:
            lines.append("  no real configuration: the loop does not close at this theta1")
        order = np.argsort(solutions.theta[n, :count, 1])
        for k in order:
            note = "  (theta3 free: any value)" if solutions.theta3_free[n, k] else ""
            lines.append(
                f"  theta = {deg(solutions.theta[n, k])} deg  "
                f"residual {solutions.residual[n, k]:.1e}{note}"
            )
    return "\n".join(lines)


def analysis_text(analysis: Analysis, figures: dict | None = None) -> str:
    """Summary of an analysis: the paper's method (RRRRS), the modes, the paths."""
    lines = mechanism_text(analysis.mechanism)
    lines.append(
        f"tolerance: every configuration closes the loop to {analysis.tolerance:g} x "
        f"{analysis.length_scale:g} (length scale)"
    )
    if analysis.method is not None:
        lines += qme_text(analysis)
    lines += modes_text(analysis)
    lines += paths_text(analysis)
    if figures:
        lines.append("")
        lines.append("Files:")
        for name, paths in figures.items():
            shown = "  ".join(str(p) for p in paths[:4])
            more = f"  (+{len(paths) - 4} more)" if len(paths) > 4 else ""
            lines.append(f"  {name:<13} {shown}{more}")
    return "\n".join(lines)


def qme_text(analysis: Analysis) -> list[str]:
    """The paper's method: QME case, vanishing angles, branches and their ends."""
    qme = analysis.method
    curves = qme.coefficients
    lines = ["", f"QME: {CASES[qme.case]}"]
    zero = [f"phi_{i}" for i in range(5) if curves.identically_zero[i]]
    if zero:
        lines.append(f"  identically zero: {', '.join(zero)}")
    maxima = ", ".join(f"{m:.4g}" for m in curves.max_abs)
    lines.append(f"  max |phi_i| over theta1: {maxima}")
    lines.append("")
    vanishing = qme.vanishing
    if vanishing.everywhere:
        lines.append("All coefficients vanish for every theta1: theta2 is always free.")
    elif not vanishing.points:
        lines.append(f"All coefficients vanish together nowhere ({vanishing.method}).")
    else:
        lines.append(f"All coefficients vanish (theta2 free) at ({vanishing.method}):")
        for p in vanishing.points:
            exact = f"{p.exact}  " if p.exact else ""
            order = f", order {p.multiplicity}" if p.multiplicity else ""
            u = f"u = tan(theta1/2) = {p.u_exact}" if p.u_exact else ""
            lines.append(f"  theta1 = {exact}= {np.degrees(p.theta1):.10g} deg  ({u}{order})")
    lines.append("")
    branches = qme.branches
    lines.append(
        f"Branches of theta2(theta1): {len(branches.branches)} "
        f"(grid {branches.grid} nodes; ends refined by bisection)"
    )
    on = analysis.paths.branch_modes or ((),) * len(branches.branches)
    lines.append(
        "   #  theta1 range (deg)      theta2 range (deg)      start        stop         mode"
    )
    for k, (b, modes) in enumerate(zip(branches.branches, on, strict=False), start=1):
        t1 = np.degrees(b.theta[:, 0])
        t2 = np.degrees(b.theta[:, 1])
        start = "closed" if b.closed else b.start.kind
        stop = "closed" if b.closed else b.stop.kind
        mode = ", ".join(map(str, modes)) or "-"
        lines.append(
            f"  {k:2d}  [{t1.min():8.3f}, {t1.max():8.3f}]  [{t2.min():8.3f}, {t2.max():8.3f}]"
            f"  {start:<11}  {stop:<11}  {mode}"
        )
    ends = qme.ends()
    if ends:
        lines.append("")
        lines.append("Branch ends (configuration in degrees, loop residual):")
        for end in ends:
            note = "  (theta3 free there)" if end.theta3_free else ""
            lines.append(
                f"  {end.kind:<10} theta = {deg(end.theta)}  residual {end.residual:.1e}{note}"
            )
    return lines


def paths_text(analysis: Analysis) -> list[str]:
    """Which modes and transitions have paths (animations, viewer), and what could not
    be traced."""
    paths = analysis.paths
    if not paths.all() and not paths.notes:
        return []
    names = analysis.mechanism.variable_names
    lines = ["", "Paths (animations and viewer), every configuration closing the loop:"]
    for p in paths.modes:
        drive = ", ".join(names[k] for k in p.drive) or "-"
        loop = "closed circuit" if p.closed else "between range ends"
        lines.append(f"  {p.name:<22} {len(p):5d} configurations, driven by {drive}, {loop}")
    for p in paths.transitions:
        modes = " -> ".join(f"mode {m}" for m in p.modes)
        lines.append(f"  {p.name:<22} {len(p):5d} configurations, {modes}")
    for p in paths.singular:
        lines.append(
            f"  {p.name:<22} {len(p):5d} configurations, mode {p.modes[0]} switching branch"
        )
    if paths.branches:
        lines.append(f"  {len(paths.branches)} QME branch paths")
    for note in paths.notes:
        lines.append(f"  not shown: {note}")
    return lines


def _arcs(arcs, revolute: bool = True) -> str:
    """Ranges of one joint: arcs in degrees (an arc through 180 deg shown as its two
    parts), or intervals in length units for a prismatic joint."""
    if not revolute:
        return " u ".join(
            f"{lo:.4g}" if abs(hi - lo) < _ONE_LENGTH else f"[{lo:.4g}, {hi:.4g}]"
            for lo, hi in arcs
        )
    if len(arcs) == 1 and arcs[0][1] - arcs[0][0] >= 2 * np.pi - WHOLE_CIRCLE_ARCS:
        return "full circle"
    parts = []
    for lo, hi in arcs:
        if abs(hi - lo) < _ONE_ANGLE:  # one value (to the precision shown)
            parts.append(f"{np.round(np.degrees(lo), 6) + 0.0:.4g}")
        elif hi > np.pi + SAME_ANGLE and lo >= np.pi - SAME_ANGLE:  # starts at 180 deg
            parts.append(f"[-180, {np.degrees(hi) - 360:.4g}]")
        elif hi > np.pi + SAME_ANGLE:  # wraps through 180 deg
            parts.append(f"[{np.degrees(lo):.4g}, 180] u [-180, {np.degrees(hi) - 360:.4g}]")
        else:
            parts.append(f"[{np.degrees(lo):.4g}, {np.degrees(hi):.4g}]")
    return " u ".join(parts)


def modes_text(analysis: Analysis) -> list[str]:
    """The modes, transitions, complex components and paper comparison sections."""
    lines = [""]
    if analysis.modes is None:
        if analysis.modes_error:
            lines.append(f"Motion modes: not computed ({analysis.modes_error})")
        return lines
    m: ModeAnalysis = analysis.modes
    mech = analysis.mechanism
    lines += _modes_heading(m)
    lines += _isolated_text(m, mech)
    if not m.modes:
        return lines + _no_modes_text(m)
    lines += _modes_table_text(m)
    lines += _mode_ranges_text(m)
    lines += _samples_text(m, mech)
    lines += _transitions_text(m, mech)
    lines += singular_text(m, mech)
    lines += _complex_text(m)
    lines += certificate_text(m)
    lines += _paper_text(analysis)
    return lines


def _modes_heading(m: ModeAnalysis) -> list[str]:
    """How many modes, which route found them and how exact it is, with the engines'
    notes and what is known and not known."""
    exactness = "exact" if m.certified else "NOT CERTIFIED (modular, witness or numerical outline)"
    if m.route != "exact":
        exactness = (
            "NOT CERTIFIED for the values given: the exact work used nearby exact values of "
            "some of them (the notes say which)"
        )
    if m.engine == "none":
        lines = [
            "Motion modes: NOT KNOWN (no engine answered within the time limit: each "
            "declined, ran out of time or failed numerically, as the notes say; what is "
            "known is listed below)"
        ]
    else:
        what = f"{len(m.modes)} (components with real points; " if m.modes else "none ("
        lines = [f"Motion modes: {what}{m.engine} route, {exactness} over {m.field})"]
        if m.route != "exact":
            lines = [f"Motion modes: {what}{m.engine} route over {m.field}; {exactness})"]
    for note in m.engine_notes:
        lines += textwrap.wrap(note, 92, initial_indent="  ", subsequent_indent="    ")
    for note in m.outline:
        lines += textwrap.wrap(
            f"known / not known: {note}", 92, initial_indent="  ", subsequent_indent="    "
        )
    return lines


def _isolated_text(m: ModeAnalysis, mech: Mechanism) -> list[str]:
    """The isolated configurations (real configurations that cannot move), what each is
    said once when they are all alike."""
    if not m.isolated:
        return []
    count = f" of {m.complex_count} complex" if m.complex_count is not None else ""
    kinds = {isolated_kind(c) for c in m.isolated}
    each = ""
    if len(kinds) == 1:
        each = f"{', each' if len(m.isolated) > 1 else ':'} {next(iter(kinds))}"
    lines = [""]
    lines += textwrap.wrap(
        f"Isolated configurations ({len(m.isolated)}{count}): real configurations that "
        f"cannot move{each}",
        92,
        subsequent_indent="    ",
    )
    for c in m.isolated:
        kind = "" if each else f"; {isolated_kind(c)}"
        lines.append(
            f"  {c.id:4d}  {_values_prefix(mech)} {configuration_text(mech, c.theta)}  "
            f"residual {c.residual:.1e}  local DOF {c.local_dof}, first-order "
            f"{c.first_order_dof}{kind}"
        )
    return lines


def _no_modes_text(m: ModeAnalysis) -> list[str]:
    """Why there is no motion mode (none moves, none was found, or none is known), and
    the certificate when an engine answered."""
    lines = [""]
    if m.engine == "none":
        lines.append(
            "Modes not known: no engine decomposed the configuration set in time "
            "(a larger --timeout may let one finish)."
        )
    elif m.certified:
        lines.append("No motion mode: no component with real points moves.")
    else:
        lines.append(
            "No motion mode found (not certified: components known only modulo a prime "
            "were not searched for real points)."
        )
    if m.engine != "none":
        lines += certificate_text(m)
    return lines


def _modes_table_text(m: ModeAnalysis) -> list[str]:
    """One row per mode: its DOF, first-order DOF and equations (wrapped), and whether
    it is singular all along."""
    lines = ["", "  mode  DOF  1st-order  equations"]
    for mode in m.modes:
        text = equations_text(mode.equations)
        wrapped = textwrap.wrap(text, 70) or [""]
        lines.append(f"  {mode.id:4d}  {mode.dof:3d}  {mode.first_order_dof:9d}  {wrapped[0]}")
        for extra in wrapped[1:]:
            lines.append(" " * 26 + extra)
        if mode.singular:
            lines.append(
                " " * 26 + f"SINGULAR: first-order DOF {mode.first_order_dof} > DOF {mode.dof} "
                "all along it"
            )
    return lines


def _mode_ranges_text(m: ModeAnalysis) -> list[str]:
    """Each mode's locked joints, the real ranges of its free joints, its cranks and
    limit positions, and its real circuits."""
    lines = ["", "  Locked and free joints, real ranges (deg; prismatic joints in length units):"]
    for mode in m.modes:
        locked = ", ".join(f"{k} = {v}" for k, v in mode.locked_exact.items()) or "none"
        ranges = "; ".join(
            f"{k} {_arcs(mode.ranges[k], revolute=k.startswith('theta'))}" for k in mode.free
        )
        lines.append(f"  {mode.id:4d}  locked: {locked}")
        lines.append(f"        free: {ranges}")
        lines += _turning_text(m, mode.id)
        lines += _circuits_text(mode)
    return lines


def _samples_text(m: ModeAnalysis, mech: Mechanism) -> list[str]:
    """The sample configurations of every mode, each with its residual and local test."""
    lines = [
        "",
        f"  Sample configurations, {values_label(mech)}; each closes the loop (residual <= "
        f"{m.tolerance:g} x "
        f"{m.length_scale:g}), local DOF by the higher-order test (radius {m.local_radius:g} rad):",
    ]
    for mode in m.modes:
        for s in mode.samples:
            lines.append(
                f"  {mode.id:4d}  {_values_prefix(mech)} {configuration_text(mech, s.theta)}  "
                "residual "
                f"{s.residual:.1e}  local DOF "
                f"{s.local_dof}, first-order {s.first_order_dof}, {s.classification}"
            )
    return lines


def _transitions_text(m: ModeAnalysis, mech: Mechanism) -> list[str]:
    """The transitions (configurations where modes meet), between blank lines."""
    if not m.transitions:
        return ["", "Transitions: none (no two modes meet)", ""]
    lines = [
        "",
        f"Transitions ({len(m.transitions)}): configurations where modes meet",
        f"     #  modes     {values_label(mech):<44}  residual",
    ]
    for t in m.transitions:
        modes = ", ".join(str(x) for x in t.modes)
        lines.append(
            f"  {t.id:4d}  {modes:<8}  {configuration_text(mech, t.theta)}  {t.residual:.1e}"
        )
    return [*lines, ""]


def _complex_text(m: ModeAnalysis) -> list[str]:
    """The components without real points, each with its equations and why it has none."""
    if not m.complex_components:
        return ["Components without real points: none"]
    lines = ["Components without real points:"]
    for c in m.complex_components:
        eq = equations_text(c.equations)
        lines.append(f"  component {c.component} (dimension {c.dimension}, {c.kind}): {eq}")
        lines.append(f"      {c.reason}")
    return lines


def _paper_text(analysis: Analysis) -> list[str]:
    """The paper's claims (Ruggiu & Kong 2018) beside what loopmodes finds, for the
    paper's own architectures."""
    paper = analysis.method.paper if analysis.method is not None else ()
    if not paper:
        return []
    lines = ["", "Compared with the paper (Ruggiu & Kong 2018):"]
    for claim in paper:
        state = "agrees" if claim.agrees else "DIFFERS"
        lines += textwrap.wrap(
            f"[{state}] paper: {claim.claim}",
            92,
            initial_indent="  ",
            subsequent_indent="      ",
        )
        lines += textwrap.wrap(
            f"loopmodes: {claim.finding}",
            92,
            initial_indent="      ",
            subsequent_indent="      ",
        )
        if claim.evidence:
            ev = claim.evidence
            lines += textwrap.wrap(
                f"check: theta = {deg(ev['theta'])} deg: {ev['check']}",
                92,
                initial_indent="      ",
                subsequent_indent="        ",
            )
    return lines


def isolated_kind(configuration) -> str:
    """What an isolated configuration is: a rigid assembly (a point of a zero-dimensional
    component) or an isolated real point of a component of positive dimension."""
    dimension = configuration.dimension
    if dimension == 0:
        return "a rigid assembly (a point of a zero-dimensional component)"
    if dimension is None:
        return "rigid here (its component not known)"
    return (
        f"an isolated real point of a {dimension}-dimensional complex component (no real "
        "motion through it)"
    )


def _circuits_text(mode) -> list[str]:
    """The real circuits of a mode: how many, how they were counted, one configuration
    and the ranges of each."""
    if mode.circuits is None:
        return []
    if mode.circuits_proof:
        how = "counted exactly"
    elif mode.dof >= 2:
        how = ("fibres of one joint traced from its exact critical points"
               + (" and one fibre's exact points" if mode.circuits_reached else "")
               + " and joined by traced paths: numerical, not proved")  # fmt: skip
    elif mode.circuits_reached:
        how = ("counted by tracing from a point on every circuit (exact limit positions); "
               "the joins are numerical")  # fmt: skip
    else:
        how = "counted by tracing, not proved"
    lines = [f"        real circuits: {mode.circuits} ({how})"]
    for c in mode.circuit_list:
        what = "isolated real point (cannot move)" if c.isolated else f"circuit {c.index}"
        at = (
            "[" + ", ".join(f"{math.degrees(v):.2f}" for v in c.configuration) + "] deg"
            f" (residual {c.residual:.1e})"
            if c.configuration
            else "(its lifted sample did not close the loop)"
        )
        lines.append(f"          {what}: through theta = {at}")
        if c.ranges:
            ranges = "; ".join(
                f"{k} {_arcs(v, revolute=k.startswith('theta'))}" for k, v in c.ranges.items()
            )
            lines += textwrap.wrap(f"traced ranges: {ranges}", 92, initial_indent=" " * 12,
                                   subsequent_indent=" " * 14)  # fmt: skip
    return lines


def _turning_text(m: ModeAnalysis, mode_id: int) -> list[str]:
    """Cranks and rocking joints of one 1-DOF mode (of a 2-DOF mode: the joints that take
    every value and those that stop), with the limit values."""
    limits = [j for j in m.joint_limits if j.mode == mode_id]
    if not limits:
        return []
    cranks = ", ".join(j.joint for j in limits if j.crank) or "none"
    surface = any(mode.id == mode_id and mode.dof >= 2 for mode in m.modes)
    where = "take every value on the mode" if surface else "turn fully on every circuit (cranks)"
    lines = [f"        {where}: {cranks}"]
    for j in limits:
        if not j.crank:
            angle = j.joint.startswith("theta")
            values = ", ".join(f"{math.degrees(v):.2f}" if angle else f"{v:.4g}" for v in j.values)
            what = "rocks" if angle else "slides"
            unit = " deg" if angle else ""
            lines.append(f"        {j.joint} {what}; stops at {j.joint} = {values}{unit} "
                         f"({len(j.values)} limit position(s))")  # fmt: skip
    return lines


def singular_text(m: ModeAnalysis, mech) -> list[str]:
    """The singular configurations inside the modes (beside the transitions)."""
    if not m.modes:
        return []
    if not m.singular:
        if m.singular_known:
            meet = (
                "; at the transitions above two modes meet, each of them smooth there"
                if m.transitions
                else ""
            )
            return [
                "Singular configurations inside the modes: none (every mode is smooth at every "
                f"real point{meet})",
                "",
            ]
        return [
            "Singular configurations inside the modes: not computed for all the modes (the "
            "elimination route gives their equations for planar, spherical and four-joint "
            "loops and chains closed by a spherical joint, the twist Jacobian for the 1-DOF "
            "modes of other exact routes; the notes say which modes)",
            "",
        ]
    lines = [
        f"Singular configurations inside the modes ({len(m.singular)}): where a mode is itself "
        "singular (a crossing: the linkage can switch branch there)"
        + ("" if m.singular_known else "; not computed for all the modes"),
        f"     #  mode  kind       branches  {values_label(mech):<41}  residual",
    ]
    for c in m.singular:
        branches = "-" if c.branches is None else str(c.branches)
        also = f"  (also transition {', '.join(map(str, c.transitions))})" if c.transitions else ""
        lines.append(
            f"  {c.id:4d}  {c.mode:4d}  {c.kind:<9}  {branches:>8}  "
            f"{configuration_text(mech, c.theta)}  {c.residual:.1e}{also}"
        )
    return [*lines, ""]


def local_text(mechanism: Mechanism, result: LocalMobility) -> str:
    """The ``loopmodes local`` report."""
    lines = [f"{mechanism.title}  ({mechanism.name})"]
    lines.append(
        f"{values_label(mechanism)}: {configuration_text(mechanism, result.theta)}, loop "
        f"residual {result.residual:.1e}"
    )
    sv = ", ".join(f"{x:.3g}" for x in result.singular_values)
    rows = 3 if mechanism.closure.type == "spherical" else 6
    lines.append(
        f"First order: rank of the {rows}x{mechanism.n_joints} loop Jacobian {result.rank} "
        f"(singular values {sv}): "
        f"instantaneous DOF {result.first_order_dof}"
    )
    lines.append(
        f"Higher order: local DOF {result.local_dof} (configuration set probed on a sphere of "
        f"radius {result.radius:g} rad, {result.probes} points found)"
    )
    lines.append(f"Classification: {result.classification}")
    if result.branches:
        lines.append(f"Branches meeting here: {len(result.branches)}")
        for b in result.branches:
            kind = {2: "passes through", 1: "ends here (one direction)"}.get(b.half_branches, "")
            directions = "; ".join(
                "(" + ", ".join(f"{x:+.4f}" for x in row) + ")" for row in b.tangent
            )
            lines.append(f"  dimension {b.dimension}: tangent {directions} {kind}".rstrip())
    return "\n".join(lines)


def general_solutions_text(mechanism: Mechanism, solutions) -> str:
    """`loopmodes.analysis.solve.GeneralSolutions` for the terminal."""
    lines = mechanism_text(mechanism)
    lines.append(
        f"tolerance: residual <= {solutions.tolerance:g} x {solutions.length_scale:g} "
        "(length scale)"
    )
    held = ", ".join(
        f"{name} = {np.degrees(v):.6g} deg" if name.startswith("theta") else f"{name} = {v:.6g}"
        for name, v in solutions.inputs.items()
    )
    lines += ["", f"held: {held}"]
    if solutions.fibre_dimension < 0:
        lines.append("  no configuration (not even a complex one) with these values")
    elif solutions.fibre_dimension > 0:
        lines.append(
            f"  the mechanism still moves with {solutions.fibre_dimension} DOF at these values; "
            f"{len(solutions)} sample configurations:"
        )
    elif not len(solutions):
        lines.append("  no real configuration: the loop does not close at these values")
    else:
        lines.append(f"  {len(solutions)} real configuration(s), all of them:")
    names = ", ".join(mechanism.variable_names)
    for theta, residual in zip(solutions.theta, solutions.residuals, strict=True):
        lines.append(
            f"  ({names}) = {configuration_text(mechanism, theta)}  residual {residual:.1e}"
        )
    isolated = solutions.isolated
    if solutions.fibre_dimension > 0 and (len(isolated) or solutions.isolated_complete):
        every = "all of them" if solutions.isolated_complete else "found so far"
        lines.append(
            f"  and {len(isolated)} configuration(s) isolated at these values (rigid here, "
            f"e.g. on another motion mode), {every}:"
        )
        for theta, residual in zip(isolated, solutions.isolated_residuals, strict=True):
            lines.append(
                f"  ({names}) = {configuration_text(mechanism, theta)}  residual {residual:.1e}"
            )
    lines += [f"  note: {note}" for note in solutions.notes]
    return "\n".join(lines)
