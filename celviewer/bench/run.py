"""The benchmark program: plan, run every section, print the tables and write them to a file.

What is measured where is decided by :func:`frame_plan`: every variant at every
resolution for meshes up to 200k triangles, fewer variants at one resolution
above that, so the default run fits in about a quarter of an hour on two cores
(``--all`` measures everything everywhere, and takes hours on llvmpipe).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import moderngl

from celviewer.bench import antialias, batches, interaction, look_cost, meshes, window_loads
from celviewer.bench.edits import EditCost, measure_edits
from celviewer.bench.export import ExportCosts, format_export, run_export
from celviewer.bench.f3d_compare import (
    F3dFrames,
    Screenshot,
    f3d_version,
    measure_frames,
    measure_screenshot,
)
from celviewer.bench.frames import (
    SLOW_FRAMES,
    VARIANTS,
    FrameRow,
    look_target_rows,
    measure_mesh,
)
from celviewer.bench.lines import run_section as run_lines
from celviewer.bench.loading import LoadResult, measure_file, run_worker
from celviewer.bench.machine import machine_info
from celviewer.bench.materials import run_materials
from celviewer.bench.probe import ProbeResult, explain_target
from celviewer.bench.report import ms, percent, ratio, size_text, table
from celviewer.core.io import RenderMesh, load_mesh
from celviewer.core.render.offscreen import create_context
from celviewer.options import parse_size

SECTIONS = ("frames", "targets", "why", "edits", "files", "f3d", "lines", "materials",
            "export")
DEFAULT_SIZES = "10k,100k,1.3m,4m"
QUICK_SIZES = "10k"
DEFAULT_RESOLUTIONS = "1280x720,1920x1080"
TARGET_SIZE = "1.3m"
HUGE_SIZE = 10_000_000
FORMATS = ("obj", "ply", "glb")
#: Real models at least this big (bytes) take part in the file-to-first-frame table.
REAL_FILE_MIN_BYTES = 1_000_000

#: Variant columns by plan tier; "all" is every variant.
FULL_KEYS = tuple(VARIANTS)
MID_KEYS = ("cel/px", "textured", "+backface", "+silhouette")
BUMPY_KEYS = ("cel/px", "+backface", "+silhouette", "+hull")
LARGE_KEYS = ("cel/px", "+backface", "+silhouette", "+hull", "cel/px ms0", "+look", "+look ms0")
HUGE_KEYS = ("cel/px ms0", "+backface ms0")
REAL_KEYS = ("cel/px", "textured", "+silhouette")
QUICK_KEYS = ("cel/px", "+backface", "+silhouette")
#: Measured in the targets section at the target size, so the frame table leaves them out there.
TARGET_KEYS = ("+backface", "+silhouette")
#: The real models of the frame table (all of them with --all): the five of the shared
#: README's main table and the largest.
REAL_FRAME_MODELS = ("suzanne", "teapot", "spot", "fandisk", "stanford-bunny", "ogre")
#: Above this many triangles the end-to-end edit frames are skipped (direct costs only).
EDIT_FRAMES_MAX_TRIANGLES = 20_000


def frame_plan(triangles: int, kind: str, resolutions: Sequence[tuple[int, int]],
               plan: str) -> list[tuple[tuple[int, int], tuple[str, ...]]]:
    """Which variants a mesh gets at which resolution.

    ``kind``: sphere, bumpy or real; ``plan``: quick, default or all. The default keeps
    every variant where frames are cheap and the informative few where one frame takes
    seconds (llvmpipe at millions of triangles), so the run fits in about 15 minutes.
    """
    first, rest = resolutions[0], list(resolutions[1:])
    if plan == "all":
        return [(size, FULL_KEYS) for size in resolutions]
    if kind == "real":
        return [(first, REAL_KEYS)]
    if plan == "quick":
        if kind == "bumpy":
            return [(first, QUICK_KEYS)] if triangles <= 20_000 else []
        return [(first, FULL_KEYS if triangles <= 20_000 else QUICK_KEYS)]
    if kind == "bumpy":
        return [(first, BUMPY_KEYS)] if triangles <= 200_000 else []
    if triangles <= 20_000:
        return [(first, FULL_KEYS)] + [(size, MID_KEYS) for size in rest]
    if triangles <= 200_000:
        return [(first, FULL_KEYS)] + [(size, MID_KEYS) for size in rest]
    if triangles <= 2_000_000:
        return [(first, LARGE_KEYS)]
    return [(first, HUGE_KEYS)]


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
    huge: dict[str, Any] = field(default_factory=dict)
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


# --- meshes ------------------------------------------------------------------------------------


class MeshCache:
    """Generated render meshes and their files, made once per run (files once per cache dir)."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self._meshes: dict[tuple[str, int], tuple[meshes.GeneratedMesh, RenderMesh]] = {}
        self._texture = meshes.checker_texture()

    def generated(self, kind: str, triangles: int) -> tuple[meshes.GeneratedMesh, RenderMesh]:
        key = (kind, triangles)
        if key not in self._meshes:
            make = meshes.uv_sphere if kind == "sphere" else meshes.displaced_sphere
            surface = make(triangles)
            self._meshes[key] = (surface, meshes.render_mesh(surface, self._texture))
        return self._meshes[key]

    def forget(self, triangles: int) -> None:
        for key in [k for k in self._meshes if k[1] == triangles]:
            del self._meshes[key]

    def file(self, kind: str, triangles: int, fmt: str) -> Path:
        """The generated surface written as ``fmt`` (welded, positions and faces only)."""
        self.folder.mkdir(parents=True, exist_ok=True)
        path = self.folder / f"{kind}-{triangles}.{fmt}"
        if not path.exists():
            surface = self.generated(kind, triangles)[0] if (kind, triangles) in self._meshes \
                else (meshes.uv_sphere if kind == "sphere" else meshes.displaced_sphere)(triangles)
            partial = path.with_suffix(f".partial.{fmt}")
            meshes.welded_trimesh(surface).export(partial)
            partial.replace(path)
        return path


def load_real(path: Path) -> RenderMesh:
    """A shared model, with its texture when one sits next to it (spot_texture.png)."""
    texture = path.with_name(f"{path.stem}_texture.png")
    try:
        return load_mesh(path, texture=texture if texture.exists() else None)
    except Exception:
        if not texture.exists():
            raise
        return load_mesh(path)  # a texture the model has no UVs for


# --- sections ----------------------------------------------------------------------------------


def run_frames(ctx: moderngl.Context, cache: MeshCache, args: argparse.Namespace,
               results: Results, say: Progress) -> None:
    for triangles in args.sizes:
        for kind in ("sphere", "bumpy"):
            plan = frame_plan(triangles, kind, args.resolutions, args.plan)
            if triangles == args.target_size and args.run_targets and args.plan != "all":
                plan = [(size, tuple(k for k in keys if k not in TARGET_KEYS))
                        for size, keys in plan]
            picked = args.variants or VARIANTS  # --variants: only those columns
            plan = [(size, tuple(k for k in keys if k in picked)) for size, keys in plan]
            plan = [(size, keys) for size, keys in plan if keys]
            if not plan:
                continue
            _, mesh = cache.generated(kind, triangles)
            name = f"{kind}-{meshes.format_count(mesh.triangle_count)}"
            for size, keys in plan:
                say(f"frames: {name}, {len(keys)} variants at {size_text(size)}")
                results.frames += measure_mesh(ctx, mesh, name, [size], keys, args.frames)
        if triangles > 2_000_000:
            cache.forget(triangles)
    for path in args.real:
        if args.plan != "all" and path.stem not in REAL_FRAME_MODELS:
            continue
        try:
            mesh = load_real(path)
        except Exception as error:
            results.errors.append(f"{path.name}: not measured ({error})")
            continue
        for size, keys in frame_plan(mesh.triangle_count, "real", args.resolutions, args.plan):
            say(f"frames: {path.name} at {size_text(size)}")
            results.frames += measure_mesh(ctx, mesh, path.stem, [size], keys, args.frames)


def run_targets(ctx: moderngl.Context, cache: MeshCache, args: argparse.Namespace,
                results: Results, say: Progress) -> None:
    """The target frame at the target size: against the plain draw, and f3d on the sphere."""
    size = args.resolutions[0]
    triangles = args.target_size
    for kind in ("sphere", "bumpy"):
        _, mesh = cache.generated(kind, triangles)
        name = f"{kind}-{meshes.format_count(mesh.triangle_count)}"
        if args.f3d and kind == "sphere":
            say(f"targets: {name} against the plain draw and f3d")
            path = cache.file(kind, triangles, "ply")
            results.targets.append(measure_frames(ctx, mesh, path, name, size, args.frames,
                                                  SLOW_FRAMES))
        else:
            say(f"targets: {name} against the plain draw")
            row = measure_mesh(ctx, mesh, name, [size], ["+backface", "+silhouette"],
                               args.frames)[0]
            results.targets.append(F3dFrames(
                name, row.triangles, size,
                {"plain draw": row.baselines[4], "cel + backface": row.cells["+backface"].seconds,
                 "celviewer default (silhouette)": row.cells["+silhouette"].seconds},
                {"plain draw": args.frames, "cel + backface": row.cells["+backface"].frames}))


def run_why(ctx: moderngl.Context, cache: MeshCache, args: argparse.Namespace,
            results: Results, say: Progress) -> None:
    """The target frame in pieces: where the vertex stage decides (target size, MSAA 4) and
    where the fragment shader does (10k triangles, no MSAA)."""
    size = args.resolutions[0]
    points = [(10_000, 0)] + ([] if args.quick else [(args.target_size, 4)])
    for triangles, msaa in points:
        _, mesh = cache.generated("sphere", triangles)
        say(f"why: sphere-{meshes.format_count(mesh.triangle_count)}, MSAA {msaa}")
        # analysis, not the frame table: at the target size half the frames keep it short
        frames = args.frames if triangles <= 200_000 else max(10, args.frames // 2)
        results.probe.append(explain_target(ctx, mesh, size, msaa, frames))


def run_edits(ctx: moderngl.Context, cache: MeshCache, args: argparse.Namespace,
              results: Results, say: Progress) -> None:
    for triangles in args.sizes:
        _, mesh = cache.generated("sphere", triangles)
        name = f"sphere-{meshes.format_count(mesh.triangle_count)}"
        say(f"edits: {name}")
        frames = 0 if triangles > EDIT_FRAMES_MAX_TRIANGLES else (5 if args.quick
                                                                  else args.frames)
        results.edits += measure_edits(ctx, mesh, name, args.resolutions[0], frames)


def run_files(cache: MeshCache, args: argparse.Namespace, results: Results,
              say: Progress) -> None:
    warmups = {fmt: cache.file("sphere", 2_000, fmt) for fmt in FORMATS}
    jobs: list[tuple[Path, Path, int]] = []
    for triangles in args.sizes:
        for fmt in FORMATS:
            say(f"files: writing sphere-{meshes.format_count(triangles)}.{fmt}")
            jobs.append((cache.file("sphere", triangles, fmt), warmups[fmt],
                         3 if triangles <= 200_000 else 1))
    if not args.quick:
        for path in args.real:
            fmt = path.suffix.lower().lstrip(".")
            if fmt in warmups and path.stat().st_size >= REAL_FILE_MIN_BYTES:
                jobs.append((path, warmups[fmt], 1))
    if args.quick:
        jobs = [(path, warmup, 1) for path, warmup, _ in jobs]
    for path, warmup, repeats in jobs:
        say(f"files: {path.name} x{repeats}")
        try:
            results.files.append(measure_file(path, warmup, repeats))
        except Exception as error:
            results.errors.append(f"file to first frame, {path.name}: {error}")


def run_f3d(ctx: moderngl.Context, cache: MeshCache, args: argparse.Namespace,
            results: Results, say: Progress) -> None:
    size = args.resolutions[0]
    shots: list[Path] = []
    small = [t for t in args.sizes if t <= 200_000]
    # the targets section compares with f3d at the target size; here one small size suffices
    for triangles in args.sizes if args.plan == "all" else small[-1:]:
        _, mesh = cache.generated("sphere", triangles)
        path = cache.file("sphere", triangles, "ply")
        name = f"sphere-{meshes.format_count(mesh.triangle_count)}"
        say(f"f3d: frames, {name}")
        results.f3d_frames.append(measure_frames(ctx, mesh, path, name, size, args.frames,
                                                 SLOW_FRAMES))
        shots.append(path)
    if not args.quick:
        shots.append(cache.file("sphere", args.target_size, "ply"))
    bunny = next((p for p in args.real if p.stem == "stanford-bunny"), None)
    if bunny is not None and not args.quick:
        mesh = load_real(bunny)
        say("f3d: frames, stanford-bunny")
        results.f3d_frames.append(measure_frames(ctx, mesh, bunny, bunny.stem, size,
                                                 args.frames, SLOW_FRAMES))
        shots.append(bunny)
    for path in shots:
        say(f"f3d: screenshots, {path.name}")
        try:
            big = path.stat().st_size > 20 * 2**20
            repeats = 1 if args.quick or big else 3
            results.screenshots.append(measure_screenshot(path, size, repeats))
        except Exception as error:
            results.errors.append(f"screenshot, {path.name}: {error}")


def run_huge(ctx: moderngl.Context, cache: MeshCache, args: argparse.Namespace,
             results: Results, say: Progress) -> None:
    """10M triangles: file to first frame in a fresh process, then a few frames here."""
    say("huge: writing the 10M-triangle sphere (PLY)")
    path = cache.file("sphere", HUGE_SIZE, "ply")
    warmup = cache.file("sphere", 2_000, "ply")
    say("huge: file to first frame")
    ours = run_worker("celviewer", path, warmup)
    theirs = run_worker("trimesh", path, warmup)
    results.huge.update(file=path.name, megabytes=path.stat().st_size / 2**20,
                        triangles=ours["triangles"], first_frame=ours["seconds"],
                        read=ours["read"], build=ours["build"], upload=ours["upload"],
                        frame=ours["frame"], peak_mb=ours["peak_mb"] - ours["rss_before_mb"],
                        trimesh=theirs["seconds"])
    say("huge: frames")
    mesh = load_mesh(path)
    row = measure_mesh(ctx, mesh, "sphere-10M", [args.resolutions[0]],
                       ["cel/px ms0", "+silhouette"], 3)[0]
    results.huge["frames"] = row
    del mesh


# --- report ------------------------------------------------------------------------------------


def _frame_table(rows: list[FrameRow]) -> str:
    keys = [k for k in VARIANTS if any(k in r.cells for r in rows)]
    header = ["mesh", "triangles", "size", "plain ms (MSAA 4 / 0)", *keys]
    body = []
    for row in rows:
        plain = " / ".join(ms(row.baselines.get(m), 0) if m in row.baselines else "—"
                           for m in (4, 0))
        cells = []
        for key in keys:
            cell = row.cells.get(key)
            if cell is None:
                cells.append(None)
            else:
                mark = "*" if cell.frames < 20 else ""
                cells.append(f"{cell.ratio:.2f}{mark}")
        body.append([row.mesh, meshes.format_count(row.triangles), size_text(row.size), plain,
                     *cells])
    return table(header, body)


def _targets(results: Results) -> list[list[object]]:
    """(target, measured, limit, verdict) rows."""
    rows: list[list[object]] = []
    for entry in results.targets:
        s = entry.seconds
        plain, target = s.get("plain draw"), s.get("cel + backface")
        if plain and target:
            value = target / plain
            rows.append([f"cel + ramp + 1 light + backface outline vs plain draw, {entry.mesh}, "
                         f"{size_text(entry.size)}, MSAA 4", f"{value:.2f}x", "≤ 1.5x",
                         "holds" if value <= 1.5 else "misses"])
        f3d = s.get("f3d render()")
        if target and f3d:
            value = target / f3d
            rows.append([f"same frame vs f3d's default frame (render()), {entry.mesh}",
                         f"{value:.2f}x", "≤ 0.5x", "holds" if value <= 0.5 else "misses"])
            no_msaa = s.get("cel + backface, MSAA 0")
            if no_msaa:
                value = no_msaa / f3d
                rows.append([f"  the same without MSAA (f3d has none by default), {entry.mesh}",
                             f"{value:.2f}x", "≤ 0.5x", "holds" if value <= 0.5 else "misses"])
            plain_no_msaa = s.get("plain draw, MSAA 0")
            if plain_no_msaa:
                rows.append([f"  for scale: our plain draw without MSAA vs f3d, {entry.mesh}",
                             f"{plain_no_msaa / f3d:.2f}x", "—", "—"])
    rows += look_target_rows(results.frames)
    ramp = [e for e in results.edits if e.edit == "ramp texel"]
    if ramp:
        worst = max(ramp, key=lambda e: e.share_of_frame)
        rows.append([f"ramp edit as a share of a frame (worst: {worst.mesh})",
                     percent(worst.share_of_frame), "< 1%",
                     "holds" if worst.share_of_frame < 0.01 else "misses"])
    drags = [e for e in results.edits if e.edit == "ramp stop drag"]
    for entry in sorted(drags, key=lambda e: e.share_of_frame)[-1:]:
        rows.append([f"ramp stop drag (bake + upload) as a share of a frame (worst: {entry.mesh})",
                     percent(entry.share_of_frame), "< 1%",
                     "holds" if entry.share_of_frame < 0.01 else "misses"])
    pixel = [e for e in results.edits if e.edit == "light move, per pixel"]
    if pixel:
        calls = sum(e.counts.get("vertex_shade", 0) for e in pixel)
        rows.append(["light move per pixel: vertex_shade calls over all edited frames",
                     str(calls), "0", "holds" if calls == 0 else "misses"])
    for label in ("1 directional", "1 point", "8 directional"):
        vertex = [e for e in results.edits if e.edit == f"light move, per vertex, {label}"]
        if vertex:
            big = max(vertex, key=lambda e: e.vertices)
            value = big.per_million_vertices * 1e3
            rows.append([f"light move per vertex, {label} ({big.mesh})",
                         f"{value:.1f} ms/M vertices", "≤ 20 ms/M",
                         "holds" if value <= 20 else "misses"])
    largest: dict[str, LoadResult] = {}
    for entry in results.files:
        if entry.file.startswith("sphere-") and (
                entry.fmt not in largest or entry.triangles > largest[entry.fmt].triangles):
            largest[entry.fmt] = entry
    for fmt, entry in largest.items():
        rows.append([f"file to first frame vs trimesh.load, {fmt}, {entry.file}",
                     f"{entry.ratio:.2f}x", "≤ 1.3x", "holds" if entry.ratio <= 1.3 else "misses"])
    if results.huge:
        rows.append([f"{results.huge['triangles'] / 1e6:.0f}M triangles load and render",
                     f"first frame after {results.huge['first_frame']:.1f} s", "works", "holds"])
    return rows


def format_report(results: Results, command: str, elapsed: float) -> str:
    out: list[str] = []
    add = out.append
    add("# celviewer benchmark")
    add("")
    add(f"`{command}` — {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC, {elapsed / 60:.1f} min")
    add("")
    for key, value in results.machine.items():
        add(f"- {key}: {value}")
    add("")
    add("Frame = `Renderer.render` into a 1-sample framebuffer + `ctx.finish()`; with MSAA the "
        "renderer draws into its 4-sample buffer and resolves. Ratios are to the plain draw "
        "(one Lambert light, position + normal, one draw call, same framebuffer, size and MSAA), "
        "medians of interleaved rounds of 20 frames (`*`: 5 frames, one frame took over 3 s).")
    if results.frames:
        add("")
        add("## Frame time, ratio to the plain one-pass draw")
        add("")
        add("Columns: `cel/px`, `cel/vx` cel shading lit per pixel / per vertex; `+x` is "
            "cel per pixel with outline method x (width 3); `8L` eight directional lights; "
            "`ms0` without MSAA (else 4 samples). No outline unless `+`.")
        add("")
        add(_frame_table(results.frames))
    target_rows = _targets(results)
    if target_rows:
        add("")
        add("## Targets")
        add("")
        add(table(["target", "measured", "limit", "verdict"], target_rows))
    if results.targets:
        add("")
        add("## Target frame against the plain draw and f3d (medians, ms)")
        add("")
        names = list(dict.fromkeys(k for t in results.targets for k in t.seconds))
        add(table(["mesh", "size", *names],
                  [[t.mesh, size_text(t.size), *(ms(t.seconds.get(n)) for n in names)]
                   for t in results.targets]))
    for probe in results.probe:
        add("")
        add(f"## Why: the target frame in pieces ({size_text(probe.size)}, MSAA {probe.msaa}, "
            f"plain draw {ms(probe.baseline)} ms)")
        add("")
        add(table(["piece", "ms", "ratio to plain"],
                  [[name, ms(value), ratio(value / probe.baseline)]
                   for name, value in probe.seconds.items()]))
        add("")
        add(f"Pixels that differ between the shipped fill and the ramp-array fill: "
            f"{probe.differing_pixels * 100:.3f}%.")
    if results.edits:
        add("")
        add("## Edits")
        add("")
        add("`direct`: the edit's own work + `ctx.finish()`, median of many. `frame` / "
            "`edited frame`: interleaved frames (cel, 1 light, silhouette outline, MSAA 4) "
            "without and with the edit; their difference is mostly noise for cheap edits.")
        add("")
        add(table(["edit", "mesh", "vertices", "direct ms", "share of frame", "ms / M vertices",
                   "frame ms", "edited frame ms", "vertex_shade calls"],
                  [[e.edit, e.mesh, e.vertices, ms(e.direct_seconds, 3),
                    percent(e.share_of_frame), f"{e.per_million_vertices * 1e3:.1f}"
                    if e.edit.startswith("light move, per vertex") else None,
                    ms(e.frame_seconds), ms(e.edited_frame_seconds),
                    e.counts.get("vertex_shade")] for e in results.edits]))
    if results.files:
        add("")
        add("## File to first frame (fresh process per run; seconds)")
        add("")
        add("`celviewer` = read_mesh + build_render_mesh + upload + first frame at 1280x720 "
            "(context and shaders ready). Peak = the process's peak resident size (VmHWM) above "
            "its resident size just before the file.")
        add("")
        add(table(["file", "MB", "triangles", "trimesh.load", "process=False", "celviewer",
                   "ratio", "read", "build", "upload", "frame", "loader only ratio",
                   "peak MB (trimesh / ours)", "runs"],
                  [[f.file, f"{f.megabytes:.1f}", meshes.format_count(f.triangles),
                    f"{f.trimesh:.3f}", f"{f.trimesh_raw:.3f}", f"{f.celviewer:.3f}",
                    ratio(f.ratio), f"{f.parts['read']:.3f}", f"{f.parts['build']:.3f}",
                    f"{f.parts['upload']:.3f}", f"{f.parts['frame']:.3f}",
                    ratio((f.celviewer - f.parts["frame"]) / f.trimesh),
                    f"{f.trimesh_peak_delta_mb:.0f} / {f.peak_delta_mb:.0f}", f.repeats]
                   for f in results.files]))
    if results.f3d_frames:
        add("")
        add("## f3d frames (same process, interleaved; medians, ms)")
        add("")
        names = list(dict.fromkeys(k for t in results.f3d_frames for k in t.seconds))
        add(table(["mesh", "size", *names, "backface / f3d render()"],
                  [[t.mesh, size_text(t.size), *(ms(t.seconds.get(n)) for n in names),
                    ratio(t.seconds["cel + backface"] / t.seconds["f3d render()"])]
                   for t in results.f3d_frames]))
    if results.screenshots:
        add("")
        add("## Headless screenshot, whole process, file to PNG (seconds, median)")
        add("")
        add(table(["file", "size", "celviewer render", "f3d (python API)", "ratio", "runs"],
                  [[s.file, size_text(s.size), f"{s.celviewer:.2f}", f"{s.f3d:.2f}",
                    ratio(s.celviewer / s.f3d), s.repeats] for s in results.screenshots]))
    if results.huge:
        h = results.huge
        add("")
        add("## 10M triangles (--huge)")
        add("")
        add(f"{h['file']} ({h['megabytes']:.0f} MB, {h['triangles']} triangles): first frame "
            f"after {h['first_frame']:.1f} s (read {h['read']:.1f}, build {h['build']:.1f}, "
            f"upload {h['upload']:.2f}, frame {h['frame']:.1f}); trimesh.load "
            f"{h['trimesh']:.1f} s; peak {h['peak_mb']:.0f} MB above the resident size.")
        row: FrameRow = h["frames"]
        add("")
        add(_frame_table([row]))
    out += format_export(*results.export)
    out.extend(results.lines)
    out.extend(results.interaction)
    if results.materials:
        out.extend(["", "## Materials", "", *results.materials])
    if results.errors:
        add("")
        add("## Not measured")
        add("")
        for error in results.errors:
            add(f"- {error}")
    add("")
    add("Section times: " + ", ".join(f"{name} {seconds / 60:.1f} min"
                                      for name, seconds in results.section_seconds.items()))
    add(f"Load average at the end: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    return "\n".join(out) + "\n"


# --- command line ------------------------------------------------------------------------------


def _list_of(parse: Callable[[str], Any]) -> Callable[[str], list[Any]]:
    def parse_list(text: str) -> list[Any]:
        try:
            return [parse(part) for part in text.split(",") if part.strip()]
        except ValueError as error:
            raise argparse.ArgumentTypeError(str(error)) from None

    return parse_list


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m celviewer.bench",
        description="Benchmark celviewer's renderer and loader against a plain one-pass draw, "
                    "trimesh.load and f3d. Prints a table and writes it to --out.")
    parser.add_argument("--quick", action="store_true",
                        help=f"about a minute: sizes {QUICK_SIZES}, one resolution, no target "
                             "size, no real models")
    parser.add_argument("--sizes", type=_list_of(meshes.parse_count), default=None,
                        metavar="LIST", help=f"generated mesh sizes in triangles "
                                             f"(default {DEFAULT_SIZES})")
    parser.add_argument("--resolutions", type=_list_of(parse_size), default=None,
                        metavar="LIST", help=f"frame sizes (default {DEFAULT_RESOLUTIONS}); "
                                             "large meshes use the first only")
    parser.add_argument("--target-size", type=meshes.parse_count, default=None, metavar="N",
                        help=f"triangles of the mesh the targets are checked on "
                             f"(default {TARGET_SIZE}; not in --quick)")
    parser.add_argument("--frames", type=int, default=20, help="frames per median (default 20)")
    parser.add_argument("--out", default="bench-results.txt", metavar="FILE",
                        help="where to write the report (default bench-results.txt)")
    parser.add_argument("--only", type=_list_of(str), default=None, metavar="LIST",
                        help=f"run only these sections: {','.join(SECTIONS)},huge,interaction "
                        "(the window under Xvfb: orbit, idle CPU, AA, first picture),aa "
                        "(window anti-aliasing: frame cost against f3d, pictures against "
                        "MSAA 4 and 16 samples),look (the look terms' frame cost, CPU time),"
                        "window-loads (the window loading 4M and 10M triangles),batches "
                        "(--jobs 2 against --dask local:2 on 200 small meshes, and the "
                        "engines' cost per task)")
    parser.add_argument("--variants", type=_list_of(str), metavar="LIST", help="frame columns")
    parser.add_argument("--huge", action="store_true",
                        help="also load and render a 10M-triangle sphere once")
    parser.add_argument("--all", action="store_true",
                        help="every variant at every size and resolution (hours on llvmpipe)")
    parser.add_argument("--no-f3d", dest="f3d", action="store_false",
                        help="skip the f3d comparison even if f3d is installed")
    parser.add_argument("--models", type=Path, default=meshes.SHARED_MESHES, metavar="DIR",
                        help="folder of real models (skipped when absent)")
    parser.add_argument("--cache", type=Path,
                        default=Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
                        / "celviewer-bench", metavar="DIR",
                        help="where generated mesh files are kept between runs")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    args.sizes = args.sizes or _list_of(meshes.parse_count)(QUICK_SIZES if args.quick
                                                            else DEFAULT_SIZES)
    args.resolutions = args.resolutions or [parse_size(s) for s in (
        ["1280x720"] if args.quick else DEFAULT_RESOLUTIONS.split(","))]
    sections = set(args.only or SECTIONS)
    args.huge = args.huge or "huge" in sections
    unknown = sections - {*SECTIONS, "huge", "interaction", "aa", "look", "window-loads",
                          "batches"}
    if unknown:
        print(f"celviewer.bench: unknown section {sorted(unknown)[0]!r}", file=sys.stderr)
        return 2
    if args.quick and args.target_size is None:
        sections.discard("targets")
    args.run_targets = "targets" in sections
    args.target_size = args.target_size or meshes.parse_count(TARGET_SIZE)
    args.f3d = args.f3d and f3d_version() is not None
    if not args.f3d:
        sections.discard("f3d")
    args.real = [] if args.quick else meshes.real_models(args.models)
    args.plan = "all" if args.all else ("quick" if args.quick else "default")

    say = Progress()
    ctx = create_context()
    results = Results(machine=machine_info(ctx))
    cache = MeshCache(args.cache)
    steps: list[tuple[str, Callable[[], None]]] = [
        ("frames", lambda: run_frames(ctx, cache, args, results, say)),
        ("targets", lambda: run_targets(ctx, cache, args, results, say)),
        ("why", lambda: run_why(ctx, cache, args, results, say)),
        ("edits", lambda: run_edits(ctx, cache, args, results, say)),
        ("files", lambda: run_files(cache, args, results, say)),
        ("f3d", lambda: run_f3d(ctx, cache, args, results, say)),
        ("lines", lambda: results.lines.extend(run_lines(ctx, cache, args, say))),
        ("materials", lambda: results.materials.extend(run_materials(ctx, args, say))),
        ("export", lambda: setattr(results, "export", run_export(ctx, args, say))),
    ]
    if "interaction" in sections:
        steps.append(("interaction", lambda: setattr(
            results, "interaction", interaction.run_section(ctx, cache, args, say))))
    for name, section in (("aa", antialias), ("look", look_cost), ("batches", batches)):
        if name in sections:
            steps.append((name, lambda section=section: results.interaction.extend(
                section.run_section(ctx, cache, args, say))))
    if "window-loads" in sections:
        steps.append(("window-loads", lambda: results.interaction.extend(
            window_loads.run_section(MeshCache, say))))
    if args.huge:
        steps.append(("huge", lambda: run_huge(ctx, cache, args, results, say)))
        sections.add("huge")
    command = "python -m celviewer.bench" + ("" if argv is None and len(sys.argv) < 2 else
                                             " " + " ".join(sys.argv[1:] if argv is None
                                                            else argv))
    for name, step in steps:
        if name not in sections:
            continue
        started = time.perf_counter()
        try:
            step()
        except Exception as error:  # keep what the other sections measured
            results.errors.append(f"section {name} stopped: {type(error).__name__}: {error}")
            say(f"{name}: stopped ({error})")
        results.section_seconds[name] = time.perf_counter() - started
        # a partial report after every section: a crash late in a long run loses nothing
        Path(args.out).write_text(format_report(results, command.strip(), say.elapsed),
                                  encoding="utf-8")
    report = format_report(results, command.strip(), say.elapsed)
    print(report)
    Path(args.out).write_text(report, encoding="utf-8")
    say(f"wrote {args.out}")
    return 0
