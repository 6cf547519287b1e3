"""Line types: their frame cost beside the silhouette alone, and their load cost.

Frames are measured in interleaved rounds on one framebuffer (1280x720, MSAA 4): the
default frame (cel, silhouette outline) against the same frame with every line type on.
The load cost is each line type's CPU pass (``core/geometry/lines.py``) and normal
smoothing at 10 steps, timed once on a mesh whose derived arrays were just dropped. The
generated meshes have no materials of their own, so the bench gives the faces on either
side of x = 0 two materials.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import moderngl
import numpy as np

from celviewer.bench.report import ms, ratio, table
from celviewer.bench.timing import Rounds
from celviewer.core.geometry.lines import line_edges
from celviewer.core.geometry.smoothing import smooth_normals
from celviewer.core.meshdata import Material, RenderMesh
from celviewer.core.render.offscreen import OffscreenTarget
from celviewer.core.render.renderer import Renderer
from celviewer.options import LINE_TYPES, Settings

if TYPE_CHECKING:
    from celviewer.bench.meshes import MeshCache
    from celviewer.bench.plan import BenchConfig

#: The issue's target: every line type on costs at most this times the silhouette frame.
TARGET_RATIO = 1.3


@dataclass
class LineRow:
    mesh: str
    triangles: int
    silhouette: float
    all_lines: float
    edges: dict[str, int] = field(default_factory=dict)
    load: dict[str, float] = field(default_factory=dict)
    #: Frames of the stroke features (issue 26), by name: no lines at all, the screen-space
    #: outline, the tapered silhouette, the distance curve; and the SVG export, once.
    strokes: dict[str, float] = field(default_factory=dict)


def _with_materials(mesh: RenderMesh) -> RenderMesh:
    """The mesh in two materials, its left and right halves: faces reordered so each is one
    run (``SourceMesh.material_spans``), as the readers group them."""
    # by place, not index: a subdivided sphere's face order interleaves its regions
    centres = mesh.positions.take(mesh.faces[:, 0].astype(np.intp), axis=0)
    ids = (centres[:, 0] > 0).astype(np.int32)
    order = np.argsort(ids, kind="stable")
    new_index = np.empty_like(order)
    new_index[order] = np.arange(len(order))
    neighbours = mesh.neighbours.take(order, axis=0)
    neighbours = np.where(neighbours >= 0, new_index.take(np.maximum(neighbours, 0)),
                          -1).astype(mesh.neighbours.dtype)
    left = int(np.count_nonzero(ids == 0))
    spans = [(i, first, count) for i, first, count in
             ((0, 0, left), (1, left, len(ids) - left)) if count]
    source = replace(mesh.source, faces=mesh.source.faces.take(order, axis=0),
                     materials=[Material("left"), Material("right")], material_spans=spans)
    return replace(mesh, faces=mesh.faces.take(order, axis=0),
                   adjacency=mesh.adjacency.take(order, axis=0),
                   face_planes=mesh.face_planes.take(order, axis=0), neighbours=neighbours,
                   source=source, fold_patches=[], derived={})


def measure_lines(ctx: moderngl.Context, mesh: RenderMesh, name: str, size: tuple[int, int],
                  frames: int) -> LineRow:
    mesh = _with_materials(mesh)
    row = LineRow(name, mesh.triangle_count, 0.0, 0.0)
    for kind in LINE_TYPES:
        started = time.perf_counter()
        row.edges[kind] = len(line_edges(mesh, kind))
        row.load[kind] = time.perf_counter() - started
    started = time.perf_counter()
    smooth_normals(mesh, 10)
    row.load["normal smoothing 10"] = time.perf_counter() - started

    silhouette = Settings()
    every = Settings()
    for kind in LINE_TYPES:
        setattr(every.lines, kind, True)
    bare, screen, taper, distance = (Settings() for _ in range(4))
    bare.outline.enabled = bare.lines.boundary = False
    screen.outline.method = "screen"
    taper.outline.taper = 40.0
    distance.outline.width_by = "distance:5,1"
    renderer = Renderer(ctx)
    target = OffscreenTarget(ctx, size)
    try:
        renderer.set_mesh(mesh)
        rounds = Rounds(ctx)
        rounds.add("silhouette", lambda: renderer.render(target.framebuffer, silhouette, size),
                   frames)
        rounds.add("all", lambda: renderer.render(target.framebuffer, every, size), frames)
        def drawing(settings: Settings) -> Callable[[], None]:
            return lambda: renderer.render(target.framebuffer, settings, size)

        for name, settings in (("no lines", bare), ("screen", screen), ("taper", taper),
                               ("distance", distance)):
            rounds.add(name, drawing(settings), frames)
        series = rounds.run()
        row.silhouette, row.all_lines = series["silhouette"].median, series["all"].median
        for name in ("no lines", "screen", "taper", "distance"):
            row.strokes[name] = series[name].median
        from celviewer.export.svg import render_svg

        started = time.perf_counter()
        render_svg(renderer, silhouette, size)
        row.strokes["svg export"] = time.perf_counter() - started
    finally:
        target.release()
        renderer.release()
    return row


def lines_report(rows: list[LineRow]) -> list[str]:
    """The report's section: frame table, then load table."""
    out = ["## Line types (medians, ms; load: one run, s)", "",
           f"Frame at 1280x720 with MSAA 4: the default (cel + silhouette) against every line "
           f"type on (target <= {TARGET_RATIO}x).", ""]
    out.append(table(["mesh", "triangles", "silhouette", "all line types", "ratio", "verdict"],
                     [[r.mesh, f"{r.triangles:,}", ms(r.silhouette), ms(r.all_lines),
                       ratio(r.all_lines / r.silhouette),
                       "ok" if r.all_lines <= TARGET_RATIO * r.silhouette else "over"]
                      for r in rows]))
    out += ["", "Strokes (issue 26), same rounds: the screen-space outline against a frame "
            "without lines (target < 1.3x), the tapered silhouette and the distance curve "
            "(edges found and chained on the CPU each frame); the SVG export once (s):", ""]
    out.append(table(["mesh", "no lines", "screen", "ratio", "taper", "distance", "svg (s)"],
                     [[r.mesh, ms(r.strokes["no lines"]), ms(r.strokes["screen"]),
                       ratio(r.strokes["screen"] / r.strokes["no lines"]),
                       ms(r.strokes["taper"]), ms(r.strokes["distance"]),
                       f"{r.strokes['svg export']:.2f}"] for r in rows if r.strokes]))
    out += ["", "Load cost of each line type's edges (edge count), and of normal smoothing:", ""]
    names = list(dict.fromkeys(k for r in rows for k in r.load))
    out.append(table(["mesh", *names],
                     [[r.mesh, *(f"{r.load[n]:.3f}" + (f" ({r.edges[n]:,})" if n in r.edges
                                                         else "") for n in names)]
                      for r in rows]))
    return out


def run_section(ctx: moderngl.Context, cache: MeshCache, config: BenchConfig,
                say: Callable[[str], None]) -> list[str]:
    """The section for ``python -m celviewer.bench --only lines``: the bumpy sphere of each
    ``--sizes`` entry at the first resolution; returns the report's lines."""
    from celviewer.bench import meshes

    rows = []
    for triangles in config.sizes:
        _, mesh = cache.generated("bumpy", triangles)
        name = f"bumpy-{meshes.format_count(mesh.triangle_count)}"
        say(f"lines: {name}")
        rows.append(measure_lines(ctx, mesh, name, config.resolutions[0], config.frames))
    return ["", *lines_report(rows)]
