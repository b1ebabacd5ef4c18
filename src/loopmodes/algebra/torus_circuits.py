"""The real circuits of a 1-DOF component counted exactly on a curve of two joints.

On the elimination route a four-joint loop keeps two joints i, j: a 1-DOF component is
isomorphic (the lifts are polynomial both ways, `loopmodes.algebra.projection`) to the
curve of its half-angle factor ``f(t_i, t_j)`` on the torus of those two joints, or to a
circle ``theta_i = pi``. Its real points are homeomorphic to the real points of that
curve, so its circuits are the curve's (`loopmodes.algebra.real_circuits`). Each circuit
gets a representative configuration: its sample point on the curve, with the two
eliminated joints from their lifts, checked to close the loop. A curve of a five- or
six-joint loop with a plane model (`loopmodes.algebra.plane_model`: proved isomorphic to
its projection onto two kept joints) is counted the same way on that projection.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from loopmodes.algebra.plane_model import PlaneModel
from loopmodes.algebra.projection import Projection
from loopmodes.algebra.proved import ProvedComponent
from loopmodes.algebra.real_circuits import CurveCircuits, NotCounted, count_circuits
from loopmodes.algebra.real_field import FieldError, RealField
from loopmodes.algebra.realpoints import closed_configurations
from loopmodes.algebra.torus_samples import lifted_configuration
from loopmodes.model.mechanism import Mechanism


@dataclass(frozen=True)
class ExactCircuits:
    """The real circuits of a 1-DOF component, counted exactly.

    Attributes
    ----------
    curve : CurveCircuits
        The count on the curve (circuits, isolated real points, proof).
    joints : (int, int)
        The joints (1-based) whose angles are the curve's coordinates.
    configurations : tuple of tuple of float
        Per circuit of ``curve.circuits``, a configuration on it (radians), or ``()``
        where the lifted sample did not close the loop to the closure tolerance.
    residuals : tuple of float
        Loop residual of each configuration (``nan`` where there is none).
    seconds : float
        Processor time of the count and the lifts (for benchmarks).
    """

    curve: CurveCircuits
    joints: tuple[int, int]
    configurations: tuple[tuple[float, ...], ...]
    residuals: tuple[float, ...]
    seconds: float = 0.0

    @property
    def count(self) -> int:
        """Circuits that move (isolated real points not counted)."""
        return self.curve.count

    def locate(self, theta: np.ndarray) -> int | None:
        """Index of the circuit through a configuration (radians, shape (n,))."""
        i, j = self.joints
        return self.curve.locate(float(theta[i - 1]), float(theta[j - 1]))


def exact_circuits(
    proved: ProvedComponent,
    projection: Projection,
    mechanism: Mechanism,
    plane: PlaneModel | None = None,
) -> tuple[ExactCircuits | None, str]:
    """The exact circuits of a 1-DOF component of a loop with two kept joints, or of a
    curve with a plane model (`loopmodes.algebra.plane_model`: the curve is isomorphic to
    its projection onto two joints, so its real circuits are the projection's).

    Returns
    -------
    circuits : ExactCircuits or None
        None where they are not counted exactly.
    why : str
        Empty, or why not (for notes).
    """
    if proved.prime.dimension != 1 or (len(projection.kept) != 2 and plane is None):
        return None, "circuits are counted exactly for curves on the torus of two joints"
    started = time.process_time()
    ring = projection.ring
    kept = projection.kept
    try:
        field = RealField.of(ring.minpoly, ring.parameter, ring.parameter_value)
        if plane is not None:
            i, j = plane.joints
            curve = count_circuits(plane.factor, (f"t{i}", f"t{j}"), field=field)
            curve = replace(curve, proof=f"{plane.proof}; {curve.proof}")
            joints = plane.joints
        elif proved.factor is not None:
            curve = count_circuits(proved.factor, (f"t{kept[0]}", f"t{kept[1]}"), field=field)
            joints = kept
        elif proved.locked:
            i = proved.locked[0]
            other = next(j for j in kept if j != i)
            curve = count_circuits("1", (f"t{i}", f"t{other}"), degrees=(1, 0))
            joints = (i, other)
        else:
            return None, "the component is not a curve of one factor"
    except (NotCounted, FieldError) as exc:
        return None, f"circuits not counted exactly: {exc}"
    configurations, residuals = [], []
    mask = np.zeros(mechanism.n_joints, dtype=bool)
    mask[[j - 1 for j in joints]] = True
    for circuit in curve.circuits:
        angles = (
            plane.kept_angles(*circuit.sample, projection)
            if plane is not None
            else dict(zip(joints, circuit.sample, strict=True))
        )
        theta = lifted_configuration(angles, projection)
        closed, residual = closed_configurations(mechanism, theta[None, :], mask)
        if len(closed):
            configurations.append(tuple(float(v) for v in closed[0]))
            residuals.append(float(residual[0]))
        else:
            configurations.append(())
            residuals.append(float("nan"))
    seconds = time.process_time() - started
    return ExactCircuits(curve, joints, tuple(configurations), tuple(residuals), seconds), ""
