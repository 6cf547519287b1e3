"""The per-vertex path's light combination for every policy, with casting lights apart.

``shaders/lighting.glsl`` combines the lights per pixel; here the same rules run at the
vertices (the article's CPU path), and what the fragment shader reads back is
:class:`VertexLighting`: ``shade`` and ``rgb`` (what the lights that cast no shadow give, or
for ``merged`` what every light gives before its shadow) and ``cast`` (each casting light's
own value, or for ``merged`` its share of the weight), so the shadows, which are per pixel,
can still multiply each casting light's value before the combination.

The policies (``options.CombineMode``), with each light's value ``v = max(N.L, 0)`` (the ramp
domain's mapping; half-Lambert's is ``N.L * 0.5 + 0.5``; 0 where a positional light does not
reach) and its colour x intensity ``c`` (brightness ``b``: its largest channel):

- ``max``: the largest ``v`` (per channel: ``v c``);
- ``sum``: the sum of ``v`` (``v c``), clamped;
- ``merged``: one light whose direction is the lights' ``b``-weighted directions and whose
  colour is their ``b``-weighted colour ``M``: ``max(N.D, 0) b(M)``, tinted ``M / b(M)``;
- ``key``: the largest ``v b`` decides the band; ``sum(v c)``, scaled to brightness 1, tints.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from celviewer.core.shading.lights import (
    PackedLights,
    VertexTerms,
    light_shades,
    vertex_shade,
    vertex_shade_rgb,
    vertex_terms,
)
from celviewer.options import CombineMode


@dataclass(frozen=True)
class VertexLighting:
    """What the per-vertex path's buffers hold (None: the variant reads no such buffer)."""

    shade: np.ndarray | None  # (N,) float32: ``in_shade``
    rgb: np.ndarray | None  # (N, 3) float32: ``in_shade_rgb``
    cast: np.ndarray | None  # (N, 4) float32: ``in_light_values``, one column per casting light


def one_band(combine: CombineMode, packed: PackedLights) -> bool:
    """Whether the policy takes one ramp lookup for every channel and a tint (merged, key
    with coloured lights; key with white lights is max)."""
    return combine == "merged" or (combine == "key" and packed.tinted)


def brightness(colors: np.ndarray) -> np.ndarray:
    """Each colour's largest channel."""
    return np.asarray(colors, dtype=np.float32).max(axis=-1) if len(colors) else \
        np.zeros(0, dtype=np.float32)


def vertex_lighting(positions: np.ndarray, normals: np.ndarray, packed: PackedLights,
                    combine: CombineMode, casting: Sequence[int] = (),
                    terms: VertexTerms | None = None, domain: str = "clamp") -> VertexLighting:
    """The per-vertex path's buffers for ``packed`` combined by ``combine``, the lights
    ``casting`` names (at most four) kept apart for their per-pixel shadows; each light's
    value in the ramp ``domain`` ("clamp" or "half-lambert")."""
    positions = np.asarray(positions, dtype=np.float32)
    normals = np.asarray(normals, dtype=np.float32)
    if terms is None and packed.positional_count:
        terms = vertex_terms(positions, normals)
    tinted = packed.tinted
    if combine == "key" and not tinted:
        combine = "max"
    cast = np.zeros((len(positions), 4), dtype=np.float32) if casting else None
    if combine == "merged":
        return _merged(positions, normals, packed, casting, terms, cast, domain)
    rest = packed.subset([k for k in range(packed.count) if k not in set(casting)])
    if cast is not None:
        chosen = packed.subset(casting)
        for column, (_index, value) in enumerate(light_shades(positions, normals, chosen,
                                                              terms, domain)):
            cast[:, column] = value
    if combine == "key":
        shade = np.zeros(len(positions), dtype=np.float32)
        rgb = np.zeros((len(positions), 3), dtype=np.float32)
        strength = brightness(rest.colors)
        for index, value in light_shades(positions, normals, rest, terms, domain):
            np.maximum(shade, value * strength[index], out=shade)
            rgb += value[:, None] * rest.colors[index][None, :]
        return VertexLighting(shade, rgb, cast)
    if tinted:
        return VertexLighting(None, vertex_shade_rgb(positions, normals, rest, combine, terms,
                                                    domain), cast)
    return VertexLighting(vertex_shade(positions, normals, rest, combine, terms, domain), None,
                          cast)


def _merged(positions: np.ndarray, normals: np.ndarray, packed: PackedLights,
            casting: Sequence[int], terms: VertexTerms | None,
            cast: np.ndarray | None, domain: str = "clamp") -> VertexLighting:
    count = len(positions)
    direction = np.zeros((count, 3), dtype=np.float32)
    color = np.zeros((count, 3), dtype=np.float32)
    weight = np.zeros(count, dtype=np.float32)
    shares = {index: column for column, index in enumerate(casting)}
    weights: dict[int, np.ndarray] = {}
    strength = brightness(packed.colors)
    for index, vector in enumerate(packed.vectors):
        if vector[3] == 1.0:
            offset = vector[:3][None, :] - positions
            distance = np.linalg.norm(offset, axis=1)
            reaches = (distance <= packed.params[index][0]).astype(np.float32)
            with np.errstate(invalid="ignore", divide="ignore"):
                toward = np.where(distance[:, None] > 0.0, offset / distance[:, None], normals)
        else:
            reaches = np.ones(count, dtype=np.float32)
            toward = np.broadcast_to(vector[:3], (count, 3))
        share = reaches * strength[index]
        direction += share[:, None] * toward
        color += share[:, None] * packed.colors[index][None, :]
        weight += share
        if index in shares:
            weights[index] = share
    length = np.linalg.norm(direction, axis=1)
    lit = (weight > 0.0) & (length > 0.0)
    shade = np.zeros(count, dtype=np.float32)
    tint = np.ones((count, 3), dtype=np.float32)
    safe_length = np.where(lit, length, 1.0)
    safe_weight = np.where(lit, weight, 1.0)
    mean = color / safe_weight[:, None]
    bright = np.maximum(mean.max(axis=1), 1e-6)
    n_dot_d = np.einsum("ij,ij->i", normals, direction) / safe_length
    mapped = np.clip(n_dot_d * 0.5 + 0.5, 0.0, 1.0) if domain == "half-lambert" else \
        np.maximum(n_dot_d, 0.0)
    shade[lit] = (mapped * mean.max(axis=1))[lit]
    tint[lit] = (mean / bright[:, None])[lit]
    if cast is not None:
        for index, share in weights.items():
            cast[:, shares[index]] = np.where(lit, share / safe_weight, 0.0)
    return VertexLighting(shade, tint if packed.tinted else None, cast)
