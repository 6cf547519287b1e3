"""One mesh's export: load it once, render every frame of every variant with one renderer,
write its outputs. Runs in the CLI's process, in a batch worker or in a Dask task.

Finished files go to a ``Sink``: by default each is written atomically where ``-o`` says; a
Dask worker without a shared filesystem collects the bytes for the client to write instead,
so every way of running writes the same bytes."""

from __future__ import annotations

import os
import socket
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from celviewer.core.errors import CelviewerError
from celviewer.core.image import encode_png
from celviewer.core.io.opening import KEEP, Opening, apply_opening
from celviewer.export.plan import OutputKind, check_passes, job_outputs, mesh_stem
from celviewer.export.sheet import Variant, compose_sheet, sheet_size
from celviewer.export.turntable import turned_settings, turntable_angles
from celviewer.export.writers import (
    encode_animated,
    encode_video,
    video_problem,
    write_bytes,
)
from celviewer.options import Settings

if TYPE_CHECKING:
    import moderngl

    from celviewer.core.meshdata import RenderMesh
    from celviewer.core.render.renderer import Renderer

#: Called after each rendered frame with (frames done, frames in all).
Progress = Callable[[int, int], None]
#: Takes each finished file of a job: (its path, its encoded bytes).
Sink = Callable[[Path, bytes], None]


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
    #: What is left to the file when it is read (``core.io.opening``: its look, the options
    #: the user gave winning, its framing and key light); KEEP: a session was given.
    opening: Opening = KEEP
    #: ``--skip-existing``: frames of a sequence that exist are kept, not drawn again.
    skip_existing: bool = False

    @property
    def settings(self) -> Settings:
        """The first variant's settings: the mesh, size and transparency of every cell."""
        return self.variants[0].settings

    @property
    def is_sheet(self) -> bool:
        return len(self.variants) > 1

    @property
    def passes(self) -> list[str]:
        """The render passes each picture is written as (none: the picture alone)."""
        return list(self.settings.export.passes)

    def outputs(self) -> list[Path]:
        return job_outputs(self.template, mesh_stem(self.mesh), self.kind, self.turntable,
                           self.passes)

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
    #: Outputs that existed and were kept (``--skip-existing``).
    kept: list[Path] = field(default_factory=list)
    seconds: float = 0.0
    #: Where it ran: a Dask worker's address, or host:pid.
    worker: str = ""
    #: "timeout" when a Dask task ran past ``--task-timeout``, "skipped" when every output
    #: existed; otherwise the status follows ``error``.
    outcome: str = ""

    @property
    def status(self) -> str:
        """"ok", "failed", "timeout" or "skipped" (the manifest's word)."""
        return self.outcome or ("failed" if self.error is not None else "ok")


def this_worker() -> str:
    """How a result names the process that made it when no Dask worker did."""
    return f"{socket.gethostname()}:{os.getpid()}"


def file_sink(job: Job) -> Sink:
    """Write each finished file where ``-o`` says, atomically, overwriting only with --force."""
    def write(path: Path, data: bytes) -> None:
        write_bytes(path, data, overwrite=job.force)

    return write


def check_job(job: Job) -> None:
    """Problems found before any rendering: a video that cannot be written here, render
    passes where they cannot be written."""
    check_passes(job.template, job.kind, job.passes)
    if job.passes and job.is_sheet:
        raise CelviewerError(job.outputs()[0].name, "render passes are written of one view, "
                                                   "not of a sheet")
    if job.kind.kind == "svg" and job.is_sheet:
        raise CelviewerError(job.outputs()[0].name, "an .svg holds one view: write a sheet "
                                                   "as .png")
    if job.kind.kind == "video":
        size = sheet_size(job.size, len(job.variants)) if job.is_sheet else job.size
        problem = video_problem(job.outputs()[0].name, size)
        if problem is not None:
            raise problem


def load_for_render(job: Job) -> RenderMesh:
    """The job's mesh as its settings ask for it, through the user's cache of prepared
    meshes (core/io/prepared.py); a new entry is written while the frames render."""
    from celviewer.core.cache import default_cache
    from celviewer.core.io.prepared import load_prepared

    settings = job.settings
    if settings.mesh.path is None:  # jobs are made for mesh files
        raise ValueError(f"{job.mesh}: the job's settings name no mesh file")
    return load_prepared(settings.mesh.path, texture=settings.mesh.texture,
                         crease_angle=settings.mesh.crease_angle, up=settings.mesh.up,
                         cache=default_cache(), background=True)


def _unmatched_overrides(settings: Settings, mesh: RenderMesh) -> list[str]:
    """A warning for each material look that names no material of the mesh."""
    names = [material.name for material in mesh.source.materials]
    return [f"{mesh.name}: has no material {name!r} (it has "
            f"{', '.join(repr(n) for n in names) or 'none'}), so its look does nothing."
            for name in settings.materials if name not in names]


def open_variants(job: Job, mesh: RenderMesh) -> None:
    """Give each variant of ``job`` what its opening leaves to ``mesh``'s file
    (``core.io.opening``): the look it opens in, the options the user gave winning, its
    framing (once for the whole turn of a turntable) and the key light from the camera. A
    Dask frame task's copy of a job that meets the renderer kept from an earlier frame of it
    is opened here too."""
    width, height = job.size
    turn = turntable_angles(job.turntable) if job.turntable is not None else None
    for variant in job.variants:
        apply_opening(variant.settings, mesh, width / height, job.opening, turn)


def prepared_renderer(job: Job, ctx: moderngl.Context) -> tuple[Renderer, JobResult]:
    """A renderer holding ``job``'s mesh, and the result its frames will fill in (warnings,
    triangles). Errors propagate (CelviewerError, OSError)."""
    from celviewer.core.geometry.lines import prepare
    from celviewer.core.render.renderer import Renderer

    result = JobResult(job.mesh)
    mesh = load_for_render(job)
    open_variants(job, mesh)
    prepare(mesh, job.settings)  # line edges and smoothed normals, before the first frame
    result.warnings = [*mesh.source.warnings, *_unmatched_overrides(job.settings, mesh)]
    if job.settings.shading.mode == "textured" and mesh.texture is None:
        # as in the window: the picture is still made, cel-shaded
        result.warnings.append(f"{mesh.name}: has no texture, so --mode textured draws it "
                               "cel-shaded (name one with --texture FILE).")
    result.triangles = mesh.triangle_count
    renderer = Renderer(ctx)
    try:
        renderer.set_mesh(mesh)
    except BaseException:
        renderer.release()
        raise
    return renderer, result


def run_job(job: Job, ctx: moderngl.Context | None = None, progress: Progress | None = None,
            sink: Sink | None = None) -> JobResult:
    """Render ``job``'s outputs and hand each to ``sink`` (by default, write it). Errors
    propagate (CelviewerError, OSError)."""
    from celviewer.core.render.offscreen import create_context

    started = time.perf_counter()
    owned_ctx = ctx is None
    ctx = ctx or create_context()
    try:
        renderer, result = prepared_renderer(job, ctx)
        try:
            result.written = _render_and_write(job, renderer, progress, sink or file_sink(job))
            result.warnings.extend(dict.fromkeys(renderer.warnings))  # images a look names
        finally:
            renderer.release()
    finally:
        if owned_ctx:
            ctx.release()
        from celviewer.core.cache import BACKGROUND

        BACKGROUND.wait()  # the mesh's cache entry, written while the frames rendered
    result.kept = [path for path in job.outputs() if path not in result.written]
    result.seconds = time.perf_counter() - started
    result.worker = this_worker()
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


def render_frame(job: Job, renderer: Renderer, frame: int | None) -> np.ndarray:
    """Frame ``frame`` of the job's turntable (None: the one picture)."""
    if frame is None:
        return render_view(job, renderer, None)
    assert job.turntable is not None
    # a turntable moves on in time too, a frame a frame (MToon's UV animation)
    return render_view(job, renderer, turntable_angles(job.turntable)[frame], frame / job.fps)


def pass_files(job: Job, renderer: Renderer, frame: int | None) -> list[bytes]:
    """The job's render passes of frame ``frame`` (None: the one picture), as PNGs in the
    order of ``job.passes``."""
    from celviewer.core.image import encode_png_with_text
    from celviewer.core.render.render_passes import render_passes

    settings = job.settings
    if frame is not None:
        assert job.turntable is not None
        settings = turned_settings(settings, turntable_angles(job.turntable)[frame])
        settings.export.time += frame / job.fps
    images = render_passes(renderer, settings, job.size, job.passes)
    return [encode_png_with_text(image.pixels, image.text, keep_alpha=image.alpha)
            for image in images.values()]


def png_bytes(job: Job, image: np.ndarray) -> bytes:
    return encode_png(image, keep_alpha=job.settings.view.transparent)


def encode_turntable(job: Job, frames: list[np.ndarray]) -> bytes:
    """The job's animated picture or video of ``frames``."""
    if job.kind.kind == "video":
        return encode_video(frames, job.kind.suffix, job.fps)
    return encode_animated(frames, job.kind.suffix, job.fps,
                           keep_alpha=job.settings.view.transparent)


def _render_and_write(job: Job, renderer: Renderer, progress: Progress | None,
                      sink: Sink) -> list[Path]:
    outputs = job.outputs()
    if job.kind.kind == "svg":
        from celviewer.export.svg import render_svg

        settings = job.settings
        text = render_svg(renderer, settings, job.size, fills=settings.export.svg_fills)
        sink(outputs[0], text.encode("utf-8"))
        if progress:
            progress(1, 1)
        return outputs
    if job.passes:
        pictures: list[int | None] = [None] if job.turntable is None else \
            list(range(job.turntable))
        count = len(job.passes)
        done: list[Path] = []
        for k, picture in enumerate(pictures):
            paths = outputs[k * count:(k + 1) * count]
            missing = [not (job.skip_existing and path.exists()) for path in paths]
            if any(missing):
                files = pass_files(job, renderer, picture)
                for path, data, write in zip(paths, files, missing, strict=True):
                    if write:
                        sink(path, data)
                        done.append(path)
            if progress:
                progress(k + 1, len(pictures))
        return done
    if job.turntable is None:
        sink(outputs[0], png_bytes(job, render_frame(job, renderer, None)))
        if progress:
            progress(1, 1)
        return outputs
    frames: list[np.ndarray] = []
    written: list[Path] = []
    for k in range(job.turntable):
        if job.kind.kind == "frames":  # streamed: a long sequence is never all in memory
            if not (job.skip_existing and outputs[k].exists()):
                sink(outputs[k], png_bytes(job, render_frame(job, renderer, k)))
                written.append(outputs[k])
        else:
            frames.append(render_frame(job, renderer, k))
        if progress:
            progress(k + 1, job.turntable)
    if job.kind.kind == "frames":
        return written
    sink(outputs[0], encode_turntable(job, frames))
    return outputs
