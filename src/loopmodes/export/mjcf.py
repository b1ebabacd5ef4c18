"""MuJoCo MJCF of a single-loop mechanism: a chain of bodies closed by an equality.

Body ``link{i}`` carries D-H frame i: its joint ``joint{i}`` acts along Z_{i-1} (through
O_{i-1}, written in frame i): a hinge for a revolute joint (``qpos[i-1]`` is theta_i in
radians), a slide for a prismatic one (``qpos[i-1]`` is d_i in length units). The loop is
closed by the closure's equality:

- spherical: ``<connect body1="link{n}" body2="world" anchor="0 0 0"/>`` at the centre
  of the spherical joint, O_n = S (3 conditions);
- rigid: ``<weld body1="link{n}" body2="world" relpose="0 0 0 1 0 0 0"/>``, frame n held
  on the base frame (T_1 ... T_n = I, 6 conditions; a single connect would leave the
  last link free to turn about O_n).

MuJoCo fixes the equality's anchor on ``body2`` from the model's reference configuration
qpos0, and bodies are placed in the file at that configuration: the bodies are written at
a closing configuration (``reference``) and every joint's ``ref`` is its value there.
Geoms are the primitives of `loopmodes.geometry.solid` (visual only: no contacts), their mass
from the default density (1000 per cubic length unit). The equality is made stiff (time
constant two time steps, impedance 0.9999), so that a simulation stays on the loop: under
gravity the loop residual stays near 1e-5 of the length scale over a simulated second.

Nothing here imports MuJoCo; the file is plain XML.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np

from loopmodes.geometry.solid import Box, Cylinder, SolidExtent, SolidStyle, Sphere, solid_parts
from loopmodes.kinematics.forward import dh_transforms, frames, loop_residual
from loopmodes.kinematics.projection import project_to_loop
from loopmodes.model.mechanism import Mechanism
from loopmodes.tolerance import NEAR_CLOSURE

"""Largest loop residual of a configuration given for export, relative to the length scale."""

Keyframes = Mapping[str, np.ndarray] | Iterable[tuple[str, np.ndarray]]


def mjcf_string(
    mechanism: Mechanism,
    keyframes: Keyframes | None = None,
    *,
    reference: np.ndarray | None = None,
    style: SolidStyle | None = None,
    timestep: float = 0.001,
    gravity: bool = True,
    damping: float = 0.0,
    tolerance: float = NEAR_CLOSURE,
) -> str:
    """MJCF text of the mechanism.

    Parameters
    ----------
    mechanism : Mechanism
        A chain of revolute and prismatic joints, closed by a spherical joint or rigidly.
    keyframes : mapping of str to array_like, or iterable of (name, array_like), optional
        Named closing configurations, each of shape (n,) (radians; length units at
        prismatic joints); written as
        ``<key name=... qpos=...>``. Each must close the loop to ``tolerance``; it is
        then polished to rounding error by Newton steps on the loop equations (`polish`).
    reference : array_like, shape (n,), optional
        Closing configuration at which the bodies are placed (MuJoCo's qpos0). Default:
        the first keyframe, else (an RRRRS) a configuration found by `loopmodes.solve`.
    style : SolidStyle, optional
        Proportions and colours of the geoms.
    timestep : float
        Simulation time step, seconds.
    gravity : bool
        Gravity along -Z_0 (9.81, length units per second squared) or none.
    damping : float
        Viscous damping of every hinge, torque per radian per second.
    tolerance : float
        Largest loop residual accepted for a keyframe or the reference, relative to the
        mechanism's length scale.

    Returns
    -------
    str
        The XML document.

    Raises
    ------
    ValueError
        If a configuration has the wrong shape, does not close the loop, or two
        keyframes share a name.
    """
    dh = mechanism.dh
    n = dh.n
    scale = mechanism.length_scale
    keys = _keyframes(mechanism, keyframes, tolerance)
    if reference is not None:
        theta_ref = _closing(mechanism, reference, tolerance, "reference")
    elif keys:
        theta_ref = keys[0][1]
    else:
        theta_ref = _default_reference(mechanism, tolerance)

    root = ET.Element("mujoco", model=mechanism.name)
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(
        root,
        "option",
        timestep=_num(timestep),
        gravity=_vec((0.0, 0.0, -9.81 if gravity else 0.0)),
        integrator="implicitfast",
    )
    poses = frames(dh, theta_ref)
    middle = poses[:, :3, 3].mean(axis=0)
    ET.SubElement(root, "statistic", center=_vec(middle), extent=_num(2.0 * scale))
    default = ET.SubElement(root, "default")
    ET.SubElement(default, "geom", contype="0", conaffinity="0", group="1")
    ET.SubElement(default, "joint", type="hinge", damping=_num(damping))
    ET.SubElement(
        default,
        "equality",
        # Stiff loop closure: time constant at MuJoCo's least (two steps), impedance ~1.
        solref=_vec((2.0 * timestep, 1.0)),
        solimp=_vec((0.9999, 0.9999, 0.001 * scale, 0.5, 2.0)),
    )

    world = ET.SubElement(root, "worldbody")
    ET.SubElement(
        world,
        "light",
        name="key",
        pos=_vec(middle + np.array([0.0, -2.0, 3.0]) * scale),
        dir=_vec((0.0, 2.0, -3.0)),
        directional="true",
    )
    shown = np.array([theta_ref, *(theta for _, theta in keys)])
    parts = solid_parts(mechanism, style, extent=SolidExtent.of(mechanism, shown))
    by_body: dict[int, list] = {}
    for part in parts:
        by_body.setdefault(part.body, []).append(part)
    _geoms(world, by_body.get(0, []))
    local = dh_transforms(dh, theta_ref)
    parent = world
    for i in range(1, n + 1):
        pose = local[i - 1]
        body = ET.SubElement(
            parent, "body", name=f"link{i}", pos=_vec(pose[:3, 3]), quat=_vec(_quat(pose[:3, :3]))
        )
        a, d = dh.a[i - 1], dh.d[i - 1]
        p, q = dh.cos_alpha[i - 1], dh.sin_alpha[i - 1]
        revolute = bool(dh.revolute[i - 1])
        if not revolute:
            d = theta_ref[i - 1]  # the joint's variable
        attributes = {
            "name": f"joint{i}",
            "pos": _vec((-a, -d * q, -d * p)),  # O_{i-1} in frame i
            "axis": _vec((0.0, q, p)),  # Z_{i-1} in frame i
            "ref": _num(theta_ref[i - 1]),
        }
        if not revolute:
            attributes["type"] = "slide"
        ET.SubElement(body, "joint", **attributes)
        _geoms(body, by_body.get(i, []))
        parent = body
    eq = ET.SubElement(root, "equality")
    if dh.closure.type == "spherical":
        ET.SubElement(
            eq, "connect", name="spherical", body1=f"link{n}", body2="world", anchor="0 0 0"
        )
    else:  # frame n is the base frame: weld it there, all six conditions
        ET.SubElement(
            eq, "weld", name="rigid", body1=f"link{n}", body2="world", relpose="0 0 0 1 0 0 0"
        )
    if keys:
        kf = ET.SubElement(root, "keyframe")
        for name, theta in keys:
            ET.SubElement(kf, "key", name=name, qpos=_vec(theta))
    ET.indent(root)
    variables = ", ".join(mechanism.variable_names)
    header = (
        f"<!-- {mechanism.title or mechanism.name}: exported by loopmodes. "
        f"qpos = D-H joint variables {variables} (radians, length units for d); "
        f"bodies placed at qpos0 = ({', '.join(f'{v:.6g}' for v in theta_ref)}). -->\n"
    )
    return header + ET.tostring(root, encoding="unicode") + "\n"


def write_mjcf(
    mechanism: Mechanism,
    path: str | Path,
    keyframes: Keyframes | None = None,
    **options: object,
) -> Path:
    """Write the MJCF of the mechanism (see `mjcf_string` for the options).

    Parameters
    ----------
    mechanism : Mechanism
    path : str or pathlib.Path
        Output ``.xml`` file; parent directories are created.
    keyframes : mapping or iterable of (name, array_like), optional
        Named closing configurations, radians.
    **options
        Keyword arguments of `mjcf_string`.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(mjcf_string(mechanism, keyframes, **options), encoding="utf-8")
    return path


def polish(mechanism: Mechanism, theta: np.ndarray, iterations: int = 30) -> np.ndarray:
    """A nearly closing configuration projected onto the loop to rounding error.

    Parameters
    ----------
    mechanism : Mechanism
    theta : array_like, shape (n,)
        Joint variables.
    iterations : int
        At most this many minimum-norm Newton steps
        (`loopmodes.kinematics.projection.project_to_loop`).

    Returns
    -------
    numpy.ndarray, shape (n,)
    """
    goal = 4.0 * np.finfo(float).eps
    return np.array(project_to_loop(mechanism, theta, iterations=iterations, goal=goal).theta[0])


def _keyframes(
    mechanism: Mechanism, keyframes: Keyframes | None, tolerance: float
) -> list[tuple[str, np.ndarray]]:
    if keyframes is None:
        return []
    items = list(keyframes.items()) if isinstance(keyframes, Mapping) else list(keyframes)
    out, seen = [], set()
    for name, theta in items:
        name = str(name)
        if not name or name in seen:
            raise ValueError(f"keyframe names must be unique and not empty, got {name!r}")
        seen.add(name)
        out.append((name, _closing(mechanism, theta, tolerance, f"keyframe {name!r}")))
    return out


def _closing(mechanism: Mechanism, theta, tolerance: float, what: str) -> np.ndarray:
    n = mechanism.dh.n
    theta = np.asarray(theta, dtype=float)
    if theta.shape != (n,):
        raise ValueError(f"{what}: expected joint values of shape ({n},), got {theta.shape}")
    limit = tolerance * mechanism.length_scale
    residual = float(loop_residual(mechanism, theta))
    if not residual <= limit:
        raise ValueError(
            f"{what} does not close the loop: residual {residual:.3g} > {limit:.3g} (length units)"
        )
    return polish(mechanism, theta)


def _default_reference(mechanism: Mechanism, tolerance: float) -> np.ndarray:
    from loopmodes.analysis.family import family_of

    family = family_of(mechanism)
    grid = np.linspace(-np.pi, np.pi, 37)
    name = mechanism.variable_names[0]
    solutions = family.solve(mechanism, {name: grid}) if family is not None else None
    if solutions is None:  # no fast solver for this loop
        raise ValueError(
            f"no closing configuration of {mechanism.name!r} to place the bodies: "
            "give reference= or a keyframe"
        )
    for k in range(len(grid)):
        configs = solutions.configurations(k)
        if len(configs):
            return _closing(mechanism, configs[0], tolerance, "reference")
    raise ValueError(
        f"no closing configuration of {mechanism.name!r} found to place the bodies; "
        "give reference= or a keyframe"
    )


def _geoms(body: ET.Element, parts: list) -> None:
    for part in parts:
        rgba = _vec(part.color)
        for k, prim in enumerate(part.primitives):
            name = f"{part.name}.{k}"
            if isinstance(prim, Cylinder):
                ET.SubElement(
                    body,
                    "geom",
                    name=name,
                    type="cylinder",
                    fromto=_vec((*prim.p0, *prim.p1)),
                    size=_num(prim.radius),
                    rgba=rgba,
                )
            elif isinstance(prim, Sphere):
                ET.SubElement(
                    body,
                    "geom",
                    name=name,
                    type="sphere",
                    pos=_vec(prim.center),
                    size=_num(prim.radius),
                    rgba=rgba,
                )
            elif isinstance(prim, Box):
                ET.SubElement(
                    body,
                    "geom",
                    name=name,
                    type="box",
                    pos=_vec(prim.center),
                    quat=_vec(_quat(prim.rotation)),
                    size=_vec(prim.half_extents),
                    rgba=rgba,
                )


def _quat(rot: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method)."""
    m = np.asarray(rot, dtype=float)
    tr = np.trace(m)
    cases = [tr, m[0, 0], m[1, 1], m[2, 2]]
    k = int(np.argmax(cases))
    if k == 0:
        s = 2.0 * math.sqrt(1.0 + tr)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif k == 1:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif k == 2:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
    q = np.array(q)
    return q / np.linalg.norm(q) * (1.0 if q[0] >= 0 else -1.0)


def _num(x: float) -> str:
    x = float(x)
    return repr(x + 0.0) if x != 0 else "0"


def _vec(values) -> str:
    return " ".join(_num(v) for v in np.asarray(values, dtype=float).ravel())
