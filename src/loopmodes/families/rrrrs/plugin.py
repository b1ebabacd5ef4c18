"""The RRRRS family as a plug-in of the general core (`loopmodes.analysis.family`).

Registered in ``pyproject.toml`` under the entry-point group ``loopmodes.families`` as
``rrrrs = "loopmodes.families.rrrrs.plugin:FAMILY"``, and its engine under
``loopmodes.engines`` as ``structured``. It treats every RRRRS (four revolute
joints and a spherical closure): the paper's method (`loopmodes.families.rrrrs.method`),
the structured route to the modes (`loopmodes.families.rrrrs.modes`), the batched solver
at theta_1 values (`loopmodes.families.rrrrs.solver`) and the lean sweep signature
(`loopmodes.families.rrrrs.signature`). An RRRRS with an idle joint (the QME vanishes
identically) gets no method and its route declines it.
"""

from __future__ import annotations

from dataclasses import dataclass

from loopmodes.analysis.family import Family, RouteDeclined
from loopmodes.families.rrrrs.engines import ENGINES
from loopmodes.model.mechanism import Mechanism


@dataclass(frozen=True)
class RRRRSFamily:
    """The hooks of `loopmodes.analysis.family.Family` for the RRRRS."""

    name: str = "rrrrs"
    engines: tuple[str, ...] = ENGINES
    route: str = "structured"
    treats: str = "RRRRS loops (4 revolute joints and a spherical closure)"

    def applies(self, mechanism: Mechanism) -> bool:
        """Four revolute joints and a spherical closure."""
        from loopmodes.families.rrrrs.qme import is_rrrrs

        return is_rrrrs(mechanism)

    def method(self, mechanism: Mechanism, *, grid: int, progress):
        """The paper's method (`loopmodes.families.rrrrs.method.qme_part`), None for an
        RRRRS with an idle joint."""
        from loopmodes.families.rrrrs.qme import qme_applies

        if not qme_applies(mechanism):
            return None
        from loopmodes.families.rrrrs.method import qme_part

        return qme_part(mechanism, grid=grid, progress=progress)

    def start_check(self, mechanism: Mechanism, *, timeout: float, binary=None):
        """Singular's components in the background, for ``engine="singular"``."""
        from loopmodes.families.rrrrs.modes import start_singular

        return start_singular(mechanism, timeout=timeout, binary=binary)

    def find_modes(self, mechanism: Mechanism, *, engine: str, deadline, timeout: float,
                   progress, method=None, check=None, **options):  # fmt: skip
        """The structured route (`loopmodes.families.rrrrs.modes.find_rrrrs_modes`;
        ``options``: its ``branches``, ``binary``, ``singular``).

        Raises
        ------
        RouteDeclined
            For an idle joint, an architecture the route does not treat, or a numerical
            failure of the route.
        """
        from loopmodes.analysis.engines import NUMERICAL_FAILURES, numerical_failure
        from loopmodes.families.rrrrs.modes import find_rrrrs_modes
        from loopmodes.families.rrrrs.qme import qme_degeneracy

        idle = qme_degeneracy(mechanism)
        if idle is not None:  # an idle joint: the QME method does not apply
            raise RouteDeclined(idle[0])
        options.setdefault("branches", getattr(method, "branches", None))
        if check is not None:
            options["singular"] = check
        try:
            return find_rrrrs_modes(mechanism, engine=engine, deadline=deadline,
                                    timeout=timeout, progress=progress, **options)  # fmt: skip
        except NUMERICAL_FAILURES as exc:  # a failed route: the next one answers
            reason = numerical_failure("the structured route", exc).rsplit(";", 1)[0]
            raise RouteDeclined(reason) from None

    def engine(self):
        """The structured route as an engine of the general core's registry."""
        from loopmodes.families.rrrrs.modes import StructuredEngine

        return StructuredEngine()

    def solve(self, mechanism: Mechanism, values: dict, **options):
        """The batched solver at theta_1 values (`loopmodes.families.rrrrs.solver.solve`),
        None for other inputs or an RRRRS with an idle joint."""
        from loopmodes.families.rrrrs.qme import qme_applies

        if list(values) != ["theta1"] or not qme_applies(mechanism):
            return None
        from loopmodes.families.rrrrs.solver import TOLERANCE, solve

        if options.get("tolerance") is None:
            options["tolerance"] = TOLERANCE
        return solve(mechanism, values["theta1"], **options)

    def signature(self, mechanism: Mechanism):
        """The lean sweep signature (`loopmodes.families.rrrrs.signature`), None for an
        RRRRS with an idle joint."""
        from loopmodes.families.rrrrs.qme import qme_applies

        if not qme_applies(mechanism):
            return None
        from loopmodes.families.rrrrs.signature import rrrrs_signature

        return rrrrs_signature(mechanism)


FAMILY: Family = RRRRSFamily()
"""The registered family (entry point ``rrrrs``)."""
