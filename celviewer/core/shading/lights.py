"""Sharp-lighting coordinates on the CPU, as the article computes them (2.2.2, 2.3, 6).

For each vertex and light, ``d = max(dot(N, L), 0)`` with ``L`` the unit vector
toward the light; a positional light gives nothing to a vertex outside its
radius (point-in-sphere test, 2.3.2). Several lights combine by the brightest
(the article's appendix) or by their sum, clamped to 1 and quantised once.

The fragment shader (``shaders/lighting.glsl``) evaluates exactly these
formulas per pixel; at a vertex the two paths agree.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from celviewer.options import MAX_LIGHTS, CombineMode, Light


@dataclass(frozen=True)
class PackedLights:
    """Enabled lights as arrays: what the shader's uniforms and the CPU path use."""

    vectors: np.ndarray  # (L, 4) float32: xyz unit direction or position, w 0/1 point flag
    params: np.ndarray  # (L, 4) float32: x radius

    @property
    def count(self) -> int:
        return len(self.vectors)

    @property
    def positional_count(self) -> int:
        return int(np.count_nonzero(self.vectors[:, 3] == 1.0))


def pack_lights(lights: Sequence[Light]) -> PackedLights:
    """Normalise directions (the article insists) and drop disabled lights."""
    vectors, params = [], []
    for light in lights:
        if not light.enabled:
            continue
        vector = np.asarray(light.vector, dtype=np.float64)
        if light.kind == "directional":
            length = np.linalg.norm(vector)
            if not np.isfinite(length) or length == 0.0:
                continue
            vectors.append([*(vector / length), 0.0])
            params.append([0.0, 0.0, 0.0, 0.0])
        else:
            vectors.append([*vector, 1.0])
            params.append([max(float(light.radius), 0.0), 0.0, 0.0, 0.0])
    if len(vectors) > MAX_LIGHTS:
        vectors, params = vectors[:MAX_LIGHTS], params[:MAX_LIGHTS]
    return PackedLights(np.array(vectors, dtype=np.float32).reshape(-1, 4),
                        np.array(params, dtype=np.float32).reshape(-1, 4))


@dataclass(frozen=True)
class VertexTerms:
    """What a positional light's shade needs of a mesh and not of the light.

    With ``dot(N, L - P) = dot(N, L) - dot(N, P)`` and
    ``|L - P|^2 = |P|^2 - 2 dot(P, L) + |L|^2``, a light move is two matrix-vector
    products instead of an (N, 3) temporary ``L - P`` and two row-wise dots: 38 ms
    per million vertices became about 8 (docs/benchmarks.md).
    """

    n_dot_p: np.ndarray  # (N,) float32
    p_squared: np.ndarray  # (N,) float32
    #: The largest |P|^2, the scale of the rounding error in the expanded distance.
    p_squared_max: float


def vertex_terms(positions: np.ndarray, normals: np.ndarray) -> VertexTerms:
    """The per-mesh terms of :func:`vertex_shade`; made once per mesh."""
    positions = np.asarray(positions, dtype=np.float32)
    normals = np.asarray(normals, dtype=np.float32)
    p_squared = np.einsum("ij,ij->i", positions, positions)
    return VertexTerms(np.einsum("ij,ij->i", normals, positions), p_squared,
                       float(p_squared.max()) if len(p_squared) else 0.0)


def direct_positional_shade(positions: np.ndarray, normals: np.ndarray, position: np.ndarray,
                            radius: float) -> np.ndarray:
    """``max(dot(N, L), 0)`` of a positional light, straight from its definition: the reference
    for :func:`positional_shade`, and what it falls back to next to the light."""
    to_light = position.astype(positions.dtype) - positions
    distance = np.sqrt(np.einsum("ij,ij->i", to_light, to_light))
    dot = np.einsum("ij,ij->i", normals, to_light)
    with np.errstate(invalid="ignore", divide="ignore"):
        shade = np.where(distance > 0.0, np.maximum(dot, 0.0) / distance, 1.0)
    shade[distance > radius] = 0.0
    return shade


#: Below this share of the expanded distance's scale, float32 cancellation in
#: ``|P|^2 - 2 P.L + |L|^2`` could move a vertex's shade: those few get the direct formula.
_NEAR_LIGHT = 1e-3


def positional_shade(positions: np.ndarray, normals: np.ndarray, terms: VertexTerms,
                     position: np.ndarray, radius: float) -> np.ndarray:
    """:func:`direct_positional_shade` through the mesh's cached terms."""
    light = np.asarray(position, dtype=np.float32)
    light_squared = float(light @ light)
    distance = positions @ light
    distance *= -2.0
    distance += terms.p_squared
    distance += light_squared
    near = np.flatnonzero(distance <= _NEAR_LIGHT * (light_squared + terms.p_squared_max))
    np.maximum(distance, 0.0, out=distance)
    np.sqrt(distance, out=distance)
    shade = normals @ light
    shade -= terms.n_dot_p
    np.maximum(shade, 0.0, out=shade)
    with np.errstate(invalid="ignore", divide="ignore"):
        np.divide(shade, distance, out=shade, where=distance > 0.0)
    shade[distance > radius] = 0.0
    if len(near):
        shade[near] = direct_positional_shade(positions[near], normals[near], light, radius)
    return shade


def vertex_shade(positions: np.ndarray, normals: np.ndarray, lights: PackedLights | Sequence[Light],
                 combine: CombineMode = "max", terms: VertexTerms | None = None) -> np.ndarray:
    """The shade coordinate in [0, 1] at every vertex, as float32 (N,).

    Pass the mesh's :func:`vertex_terms` to make positional lights cheap; they are
    computed here when a positional light needs them and none were given. Lights
    are combined directional first, as the fragment shader does."""
    packed = lights if isinstance(lights, PackedLights) else pack_lights(lights)
    total = np.zeros(len(positions), dtype=np.float32)
    normals = np.asarray(normals)
    scratch = np.empty(len(normals), dtype=normals.dtype)
    order = np.argsort(packed.vectors[:, 3], kind="stable")
    for vector, params in zip(packed.vectors[order], packed.params[order], strict=True):
        if vector[3] == 1.0:
            if terms is None:
                terms = vertex_terms(positions, normals)
            shade = positional_shade(positions, normals, terms, vector[:3], float(params[0]))
        else:
            shade = np.matmul(normals, vector[:3].astype(normals.dtype), out=scratch)
            if combine == "sum":  # with "max" the zeros that total starts from clamp it
                np.maximum(shade, 0.0, out=shade)
        if combine == "sum":
            total += shade
        else:
            np.maximum(total, shade, out=total)
    return np.clip(total, 0.0, 1.0, out=total)
