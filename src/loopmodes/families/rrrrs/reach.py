"""Does an RRRRS loop close at all? A search that finds a closing configuration or proves
that there is none.

For fixed theta_1, theta_2 and theta_4 the best theta_3 is a rotation about Z_2, and the
smallest loop residual over theta_3 is the distance, in the half-plane (rho, z) of
cylindrical coordinates about Z_2, between S and the sub-chain point (`subchain`)::

    E(theta_1, theta_2, theta_4) = |(rho(w) - rho(l), w_z - l_z)|.

E changes at most by R_1 |d theta_1| + R_2 |d theta_2| + |a_4| |d theta_4|, where
R_1 = dist(S, Z_0) and R_2 = |S| + |O_1| bound the speed of S seen from frame 2 and |a_4|
the speed of the sub-chain point. So on a box of half-widths h the residual is at least
``E(centre) - (R_1 h_1 + R_2 h_2 + |a_4| h_4)``. Boxes whose bound exceeds the tolerance
are discarded; the others are split in eight, and the best box centres of every level are
polished by Newton's method with all four joints free. The search ends with a closing
configuration, with a proof that none exists (every box discarded: the smallest bound is
a certified lower bound of |O_4 - S|), or undecided when its budget is spent.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from loopmodes.families.rrrrs.polish import newton_polish
from loopmodes.families.rrrrs.qme import ChainValues
from loopmodes.families.rrrrs.subchain import frame2_point, subchain_point
from loopmodes.limits import Deadline

MAX_BOXES = 1 << 22
"""Largest number of boxes on one level of the search."""
_BATCH = 1 << 18
_POLISHED = 16  # best box centres polished per level

_MARGIN = 1e-12
"""Relative to the length scale: slack added to the reach bounds."""


@dataclass(frozen=True)
class Reach:
    """Whether the loop closes for some joint angles.

    Attributes
    ----------
    closes : bool or None
        True: a closing configuration was found; False: proved that none exists; None:
        not decided within the budget.
    configuration : numpy.ndarray or None, shape (4,)
        A closing configuration (radians) when ``closes`` is True.
    distance : float
        ``closes`` True: its residual |O_4 - S|; False: a certified lower bound of
        |O_4 - S| over all joint angles; None: the smallest |O_4 - S| found. Length units.
    route : str
        How the answer was reached.
    """

    closes: bool | None
    configuration: np.ndarray | None
    distance: float
    route: str


def search_closure(
    values: ChainValues,
    *,
    tolerance: float,
    length_scale: float,
    deadline: Deadline,
) -> Reach:
    """Branch and bound over (theta_1, theta_2, theta_4) for a closing configuration.

    Parameters
    ----------
    values : ChainValues
        Float values of the chain (`qme.chain_values`).
    tolerance : float
        Absolute closure tolerance, length units: a configuration closes when its
        residual is at most this; "no closure" is claimed only when every residual
        exceeds it.
    length_scale : float
        For the rounding margin of the bounds.
    deadline : Deadline

    Returns
    -------
    Reach
    """
    x, y, z = values.center
    a1, d1, a4 = values.a[0], values.d[0], values.a[3]
    speeds = np.array([np.hypot(x, y), np.sqrt(x * x + y * y + z * z) + np.hypot(a1, d1), abs(a4)])
    margin = _MARGIN * length_scale
    shape = (64, 64, 32)
    half = np.pi / np.array(shape, dtype=float)
    axes = [-np.pi + (2 * np.arange(m) + 1) * h for m, h in zip(shape, half, strict=True)]
    boxes = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")])  # (3, B)
    certified = np.inf
    closest = np.inf
    level = 0
    while True:
        if deadline.expired():
            return _undecided(closest, level, "time budget spent")
        slack = float(speeds @ half) + margin
        kept, best_e, best_boxes = [], [], []
        for start in range(0, boxes.shape[1], _BATCH):
            part = boxes[:, start : start + _BATCH]
            distance, _ = _meridian_distance(values, part)
            lower = distance - slack
            keep = lower <= tolerance
            if (~keep).any():
                certified = min(certified, float(lower[~keep].min()))
            kept.append(part[:, keep])
            order = np.argsort(distance)[:_POLISHED]
            best_e.append(distance[order])
            best_boxes.append(part[:, order])
        best_e = np.concatenate(best_e)
        best_boxes = np.concatenate(best_boxes, axis=1)
        order = np.argsort(best_e)[:_POLISHED]
        found = _polished(values, best_boxes[:, order], tolerance)
        closest = min(closest, float(best_e.min()), found[1])
        if found[0] is not None:
            return Reach(
                closes=True,
                configuration=found[0],
                distance=found[1],
                route=f"found by a branch-and-bound search (level {level})",
            )
        boxes = np.concatenate(kept, axis=1)
        if not boxes.shape[1]:
            return Reach(
                closes=False,
                configuration=None,
                distance=certified,
                route=(
                    f"proved by a branch-and-bound search ({level + 1} levels): "
                    f"|O_4 - S| >= {certified:.3g} for all joint angles"
                ),
            )
        if 8 * boxes.shape[1] > MAX_BOXES:
            return _undecided(closest, level, f"more than {MAX_BOXES} boxes")
        half = half / 2
        offsets = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1], indexing="ij")).reshape(3, 8)
        boxes = (boxes[:, :, None] + (offsets * half[:, None])[:, None, :]).reshape(3, -1)
        level += 1


def _undecided(closest: float, level: int, why: str) -> Reach:
    return Reach(
        closes=None,
        configuration=None,
        distance=closest,
        route=(
            f"undecided: the branch-and-bound search stopped at level {level} ({why}); "
            f"the smallest |O_4 - S| found is {closest:.3g}"
        ),
    )


def _meridian_distance(values: ChainValues, boxes: np.ndarray):
    """E at (theta_1, theta_2, theta_4) = ``boxes`` (3, B), and the best theta_3 (B,)."""
    t1, t2, t4 = boxes
    lx, ly, lz = frame2_point(values, np.cos(t1), np.sin(t1), np.cos(t2), np.sin(t2))
    wx, wy, wz = subchain_point(values, np.cos(t4), np.sin(t4))
    distance = np.hypot(np.hypot(wx, wy) - np.hypot(lx, ly), wz - lz)
    theta3 = np.arctan2(ly, lx) - np.arctan2(wy, wx)
    return distance, theta3


def _polished(values: ChainValues, boxes: np.ndarray, tolerance: float):
    """Newton from box centres, all joints free: (configuration or None, best residual)."""
    if not boxes.shape[1]:
        return None, np.inf
    _, theta3 = _meridian_distance(values, boxes)
    start = np.stack([boxes[0], boxes[1], theta3, boxes[2]])
    theta, residual = newton_polish(values, start, free=(True, True, True, True), iterations=20)
    best = int(np.argmin(residual))
    if residual[best] <= tolerance:
        angles = np.angle(np.exp(1j * theta[:, best]))
        return angles, float(residual[best])
    return None, float(residual[best])
