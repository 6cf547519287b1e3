"""The ``mtoon`` section: what each MToon term adds to the plain cel frame (issue 23's rows).

The UV sphere of the target size at the first resolution (1280x720 by default), one
directional light, no outline, no MSAA, per-pixel cel, untextured; each term alone and the
full set (the view terms also with an orthographic camera, which needs no surface point:
one interpolated input less), interleaved round by round, CPU time per frame as in the look
section (on a shared machine the CPU time of one frame moves by 1-2% where wall time moves by
10-20%).

Two renderers hold the same sphere: one whose material has no textures of its own (the
terms whose maps a look names: shade, shading shift, matcap), one whose material has glTF's
and MToon's file-only maps (normal, emissive, rim multiply, UV animation mask). A normal map
bends every frame of the second, so its rows say "normal map +": their term's own cost is
the difference to "normal map". The normal map has no file tangents here (a frame from the
screen derivatives, as for most VRM files).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import moderngl
import numpy as np
from PIL import Image

from celviewer.bench.report import table
from celviewer.bench.timing import interleaved_medians
from celviewer.core.geometry import build_render_mesh
from celviewer.core.meshdata import Material, RenderMesh
from celviewer.core.render.offscreen import OffscreenTarget
from celviewer.core.render.renderer import Renderer
from celviewer.options import Settings

if TYPE_CHECKING:
    from celviewer.bench.meshes import GeneratedMesh, MeshCache
    from celviewer.bench.plan import BenchConfig

#: The maps a look names by file (``core/render/look_terms.LOOK_MAPS``), written once.
LOOK_IMAGES = ("shade", "shift", "matcap")
#: The maps only a file gives, on the second renderer's material.
FILE_MAPS = ("normal", "emissive", "rim", "uv_mask")
MAP_SIZE = 512


def map_image(slot: str, size: int = MAP_SIZE) -> np.ndarray:
    """An (H, W, 4) uint8 texture for ``slot``: a gentle pattern, so every texel differs and
    no sampling is trivially cached."""
    y, x = np.mgrid[0:size, 0:size].astype(np.float32) / size
    wave = 0.5 + 0.5 * np.sin(2 * np.pi * 8 * x) * np.cos(2 * np.pi * 8 * y)
    image = np.empty((size, size, 4), dtype=np.uint8)
    if slot == "normal":  # a bumpy tangent-space normal map
        nx, ny = (wave - 0.5) * 0.6, (np.roll(wave, size // 4, axis=1) - 0.5) * 0.6
        nz = np.sqrt(np.clip(1 - nx * nx - ny * ny, 0, 1))
        channels = [nx * 0.5 + 0.5, ny * 0.5 + 0.5, nz * 0.5 + 0.5]
    else:
        channels = [wave, 1 - wave, 0.5 + 0.5 * x]
    for index, channel in enumerate(channels):
        image[..., index] = np.clip(channel * 255, 0, 255).astype(np.uint8)
    image[..., 3] = 255
    return image


def _maps_mesh(mesh: GeneratedMesh) -> RenderMesh:
    from celviewer.bench.meshes import source_mesh

    source = source_mesh(mesh)
    # no emissive colour of its own: the emissive map shows only where a look gives one
    source.materials = [Material("mtoon", maps={slot: map_image(slot) for slot in FILE_MAPS})]
    source.material_spans = [(0, 0, len(source.faces))]
    source.vertex_colors = False
    return build_render_mesh(source)


def _base(msaa: int) -> Settings:
    settings = Settings()
    settings.view.msaa = msaa
    settings.outline.enabled = False
    return settings


def mtoon_variants(images: dict[str, str], msaa: int = 0) \
        -> dict[str, tuple[str, Settings]]:
    """Row -> (renderer "plain" or "maps", settings); ``images``: the look maps' files."""
    def term(**changes: object) -> Settings:
        settings = _base(msaa)
        for name, value in changes.items():
            section, key = name.split("__")
            setattr(getattr(settings, section), key, value)
        return settings

    shade = {"shading__shade_color": (0.6, 0.5, 0.7, 1.0)}
    fresnel = {"rim__style": "fresnel", "rim__color": (0.9, 0.7, 0.5, 1.0),
               "rim__light_mix": 0.5}
    full = {**shade, "shading__ramp_domain": "half-lambert",
            "shading__shade_texture": images["shade"],
            "shading__second_shade_color": (0.4, 0.3, 0.5, 1.0),
            "shading__shift_texture": images["shift"], "shading__shift_scale": 0.3,
            "shading__emissive_color": (0.2, 0.1, 0.05, 1.0), "shading__ambient": 0.2,
            **fresnel, "rim__matcap": images["matcap"], "uv_animation__scroll_x": 0.1}
    return {
        "cel": ("plain", term()),
        "+ half-Lambert domain": ("plain", term(shading__ramp_domain="half-lambert")),
        "+ shade colour (multiply)": ("plain", term(**shade)),
        "+ shade colour (replace)": ("plain", term(**shade, shading__shade_mode="replace")),
        "+ shade map": ("plain", term(**shade, shading__shade_texture=images["shade"])),
        "+ shade map + shading shift map": ("plain", term(
            **shade, shading__shade_texture=images["shade"], shading__shift_texture=images[
                "shift"], shading__shift_scale=0.3)),
        "+ second shade": ("plain", term(**shade,
                                         shading__second_shade_color=(0.4, 0.3, 0.5, 1.0))),
        "+ shading shift map": ("plain", term(shading__shift_texture=images["shift"],
                                              shading__shift_scale=0.3)),
        "+ fresnel rim": ("plain", term(**fresnel)),
        "+ matcap": ("plain", term(rim__matcap=images["matcap"])),
        "+ emissive colour": ("plain", term(shading__emissive_color=(0.2, 0.1, 0.05, 1.0))),
        "+ ambient (GI)": ("plain", term(shading__ambient=0.2)),
        "+ UV animation": ("plain", term(uv_animation__scroll_x=0.1)),
        "+ all of the above": ("plain", term(**full)),
        "cel, orthographic": ("plain", term(camera__projection="orthographic")),
        "+ fresnel rim, orthographic": ("plain", term(camera__projection="orthographic",
                                                      **fresnel)),
        "+ matcap, orthographic": ("plain", term(camera__projection="orthographic",
                                                 rim__matcap=images["matcap"])),
        "+ all of the above, orthographic": ("plain", term(camera__projection="orthographic",
                                                           **full)),
        "normal map": ("maps", term()),
        "normal map + emissive map": ("maps", term(shading__emissive_color=(1.0, 1.0, 1.0,
                                                                              1.0))),
        "normal map + rim map (fresnel)": ("maps", term(**fresnel)),
        "normal map + UV animation mask": ("maps", term(uv_animation__scroll_x=0.1)),
        "full set (every term, every map)": ("maps", term(**{
            **full, "shading__emissive_color": (1.0, 1.0, 1.0, 1.0)})),
    }


def measure(ctx: moderngl.Context, renderers: dict[str, Renderer], target: OffscreenTarget,
            variants: dict[str, tuple[str, Settings]], rounds: int,
            size: tuple[int, int]) -> dict[str, tuple[float, float]]:
    """Median (CPU, wall) seconds per frame of each variant, interleaved, order rotating."""
    names = list(variants)

    def draw(name: str) -> None:
        which, settings = variants[name]
        renderers[which].render(target.framebuffer, settings, size)

    for name in names:  # compile every program and read every image before the clock
        draw(name)
    ctx.finish()
    return interleaved_medians(ctx, names, draw, rounds)


def report_lines(measured: dict[str, tuple[float, float]], mesh: str,
                 size: tuple[int, int], rounds: int) -> list[str]:
    lines = ["", "## MToon terms against the plain cel frame", "",
             f"{mesh} at {size[0]}x{size[1]}, one directional light, no outline, no MSAA; "
             f"medians of {rounds} interleaved rounds; CPU = this process's CPU time per "
             f"frame; maps {MAP_SIZE}x{MAP_SIZE}; orthographic rows against the orthographic "
             f"cel frame.", ""]
    normal_cpu = measured["normal map"][0]
    rows = []
    for name, (cpu, wall) in measured.items():
        cel_cpu, cel_wall = measured["cel, orthographic" if "orthographic" in name else "cel"]
        own = f"{cpu / normal_cpu:.3f}x" if name.startswith("normal map +") else ""
        rows.append([name, f"{1000 * cpu:.0f}", f"{cpu / cel_cpu:.3f}x", own,
                     f"{1000 * wall:.0f}", f"{wall / cel_wall:.2f}x"])
    lines.append(table(["frame", "CPU ms", "CPU / cel", "CPU / normal map", "wall ms",
                        "wall / cel"], rows))
    return lines


def run_section(ctx: moderngl.Context, cache: MeshCache, config: BenchConfig,
                say: Callable[[str], None]) -> list[str]:
    """The section as ``bench.run`` calls it (``cache``: its ``MeshCache``); report lines."""
    from celviewer.bench import meshes

    triangles, size = config.target_size, config.resolutions[0]
    generated, plain_mesh = cache.generated("sphere", triangles)
    rounds = max(config.frames // 2, 3)
    folder = Path(config.cache) / "mtoon-maps"
    folder.mkdir(parents=True, exist_ok=True)
    images = {}
    for slot in LOOK_IMAGES:
        path = folder / f"{slot}.png"
        if not path.exists():
            Image.fromarray(map_image(slot)).save(path)
        images[slot] = str(path)
    with ctx:  # current again: an earlier section's f3d window may have taken it
        renderers = {"plain": Renderer(ctx), "maps": Renderer(ctx)}
        target = OffscreenTarget(ctx, size)
        try:
            renderers["plain"].set_mesh(plain_mesh)
            renderers["maps"].set_mesh(_maps_mesh(generated))
            say(f"mtoon: {meshes.format_count(triangles)}, {rounds} rounds")
            measured = measure(ctx, renderers, target, mtoon_variants(images), rounds, size)
        finally:
            target.release()
            for renderer in renderers.values():
                renderer.release()
    return report_lines(measured, f"sphere-{meshes.format_count(triangles)}", size, rounds)
