"""Numerical evaluation of exact polynomials (Singular text) at many points at once.

The algebraic parameter w is replaced by the real root the ring names
(`Ring.parameter_value`); each polynomial becomes a coefficient vector and an exponent
matrix, evaluated with numpy.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from loopmodes.algebra.ring import Ring

_LARGEST = 2**1000
"""A polynomial with a coefficient above this size (about 1e301, beyond which floats and
their sums overflow) is scaled by a power of two before it is rounded to floats: its
zeros are kept (its values are those of the scaled polynomial)."""


@dataclass(frozen=True)
class NumericPolynomial:
    """A polynomial with float coefficients in sparse form.

    Attributes
    ----------
    exponents : numpy.ndarray of int, shape (m, k)
        Exponent of each of the k variables in each of the m terms.
    coefficients : numpy.ndarray, shape (m,)
        Coefficient of each term.
    """

    exponents: np.ndarray
    coefficients: np.ndarray

    def terms(self, point) -> np.ndarray:
        """Value of each term at the points.

        Parameters
        ----------
        point : array_like, shape (..., k)
            Real or complex.

        Returns
        -------
        numpy.ndarray, shape (..., m)
        """
        point = np.asarray(point)
        if not np.iscomplexobj(point):
            point = point.astype(float)
        if point.shape[-1] != self.exponents.shape[1]:
            raise ValueError(
                f"expected points of shape (..., {self.exponents.shape[1]}), "
                f"got shape {point.shape}"
            )
        powers = point[..., None, :] ** self.exponents  # (..., m, k)
        return self.coefficients * np.prod(powers, axis=-1)

    def __call__(self, point) -> np.ndarray:
        """Value at the points, shape (...) for points of shape (..., k)."""
        return self.terms(point).sum(axis=-1)

    def gradient(self, point) -> np.ndarray:
        """Partial derivatives at the points.

        Parameters
        ----------
        point : array_like, shape (..., k)

        Returns
        -------
        numpy.ndarray, shape (..., k)
        """
        point = np.asarray(point)
        if not np.iscomplexobj(point):
            point = point.astype(float)
        k = self.exponents.shape[1]
        out = []
        for j in range(k):
            e = self.exponents[:, j]
            lowered = self.exponents.copy()
            lowered[:, j] = np.maximum(e - 1, 0)
            powers = np.prod(point[..., None, :] ** lowered, axis=-1)  # (..., m)
            out.append((self.coefficients * e * powers).sum(axis=-1))
        return np.stack(out, axis=-1)

    def normalized(self, point) -> np.ndarray:
        """|p(x)| divided by the sum of the absolute values of the coefficients.

        Scale-free: multiplying p by a constant does not change it. Where every variable
        is at most 1 in absolute value (cosines and sines of real angles) every monomial
        is too, so the value lies in [0, 1], and a point at distance delta from the zero
        set gives about deg(p) * delta.

        Returns
        -------
        numpy.ndarray, shape (...)
        """
        size = float(np.abs(self.coefficients).sum())
        value = np.abs(self(point))
        return value / size if size > 0 else value

    def relative(self, point) -> np.ndarray:
        """|p(x)| over ``sum_i |c_i| prod_j max(1, |x_j|)^e_ij`` (a bound on the terms).

        Equal to `normalized` where every variable has modulus at most 1, and scale-free
        at complex points too, where cosines and sines can exceed 1 in modulus. At a zero
        of p it is about the relative rounding error.

        Returns
        -------
        numpy.ndarray, shape (...)
        """
        point = np.asarray(point)
        bound = np.maximum(1.0, np.abs(point))
        size = (np.abs(self.coefficients) * np.prod(bound[..., None, :] ** self.exponents,
                                                    axis=-1)).sum(axis=-1)  # fmt: skip
        value = np.abs(self(point))
        return np.divide(value, size, out=np.zeros_like(value), where=size > 0)


def numeric_polynomial(text: str, ring: Ring) -> NumericPolynomial:
    """Turn one polynomial of the ring (Singular text) into a `NumericPolynomial`.

    Parameters
    ----------
    text : str
        Polynomial in Singular syntax.
    ring : Ring
        Its ring; the parameter w is replaced by ``ring.parameter_value``.
    """
    from fractions import Fraction

    from loopmodes.algebra.terms import polynomial_terms

    count = len(ring.variables)
    parameter = ring.parameter_symbol()
    names = [*ring.variables, *([str(parameter)] if parameter is not None else [])]
    terms = polynomial_terms(text, names)
    if parameter is not None:  # w at its value (the float, exactly): exact coefficients
        w = Fraction(ring.parameter_value)
        merged: dict[tuple[int, ...], Fraction] = {}
        for monomial, c in terms.items():
            key = monomial[:count]
            merged[key] = merged.get(key, Fraction(0)) + c * w ** monomial[count]
        terms = {m: c for m, c in merged.items() if c}
    monomials = sorted(terms, reverse=True) or [(0,) * count]  # SymPy's (lex) order
    exact = [terms[m] for m in monomials] if terms else [Fraction(0)]
    # exact values of many digits can give coefficients beyond the range of floats: a
    # power of two (exact in floats) brings the largest near 1, the zeros stay (`_LARGEST`)
    largest = max(abs(c) for c in exact)
    shift = 0
    if largest > _LARGEST:
        shift = largest.numerator.bit_length() - largest.denominator.bit_length()
        shift -= Fraction(2) ** shift > largest  # floor(log2(largest))
    coefficients = [float(c / Fraction(2) ** shift) for c in exact]
    return NumericPolynomial(
        exponents=np.array(monomials, dtype=int).reshape(len(monomials), count),
        coefficients=np.array(coefficients, dtype=float),
    )


@dataclass(frozen=True)
class JointEquations:
    """Polynomials in the loop variables as functions of the joint variables.

    The loop variables are ``c_i = cos q_i``, ``s_i = sin q_i`` per revolute joint and
    ``d_i = q_i`` per prismatic joint (`loopmodes.algebra.polynomials.joint_variables`);
    each polynomial is scaled by the sum of its coefficients' absolute values, so that
    its value is a relative residual. All terms of all polynomials are stacked, so one
    evaluation is a few array operations (the hot path of curve tracing).

    Attributes
    ----------
    exponents : numpy.ndarray of int, shape (T, v)
        Every term of every polynomial.
    coefficients : numpy.ndarray, shape (T,)
        Scaled coefficients.
    owner : numpy.ndarray of int, shape (T,)
        Polynomial of each term.
    count : int
        Number of polynomials.
    kinds : tuple of str
        Joint types.
    """

    exponents: np.ndarray
    coefficients: np.ndarray
    owner: np.ndarray
    count: int
    kinds: tuple[str, ...]

    @classmethod
    def of(cls, polynomials, kinds) -> JointEquations:
        """Stack `NumericPolynomial` objects over the loop variables."""
        exponents, coefficients, owner = [], [], []
        for k, p in enumerate(polynomials):
            size = float(np.abs(p.coefficients).sum()) or 1.0
            exponents.append(p.exponents)
            coefficients.append(p.coefficients / size)
            owner.append(np.full(len(p.coefficients), k))
        return cls(
            exponents=np.concatenate(exponents),
            coefficients=np.concatenate(coefficients),
            owner=np.concatenate(owner),
            count=len(polynomials),
            kinds=tuple(kinds),
        )

    def __call__(self, q) -> tuple[np.ndarray, np.ndarray]:
        """Values and Jacobian with respect to the joint variables.

        Parameters
        ----------
        q : array_like, shape (B, n)

        Returns
        -------
        values : numpy.ndarray, shape (B, m)
        jacobian : numpy.ndarray, shape (B, m, n)
        """
        q = np.atleast_2d(np.asarray(q, dtype=float))
        point, dpoint = _variable_point_and_derivative(self.kinds, q, self._roles)
        b, v = point.shape
        top = int(self.exponents.max()) if self.exponents.size else 0
        powers = point[..., None] ** np.arange(top + 1)  # (B, v, top + 1)
        columns = np.arange(v)
        factors = powers[:, columns, self.exponents]  # (B, T, v)
        lowered = powers[:, columns, np.maximum(self.exponents - 1, 0)] * self.exponents
        ones = np.ones((b, len(self.owner), 1))
        before = np.cumprod(np.concatenate([ones, factors[..., :-1]], axis=-1), axis=-1)
        after = np.cumprod(np.concatenate([ones, factors[..., :0:-1]], axis=-1), axis=-1)
        others = before * after[..., ::-1]  # product of the other factors, (B, T, v)
        scatter = self._scatter
        values = (self.coefficients * before[..., -1] * factors[..., -1]) @ scatter.T
        gradient = scatter @ (self.coefficients[:, None] * lowered * others)  # (B, m, v)
        return values, gradient @ dpoint

    @cached_property
    def _roles(self) -> tuple[np.ndarray, np.ndarray]:
        return _layout(self.kinds)

    @cached_property
    def _scatter(self) -> np.ndarray:
        out = np.zeros((self.count, len(self.owner)))
        out[self.owner, np.arange(len(self.owner))] = 1.0
        return out


def _variable_point_and_derivative(kinds, q: np.ndarray, layout=None):
    """Loop variables at joint variables q (B, n), and their derivatives (B, v, n)."""
    joints, role = layout if layout is not None else _layout(kinds)
    b, n = q.shape
    angles = q[:, joints]  # (B, v)
    cos, sin = np.cos(angles), np.sin(angles)
    point = np.where(role == 0, cos, np.where(role == 1, sin, angles))
    slope = np.where(role == 0, -sin, np.where(role == 1, cos, 1.0))
    derivative = np.zeros((b, len(joints), n))
    derivative[:, np.arange(len(joints)), joints] = slope
    return point, derivative


def _layout(kinds) -> tuple[np.ndarray, np.ndarray]:
    """For each loop variable its joint and role (0: cos, 1: sin, 2: prismatic offset)."""
    joints, role = [], []
    for i, kind in enumerate(kinds):
        if kind == "revolute":
            joints += [i, i]
            role += [0, 1]
        else:
            joints.append(i)
            role.append(2)
    return np.array(joints), np.array(role)


def joint_equations(generators, ring: Ring, kinds) -> JointEquations:
    """`JointEquations` of generators (Singular text) of a ring in the loop variables."""
    return JointEquations.of([numeric_polynomial(g, ring) for g in generators], kinds)
