"""The CPU lighting path: the cached-terms form of a positional light is the direct formula.

These are cache tests (the fast form against the plain one, both from this module); the
values the formulas must give, worked out by hand, are in ``test_expectations.py``."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import settings as hyp_settings
from hypothesis import strategies as st

from celviewer.core.shading.lights import (
    direct_positional_shade,
    pack_lights,
    positional_shade,
    vertex_shade,
    vertex_terms,
)
from celviewer.options import Light


def random_mesh(seed: int, count: int = 400) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    positions = rng.uniform(-1.0, 1.0, (count, 3)).astype("f4")
    normals = rng.normal(size=(count, 3))
    return positions, (normals / np.linalg.norm(normals, axis=1, keepdims=True)).astype("f4")


coordinate = st.floats(-3.0, 3.0, allow_nan=False)


@hyp_settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), light=st.tuples(coordinate, coordinate, coordinate),
       radius=st.floats(0.05, 6.0), on_vertex=st.integers(-1, 399),
       nudge=st.sampled_from([0.0, 1e-6, 1e-4, 1e-2]))
def test_cached_terms_give_the_direct_formula(seed, light, radius, on_vertex, nudge) -> None:
    positions, normals = random_mesh(seed)
    if on_vertex >= 0:  # lights at (or a hair from) a vertex are where cancellation bites
        light = tuple(positions[on_vertex] + nudge)
    light = np.array(light, dtype="f4")
    direct = direct_positional_shade(positions, normals, light, radius)
    cached = positional_shade(positions, normals, vertex_terms(positions, normals), light, radius)
    distance = np.linalg.norm(positions - light, axis=1)
    at_radius = np.abs(distance - radius) < 1e-5  # within rounding of the sphere test
    assert np.all(np.abs(cached - direct)[~at_radius] < 1e-4)
    assert np.all(cached[distance > radius + 1e-5] == 0.0)


def test_a_vertex_at_the_light_is_fully_lit() -> None:
    positions, normals = random_mesh(3)
    shade = positional_shade(positions, normals, vertex_terms(positions, normals),
                             positions[7].copy(), 1.0)
    assert shade[7] == 1.0


@hyp_settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), combine=st.sampled_from(["max", "sum"]))
def test_given_terms_change_nothing(seed, combine) -> None:
    """A cache test: terms passed in give what terms computed inside give."""
    positions, normals = random_mesh(seed)
    lights = [Light(kind="point", vector=(0.5, 0.2, 0.9), radius=1.5), Light(vector=(0, 1, 0)),
              Light(kind="point", vector=(-0.7, 0.1, 0.3), radius=0.8)]
    packed = pack_lights(lights)
    terms = vertex_terms(positions, normals)
    assert np.array_equal(vertex_shade(positions, normals, packed, combine, terms),
                          vertex_shade(positions, normals, packed, combine))
