"""Shared fixtures."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20181)


@pytest.fixture(scope="module")
def singular():
    """The Singular binary; the test is skipped (saying why) if it is not installed."""
    from loopmodes.algebra.singular import SingularNotFound, find_singular

    try:
        return find_singular()
    except SingularNotFound as exc:
        pytest.skip(f"Singular is not installed: {exc}")
