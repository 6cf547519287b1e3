"""Export rows: a turntable frame against a single render's frame, and batch throughput
(meshes per second) at one and two worker processes on the real models."""

from __future__ import annotations

import statistics
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import moderngl

from celviewer.bench.meshes import real_models
from celviewer.bench.report import ms, ratio, size_text, table
from celviewer.export.batch import run_batch
from celviewer.export.jobs import Job, load_for_render, render_view
from celviewer.export.plan import output_kind
from celviewer.export.sheet import Variant
from celviewer.export.turntable import turntable_angles
from celviewer.export.writers import encode_animated
from celviewer.options import Settings

if TYPE_CHECKING:
    from celviewer.bench.plan import BenchConfig

TURNTABLE_FRAMES = 12


@dataclass
class TurntableCost:
    mesh: str
    triangles: int
    size: tuple[int, int]
    single: float  # seconds of one picture, renderer and mesh ready (median)
    frame: float  # seconds per turntable frame, rendering only
    with_gif: float  # seconds per frame with the GIF encoded


@dataclass
class BatchCost:
    meshes: int
    size: tuple[int, int]
    seconds: dict[int, float]  # workers -> wall seconds, process start to last file


def _settings(path: Path, size: tuple[int, int]) -> Settings:
    settings = Settings()
    settings.mesh.path = str(path)
    texture = path.with_name(f"{path.stem}_texture.png")
    if texture.exists():
        settings.mesh.texture = str(texture)
    settings.export.size = size
    return settings


def measure_turntable(ctx: moderngl.Context, path: Path, size: tuple[int, int],
                      repeats: int = 5) -> TurntableCost:
    from celviewer.core.render.renderer import Renderer

    job = Job(str(path), [Variant("", _settings(path, size))], "spin.gif",
              output_kind("spin.gif", TURNTABLE_FRAMES), TURNTABLE_FRAMES)
    mesh = load_for_render(job)
    renderer = Renderer(ctx)
    try:
        renderer.set_mesh(mesh)
        render_view(job, renderer, None)  # warm-up: shaders, buffers
        singles = []
        for _ in range(repeats):
            started = time.perf_counter()
            render_view(job, renderer, None)
            singles.append(time.perf_counter() - started)
        started = time.perf_counter()
        frames = [render_view(job, renderer, a) for a in turntable_angles(TURNTABLE_FRAMES)]
        rendered = time.perf_counter() - started
        encode_animated(frames, ".gif", 24.0, keep_alpha=False)
        encoded = time.perf_counter() - started
    finally:
        renderer.release()
    return TurntableCost(path.name, mesh.triangle_count, size, statistics.median(singles),
                         rendered / TURNTABLE_FRAMES, encoded / TURNTABLE_FRAMES)


def measure_batch(paths: Sequence[Path], size: tuple[int, int],
                  workers: Sequence[int] = (1, 2)) -> BatchCost:
    seconds: dict[int, float] = {}
    for count in workers:
        with tempfile.TemporaryDirectory(prefix="celviewer-bench-") as folder:
            template = str(Path(folder) / "{stem}.png")
            jobs = [Job(str(p), [Variant("", _settings(p, size))], template,
                        output_kind(template, None)) for p in paths]
            started = time.perf_counter()
            results = run_batch(jobs, count)
            seconds[count] = time.perf_counter() - started
            failed = [r.error for r in results if r.error]
            if failed:
                raise RuntimeError(failed[0])
    return BatchCost(len(paths), size, seconds)


ExportCosts = tuple[list[TurntableCost], list[BatchCost]]


def run_export(ctx: moderngl.Context, config: BenchConfig,
               say: Callable[[str], None]) -> ExportCosts:
    """The bench's export section: the real models (also under --quick), the first
    resolution."""
    models = config.real or real_models(config.models)
    size = config.resolutions[0]
    turntables = []
    for path in [p for p in models if p.stem in ("spot", "stanford-bunny")]:
        say(f"export: turntable of {path.name}")
        turntables.append(measure_turntable(ctx, path, size))
    batches = []
    if models:
        say(f"export: batch of {len(models)} models at 1 and 2 workers")
        batches.append(measure_batch(models, size))
    return turntables, batches


def format_export(turntables: Sequence[TurntableCost], batches: Sequence[BatchCost]) -> list[str]:
    out: list[str] = []
    if turntables:
        out += ["", f"## Turntable frames ({TURNTABLE_FRAMES} frames; ms)", "",
                "`single`: one picture with the renderer and mesh ready (render + read back, "
                "median of 5); `turntable`: per frame of the turn; `+ GIF`: per frame with "
                "the GIF encoded.", ""]
        out.append(table(["mesh", "triangles", "size", "single", "turntable", "ratio",
                          "+ GIF", "ratio"],
                         [[t.mesh, t.triangles, size_text(t.size), ms(t.single), ms(t.frame),
                           ratio(t.frame / t.single), ms(t.with_gif),
                           ratio(t.with_gif / t.single)] for t in turntables]))
    for b in batches:
        out += ["", f"## Batch of {b.meshes} real models to PNG at {size_text(b.size)}", "",
                "Wall time of `run_batch` from the first worker's start to the last file "
                "(each worker loads, renders, writes; spawned workers import celviewer and "
                "create their EGL context first).", ""]
        base = b.seconds[min(b.seconds)]
        out.append(table(["workers", "seconds", "meshes / s", "speed-up"],
                         [[n, f"{s:.2f}", f"{b.meshes / s:.2f}", ratio(base / s)]
                          for n, s in b.seconds.items()]))
    return out
