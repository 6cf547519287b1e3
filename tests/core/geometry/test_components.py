"""The crease split's connected components (core/geometry/creases.py) number the groups as
scipy does, with or without scipy (small graphs skip importing it)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components as scipy_components

from celviewer.core.geometry import creases


@settings(max_examples=60, deadline=None)
@given(n=st.integers(1, 400), density=st.floats(0.0, 2.0), reach=st.integers(1, 400),
       seed=st.integers(0, 2**31))
def test_components_match_scipy(n: int, density: float, reach: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    edges = int(n * density)
    a = rng.integers(0, n, edges)
    b = np.clip(a + rng.integers(-reach, reach + 1, edges), 0, n - 1)
    graph = csr_matrix((np.ones(edges, dtype=np.int8), (a, b)), shape=(n, n))
    expected_count, expected = scipy_components(graph, directed=False)
    count, labels = creases.connected_components(n, a, b)
    assert count == expected_count
    assert np.array_equal(labels, expected)


def test_large_graphs_go_to_scipy(monkeypatch) -> None:
    monkeypatch.setattr(creases, "SCIPY_NODES", 10)
    a, b = np.array([0, 5, 7, 30]), np.array([5, 9, 8, 31])
    count, labels = creases.connected_components(40, a, b)
    expected_count, expected = scipy_components(
        csr_matrix((np.ones(4, dtype=np.int8), (a, b)), shape=(40, 40)), directed=False)
    assert count == expected_count and np.array_equal(labels, expected)
