"""What a family of loops adds to the general core, and where the core finds families.

A *family* (the RRRRS of the seed paper is one) is a plug-in: an object registered under
the entry-point group ``loopmodes.families`` (in ``pyproject.toml``) that has the hooks of
`Family`. The core calls these hooks and never imports a family: a new family is a new
package with one entry point, and the core does not change.

What a family may add, for the loops it treats (`Family.applies`):

- its own method (`Family.method`), e.g. the paper's quartic motion equation and its
  claims, kept in `loopmodes.analysis.analyze.Analysis.method`;
- a fast route to the modes (`Family.find_modes`), which may decline a loop
  (`RouteDeclined`: the general core answers and says why), and an engine for the
  general core's registry (`Family.engine`);
- a fast solver at input values (`Family.solve`) and a lean sweep signature
  (`Family.signature`).

Entry points are read when a hook is first needed (then kept for the process), never at
import time.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING, Any, Protocol

from loopmodes.errors import AnalysisError

if TYPE_CHECKING:
    from loopmodes.model.mechanism import Mechanism

GROUP = "loopmodes.families"
"""The entry-point group of the families."""


class RouteDeclined(AnalysisError):
    """A family's route does not treat this loop; the message says why (the general core
    answers instead)."""


class Family(Protocol):
    """The hooks of a family (every one is required; a family without a fast solver
    returns None from `solve`, and so on).

    Attributes
    ----------
    name : str
        Short name, e.g. ``"rrrrs"``.
    engines : tuple of str
        The values of ``engine=`` for which `find_modes` answers instead of the general
        core (``"auto"`` among them when it is the default route).
    route : str
        The name of the family's own engine, registered as an entry point of the group
        `loopmodes.analysis.engine_names.GROUP` (e.g. ``"structured"``).
    treats : str
        The loops the family treats, as a phrase for messages (e.g. ``"RRRRS loops (4
        revolute joints and a spherical closure)"``).
    """

    @property
    def name(self) -> str:
        """Short name."""

    @property
    def engines(self) -> tuple[str, ...]:
        """Engines the family's route answers for."""

    @property
    def route(self) -> str:
        """Name of the family's own engine."""

    @property
    def treats(self) -> str:
        """The loops the family treats, for messages."""

    def applies(self, mechanism: Mechanism) -> bool:
        """True when the family's method and routes treat this loop."""

    def method(self, mechanism: Mechanism, *, grid: int, progress) -> Any:
        """The family's own analysis (an immutable object with ``branches``, the traced
        branches to draw paths along, or None; and ``with_modes(modes)``, the same with
        the modes found, e.g. for a comparison with a paper)."""

    def start_check(self, mechanism: Mechanism, *, timeout: float, binary=None) -> Any:
        """Start a background check of the route (a `concurrent.futures.Future`) for
        ``engine="singular"``, or None."""

    def find_modes(self, mechanism: Mechanism, *, engine: str, deadline, timeout: float,
                   progress, method=None, check=None, **options):  # fmt: skip
        """The modes by the family's route (`loopmodes.analysis.result.ModeAnalysis`);
        ``options`` are the family's own (given to `loopmodes.analysis.modes.find_modes`).

        Raises
        ------
        RouteDeclined
            When the route does not treat this loop.
        """

    def engine(self) -> Any:
        """The route as an engine of the general core's registry
        (`loopmodes.analysis.engines.Engine`), or None."""

    def solve(self, mechanism: Mechanism, values: dict, **options) -> Any:
        """Every real configuration at the input ``values`` (joint name -> array) by the
        family's fast solver, or None when it does not treat these inputs."""

    def signature(self, mechanism: Mechanism) -> Any:
        """A lean sweep signature (`loopmodes.sweep` reads it), or None."""


@functools.cache
def families() -> tuple[Family, ...]:
    """Every registered family, in the order of their names (loaded once per process; a
    family that fails to load is tried again at the next call).

    Raises
    ------
    AnalysisError
        If a registered family cannot be loaded (its package is broken).
    """
    from importlib.metadata import entry_points

    out = []
    for point in sorted(entry_points(group=GROUP), key=lambda p: p.name):
        try:
            out.append(point.load())
        except Exception as exc:  # a broken plug-in: say which one
            raise AnalysisError(f"the family {point.name!r} ({point.value}) cannot be "
                                f"loaded: {exc}") from exc  # fmt: skip
    return tuple(out)


def family_of(mechanism: Mechanism) -> Family | None:
    """The registered family whose method treats this loop, or None."""
    return next((f for f in families() if f.applies(mechanism)), None)
