"""Sharp-lighting coordinates on the CPU, as the article computes them (2.2.2, 2.3, 6).

For each vertex and light, ``d = max(dot(N, L), 0)`` with ``L`` the unit vector
toward the light; a positional light gives nothing to a vertex outside its
radius (point-in-sphere test, 2.3.2). Several lights combine by the brightest
(the article's appendix) or by their sum, clamped to 1 and quantised once.

The fragment shader (``shaders/lighting.glsl``) evaluates exactly these
formulas per pixel; at a vertex the two paths agree.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from celviewer.options import MAX_LIGHTS, CombineMode, Light


@dataclass(frozen=True)
class PackedLights:
    """Enabled lights as arrays: what the shader's uniforms and the CPU path use."""

    vectors: np.ndarray  # (L, 4) float32: xyz unit direction or position, w 0/1 point flag
    params: np.ndarray  # (L, 4) float32: x radius
    #: (L, 3) float32: the light's colour times its intensity, the per-channel factor on N.L.
    colors: np.ndarray = dataclasses.field(
        default_factory=lambda: np.zeros((0, 3), dtype=np.float32))
    #: (L,) bool: whether the light asks to cast a shadow (``Light.shadow``).
    shadows: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0, dtype=bool))

    @property
    def count(self) -> int:
        return len(self.vectors)

    @property
    def positional_count(self) -> int:
        return int(np.count_nonzero(self.vectors[:, 3] == 1.0))

    def subset(self, indices: Sequence[int]) -> PackedLights:
        """These lights only, in this order."""
        rows = np.asarray(list(indices), dtype=np.intp)
        shadows = self.shadows[rows] if len(self.shadows) else np.zeros(len(rows), dtype=bool)
        return PackedLights(self.vectors[rows], self.params[rows], self.colors[rows], shadows)

    @property
    def tinted(self) -> bool:
        """Whether any light is not white of intensity 1: only then is the shade a colour."""
        return bool(len(self.colors)) and not bool(np.all(self.colors == 1.0))


def pack_lights(lights: Sequence[Light]) -> PackedLights:
    """Normalise directions (the article insists) and drop disabled lights."""
    vectors, params, colors, shadows = [], [], [], []
    for light in lights:
        if not light.enabled:
            continue
        colour = [float(c) * float(light.intensity) for c in light.color]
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
        colors.append(colour)
        shadows.append(bool(light.shadow))
    del vectors[MAX_LIGHTS:], params[MAX_LIGHTS:], colors[MAX_LIGHTS:], shadows[MAX_LIGHTS:]
    return PackedLights(np.array(vectors, dtype=np.float32).reshape(-1, 4),
                        np.array(params, dtype=np.float32).reshape(-1, 4),
                        np.array(colors, dtype=np.float32).reshape(-1, 3),
                        np.array(shadows, dtype=bool))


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
    shade: np.ndarray = normals @ light
    shade -= terms.n_dot_p
    np.maximum(shade, 0.0, out=shade)
    with np.errstate(invalid="ignore", divide="ignore"):
        np.divide(shade, distance, out=shade, where=distance > 0.0)
    shade[distance > radius] = 0.0
    if len(near):
        shade[near] = direct_positional_shade(positions[near], normals[near], light, radius)
    return shade


def half_lambert_light(positions: np.ndarray, normals: np.ndarray, vector: np.ndarray,
                       radius: float) -> np.ndarray:
    """One light's N.L * 0.5 + 0.5 at every vertex, clamped to [0, 1], 0 where a positional
    light does not reach (``lighting.glsl``'s ramp_domain under HALF_LAMBERT)."""
    if vector[3] == 1.0:
        to_light = vector[:3].astype(np.float32) - positions
        distance = np.linalg.norm(to_light, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            n_dot_l = np.einsum("ij,ij->i", normals, to_light) / distance
        n_dot_l = np.where(distance > 0.0, n_dot_l, 1.0)
        shade = np.where(distance <= radius, n_dot_l * 0.5 + 0.5, 0.0)
    else:
        shade = normals @ vector[:3].astype(normals.dtype) * 0.5 + 0.5
    return np.clip(shade, 0.0, 1.0).astype(np.float32)


def half_lambert_shade(positions: np.ndarray, normals: np.ndarray, packed: PackedLights,
                       combine: CombineMode = "max") -> np.ndarray:
    """The shade coordinate at every vertex in the half-Lambert domain: each light's
    :func:`half_lambert_light`, combined as :func:`vertex_shade` combines them."""
    total = np.zeros(len(positions), dtype=np.float32)
    order = np.argsort(packed.vectors[:, 3], kind="stable")
    for vector, params in zip(packed.vectors[order], packed.params[order], strict=True):
        shade = half_lambert_light(positions, normals, vector, float(params[0]))
        if combine == "sum":
            total += shade
        else:
            np.maximum(total, shade, out=total)
    return np.clip(total, 0.0, 1.0, out=total)


def vertex_shade(positions: np.ndarray, normals: np.ndarray, lights: PackedLights | Sequence[Light],
                 combine: CombineMode = "max", terms: VertexTerms | None = None,
                 domain: str = "clamp") -> np.ndarray:
    """The shade coordinate in [0, 1] at every vertex, as float32 (N,).

    Pass the mesh's :func:`vertex_terms` to make positional lights cheap; they are
    computed here when a positional light needs them and none were given. Lights
    are combined directional first, as the fragment shader does. ``domain``
    "half-lambert" indexes by N.L * 0.5 + 0.5 (:func:`half_lambert_shade`)."""
    packed = lights if isinstance(lights, PackedLights) else pack_lights(lights)
    if domain == "half-lambert":
        return half_lambert_shade(positions, np.asarray(normals), packed, combine)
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


# --- the look terms (coloured lights, highlight, rim), per vertex ------------------------------


def light_shades(positions: np.ndarray, normals: np.ndarray, packed: PackedLights,
                 terms: VertexTerms | None, domain: str = "clamp") \
        -> Iterator[tuple[int, np.ndarray]]:
    """Each light's ``max(dot(N, L), 0)`` at every vertex (``domain`` "half-lambert": its
    :func:`half_lambert_light`), with the light's index, directional lights first (the order
    every path combines them in)."""
    order = np.argsort(packed.vectors[:, 3], kind="stable")
    for index in order:
        vector, params = packed.vectors[index], packed.params[index]
        if domain == "half-lambert":
            shade = half_lambert_light(positions, normals, vector, float(params[0]))
        elif vector[3] == 1.0:
            if terms is None:
                terms = vertex_terms(positions, normals)
            shade = positional_shade(positions, normals, terms, vector[:3], float(params[0]))
        else:
            shade = np.maximum(normals @ vector[:3].astype(normals.dtype), 0.0)
        yield int(index), shade.astype(np.float32, copy=False)


def vertex_shade_rgb(positions: np.ndarray, normals: np.ndarray, packed: PackedLights,
                     combine: CombineMode = "max", terms: VertexTerms | None = None,
                     domain: str = "clamp") -> np.ndarray:
    """The shade coordinate per colour channel, (N, 3) float32: each light's N.L times its
    colour and intensity (``packed.colors``), combined per channel by the brightest or by the
    clamped sum. White lights of intensity 1 give :func:`vertex_shade` in every channel."""
    normals = np.asarray(normals, dtype=np.float32)
    total = np.zeros((len(positions), 3), dtype=np.float32)
    for index, shade in light_shades(positions, normals, packed, terms, domain):
        contribution = shade[:, None] * packed.colors[index][None, :]
        if combine == "sum":
            total += contribution
        else:
            np.maximum(total, contribution, out=total)
    return np.clip(total, 0.0, 1.0, out=total)


def view_vectors(positions: np.ndarray, eye: np.ndarray, orthographic: bool) -> np.ndarray:
    """Unit vectors from each vertex toward the camera: one direction for an orthographic
    camera (``eye`` is then that direction), else toward the eye position."""
    if orthographic:
        direction = np.asarray(eye, dtype=np.float32)
        return np.broadcast_to(direction / np.linalg.norm(direction), positions.shape)
    to_eye = np.asarray(eye, dtype=np.float32) - positions
    length = np.linalg.norm(to_eye, axis=1, keepdims=True)
    unit: np.ndarray = to_eye / np.maximum(length, 1e-12)
    return unit


def vertex_view_terms(positions: np.ndarray, normals: np.ndarray, packed: PackedLights,
                      eye: np.ndarray, orthographic: bool, terms: VertexTerms | None = None) \
        -> np.ndarray:
    """(N, 2) float32 per vertex: the largest Blinn N.H over the lights that reach the vertex
    (0 where none does), and N.V. The fragment shader thresholds the interpolated values
    (N.H >= 1 - size: highlight; N.V < width: rim), as the article thresholds the
    interpolated N.L with its ramp."""
    positions = np.asarray(positions, dtype=np.float32)
    normals = np.asarray(normals, dtype=np.float32)
    view = view_vectors(positions, eye, orthographic)
    out = np.zeros((len(positions), 2), dtype=np.float32)
    out[:, 1] = np.einsum("ij,ij->i", normals, view)
    for index, shade in light_shades(positions, normals, packed, terms):
        vector = packed.vectors[index]
        if vector[3] == 1.0:
            to_light = vector[:3] - positions
            to_light /= np.maximum(np.linalg.norm(to_light, axis=1, keepdims=True), 1e-12)
        else:
            to_light = np.broadcast_to(vector[:3], positions.shape)
        half = to_light + view
        half /= np.maximum(np.linalg.norm(half, axis=1, keepdims=True), 1e-12)
        n_dot_h = np.where(shade > 0.0, np.einsum("ij,ij->i", normals, half), 0.0)
        np.maximum(out[:, 0], n_dot_h, out=out[:, 0])
    return out
