"""Family files: a mechanism whose parameters are grids, ranges, lists or distributions.

A family file is a mechanism file (`loopmodes.model.mechfile`) in which a parameter may
be a table instead of a value::

    name = "perpendicular-twist"
    # ... the keys of a mechanism file (joints, closure, angle_unit, ...), or instead:
    # base = "rrrrs-perpendicular"   (a preset or a file, relative to this one)
    [parameters]
    r = 1                                                          # fixed
    alpha3 = { from = "pi/2 - 1/10", to = "pi/2 + 1/10", count = 21 }  # range with a count
    d4 = { from = 0, to = 1, step = "1/4" }                        # range with a step
    a3 = { values = [0, "1/2", "sqrt(2)"] }                        # list
    a2 = { uniform = [0.5, 2], digits = 6 }                        # random (needs samples)
    d2 = { normal = [0, 0.1] }
    [family]                      # optional
    samples = 500                 # draw this many members (seeded) instead of the product
    seed = 1

The family is the product of the grid axes in the order written (the last one varies
fastest), or, with ``samples``, that many seeded draws: random parameters from their
distribution (rounded to ``digits`` significant digits, default 6, so that exact routes
see short rationals), grid parameters uniformly from their values. Range values are
exact (``from + k (to - from) / (count - 1)``). With ``base``, every varied or fixed
parameter must be a parameter of the base mechanism.

Every problem is an `InputError` naming the file and the field.
"""

from __future__ import annotations

import difflib
import hashlib
import json
import math
import tomllib
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import sympy as sp
import tomli_w

from loopmodes.errors import InputError
from loopmodes.model.expressions import parse_value
from loopmodes.model.mechanism import Mechanism
from loopmodes.model.mechfile import load, parse_mechanism, to_toml

AXIS_KEYS = {
    "values": "a list of values",
    "from": "first value of a range",
    "to": "last value of a range",
    "count": "number of values of a range (>= 1)",
    "step": "spacing of a range (> 0)",
    "uniform": "[low, high] of a uniform distribution",
    "normal": "[mean, standard deviation] of a normal distribution",
    "digits": "significant digits of random values (1..15, default 6)",
}
FAMILY_KEYS = {
    "samples": "number of seeded random members instead of the product",
    "seed": "integer seed of the random members",
}
DISTRIBUTIONS = ("uniform", "normal")
DIGITS = 6
MAX_MEMBERS = 10**8
"""Largest family accepted (the results table holds one row per member)."""
_ZERO = sp.Integer(0)
CACHED = 4096
"""Axes of at most this many values keep their texts and floats once made."""

_COUNT_SLACK = 1e-12
"""Relative slack by which a span that is a whole number of steps still counts its last step."""


@dataclass(frozen=True)
class Axis:
    """One varied parameter. A range's values are made one at a time, when asked for
    (`value`): a range of a million values costs nothing until its members are used.

    Attributes
    ----------
    name : str
    kind : {"values", "range", "uniform", "normal"}
    values : tuple of sympy.Expr
        The exact values of a list axis (empty for a range or a distribution).
    distribution : tuple of float
        (low, high) or (mean, standard deviation) of a random axis.
    digits : int
        Significant digits of random values.
    start, delta : sympy.Expr
        A range's value k is ``start + delta * k / divisor`` (``start + delta * k``
        when ``divisor`` is 0).
    divisor, count : int
        See ``start``; ``count`` is the number of values of a range.
    stop : sympy.Expr
        A range's ``to`` as written (its last value with ``step`` may fall short of it).
    """

    name: str
    kind: str
    values: tuple[sp.Expr, ...] = ()
    distribution: tuple[float, float] = (0.0, 0.0)
    digits: int = DIGITS
    start: sp.Expr = _ZERO
    delta: sp.Expr = _ZERO
    divisor: int = 0
    count: int = 0
    stop: sp.Expr = _ZERO

    @property
    def random(self) -> bool:
        """True for a distribution."""
        return self.kind in DISTRIBUTIONS

    @property
    def size(self) -> int:
        """Number of grid values (0 for a distribution)."""
        return self.count if self.kind == "range" else len(self.values)

    def value(self, k: int) -> sp.Expr:
        """The exact grid value at position k (0 <= k < size)."""
        if self.kind != "range":
            return self.values[k]
        if not 0 <= k < self.count:
            raise IndexError(k)
        if self.divisor:
            return self.start + self.delta * sp.Rational(k, self.divisor)
        return self.start + self.delta * k

    def text(self, k: int) -> str:
        """Grid value k as expression text (parses back to the same exact value)."""
        return self._texts[k] if self.size <= CACHED else _text(self.value(k))

    def float(self, k: int) -> float:
        """Grid value k as a float."""
        return float(self._floats[k]) if self.size <= CACHED else _float(self.value(k))

    @cached_property
    def _texts(self) -> tuple[str, ...]:
        return tuple(_text(self.value(k)) for k in range(self.size))

    @cached_property
    def _floats(self) -> np.ndarray:
        return np.array([_float(self.value(k)) for k in range(self.size)], dtype=float)

    def canonical(self) -> dict:
        """What defines the axis, as plain data (for the family fingerprint): the values'
        texts, or for a range of more than `CACHED` values its definition."""
        if self.random:
            return {
                "name": self.name,
                "kind": self.kind,
                "distribution": list(self.distribution),
                "digits": self.digits,
            }
        if self.size > CACHED:
            return {
                "name": self.name,
                "kind": self.kind,
                "start": _text(self.start),
                "delta": _text(self.delta),
                "divisor": self.divisor,
                "count": self.count,
            }
        return {"name": self.name, "kind": self.kind, "values": list(self._texts)}


@dataclass(frozen=True)
class Member:
    """One architecture of a family.

    Attributes
    ----------
    index : int
        Position in the family (0-based); results are sorted by it.
    values : tuple of (str, str)
        (parameter, exact value as text) for every varied parameter.
    floats : tuple of float
        The same values as floats, in the order of `Family.axes`.
    """

    index: int
    values: tuple[tuple[str, str], ...]
    floats: tuple[float, ...]


@dataclass(frozen=True)
class Family:
    """A family of architectures: a base mechanism and its varied parameters.

    Attributes
    ----------
    name : str
    source : str
        The family file, for messages.
    mechanism : Mechanism
        The base mechanism, with every varied parameter at its first grid value (or
        distribution centre).
    axes : tuple of Axis
    samples : int or None
        Number of seeded random members; None: the product of the grid axes.
    seed : int
    angle_parameters : tuple of (str, float)
        Varied parameters that are twists, with the factor from their value to degrees
        (for display).
    """

    name: str
    source: str
    mechanism: Mechanism
    axes: tuple[Axis, ...]
    samples: int | None = None
    seed: int = 0
    angle_parameters: tuple[tuple[str, float], ...] = field(default=())

    @property
    def parameters(self) -> tuple[str, ...]:
        """Names of the varied parameters, in file order."""
        return tuple(a.name for a in self.axes)

    @property
    def size(self) -> int:
        """Number of members."""
        if self.samples is not None:
            return self.samples
        return math.prod(a.size for a in self.axes)

    @cached_property
    def mechanism_text(self) -> str:
        """TOML of the base mechanism (what the workers read)."""
        return to_toml(self.mechanism)

    @cached_property
    def fingerprint(self) -> str:
        """SHA-256 of what defines the members (base mechanism, axes, samples, seed).

        Comments, layout and the name of the file do not enter it.
        """
        data = {
            "mechanism": self.mechanism_text,
            "axes": [a.canonical() for a in self.axes],
            "samples": self.samples,
            "seed": self.seed if self.samples is not None else None,
        }
        return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()

    @cached_property
    def _draws(self) -> np.ndarray:
        """Random members: per member and axis, a float (random) or a value index."""
        rng = np.random.default_rng(self.seed)
        out = np.empty((self.samples or 0, len(self.axes)))
        for k, axis in enumerate(self.axes):
            if axis.kind == "uniform":
                out[:, k] = rng.uniform(*axis.distribution, size=len(out))
            elif axis.kind == "normal":
                out[:, k] = rng.normal(*axis.distribution, size=len(out))
            else:
                out[:, k] = rng.integers(axis.size, size=len(out))
        return out

    def member(self, index: int) -> Member:
        """The member at a position (0 <= index < size)."""
        if not 0 <= index < self.size:
            raise IndexError(index)
        texts, floats = [], []
        if self.samples is None:
            positions = np.unravel_index(index, [a.size for a in self.axes])
            for axis, k in zip(self.axes, positions, strict=True):
                texts.append(axis.text(int(k)))
                floats.append(axis.float(int(k)))
        else:
            for axis, draw in zip(self.axes, self._draws[index], strict=True):
                if axis.random:
                    text = _rounded(float(draw), axis.digits)
                    texts.append(text)
                    floats.append(float(text))
                else:
                    texts.append(axis.text(int(draw)))
                    floats.append(axis.float(int(draw)))
        return Member(index, tuple(zip(self.parameters, texts, strict=True)), tuple(floats))

    def members(self, indices=None) -> Iterator[Member]:
        """The members at the given positions (default: all, in order)."""
        for index in range(self.size) if indices is None else indices:
            yield self.member(int(index))

    def mechanism_of(self, member: Member) -> Mechanism:
        """The mechanism of one member."""
        return self.mechanism.with_parameters(**dict(member.values))


# ----- reading ------------------------------------------------------------------------
def load_family(path: str | Path) -> Family:
    """Read and validate a family file.

    Raises
    ------
    InputError
        Naming the file and the field: not TOML, unknown keys, no members, a negative
        count, a parameter the base mechanism does not have, an invalid mechanism, ...
    """
    path = Path(path)
    source = str(path)
    if not path.is_file():
        raise InputError(
            "no such family file" if not path.exists() else "is not a file", source=source
        )
    try:
        text = path.read_text("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read file: {exc}", source=source) from None
    return parse_family(text, source=source, folder=path.parent)


def parse_family(text: str, *, source: str = "<string>", folder: Path | None = None) -> Family:
    """Parse and validate the TOML text of a family (see the module docstring).

    Parameters
    ----------
    text : str
    source : str
        Named in messages.
    folder : Path, optional
        Where a relative ``base`` path is looked up (default: the working directory).
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML: {exc}", source=source) from None

    def fail(field_name: str, message: str) -> InputError:
        return InputError(message, source=source, field=field_name)

    settings = data.pop("family", {})
    if not isinstance(settings, dict):
        raise fail("family", "expected a table [family] with keys samples, seed")
    _reject_unknown(settings, FAMILY_KEYS, "family.", fail)
    raw_parameters = data.get("parameters", {})
    if not isinstance(raw_parameters, dict):
        raise fail("parameters", "expected a table of name = value")

    axes, fixed = _axes_and_fixed(raw_parameters, fail)
    samples, seed = _sampling(settings, axes, fail)
    _check_fixed(fixed, {a.name for a in axes}, list(raw_parameters), fail)
    first = {a.name: _first_text(a) for a in axes}

    base = data.pop("base", None)
    if base is not None:
        mechanism = _from_base(base, data, fixed, first, source, folder, fail)
    else:
        data["parameters"] = {
            name: (first[name] if isinstance(raw, dict) else raw)
            for name, raw in raw_parameters.items()
        }
        mechanism = parse_mechanism(tomli_w.dumps(data), source=source)
    family = Family(
        name=str(data.get("name", mechanism.name)),
        source=source,
        mechanism=mechanism,
        axes=tuple(axes),
        samples=samples,
        seed=seed,
        angle_parameters=_angle_parameters(mechanism, [a.name for a in axes]),
    )
    _check_used(family, fail)
    _check_size(family, fail)
    return family


def _axes_and_fixed(raw_parameters: dict, fail) -> tuple[list[Axis], dict]:
    """The varied parameters (tables) as axes and the fixed ones as raw values.

    Raises
    ------
    InputError
        If an axis is invalid or no parameter varies.
    """
    axes, fixed = [], {}
    for name, raw in raw_parameters.items():
        if isinstance(raw, dict):
            axes.append(_axis(name, raw, fail))
        else:
            fixed[name] = raw
    if not axes:
        raise fail(
            "parameters",
            "a family needs at least one varied parameter "
            "(a table such as { from = 0, to = 1, count = 5 })",
        )
    return axes, fixed


def _check_size(family: Family, fail) -> None:
    """Refuse a family without members or with more than `MAX_MEMBERS`."""
    if family.size == 0:
        raise fail("parameters", "the family has no members")
    if family.size > MAX_MEMBERS:
        raise fail(
            "parameters",
            f"the family has {family.size:,} members; at most "
            f"{MAX_MEMBERS:,} are supported (use [family] samples)",
        )


def _from_base(base, data, fixed, first, source, folder, fail) -> Mechanism:
    """The base mechanism of a ``base = ...`` family, with its parameters set."""
    if not isinstance(base, str) or not base.strip():
        raise fail("base", f"expected a preset name or a file path, got {base!r}")
    extra = sorted(set(data) - {"name", "title", "parameters"})
    if extra:
        raise fail(
            extra[0],
            f"a family with 'base' takes only name, title, parameters and "
            f"[family]; {extra[0]!r} belongs in the base mechanism",
        )
    candidate = Path(base)
    if folder is not None and not candidate.is_absolute() and (folder / candidate).exists():
        base = str(folder / candidate)
    try:
        mechanism = load(base)
    except InputError as exc:
        raise fail("base", str(exc)) from None
    values = {**fixed, **first}
    for name in values:
        if name not in mechanism.parameters:
            known = ", ".join(mechanism.parameters) or "none"
            hint = difflib.get_close_matches(name, list(mechanism.parameters), n=1)
            suggestion = f"; did you mean {hint[0]!r}?" if hint else ""
            raise fail(
                f"parameters.{name}",
                f"unknown parameter {name!r} (parameters of {base}: {known}){suggestion}",
            )
    try:
        return mechanism.with_parameters(**values)
    except InputError as exc:
        raise InputError(exc.message, source=source, field=exc.field) from None


def _axis(name: str, raw: dict, fail) -> Axis:
    """The axis of a varied parameter's table: a list of values, a range or a random
    distribution."""
    where = f"parameters.{name}"
    kind = _axis_kind(raw, where, fail)
    if kind == "values":
        return _values_axis(name, raw, where, fail)
    if kind == "from":
        return _range(name, raw, where, fail)
    return _random_axis(name, kind, raw, where, fail)


def _axis_kind(raw: dict, where: str, fail) -> str:
    """Which of ``values``, ``from`` or a distribution an axis table gives, once its keys
    are known and go with that kind."""
    _reject_unknown(raw, AXIS_KEYS, where + ".", fail)
    kinds = [k for k in ("values", "from", *DISTRIBUTIONS) if k in raw]
    if len(kinds) != 1:
        raise fail(
            where,
            "expected exactly one of values = [...], from/to (with count or "
            "step), uniform = [low, high], normal = [mean, sd]",
        )
    kind = kinds[0]
    allowed = {"values": {"values"}, "from": {"from", "to", "count", "step"}}.get(
        kind, {kind, "digits"}
    )
    for key in raw:
        if key not in allowed:
            raise fail(f"{where}.{key}", f"{key!r} does not go with {kind!r}")
    return kind


def _values_axis(name: str, raw: dict, where: str, fail) -> Axis:
    """An axis of listed values (``values = [...]``)."""
    items = raw["values"]
    if not isinstance(items, list):
        raise fail(f"{where}.values", f"expected a list of values, got {items!r}")
    if not items:
        raise fail(f"{where}.values", "the list is empty: the family has no members")
    values = tuple(_constant(v, f"{where}.values[{k}]", fail) for k, v in enumerate(items, 1))
    return Axis(name, "values", values=values)


def _random_axis(name: str, kind: str, raw: dict, where: str, fail) -> Axis:
    """An axis of random values (``uniform = [low, high]`` or ``normal = [mean, sd]``,
    rounded to ``digits``)."""
    pair = raw[kind]
    if not isinstance(pair, list) or len(pair) != 2:
        raise fail(f"{where}.{kind}", f"expected a list of two numbers, got {pair!r}")
    low, high = (float(sp.N(_constant(v, f"{where}.{kind}", fail), 30)) for v in pair)
    if kind == "uniform" and not low < high:
        raise fail(f"{where}.uniform", f"expected low < high, got [{low}, {high}]")
    if kind == "normal" and not high > 0:
        raise fail(f"{where}.normal", f"expected a standard deviation > 0, got {high}")
    digits = raw.get("digits", DIGITS)
    if isinstance(digits, bool) or not isinstance(digits, int) or not 1 <= digits <= 15:
        raise fail(f"{where}.digits", f"expected an integer from 1 to 15, got {digits!r}")
    return Axis(name, kind, distribution=(low, high), digits=digits)


def _range(name: str, raw: dict, where: str, fail) -> Axis:
    """An axis of evenly spaced values from ``from`` to ``to``, by ``count`` or ``step``."""
    if "to" not in raw:
        raise fail(where, "a range needs from, to and count (or step)")
    start = _constant(raw["from"], f"{where}.from", fail)
    stop = _constant(raw["to"], f"{where}.to", fail)
    if ("count" in raw) == ("step" in raw):
        raise fail(where, "a range needs exactly one of count and step")
    if "count" in raw:
        return _counted_range(name, start, stop, raw["count"], where, fail)
    return _stepped_range(name, start, stop, raw["step"], where, fail)


def _counted_range(name: str, start, stop, count, where: str, fail) -> Axis:
    """A range of ``count`` values, both ends included."""
    if isinstance(count, bool) or not isinstance(count, int):
        raise fail(f"{where}.count", f"expected a whole number, got {count!r}")
    if count < 0:
        raise fail(f"{where}.count", f"expected a count >= 1, got {count}")
    if count == 0:
        raise fail(f"{where}.count", "count = 0: the family has no members")
    if count > MAX_MEMBERS:
        raise fail(f"{where}.count", f"expected a count <= {MAX_MEMBERS:,}, got {count:,}")
    if count == 1:
        if sp.simplify(stop - start) != 0:
            raise fail(f"{where}.count", "count = 1 needs from = to")
        return Axis(name, "range", start=start, count=1, stop=stop)
    return Axis(name, "range", start=start, delta=stop - start, divisor=count - 1,
                count=count, stop=stop)  # fmt: skip


def _stepped_range(name: str, start, stop, raw_step, where: str, fail) -> Axis:
    """A range from ``start`` towards ``stop`` by a step, as far as it reaches."""
    step = _constant(raw_step, f"{where}.step", fail)
    if not float(step) > 0:
        raise fail(f"{where}.step", f"expected a step > 0, got {raw_step!r}")
    span = float(sp.N(stop - start, 30))
    count = math.floor(abs(span) / float(sp.N(step, 30)) * (1 + _COUNT_SLACK)) + 1
    if count > MAX_MEMBERS:
        raise fail(f"{where}.step", f"the step gives {count:,} values; at most {MAX_MEMBERS:,}")
    sign = 1 if span >= 0 else -1
    return Axis(name, "range", start=start, delta=sign * step, count=count, stop=stop)


def _sampling(settings: dict, axes: list[Axis], fail) -> tuple[int | None, int]:
    samples = settings.get("samples")
    seed = settings.get("seed", 0)
    if samples is not None:
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise fail("family.samples", f"expected a whole number >= 1, got {samples!r}")
        if samples > MAX_MEMBERS:
            raise fail("family.samples", f"expected at most {MAX_MEMBERS:,}, got {samples:,}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise fail("family.seed", f"expected a whole number >= 0, got {seed!r}")
    random = [a.name for a in axes if a.random]
    if random and samples is None:
        raise fail(
            f"parameters.{random[0]}",
            "a random parameter needs [family] samples = N (and seed = S)",
        )
    return samples, seed


def _constant(raw: object, where: str, fail) -> sp.Expr:
    try:
        return parse_value(raw, {})
    except InputError as exc:
        raise fail(where, exc.message) from None


def _first_text(axis: Axis) -> str:
    if axis.random:
        low, high = axis.distribution
        return _rounded((low + high) / 2 if axis.kind == "uniform" else low, axis.digits)
    return axis.text(0)


def _rounded(value: float, digits: int) -> str:
    """A float rounded to significant digits, as decimal text (read as an exact rational)."""
    return repr(float(f"{value:.{digits}g}"))


def _text(value: sp.Expr) -> str:
    return str(value)


def _float(value: sp.Expr) -> float:
    return float(sp.N(value, 30))


def _reject_unknown(table: dict, allowed: dict, prefix: str, fail) -> None:
    for key in table:
        if key not in allowed:
            hint = difflib.get_close_matches(key, list(allowed), n=1)
            suggestion = f"; did you mean {hint[0]!r}?" if hint else ""
            raise fail(
                prefix + key, f"unknown key {key!r} (allowed: {', '.join(allowed)}){suggestion}"
            )


def _symbols_in(mechanism: Mechanism) -> tuple[set[str], set[str]]:
    """Names used in twists, and names used in lengths and the centre."""
    twist, other = set(), set()
    for joint in mechanism.joints:
        twist |= {str(s) for s in sp.sympify(joint.alpha).free_symbols}
        other |= {str(s) for s in sp.sympify(joint.a).free_symbols}
        other |= {str(s) for s in sp.sympify(joint.d).free_symbols}
    for value in getattr(mechanism.closure, "center", ()):
        other |= {str(s) for s in sp.sympify(value).free_symbols}
    return twist, other


def _angle_parameters(mechanism: Mechanism, names: list[str]) -> tuple[tuple[str, float], ...]:
    """Varied parameters that are twists: (name, factor from the parameter to degrees).

    A parameter counts as a twist if it enters only alpha values, each as
    ``alpha = parameter + ...`` (radians: factor 180/pi) or ``parameter * pi/180 + ...``
    (a file in degrees: factor 1).
    """
    twist, other = _symbols_in(mechanism)
    out = []
    for name in names:
        if name not in twist or name in other:
            continue
        symbol = sp.Symbol(name, real=True)
        slopes = {sp.simplify(sp.diff(j.alpha, symbol)) for j in mechanism.joints}
        slopes.discard(sp.Integer(0))
        if slopes == {sp.Integer(1)}:
            out.append((name, 180 / math.pi))
        elif slopes == {sp.pi / 180}:
            out.append((name, 1.0))
    return tuple(out)


def _check_fixed(fixed: dict, varied: set[str], names: list[str], fail) -> None:
    """A fixed parameter may not be computed from a varied one: its value is fixed once
    when the file is read, so it would not follow the varied parameter."""
    symbols = {n: sp.Symbol(n) for n in names}
    for name, raw in fixed.items():
        if not isinstance(raw, str):
            continue
        try:
            used = {str(s) for s in parse_value(raw, symbols).free_symbols}
        except InputError:
            continue  # reported with the whole mechanism
        for other in sorted(used & varied):
            raise fail(
                f"parameters.{name}",
                f"depends on the varied parameter {other!r}; write "
                "the expression in the joint or closure values instead",
            )


def _check_used(family: Family, fail) -> None:
    twist, other = _symbols_in(family.mechanism)
    for name in family.parameters:
        if name not in twist | other:
            raise fail(
                f"parameters.{name}",
                f"parameter {name!r} is varied but no joint or closure value uses it",
            )
