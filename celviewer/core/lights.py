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

from celviewer.settings import MAX_LIGHTS, CombineMode, Light


@dataclass(frozen=True)
class PackedLights:
    """Enabled lights as arrays: what the shader's uniforms and the CPU path use."""

    vectors: np.ndarray  # (L, 4) float32: xyz unit direction or position, w 0/1 point flag
    params: np.ndarray  # (L, 4) float32: x radius

    @property
    def count(self) -> int:
        return len(self.vectors)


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


def light_shade(positions: np.ndarray, normals: np.ndarray, vector: np.ndarray,
                radius: float | None) -> np.ndarray:
    """``max(dot(N, L), 0)`` for one light; ``radius`` None means directional."""
    if radius is None:
        return np.maximum(normals @ vector.astype(normals.dtype), 0.0)
    to_light = vector.astype(positions.dtype) - positions
    distance = np.sqrt(np.einsum("ij,ij->i", to_light, to_light))
    dot = np.einsum("ij,ij->i", normals, to_light)
    with np.errstate(invalid="ignore", divide="ignore"):
        shade = np.where(distance > 0.0, np.maximum(dot, 0.0) / distance, 1.0)
    shade[distance > radius] = 0.0
    return shade


def vertex_shade(positions: np.ndarray, normals: np.ndarray, lights: PackedLights | Sequence[Light],
                 combine: CombineMode = "max") -> np.ndarray:
    """The shade coordinate in [0, 1] at every vertex, as float32 (N,)."""
    packed = lights if isinstance(lights, PackedLights) else pack_lights(lights)
    total = np.zeros(len(positions), dtype=np.float32)
    for vector, params in zip(packed.vectors, packed.params, strict=True):
        radius = float(params[0]) if vector[3] == 1.0 else None
        shade = light_shade(positions, normals, vector[:3], radius)
        if combine == "sum":
            total += shade
        else:
            np.maximum(total, shade, out=total)
    return np.clip(total, 0.0, 1.0, out=total)
