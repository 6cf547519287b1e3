"""The interaction section's textured asset (issue 29): Flight Helmet in a real window.

95k triangles in six materials, each with its own texture (one blended): the textured,
multi-material path, which the synthetic spheres do not take. A 1280x800 window under Xvfb,
textured mode and a point light, driven by xdotool as ``interaction`` drives the sphere:
the orbit frame (one xdotool chaining moves 10 ms apart, so input stays queued) and the
frame while the light's handle is dragged the same way; offscreen, the full frame, the
window's moving frame and its coarse copy at the window's viewport.
"""

from __future__ import annotations

import shutil
import statistics
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import Any

import moderngl

from celviewer.bench.report import table
from celviewer.bench.viewer_window import ViewerWindow, virtual_display
from celviewer.bench.window_loads import orbit

REPO = Path(__file__).resolve().parents[2]
#: Khronos's original beside the checkout, else the tests' copy (base-colour maps only).
CANDIDATES = (REPO.parent / "shared" / "gltf" / "flighthelmet" / "FlightHelmet.gltf",
              REPO / "tests" / "data" / "gltf" / "flighthelmet" / "FlightHelmet.gltf")
#: The targets: an orbit frame at 15 frames a second, a light drag's frame.
ORBIT_LIMIT_MS = 66.0
LIGHT_DRAG_LIMIT_MS = 30.0
#: The window's viewport at 1280x800 (the side panel takes the rest).
VIEWPORT = (920, 780)
#: The point light's handle in the viewport with room for the drag on either side (one at
#: (0.9, 0.7, 1.4) stood on the panel's edge, so the "light drag" resized the panel).
SESSION = {"shading": {"mode": "textured"},
           "lights": [{"kind": "point", "vector": [0.4, 0.35, 0.7], "radius": 4.0}]}
#: How far the drag takes the pointer from the handle: +-150 pixels across, 60 down.
DRAG_REACH = (150, 60)


def helmet_path() -> Path | None:
    return next((path for path in CANDIDATES if path.exists()), None)


def _drag_light(window: ViewerWindow, seconds: float) -> float:
    """Seconds per frame while the light's handle is dragged (input queued)."""
    window.wait(lambda s: s.get("dragging") is None, 60)
    time.sleep(0.5)  # the orbit's queued frames drawn: the handle is where the state says
    state = window.state()
    handle = next(h for h in state["light_handles"] if h[1] == "move")
    x, y = int(handle[2]), int(handle[3])
    left, top, width, height = state["viewport"]
    reach_x, reach_y = DRAG_REACH
    if not (left + reach_x < x < left + width - reach_x and top < y < top + height - reach_y):
        raise RuntimeError(f"the light's handle at ({x}, {y}) leaves the drag no room in the "
                           f"viewport {state['viewport']}")
    window.xdotool("mousemove", x, y)
    time.sleep(0.5)
    start_frame = window.state()["frame"]
    window.xdotool("mousedown", 1)
    started = time.perf_counter()
    chain: list[object] = []
    for move in range(int(seconds * 100)):
        chain += ["mousemove", x - reach_x + (move * 5) % (2 * reach_x),
                  y + (move * 3) % reach_y, "sleep", 0.01]
    window.xdotool(*chain)
    state = window.state()
    frames = state["frame"] - start_frame
    elapsed = time.perf_counter() - started
    window.xdotool("mouseup", 1)
    if state.get("dragging") != "move light":
        raise RuntimeError(f"the drag was not a light drag ({state.get('dragging')})")
    return elapsed / max(frames, 1)


def window_rows(path: Path, say: Callable[[str], None], seconds: float = 4.0,
                rounds: int = 2) -> dict[str, float]:
    if shutil.which("Xvfb") is None or shutil.which("xdotool") is None:
        raise RuntimeError("needs Xvfb and xdotool")
    from celviewer.core.geometry.simplify import TRIANGLE_BUDGET

    orbits, drags, drawn = [], [], []
    orbit_cpu: list[float] = []
    drag_cpu: list[float] = []
    with virtual_display() as display, tempfile.TemporaryDirectory() as folder:
        window = ViewerWindow(display, Path(folder), path, TRIANGLE_BUDGET, SESSION)
        try:
            window.wait(lambda s: s.get("mesh") is not None and not s.get("previewing"), 300)
            window.wait(lambda s: s.get("coarse_triangles") is not None, 300)
            say("interaction: Flight Helmet loaded; orbit and light drag")
            for _ in range(rounds):
                with _cpu_per_frame(window, orbit_cpu):
                    frame, triangles = orbit(window, seconds, queued=True)
                orbits.append(frame)
                drawn.append(triangles)
                with _cpu_per_frame(window, drag_cpu):
                    drags.append(_drag_light(window, seconds))
        finally:
            window.close()
    return {"orbit": statistics.median(orbits), "light drag": statistics.median(drags),
            "orbit triangles": min(drawn), "orbit CPU": statistics.median(orbit_cpu),
            "light drag CPU": statistics.median(drag_cpu)}


@contextmanager
def _cpu_per_frame(window: ViewerWindow, into: list[float]) -> Iterator[None]:
    """The viewer process's CPU seconds (every thread: llvmpipe rasterises on several) per
    frame it drew meanwhile: what the load of a shared machine does not inflate as it does
    the wall time."""
    frame, cpu = window.state()["frame"], window.cpu_seconds()
    yield
    into.append((window.cpu_seconds() - cpu) / max(window.state()["frame"] - frame, 1))


def frame_rows(ctx: moderngl.Context, path: Path, frames: int) -> dict[str, tuple[float, float]]:
    """Offscreen medians (wall, CPU) at the window's viewport: the still frame, the moving
    frame (no anti-aliasing) and the moving frame of the coarse copy."""
    from celviewer.core.geometry.simplify import reduced_mesh
    from celviewer.core.io import load_mesh
    from celviewer.core.render.offscreen import OffscreenTarget
    from celviewer.core.render.renderer import Renderer
    from celviewer.options import Settings

    mesh = load_mesh(path)
    copy = reduced_mesh(mesh.source, 60.0, mesh.triangle_count // 3)
    with ctx:
        renderer = Renderer(ctx)
        renderer.set_mesh(mesh)
        renderer.set_reduced_mesh(copy, 2)
        target = OffscreenTarget(ctx, VIEWPORT)
    still = Settings()
    still.shading.mode = "textured"
    moving = replace(still, view=replace(still.view, msaa=0))
    variants: dict[str, tuple[Settings, int]] = {"still frame": (still, 0),
                                                 "moving frame": (moving, 0),
                                                 "moving frame, coarse copy": (moving, 2)}
    samples: dict[str, list[tuple[float, float]]] = {name: [] for name in variants}
    try:
        for turn in range(frames + 1):
            for name, (settings, level) in variants.items():
                settings.camera.azimuth += 0.5  # a new view, as an orbit's frames are
                with ctx:
                    ctx.finish()
                    wall, cpu = time.perf_counter(), time.process_time()
                    renderer.render(target.framebuffer, settings, VIEWPORT, reduced=level)
                    ctx.finish()
                    if turn:  # the first round compiles the programs
                        samples[name].append((time.perf_counter() - wall,
                                              time.process_time() - cpu))
    finally:
        with ctx:
            target.release()
            renderer.release()
    return {name: (statistics.median(s[0] for s in values),
                   statistics.median(s[1] for s in values)) for name, values in samples.items()}


def report_lines(frames: dict[str, tuple[float, float]] | None,
                 window: dict[str, float] | None, name: str) -> list[str]:
    lines = ["", "## Interaction: a textured multi-material asset (issue 29)", ""]
    if frames:
        lines += [f"{name}, textured, offscreen at {VIEWPORT[0]}x{VIEWPORT[1]} (the window's "
                  "viewport), medians of interleaved frames, each from a new view:", "",
                  table(["frame", "wall ms", "CPU ms"],
                        [[label, f"{1000 * wall:.1f}", f"{1000 * cpu:.1f}"]
                         for label, (wall, cpu) in frames.items()]), ""]
    if window:
        orbit_ms, drag_ms = 1000 * window["orbit"], 1000 * window["light drag"]
        lines += [f"Real window (1280x800, Xvfb, xdotool, input queued), {name} textured "
                  "(CPU: the viewer process's, all threads, per frame drawn):", "",
                  table(["target", "measured", "CPU per frame", "limit", "verdict"], [
                      ["orbit frame (GUI included)",
                       f"{orbit_ms:.1f} ms ({window['orbit triangles']:,.0f} triangles)",
                       f"{1000 * window['orbit CPU']:.1f} ms", f"<= {ORBIT_LIMIT_MS:.0f} ms",
                       "holds" if orbit_ms <= ORBIT_LIMIT_MS else "misses"],
                      ["light drag frame", f"{drag_ms:.1f} ms",
                       f"{1000 * window['light drag CPU']:.1f} ms",
                       f"<= {LIGHT_DRAG_LIMIT_MS:.0f} ms",
                       "holds" if drag_ms <= LIGHT_DRAG_LIMIT_MS else "misses"]])]
    return lines


def run_rows(ctx: moderngl.Context, frames: int, say: Callable[[str], None]) -> list[str]:
    path = helmet_path()
    if path is None:
        return ["", "Flight Helmet: not found (../shared/gltf or tests/data/gltf)."]
    say("interaction: Flight Helmet offscreen")
    offscreen = frame_rows(ctx, path, frames)
    window: dict[str, Any] | None = None
    try:
        window = window_rows(path, say)
    except RuntimeError as error:
        say(f"interaction: Flight Helmet window skipped ({error})")
    return report_lines(offscreen, window, path.name)
