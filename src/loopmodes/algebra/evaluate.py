"""Numerical evaluation of exact polynomials (Singular text) at many points at once.

The algebraic parameter w is replaced by the real root the ring names
(`Ring.parameter_value`); each polynomial becomes a coefficient vector and an exponent
matrix, evaluated with numpy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from loopmodes.algebra.ring import Ring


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
    symbols = ring.symbols()
    expr = ring.to_sympy(text)
    parameter = ring.parameter_symbol()
    if parameter is not None:
        expr = expr.subs(parameter, sp.Float(ring.parameter_value, 30))
    poly = sp.Poly(sp.expand(expr), *symbols)
    monomials = poly.monoms() or [(0,) * len(symbols)]
    coefficients = [float(c) for c in poly.coeffs()] or [0.0]
    return NumericPolynomial(
        exponents=np.array(monomials, dtype=int).reshape(len(monomials), len(symbols)),
        coefficients=np.array(coefficients, dtype=float),
    )
