"""Plain-text views of results for the terminal (angles in degrees)."""

from __future__ import annotations

import numpy as np

from loopmodes.analysis import QMEAnalysis
from loopmodes.mechanism import Mechanism
from loopmodes.solver import Solutions

CASES = {
    "quartic": "quartic in T = tan(theta2/2)",
    "parallel34": "square of a quadratic (sin alpha3 = 0: joints 3 and 4 parallel; two elbows)",
    "a3zero": "square of a quadratic (a3 = 0; two elbows)",
}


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
    lines.append("   i  alpha_i              a_i                  d_i")
    for i, row in enumerate(mechanism.exact_joints(), start=1):
        lines.append(f"   {i}  {row.alpha!s:<20} {row.a!s:<20} {row.d!s}")
    center = ", ".join(str(c) for c in mechanism.exact_center())
    lines.append(f"   S at ({center})")
    return lines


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


def analysis_text(analysis: QMEAnalysis, figures: dict | None = None) -> str:
    """Summary of the paper's analysis."""
    lines = mechanism_text(analysis.mechanism)
    curves = analysis.coefficients
    lines.append("")
    lines.append(f"QME: {CASES[analysis.case]}")
    zero = [f"phi_{i}" for i in range(5) if curves.identically_zero[i]]
    if zero:
        lines.append(f"  identically zero: {', '.join(zero)}")
    maxima = ", ".join(f"{m:.4g}" for m in curves.max_abs)
    lines.append(f"  max |phi_i| over theta1: {maxima}")
    lines.append("")
    vanishing = analysis.vanishing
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
    lines.append(
        f"Branches of theta2(theta1): {len(analysis.branches.branches)} "
        f"(grid {analysis.branches.grid} nodes; ends refined by bisection)"
    )
    lines.append("   #  theta1 range (deg)      theta2 range (deg)      start        stop")
    for k, b in enumerate(analysis.branches.branches, start=1):
        t1 = np.degrees(b.theta[:, 0])
        t2 = np.degrees(b.theta[:, 1])
        start = "closed" if b.closed else b.start.kind
        stop = "closed" if b.closed else b.stop.kind
        lines.append(
            f"  {k:2d}  [{t1.min():8.3f}, {t1.max():8.3f}]  [{t2.min():8.3f}, {t2.max():8.3f}]"
            f"  {start:<11}  {stop}"
        )
    ends = analysis.ends()
    if ends:
        lines.append("")
        lines.append("Branch ends (configuration in degrees, loop residual):")
        for end in ends:
            note = "  (theta3 free there)" if end.theta3_free else ""
            lines.append(
                f"  {end.kind:<10} theta = {deg(end.theta)}  residual {end.residual:.1e}{note}"
            )
    if figures:
        lines.append("")
        lines.append("Figures:")
        for name, paths in figures.items():
            lines.append(f"  {name:<13} " + "  ".join(str(p) for p in paths))
    return "\n".join(lines)
