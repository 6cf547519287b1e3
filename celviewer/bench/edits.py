"""What an edit costs: a ramp texel, a ramp stop drag (bakes + upload), a light move
(both lighting paths), an outline width.

Two views of each edit. Direct: the work the renderer does for it, timed on its
own many times (the ramp upload, the light uniforms, ``vertex_shade`` plus the
buffer write). End to end: frames that carry the edit interleaved with frames
that do not, on one renderer; the difference of the medians. On a busy
two-core machine the end-to-end difference is within the noise for the cheap
edits, which is itself the answer, so the direct numbers carry the targets.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import moderngl
import numpy as np

import celviewer.core.render.fill_pass as fill_pass_module
import celviewer.core.shading.lights as lights_module
from celviewer.bench.timing import Rounds, frame_seconds, median
from celviewer.core.io import RenderMesh
from celviewer.core.render.offscreen import OffscreenTarget
from celviewer.core.render.programs import light_uniforms
from celviewer.core.render.renderer import Renderer
from celviewer.core.render.uniforms import set_uniforms
from celviewer.core.shading.lights import pack_lights, vertex_shade
from celviewer.core.shading.stops import bake, stops_ramp, texel_ramp
from celviewer.options import Light, Settings


@dataclass
class EditCost:
    """One edit on one mesh."""

    edit: str
    mesh: str
    vertices: int
    direct_seconds: float  # the edit's own work, median
    frame_seconds: float  # a frame without the edit, median
    edited_frame_seconds: float  # a frame that carries the edit, median
    counts: dict[str, int] = field(default_factory=dict)  # calls seen during edited frames

    @property
    def share_of_frame(self) -> float:
        return self.direct_seconds / self.frame_seconds

    @property
    def per_million_vertices(self) -> float:
        return self.direct_seconds / (self.vertices / 1e6)


def _direct(ctx: moderngl.Context, work: Callable[[int], None], repeats: int) -> float:
    """Median time of ``work(i)`` followed by ``ctx.finish()``."""
    times = []
    for i in range(repeats):
        ctx.finish()
        start = time.perf_counter()
        work(i)
        ctx.finish()
        times.append(time.perf_counter() - start)
    return median(times)


class _CallCounter:
    """Counts calls of a module-level function the renderer looks up at call time."""

    def __init__(self, module: Any, name: str) -> None:
        self.module, self.name = module, name
        self.original = getattr(module, name)
        self.calls = 0

    def __enter__(self) -> _CallCounter:
        def counting(*args: Any, **kwargs: Any) -> Any:
            self.calls += 1
            return self.original(*args, **kwargs)

        setattr(self.module, self.name, counting)
        return self

    def __exit__(self, *_: object) -> None:
        setattr(self.module, self.name, self.original)


def _end_to_end(ctx: moderngl.Context, renderer: Renderer, target: OffscreenTarget,
                settings: Settings, size: tuple[int, int], edit: Callable[[int], None],
                frames: int, counted: tuple[str, ...] = ()) -> tuple[float, float, dict[str, int]]:
    """Median frame without and with ``edit`` applied to ``settings`` just before the frame.

    Both closures draw the same settings object: the still frame follows an edited one
    and finds nothing changed, the edited frame changes one thing.
    """
    framebuffer = target.framebuffer
    step = [0]
    counters = {name: _CallCounter(fill_pass_module, name) for name in counted}

    def edited() -> None:
        step[0] += 1
        edit(step[0])
        for counter in counters.values():
            counter.__enter__()
        try:
            renderer.render(framebuffer, settings, size)
        finally:
            for counter in counters.values():
                counter.__exit__()

    if frames <= 0:
        edit(1)
        return float("nan"), float("nan"), {}
    rounds = Rounds(ctx)
    rounds.add("still", lambda: renderer.render(framebuffer, settings, size), frames)
    rounds.add("edited", edited, frames)
    series = rounds.run()
    return (series["still"].median, series["edited"].median,
            {name: c.calls for name, c in counters.items()})


def measure_edits(ctx: moderngl.Context, mesh: RenderMesh, name: str, size: tuple[int, int],
                  frames: int, repeats: int = 200) -> list[EditCost]:
    """All edits on one mesh at one size; the frame is cel + one light + silhouette, MSAA 4.

    ``frames`` 0 skips the end-to-end frames (the direct costs are still measured); the
    share of a frame then uses one frame measured here.
    """
    renderer = Renderer(ctx)
    renderer.set_mesh(mesh)
    target = OffscreenTarget(ctx, size)
    vertices = len(mesh.positions)
    results: list[EditCost] = []
    try:
        settings = Settings()
        settings.outline.method = "silhouette"

        # --- ramp: N texels --------------------------------------------------------------
        texels = np.asarray(settings.ramp.texels, dtype="f4")
        variants = [texels, texels.copy()]
        variants[1][5] = (0.25, 0.5, 0.75)
        direct = _direct(ctx, lambda i: renderer.set_ramp(texel_ramp(variants[i % 2])), repeats)

        def ramp_edit(step: int) -> None:
            settings.ramp.texels[5] = (0.2 + 0.1 * (step % 2), 0.4, 0.6)

        still, edited, _ = _end_to_end(ctx, renderer, target, settings, size, ramp_edit, frames)
        if frames <= 0:
            still = median([frame_seconds(ctx, lambda: renderer.render(target.framebuffer,
                                                                       settings, size))
                            for _ in range(3)])
        frame = still
        results.append(EditCost("ramp texel", name, vertices, direct, still, edited))

        # --- ramp stop drag: one move of a stop = the N texels and the full-precision ramp
        # the shader samples baked, and the latter uploaded
        stops = list(settings.ramp.stops)

        def drag(i: int) -> None:
            stops[1] = (0.25 + 0.001 * i, stops[1][1])
            count = len(settings.ramp.texels)
            bake(stops, settings.ramp.interpolation, count)
            renderer.set_ramp(stops_ramp(stops, settings.ramp.interpolation, count))

        direct = _direct(ctx, drag, repeats)
        results.append(EditCost("ramp stop drag", name, vertices, direct, frame, float("nan")))

        # --- light move, per pixel: uniforms only ----------------------------------------
        lights = [Light(vector=(0.45, 0.55, 0.7)), Light(vector=(0.5, 0.5, 0.7))]
        settings.lights = lights[:1]
        program = renderer.mesh_program(settings)

        def uniforms(i: int) -> None:
            set_uniforms(program, light_uniforms(pack_lights([lights[i % 2]]), colours=False))

        direct = _direct(ctx, uniforms, repeats)

        def move(step: int) -> None:
            settings.lights = [Light(vector=(0.45 + 0.05 * (step % 2), 0.55, 0.7))]

        still, edited, counts = _end_to_end(ctx, renderer, target, settings, size, move, frames,
                                            ("vertex_shade",))
        results.append(EditCost("light move, per pixel", name, vertices, direct,
                                frame if frames <= 0 else still, edited, counts))

        # --- light move, per vertex: vertex_shade + one float per vertex -------------------
        settings.shading.lighting = "vertex"
        buffer = ctx.buffer(reserve=max(vertices, 1) * 4, dynamic=True)
        # A lights module that caches per-mesh terms (the proposed ``vertex_terms``) is timed
        # the way a renderer would use it: terms made once per mesh, not per move.
        make_terms = getattr(lights_module, "vertex_terms", None)
        terms = make_terms(mesh.positions, mesh.normals) if make_terms is not None else None
        try:
            for label, light_set in (
                    ("1 directional", [Light(vector=(0.45, 0.55, 0.7))]),
                    ("1 point", [Light(kind="point", vector=(0.8, 0.9, 1.2), radius=2.5)]),
                    ("8 directional", [Light(vector=(0.45 + 0.1 * k, 0.55, 0.7 - 0.1 * k))
                                       for k in range(8)])):
                packed = pack_lights(light_set)

                def shade(_: int, packed: Any = packed) -> None:
                    if terms is None:
                        values = vertex_shade(mesh.positions, mesh.normals, packed)
                    else:
                        values = vertex_shade(mesh.positions, mesh.normals, packed, "max",
                                              terms)
                    buffer.write(values.tobytes())

                direct = _direct(ctx, shade, max(10, repeats // 20))
                settings.lights = list(light_set)
                base = [tuple(light.vector) for light in light_set]

                def move_all(step: int, base: list = base, light_set: list = light_set) -> None:
                    offset = 0.05 * (step % 2)
                    settings.lights = [Light(kind=light.kind, vector=(v[0] + offset, v[1], v[2]),
                                             radius=light.radius)
                                       for light, v in zip(light_set, base, strict=True)]

                still, edited, counts = _end_to_end(ctx, renderer, target, settings, size,
                                                    move_all, frames, ("vertex_shade",))
                results.append(EditCost(f"light move, per vertex, {label}", name, vertices,
                                        direct, frame if frames <= 0 else still, edited, counts))
        finally:
            buffer.release()
        settings.shading.lighting = "pixel"
        settings.lights = [Light()]

        # --- outline width: one uniform ----------------------------------------------------
        def width(step: int) -> None:
            settings.outline.width = 3.0 + (step % 2)

        still, edited, _ = _end_to_end(ctx, renderer, target, settings, size, width, frames)
        results.append(EditCost("outline width", name, vertices, float("nan"),
                                frame if frames <= 0 else still, edited))
    finally:
        target.release()
        renderer.release()
    return results
