"""The ``interaction`` section: what a user feels in the window (issue 16).

Offscreen, in one process and interleaved: the full window frame (MSAA 4, FXAA or the
analytic line coverage), the reduced moving frames (no AA, the simplified copy and the
coarser one), MSAA 2 and no AA,
beside f3d's ``render()`` of the same mesh at the same size; and the share of
pixels each anti-aliasing variant leaves different from an MSAA 4 reference on the
golden scenes' meshes. In a real window under Xvfb driven by xdotool: the orbit
frame (frames the window drew during a continuous drag), the idle CPU (the
viewer process's CPU time over seconds with no input), and the time from start
to the first picture of a 4M-triangle PLY beside ``trimesh.load`` of the file and the
longest gap between UI frames while it loads (``bench/window_loads.py``).
Everything is reported as ratios measured in the same run.
"""

from __future__ import annotations

import shutil
import tempfile
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

import moderngl
import numpy as np

from celviewer.bench import helmet
from celviewer.bench.f3d_compare import _current_context_finish, _f3d_engine
from celviewer.bench.report import table
from celviewer.bench.timing import frame_seconds, median
from celviewer.bench.viewer_window import ViewerWindow, virtual_display
from celviewer.bench.window_loads import measure_load, orbit, trimesh_seconds
from celviewer.core.geometry.simplify import COARSE_SHARE, TRIANGLE_BUDGET, reduced_mesh
from celviewer.core.io import load_mesh
from celviewer.core.meshdata import RenderMesh
from celviewer.core.render.offscreen import OffscreenTarget
from celviewer.core.render.renderer import Renderer
from celviewer.options import Settings

if TYPE_CHECKING:
    from celviewer.bench.meshes import MeshCache
    from celviewer.bench.plan import BenchConfig

REPO = Path(__file__).resolve().parents[2]
#: The golden scenes' meshes and views (tests/core/render/test_golden.py), at 320x240.
#: (name, mesh under tests/data, settings edits by dotted path)
AA_SCENES: list[tuple[str, str, dict[str, object]]] = [
    ("bunny silhouette", "golden/bunny.ply", {"camera.azimuth": 20.0}),
    ("fandisk backface", "meshes/fandisk.obj",
     {"outline.method": "backface", "camera.azimuth": -50.0, "camera.elevation": 30.0}),
    ("suzanne thick outline", "meshes/suzanne.obj", {"outline.width": 6.0}),
    ("spot textured", "meshes/spot.obj", {"shading.mode": "textured", "camera.azimuth": 35.0}),
]
AA_SIZE = (320, 240)
#: A pixel differs from the reference when a channel is off by more than this (of 255).
AA_TOLERANCE = 16
#: Entries of ``frame_costs``' result that are triangle counts, not frame times.
COUNTS = ("reduced triangles", "coarse triangles")
#: The columns of the pictures' table: (MSAA samples, FXAA, analytic line coverage).
AA_COLUMNS = {"no AA": (0, False, False), "FXAA": (0, True, False),
              "analytic": (0, False, True), "MSAA 2": (2, False, False)}


def _edited(settings: Settings, edits: dict[str, object]) -> Settings:
    for path, value in edits.items():
        section, name = path.split(".")
        setattr(getattr(settings, section), name, value)
    return settings


def _read(target: OffscreenTarget) -> np.ndarray:
    return target.read()[..., :3].astype(np.int16)


def aa_quality(ctx: moderngl.Context) -> list[list[object]]:
    """Per scene: the share of pixels each of :data:`AA_COLUMNS` leaves off an MSAA 4
    picture."""
    data = REPO / "tests" / "data"
    rows = []
    with ctx:
        renderer = Renderer(ctx)
        target = OffscreenTarget(ctx, AA_SIZE)
    try:
        for name, mesh_path, edits in AA_SCENES:
            texture = data / "meshes" / "spot_texture.png" if "spot" in mesh_path else None
            with ctx:
                renderer.set_mesh(load_mesh(data / mesh_path, texture=texture))
            base = _edited(Settings(), edits)

            def picture(msaa: int, fxaa: bool = False, analytic: bool = False,
                        base: Settings = base) -> np.ndarray:
                settings = replace(base, view=replace(base.view, msaa=msaa))
                with ctx:
                    renderer.render(target.framebuffer, settings, AA_SIZE, fxaa=fxaa,
                                    analytic=analytic)
                    return _read(target)

            reference = picture(4)
            row: list[object] = [name]
            for msaa, fxaa, analytic in AA_COLUMNS.values():
                off = np.abs(picture(msaa, fxaa, analytic) - reference).max(axis=-1) \
                    > AA_TOLERANCE
                row.append(f"{100 * off.mean():.2f}%")
            rows.append(row)
    finally:
        with ctx:
            target.release()
            renderer.release()
    return rows


def frame_costs(ctx: moderngl.Context, mesh: RenderMesh, path: Path, size: tuple[int, int],
                frames: int, cpu: dict[str, float] | None = None) -> dict[str, float]:
    """Median seconds of each window frame variant and of f3d's ``render()``, interleaved;
    ``cpu`` is filled with the medians of this process's CPU time per frame (llvmpipe's
    threads and f3d's work in it), which moves far less with the machine's load."""
    copy = reduced_mesh(mesh.source, 60.0)
    coarse = reduced_mesh(copy.source, 60.0, TRIANGLE_BUDGET // COARSE_SHARE) if copy else None
    with ctx:
        renderer = Renderer(ctx)
        renderer.set_mesh(mesh)
        renderer.set_reduced_mesh(copy)
        renderer.set_reduced_mesh(coarse, 2)
        target = OffscreenTarget(ctx, size)
    engine = _f3d_engine(path, size)
    finish = _current_context_finish()
    default = Settings()
    no_aa = replace(default, view=replace(default.view, msaa=0))
    msaa2 = replace(default, view=replace(default.view, msaa=2))
    msaa4 = replace(default, view=replace(default.view, msaa=4))
    fb = target.framebuffer
    variants: dict[str, Callable[[], None]] = {
        "full, MSAA 4": lambda: renderer.render(fb, msaa4, size),
        "full, MSAA 2": lambda: renderer.render(fb, msaa2, size),
        "full, FXAA": lambda: renderer.render(fb, no_aa, size, fxaa=True),
        "full, analytic": lambda: renderer.render(fb, no_aa, size, analytic=True),
        "full, no AA": lambda: renderer.render(fb, no_aa, size),
        "reduced (moving)": lambda: renderer.render(fb, no_aa, size, reduced=True),
        "reduced, coarse copy": lambda: renderer.render(fb, no_aa, size, reduced=2),
    }
    seconds: dict[str, list[float]] = {name: [] for name in [*variants, "f3d render()"]}
    cpu_seconds: dict[str, list[float]] = {name: [] for name in seconds}
    try:
        for _ in range(frames):
            for name, draw in variants.items():
                with ctx:
                    ctx.finish()
                    started = time.process_time()
                    seconds[name].append(frame_seconds(ctx, draw))
                    cpu_seconds[name].append(time.process_time() - started)
            started = time.process_time()
            start = time.perf_counter()
            engine.window.render()
            finish()
            seconds["f3d render()"].append(time.perf_counter() - start)
            cpu_seconds["f3d render()"].append(time.process_time() - started)
    finally:
        engine = None
        import gc

        gc.collect()
        ctx.__enter__()  # f3d's window released the current context: ours again
        target.release()
        renderer.release()
    if cpu is not None:
        cpu.update({name: median(values) for name, values in cpu_seconds.items()})
    result = {name: median(values) for name, values in seconds.items()}
    result["reduced triangles"] = float(copy.triangle_count if copy else mesh.triangle_count)
    result["coarse triangles"] = float(coarse.triangle_count if coarse else mesh.triangle_count)
    return result


def window_rows(mesh_file: Path, first_file: Path, say: Callable[[str], None],
                idle_seconds: float = 5.0, drag_seconds: float = 4.0) -> dict[str, float]:
    """Orbit frame and idle CPU with ``mesh_file``; time to first picture of ``first_file``."""
    import trimesh

    if shutil.which("Xvfb") is None or shutil.which("xdotool") is None:
        raise RuntimeError("needs Xvfb and xdotool")
    out: dict[str, float] = {}
    with virtual_display() as display, tempfile.TemporaryDirectory() as folder:
        window = ViewerWindow(display, Path(folder), mesh_file, TRIANGLE_BUDGET)
        try:
            window.wait(lambda s: s.get("mesh") is not None, 600)
            say("interaction: window loaded; waiting for the simplified copy")
            window.wait(lambda s: s.get("reduced_triangles") is not None, 600)
            window.xdotool("mousemove", 400, 400)
            time.sleep(1.0)
            before = window.cpu_seconds()
            time.sleep(idle_seconds)
            out["idle CPU (share of a core)"] = (window.cpu_seconds() - before) / idle_seconds
            out["orbit frame, a process per move (window, s)"], _ = orbit(window, drag_seconds)
            out["orbit frame (window, s)"], out["orbit triangles"] = \
                orbit(window, drag_seconds, queued=True)
        finally:
            window.close()
        warmup = first_file.with_name("warmup.ply")
        if not warmup.exists():
            import trimesh

            trimesh.creation.icosphere(3).export(warmup)
        out["trimesh.load (s)"] = trimesh_seconds(first_file, warmup)
        say("interaction: the window opens the 4M PLY (the pointer moving)")
        load = measure_load(display, Path(folder), first_file, say, orbit_seconds=drag_seconds)
        out["first picture (s)"] = load["first picture (s)"]
        out["full mesh (s)"] = load["full mesh (s)"]
        out["longest UI frame gap while loading (s)"] = load["longest gap (ms)"] / 1000
        out["first full frame (s)"] = load["first full frame (s)"]
    return out


def report_lines(quality: list[list[object]], costs: dict[str, float], mesh: str,
                 size: tuple[int, int], window: dict[str, float] | None,
                 first: str) -> list[str]:
    f3d = costs["f3d render()"]
    lines = ["", "## Interaction (window frames, idle, first picture)", "",
             f"Offscreen frames of {mesh} at {size[0]}x{size[1]}, medians of interleaved "
             f"rounds; the reduced copy has {costs['reduced triangles']:,.0f} triangles, the "
             f"coarse one {costs['coarse triangles']:,.0f}.", ""]
    names = [n for n in costs if n not in COUNTS]
    lines.append(table(["frame", "ms", "/ f3d render()"],
                       [[n, f"{1000 * costs[n]:.1f}", f"{costs[n] / f3d:.2f}x"] for n in names]))
    lines += ["", f"Pixels off an MSAA 4 picture by more than {AA_TOLERANCE}/255 "
              f"({AA_SIZE[0]}x{AA_SIZE[1]}):", ""]
    lines.append(table(["scene", *AA_COLUMNS], quality))
    if window:
        lines += ["", f"Real window (1280x800, Xvfb, xdotool), {mesh}:", ""]
        orbit = window["orbit frame (window, s)"]
        paced = window["orbit frame, a process per move (window, s)"]
        lines.append(table(["measure", "value"], [
            ["orbit frame (window, input queued: one xdotool, a move every 10 ms)",
             f"{1000 * orbit:.1f} ms = {orbit / f3d:.2f}x f3d render()"],
            ["orbit frame (window, an xdotool process per move)",
             f"{1000 * paced:.1f} ms = {paced / f3d:.2f}x f3d render()"],
            ["triangles drawn while orbiting", f"{window['orbit triangles']:,.0f}"],
            ["idle CPU", f"{100 * window['idle CPU (share of a core)']:.2f}% of a core"],
            [f"first picture of {first} (process start)",
             f"{window['first picture (s)']:.1f} s = "
             f"{window['first picture (s)'] / window['trimesh.load (s)']:.2f}x trimesh.load "
             f"({window['trimesh.load (s)']:.1f} s)"],
            ["full mesh on screen (process start)", f"{window['full mesh (s)']:.1f} s"],
            ["longest gap between UI frames while it loads (pointer moving)",
             f"{1000 * window['longest UI frame gap while loading (s)']:.0f} ms"],
            ["first full frame of it (one still frame)",
             f"{window['first full frame (s)']:.1f} s"],
        ]))
    return lines


def run_section(ctx: moderngl.Context, cache: MeshCache, config: BenchConfig,
                say: Callable[[str], None]) -> list[str]:
    """The section as ``bench.run`` calls it (``cache``: its ``MeshCache``); report lines."""
    from celviewer.bench import meshes

    size, triangles = (1280, 720), config.target_size
    mesh = cache.generated("bumpy", triangles)[1]
    path = cache.file("bumpy", triangles, "ply")
    say(f"interaction: frames of {meshes.format_count(triangles)} at 1280x720")
    costs = frame_costs(ctx, mesh, path, size, max(config.frames // 4, 3))
    say("interaction: anti-aliasing against MSAA 4")
    quality = aa_quality(ctx)
    first = cache.file("bumpy", meshes.parse_count("4m"), "ply")
    say("interaction: the real window")
    window = window_rows(path, first, say)
    return [*report_lines(quality, costs, f"bumpy-{meshes.format_count(triangles)}", size,
                          window, first.name),
            *helmet.run_rows(ctx, max(config.frames // 2, 5), say)]
