"""Bench rows for materials: the frame cost of a mesh drawn in 8 material passes against the
same mesh with one material, and loading a multi-texture GLB against ``trimesh.load``."""

from __future__ import annotations

import time
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING

import moderngl
import numpy as np

from celviewer.bench.timing import Rounds, median
from celviewer.core.io import load_mesh
from celviewer.core.render.renderer import Renderer
from celviewer.options import Light, Settings

if TYPE_CHECKING:
    from celviewer.bench.plan import BenchConfig

MATERIALS = 8
TEXTURE_SIDE = 512


def _sphere(triangles: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A UV sphere of about ``triangles`` triangles: positions, uvs, faces."""
    rings = max(int(np.sqrt(triangles / 2)), 4)
    segments = 2 * rings
    theta = np.linspace(0, np.pi, rings + 1)
    phi = np.linspace(0, 2 * np.pi, segments + 1)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    positions = np.column_stack([(np.sin(t) * np.cos(p)).ravel(), np.cos(t).ravel(),
                                 (np.sin(t) * np.sin(p)).ravel()])
    uvs = np.column_stack([(p / (2 * np.pi)).ravel(), 1 - (t / np.pi).ravel()])
    index = np.arange((rings + 1) * (segments + 1)).reshape(rings + 1, segments + 1)
    a, b = index[:-1, :-1].ravel(), index[:-1, 1:].ravel()
    c, d = index[1:, :-1].ravel(), index[1:, 1:].ravel()
    faces = np.concatenate([np.column_stack([a, c, b]), np.column_stack([b, c, d])])
    return positions, uvs, faces


def write_glbs(folder: Path, triangles: int) -> tuple[Path, Path]:
    """The same sphere as one GLB with 8 textured materials (slices of its faces) and one
    with a single textured material."""
    import trimesh
    from PIL import Image

    folder.mkdir(parents=True, exist_ok=True)
    positions, uvs, faces = _sphere(triangles)
    rng = np.random.default_rng(3)
    images = [Image.fromarray(rng.integers(0, 255, (TEXTURE_SIDE, TEXTURE_SIDE, 3),
                                           dtype=np.uint8)) for _ in range(MATERIALS)]
    many, one = folder / f"materials-{MATERIALS}.glb", folder / "materials-1.glb"
    scene = trimesh.Scene()
    for k, part in enumerate(np.array_split(faces, MATERIALS)):
        used, inverse = np.unique(part, return_inverse=True)
        mesh = trimesh.Trimesh(positions[used], inverse.reshape(-1, 3), process=False)
        mesh.visual = trimesh.visual.TextureVisuals(uv=uvs[used], image=images[k])
        scene.add_geometry(mesh, geom_name=f"part{k}")
    scene.export(many)
    single = trimesh.Trimesh(positions, faces, process=False)
    single.visual = trimesh.visual.TextureVisuals(uv=uvs, image=images[0])
    trimesh.Scene(single).export(one)
    return many, one


def frame_ratio(ctx: moderngl.Context, many: Path, one: Path, frames: int,
                size: tuple[int, int] = (1280, 720)) -> dict[str, float]:
    """Median frame seconds of each GLB in textured cel mode, interleaved rounds."""
    settings = Settings()
    settings.shading.mode = "textured"
    settings.view.msaa = 0
    settings.lights = [Light()]
    framebuffer = ctx.framebuffer(color_attachments=[ctx.renderbuffer(size, 4)],
                                  depth_attachment=ctx.depth_renderbuffer(size))
    renderers = {}
    for name, path in (("8 materials", many), ("1 material", one)):
        renderer = Renderer(ctx)
        renderer.set_mesh(load_mesh(path))
        renderers[name] = renderer
    rounds = Rounds(ctx)
    for name, renderer in renderers.items():
        rounds.add(name, partial(renderer.render, framebuffer, settings, size), frames)
    result = {name: series.median for name, series in rounds.run().items()}
    for renderer in renderers.values():
        renderer.release()
    framebuffer.release()
    return result


def load_times(path: Path, repeats: int = 3) -> dict[str, float]:
    """Median seconds of ``read_mesh`` (preflight, trimesh, every texture decoded),
    ``load_mesh`` (that and the render mesh: welding, creases, adjacency) and ``trimesh.load``
    of the same file (which leaves the images undecoded), in this process, warmed up once."""
    import trimesh

    from celviewer.core.io import read_mesh

    def timed(call) -> float:
        start = time.perf_counter()
        call()
        return time.perf_counter() - start

    load_mesh(path)
    trimesh.load(path, process=False)
    read = [timed(lambda: read_mesh(path)) for _ in range(repeats)]
    ours = [timed(lambda: load_mesh(path)) for _ in range(repeats)]
    theirs = [timed(lambda: trimesh.load(path, process=False)) for _ in range(repeats)]
    return {"read_mesh": median(read), "load_mesh": median(ours),
            "trimesh.load": median(theirs)}


def report(frames: dict[str, float], loads: dict[str, float], triangles: int) -> list[str]:
    """Markdown lines for the report."""
    many, one = frames["8 materials"], frames["1 material"]
    return [
        f"Sphere of {triangles:,} triangles, textured cel, 1280x720, no MSAA; "
        f"{MATERIALS} materials each with its own {TEXTURE_SIDE}x{TEXTURE_SIDE} texture "
        f"(one pass each) against the same mesh with one material.",
        "",
        "| row | measured | target |",
        "|---|---|---|",
        f"| frame, {MATERIALS} materials / 1 material | {many * 1e3:.1f} ms / "
        f"{one * 1e3:.1f} ms = {many / one:.2f}x | <= 1.2x |",
        f"| load {MATERIALS}-texture GLB: read_mesh / trimesh.load | "
        f"{loads['read_mesh']:.2f} s / {loads['trimesh.load']:.2f} s = "
        f"{loads['read_mesh'] / loads['trimesh.load']:.2f}x | — |",
        f"| load {MATERIALS}-texture GLB: load_mesh (+ render mesh) / trimesh.load | "
        f"{loads['load_mesh']:.2f} s / {loads['trimesh.load']:.2f} s = "
        f"{loads['load_mesh'] / loads['trimesh.load']:.2f}x | — |",
    ]


def run_materials(ctx: moderngl.Context, config: BenchConfig,
                  say: Callable[[str], None]) -> list[str]:
    """The bench section: 8 material passes against one, and a multi-texture GLB's load
    against trimesh's; returns the report lines."""
    triangles = 20_000 if config.quick else 100_000
    say(f"materials: writing the {MATERIALS}-material and 1-material spheres")
    many, one = write_glbs(Path(config.cache) / "materials", triangles)
    say("materials: frames")
    frames = frame_ratio(ctx, many, one, int(config.frames))
    say("materials: loading")
    return report(frames, load_times(many), triangles)
