"""The names of the routes to a loop's components: the general core's engines and those
the registered families add (one list for the engines, the API's checks and the command
line's choices).

A family adds an engine by an entry point in the group `GROUP` (in ``pyproject.toml``):
its name is the engine's name, its value the family (`loopmodes.analysis.family.Family`).
The names are read from the package metadata, once per process, without importing any
family, so that ``--help`` stays fast.
"""

from __future__ import annotations

import functools

GROUP = "loopmodes.engines"
"""The entry-point group of the families' engines."""

CORE_FIRST = ("elimination", "msolve")
"""The general core's engines that ``engine="auto"`` tries before the families' engines."""

CORE_LAST = ("singular", "witness", "modular")
"""The general core's engines that ``engine="auto"`` tries after the families' engines."""


@functools.cache
def family_engine_names() -> tuple[str, ...]:
    """The engines the registered families add, in the order of their names (read once
    per process: the installed metadata does not change while it runs)."""
    from importlib.metadata import entry_points

    return tuple(sorted(point.name for point in entry_points(group=GROUP)))


def auto_order() -> tuple[str, ...]:
    """The order in which ``engine="auto"`` tries the engines
    (`loopmodes.analysis.engines`)."""
    return (*CORE_FIRST, *family_engine_names(), *CORE_LAST)


def engine_choices() -> tuple[str, ...]:
    """Every value of ``engine=`` (``--engine``)."""
    return ("auto", *auto_order())
