"""The paper's claims about its two architectures, beside what loopmodes finds.

Ruggiu and Kong (2018) find motion modes by sweeping theta_1 and solving the QME. Their
claims (quoted from the text) are checked here against the modes found by
`loopmodes.analysis.modes.find_modes`; every finding is computed from the modes, not written in,
and comes with a configuration anyone can check by forward kinematics. The parallel
architecture's D-H table is a reconstruction (`docs/sources.md`), which each claim about
it says.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from loopmodes.analysis.result import Mode, ModeAnalysis, equations_text
from loopmodes.tolerance import SAME_ANGLE, WHOLE_CIRCLE_ARCS

PERPENDICULAR = "rrrrs-perpendicular"
PARALLEL = "rrrrs-parallel"
_PI4 = math.pi / 4


@dataclass(frozen=True)
class Claim:
    """One claim of the paper and what loopmodes finds.

    Attributes
    ----------
    claim : str
        The paper's statement, with its place in the text.
    finding : str
        What loopmodes finds.
    agrees : bool
    evidence : dict or None
        A configuration to check: ``theta`` (radians), ``mode`` (id) and what to check.
    """

    claim: str
    finding: str
    agrees: bool
    evidence: dict | None = None

    def to_json(self) -> dict:
        """Plain dict with keys ``claim``, ``finding``, ``agrees``, ``evidence``."""
        return {
            "claim": self.claim,
            "finding": self.finding,
            "agrees": self.agrees,
            "evidence": self.evidence,
        }


def paper_claims(analysis: ModeAnalysis) -> tuple[Claim, ...]:
    """The paper's claims about this mechanism (none unless it is one of its two)."""
    if analysis.mechanism == PERPENDICULAR:
        return (
            _mode_count(analysis),
            _two_dof_at(analysis, "Section 4.1 and Conclusions"),
            _folded(analysis),
            _smooth(analysis),
        )
    if analysis.mechanism == PARALLEL:
        return (_theta2_zero_or_pi(analysis), _two_dof_at(analysis, "Section 4.2"))  # fmt: skip
    return ()


# ----- helpers --------------------------------------------------------------------------
def _deg(theta) -> str:
    return "(" + ", ".join(f"{math.degrees(t):.6g}" for t in theta) + ") deg"


def _near(value: float, target: float) -> bool:
    return abs(math.remainder(value - target, 2 * math.pi)) < SAME_ANGLE


def _locked(mode: Mode, joint: str, value: float) -> bool:
    return joint in mode.locked and _near(mode.locked[joint], value)


def _describe(mode: Mode) -> str:
    flag = ", singular: first-order DOF " + str(mode.first_order_dof) if mode.singular else ""
    return f"mode {mode.id} ({mode.dof} DOF{flag}: {equations_text(mode.equations)})"


def _sample(mode: Mode, check: str) -> dict:
    s = mode.samples[0]
    return {
        "mode": mode.id,
        "theta": list(s.theta),
        "theta_deg": [math.degrees(t) for t in s.theta],
        "residual": s.residual,
        "local_dof": s.local_dof,
        "first_order_dof": s.first_order_dof,
        "check": check,
    }


# ----- perpendicular --------------------------------------------------------------------
def _mode_count(a: ModeAnalysis) -> Claim:
    two = [m for m in a.modes if m.dof == 2]
    one = [m for m in a.modes if m.dof == 1]
    hidden = [m for m in one if "theta1" in m.locked and "theta2" in m.locked]
    singular = [m for m in a.modes if m.singular]
    parts = [f"{len(two)} mode(s) of 2 DOF and {len(one)} of 1 DOF"]
    if hidden:
        parts.append(
            "; ".join(
                f"mode {m.id} keeps theta1 = {m.locked_exact['theta1']} and theta2 = "
                f"{m.locked_exact['theta2']} fixed while theta3 turns, a motion the QME "
                "(which eliminates theta3 and theta4) cannot show"
                for m in hidden
            )
        )
    if singular:
        parts.append(
            "; ".join(
                f"mode {m.id} is singular everywhere (first-order DOF {m.first_order_dof}, "
                f"true DOF {m.dof})"
                for m in singular
            )
        )
    evidence = None
    if hidden:
        m = hidden[0]
        evidence = _sample(
            m,
            f"closes the loop; turning theta3 alone (theta1, theta2, theta4 fixed at "
            f"{m.locked_exact['theta1']}, {m.locked_exact['theta2']}, "
            f"{m.locked_exact.get('theta4', '?')}) keeps it closed",
        )
    return Claim(
        claim=(
            "The perpendicular architecture has one 2-DOF motion mode and two 1-DOF motion "
            "modes (Abstract; Section 4.1)."
        ),
        finding=". ".join(parts) + ".",
        agrees=len(two) == 1 and len(one) == 2,
        evidence=evidence,
    )


def _two_dof_at(a: ModeAnalysis, where: str) -> Claim:
    parts, agrees, evidence = [], True, None
    for sign in (1, -1):
        value = sign * _PI4
        at = [m for m in a.modes if _locked(m, "theta1", value)]
        best = max((m.dof for m in at), default=0)
        label = "pi/4" if sign > 0 else "-pi/4"
        if not at:
            parts.append(f"at theta1 = {label} no mode keeps theta1 fixed")
            agrees = False
            continue
        modes = ", ".join(_describe(m) for m in at)
        parts.append(f"at theta1 = {label}: {modes}")
        if best < 2:
            agrees = False
            m = at[0]
            free = ", ".join(m.free)
            evidence = _sample(
                m,
                f"closes the loop; only {free} can move (theta1 and the other joints are "
                f"locked), so the mechanism has {m.dof} DOF there, not 2",
            )
    reconstructed = " (reconstructed Table 2)" if a.mechanism == PARALLEL else ""
    return Claim(
        claim=(
            f"All QME coefficients vanish at theta1 = +-pi/4 and there the mechanism has 2 DOF, "
            f"O_2 coinciding with S ({where}){reconstructed}."
        ),
        finding="; ".join(parts) + ".",
        agrees=agrees,
        evidence=evidence,
    )


def _folded(a: ModeAnalysis) -> Claim:
    folded = [
        m
        for m in a.modes
        if m.dof == 1 and _locked(m, "theta2", -math.pi / 2) and "theta1" not in m.locked
    ]
    if not folded:
        return Claim(
            claim="For theta1 in [-3pi/4, pi/4): theta2 = -pi/2, the folded configuration, "
            "1 DOF (rotation about z0 = z3) (Section 4.1).",
            finding="no 1-DOF mode with theta2 = -pi/2 and theta1 moving was found.",
            agrees=False,
        )
    m = folded[0]
    arcs = m.ranges["theta1"]
    full = len(arcs) == 1 and arcs[0][1] - arcs[0][0] >= 2 * math.pi - WHOLE_CIRCLE_ARCS
    span = "every theta1 (the whole circle)" if full else ", ".join(
        f"[{math.degrees(lo):.4g}, {math.degrees(hi):.4g}] deg" for lo, hi in arcs
    )  # fmt: skip
    finding = f"{_describe(m)} exists for {span}"
    if full:
        finding += (
            ", with 1 DOF, so the claim holds on [-3pi/4, pi/4); beyond what the paper says, "
            "it also exists outside that interval, where it coexists with the smooth mode"
        )
    if m.singular:
        finding += (
            f"; it is singular all along (first-order DOF {m.first_order_dof}, true DOF "
            f"{m.dof}): a non-reduced component, so a first-order count would call it 2-DOF"
        )
    return Claim(
        claim="For theta1 in [-3pi/4, pi/4): theta2 = -pi/2, the folded configuration, 1 DOF "
        "(rotation about z0 = z3) (Section 4.1).",
        finding=finding + ".",
        agrees=m.dof == 1,
        evidence=_sample(
            m,
            "closes the loop; theta1 and theta4 turn together (theta1 + "
            "theta4 constant), theta2 and theta3 stay fixed",
        ),
    )


def _smooth(a: ModeAnalysis) -> Claim:
    curves = [m for m in a.modes if m.kind == "curve" and "theta2" not in m.locked]
    claim = (
        "For theta1 in [pi/4, 5pi/4): a smooth 1-DOF motion; as theta1 -> pi/4, "
        "theta2 -> pi/2, reaching the 2-DOF configuration (Section 4.1, Figure 6)."
    )
    if not curves:
        return Claim(claim=claim, finding="no mode in which theta2 moves with theta1.",
                     agrees=False)  # fmt: skip
    m = curves[0]
    arcs = ", ".join(
        f"[{math.degrees(lo):.6g}, {math.degrees(hi):.6g}] deg" for lo, hi in m.ranges["theta1"]
    )
    two = {x.id for x in a.modes if x.dof == 2}
    meets = [t for t in a.transitions if m.id in t.modes and two & set(t.modes)]
    finding = f"{_describe(m)}, theta1 over {arcs}"
    agrees = False
    evidence = None
    for t in meets:
        if _near(t.theta[0], _PI4) and _near(t.theta[1], math.pi / 2):
            agrees = True
            finding += f"; it meets the 2-DOF mode at theta = {_deg(t.theta)} (transition {t.id})"
            evidence = {
                "transition": t.id,
                "theta": list(t.theta),
                "theta_deg": [math.degrees(x) for x in t.theta],
                "residual": t.residual,
                "check": "closes the loop; both the smooth mode and the 2-DOF mode pass here",
            }
    return Claim(claim=claim, finding=finding + ".", agrees=agrees, evidence=evidence)


# ----- parallel -------------------------------------------------------------------------
def _theta2_zero_or_pi(a: ModeAnalysis) -> Claim:
    moving = [m for m in a.modes if "theta1" not in m.locked]
    ok = [m for m in moving if _locked(m, "theta2", 0.0) or _locked(m, "theta2", math.pi)]
    others = [m for m in a.modes if "theta1" in m.locked]
    finding = (
        f"{len(ok)} of the {len(moving)} modes in which theta1 moves keep theta2 at 0 or pi "
        f"({', '.join('mode ' + str(m.id) + ': theta2 = ' + m.locked_exact['theta2'] for m in ok)})"
    )
    if others:
        finding += "; besides, " + ", ".join(_describe(m) for m in others)
    return Claim(
        claim=(
            "The QME is phi_2 T^2 = 0 for every theta1, so theta2 = 0 (or pi, the root "
            "T = infinity) and the motion has 1 DOF (Section 4.2, reconstructed Table 2)."
        ),
        finding=finding + ".",
        agrees=bool(moving) and len(ok) == len(moving) and all(m.dof == 1 for m in ok),
        evidence=_sample(ok[0], "closes the loop with theta2 fixed while theta1 turns")
        if ok
        else None,
    )
