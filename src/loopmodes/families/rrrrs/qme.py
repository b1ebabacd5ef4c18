"""The quartic motion equation (QME) of an RRRRS loop, as in Ruggiu & Kong (2018).

With theta_1 as input, Equations (4)-(10) of the paper eliminate theta_3 and theta_4 and
leave a quartic in T = tan(theta_2 / 2)::

    phi_4 T^4 + phi_3 T^3 + phi_2 T^2 + phi_1 T + phi_0 = 0.

The formulas are written once, on plain arithmetic, so that the same code evaluates them
on NumPy arrays (batched theta_1) and on SymPy expressions (exact polynomials in
u = tan(theta_1 / 2)). The intermediate "reduced forms" K1, K2 are the two equations of
Equation (5) after eliminating theta_3, each affine in (cos theta_2, sin theta_2)::

    K1(theta_2) = a_4 q_3 sin(theta_4)        (from l_3 = r_3, Equation (6) / a_3)
    K2(theta_2) = a_3 a_4 cos(theta_4)        (from |l|^2 = |r|^2, Equation (7) / q_3)

so that Equation (8) reads (a_3 K1)^2 + (q_3 K2)^2 = (a_3 a_4 q_3)^2.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp
from numpy.typing import ArrayLike

from loopmodes.errors import InputError
from loopmodes.model.mechanism import Mechanism


@dataclass(frozen=True)
class ChainValues:
    """The D-H values the QME needs, as floats or as exact SymPy numbers.

    Attributes
    ----------
    a, d, p, q : tuple of 4 values
        a_i, d_i, p_i = cos(alpha_i), q_i = sin(alpha_i) for i = 1..4 (index 0..3).
    center : tuple of 3 values
        (x, y, z) of S in the base frame.
    """

    a: tuple
    d: tuple
    p: tuple
    q: tuple
    center: tuple


@dataclass(frozen=True)
class ReducedForms:
    """K1 and K2 of the module docstring: ``K = k0 + kc cos(theta_2) + ks sin(theta_2)``.

    Each attribute has the shape of theta_1 (or is an exact expression).
    """

    k1_0: object
    k1_c: object
    k1_s: object
    k2_0: object
    k2_c: object
    k2_s: object


def chain_values(mechanism: Mechanism, *, exact: bool = False) -> ChainValues:
    """Collect the values of an RRRRS chain for the QME formulas.

    Raises
    ------
    InputError
        If the mechanism is not four revolute joints closed by a spherical joint.
    """
    check_rrrrs(mechanism)
    if exact:
        rows = mechanism.exact_joints()
        return ChainValues(
            a=tuple(j.a for j in rows),
            d=tuple(j.d for j in rows),
            p=tuple(sp.cos(j.alpha) for j in rows),
            q=tuple(sp.sin(j.alpha) for j in rows),
            center=mechanism.exact_center(),
        )
    dh = mechanism.dh
    return ChainValues(
        a=tuple(dh.a),
        d=tuple(dh.d),
        p=tuple(dh.cos_alpha),
        q=tuple(dh.sin_alpha),
        center=tuple(dh.center),
    )


def is_rrrrs(mechanism: Mechanism) -> bool:
    """Four revolute joints closed by a spherical joint: the family of this method."""
    return (
        mechanism.n_joints == 4
        and mechanism.dh.all_revolute
        and mechanism.closure.type == "spherical"
    )


def qme_applies(mechanism: Mechanism) -> bool:
    """An RRRRS without an idle joint (`qme_degeneracy`): the paper's QME method, the
    RRRRS solver and the structured route treat it."""
    return is_rrrrs(mechanism) and qme_degeneracy(mechanism) is None


def check_rrrrs(mechanism: Mechanism) -> None:
    """Raise `InputError` unless the mechanism is an RRRRS the QME method can treat."""
    if not is_rrrrs(mechanism):
        kinds = "".join("R" if r else "P" for r in mechanism.dh.revolute)
        closure = mechanism.closure.type
        raise InputError(
            "the quartic motion equation needs an RRRRS loop, exactly 4 revolute joints "
            f"closed by a spherical joint; this mechanism is {kinds} with a {closure} "
            "closure (loopmodes.solve and loopmodes.find_modes treat any loop)",
            source=mechanism.source,
            field="joints" if mechanism.n_joints != 4 or "P" in kinds else "closure.type",
        )
    degenerate = qme_degeneracy(mechanism)
    if degenerate is not None:
        reason, field = degenerate
        raise InputError(
            f"{reason}: the quartic motion equation does not apply (loopmodes.solve "
            "answers with the general solver, loopmodes.find_modes with the general core)",
            source=mechanism.source,
            field=field,
        )


def qme_degeneracy(mechanism: Mechanism) -> tuple[str, str] | None:
    """Why the QME method cannot treat an RRRRS (the loop has an idle joint), or None.

    Returns
    -------
    (reason, field) or None
        ``field`` names the file field, e.g. ``"joints[4].a"``.
    """
    dh = mechanism.dh
    if dh.a[3] == 0:
        return (
            "a_4 = 0 puts the spherical joint on the axis of joint 4, so joint 4 turns "
            "without moving it (an idle joint)",
            "joints[4].a",
        )
    if dh.a[2] == 0 and dh.sin_alpha[2] == 0:
        return (
            "a_3 = 0 and sin(alpha_3) = 0 make the axes of joints 3 and 4 coincide, so only "
            "theta_3 + theta_4 matters (one idle combination)",
            "joints[3]",
        )
    return None


def s_in_frame1(v: ChainValues, c1, s1):
    """Equation (4): coordinates (x~, y~, z~) of S relative to O_1, in frame 1."""
    x, y, z = v.center
    p1, q1, a1, d1 = v.p[0], v.q[0], v.a[0], v.d[0]
    xt = x * c1 + y * s1 - a1
    yt = (-x * s1 + y * c1) * p1 + (z - d1) * q1
    zt = (x * s1 - y * c1) * q1 + (z - d1) * p1
    return xt, yt, zt


def reduced_forms(v: ChainValues, c1, s1) -> ReducedForms:
    """K1 and K2 as affine functions of (cos theta_2, sin theta_2), for given theta_1.

    K1 is Equation (6) divided by a_3 (the paper's A'/a_3) and K2 is Equation (7)
    divided by q_3 (B'/q_3), so they stay defined when a_3 = 0 or q_3 = 0.
    """
    xt, yt, zt = s_in_frame1(v, c1, s1)
    a2, d2, d3, d4 = v.a[1], v.d[1], v.d[2], v.d[3]
    a3, a4 = v.a[2], v.a[3]
    p2, q2, p3 = v.p[1], v.q[1], v.p[2]
    big_a = p2 * (zt - d2) - d3 - d4 * p3
    big_b = (
        (xt * xt + yt * yt + zt * zt + a2 * a2 + d2 * d2 + d3 * d3 - a4 * a4 - a3 * a3 - d4 * d4)
        / 2
        - zt * d2
        - zt * d3 * p2
        + d2 * d3 * p2
    )
    return ReducedForms(
        k1_0=big_a,
        k1_c=-q2 * yt,
        k1_s=q2 * xt,
        k2_0=big_b,
        k2_c=d3 * q2 * yt - a2 * xt,
        k2_s=-(a2 * yt + d3 * q2 * xt),
    )


def trig_coefficients(v: ChainValues, forms: ReducedForms):
    """Equation (9): ``(zeta, beta_0, ..., beta_4)`` of
    ``beta_0 s^2 + beta_1 c^2 + beta_2 c s + beta_3 s + beta_4 c + zeta = 0``."""
    a3, a4, q3 = v.a[2], v.a[3], v.q[2]
    e0, e1 = a3 * forms.k1_s, a3 * forms.k1_c
    l0, l1 = q3 * forms.k2_s, q3 * forms.k2_c
    a_t, b_t = a3 * forms.k1_0, q3 * forms.k2_0
    alpha = a3 * a4 * q3
    zeta = a_t * a_t + b_t * b_t - alpha * alpha
    beta0 = e0 * e0 + l0 * l0
    beta1 = e1 * e1 + l1 * l1
    beta2 = 2 * (e0 * e1 + l0 * l1)
    beta3 = 2 * (e0 * a_t + l0 * b_t)
    beta4 = 2 * (e1 * a_t + l1 * b_t)
    return zeta, beta0, beta1, beta2, beta3, beta4


def quartic_from_trig(zeta, beta0, beta1, beta2, beta3, beta4):
    """Equation (10): ``(phi_0, ..., phi_4)`` from the trigonometric coefficients."""
    return (
        zeta + beta1 + beta4,
        2 * (beta2 + beta3),
        2 * (zeta + 2 * beta0 - beta1),
        2 * (beta3 - beta2),
        zeta + beta1 - beta4,
    )


def qme_coefficients(mechanism: Mechanism, theta1: ArrayLike) -> np.ndarray:
    """Coefficients phi_0..phi_4 of the QME at given input angles.

    Parameters
    ----------
    mechanism : Mechanism
        An RRRRS loop (4 revolute joints, spherical closure).
    theta1 : array_like, shape (...)
        Input angle theta_1, radians.

    Returns
    -------
    numpy.ndarray, shape (..., 5)
        phi_0, ..., phi_4 in the paper's order (constant term first).
    """
    theta1 = np.asarray(theta1, dtype=float)
    values = chain_values(mechanism)
    return coefficients_at(values, np.cos(theta1), np.sin(theta1))


def coefficients_at(values: ChainValues, c1, s1) -> np.ndarray:
    """`qme_coefficients` from cos and sin of theta_1, shape ``(..., 5)``."""
    forms = reduced_forms(values, c1, s1)
    phi = quartic_from_trig(*trig_coefficients(values, forms))
    return np.stack(np.broadcast_arrays(*phi), axis=-1)


# ----- exact polynomials in u = tan(theta_1 / 2) --------------------------------------
U = sp.Symbol("u", real=True)
"""The half-angle tangent of theta_1 (`vanishing.exact_qme_polynomials`)."""


def coefficients_symbolic(values: ChainValues, c1, s1) -> tuple:
    """phi_0..phi_4 as SymPy expressions in given symbols for cos and sin of theta_1."""
    return quartic_from_trig(*trig_coefficients(values, reduced_forms(values, c1, s1)))
