"""Isolated real configurations of a loop: the real points of its 0-dimensional components,
and those of rigid assemblies outside the listed components, placed on the components
they belong to."""

from __future__ import annotations

import numpy as np

from loopmodes.algebra.polynomials import (
    variable_point,
)
from loopmodes.algebra.realpoints import (
    RealSampling,
)
from loopmodes.algebra.witness import on_positive_dimensional
from loopmodes.analysis.assembly import (
    RigidPoints,
    distances,
)
from loopmodes.analysis.components import Component
from loopmodes.analysis.local import local_mobilities
from loopmodes.analysis.numerical_route import NUMERIC_STARTS
from loopmodes.kinematics.forward import loop_residual
from loopmodes.kinematics.jacobian import first_order_dof
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import MEMBERSHIP, SAME_CONFIGURATION


def rigid_points(mechanism: Mechanism, ideal, found, components, reals, numeric, hits,
                  notes) -> tuple[tuple, list[RigidPoints]]:  # fmt: skip
    """Rigid configurations of the numerical search not listed yet: those with first-order
    DOF 0, above the top dimension, or reached by several starts, that the local test
    finds rigid (local DOF 0).

    Each is placed on its component: with exact components, the one whose generators
    vanish there (an isolated real point of a mode's complex component: an acnode); on the
    witness route, where only the top-dimensional component is known, by
    `loopmodes.algebra.witness.on_positive_dimensional`: on a complex component of positive
    dimension, or isolated over C too (a lower-dimensional component, listed as one extra
    point set, not complete).

    Returns
    -------
    components : tuple of Component
        With the extra point set (witness route) if any.
    rigid : list of RigidPoints
        Isolated real points of components of positive dimension.
    """
    if not len(numeric):
        return tuple(components), []
    rigid = _rigid_unlisted(mechanism, components, reals, numeric, hits)
    if not len(rigid):
        return tuple(components), []
    # the witness and numerical routes know only the whole set (the loop equations): a
    # rigid point is placed by complex probes, not by the generators vanishing there
    witness = found.engine in ("witness", "numerical")
    on_curves, alone = _rigid_by_component(mechanism, ideal, components, rigid, witness)
    search = f"numerical search ({NUMERIC_STARTS} random starts projected onto the loop)"
    top = max(c.dimension for c in components)
    out = []
    for index, thetas in on_curves.items():
        c = next(c for c in components if c.index == index)
        dimension = c.dimension if not witness or top == 1 else None
        how = (
            f"found by a {search}; rigid by the local test; "
            + ("on a complex curve through it (complex probes)" if witness else
               "its component's generators vanish there")
        )  # fmt: skip
        out.append(RigidPoints(index, dimension, np.array(thetas), how))
        notes.append(
            f"{len(thetas)} rigid real configuration(s) on component {index} (complex "
            f"dimension {c.dimension}): isolated real points, no real motion through them"
        )
    if not alone:
        return tuple(components), out
    extra = _off_top_point_set(mechanism, components, alone, search, reals)
    notes.append(extra.notes[0])
    return (*components, extra), out


def _rigid_unlisted(mechanism: Mechanism, components, reals, numeric: np.ndarray,
                    hits: np.ndarray) -> np.ndarray:  # fmt: skip
    """The configurations of the numerical search (N, n) that may be rigid (first-order
    DOF 0, above the top dimension, or reached by ``hits`` >= 2 starts), not among the
    isolated real points already listed, and rigid by the local test (local DOF 0);
    shape (M, n)."""
    top = max(c.dimension for c in components)
    first = first_order_dof(mechanism, numeric)
    candidates = (first == 0) | (hits >= 2) | (first > top)
    listed = [
        reals[c.index].points
        for c in components
        if c.index in reals and (c.dimension == 0 or reals[c.index].isolated)
    ]
    listed = [points for points in listed if len(points)]
    if listed:
        candidates &= (
            distances(mechanism, numeric, np.concatenate(listed)).min(axis=1) > SAME_CONFIGURATION
        )
    if not candidates.any():
        return numeric[candidates]
    checks = local_mobilities(mechanism, numeric[candidates], starts=16)
    return numeric[candidates][[c.local_dof == 0 for c in checks]]


def _rigid_by_component(mechanism: Mechanism, ideal, components, rigid: np.ndarray,
            witness: bool) -> tuple[dict[int, list[np.ndarray]], list[np.ndarray]]:  # fmt: skip
    """The rigid configurations (M, n) by the component of positive dimension they lie on
    (component index -> configurations) and those on none: with ``witness``, by complex
    probes (on the top-dimensional component, else alone); else on the first exact
    component whose generators vanish there (else dropped)."""
    point = variable_point(mechanism.kinds, rigid)
    on_curves: dict[int, list[np.ndarray]] = {}
    alone: list[np.ndarray] = []
    on_curve = on_positive_dimensional(ideal.generators, ideal.ring, point) if witness else None
    for k, (theta, x) in enumerate(zip(rigid, point, strict=True)):
        if witness:
            if on_curve[k]:
                on_curves.setdefault(components[0].index, []).append(theta)
            else:
                alone.append(theta)
            continue
        on = [c for c in components if c.exact and c.dimension > 0
              and max(float(p.normalized(x)) for p in c.numeric) < MEMBERSHIP]  # fmt: skip
        if on:
            on_curves.setdefault(on[0].index, []).append(theta)
    return on_curves, alone


def _off_top_point_set(mechanism: Mechanism, components, alone: list[np.ndarray], search: str,
                       reals: dict) -> Component:  # fmt: skip
    """The extra point set (a 0-dimensional component, not certified) of the rigid
    configurations off the top-dimensional component; its real points are added to
    ``reals``."""
    index = max(c.index for c in components) + 1
    base = components[0]
    extra = Component(
        index=index,
        dimension=0,
        generators=base.generators,
        ring=base.ring,
        degree=None,
        route=base.route,
        certified=False,
        certificate=(
            "not certified: rigid configurations found by a numerical search, off the "
            "top-dimensional component; other lower-dimensional components may exist"
        ),
        notes=(
            f"{len(alone)} rigid configuration(s) (local DOF 0) found by the {search}, off "
            "the top-dimensional component (isolated over C too, by complex probes): "
            "lower-dimensional components, not necessarily all their real points",
        ),
    )
    reals[index] = RealSampling(
        points=np.array(alone),
        residuals=loop_residual(mechanism, np.array(alone)),
        inputs=(),
        slices=0,
        complete=False,
        search=search,
    )
    return extra
