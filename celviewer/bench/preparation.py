"""The ``prepare``, ``startup``, ``export-frame`` and ``memory`` sections (issue 29): what a
file costs before its first picture, against f3d in the same run.

- ``prepare``: one process, imports done, each file's read + preparation + upload in
  interleaved rounds with f3d's ``scene.add`` of the same file (a fresh engine each time, its
  creation untimed as our context's is): to the first picture (``simplify.first_picture``,
  what the window draws while the build runs), the full build (outline data, the default
  line type's edges), and a reopened file (``core/io/prepared.py``'s cache: the file's hash,
  the entry read back).
- ``startup``: whole processes, start to PNG written: ``celviewer render FILE -o out.png``
  against an f3d script doing the same, alternated; with the cache off (a first still of
  the file) and on (a still of a file rendered before).
- ``export-frame``: the default ``celviewer render`` frame at 1.3M triangles (analytic
  anti-aliasing) and MSAA 4 beside f3d's ``render()``, interleaved.
- ``memory``: a 10M-triangle ``celviewer render``, its peak resident memory above what it
  held before the file, per triangle.

Wall and CPU time both: on the shared machine the CPU time of a step moves far less with
the load than its wall time does.
"""

from __future__ import annotations

import gc
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import moderngl

from celviewer.bench.f3d_compare import F3D_SCREENSHOT, _current_context_finish, _f3d_engine
from celviewer.bench.report import ratio, table
from celviewer.core.cache import ArrayCache
from celviewer.core.geometry import build_render_mesh
from celviewer.core.geometry.lines import line_edges
from celviewer.core.geometry.simplify import first_picture
from celviewer.core.io import read_mesh
from celviewer.core.io.prepared import load_prepared
from celviewer.core.render.offscreen import OffscreenTarget
from celviewer.core.render.renderer import Renderer
from celviewer.options import Settings

if TYPE_CHECKING:
    from celviewer.bench.meshes import MeshCache
    from celviewer.bench.plan import BenchConfig

#: The two sizes of the issue's targets, and the formats.
SIZES = (82_000, 1_300_000)
FORMATS = ("ply", "obj", "glb")
STILL_SIZE = (1280, 720)
#: Targets: (first picture / f3d load) at each size; a reopened 1.3M mesh ready to draw.
LIMITS = {82_000: 1.5, 1_300_000: 2.0}
REOPEN_SECONDS = 0.2
STARTUP_LIMIT = 1.3
EXPORT_FRAME_LIMIT = 1.0
MEMORY_BYTES_PER_TRIANGLE = 150.0

Timed = tuple[float, float]  # wall, CPU seconds


def _timed(step: Callable[[], object]) -> Timed:
    wall, cpu = time.perf_counter(), time.process_time()
    step()
    return time.perf_counter() - wall, time.process_time() - cpu


def _quiet_f3d() -> None:
    import f3d

    f3d.Log.set_verbose_level(f3d.Log.QUIET)


def preparation_rows(ctx: moderngl.Context, files: list[Path], rounds: int,
                     say: Callable[[str], None]) -> dict[str, dict[str, Timed]]:
    """Per file, the median (wall, CPU) of each way to its first picture and f3d's load."""
    import f3d

    _quiet_f3d()
    with ctx:
        renderer = Renderer(ctx)
    folder = tempfile.TemporaryDirectory(prefix="celviewer-bench-cache-")
    cache = ArrayCache(Path(folder.name))

    def upload(mesh: Any) -> None:
        with ctx:
            renderer.set_mesh(mesh)
            ctx.finish()

    def first(path: Path) -> None:
        source = read_mesh(path)
        upload(first_picture(source) or build_render_mesh(source))

    def full(path: Path) -> None:
        mesh = build_render_mesh(read_mesh(path))
        line_edges(mesh, "boundary")
        upload(mesh)

    def reopened(path: Path) -> None:
        upload(load_prepared(path, cache=cache))

    def f3d_load(path: Path) -> Timed:
        engine: Any = f3d.Engine.create(offscreen=True)
        timed = _timed(lambda: engine.scene.add(str(path)))
        engine = None
        gc.collect()
        return timed

    ways: dict[str, Callable[[Path], object]] = {"first picture": first, "full build": full,
                                                 "reopened": reopened}
    results: dict[str, dict[str, Timed]] = {}
    try:
        for path in files:
            say(f"prepare: {path.name}")
            samples: dict[str, list[Timed]] = {name: [] for name in [*ways, "f3d load"]}
            for way in ways.values():  # imports, shaders and the cache entry, untimed
                way(path)
            f3d_load(path)
            for turn in range(rounds):
                order = list(ways) if turn % 2 == 0 else list(ways)[::-1]
                for name in order:
                    way, file = ways[name], path
                    samples[name].append(_timed(lambda: way(file)))  # noqa: B023 (called now)
                    with ctx:
                        renderer.set_mesh(None)
                samples["f3d load"].append(f3d_load(path))
            results[path.name] = {name: (statistics.median(s[0] for s in values),
                                         statistics.median(s[1] for s in values))
                                  for name, values in samples.items()}
    finally:
        gc.collect()
        ctx.__enter__()  # f3d's engines released the current context: ours again
        renderer.release()
        folder.cleanup()
    return results


def preparation_report(results: dict[str, dict[str, Timed]], triangles: dict[str, int],
                       rounds: int) -> list[str]:
    rows, verdicts = [], []
    for name, timed in results.items():
        theirs = timed["f3d load"]
        row: list[object] = [name, f"{triangles[name]:,}", f"{theirs[0]:.3f} / {theirs[1]:.3f}"]
        for way in ("first picture", "full build", "reopened"):
            wall, cpu = timed[way]
            row.append(f"{wall:.3f} / {cpu:.3f} = {ratio(wall / theirs[0])} / "
                       f"{ratio(cpu / theirs[1])}")
        rows.append(row)
        limit = LIMITS.get(triangles[name])
        if limit is not None:
            measured = timed["first picture"][0] / theirs[0]
            verdicts.append([f"first picture / f3d load, {name}", ratio(measured),
                             f"<= {limit}x", "holds" if measured <= limit else "misses"])
        if triangles[name] >= 1_000_000:
            wall = timed["reopened"][0]
            verdicts.append([f"reopened, ready to draw, {name}", f"{wall:.3f} s",
                             f"< {REOPEN_SECONDS} s",
                             "holds" if wall < REOPEN_SECONDS else "misses"])
    return ["", "## Preparation: read + preparation + upload (issue 29)", "",
            f"One process, imports done; medians of {rounds} interleaved rounds; seconds "
            "wall / CPU and their ratio to f3d's `scene.add` of the file. First picture: what "
            "the window draws while the build runs (the parsed mesh without outlines; above "
            "300k triangles a clustered copy); full build: normals split at creases, outline "
            "data, boundary edges; reopened: from the cache of prepared meshes.", "",
            table(["file", "triangles", "f3d load", "first picture", "full build",
                   "reopened"], rows), "",
            table(["target", "measured (wall)", "limit", "verdict"], verdicts)]


def _still_seconds(command: list[str], env: dict[str, str]) -> Timed:
    """Wall and CPU (user + system) seconds of one whole process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, env=env, timeout=900,
                          check=False)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        tail = (done.stderr.strip().splitlines() or ["no output"])[-1]
        raise RuntimeError(f"{command[1:4]} failed: {tail}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def startup_rows(files: list[Path], rounds: int,
                 say: Callable[[str], None]) -> dict[str, dict[str, Timed]]:
    """Per file, the median (wall, CPU) of a cold and a warm still and of the f3d script."""
    results: dict[str, dict[str, Timed]] = {}
    width, height = STILL_SIZE
    with tempfile.TemporaryDirectory(prefix="celviewer-bench-still-") as folder:
        out = Path(folder)
        cold_env = {**os.environ, "CELVIEWER_CACHE": "off"}
        warm_env = {**os.environ, "CELVIEWER_CACHE": "on",
                    "CELVIEWER_CACHE_DIR": str(out / "cache")}
        for path in files:
            say(f"startup: {path.name}")
            ours = [sys.executable, "-m", "celviewer", "render", str(path), "-o",
                    str(out / "ours.png"), "--size", f"{width}x{height}", "--force"]
            theirs = [sys.executable, "-c", F3D_SCREENSHOT, str(path), str(out / "f3d.png"),
                      str(width), str(height)]
            runs: dict[str, tuple[list[str], dict[str, str]]] = {
                "cold": (ours, cold_env), "warm": (ours, warm_env),
                "f3d": (theirs, dict(os.environ))}
            _still_seconds(ours, warm_env)  # fills the cache for the warm runs
            samples: dict[str, list[Timed]] = {name: [] for name in runs}
            for turn in range(rounds):
                order = list(runs) if turn % 2 == 0 else list(runs)[::-1]
                for name in order:
                    samples[name].append(_still_seconds(*runs[name]))
            results[path.name] = {name: (statistics.median(s[0] for s in values),
                                         statistics.median(s[1] for s in values))
                                  for name, values in samples.items()}
    return results


def startup_report(results: dict[str, dict[str, Timed]], rounds: int) -> list[str]:
    rows, verdicts = [], []
    for name, timed in results.items():
        theirs = timed["f3d"]
        row: list[object] = [name, f"{theirs[0]:.2f} / {theirs[1]:.2f}"]
        for way in ("cold", "warm"):
            wall, cpu = timed[way]
            row.append(f"{wall:.2f} / {cpu:.2f} = {ratio(wall / theirs[0])} / "
                       f"{ratio(cpu / theirs[1])}")
        rows.append(row)
        measured = timed["cold"][0] / theirs[0]
        verdicts.append([f"still, whole process / f3d script, {name}", ratio(measured),
                         f"<= {STARTUP_LIMIT}x",
                         "holds" if measured <= STARTUP_LIMIT else "misses"])
    return ["", "## Start-up: a still as a whole process (issue 29)", "",
            f"`celviewer render FILE -o out.png --size {STILL_SIZE[0]}x{STILL_SIZE[1]}` against "
            "the same with f3d's Python API, start to PNG written; medians of "
            f"{rounds} alternated runs, seconds wall / CPU (user + system) and ratios to f3d. "
            "Cold: the cache off (a first still of the file); warm: a file rendered before.",
            "", table(["file", "f3d script", "celviewer, cold", "celviewer, warm"], rows), "",
            table(["target", "measured (wall)", "limit", "verdict"], verdicts)]


def export_frame_rows(ctx: moderngl.Context, mesh: Any, path: Path, frames: int
                      ) -> dict[str, Timed]:
    """Medians (wall, CPU) of the default still frame, MSAA 4 and f3d's ``render()``."""
    size = STILL_SIZE
    with ctx:
        renderer = Renderer(ctx)
        renderer.set_mesh(mesh)
        target = OffscreenTarget(ctx, size)
    engine = _f3d_engine(path, size)
    finish = _current_context_finish()
    default = Settings()
    msaa4 = replace(default, view=replace(default.view, msaa=4))
    samples: dict[str, list[Timed]] = {"default (analytic)": [], "MSAA 4": [],
                                       "f3d render()": []}

    def ours(settings: Settings) -> Timed:
        def frame() -> None:
            renderer.render(target.framebuffer, settings, size)
            ctx.finish()

        with ctx:
            ctx.finish()
            return _timed(frame)

    def theirs() -> Timed:
        def frame() -> None:
            engine.window.render()
            finish()

        return _timed(frame)

    try:
        ours(default), ours(msaa4), theirs()  # shaders compiled, outline candidates found
        for _ in range(frames):
            samples["default (analytic)"].append(ours(default))
            samples["MSAA 4"].append(ours(msaa4))
            samples["f3d render()"].append(theirs())
    finally:
        engine = None
        gc.collect()
        ctx.__enter__()
        target.release()
        renderer.release()
    return {name: (statistics.median(s[0] for s in values),
                   statistics.median(s[1] for s in values)) for name, values in samples.items()}


def export_frame_report(timed: dict[str, Timed], mesh: str, frames: int) -> list[str]:
    theirs = timed["f3d render()"]
    rows = [[name, f"{1000 * wall:.1f}", ratio(wall / theirs[0]), f"{1000 * cpu:.1f}",
             ratio(cpu / theirs[1])] for name, (wall, cpu) in timed.items()]
    measured = timed["default (analytic)"][0] / theirs[0]
    return ["", "## Export frames against f3d (issue 29)", "",
            f"{mesh} at {STILL_SIZE[0]}x{STILL_SIZE[1]}, the default outline, medians of "
            f"{frames} interleaved frames:", "",
            table(["frame", "wall ms", "/ f3d render()", "CPU ms", "/ f3d render()"], rows), "",
            table(["target", "measured (wall)", "limit", "verdict"],
                  [[f"default render frame / f3d render(), {mesh}", ratio(measured),
                    f"<= {EXPORT_FRAME_LIMIT}x",
                    "holds" if measured <= EXPORT_FRAME_LIMIT else "misses"]])]


MEMORY_SCRIPT = """
import json, sys
from pathlib import Path
import celviewer.cli, numpy, moderngl
from celviewer.bench.loading import _peak_mb, _rss_mb
before = _rss_mb()
code = celviewer.cli.main(["render", sys.argv[1], "-o", sys.argv[2], "--size", "1280x720",
                           "--force"])
print(json.dumps({"code": code, "before_mb": before, "peak_mb": _peak_mb()}))
"""


def memory_row(path: Path, triangles: int) -> dict[str, float]:
    """Peak resident memory of a whole ``celviewer render`` above its size before the file."""
    import json

    with tempfile.TemporaryDirectory(prefix="celviewer-bench-memory-") as folder:
        done = subprocess.run([sys.executable, "-c", MEMORY_SCRIPT, str(path),
                               str(Path(folder) / "out.png")], capture_output=True, text=True,
                              env={**os.environ, "CELVIEWER_CACHE": "off"}, timeout=1800,
                              check=False)
    if done.returncode != 0:
        tail = (done.stderr.strip().splitlines() or ["no output"])[-1]
        raise RuntimeError(f"render of {path.name} failed: {tail}")
    measured = json.loads(done.stdout.strip().splitlines()[-1])
    above = (measured["peak_mb"] - measured["before_mb"]) * 2**20
    return {"peak_mb": measured["peak_mb"], "before_mb": measured["before_mb"],
            "bytes_per_triangle": above / triangles}


def memory_report(row: dict[str, float], name: str, triangles: int) -> list[str]:
    per = row["bytes_per_triangle"]
    return ["", "## Memory at 10M triangles (issue 29)", "",
            f"`celviewer render {name} -o out.png` (cache off), the process's peak resident "
            f"size {row['peak_mb']:.0f} MB, {row['before_mb']:.0f} MB of it before the file "
            "(Python, numpy, the CLI):", "",
            table(["target", "measured", "limit", "verdict"],
                  [[f"peak memory while loading and drawing, {triangles:,} triangles",
                    f"{per:.0f} bytes / triangle", f"<= {MEMORY_BYTES_PER_TRIANGLE:.0f}",
                    "holds" if per <= MEMORY_BYTES_PER_TRIANGLE else "misses"]])]


def run_prepare(ctx: moderngl.Context, cache: MeshCache, config: BenchConfig,
                say: Callable[[str], None]) -> list[str]:
    sizes = list(config.sizes) if config.quick else list(SIZES)
    files = [cache.file("bumpy", n, fmt) for n in sizes for fmt in FORMATS]
    triangles = {path.name: n for n, path in zip(
        [n for n in sizes for _ in FORMATS], files, strict=True)}
    rounds = max(3, config.frames // 4)
    return preparation_report(preparation_rows(ctx, files, rounds, say), triangles, rounds)


def run_startup(cache: MeshCache, config: BenchConfig, say: Callable[[str], None]) -> list[str]:
    size = config.sizes[0] if config.quick else SIZES[0]
    files = [cache.file("bumpy", size, fmt) for fmt in FORMATS]
    files += [p for p in config.real if p.name == "stanford-bunny.obj"]
    rounds = max(3, config.frames // 4)
    return startup_report(startup_rows(files, rounds, say), rounds)


def run_export_frame(ctx: moderngl.Context, cache: MeshCache, config: BenchConfig,
                     say: Callable[[str], None]) -> list[str]:
    from celviewer.bench.meshes import format_count

    triangles = config.target_size
    say(f"export-frame: {format_count(triangles)} at {STILL_SIZE[0]}x{STILL_SIZE[1]}")
    mesh = cache.generated("bumpy", triangles)[1]
    path = cache.file("bumpy", triangles, "ply")
    frames = max(5, config.frames // 2)
    return export_frame_report(export_frame_rows(ctx, mesh, path, frames),
                               f"bumpy-{format_count(triangles)}", frames)


def ply_faces(path: Path) -> int:
    """The face count a PLY's header announces."""
    with open(path, "rb") as handle:
        for line in handle.read(1 << 16).split(b"\n"):
            words = line.split()
            if words[:2] == [b"element", b"face"]:
                return int(words[2])
    raise ValueError(f"{path.name} announces no faces")


def run_memory(cache: MeshCache, say: Callable[[str], None],
               size: int = 10_000_000) -> list[str]:
    say("memory: writing the 10M-triangle sphere (PLY)")
    path = cache.file("sphere", size, "ply")
    triangles = ply_faces(path)
    say("memory: celviewer render")
    return memory_report(memory_row(path, triangles), path.name, triangles)
