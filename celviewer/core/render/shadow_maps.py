"""Where each light's shadow map looks from, and where it lies in the shadow atlas (pure
numpy; the pass that draws them is ``shadow_pass.py``).

- A directional light: one orthographic view along the light, fitted to the mesh's bounding
  box seen from the light (the box's corners in the light's frame).
- A positional light outside the mesh's bounding sphere: one perspective frustum from the
  light holding the sphere, its far plane at the light's radius where that is nearer.
  Where the sphere would need a field of view wider than :data:`WIDEST_FRUSTUM` degrees (the
  light just outside it), one frustum spends too few texels on the middle of the mesh, so it
  gets the cube below.
- A positional light inside the sphere: a cube of six 90-degree views (each widened by
  :data:`CUBE_MARGIN` texels so a filter near a face's edge reads its own face), at half the
  map size each.
- A positional light whose radius does not reach the sphere casts nothing and has no map.

Every view of every casting light is a tile of one depth texture (the atlas); the shader
reaches a tile through its world -> atlas matrix (clip space to the tile's texels in the
atlas) and keeps its lookups inside the tile's rectangle.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import moderngl
import numpy as np

from celviewer.core.render.camera import look_at, perspective
from celviewer.core.render.uniforms import UniformValue

#: A frustum wider than this (degrees) is replaced by a cube.
WIDEST_FRUSTUM = 150.0
#: Texels each cube face's view reaches past its 90 degrees, for filtering at its edges.
CUBE_MARGIN = 4
#: The cube's face order: the axis a point's direction from the light is longest along,
#: positive then negative (the shader picks the face the same way).
CUBE_AXES = ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1))


@dataclass(frozen=True)
class Bounds:
    """The mesh's bounding box corners and the sphere around the box's centre holding it."""

    center: np.ndarray  # (3,)
    radius: float
    corners: np.ndarray  # (8, 3)


def mesh_bounds(positions: np.ndarray) -> Bounds:
    points = np.asarray(positions, dtype=np.float64)
    if not len(points):
        return Bounds(np.zeros(3), 0.0, np.zeros((8, 3)))
    low, high = points.min(axis=0), points.max(axis=0)
    center = (low + high) / 2.0
    radius = float(np.sqrt(np.max(np.einsum("ij,ij->i", points - center, points - center))))
    corners = np.array([[(low, high)[(k >> axis) & 1][axis] for axis in range(3)]
                        for k in range(8)])
    return Bounds(center, radius, corners)


@dataclass(frozen=True)
class ShadowView:
    """One view of a light: world -> clip, and the world size of one of its texels (for a
    perspective view, at unit distance from the light: it grows with the distance)."""

    view_projection: np.ndarray  # (4, 4) float64
    texel: float
    perspective: bool


@dataclass(frozen=True)
class LightShadow:
    """The shadow views of one casting light (``light``: its index among the packed
    lights): one, or six for a cube (:data:`CUBE_AXES` order)."""

    light: int
    views: tuple[ShadowView, ...]
    #: Texels a side of each view's tile.
    size: int

    @property
    def cube(self) -> bool:
        return len(self.views) == 6


def _box(left: float, right: float, bottom: float, top: float, near: float,
         far: float) -> np.ndarray:
    """An off-centre orthographic projection (glOrtho)."""
    m = np.identity(4)
    m[0, 0], m[0, 3] = 2.0 / (right - left), -(right + left) / (right - left)
    m[1, 1], m[1, 3] = 2.0 / (top - bottom), -(top + bottom) / (top - bottom)
    m[2, 2], m[2, 3] = -2.0 / (far - near), -(far + near) / (far - near)
    return m


def _up_for(forward: np.ndarray) -> np.ndarray:
    """A vector not parallel to ``forward``, for ``look_at``."""
    return np.array([0.0, 1.0, 0.0]) if abs(forward[1]) < 0.9 else np.array([0.0, 0.0, 1.0])


def directional_view(direction: np.ndarray, bounds: Bounds, size: int) -> ShadowView:
    """The orthographic view along ``direction`` (toward the light) holding the box."""
    toward = np.asarray(direction, dtype=np.float64)
    toward = toward / np.linalg.norm(toward)
    reach = max(bounds.radius, 1e-6)
    eye = bounds.center + toward * reach * 2.0
    view = look_at(eye, bounds.center, _up_for(toward))
    corners = np.c_[bounds.corners, np.ones(8)] @ view.T
    low, high = corners[:, :3].min(axis=0), corners[:, :3].max(axis=0)
    pad = reach * 1e-3  # so the box's own faces are not on the map's edge
    near, far = max(-high[2] - pad, reach * 1e-3), -low[2] + pad
    projection = _box(low[0] - pad, high[0] + pad, low[1] - pad, high[1] + pad, near, far)
    texel = max(high[0] - low[0], high[1] - low[1], 1e-9) / size
    return ShadowView(projection @ view, texel, False)


def _perspective_view(position: np.ndarray, forward: np.ndarray, fov: float, near: float,
                      far: float, size: int) -> ShadowView:
    view = look_at(position, position + forward, _up_for(forward))
    projection = perspective(fov, 1.0, near, far)
    return ShadowView(projection @ view, 2.0 * math.tan(math.radians(fov) / 2.0) / size, True)


def positional_shadow(index: int, position: np.ndarray, radius: float, bounds: Bounds,
                      size: int) -> LightShadow | None:
    """The views of a positional light at ``position`` reaching ``radius`` (None: it
    reaches no part of the mesh's sphere, so it casts nothing)."""
    position = np.asarray(position, dtype=np.float64)
    offset = bounds.center - position
    distance = float(np.linalg.norm(offset))
    if radius <= 0.0 or distance - bounds.radius >= radius:
        return None
    far = min(distance + bounds.radius, radius) * 1.001
    if distance > bounds.radius:
        half = math.degrees(math.asin(min(bounds.radius / distance, 1.0)))
        fov = 2.0 * half * 1.02 + 0.5
        if fov <= WIDEST_FRUSTUM:
            near = max(distance - bounds.radius, far * 1e-3) * 0.999
            view = _perspective_view(position, offset / distance, fov, near, far, size)
            return LightShadow(index, (view,), size)
    face = max(size // 2, 16)
    fov = 2.0 * math.degrees(math.atan(face / (face - 2.0 * CUBE_MARGIN)))
    near = max(far * 1e-3, 1e-5)
    views = tuple(_perspective_view(position, np.array(axis, dtype=np.float64), fov, near, far,
                                    face) for axis in CUBE_AXES)
    return LightShadow(index, views, face)


def light_shadows(vectors: np.ndarray, params: np.ndarray, casting: Sequence[int],
                  bounds: Bounds, size: int) -> list[LightShadow]:
    """The shadow views of the packed lights ``casting`` names (rows of ``vectors``: xyz a
    direction or a position, w 1 for a positional light; ``params``: x its radius)."""
    shadows = []
    for index in casting:
        vector = vectors[index]
        if vector[3] == 1.0:
            found = positional_shadow(index, vector[:3], float(params[index][0]), bounds, size)
            if found is not None:
                shadows.append(found)
        else:
            shadows.append(LightShadow(index, (directional_view(vector[:3], bounds, size),),
                                       size))
    return shadows


@dataclass(frozen=True)
class Tile:
    """A view's square in the atlas, in texels from its lower left corner."""

    x: int
    y: int
    size: int


@dataclass(frozen=True)
class AtlasLayout:
    size: tuple[int, int]
    #: One list of tiles per light shadow, in the order of its views.
    tiles: tuple[tuple[Tile, ...], ...]


def atlas_layout(shadows: Sequence[LightShadow], largest: int) -> AtlasLayout:
    """Every view's tile: rows of squares, largest first, in an atlas no side of which is over
    ``largest`` texels (the tiles shrink, all alike, until they fit)."""
    views = [(light, k, shadow.size) for light, shadow in enumerate(shadows)
             for k in range(len(shadow.views))]
    if not views:
        return AtlasLayout((1, 1), ())
    scale = 1
    while True:
        placed, size = _shelves(views, scale, largest)
        if placed is not None:
            break
        scale *= 2
    tiles: list[list[Tile]] = [[] for _ in shadows]
    for (light, _k, _size), tile in zip(views, placed, strict=True):
        tiles[light].append(tile)
    return AtlasLayout(size, tuple(tuple(row) for row in tiles))


def _shelves(views: list[tuple[int, int, int]], scale: int,
             largest: int) -> tuple[list[Tile] | None, tuple[int, int]]:
    sides = [max(size // scale, 8) for _light, _k, size in views]
    total = sum(side * side for side in sides)
    width = min(largest, max(max(sides), 1 << math.ceil(math.log2(math.sqrt(total)))))
    order = sorted(range(len(views)), key=lambda k: -sides[k])
    placed: list[Tile | None] = [None] * len(views)
    x = y = shelf = 0
    for k in order:
        side = sides[k]
        if x + side > width:
            x, y, shelf = 0, y + shelf, 0
        placed[k] = Tile(x, y, side)
        x, shelf = x + side, max(shelf, side)
    height = y + shelf
    if height > largest or width > largest:
        return None, (0, 0)
    return [tile for tile in placed if tile is not None], (width, height)


def atlas_matrix(view: ShadowView, tile: Tile, atlas: tuple[int, int]) -> np.ndarray:
    """World -> (atlas u, atlas v, depth, w) of a view drawn into ``tile``: its clip space
    with the viewport of the tile folded in, so ``xyz / w`` is the lookup."""
    width, height = atlas
    du, dv = tile.size / width, tile.size / height
    u0, v0 = tile.x / width, tile.y / height
    to_tile = np.array([[du / 2, 0.0, 0.0, u0 + du / 2],
                        [0.0, dv / 2, 0.0, v0 + dv / 2],
                        [0.0, 0.0, 0.5, 0.5],
                        [0.0, 0.0, 0.0, 1.0]])
    matrix: np.ndarray = to_tile @ view.view_projection
    return matrix


def tile_rect(tile: Tile, atlas: tuple[int, int]) -> tuple[float, float, float, float]:
    """The tile in atlas coordinates, inset by half a texel: (u0, v0, u1, v1)."""
    width, height = atlas
    return ((tile.x + 0.5) / width, (tile.y + 0.5) / height,
            (tile.x + tile.size - 0.5) / width, (tile.y + tile.size - 0.5) / height)


@dataclass
class ShadowMaps:
    """The shadow atlas of one mesh and what the fill needs to read it."""

    atlas: moderngl.Texture
    framebuffer: moderngl.Framebuffer
    #: The packed lights that cast, in the order the shaders' cast arrays hold them.
    lights: tuple[int, ...]
    #: Each casting light's first tile and tile count (1, or 6 for a cube).
    tiles: tuple[tuple[int, int], ...]
    #: The tiles' uniforms (shadow.glsl): matrices, rectangles, texel sizes, atlas step.
    uniforms: dict[str, UniformValue]
    #: What the maps were drawn for (``shadow_key``).
    key: object = None
    #: A moving frame's draft (``shadow_pass.DRAFT_MAP_SIZE``), looked up at the vertices.
    draft: bool = False

    def release(self) -> None:
        self.framebuffer.release()
        self.atlas.release()
