"""Side by side with f3d (PyPI ``f3d``, libf3d with its default options, offscreen EGL).

Frames: f3d and the renderer live in one process, each with its own EGL context
on the same llvmpipe, and their frames are interleaved round by round. f3d's
``window.render()`` is reported as the brief asks; ``render_to_image()`` (render
plus read-back) is reported too, because whether ``render()`` waits for the
rasteriser is up to VTK, while our frame always includes ``ctx.finish()``.

Screenshots: a whole fresh process each, file to PNG: ``celviewer render`` with
its defaults against the same done with f3d's Python API (the wheel has no CLI).
"""

from __future__ import annotations

import gc
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import moderngl

from celviewer.bench.baseline import PlainDraw
from celviewer.bench.frames import VARIANTS
from celviewer.bench.timing import Rounds, frame_seconds
from celviewer.core.io import RenderMesh
from celviewer.core.render.offscreen import OffscreenTarget
from celviewer.core.render.renderer import Renderer
from celviewer.options import Settings

F3D_SCREENSHOT = """
import sys, f3d
engine = f3d.Engine.create(offscreen=True)
engine.window.size = (int(sys.argv[3]), int(sys.argv[4]))
engine.scene.add(sys.argv[1])
engine.window.render_to_image().save(sys.argv[2])
"""


def f3d_version() -> str | None:
    """The installed f3d's version, or None when it is missing or cannot render offscreen."""
    try:
        import f3d
    except ImportError:
        return None
    return str(getattr(f3d, "__version__", "?"))


@dataclass
class F3dFrames:
    """Median seconds of each closure at one mesh and size."""

    mesh: str
    triangles: int
    size: tuple[int, int]
    seconds: dict[str, float]
    frames: dict[str, int]


def _current_context_finish() -> Callable[[], None]:
    """``glFinish`` on whatever context is current (GLVND's libOpenGL), or a no-op."""
    import ctypes
    import ctypes.util

    name = ctypes.util.find_library("OpenGL")
    if name is None:
        return lambda: None
    try:
        return ctypes.CDLL(name).glFinish
    except (OSError, AttributeError):
        return lambda: None


def _f3d_engine(path: Path, size: tuple[int, int]) -> Any:
    import f3d

    engine = f3d.Engine.create(offscreen=True)
    engine.window.size = size
    engine.scene.add(str(path))
    return engine


def measure_frames(ctx: moderngl.Context, mesh: RenderMesh, path: Path, name: str,
                   size: tuple[int, int], frames: int, slow_frames: int) -> F3dFrames:
    """Interleaved: the plain draw, the target frame, our default frame, f3d's frame, and the
    plain draw and target frame without MSAA (f3d's default frame has no anti-aliasing)."""
    engine = _f3d_engine(path, size)
    with ctx:
        renderer = Renderer(ctx)
        renderer.set_mesh(mesh)
        plain = PlainDraw(ctx, mesh)
        target = OffscreenTarget(ctx, size)
    framebuffer = target.framebuffer
    target_settings = VARIANTS["+backface"].settings()
    target_no_msaa = VARIANTS["+backface ms0"].settings()
    default_settings = Settings()

    def ours(draw: Any) -> float:
        with ctx:  # f3d's render made its own context current
            return frame_seconds(ctx, draw)

    finish = _current_context_finish()

    def theirs(draw: Any) -> float:
        start = time.perf_counter()
        draw()
        finish()  # f3d's context is current now; VTK already waits, this only makes sure
        return time.perf_counter() - start

    seconds: dict[str, float] = {}
    counts: dict[str, int] = {}
    try:
        rounds = Rounds(ctx)
        rounds.add("plain draw", lambda: plain.render(framebuffer, target_settings, size),
                   frames, timer=ours)
        rounds.add("cel + backface",
                   lambda: renderer.render(framebuffer, target_settings, size),
                   slow_frames, timer=ours)
        rounds.add(f"celviewer default ({default_settings.outline.method})",
                   lambda: renderer.render(framebuffer, default_settings, size), frames,
                   timer=ours)
        # f3d's default frame has no anti-aliasing: the same without MSAA on our side
        rounds.add("plain draw, MSAA 0",
                   lambda: plain.render(framebuffer, target_no_msaa, size), frames, timer=ours)
        rounds.add("cel + backface, MSAA 0",
                   lambda: renderer.render(framebuffer, target_no_msaa, size), slow_frames,
                   timer=ours)
        window = engine.window
        rounds.add("f3d render()", window.render, frames, timer=theirs)
        rounds.add("f3d render_to_image()", window.render_to_image, slow_frames, timer=theirs)
        for key, series in rounds.run().items():
            seconds[key] = series.median
            counts[key] = len(series.seconds)
    finally:
        # Destroying f3d's window releases whatever EGL context is current, ours included:
        # drop every reference to it first, then make ours current again and leave it so
        # (entering without the matching exit on purpose) for whatever the caller does next.
        rounds = window = engine = None  # type: ignore[assignment]
        gc.collect()
        ctx.__enter__()
        target.release()
        plain.release()
        renderer.release()
    return F3dFrames(name, mesh.triangle_count, size, seconds, counts)


@dataclass
class Screenshot:
    """Whole-process file-to-PNG wall times, medians."""

    file: str
    size: tuple[int, int]
    celviewer: float
    f3d: float
    repeats: int


def _timed(command: list[str], timeout: float) -> float:
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, timeout=timeout, check=False)
    seconds = time.perf_counter() - start
    if done.returncode != 0:
        tail = (done.stderr.strip().splitlines() or ["no output"])[-1]
        raise RuntimeError(f"{command[2]} failed: {tail}")
    return seconds


def measure_screenshot(path: Path, size: tuple[int, int], repeats: int,
                       timeout: float = 900.0) -> Screenshot:
    """``celviewer render`` and the f3d equivalent, alternating, each in a fresh process."""
    ours: list[float] = []
    theirs: list[float] = []
    with tempfile.TemporaryDirectory(prefix="celviewer-bench-") as folder:
        out_ours = str(Path(folder) / "celviewer.png")
        out_theirs = str(Path(folder) / "f3d.png")
        celviewer = [sys.executable, "-m", "celviewer", "render", str(path), "-o", out_ours,
                     "--size", f"{size[0]}x{size[1]}", "--force"]
        f3d = [sys.executable, "-c", F3D_SCREENSHOT, str(path), out_theirs, str(size[0]),
               str(size[1])]
        for turn in range(repeats):
            if turn % 2 == 0:
                ours.append(_timed(celviewer, timeout))
                theirs.append(_timed(f3d, timeout))
            else:
                theirs.append(_timed(f3d, timeout))
                ours.append(_timed(celviewer, timeout))
    return Screenshot(path.name, size, statistics.median(ours), statistics.median(theirs),
                      repeats)
