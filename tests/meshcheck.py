"""Checks that mesh tests in several folders share."""

import numpy as np


def welded_count(positions: np.ndarray) -> int:
    """How many distinct positions there are."""
    return len(np.unique(positions, axis=0))


def assert_unit(vectors: np.ndarray) -> None:
    assert np.isfinite(vectors).all()
    np.testing.assert_allclose(np.linalg.norm(vectors, axis=1), 1.0, atol=1e-5)
