"""The ``aa`` section: what each window anti-aliasing costs and how near MSAA 4 it draws.

Frames: the 1.3M-triangle bumpy sphere at 1280x720 with the default outline, MSAA 4 (the
exports' picture), the analytic line coverage (core/render/edge_aa.py), FXAA and no AA,
interleaved with f3d's ``render()`` of the same mesh (``interaction.frame_costs``).

Pictures: the golden scenes' meshes at 320x240, each variant against the MSAA 4 picture and
against a 16-sample one (drawn at 4x4 the size without AA, lines as wide for that height, and
averaged down): the share of pixels off by more than 16/255 in a channel, and the mean
absolute difference. On llvmpipe MSAA shades every sample, so it also smooths band edges and
textures; the 16-sample picture says how far MSAA 4 itself is from a finer one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING

import moderngl
import numpy as np

from celviewer.bench.interaction import (
    AA_SCENES,
    AA_SIZE,
    AA_TOLERANCE,
    COUNTS,
    REPO,
    _edited,
    frame_costs,
)
from celviewer.bench.report import table
from celviewer.core.io import load_mesh
from celviewer.core.render.offscreen import OffscreenTarget
from celviewer.core.render.renderer import Renderer
from celviewer.options import Settings

if TYPE_CHECKING:
    from celviewer.bench.meshes import MeshCache
    from celviewer.bench.plan import BenchConfig

#: Samples per pixel side of the fine reference.
SUPERSAMPLE = 4
#: Variant -> (MSAA samples, FXAA, analytic line coverage).
VARIANTS: dict[str, tuple[int, bool, bool]] = {
    "no AA": (0, False, False),
    "FXAA": (0, True, False),
    "analytic": (0, False, True),
    "MSAA 2": (2, False, False),
    "MSAA 4": (4, False, False),
}


def _off(image: np.ndarray, reference: np.ndarray) -> str:
    difference = np.abs(image - reference)
    share = 100 * (difference.max(axis=-1) > AA_TOLERANCE).mean()
    return f"{share:.2f}% / {difference.mean():.2f}"


def aa_pictures(ctx: moderngl.Context) -> tuple[list[list[object]], list[list[object]]]:
    """Per scene, each variant against MSAA 4, and against the 16-sample picture."""
    data = REPO / "tests" / "data"
    width, height = AA_SIZE
    fine_size = (width * SUPERSAMPLE, height * SUPERSAMPLE)
    with ctx:
        renderer = Renderer(ctx)
        target = OffscreenTarget(ctx, AA_SIZE)
        fine = OffscreenTarget(ctx, fine_size)
    against_msaa: list[list[object]] = []
    against_fine: list[list[object]] = []
    try:
        for name, mesh_path, edits in AA_SCENES:
            texture = data / "meshes" / "spot_texture.png" if "spot" in mesh_path else None
            with ctx:
                renderer.set_mesh(load_mesh(data / mesh_path, texture=texture))
            base = _edited(Settings(), edits)
            # line widths are pixels at this height, so the fine picture's are as wide
            base.lines.reference_height = float(height)

            def picture(msaa: int, fxaa: bool = False, analytic: bool = False,
                        into: OffscreenTarget = target, size: tuple[int, int] = AA_SIZE,
                        base: Settings = base) -> np.ndarray:
                settings = replace(base, view=replace(base.view, msaa=msaa))
                with ctx:
                    renderer.render(into.framebuffer, settings, size, fxaa=fxaa,
                                    analytic=analytic)
                    return into.read()[..., :3].astype(np.float64)

            reference = picture(4)
            finer = picture(0, into=fine, size=fine_size).reshape(
                height, SUPERSAMPLE, width, SUPERSAMPLE, 3).mean(axis=(1, 3))
            images = {label: picture(msaa, fxaa, analytic)
                      for label, (msaa, fxaa, analytic) in VARIANTS.items()}
            against_msaa.append([name, *(_off(images[label], reference)
                                         for label in VARIANTS if label != "MSAA 4")])
            against_fine.append([name, *(_off(images[label], finer) for label in VARIANTS)])
    finally:
        with ctx:
            fine.release()
            target.release()
            renderer.release()
    return against_msaa, against_fine


def report_lines(costs: dict[str, float], cpu: dict[str, float], pictures: tuple[list, list],
                 mesh: str, size: tuple[int, int], rounds: int) -> list[str]:
    lines = ["", "## Anti-aliasing (window frames and their pictures)", "",
             f"Offscreen frames of {mesh} at {size[0]}x{size[1]}, medians of {rounds} "
             "interleaved rounds; CPU = this process's CPU time per frame (llvmpipe's threads "
             "and f3d's work in it):", ""]
    names = [n for n in costs if n not in COUNTS]
    lines.append(table(
        ["frame", "wall ms", "/ f3d render()", "CPU ms", "/ f3d render()", "/ MSAA 4"],
        [[n, f"{1000 * costs[n]:.1f}", f"{costs[n] / costs['f3d render()']:.2f}x",
          f"{1000 * cpu[n]:.1f}", f"{cpu[n] / cpu['f3d render()']:.2f}x",
          f"{cpu[n] / cpu['full, MSAA 4']:.2f}x"] for n in names]))
    header = [label for label in VARIANTS if label != "MSAA 4"]
    lines += ["", f"Against the MSAA 4 picture ({AA_SIZE[0]}x{AA_SIZE[1]}): pixels off by more "
              f"than {AA_TOLERANCE}/255 / mean absolute difference (of 255):", ""]
    lines.append(table(["scene", *header], pictures[0]))
    lines += ["", f"Against a {SUPERSAMPLE * SUPERSAMPLE}-sample picture, the same measures:", ""]
    lines.append(table(["scene", *VARIANTS], pictures[1]))
    return lines


def run_section(ctx: moderngl.Context, cache: MeshCache, config: BenchConfig,
                say: Callable[[str], None]) -> list[str]:
    """The section as ``bench.run`` calls it (``cache``: its ``MeshCache``); report lines."""
    from celviewer.bench import meshes

    size, triangles = (1280, 720), config.target_size
    mesh = cache.generated("bumpy", triangles)[1]
    path = cache.file("bumpy", triangles, "ply")
    rounds = max(config.frames // 4, 3)
    say(f"aa: frames of {meshes.format_count(triangles)} at 1280x720")
    cpu: dict[str, float] = {}
    costs = frame_costs(ctx, mesh, path, size, rounds, cpu)
    say("aa: pictures against MSAA 4 and 16 samples")
    pictures = aa_pictures(ctx)
    return report_lines(costs, cpu, pictures, f"bumpy-{meshes.format_count(triangles)}", size,
                        rounds)
