"""What the RRRRS solver returns (`Solutions`: configurations per input angle) and what it
prepares once per mechanism (`SolverSetup`), with the per-input-angle storage."""

from __future__ import annotations

import mmap
from dataclasses import dataclass, field

import numpy as np

from loopmodes.families.rrrrs.qme import (
    ChainValues,
)
from loopmodes.families.rrrrs.vanishing import (
    VanishingSet,
)
from loopmodes.model.mechanism import DHTable

MAX_SOLUTIONS = 4


FIBRE_SAMPLES = 8
"""theta_2 values listed on a free fibre (each completed to its configurations)."""


FIBRE_SLOTS = 2 * FIBRE_SAMPLES
"""Configurations stored per free fibre: two elbows per theta_2 in the degenerate cases."""


ROW_LAYOUT = {
    "theta": ((MAX_SOLUTIONS, 4), np.float64),
    "residual": ((MAX_SOLUTIONS,), np.float64),
    "count": ((), np.int64),
    "theta2_free": ((), np.bool_),
    "theta3_free": ((MAX_SOLUTIONS,), np.bool_),
    "coefficients": ((5,), np.float64),
}
"""The per-input-angle arrays of `Solutions`: shape after the first axis, dtype."""


ROW_FIELDS = tuple(ROW_LAYOUT)


@dataclass(frozen=True)
class Solutions:
    """Configurations of an RRRRS loop for a batch of input angles.

    Attributes
    ----------
    theta1 : numpy.ndarray, shape (N,)
        Input angles, radians.
    theta : numpy.ndarray, shape (N, 4, 4)
        ``theta[n, k]`` is the k-th configuration (theta_1..theta_4, radians in (-pi, pi])
        at ``theta1[n]``; rows beyond ``count[n]`` are NaN.
    residual : numpy.ndarray, shape (N, 4)
        Loop residual |O_4 - S| of each configuration, length units; NaN for padding.
    count : numpy.ndarray of int, shape (N,)
        Number of isolated configurations found.
    theta2_free : numpy.ndarray of bool, shape (N,)
        All QME coefficients vanish and the loop closes for a range of theta_2: theta_2
        is free; no isolated configurations are listed, `fibre_samples` holds samples.
    theta3_free : numpy.ndarray of bool, shape (N, 4)
        The sub-chain beyond joint 2 is folded onto S: theta_3 is arbitrary (0 is given).
    coefficients : numpy.ndarray, shape (N, 5)
        phi_0..phi_4 at each input angle.
    tolerance : float
        A configuration is kept if ``residual <= tolerance * length_scale``.
    length_scale : float
        The mechanism's largest length.
    route : str
        How the configurations were found (candidate generators, polishing).
    fibre_rows : numpy.ndarray of int, shape (M,)
        The samples n with ``theta2_free[n]``, in increasing order.
    fibre_samples : numpy.ndarray, shape (M, FIBRE_SLOTS, 4)
        Verified configurations on the free fibre at ``theta1[fibre_rows[m]]``, at up to
        `FIBRE_SAMPLES` theta_2 spread over the closing range (two elbows each in the
        degenerate cases); NaN beyond ``fibre_count[m]``.
    fibre_residual : numpy.ndarray, shape (M, FIBRE_SLOTS)
        Their loop residuals, length units; NaN for padding.
    fibre_count : numpy.ndarray of int, shape (M,)
        Number of fibre samples stored.
    fibre_theta3_free : numpy.ndarray of bool, shape (M, FIBRE_SLOTS)
        theta_3 is arbitrary at that sample too (0 is given).
    """

    theta1: np.ndarray
    theta: np.ndarray
    residual: np.ndarray
    count: np.ndarray
    theta2_free: np.ndarray
    theta3_free: np.ndarray
    coefficients: np.ndarray
    tolerance: float
    length_scale: float
    route: str = ""
    fibre_rows: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    fibre_samples: np.ndarray = field(default_factory=lambda: np.zeros((0, FIBRE_SLOTS, 4)))
    fibre_residual: np.ndarray = field(default_factory=lambda: np.zeros((0, FIBRE_SLOTS)))
    fibre_count: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    fibre_theta3_free: np.ndarray = field(
        default_factory=lambda: np.zeros((0, FIBRE_SLOTS), dtype=bool)
    )

    def __len__(self) -> int:
        return len(self.theta1)

    def configurations(self, n: int) -> np.ndarray:
        """The isolated configurations found at sample ``n``, shape (count[n], 4)."""
        return self.theta[n, : self.count[n]]

    def fibre_configurations(self, n: int) -> np.ndarray:
        """The fibre samples at sample ``n``, shape (k, 4); k = 0 unless theta2_free[n]."""
        (where,) = np.nonzero(self.fibre_rows == n)
        if not len(where):
            return np.zeros((0, 4))
        m = where[0]
        return self.fibre_samples[m, : self.fibre_count[m]]

    def all_configurations(self) -> np.ndarray:
        """Every configuration: the isolated ones of every sample, then the fibre samples.

        Returns
        -------
        numpy.ndarray, shape (sum(count) + sum(fibre_count), 4)
        """
        valid = np.arange(MAX_SOLUTIONS)[None, :] < self.count[:, None]
        on_fibres = np.arange(FIBRE_SLOTS)[None, :] < self.fibre_count[:, None]
        return np.concatenate([self.theta[valid], self.fibre_samples[on_fibres]])

    def __repr__(self) -> str:
        return (
            f"Solutions({len(self)} samples, {int(self.count.sum())} configurations, "
            f"{int(self.theta2_free.sum())} with theta2 free "
            f"({int(self.fibre_count.sum())} fibre samples), "
            f"max residual {np.nanmax(self.residual, initial=0.0):.1e}, "
            f"tolerance {self.tolerance:g} x {self.length_scale:g})"
        )


@dataclass(frozen=True)
class SolverSetup:
    """What the chunk solver needs, computed once per mechanism (`prepare`).

    Attributes
    ----------
    values : ChainValues
        Float values of the chain.
    phi_scale : float
        Largest |phi_i| over the theta_1 circle.
    dh : DHTable
    case : str
        ``"quartic"``, ``"parallel34"`` (sin alpha_3 = 0) or ``"a3zero"``.
    generators : tuple of str
        Candidate generators used: ``"quartic"`` and/or the degenerate cases.
    vanishing : VanishingSet
        Angles known to make every QME coefficient vanish (may be empty: the numeric test
        at each input angle finds them too).
    tolerance : float
    length_scale : float
    route : str
        Text for `Solutions.route`.
    """

    values: ChainValues
    phi_scale: float
    dh: DHTable
    case: str
    generators: tuple[str, ...]
    vanishing: VanishingSet
    tolerance: float
    length_scale: float
    route: str


def allocate(theta1: np.ndarray, setup: SolverSetup, shared: bool = False) -> Solutions:
    """Uninitialised output arrays for the input angles ``theta1``, shape (n, ...).

    With ``shared`` they live in one anonymous shared mapping, so that forked worker
    processes can write into them; the arrays keep the mapping alive.
    """
    n = len(theta1)
    layout = [(name, (n, *shape), dtype) for name, (shape, dtype) in ROW_LAYOUT.items()]
    arrays: dict[str, np.ndarray] = {}
    if shared:
        sizes = [int(np.prod(shape)) * np.dtype(dtype).itemsize for _, shape, dtype in layout]
        padded = [(size + 63) // 64 * 64 for size in sizes]
        buffer = mmap.mmap(-1, max(sum(padded), 1))
        offset = 0
        for (name, shape, dtype), size in zip(layout, padded, strict=True):
            count = int(np.prod(shape))
            arrays[name] = np.frombuffer(buffer, dtype, count, offset).reshape(shape)
            offset += size
    else:
        arrays = {name: np.empty(shape, dtype) for name, shape, dtype in layout}
    return Solutions(
        theta1=theta1,
        tolerance=setup.tolerance,
        length_scale=setup.length_scale,
        route=setup.route,
        **arrays,
    )


def row_slice(solutions: Solutions, start: int, stop: int) -> Solutions:
    """A view of rows start:stop of every array (for chunk workers to write into)."""
    rows = {name: getattr(solutions, name)[start:stop] for name in ("theta1", *ROW_FIELDS)}
    return Solutions(
        tolerance=solutions.tolerance,
        length_scale=solutions.length_scale,
        route=solutions.route,
        **rows,
    )
