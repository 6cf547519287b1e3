"""The sections that measure frames, targets, pieces of the target frame, edits, files, f3d and
10M triangles, each filling its part of ``Results`` (the other sections have modules of
their own and return their report lines)."""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import moderngl

from celviewer.bench import meshes
from celviewer.bench.edits import EditCost, measure_edits
from celviewer.bench.export import ExportCosts
from celviewer.bench.f3d_compare import F3dFrames, Screenshot, measure_frames, measure_screenshot
from celviewer.bench.frames import SLOW_FRAMES, VARIANTS, FrameRow, measure_mesh
from celviewer.bench.loading import LoadResult, measure_file, run_worker
from celviewer.bench.meshes import MeshCache, load_real
from celviewer.bench.plan import (
    EDIT_FRAMES_MAX_TRIANGLES,
    HUGE_SIZE,
    REAL_FILE_MIN_BYTES,
    REAL_FRAME_MODELS,
    TARGET_KEYS,
    BenchConfig,
    frame_plan,
)
from celviewer.bench.probe import ProbeResult, explain_target
from celviewer.bench.report import size_text
from celviewer.core.io import load_mesh


@dataclass
class HugeLoad:
    """The 10M-triangle file: file to first frame in a fresh process (seconds), and frames."""

    file: str
    megabytes: float
    triangles: int
    first_frame: float
    read: float
    build: float
    upload: float
    frame: float
    #: The process's peak resident size above what it had before the file.
    peak_mb: float
    trimesh: float
    frames: FrameRow


@dataclass
class Results:
    """Everything a run measured, for the report."""

    machine: dict[str, str] = field(default_factory=dict)
    frames: list[FrameRow] = field(default_factory=list)
    targets: list[F3dFrames] = field(default_factory=list)
    probe: list[ProbeResult] = field(default_factory=list)
    edits: list[EditCost] = field(default_factory=list)
    files: list[LoadResult] = field(default_factory=list)
    f3d_frames: list[F3dFrames] = field(default_factory=list)
    screenshots: list[Screenshot] = field(default_factory=list)
    huge: HugeLoad | None = None
    export: ExportCosts = field(default_factory=lambda: ([], []))
    lines: list[str] = field(default_factory=list)  # report lines (bench/lines.py)
    interaction: list[str] = field(default_factory=list)  # report lines (bench/interaction.py)
    materials: list[str] = field(default_factory=list)  # report lines (bench/materials.py)
    errors: list[str] = field(default_factory=list)
    section_seconds: dict[str, float] = field(default_factory=dict)


class Progress:
    """One line per step on stderr, with the time since the start."""

    def __init__(self) -> None:
        self.start = time.perf_counter()

    def __call__(self, text: str) -> None:
        print(f"[{time.perf_counter() - self.start:7.1f}s] {text}", file=sys.stderr, flush=True)

    @property
    def elapsed(self) -> float:
        return time.perf_counter() - self.start



def run_frames(ctx: moderngl.Context, cache: MeshCache, config: BenchConfig,
               results: Results, say: Progress) -> None:
    for triangles in config.sizes:
        for kind in ("sphere", "bumpy"):
            plan = frame_plan(triangles, kind, config.resolutions, config.tier)
            if triangles == config.target_size and config.run_targets and config.tier != "all":
                plan = [(size, tuple(k for k in keys if k not in TARGET_KEYS))
                        for size, keys in plan]
            picked = config.variants or VARIANTS  # --variants: only those columns
            plan = [(size, tuple(k for k in keys if k in picked)) for size, keys in plan]
            plan = [(size, keys) for size, keys in plan if keys]
            if not plan:
                continue
            _, mesh = cache.generated(kind, triangles)
            name = f"{kind}-{meshes.format_count(mesh.triangle_count)}"
            for size, keys in plan:
                say(f"frames: {name}, {len(keys)} variants at {size_text(size)}")
                results.frames += measure_mesh(ctx, mesh, name, [size], keys, config.frames)
        if triangles > 2_000_000:
            cache.forget(triangles)
    for path in config.real:
        if config.tier != "all" and path.stem not in REAL_FRAME_MODELS:
            continue
        try:
            mesh = load_real(path)
        except Exception as error:
            results.errors.append(f"{path.name}: not measured ({error})")
            continue
        for size, keys in frame_plan(mesh.triangle_count, "real", config.resolutions, config.tier):
            say(f"frames: {path.name} at {size_text(size)}")
            results.frames += measure_mesh(ctx, mesh, path.stem, [size], keys, config.frames)


def run_targets(ctx: moderngl.Context, cache: MeshCache, config: BenchConfig,
                results: Results, say: Progress) -> None:
    """The target frame at the target size: against the plain draw, and f3d on the sphere."""
    size = config.resolutions[0]
    triangles = config.target_size
    for kind in ("sphere", "bumpy"):
        _, mesh = cache.generated(kind, triangles)
        name = f"{kind}-{meshes.format_count(mesh.triangle_count)}"
        if config.f3d and kind == "sphere":
            say(f"targets: {name} against the plain draw and f3d")
            path = cache.file(kind, triangles, "ply")
            results.targets.append(measure_frames(ctx, mesh, path, name, size, config.frames,
                                                  SLOW_FRAMES))
        else:
            say(f"targets: {name} against the plain draw")
            row = measure_mesh(ctx, mesh, name, [size], ["+backface", "+silhouette"],
                               config.frames)[0]
            results.targets.append(F3dFrames(
                name, row.triangles, size,
                {"plain draw": row.baselines[4], "cel + backface": row.cells["+backface"].seconds,
                 "celviewer default (silhouette)": row.cells["+silhouette"].seconds},
                {"plain draw": config.frames, "cel + backface": row.cells["+backface"].frames}))


def run_why(ctx: moderngl.Context, cache: MeshCache, config: BenchConfig,
            results: Results, say: Progress) -> None:
    """The target frame in pieces: where the vertex stage decides (target size, MSAA 4) and
    where the fragment shader does (10k triangles, no MSAA)."""
    size = config.resolutions[0]
    points = [(10_000, 0)] + ([] if config.quick else [(config.target_size, 4)])
    for triangles, msaa in points:
        _, mesh = cache.generated("sphere", triangles)
        say(f"why: sphere-{meshes.format_count(mesh.triangle_count)}, MSAA {msaa}")
        # analysis, not the frame table: at the target size half the frames keep it short
        frames = config.frames if triangles <= 200_000 else max(10, config.frames // 2)
        results.probe.append(explain_target(ctx, mesh, size, msaa, frames))


def run_edits(ctx: moderngl.Context, cache: MeshCache, config: BenchConfig,
              results: Results, say: Progress) -> None:
    for triangles in config.sizes:
        _, mesh = cache.generated("sphere", triangles)
        name = f"sphere-{meshes.format_count(mesh.triangle_count)}"
        say(f"edits: {name}")
        frames = 0 if triangles > EDIT_FRAMES_MAX_TRIANGLES else (5 if config.quick
                                                                  else config.frames)
        results.edits += measure_edits(ctx, mesh, name, config.resolutions[0], frames)


def run_files(cache: MeshCache, config: BenchConfig, results: Results,
              say: Progress) -> None:
    warmups = {fmt: cache.file("sphere", 2_000, fmt) for fmt in config.formats}
    jobs: list[tuple[Path, Path, int]] = []
    for triangles in config.sizes:
        for fmt in config.formats:
            say(f"files: writing sphere-{meshes.format_count(triangles)}.{fmt}")
            jobs.append((cache.file("sphere", triangles, fmt), warmups[fmt],
                         3 if triangles <= 200_000 else 1))
    if not config.quick:
        for path in config.real:
            fmt = path.suffix.lower().lstrip(".")
            if fmt in warmups and path.stat().st_size >= REAL_FILE_MIN_BYTES:
                jobs.append((path, warmups[fmt], 1))
    if config.quick:
        jobs = [(path, warmup, 1) for path, warmup, _ in jobs]
    for path, warmup, repeats in jobs:
        say(f"files: {path.name} x{repeats}")
        try:
            results.files.append(measure_file(path, warmup, repeats))
        except Exception as error:
            results.errors.append(f"file to first frame, {path.name}: {error}")


def run_f3d(ctx: moderngl.Context, cache: MeshCache, config: BenchConfig,
            results: Results, say: Progress) -> None:
    size = config.resolutions[0]
    shots: list[Path] = []
    small = [t for t in config.sizes if t <= 200_000]
    # the targets section compares with f3d at the target size; here one small size suffices
    for triangles in config.sizes if config.tier == "all" else small[-1:]:
        _, mesh = cache.generated("sphere", triangles)
        path = cache.file("sphere", triangles, "ply")
        name = f"sphere-{meshes.format_count(mesh.triangle_count)}"
        say(f"f3d: frames, {name}")
        results.f3d_frames.append(measure_frames(ctx, mesh, path, name, size, config.frames,
                                                 SLOW_FRAMES))
        shots.append(path)
    if not config.quick:
        shots.append(cache.file("sphere", config.target_size, "ply"))
    bunny = next((p for p in config.real if p.stem == "stanford-bunny"), None)
    if bunny is not None and not config.quick:
        mesh = load_real(bunny)
        say("f3d: frames, stanford-bunny")
        results.f3d_frames.append(measure_frames(ctx, mesh, bunny, bunny.stem, size,
                                                 config.frames, SLOW_FRAMES))
        shots.append(bunny)
    for path in shots:
        say(f"f3d: screenshots, {path.name}")
        try:
            big = path.stat().st_size > 20 * 2**20
            repeats = 1 if config.quick or big else 3
            results.screenshots.append(measure_screenshot(path, size, repeats))
        except Exception as error:
            results.errors.append(f"screenshot, {path.name}: {error}")


def run_huge(ctx: moderngl.Context, cache: MeshCache, config: BenchConfig,
             results: Results, say: Progress) -> None:
    """10M triangles: file to first frame in a fresh process, then a few frames here."""
    say("huge: writing the 10M-triangle sphere (PLY)")
    path = cache.file("sphere", HUGE_SIZE, "ply")
    warmup = cache.file("sphere", 2_000, "ply")
    say("huge: file to first frame")
    ours = run_worker("celviewer", path, warmup)
    theirs = run_worker("trimesh", path, warmup)
    say("huge: frames")
    mesh = load_mesh(path)
    row = measure_mesh(ctx, mesh, "sphere-10M", [config.resolutions[0]],
                       ["cel/px ms0", "+silhouette"], 3)[0]
    results.huge = HugeLoad(file=path.name, megabytes=path.stat().st_size / 2**20,
                            triangles=ours["triangles"], first_frame=ours["seconds"],
                            read=ours["read"], build=ours["build"], upload=ours["upload"],
                            frame=ours["frame"],
                            peak_mb=ours["peak_mb"] - ours["rss_before_mb"],
                            trimesh=theirs["seconds"], frames=row)
    del mesh

