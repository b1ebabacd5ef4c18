"""The mechanism file's structure (TOML): its keys, joint kinds and counts, checked
without SymPy or NumPy, so that a typo or a wrong shape is reported at once.

`check_structure` validates everything but the values themselves (expressions, which
`loopmodes.model.mechfile` parses with SymPy afterwards).
"""

from __future__ import annotations

import difflib
import re
import tomllib

from loopmodes.errors import InputError

JOINT_KINDS = ("revolute", "prismatic")
MIN_JOINTS = 3
MAX_JOINTS = 7
CLOSURE_TYPES = ("spherical", "rigid")
ANGLE_UNIT_NAMES = ("rad", "deg")
TOP_KEYS = {
    "name": "short identifier",
    "title": "human-readable title",
    "reference": "source of the architecture",
    "notes": "free text shown in reports",
    "reconstruction": "true if the table is reconstructed, not the source's own",
    "angle_unit": '"rad" or "deg"',
    "parameters": "table of named values",
    "joints": "array of D-H rows",
    "closure": "how the loop closes",
}
JOINT_KEYS = ("type", "alpha", "a", "d", "theta")
REQUIRED_JOINT_KEYS = {"revolute": ("alpha", "a", "d"), "prismatic": ("alpha", "a")}
CLOSURE_KEYS = ("type", "center")
MAX_TOML_NESTING = 50
"""Deepest nesting of arrays and inline tables a mechanism file may have."""


def read_toml(text: str, *, source: str = "<string>") -> dict:
    """The TOML table of a mechanism file, its structure checked (`check_structure`).

    Raises
    ------
    InputError
        Naming ``source`` and the field at fault.
    """
    if _toml_nesting(text) > MAX_TOML_NESTING:  # tomllib recurses once per level
        raise InputError(
            f"arrays or tables nested more than {MAX_TOML_NESTING} levels deep: expected "
            "a mechanism file (values, [[joints]] rows and a [closure] table)",
            source=source,
        )
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML: {exc}", source=source) from None
    check_structure(data, source=source)
    return data


def check_structure(data: dict, *, source: str = "<string>") -> None:
    """Check the keys, types and counts of a mechanism table (not its values).

    Raises
    ------
    InputError
        Naming ``source`` and the field at fault.
    """

    def fail(field: str, message: str) -> InputError:
        return InputError(message, source=source, field=field)

    _check_top_level(data, fail)
    _check_joints(data["joints"], fail)
    _check_closure(data["closure"], fail)


def _check_top_level(data: dict, fail) -> None:
    """The top-level keys: none unknown, the required ones present, the scalar ones of
    the right type."""
    reject_unknown(data, TOP_KEYS, "", fail)
    for key in ("name", "joints", "closure"):
        if key not in data:
            raise fail(key, f"missing required key {key!r} ({TOP_KEYS[key]})")
    string(data, "name", fail, required=True)
    for key in ("title", "reference", "notes"):
        string(data, key, fail)
    if not isinstance(data.get("reconstruction", False), bool):
        raise fail("reconstruction", f"expected true or false, got {data['reconstruction']!r}")
    unit = data.get("angle_unit", "rad")
    if not isinstance(unit, str) or unit not in ANGLE_UNIT_NAMES:
        raise fail("angle_unit", f'expected "rad" or "deg", got {unit!r}')
    if not isinstance(data.get("parameters", {}), dict):
        raise fail("parameters", "expected a table of name = value")


def _check_joints(rows, fail) -> None:
    """The [[joints]] array: a supported number of tables, each a valid row."""
    if not isinstance(rows, list) or not rows or not all(isinstance(r, dict) for r in rows):
        raise fail("joints", "expected an array of tables ([[joints]]), one per joint")
    if not MIN_JOINTS <= len(rows) <= MAX_JOINTS:
        raise fail(
            "joints",
            f"expected a loop of {MIN_JOINTS} to {MAX_JOINTS} joints ([[joints]] rows), "
            f"got {len(rows)}",
        )
    for i, row in enumerate(rows, 1):
        _check_joint(row, f"joints[{i}]", fail)


def _check_closure(closure, fail) -> None:
    """The [closure] table: a known type, and a centre exactly for a spherical one."""
    if not isinstance(closure, dict):
        raise fail("closure", "expected a table [closure] with a key type (and center)")
    reject_unknown(closure, dict.fromkeys(CLOSURE_KEYS, ""), "closure.", fail)
    kind = closure.get("type")
    if kind not in CLOSURE_TYPES:
        hint = difflib.get_close_matches(str(kind), CLOSURE_TYPES, n=1)
        suggestion = f"; did you mean {hint[0]!r}?" if hint else ""
        raise fail(
            "closure.type", f"expected one of {', '.join(CLOSURE_TYPES)}, got {kind!r}{suggestion}"
        )
    center = closure.get("center")
    if kind == "rigid" and center is not None:
        raise fail(
            "closure.center",
            "a rigid closure (T_1 ... T_n = I) takes no centre; remove center, or use "
            'type = "spherical" for a spherical joint at that point',
        )
    if kind == "spherical" and (not isinstance(center, list) or len(center) != 3):
        raise fail("closure.center", f"expected a list of 3 values [x, y, z], got {center!r}")


def _check_joint(row: dict, where: str, fail) -> None:
    """One [[joints]] row: type (default revolute), alpha, a, and d or theta."""
    reject_unknown(row, dict.fromkeys(JOINT_KEYS, ""), where + ".", fail)
    kind = row.get("type", "revolute")
    if kind not in JOINT_KINDS:
        hint = difflib.get_close_matches(str(kind), JOINT_KINDS, n=1)
        suggestion = f"; did you mean {hint[0]!r}?" if hint else ""
        raise fail(
            f"{where}.type",
            f"expected a joint type in {', '.join(JOINT_KINDS)}, got {kind!r}{suggestion}",
        )
    for key in REQUIRED_JOINT_KEYS[kind]:
        if key not in row:
            raise fail(f"{where}.{key}", f"missing required key {key!r} for a {kind} joint")
    if kind == "revolute" and "theta" in row:
        raise fail(
            f"{where}.theta",
            "theta is the variable of a revolute joint and cannot be given "
            '(use type = "prismatic" for a joint with a fixed theta)',
        )
    if kind == "prismatic" and "d" in row:
        raise fail(
            f"{where}.d",
            "d is the variable of a prismatic joint and cannot be given (give theta instead)",
        )


_TOML_SPECIAL = re.compile(r"[\[\]{}\"'#]")
_TOML_STRING = re.compile(
    r'"""(?:[^"\\]|\\.|"(?!""))*"""|\'\'\'(?:[^\']|\'(?!\'\'))*\'\'\''
    r'|"(?:[^"\\\n]|\\.)*"|\'[^\'\n]*\'',
    re.DOTALL,
)


def _toml_nesting(text: str) -> int:
    """Deepest nesting of [ ] and { } in TOML text, outside strings and comments.

    Linear in the length of the text; with few brackets, their number (an upper bound);
    stops counting once the depth exceeds `MAX_TOML_NESTING`.
    """
    brackets = text.count("[") + text.count("{")
    if brackets <= MAX_TOML_NESTING:
        return brackets
    depth = deepest = position = 0
    while match := _TOML_SPECIAL.search(text, position):
        char, position = match.group(), match.start()
        if char == "#":
            position = text.find("\n", position)
            if position < 0:
                break
        elif char in "\"'":
            string = _TOML_STRING.match(text, position)
            if string is None:
                break  # an unterminated string: tomllib stops there too
            position = string.end() - 1
        elif char in "[{":
            depth += 1
            deepest = max(deepest, depth)
            if deepest > MAX_TOML_NESTING:
                break  # deep enough to refuse
        else:
            depth -= 1
        position += 1
    return deepest


def reject_unknown(table: dict, allowed, prefix: str, fail) -> None:
    for key in table:
        if key not in allowed:
            hint = difflib.get_close_matches(key, list(allowed), n=1)
            suggestion = f"; did you mean {hint[0]!r}?" if hint else ""
            raise fail(
                prefix + key,
                f"unknown key {key!r} (allowed: {', '.join(allowed)}){suggestion}",
            )


def string(data: dict, key: str, fail, required: bool = False) -> str:
    raw = data.get(key, "")
    if not isinstance(raw, str) or (required and not raw.strip()):
        raise fail(key, f"expected a non-empty string, got {raw!r}")
    return raw
