"""Joint values as text: a joint variable's symbol (``θ2``), a value with its unit
(``θ2 = -90.0°``, ``d3 = 0.5``), angles as degrees in (-180, 180], and where an angle on
the +-180 seam of an axis is marked.
"""

from __future__ import annotations

import numpy as np

from loopmodes.kinematics.joint_space import wrap_angle


def joint_symbol(name: str) -> str:
    """A joint variable's name as shown: ``"theta2"`` -> ``"θ2"``, ``"d3"`` -> ``"d3"``."""
    return name.replace("theta", "θ")


def joint_value_text(name: str, value: float) -> str:
    """``"θ2 = -90.0°"`` (revolute, degrees in (-180, 180]) or ``"d3 = 0.5"``."""
    if name.startswith("theta"):
        return f"{joint_symbol(name)} = {degrees_wrapped(value):.1f}°"
    return f"{name} = {value:.4g}"


def degrees_wrapped(value) -> np.ndarray | float:
    """Radians as degrees in (-180, 180], rounded to 1e-9 (no -0.0, no -180)."""
    deg = np.round(np.degrees(wrap_angle(value)), 9) + 0.0
    deg = np.where(deg <= -180.0, deg + 360.0, deg)
    return float(deg) if np.ndim(deg) == 0 else deg


SEAM = 1e-3
"""Degrees from +-180 within which a marked angle is drawn at both ends of the axis."""


def seam_copies(degrees: float) -> list[float]:
    """Where to mark an angle (degrees in (-180, 180]) on an axis from -180 to 180: at
    both ends when it lies on the seam (a curve passing there may be drawn at either)."""
    if abs(abs(degrees) - 180.0) < SEAM:
        return [180.0, -180.0]
    return [degrees]
