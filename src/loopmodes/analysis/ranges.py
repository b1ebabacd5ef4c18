"""The real range of every joint along a mode, from continuous runs of configurations.

A run is a sequence of configurations with small steps (a traced branch, or a single
sample). A revolute joint's range is the union of the arcs its runs sweep, as sorted
arcs ``[lo, hi]`` on the circle (lo in [-pi, pi], hi >= lo, possibly beyond pi where the
arc wraps), ``[(-pi, pi)]`` for the whole circle; a prismatic joint's range is the union of
intervals of its values.
"""

from __future__ import annotations

import math

import numpy as np

from loopmodes.tolerance import SAME_ANGLE, WHOLE_CIRCLE_ARCS


def arc_union(arcs) -> tuple[tuple[float, float], ...]:
    """Union of arcs (start, signed length) on the circle, as sorted [lo, hi] arcs."""
    intervals = []
    for start, length in arcs:
        lo = start if length >= 0 else start + length
        lo = math.pi - (math.pi - lo) % (2 * math.pi)  # into (-pi, pi]
        hi = lo + abs(length)
        intervals.append((lo, hi))
        if hi > math.pi:
            intervals.append((lo - 2 * math.pi, hi - 2 * math.pi))
    if not intervals:
        return ()
    intervals.sort()
    merged = [list(intervals[0])]
    for lo, hi in intervals[1:]:
        if lo <= merged[-1][1] + SAME_ANGLE:
            merged[-1][1] = max(merged[-1][1], hi)
        else:
            merged.append([lo, hi])
    clipped = []
    for lo, hi in merged:
        lo, hi = max(lo, -math.pi), min(hi, math.pi)
        if hi >= lo:
            clipped.append([lo, hi])
    if sum(hi - lo for lo, hi in clipped) >= 2 * math.pi - WHOLE_CIRCLE_ARCS:
        return ((-math.pi, math.pi),)
    if (
        len(clipped) > 1
        and clipped[0][0] <= -math.pi + SAME_ANGLE
        and clipped[-1][1] >= math.pi - SAME_ANGLE
    ):
        first = clipped.pop(0)
        clipped[-1][1] = first[1] + 2 * math.pi
    return tuple((float(lo), float(hi)) for lo, hi in clipped)


def interval_union(intervals) -> tuple[tuple[float, float], ...]:
    """Union of real intervals (lo, hi), sorted."""
    ordered = sorted((min(a, b), max(a, b)) for a, b in intervals)
    merged: list[list[float]] = []
    for lo, hi in ordered:
        if merged and lo <= merged[-1][1] + SAME_ANGLE:
            merged[-1][1] = max(merged[-1][1], hi)
        else:
            merged.append([lo, hi])
    return tuple((float(lo), float(hi)) for lo, hi in merged)


def joint_ranges(runs, names, revolute, locked) -> dict[str, tuple[tuple[float, float], ...]]:
    """Range of every joint over continuous runs.

    Parameters
    ----------
    runs : sequence of numpy.ndarray, each shape (N, n)
    names : sequence of str
        Joint variable names.
    revolute : sequence of bool
    locked : mapping of str to float
        Locked joints get the single value ``((v, v),)``.

    Returns
    -------
    dict of str to tuple of (float, float)
    """
    out = {}
    for j, name in enumerate(names):
        if name in locked:
            out[name] = ((locked[name], locked[name]),)
            continue
        if revolute[j]:
            arcs = []
            for run in runs:
                a = run[:-1, j]
                d = np.angle(np.exp(1j * (run[1:, j] - a)))
                arcs += list(zip(a, d, strict=True))
                if len(run) == 1:
                    arcs.append((run[0, j], 0.0))
            out[name] = arc_union(arcs)
        else:
            out[name] = interval_union((run[:, j].min(), run[:, j].max()) for run in runs)
    return out
