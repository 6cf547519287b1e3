"""The ``look`` section: what the look terms add to the plain cel frame (issue 10's row).

The UV sphere of the target size at the first resolution (1280x720 by default), one
directional light, no outline, per-pixel cel; each term alone and all three (shade colour,
highlight 0.03, rim 0.25, as the frame table's ``+look``), with a perspective and an
orthographic camera, interleaved round by round. Besides wall time, the process's CPU time
per frame (llvmpipe's threads work inside this process): on a machine shared with other work,
wall time moves by 10-20% between runs while the CPU time of the same frame moves by 1-2%, so
the CPU ratios say what a term costs.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import moderngl

from celviewer.bench.report import table
from celviewer.bench.timing import interleaved_medians
from celviewer.core.render.offscreen import OffscreenTarget
from celviewer.core.render.renderer import Renderer
from celviewer.options import Settings

if TYPE_CHECKING:
    from celviewer.bench.meshes import MeshCache
    from celviewer.bench.plan import BenchConfig

#: Variant -> (shade colour, highlight, rim, orthographic camera).
VARIANTS: dict[str, tuple[bool, bool, bool, bool]] = {
    "cel": (False, False, False, False),
    "+ shade colour": (True, False, False, False),
    "+ highlight": (False, True, False, False),
    "+ rim": (False, False, True, False),
    "+ all three": (True, True, True, False),
    "cel, orthographic": (False, False, False, True),
    "+ all three, orthographic": (True, True, True, True),
}


def look_settings(msaa: int, shade: bool, highlight: bool, rim: bool,
                  orthographic: bool) -> Settings:
    settings = Settings()
    settings.view.msaa = msaa
    settings.outline.enabled = False
    if shade:
        settings.shading.shade_color = (0.55, 0.45, 0.7, 1.0)
    if highlight:
        settings.highlight.size = 0.03
    if rim:
        settings.rim.width = 0.25
    if orthographic:
        settings.camera.projection = "orthographic"
    return settings


def measure(ctx: moderngl.Context, renderer: Renderer, target: OffscreenTarget, msaa: int,
            rounds: int, size: tuple[int, int]) -> dict[str, tuple[float, float]]:
    """Median (CPU, wall) seconds per frame of each variant, interleaved, order rotating."""
    names = list(VARIANTS)
    settings = {name: look_settings(msaa, *VARIANTS[name]) for name in names}
    for name in names:  # compile every program before the clock
        renderer.render(target.framebuffer, settings[name], size)
    ctx.finish()
    return interleaved_medians(
        ctx, names, lambda name: renderer.render(target.framebuffer, settings[name], size),
        rounds)


def report_lines(results: dict[int, dict[str, tuple[float, float]]], mesh: str,
                 size: tuple[int, int], rounds: int) -> list[str]:
    lines = ["", "## Look terms (highlight, rim, shade colour) against the plain cel frame", "",
             f"{mesh} at {size[0]}x{size[1]}, one directional light, no outline; medians of "
             f"{rounds} interleaved rounds; CPU = this process's CPU time per frame.", ""]
    rows = []
    for msaa, measured in results.items():
        for name, (cpu, wall) in measured.items():
            against = measured["cel, orthographic" if "orthographic" in name else "cel"]
            rows.append([msaa, name, f"{1000 * cpu:.0f}", f"{cpu / against[0]:.3f}x",
                         f"{1000 * wall:.0f}", f"{wall / against[1]:.2f}x"])
    lines.append(table(["MSAA", "frame", "CPU ms", "CPU / cel", "wall ms", "wall / cel"],
                       rows))
    return lines


def run_section(ctx: moderngl.Context, cache: MeshCache, config: BenchConfig,
                say: Callable[[str], None]) -> list[str]:
    """The section as ``bench.run`` calls it (``cache``: its ``MeshCache``); report lines."""
    from celviewer.bench import meshes

    triangles, size = config.target_size, config.resolutions[0]
    mesh = cache.generated("sphere", triangles)[1]
    rounds = max(config.frames // 2, 3)
    with ctx:  # current again: an earlier section's f3d window may have taken it
        renderer = Renderer(ctx)
        target = OffscreenTarget(ctx, size)
        results = {}
        try:
            renderer.set_mesh(mesh)
            for msaa in (4, 0):
                say(f"look: {meshes.format_count(triangles)}, MSAA {msaa}")
                results[msaa] = measure(ctx, renderer, target, msaa, rounds, size)
        finally:
            target.release()
            renderer.release()
    return report_lines(results, f"sphere-{meshes.format_count(triangles)}", size, rounds)
