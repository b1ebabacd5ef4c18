"""Mechanism files (TOML): load, validate, save; presets shipped with the package.

The file form::

    name = "rrrrs-perpendicular"
    title = "RRRRS, perpendicular architecture"
    reference = "Ruggiu & Kong, Robotics 7(3):51, 2018, Table 1"
    angle_unit = "rad"          # or "deg"; applies to alpha (and a prismatic theta)
    [parameters]
    r = 1
    [[joints]]                  # standard D-H, one row per joint (3 to 7 rows)
    alpha = "-pi/2"             # type = "revolute" (default): theta varies, d is given
    a = "r/sqrt(2)"
    d = 0
    [[joints]]
    type = "prismatic"          # d varies, theta is given (default 0)
    alpha = 0
    a = 1
    theta = "pi/2"
    [closure]
    type = "spherical"          # centre of S in the base frame; or type = "rigid"
    center = ["r", 0, 0]        # (T_1 ... T_n = I), which takes no centre

Every problem is reported as an `InputError` naming the file and the field.
"""

from __future__ import annotations

import difflib
import re
import tomllib
from pathlib import Path

import sympy as sp
import tomli_w

from loopmodes.errors import InputError
from loopmodes.model.closures import CLOSURE_TYPES, RigidClosure, SphericalClosure
from loopmodes.model.expressions import CONSTANTS, FUNCTIONS, parse_value
from loopmodes.model.mechanism import (
    JOINT_KINDS,
    MAX_JOINTS,
    MIN_JOINTS,
    Joint,
    Mechanism,
)
from loopmodes.model.sources import preset_names, preset_text, read_source

__all__ = ["load", "parse_mechanism", "preset_names", "preset_text", "read_source", "to_toml"]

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
ANGLE_UNITS = {"rad": sp.Integer(1), "deg": sp.pi / 180}
MAX_TOML_NESTING = 50
"""Deepest nesting of arrays and inline tables a mechanism file may have."""


# ----- presets ------------------------------------------------------------------------
def load(name_or_path: str | Path, **parameters: object) -> Mechanism:
    """Load a mechanism from a preset name or a TOML file.

    Parameters
    ----------
    name_or_path : str or Path
        A preset name (see `preset_names`) or the path of a TOML file.
    **parameters : number or str
        Parameter values that replace those in the file.

    Returns
    -------
    Mechanism

    Raises
    ------
    InputError
        If the file or preset does not exist or is not a valid mechanism.
    """
    text, source = read_source(name_or_path)
    mechanism = parse_mechanism(text, source=source)
    return mechanism.with_parameters(**parameters) if parameters else mechanism


# ----- parsing ------------------------------------------------------------------------
def parse_mechanism(text: str, *, source: str = "<string>") -> Mechanism:
    """Parse and validate the TOML text of a mechanism.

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

    def fail(field: str, message: str) -> InputError:
        return InputError(message, source=source, field=field)

    _reject_unknown(data, TOP_KEYS, "", fail)
    for key in ("name", "joints", "closure"):
        if key not in data:
            raise fail(key, f"missing required key {key!r} ({TOP_KEYS[key]})")

    name = _string(data, "name", fail, required=True)
    title = _string(data, "title", fail) or name
    reference = _string(data, "reference", fail)
    notes = _string(data, "notes", fail)
    reconstruction = data.get("reconstruction", False)
    if not isinstance(reconstruction, bool):
        raise fail("reconstruction", f"expected true or false, got {reconstruction!r}")

    unit = data.get("angle_unit", "rad")
    if not isinstance(unit, str) or unit not in ANGLE_UNITS:
        raise fail("angle_unit", f'expected "rad" or "deg", got {unit!r}')

    parameters = _parameters(data.get("parameters", {}), fail)
    symbols = {k: sp.Symbol(k, real=True) for k in parameters}

    def value(field: str, raw: object) -> sp.Expr:
        try:
            return parse_value(raw, symbols)
        except InputError as exc:
            raise fail(field, exc.message) from None

    rows = data["joints"]
    if not isinstance(rows, list) or not rows or not all(isinstance(r, dict) for r in rows):
        raise fail("joints", "expected an array of tables ([[joints]]), one per joint")
    if not MIN_JOINTS <= len(rows) <= MAX_JOINTS:
        raise fail(
            "joints",
            f"expected a loop of {MIN_JOINTS} to {MAX_JOINTS} joints ([[joints]] rows), "
            f"got {len(rows)}",
        )
    joints = [_joint(row, f"joints[{i}]", unit, value, fail) for i, row in enumerate(rows, 1)]

    closure_data = data["closure"]
    if not isinstance(closure_data, dict):
        raise fail("closure", "expected a table [closure] with a key type (and center)")
    _reject_unknown(closure_data, dict.fromkeys(CLOSURE_KEYS, ""), "closure.", fail)
    kind = closure_data.get("type")
    if kind not in CLOSURE_TYPES:
        hint = difflib.get_close_matches(str(kind), CLOSURE_TYPES, n=1)
        suggestion = f"; did you mean {hint[0]!r}?" if hint else ""
        raise fail(
            "closure.type", f"expected one of {', '.join(CLOSURE_TYPES)}, got {kind!r}{suggestion}"
        )
    center = closure_data.get("center")
    closure: SphericalClosure | RigidClosure
    if kind == "rigid":
        if center is not None:
            raise fail(
                "closure.center",
                "a rigid closure (T_1 ... T_n = I) takes no centre; remove center, or use "
                'type = "spherical" for a spherical joint at that point',
            )
        closure = RigidClosure()
    else:
        if not isinstance(center, list) or len(center) != 3:
            raise fail("closure.center", f"expected a list of 3 values [x, y, z], got {center!r}")
        closure = SphericalClosure(
            center=tuple(value(f"closure.center[{k}]", c) for k, c in enumerate(center, 1))
        )
    return Mechanism(
        name=name,
        title=title,
        reference=reference,
        joints=tuple(joints),
        closure=closure,
        parameters=parameters,
        notes=notes,
        reconstruction=reconstruction,
        source=source,
    )


def _joint(row: dict, where: str, unit: str, value, fail) -> Joint:
    """One [[joints]] row: type (default revolute), alpha, a, and d or theta."""
    _reject_unknown(row, dict.fromkeys(JOINT_KEYS, ""), where + ".", fail)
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
    alpha = value(f"{where}.alpha", row["alpha"]) * ANGLE_UNITS[unit]
    a = value(f"{where}.a", row["a"])
    if kind == "revolute":
        return Joint(alpha=alpha, a=a, d=value(f"{where}.d", row["d"]))
    theta = value(f"{where}.theta", row.get("theta", 0)) * ANGLE_UNITS[unit]
    return Joint(alpha=alpha, a=a, d=sp.Integer(0), theta=theta, kind="prismatic")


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


def _reject_unknown(table: dict, allowed, prefix: str, fail) -> None:
    for key in table:
        if key not in allowed:
            hint = difflib.get_close_matches(key, list(allowed), n=1)
            suggestion = f"; did you mean {hint[0]!r}?" if hint else ""
            raise fail(
                prefix + key,
                f"unknown key {key!r} (allowed: {', '.join(allowed)}){suggestion}",
            )


def _string(data: dict, key: str, fail, required: bool = False) -> str:
    raw = data.get(key, "")
    if not isinstance(raw, str) or (required and not raw.strip()):
        raise fail(key, f"expected a non-empty string, got {raw!r}")
    return raw


def _parameters(raw: object, fail) -> dict[str, sp.Expr]:
    if not isinstance(raw, dict):
        raise fail("parameters", "expected a table of name = value")
    values: dict[str, sp.Expr] = {}
    for name, item in raw.items():
        if not name.isidentifier() or name in CONSTANTS or name in FUNCTIONS:
            raise fail(
                f"parameters.{name}",
                "a parameter name must be an identifier other than pi and the function names",
            )
        try:
            values[name] = parse_value(item, values)
        except InputError as exc:
            raise fail(f"parameters.{name}", exc.message) from None
    return values


# ----- saving -------------------------------------------------------------------------
def to_toml(mechanism: Mechanism) -> str:
    """Return TOML text that `parse_mechanism` reads back into an equal mechanism."""
    data: dict = {"name": mechanism.name, "title": mechanism.title}
    if mechanism.reference:
        data["reference"] = mechanism.reference
    if mechanism.notes:
        data["notes"] = mechanism.notes
    if mechanism.reconstruction:
        data["reconstruction"] = True
    data["angle_unit"] = "rad"
    data["parameters"] = {k: _text(v) for k, v in mechanism.parameters.items()}
    data["joints"] = [_joint_table(j) for j in mechanism.joints]
    closure = mechanism.closure
    data["closure"] = {"type": closure.type}
    if closure.type == "spherical":
        data["closure"]["center"] = [_text(c) for c in closure.center]
    return tomli_w.dumps(data)


def _joint_table(joint: Joint) -> dict:
    if joint.revolute:
        return {"alpha": _text(joint.alpha), "a": _text(joint.a), "d": _text(joint.d)}
    return {
        "type": "prismatic",
        "alpha": _text(joint.alpha),
        "a": _text(joint.a),
        "theta": _text(joint.theta),
    }


def _text(expr: sp.Expr) -> str | int:
    expr = sp.sympify(expr)
    if expr.is_Integer:
        return int(expr)
    return str(expr)
