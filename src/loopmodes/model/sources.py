"""Where a mechanism's text comes from: the presets shipped with the package, or a file.

Light on purpose (no SymPy): ``loopmodes presets`` and a missing file are answered
without loading the parser of exact values (`loopmodes.model.mechfile`).
"""

from __future__ import annotations

import difflib
import tomllib
from importlib import resources
from pathlib import Path

from loopmodes.errors import InputError


def preset_names() -> list[str]:
    """Names of the mechanisms shipped with the package, sorted."""
    folder = resources.files("loopmodes.model") / "presets"
    return sorted(p.name[: -len(".toml")] for p in folder.iterdir() if p.name.endswith(".toml"))


def preset_text(name: str) -> str:
    """TOML text of a preset."""
    return (resources.files("loopmodes.model") / "presets" / f"{name}.toml").read_text("utf-8")


def preset_header(name: str) -> dict:
    """The descriptive keys of a preset (``title``, ``reference``, ``reconstruction``),
    read without building the mechanism."""
    data = tomllib.loads(preset_text(name))
    return {
        "title": str(data.get("title", name)),
        "reference": str(data.get("reference", "")),
        "reconstruction": bool(data.get("reconstruction", False)),
    }


def read_source(name_or_path: str | Path) -> tuple[str, str]:
    """The TOML text of a preset name or a file, and its source label (``preset:NAME`` or
    the path).

    Raises
    ------
    InputError
        If there is no such file and no such preset (the closest preset name suggested),
        or the file cannot be read.
    """
    candidate = str(name_or_path)
    looks_like_path = (
        isinstance(name_or_path, Path) or candidate.endswith(".toml") or "/" in candidate
    )
    names = preset_names()
    if not looks_like_path and candidate in names:
        return preset_text(candidate), f"preset:{candidate}"
    path = Path(candidate)
    if path.is_file():
        try:
            return path.read_text("utf-8"), str(path)
        except (OSError, UnicodeDecodeError) as exc:
            raise InputError(f"cannot read file: {exc}", source=str(path)) from None
    if path.exists():
        raise InputError("is not a file", source=str(path))
    hint = difflib.get_close_matches(candidate, names, n=1)
    suggestion = f"; did you mean {hint[0]!r}?" if hint else ""
    raise InputError(
        f"no such file, and not a preset name (presets: {', '.join(names)}){suggestion}",
        source=candidate,
    )
