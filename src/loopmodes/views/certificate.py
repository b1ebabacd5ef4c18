"""How each answer of a mode analysis was proved: one entry per mode, isolated
configuration, transition, circuit count, limit position and singular configuration,
and the verdict on the whole answer (shown by `loopmodes.views.text_output` and
`loopmodes.views.report`)."""

from __future__ import annotations

import textwrap

from loopmodes.analysis.result import ModeAnalysis


def mode_certificate(m: ModeAnalysis, mode) -> str:
    """How a mode was proved: its own certificate, else the route's name, or empty when
    nothing is known."""
    if mode.certificate:
        return mode.certificate
    return f"{mode.route} route" if mode.route else ""


def certificate_entries(m: ModeAnalysis) -> list[tuple[str, bool]]:
    """How each mode, isolated configuration, transition, circuit count, limit position
    and singular configuration was proved: ``(text, certified)`` pairs; entries that say
    the same of several objects are joined (``"transitions 1-4: each ..."``)."""
    out = []
    for mode in m.modes:
        text = mode_certificate(m, mode)
        if text:
            out.append((f"mode {mode.id}: {text}", mode.certified))
    out += _joined("isolated configuration", [c for c in m.isolated if c.certificate])
    out += _joined(
        "transition",
        [t for t in m.transitions if t.certificate],
        together=all(t.dimension == 0 for t in m.transitions),
    )
    for mode in m.modes:
        if mode.circuits_proof:
            out.append((f"mode {mode.id}, real circuits: {mode.circuits_proof}", True))
    for j in m.joint_limits:
        out.append((f"mode {j.mode}, {j.joint}: {j.certificate}", j.certified))
    out += _joined("singular configuration", [c for c in m.singular if c.certificate])
    return out


def _joined(what: str, items: list, together: bool = True) -> list[tuple[str, bool]]:
    """One entry per item, or one for all of them when they share one certificate."""
    texts = {item.certificate for item in items}
    if together and len(texts) == 1 and len(items) > 1:
        ids = [item.id for item in items]
        span = f"{ids[0]}-{ids[-1]}" if ids == list(range(ids[0], ids[-1] + 1)) else str(ids)
        certified = all(item.certified for item in items)
        return [(f"{what}s {span}: each {next(iter(texts))}", certified)]
    return [(f"{what} {item.id}: {item.certificate}", item.certified) for item in items]


def certificate_verdict(m: ModeAnalysis, entries: list[tuple[str, bool]]) -> str:
    """The verdict on the whole answer, and what it does not cover."""
    if m.route != "exact":
        return (
            "NOT CERTIFIED for the values given: the exact work ran on nearby exact values of "
            "some of them (the notes say which and by how much), and what the lines above "
            "prove holds for those; special geometry that depends on the values given (a "
            "change point, a folded or kinematotropic member) can be lost"
        )
    if not m.certified:
        return "NOT CERTIFIED: see the lines above for what is not proved"
    text = (
        "certified: every component (its dimension and equations), every rigid assembly "
        "(point of a zero-dimensional component) and every transition is proved; every "
        "configuration shown closes the loop by forward kinematics"
    )
    outside = []
    marked = [entry for entry, certified in entries if not certified]
    if marked:  # named where the entry's own text does not say it
        quiet = [e.partition(":")[0] for e in marked if "not certified" not in e.split(":")[1]]
        one = len(marked) == 1
        outside.append(
            f"the {len(marked)} {'entry' if one else 'entries'} above that "
            f"{'is' if one else 'are'} not certified" + (f" ({'; '.join(quiet)})" if quiet else "")
        )
    if m.unproved:
        outside.append("what is listed below as not proved")
    if outside:
        text += "; this verdict does not cover " + ", nor ".join(outside)
    return text


def certificate_text(m: ModeAnalysis) -> list[str]:
    """How each mode, isolated configuration and transition was proved, and the verdict."""

    def wrap(text: str) -> list[str]:
        return textwrap.wrap(text, 92, initial_indent="  ", subsequent_indent="      ")

    lines = ["", "Certificate:"]
    entries = certificate_entries(m)
    for text, _ in entries:
        lines += wrap(text)
    lines += wrap(certificate_verdict(m, entries))
    for claim in m.unproved:
        lines += wrap(f"not proved: {claim}")
    return lines
