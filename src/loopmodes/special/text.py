"""The special values of a family as text a designer reads."""

from __future__ import annotations

from loopmodes.special.member import NOT_ANALYSED, Member
from loopmodes.special.plane import FamilyPlane
from loopmodes.special.special_values import FamilyValues


def family_values_text(result: FamilyValues) -> str:
    """The special values, the intervals between them, a summary in sentences and the
    proof."""
    p = result.parameter
    lines = [f"{result.family}: exact special values of {p} in [{result.low}, {result.high}]"]
    if result.fixed:
        lines.append("  fixed: " + ", ".join(f"{k} = {v}" for k, v in result.fixed))
    special = result.special
    lines += ["", f"Special values ({len(special)}):"]
    width = max([len(v.member.value) for v in special] + [4])
    for v in special:
        m = v.member
        lines.append(f"  {p} = {m.value:<{width}}  ({m.decimal:.10g})  {m.signature}")
    if not special:
        lines.append("  none: the signature is the same over the whole interval")
    lines += ["", "Between them:"]
    for interval in result.intervals:
        span = f"{interval.low} < {p} < {interval.high}"
        lines.append(f"  {span:<{width * 2 + len(p) + 6}}  {interval.member.signature}"
                     f"   (checked at {p} = {interval.member.value})")  # fmt: skip
    lines += ["", "In words:"]
    lines += ["  " + sentence for sentence in _sentences(result)]
    lines += ["", "Proof: " + result.proof()]
    routes = sorted({v.member.route for v in result.values}
                    | {i.member.route for i in result.intervals})  # fmt: skip
    why = {
        "mobility": "only where mobility is gained is proved; ",
        "regular": "which circuits share a mode is checked at one member per interval; ",
    }.get(result.argument, "")
    lines.append(
        f"Certified: {'yes' if result.certified else 'no'} ({why}routes: {', '.join(routes)}); "
        f"{len(result.values)} exceptional values and {len(result.intervals)} intervals "
        f"analysed in {result.seconds:.1f} s"
    )
    return "\n".join(lines)


def _sentences(result: FamilyValues) -> list[str]:
    p = result.parameter
    out = []
    intervals = list(result.intervals)
    special = {v.member.value: v for v in result.special}
    for interval in intervals:
        phrase = _phrase(interval.member)
        out.append(f"between {interval.low} and {interval.high} the loop {phrase};")
        if interval.high in special:
            out.append(f"at {p} = {interval.high} it {_phrase(special[interval.high].member)};")
    first = intervals[0].low if intervals else None
    if first in special:
        out.insert(0, f"at {p} = {first} it {_phrase(special[first].member)};")
    if out:
        out[-1] = out[-1].rstrip(";") + "."
    return out


def _phrase(member: Member) -> str:
    """``has 1 mode (1 DOF) with 2 circuits``, ``cannot be assembled``, ..."""
    if member.route == NOT_ANALYSED:
        return f"was not analysed at its own value ({member.signature[14:-1]})"
    if not member.dofs and not member.isolated:
        return "cannot be assembled"
    parts = []
    if member.dofs:
        n = len(member.dofs)
        dofs = ", ".join(map(str, member.dofs))
        text = f"has {n} mode{'s' if n > 1 else ''} ({dofs} DOF)"
        counted = [c for c in member.circuits if c is not None]
        if counted and len(counted) == len(member.circuits):
            total = sum(counted)
            text += f" with {total} real circuit{'s' if total != 1 else ''}"
        parts.append(text)
    if member.isolated:
        k = member.isolated
        parts.append(f"{'has ' if not parts else ''}{k} isolated (rigid) assembl"
                     f"{'ies' if k > 1 else 'y'}")  # fmt: skip
    if member.transitions:
        k = member.transitions
        parts.append(f"{k} transition{'s' if k > 1 else ''} between modes")
    if member.singular:
        k = member.singular
        parts.append(f"{k} singular configuration{'s' if k > 1 else ''} inside a mode")
    return ", ".join(parts)


def family_plane_text(result: FamilyPlane) -> str:
    """The special curves of two parameters, the signatures of the regions, the proof."""
    (a, b), (c, d) = result.box
    p, q = result.parameters
    lines = [f"{result.family}: special curves of ({p}, {q}) in [{a}, {b}] x [{c}, {d}]", ""]
    lines.append(f"Special curves in the box ({len(result.curves)}):")
    twists = [c.text() for c in result.curve.coordinates if c.kind == "twist"]
    if twists:
        lines.append(f"  (with {', '.join(twists)})")
    width = max([len(k.polynomial) for k in result.curves] + [4])
    for curve in result.curves:
        m = curve.member
        lines.append(f"  {curve.polynomial:<{width}}  {m.signature}   (checked at {m.value})")
    regions = result.regions()
    lines += ["", f"Regions ({len(result.cells)} cells, {len(regions)} signatures):"]
    for signature, count in regions.items():
        example = next(cell for cell in result.cells if cell.member.signature == signature)
        lines.append(f"  {signature}   {count} cell{'s' if count > 1 else ''}, e.g. at "
                     f"{example.member.value} (the loop {_phrase(example.member)})")  # fmt: skip
    lines += ["", "Proof: " + result.proof()]
    count = len(result.cells) + len(result.curves)
    why = " (which circuits share a mode is checked at each cell's member)" if (
        result.argument == "regular") else ""  # fmt: skip
    lines.append(f"Certified: {'yes' if result.certified else 'no'}{why}; {count} member"
                 f"{'s' if count != 1 else ''} analysed in {result.seconds:.1f} s")  # fmt: skip
    return "\n".join(lines)
