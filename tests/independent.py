"""Independent computations for tests: hand-written D-H kinematics, random architectures.

Nothing here calls the code under test except to parse a mechanism file."""

from __future__ import annotations

import numpy as np

from loopmodes.model.mechfile import parse_mechanism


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


def dh_matrices(theta: np.ndarray, d: float, a: float, alpha: float) -> np.ndarray:
    """`dh_matrix` batched over theta of shape (N,): shape (N, 4, 4)."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    out = np.zeros((len(theta), 4, 4))
    out[:, 0] = np.stack([ct, -st * ca, st * sa, a * ct], axis=1)
    out[:, 1] = np.stack([st, ct * ca, -ct * sa, a * st], axis=1)
    out[:, 2, 1:] = [sa, ca, d]
    out[:, 3, 3] = 1.0
    return out


def end_points(rows, theta: np.ndarray) -> np.ndarray:
    """O_n for a batch of configurations (N, n) by explicit 4x4 products: (N, 3)."""
    pose = np.broadcast_to(np.eye(4), (len(theta), 4, 4))
    for k, (alpha, a, d) in enumerate(rows):
        pose = pose @ dh_matrices(theta[:, k], d, a, alpha)
    return pose[:, :3, 3]


def newton_multistart(rows, center, theta1: float, starts: int, rng) -> np.ndarray:
    """All solutions (theta2, theta3, theta4) of O_4 = S at fixed theta1 found by damped
    Gauss-Newton from random starts, deduplicated: shape (k, 4) with theta1 first."""
    x = rng.uniform(-np.pi, np.pi, size=(starts, 3))
    h = 1e-7
    for _ in range(40):
        full = np.column_stack([np.full(starts, theta1), x])
        f = end_points(rows, full) - center
        jac = np.empty((starts, 3, 3))
        for j in range(3):
            shifted = full.copy()
            shifted[:, j + 1] += h
            jac[:, :, j] = (end_points(rows, shifted) - center - f) / h
        jt = np.transpose(jac, (0, 2, 1))
        lhs = jt @ jac + 1e-12 * np.eye(3)
        dx = np.linalg.solve(lhs, -(jt @ f[..., None]))[..., 0]
        norm = np.linalg.norm(dx, axis=1, keepdims=True)
        x = x + dx * np.minimum(1.0, 0.5 / np.maximum(norm, 1e-300))
    full = np.column_stack([np.full(starts, theta1), x])
    residual = np.linalg.norm(end_points(rows, full) - center, axis=1)
    good = full[residual < 1e-11]
    good = np.angle(np.exp(1j * good))
    distinct: list[np.ndarray] = []
    for q in good:
        if all(np.abs(np.angle(np.exp(1j * (q - p)))).max() > 1e-5 for p in distinct):
            distinct.append(q)
    return np.array(distinct).reshape(-1, 4)


# ----- near-degenerate families and a batched multistart solver -----------------------
DEGENERATE_FAMILIES = ("alpha3->0", "alpha3->pi", "a3->0", "theta2->pi", "scaled")
"""Families of `degenerate_rrrrs`: the value is alpha_3, pi - alpha_3, a_3, pi - theta_2
(of the pose the centre is built from) or the factor all lengths are multiplied by."""


def degenerate_rrrrs(rng: np.random.Generator, family: str, value: float):
    """Random rows (alpha, a, d) and pose of a near-degenerate RRRRS of one family.

    Returns
    -------
    rows : list of 4 (alpha, a, d) float tuples
    pose : numpy.ndarray, shape (4,)
        Joint angles whose end point is the centre S.
    center : numpy.ndarray, shape (3,)
    """
    rows = [
        [float(rng.uniform(-np.pi, np.pi)), float(rng.uniform(0.3, 1.5)), float(rng.uniform(-1, 1))]
        for _ in range(4)
    ]
    pose = rng.uniform(-np.pi, np.pi, size=4)
    sign = float(rng.choice([-1.0, 1.0]))
    if family == "alpha3->0":
        rows[2][0] = sign * value
    elif family == "alpha3->pi":
        rows[2][0] = sign * (np.pi - value)
    elif family == "a3->0":
        rows[2][1] = sign * value
    elif family == "theta2->pi":
        pose[1] = np.pi - sign * value
    elif family == "scaled":
        for row in rows:
            row[1] *= value
            row[2] *= value
    else:
        raise ValueError(f"unknown family {family!r}")
    rows = [tuple(float(x) for x in row) for row in rows]
    center = chain_frames(rows, pose)[-1][:3, 3]
    return rows, pose, center


def _frames_batch(params: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """Frames 0..4 for B chains at once: params (B, 4, 3) rows (alpha, a, d), theta (B, 4)."""
    b = len(theta)
    out = np.empty((b, 5, 4, 4))
    out[:, 0] = np.eye(4)
    for k in range(4):
        alpha, a, d = params[:, k, 0], params[:, k, 1], params[:, k, 2]
        ct, st = np.cos(theta[:, k]), np.sin(theta[:, k])
        ca, sa = np.cos(alpha), np.sin(alpha)
        m = np.zeros((b, 4, 4))
        m[:, 0] = np.stack([ct, -st * ca, st * sa, a * ct], axis=1)
        m[:, 1] = np.stack([st, ct * ca, -ct * sa, a * st], axis=1)
        m[:, 2, 1], m[:, 2, 2], m[:, 2, 3] = sa, ca, d
        m[:, 3, 3] = 1.0
        out[:, k + 1] = out[:, k] @ m
    return out


def multistart_batch(problems, starts: int, rng: np.random.Generator, iterations: int = 40):
    """All configurations at fixed theta_1 of many RRRRS at once, by damped Gauss-Newton
    from random starts (analytic Jacobian z_{i-1} x (O_4 - O_{i-1})), deduplicated.

    Parameters
    ----------
    problems : sequence of (rows, center, theta1)
    starts : int
        Random starts per problem.

    Returns
    -------
    list of numpy.ndarray, shape (k, 4)
        Per problem, the distinct configurations (theta_1 first) with residual below
        1e-11 times the problem's length scale.
    """
    params = np.array([rows for rows, _, _ in problems], dtype=float)  # (P, 4, 3)
    centers = np.array([c for _, c, _ in problems], dtype=float)
    theta1 = np.array([t for _, _, t in problems], dtype=float)
    scale = np.maximum(np.abs(params[:, :, 1:]).max(axis=(1, 2)), np.linalg.norm(centers, axis=1))
    count = len(problems)
    p = np.repeat(params, starts, axis=0)
    target = np.repeat(centers, starts, axis=0)
    x = np.column_stack(
        [np.repeat(theta1, starts), rng.uniform(-np.pi, np.pi, size=(count * starts, 3))]
    )
    for _ in range(iterations):
        frames = _frames_batch(p, x)
        end = frames[:, 4, :3, 3]
        f = end - target
        jac = np.stack(
            [np.cross(frames[:, k, :3, 2], end - frames[:, k, :3, 3]) for k in (1, 2, 3)], axis=2
        )
        jt = np.transpose(jac, (0, 2, 1))
        lhs = jt @ jac + 1e-12 * np.repeat(scale, starts)[:, None, None] ** 2 * np.eye(3)
        dx = np.linalg.solve(lhs, -(jt @ f[..., None]))[..., 0]
        norm = np.linalg.norm(dx, axis=1, keepdims=True)
        x[:, 1:] += dx * np.minimum(1.0, 0.5 / np.maximum(norm, 1e-300))
    residual = np.linalg.norm(_frames_batch(p, x)[:, 4, :3, 3] - target, axis=1)
    x = np.angle(np.exp(1j * x))
    out = []
    for k in range(count):
        rows = slice(k * starts, (k + 1) * starts)
        good = x[rows][residual[rows] < 1e-11 * scale[k]]
        distinct: list[np.ndarray] = []
        for q in good:
            if all(np.abs(np.angle(np.exp(1j * (q - d)))).max() > 1e-5 for d in distinct):
                distinct.append(q)
        out.append(np.array(distinct).reshape(-1, 4))
    return out


# ----- the QME as an exact polynomial, and its absolute factors -------------------------
def rrrrs_qme_polynomial(rows, center):
    """The QME of an RRRRS as an exact polynomial in u = tan(theta1/2), T = tan(theta2/2).

    The derivation of `test_qme.hand_qme`, written out in SymPy: l = S - O_2 in frame 2
    (frames by Rz(theta) Tz(d) Tx(a) Rx(alpha)); the sub-chain beyond joint 2 reaches l
    iff K1 = l_z - d3 - p3 d4 = a4 q3 s4 and K2 = (|l|^2 - 2 d3 l_z + d3^2 - a3^2 - a4^2
    - d4^2) / 2 = a3 a4 c4, so (a3 K1)^2 + (q3 K2)^2 - (a3 a4 q3)^2 = 0. Reduced with
    c_i^2 + s_i^2 = 1, then c = (1 - t^2) / (1 + t^2), s = 2 t / (1 + t^2) and cleared of
    the denominators (1 + u^2)^m (1 + T^2)^n, m and n the degrees in (c_i, s_i).

    Parameters
    ----------
    rows : four (cos alpha_i, sin alpha_i, a_i, d_i), exact SymPy numbers
    center : (x, y, z), exact

    Returns
    -------
    expr : sympy.Expr
        A polynomial in the symbols ``u`` and ``T``.
    degrees : (int, int)
        (2 m, 2 n): its bidegree as a curve on the torus; a degree in u (T) below 2 m
        (2 n) means that the line theta1 = pi (theta2 = pi) lies on the curve.
    """
    import sympy as sp

    c1, s1, c2, s2, u, t = sp.symbols("c1 s1 c2 s2 u T")

    def rz(c, s):
        return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])

    def rx(c, s):
        return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])

    (p1, q1, a1, d1), (p2, q2, a2, d2), (p3, q3, a3, d3), (_, _, a4, d4) = rows
    frame1 = rz(c1, s1) * rx(p1, q1)
    near = frame1.T * (sp.Matrix(center) - sp.Matrix([a1 * c1, a1 * s1, d1]))  # x~, y~, z~
    ell = (rz(c2, s2) * rx(p2, q2)).T * (near - sp.Matrix([a2 * c2, a2 * s2, d2]))
    k1 = ell[2] - d3 - p3 * d4
    k2 = ((ell.T * ell)[0] - 2 * d3 * ell[2] + d3**2 - a3**2 - a4**2 - d4**2) / 2
    qme = sp.expand((a3 * k1) ** 2 + (q3 * k2) ** 2 - (a3 * a4 * q3) ** 2)
    qme = sp.reduced(qme, [s1**2 + c1**2 - 1, s2**2 + c2**2 - 1], s1, s2, c1, c2)[1]
    poly = sp.Poly(qme, c1, s1, c2, s2)
    m = max(i + j for i, j, _, _ in poly.monoms())
    n = max(k + l_ for _, _, k, l_ in poly.monoms())
    out = sum(
        coeff
        * (1 - u**2) ** i * (2 * u) ** j * (1 + u**2) ** (m - i - j)
        * (1 - t**2) ** k * (2 * t) ** l_ * (1 + t**2) ** (n - k - l_)
        for (i, j, k, l_), coeff in poly.terms()
    )  # fmt: skip
    return sp.expand(out), (2 * m, 2 * n)


def absolute_factor_count(expr, binary, timeout: float = 120.0) -> int:
    """The number of absolutely irreducible factors (over the complex numbers) of a
    polynomial in u, T whose coefficients lie in Q(sqrt 2), by Singular's absFactorize
    (absfact.lib), run here directly on the binary.

    absFactorize works over Q: a polynomial f with sqrt(2) in its coefficients is given as
    its norm f(sqrt 2) f(-sqrt 2), whose absolute factors are those of f and of its
    conjugate; they are distinct when every multiplicity is 1 (checked), so f has half of
    them.
    """
    import subprocess

    import sympy as sp

    root = sp.sqrt(2)
    irrational = expr.has(root)
    norm = sp.expand(expr * expr.subs(root, -root)) if irrational else sp.expand(expr)
    u, t = sp.symbols("u T")
    poly = sp.Poly(norm, u, t, domain="QQ")
    scale = sp.ilcm(*[c.q for c in poly.coeffs()])
    text = str(sp.expand(poly.as_expr() * scale)).replace("**", "^")
    script = "\n".join(
        [
            'LIB "absfact.lib";',
            "ring R=0,(u,T),dp;",
            f"poly f={text};",
            "def A=absFactorize(f);",
            "setring A;",
            'print("@@count " + string(absolute_factors[4]));',
            'print("@@mult " + string(absolute_factors[2]));',
            "quit;",
        ]
    )
    run = subprocess.run(
        [str(binary), "-q", "--no-warn"], input=script, capture_output=True, text=True,
        timeout=timeout, check=True,
    )  # fmt: skip
    lines = {line.split()[0]: line.split(None, 1)[1] for line in run.stdout.splitlines()
             if line.startswith("@@")}  # fmt: skip
    count = int(lines["@@count"])
    multiplicities = [int(x) for x in lines["@@mult"].split(",")]
    if not irrational:
        return count
    if any(k != 1 for k in multiplicities[1:]) or count % 2:
        raise ValueError(f"f and its conjugate share a factor: {lines}")
    return count // 2


def qme_curve_components(rows, center, binary) -> int:
    """The number of complex components of the QME curve of an RRRRS: the absolute
    factors of `rrrrs_qme_polynomial` (Singular's absFactorize), after checking that the
    polynomial has its full bidegree (else a line theta1 = pi or theta2 = pi would be a
    further component, not seen in the affine polynomial)."""
    import sympy as sp

    f, (m, n) = rrrrs_qme_polynomial(rows, center)
    poly = sp.Poly(f, *sp.symbols("u T"))
    if (poly.degree(0), poly.degree(1)) != (m, n):
        raise ValueError(f"bidegree {(poly.degree(0), poly.degree(1))} below {(m, n)}")
    return absolute_factor_count(f, binary)


def least_squares_configurations(residual, n: int, count: int, seed: int = 0):
    """Zeros of ``residual`` (a function of n joint angles) by least squares from random
    starts, with the rank of its Jacobian there (central differences).

    Returns
    -------
    list of (numpy.ndarray of shape (n,), int)
        At most ``count`` zeros (residual below 1e-10) and their Jacobian ranks.
    """
    from scipy.optimize import least_squares

    rng = np.random.default_rng(seed)
    tight = {"xtol": 1e-15, "ftol": 1e-15, "gtol": 1e-15}
    found = []
    for _ in range(20 * count):
        fit = least_squares(residual, rng.uniform(-np.pi, np.pi, n), **tight)
        if np.abs(residual(fit.x)).max() < 1e-10:
            step = 1e-6
            jac = np.array([(residual(fit.x + step * e) - residual(fit.x - step * e)) / (2 * step)
                            for e in np.eye(n)]).T  # fmt: skip
            found.append((fit.x, int(np.linalg.matrix_rank(jac, tol=1e-6))))
        if len(found) >= count:
            break
    return found
