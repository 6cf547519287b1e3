"""One mesh's export: load it once, render every frame of every variant with one renderer,
write its outputs. Runs in the CLI's process or in a batch worker."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from celviewer.export.plan import OutputKind, job_outputs, mesh_stem
from celviewer.export.sheet import Variant, compose_sheet, sheet_size
from celviewer.export.turntable import turned_settings, turntable_angles
from celviewer.export.writers import (
    encode_animated,
    encode_video,
    video_problem,
    write_bytes,
    write_png,
)
from celviewer.options import Settings

if TYPE_CHECKING:
    import moderngl

    from celviewer.core.meshdata import RenderMesh
    from celviewer.core.render.renderer import Renderer

#: Called after each rendered frame with (frames done, frames in all).
Progress = Callable[[int, int], None]


@dataclass
class Job:
    """What one mesh's export needs; picklable, for worker processes. Every variant
    carries the settings of this mesh (its path and texture included)."""

    mesh: str
    variants: list[Variant]
    template: str
    kind: OutputKind
    turntable: int | None = None
    fps: float = 24.0
    force: bool = False
    #: The options the user gave, which win over the look the file opens in
    #: (``core.io.opening``); None: a session was given, which wins whole.
    opening: tuple[str, ...] | None = ()

    @property
    def settings(self) -> Settings:
        """The first variant's settings: the mesh, size and transparency of every cell."""
        return self.variants[0].settings

    @property
    def is_sheet(self) -> bool:
        return len(self.variants) > 1

    def outputs(self) -> list[Path]:
        return job_outputs(self.template, mesh_stem(self.mesh), self.kind, self.turntable)

    @property
    def size(self) -> tuple[int, int]:
        return self.settings.export.size


@dataclass
class JobResult:
    mesh: str
    written: list[Path] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    error: str | None = None
    triangles: int = 0


def check_job(job: Job) -> None:
    """Problems found before any rendering: a video that cannot be written here."""
    if job.kind.kind == "video":
        size = sheet_size(job.size, len(job.variants)) if job.is_sheet else job.size
        problem = video_problem(job.outputs()[0].name, size)
        if problem is not None:
            raise problem


def load_for_render(job: Job) -> RenderMesh:
    """The job's mesh as its settings ask for it."""
    from celviewer.core.io import load_mesh

    settings = job.settings
    if settings.mesh.path is None:  # jobs are made for mesh files
        raise ValueError(f"{job.mesh}: the job's settings name no mesh file")
    return load_mesh(settings.mesh.path, texture=settings.mesh.texture,
                     crease_angle=settings.mesh.crease_angle, up=settings.mesh.up)


def _unmatched_overrides(settings: Settings, mesh: RenderMesh) -> list[str]:
    """A warning for each material look that names no material of the mesh."""
    names = [material.name for material in mesh.source.materials]
    return [f"{mesh.name}: has no material {name!r} (it has "
            f"{', '.join(repr(n) for n in names) or 'none'}), so its look does nothing."
            for name in settings.materials if name not in names]


def run_job(job: Job, ctx: moderngl.Context | None = None,
            progress: Progress | None = None) -> JobResult:
    """Render and write ``job``'s outputs. Errors propagate (CelviewerError, OSError)."""
    from celviewer.core.geometry.lines import prepare
    from celviewer.core.render.offscreen import create_context
    from celviewer.core.render.renderer import Renderer

    result = JobResult(job.mesh)
    mesh = load_for_render(job)
    if job.opening is not None:
        from celviewer.core.io.opening import opening_look

        for variant in job.variants:
            variant.settings = opening_look(variant.settings, mesh.source, job.opening)
    prepare(mesh, job.settings)  # line edges and smoothed normals, before the first frame
    result.warnings = [*mesh.source.warnings, *_unmatched_overrides(job.settings, mesh)]
    if job.settings.shading.mode == "textured" and mesh.texture is None:
        # as in the window: the picture is still made, cel-shaded
        result.warnings.append(f"{mesh.name}: has no texture, so --mode textured draws it "
                               "cel-shaded (name one with --texture FILE).")
    result.triangles = mesh.triangle_count
    owned_ctx = ctx is None
    ctx = ctx or create_context()
    renderer = Renderer(ctx)
    try:
        renderer.set_mesh(mesh)
        result.written = _render_and_write(job, renderer, progress)
        result.warnings.extend(dict.fromkeys(renderer.warnings))
    finally:
        renderer.release()
        if owned_ctx:
            ctx.release()
    return result


def render_view(job: Job, renderer: Renderer, degrees: float | None,
                seconds: float = 0.0) -> np.ndarray:
    """One picture of the job: its single variant, or the sheet of all of them, turned by
    ``degrees`` round the turntable (None: as given) and ``seconds`` later."""
    from celviewer.core.render.offscreen import render_image

    cells = []
    for variant in job.variants:
        settings = variant.settings if degrees is None else \
            turned_settings(variant.settings, degrees)
        if seconds:
            settings = settings.copy()
            settings.export.time += seconds
        cells.append(render_image(settings, None, job.size, renderer=renderer))
    if not job.is_sheet:
        return cells[0]
    return compose_sheet(cells, [variant.label for variant in job.variants])


def _render_and_write(job: Job, renderer: Renderer, progress: Progress | None) -> list[Path]:
    outputs = job.outputs()
    keep_alpha = job.settings.view.transparent
    overwrite = job.force
    if job.turntable is None:
        image = render_view(job, renderer, None)
        write_png(outputs[0], image, overwrite=overwrite, keep_alpha=keep_alpha)
        if progress:
            progress(1, 1)
        return outputs
    angles = turntable_angles(job.turntable)
    frames: list[np.ndarray] = []
    written: list[Path] = []
    for k, degrees in enumerate(angles):
        image = render_view(job, renderer, degrees, k / job.fps)  # a turntable moves on in time
        if job.kind.kind == "frames":  # streamed: a long sequence is never all in memory
            write_png(outputs[k], image, overwrite=overwrite, keep_alpha=keep_alpha)
            written.append(outputs[k])
        else:
            frames.append(image)
        if progress:
            progress(k + 1, len(angles))
    if job.kind.kind == "animated":
        data = encode_animated(frames, job.kind.suffix, job.fps, keep_alpha=keep_alpha)
    elif job.kind.kind == "video":
        data = encode_video(frames, job.kind.suffix, job.fps)
    else:
        return written
    write_bytes(outputs[0], data, overwrite=overwrite)
    return outputs
