"""Frame times of the renderer's variants, as ratios to the plain one-pass draw.

One mesh at a time: the renderer variants and the baselines (MSAA 4 and 0)
are measured in interleaved rounds on the same framebuffer, so each ratio
compares frames drawn moments apart.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import moderngl

from celviewer.bench.baseline import PlainDraw
from celviewer.bench.timing import Rounds, probe_seconds
from celviewer.core.io import RenderMesh
from celviewer.core.render.offscreen import OffscreenTarget
from celviewer.core.render.renderer import Renderer
from celviewer.options import Light, Settings

#: A frame slower than this gets ``SLOW_FRAMES`` frames instead of the full count (marked).
SLOW_SECONDS = 3.0
SLOW_FRAMES = 5

#: Eight directional lights around the model, the default one first.
EIGHT_LIGHTS: tuple[tuple[float, float, float], ...] = (
    (0.45, 0.55, 0.7), (-0.6, 0.3, 0.5), (0.2, -0.7, 0.4), (0.8, 0.1, -0.3),
    (-0.3, -0.4, -0.8), (0.0, 1.0, 0.0), (-0.9, -0.1, 0.2), (0.3, 0.2, -0.9),
)


@dataclass(frozen=True)
class Variant:
    """One renderer configuration; everything else stays at the defaults."""

    key: str
    mode: str = "cel"
    lighting: str = "pixel"
    lights: int = 1
    outline: str | None = None
    msaa: int = 4
    #: The look terms beyond the article: highlight, rim and shade colour (look_terms.py).
    look: bool = False

    def settings(self) -> Settings:
        settings = Settings()
        settings.shading.mode = self.mode  # type: ignore[assignment]
        settings.shading.lighting = self.lighting  # type: ignore[assignment]
        settings.lights = [Light(vector=v) for v in EIGHT_LIGHTS[: self.lights]]
        settings.outline.enabled = self.outline is not None
        if self.outline is not None:
            settings.outline.method = self.outline  # type: ignore[assignment]
        settings.view.msaa = self.msaa
        if self.look:
            settings.highlight.size = 0.03
            settings.rim.width = 0.25
            settings.shading.shade_color = (0.55, 0.45, 0.7, 1.0)
        return settings

    @property
    def baseline(self) -> str:
        return f"base{self.msaa}"


#: The columns of the frame table, in order. "+x" is cel per-pixel with outline x.
VARIANTS: dict[str, Variant] = {v.key: v for v in (
    Variant("flat", mode="flat"),
    Variant("cel/px"),
    Variant("cel/vx", lighting="vertex"),
    Variant("textured", mode="textured"),
    Variant("+backface", outline="backface"),
    Variant("+silhouette", outline="silhouette"),
    Variant("+hull", outline="hull"),
    Variant("8L/px", lights=8),
    Variant("8L/vx", lighting="vertex", lights=8),
    Variant("cel/px ms0", msaa=0),
    Variant("+backface ms0", outline="backface", msaa=0),
    Variant("+look", look=True),
    Variant("+look ms0", look=True, msaa=0),
)}

#: What the target "cel + ramp + one light + the article's outline" means here.
TARGET_VARIANT = VARIANTS["+backface"]


@dataclass
class Cell:
    """One measured variant: its median frame, its baseline's, and how many frames."""

    variant: str
    seconds: float
    baseline_seconds: float
    frames: int

    @property
    def ratio(self) -> float:
        return self.seconds / self.baseline_seconds


@dataclass
class FrameRow:
    """All variants of one mesh at one size."""

    mesh: str
    triangles: int
    size: tuple[int, int]
    baselines: dict[int, float]  # msaa -> median seconds of the plain draw
    cells: dict[str, Cell]


def measure_mesh(ctx: moderngl.Context, mesh: RenderMesh, name: str,
                 sizes: Sequence[tuple[int, int]], keys: Sequence[str],
                 frames: int) -> list[FrameRow]:
    """Every variant in ``keys`` at every size, interleaved with the baselines."""
    keys = [k for k in keys if k != "textured" or mesh.texture is not None]
    # Variants with 8 lights get their own renderer: switching between one and eight lights
    # on one renderer would redo the per-vertex shading on every frame, which is a light
    # move (measured separately), not a steady frame.
    renderers = {1: Renderer(ctx), 8: Renderer(ctx)}
    needed = {VARIANTS[k].lights for k in keys}
    for count, renderer in renderers.items():
        if count in needed:
            renderer.set_mesh(mesh)
    plain = PlainDraw(ctx, mesh)
    rows = []
    try:
        for size in sizes:
            rows.append(_measure_size(ctx, renderers, plain, mesh, name, size, keys, frames))
    finally:
        plain.release()
        for renderer in renderers.values():
            renderer.release()
    return rows


def _measure_size(ctx: moderngl.Context, renderers: dict[int, Renderer], plain: PlainDraw,
                  mesh: RenderMesh, name: str, size: tuple[int, int], keys: Sequence[str],
                  frames: int) -> FrameRow:
    target = OffscreenTarget(ctx, size)
    framebuffer = target.framebuffer
    try:
        rounds = Rounds(ctx)
        msaa_values = sorted({VARIANTS[k].msaa for k in keys}, reverse=True)
        for msaa in msaa_values:
            settings = Settings()
            settings.view.msaa = msaa
            rounds.add(f"base{msaa}", _draw(plain, framebuffer, settings, size), frames)
        for key in keys:
            variant = VARIANTS[key]
            draw = _draw(renderers[variant.lights], framebuffer, variant.settings(), size)
            slow = probe_seconds(ctx, draw) > SLOW_SECONDS
            rounds.add(key, draw, SLOW_FRAMES if slow else frames)
        series = rounds.run()
    finally:
        target.release()
    baselines = {m: series[f"base{m}"].median for m in msaa_values}
    cells = {k: Cell(k, series[k].median, baselines[VARIANTS[k].msaa], len(series[k].seconds))
             for k in keys}
    return FrameRow(name, mesh.triangle_count, size, baselines, cells)


def _draw(renderer: Renderer | PlainDraw, framebuffer: moderngl.Framebuffer,
          settings: Settings, size: tuple[int, int]) -> Callable[[], None]:
    def draw() -> None:
        renderer.render(framebuffer, settings, size)

    return draw


def look_target_rows(rows: Sequence[FrameRow]) -> list[list[object]]:
    """The look terms' target rows: ``+look`` against ``cel/px`` (MSAA 4), as (target,
    measured, limit, verdict)."""
    found: list[list[object]] = []
    for row in (r for r in rows if {"cel/px", "+look"} <= set(r.cells)):
        value = row.cells["+look"].seconds / row.cells["cel/px"].seconds
        found.append([f"highlight + rim + shade colour vs the plain cel frame, {row.mesh}, "
                      f"{row.size[0]}x{row.size[1]}, MSAA 4", f"{value:.2f}x", "≤ 1.1x",
                      "holds" if value <= 1.1 else "misses"])
    return found
