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

from collections.abc import Mapping
from pathlib import Path

import sympy as sp
import tomli_w

from loopmodes.errors import InputError
from loopmodes.model.closures import RigidClosure, SphericalClosure
from loopmodes.model.expressions import CONSTANTS, FUNCTIONS, parse_value
from loopmodes.model.file_format import read_toml
from loopmodes.model.mechanism import Joint, Mechanism
from loopmodes.model.sources import preset_names, preset_text, read_source

__all__ = ["load", "parse_mechanism", "preset_names", "preset_text", "read_source", "to_toml"]

ANGLE_UNITS = {"rad": sp.Integer(1), "deg": sp.pi / 180}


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
    data = read_toml(text, source=source)  # keys, types and counts, before SymPy

    def fail(field: str, message: str) -> InputError:
        return InputError(message, source=source, field=field)

    name = data["name"]
    title = data.get("title", "") or name
    reference = data.get("reference", "")
    notes = data.get("notes", "")
    reconstruction = data.get("reconstruction", False)
    unit = data.get("angle_unit", "rad")

    parameters = _parameters(data.get("parameters", {}), fail)
    symbols = {k: sp.Symbol(k, real=True) for k in parameters}

    def value(field: str, raw: object) -> sp.Expr:
        try:
            return parse_value(raw, symbols)
        except InputError as exc:
            raise fail(field, exc.message) from None

    rows = data["joints"]
    joints = [_joint(row, f"joints[{i}]", unit, value, fail) for i, row in enumerate(rows, 1)]

    closure_data = data["closure"]
    closure: SphericalClosure | RigidClosure
    if closure_data["type"] == "rigid":
        closure = RigidClosure()
    else:
        closure = SphericalClosure(
            center=tuple(value(f"closure.center[{k}]", c)
                         for k, c in enumerate(closure_data["center"], 1))
        )  # fmt: skip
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
    """One [[joints]] row (its structure checked by `check_structure`)."""
    kind = row.get("type", "revolute")
    alpha = value(f"{where}.alpha", row["alpha"]) * ANGLE_UNITS[unit]
    a = value(f"{where}.a", row["a"])
    if kind == "revolute":
        return Joint(alpha=alpha, a=a, d=value(f"{where}.d", row["d"]))
    theta = value(f"{where}.theta", row.get("theta", 0)) * ANGLE_UNITS[unit]
    return Joint(alpha=alpha, a=a, d=sp.Integer(0), theta=theta, kind="prismatic")


def _parameters(raw: Mapping[str, object], fail) -> dict[str, sp.Expr]:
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
