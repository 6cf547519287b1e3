"""Benchmark meshes: vectorised UV spheres, displaced spheres, and the real test models.

The generated meshes are positions, UVs and faces made with numpy (a 4M-triangle
sphere takes a fraction of a second). They become a ``RenderMesh`` through the
loader's own ``build_render_mesh``, so normals, welding and adjacency cost what
they cost for a file, and they are written to OBJ, PLY and GLB for the
file-to-first-frame measurements.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from celviewer.core.io import RenderMesh, SourceMesh, build_render_mesh, load_mesh

#: Where the real models live when the shared folder is mounted.
SHARED_MESHES = Path(__file__).resolve().parents[3] / "shared" / "meshes"


@dataclass
class GeneratedMesh:
    """A generated surface in the unit sphere, and the welded vertex ids behind it.

    ``weld`` maps each vertex to its geometric vertex (the UV seam duplicates a
    column of vertices); file export uses the welded topology.
    """

    name: str
    positions: np.ndarray  # (N, 3) float32
    uvs: np.ndarray  # (N, 2) float32
    faces: np.ndarray
    weld: np.ndarray

    @property
    def triangle_count(self) -> int:
        return len(self.faces)


def parse_count(text: str) -> int:
    """``"10k"``, ``"1.3m"``, ``"4M"`` or ``"250000"`` to a triangle count."""
    text = text.strip().lower().replace("_", "")
    scale = 1
    if text.endswith("k"):
        scale, text = 1_000, text[:-1]
    elif text.endswith("m"):
        scale, text = 1_000_000, text[:-1]
    value = float(text) * scale
    if not math.isfinite(value) or value < 100:
        raise ValueError(f"a mesh size must be at least 100 triangles, got {text!r}")
    return int(value)


def format_count(count: int) -> str:
    """A short triangle count: 9.9k, 1.3M."""
    if count >= 1_000_000:
        return f"{count / 1e6:.1f}M"
    if count >= 1_000:
        return f"{count / 1e3:.0f}k"
    return str(count)


def _grid_for(triangles: int) -> tuple[int, int]:
    """Rings and columns of a UV sphere with about ``triangles`` triangles (2 C (R - 1))."""
    rings = max(3, round(math.sqrt(triangles / 4.0)))
    columns = max(3, round(triangles / (2.0 * (rings - 1))))
    return rings, columns


def uv_sphere(triangles: int, name: str | None = None) -> GeneratedMesh:
    """A unit UV sphere, Y up, with a duplicated seam column so UVs do not wrap.

    Rings of quads between the poles, one triangle fan at each pole: no
    degenerate triangles, so every triangle costs the rasteriser the same.
    """
    rings, columns = _grid_for(triangles)
    # Interior rings 1 .. rings-1, columns 0 .. columns (the last one duplicates column 0).
    theta = np.linspace(0.0, math.pi, rings + 1, dtype=np.float64)[1:-1]  # from +Y down
    phi = np.linspace(0.0, 2.0 * math.pi, columns + 1, dtype=np.float64)
    sin_t, cos_t = np.sin(theta)[:, None], np.cos(theta)[:, None]
    ring_pos = np.stack(np.broadcast_arrays(sin_t * np.sin(phi), cos_t + 0.0 * phi,
                                            sin_t * np.cos(phi)), axis=-1).reshape(-1, 3)
    ring_uv = np.stack(np.broadcast_arrays(phi / (2.0 * math.pi) + 0.0 * theta[:, None],
                                           1.0 - theta[:, None] / math.pi + 0.0 * phi),
                       axis=-1).reshape(-1, 2)
    positions = np.concatenate([[[0.0, 1.0, 0.0]], ring_pos, [[0.0, -1.0, 0.0]]])
    uvs = np.concatenate([[[0.5, 1.0]], ring_uv, [[0.5, 0.0]]])
    top, bottom = 0, len(positions) - 1
    stride = columns + 1

    def ring_index(ring: np.ndarray | int, col: np.ndarray) -> np.ndarray:
        return 1 + ring * stride + col

    col = np.arange(columns)
    top_fan = np.stack([np.full(columns, top), ring_index(0, col + 1), ring_index(0, col)], -1)
    last = rings - 2
    bottom_fan = np.stack([np.full(columns, bottom), ring_index(last, col),
                           ring_index(last, col + 1)], -1)
    ring, col2 = np.meshgrid(np.arange(rings - 2), col, indexing="ij")
    a, b = ring_index(ring, col2), ring_index(ring, col2 + 1)
    c, d = ring_index(ring + 1, col2), ring_index(ring + 1, col2 + 1)
    quads = np.concatenate([np.stack([a, d, c], -1).reshape(-1, 3),
                            np.stack([a, b, d], -1).reshape(-1, 3)])
    # Counter-clockwise seen from outside: OpenGL's front faces.
    faces = np.concatenate([top_fan, quads, bottom_fan])[:, [0, 2, 1]].astype(np.uint32)
    weld = np.arange(len(positions), dtype=np.int64)
    seam = ring_index(np.arange(rings - 1), np.full(rings - 1, columns))
    weld[seam] = seam - columns
    positions[seam] = positions[seam - columns]  # bit-identical, so the loader welds the seam
    return GeneratedMesh(name or f"sphere-{format_count(len(faces))}", positions.astype(np.float32),
                         uvs.astype(np.float32), faces, weld)


def displaced_sphere(triangles: int, seed: int = 7, name: str | None = None) -> GeneratedMesh:
    """A UV sphere pushed along its normal by a sum of random plane waves.

    The bumps fold the silhouette many times, which is what makes outline
    passes expensive (many front/back edges), unlike a plain sphere.
    """
    sphere = uv_sphere(triangles)
    rng = np.random.default_rng(seed)
    directions = rng.normal(size=(12, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    frequencies = rng.uniform(3.0, 18.0, size=12)
    phases = rng.uniform(0.0, 2.0 * math.pi, size=12)
    amplitudes = 0.12 / np.sqrt(frequencies)
    p = sphere.positions.astype(np.float32)
    radius = np.ones(len(p), dtype=np.float32)
    for direction, frequency, phase, amplitude in zip(directions, frequencies, phases,
                                                      amplitudes, strict=True):
        radius += np.float32(amplitude) * np.sin(p @ (direction * frequency).astype(np.float32)
                                                 + np.float32(phase))
    positions = p * (radius / radius.max())[:, None]
    return GeneratedMesh(name or f"bumpy-{format_count(len(sphere.faces))}", positions,
                         sphere.uvs, sphere.faces, sphere.weld)


def triangle_soup(rng: np.random.Generator, count: int, spread: float,
                  sizes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``count`` random triangles of the given sizes in a box ``spread`` wide (positions,
    faces); a third reuse a corner of the face before, the neighbours an intersection
    search must skip."""
    centres = rng.uniform(0.0, spread, size=(count, 1, 3))
    corners = centres + rng.normal(size=(count, 3, 3)) * sizes[:, None, None]
    positions = corners.reshape(-1, 3).astype(np.float32)
    faces = np.arange(3 * count).reshape(-1, 3)
    share = rng.random(count) < 0.33
    share[0] = False
    faces[share, 0] = faces[np.flatnonzero(share) - 1, 1]
    return positions, faces


def checker_texture(size: int = 1024, squares: int = 16) -> np.ndarray:
    """An RGBA checkerboard, as big as the real models' textures (spot: 1024x1024)."""
    index = (np.arange(size) * squares // size) % 2
    board = (index[:, None] ^ index[None, :]).astype(np.uint8)
    image = np.empty((size, size, 4), dtype=np.uint8)
    image[..., 0] = 90 + 140 * board
    image[..., 1] = 200 - 80 * board
    image[..., 2] = 120
    image[..., 3] = 255
    return image


def source_mesh(mesh: GeneratedMesh, texture: np.ndarray | None = None) -> SourceMesh:
    """The generated surface as the loader's ``SourceMesh`` (already in the unit sphere)."""
    return SourceMesh(name=mesh.name, path=f"<generated {mesh.name}>", positions=mesh.positions,
                      faces=mesh.faces, normals=None, uvs=mesh.uvs, colors=None, texture=texture,
                      texture_name=None if texture is None else "checker",
                      center=np.zeros(3), scale=1.0)


def render_mesh(mesh: GeneratedMesh, texture: np.ndarray | None = None) -> RenderMesh:
    """Through the real builder (normals, crease split, welded normals, adjacency)."""
    return build_render_mesh(source_mesh(mesh, texture))


def welded_trimesh(mesh: GeneratedMesh) -> Any:
    """The generated surface as a welded ``trimesh.Trimesh`` (no seam duplicates), for export."""
    import trimesh

    keep = np.unique(mesh.weld)
    remap = np.full(len(mesh.weld), -1, dtype=np.int64)
    remap[keep] = np.arange(len(keep))
    faces = remap[mesh.weld[mesh.faces]]
    return trimesh.Trimesh(vertices=mesh.positions[keep], faces=faces, process=False)


def real_models(folder: Path = SHARED_MESHES) -> list[Path]:
    """The shared test models that are present, smallest file first (none when absent)."""
    if not folder.is_dir():
        return []
    suffixes = {".obj", ".ply", ".glb", ".gltf", ".stl", ".off"}
    return sorted((p for p in folder.iterdir() if p.suffix.lower() in suffixes),
                  key=lambda p: p.stat().st_size)


class MeshCache:
    """Generated render meshes and their files, made once per run (files once per cache dir)."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self._meshes: dict[tuple[str, int], tuple[GeneratedMesh, RenderMesh]] = {}
        self._texture = checker_texture()

    def generated(self, kind: str, triangles: int) -> tuple[GeneratedMesh, RenderMesh]:
        key = (kind, triangles)
        if key not in self._meshes:
            make = uv_sphere if kind == "sphere" else displaced_sphere
            surface = make(triangles)
            self._meshes[key] = (surface, render_mesh(surface, self._texture))
        return self._meshes[key]

    def forget(self, triangles: int) -> None:
        for key in [k for k in self._meshes if k[1] == triangles]:
            del self._meshes[key]

    def file(self, kind: str, triangles: int, fmt: str) -> Path:
        """The generated surface written as ``fmt`` (welded, positions and faces only)."""
        self.folder.mkdir(parents=True, exist_ok=True)
        path = self.folder / f"{kind}-{triangles}.{fmt}"
        if not path.exists():
            surface = self.generated(kind, triangles)[0] if (kind, triangles) in self._meshes \
                else (uv_sphere if kind == "sphere" else displaced_sphere)(triangles)
            partial = path.with_suffix(f".partial.{fmt}")
            welded_trimesh(surface).export(partial)
            partial.replace(path)
        return path


def load_real(path: Path) -> RenderMesh:
    """A shared model, with its texture when one sits next to it (spot_texture.png)."""
    texture = path.with_name(f"{path.stem}_texture.png")
    try:
        return load_mesh(path, texture=texture if texture.exists() else None)
    except Exception:
        if not texture.exists():
            raise
        return load_mesh(path)  # a texture the model has no UVs for
