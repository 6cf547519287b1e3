"""File to first frame, against ``trimesh.load`` alone, each in a fresh process.

Every measurement runs in its own subprocess (``python -m celviewer.bench.loading
MODE FILE WARMUP``) so peak memory (``ru_maxrss``) belongs to that one file and
nothing is cached between runs. Both modes first load a small file of the same
format, so lazy imports inside trimesh are paid before the clock starts.

"first frame" is what a user waits for in an open viewer: the GL context and the
renderer's shaders exist already (created before the clock), then the file is
read, built into render buffers, uploaded, and drawn once at 1280x720 with the
default settings (``ctx.finish()`` included).
"""

from __future__ import annotations

import json
import os
import resource
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

#: Modes a worker understands.
MODES = ("trimesh", "trimesh-raw", "celviewer")
FIRST_FRAME_SIZE = (1280, 720)


def _rss_mb() -> float:
    """Current resident set size in MiB (Linux /proc; 0 elsewhere)."""
    try:
        pages = int(Path("/proc/self/statm").read_text().split()[1])
    except (OSError, IndexError, ValueError):
        return 0.0
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def _peak_mb() -> float:
    """Peak resident size of this program in MiB.

    ``VmHWM`` first: ``ru_maxrss`` survives ``exec``, so a worker forked from the big
    benchmark process would report the parent's size as its own peak.
    """
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except (OSError, IndexError, ValueError):
        pass
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / 1024 if sys.platform != "darwin" else peak / 2**20


def worker(mode: str, path: str, warmup: str) -> dict[str, Any]:
    """Runs inside the subprocess; returns what the parent prints in the table."""
    import trimesh

    result: dict[str, Any] = {"mode": mode, "file": path}
    if mode in ("trimesh", "trimesh-raw"):
        def load(file: str) -> object:
            return trimesh.load(file, process=False) if mode == "trimesh-raw" \
                else trimesh.load(file)

        load(warmup)
        before = _rss_mb()
        start = time.perf_counter()
        load(path)
        result["seconds"] = time.perf_counter() - start
    else:
        from celviewer.core.io import build_render_mesh, read_mesh
        from celviewer.core.render.offscreen import OffscreenTarget, create_context
        from celviewer.core.render.renderer import Renderer
        from celviewer.options import Settings

        ctx = create_context()
        renderer = Renderer(ctx)
        target = OffscreenTarget(ctx, FIRST_FRAME_SIZE)
        settings = Settings()
        renderer.set_mesh(build_render_mesh(read_mesh(warmup)))
        renderer.render(target.framebuffer, settings, FIRST_FRAME_SIZE)
        ctx.finish()
        renderer.set_mesh(None)
        before = _rss_mb()
        start = time.perf_counter()
        source = read_mesh(path)
        read = time.perf_counter()
        mesh = build_render_mesh(source)
        built = time.perf_counter()
        renderer.set_mesh(mesh)
        uploaded = time.perf_counter()
        renderer.render(target.framebuffer, settings, FIRST_FRAME_SIZE)
        ctx.finish()
        done = time.perf_counter()
        result.update(seconds=done - start, read=read - start, build=built - read,
                      upload=uploaded - built, frame=done - uploaded,
                      triangles=mesh.triangle_count)
    result["rss_before_mb"] = before
    result["peak_mb"] = _peak_mb()
    return result


def run_worker(mode: str, path: Path, warmup: Path, timeout: float = 900.0) -> dict[str, Any]:
    """One fresh process; raises RuntimeError with its stderr tail if it fails."""
    command = [sys.executable, "-m", "celviewer.bench.loading", mode, str(path), str(warmup)]
    done = subprocess.run(command, capture_output=True, text=True, timeout=timeout, check=False)
    if done.returncode != 0:
        tail = done.stderr.strip().splitlines()[-1:] or ["no output"]
        raise RuntimeError(f"{mode} on {path.name} failed: {tail[0]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


@dataclass
class LoadResult:
    """File to first frame for one file, medians over the repeats."""

    file: str
    fmt: str
    megabytes: float
    triangles: int
    celviewer: float
    trimesh: float
    trimesh_raw: float
    parts: dict[str, float]  # read / build / upload / frame, seconds
    peak_delta_mb: float  # celviewer: peak RSS above what was resident before the file
    trimesh_peak_delta_mb: float
    repeats: int

    @property
    def ratio(self) -> float:
        return self.celviewer / self.trimesh


def measure_file(path: Path, warmup: Path, repeats: int) -> LoadResult:
    """Alternate the modes ``repeats`` times, in fresh processes."""
    runs: dict[str, list[dict[str, Any]]] = {mode: [] for mode in MODES}
    for turn in range(repeats):
        order = MODES if turn % 2 == 0 else MODES[::-1]
        for mode in order:
            runs[mode].append(run_worker(mode, path, warmup))

    def med(mode: str, key: str = "seconds") -> float:
        return statistics.median(r[key] for r in runs[mode])

    def peak(mode: str) -> float:
        return statistics.median(r["peak_mb"] - r["rss_before_mb"] for r in runs[mode])

    ours = runs["celviewer"]
    return LoadResult(
        file=path.name, fmt=path.suffix.lstrip(".").upper(),
        megabytes=path.stat().st_size / 2**20, triangles=int(ours[0]["triangles"]),
        celviewer=med("celviewer"), trimesh=med("trimesh"), trimesh_raw=med("trimesh-raw"),
        parts={key: med("celviewer", key) for key in ("read", "build", "upload", "frame")},
        peak_delta_mb=peak("celviewer"), trimesh_peak_delta_mb=peak("trimesh"),
        repeats=repeats)


def main(argv: list[str]) -> int:
    if len(argv) != 3 or argv[0] not in MODES:
        print(f"usage: python -m celviewer.bench.loading {{{','.join(MODES)}}} FILE WARMUP",
              file=sys.stderr)
        return 2
    print(json.dumps(worker(*argv)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
