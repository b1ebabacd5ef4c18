"""Independent computations for tests: hand-written D-H kinematics, random architectures.

Nothing here calls the code under test except to parse a mechanism file."""

from __future__ import annotations

import numpy as np

from loopmodes.mechfile import parse_mechanism


def dh_matrix(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Standard D-H transform Rz(theta) Tz(d) Tx(a) Rx(alpha), written out by hand."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def chain_frames(rows, theta) -> list[np.ndarray]:
    """Frames 0..n of a D-H chain by explicit 4x4 products; rows are (alpha, a, d)."""
    out = [np.eye(4)]
    for (alpha, a, d), t in zip(rows, theta, strict=True):
        out.append(out[-1] @ dh_matrix(t, d, a, alpha))
    return out


def rrrrs_toml(rows, center, name="random") -> str:
    """TOML text of an RRRRS with float rows (alpha, a, d) and centre."""
    lines = [f'name = "{name}"', 'angle_unit = "rad"', ""]
    for alpha, a, d in rows:
        lines += ["[[joints]]", f"alpha = {alpha!r}", f"a = {a!r}", f"d = {d!r}", ""]
    lines += ["[closure]", 'type = "spherical"', f"center = [{', '.join(repr(c) for c in center)}]"]
    return "\n".join(lines)


def random_rrrrs(rng: np.random.Generator, assemblable: bool = True):
    """A random RRRRS; with ``assemblable`` the centre is placed at O_4 of a random pose.

    Returns the mechanism, its rows and the pose used.
    """
    rows = [
        (float(rng.uniform(-np.pi, np.pi)), float(rng.uniform(0.3, 1.5)), float(rng.uniform(-1, 1)))
        for _ in range(4)
    ]
    pose = rng.uniform(-np.pi, np.pi, size=4)
    center = chain_frames(rows, pose)[-1][:3, 3] if assemblable else rng.normal(size=3)
    mech = parse_mechanism(rrrrs_toml(rows, [float(c) for c in center]), source="random.toml")
    return mech, rows, pose
