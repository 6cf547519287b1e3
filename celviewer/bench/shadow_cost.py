"""The ``shadows`` section: what one directional light's cast shadow adds to the cel frame,
and what a light drag costs with shadows on (issue 24's rows).

The UV sphere of the target size and one of 100k triangles at the first resolution (1280x720
by default), one directional light, no outline, no MSAA. Per mesh: the frame without shadows
and with them, per pixel and per vertex, and the frame of a light drag (the light moves every
frame, so its shadow map is redrawn every frame: the map's update plus the frame), drawn as
the window draws it (a moving frame: a draft map looked up at the vertices) and as a still
frame (the whole map, looked up per pixel: what a drag cost before drafts), all interleaved
round by round. The drag frames have a renderer of their own each, so the maps they redraw
are not the still frames' maps. As in the look section, the process's CPU time per frame (llvmpipe
works in this process's threads) is the steady measure on a shared machine; wall time too.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING

import moderngl

from celviewer.bench.report import table
from celviewer.bench.timing import interleaved_medians
from celviewer.core.render.offscreen import OffscreenTarget
from celviewer.core.render.renderer import Renderer
from celviewer.options import Light, LightingPath, Settings

if TYPE_CHECKING:
    from celviewer.bench.meshes import MeshCache
    from celviewer.bench.plan import BenchConfig

#: The mesh the drag row of the issue is stated for.
DRAG_TRIANGLES = 100_000
#: Variant -> (lighting path, shadows on, the light moves every frame, a moving frame).
VARIANTS: dict[str, tuple[LightingPath, bool, bool, bool]] = {
    "no shadows": ("pixel", False, False, False),
    "directional shadow": ("pixel", True, False, False),
    "light drag, shadow": ("pixel", True, True, True),
    "light drag, whole map (before)": ("pixel", True, True, False),
    "no shadows, per vertex": ("vertex", False, False, False),
    "directional shadow, per vertex": ("vertex", True, False, False),
}
#: Where each variant's ratio is taken against.
AGAINST = {"no shadows": "no shadows", "directional shadow": "no shadows",
           "light drag, shadow": "no shadows", "light drag, whole map (before)": "no shadows",
           "no shadows, per vertex": "no shadows, per vertex",
           "directional shadow, per vertex": "no shadows, per vertex"}
#: Two places of the dragged light, a step of a drag apart.
DRAG_LIGHTS = (Light(vector=(0.45, 0.55, 0.7)), Light(vector=(0.47, 0.55, 0.69)))


def shadow_settings(path: LightingPath, shadows: bool) -> Settings:
    settings = Settings()
    settings.view.msaa = 0
    settings.outline.enabled = False
    settings.shading.lighting = path
    settings.shadows.enabled = shadows
    settings.lights = [replace(DRAG_LIGHTS[0])]
    return settings


def measure(ctx: moderngl.Context, renderers: dict[str, Renderer], target: OffscreenTarget,
            rounds: int, size: tuple[int, int]) -> dict[str, tuple[float, float]]:
    """Median (CPU, wall) seconds per frame of each variant, interleaved, order rotating;
    ``renderers``: each variant's."""
    names = list(VARIANTS)
    settings = {name: shadow_settings(*VARIANTS[name][:2]) for name in names}
    for name in names:  # compile every program and draw every map before the clock
        renderers[name].render(target.framebuffer, settings[name], size,
                               moving=VARIANTS[name][3])
        if VARIANTS[name][2]:  # and a drag's draft
            settings[name].lights = [replace(DRAG_LIGHTS[1])]
            renderers[name].render(target.framebuffer, settings[name], size,
                                   moving=VARIANTS[name][3])
    ctx.finish()
    def move_the_light(name: str, index: int) -> None:
        if VARIANTS[name][2]:  # the light has moved since its last frame
            settings[name].lights = [replace(DRAG_LIGHTS[index % 2])]

    return interleaved_medians(
        ctx, names, lambda name: renderers[name].render(target.framebuffer, settings[name],
                                                        size, moving=VARIANTS[name][3]),
        rounds, before=move_the_light)


def report_lines(results: dict[str, dict[str, tuple[float, float]]], size: tuple[int, int],
                 rounds: int) -> list[str]:
    lines = ["", "## Cast shadows: one directional light's shadow against the frame without",
             "", f"UV spheres at {size[0]}x{size[1]}, one directional light, no outline, no "
             f"MSAA; medians of {rounds} interleaved rounds; CPU = this process's CPU time "
             "per frame. Light drag: the light moves every frame, so its map is redrawn "
             "every frame, as a draft in the window's moving frames; 'whole map (before)' "
             "draws the drag as a still frame, as every drag did before drafts (target: a "
             "drag at 100k triangles under 1.5x the frame without shadows; a shadowed frame "
             "at 1.3M under 1.5x).", ""]
    rows = []
    for mesh, measured in results.items():
        for name, (cpu, wall) in measured.items():
            against = measured[AGAINST[name]]
            rows.append([mesh, name, f"{1000 * cpu:.0f}", f"{cpu / against[0]:.2f}x",
                         f"{1000 * wall:.0f}", f"{wall / against[1]:.2f}x"])
    lines.append(table(["mesh", "frame", "CPU ms", "CPU / no shadows", "wall ms",
                        "wall / no shadows"], rows))
    return lines


def run_section(ctx: moderngl.Context, cache: MeshCache, config: BenchConfig,
                say: Callable[[str], None]) -> list[str]:
    """The section as ``bench.run`` calls it (``cache``: its ``MeshCache``); report lines."""
    from celviewer.bench import meshes

    size = config.resolutions[0]
    rounds = max(config.frames // 2, 3)
    counts = sorted({config.target_size, min(DRAG_TRIANGLES, config.target_size)})
    results: dict[str, dict[str, tuple[float, float]]] = {}
    with ctx:  # current again: an earlier section's f3d window may have taken it
        for triangles in counts:
            mesh = cache.generated("sphere", triangles)[1]
            # the still frames share one renderer; each drag has its own (its maps move)
            shared = Renderer(ctx)
            renderers = {name: Renderer(ctx) if VARIANTS[name][2] else shared
                         for name in VARIANTS}
            target = OffscreenTarget(ctx, size)
            try:
                for renderer in {id(r): r for r in renderers.values()}.values():
                    renderer.set_mesh(mesh)
                say(f"shadows: {meshes.format_count(triangles)}")
                results[f"sphere-{meshes.format_count(triangles)}"] = measure(
                    ctx, renderers, target, rounds, size)
            finally:
                target.release()
                for renderer in {id(r): r for r in renderers.values()}.values():
                    renderer.release()
    return report_lines(results, size, rounds)
