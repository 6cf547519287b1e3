"""The benchmark report: every section's tables, and the targets with their verdicts."""

from __future__ import annotations

import os
from datetime import datetime, timezone

from celviewer.bench import meshes
from celviewer.bench.export import format_export
from celviewer.bench.frames import VARIANTS, FrameRow, look_target_rows
from celviewer.bench.loading import LoadResult
from celviewer.bench.report import ms, percent, ratio, size_text, table
from celviewer.bench.sections import Results


def _frame_table(rows: list[FrameRow]) -> str:
    keys = [k for k in VARIANTS if any(k in r.cells for r in rows)]
    header = ["mesh", "triangles", "size", "plain ms (MSAA 4 / 0)", *keys]
    body = []
    for row in rows:
        plain = " / ".join(ms(row.baselines.get(m), 0) if m in row.baselines else "—"
                           for m in (4, 0))
        cells: list[str | None] = []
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
    for drag in sorted(drags, key=lambda e: e.share_of_frame)[-1:]:
        rows.append([f"ramp stop drag (bake + upload) as a share of a frame (worst: {drag.mesh})",
                     percent(drag.share_of_frame), "< 1%",
                     "holds" if drag.share_of_frame < 0.01 else "misses"])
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
    for loaded in results.files:
        if loaded.file.startswith("sphere-") and (
                loaded.fmt not in largest or loaded.triangles > largest[loaded.fmt].triangles):
            largest[loaded.fmt] = loaded
    for fmt, loaded in largest.items():
        rows.append([f"file to first frame vs trimesh.load, {fmt}, {loaded.file}",
                     f"{loaded.ratio:.2f}x", "≤ 1.3x",
                     "holds" if loaded.ratio <= 1.3 else "misses"])
    if results.huge:
        rows.append([f"{results.huge.triangles / 1e6:.0f}M triangles load and render",
                     f"first frame after {results.huge.first_frame:.1f} s", "works", "holds"])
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
        add(f"{h.file} ({h.megabytes:.0f} MB, {h.triangles} triangles): first frame "
            f"after {h.first_frame:.1f} s (read {h.read:.1f}, build {h.build:.1f}, "
            f"upload {h.upload:.2f}, frame {h.frame:.1f}); trimesh.load "
            f"{h.trimesh:.1f} s; peak {h.peak_mb:.0f} MB above the resident size.")
        add("")
        add(_frame_table([h.frames]))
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

