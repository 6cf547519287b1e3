"""The real window under hostile files and a long session (Xvfb, real input).

- Broken files opened one after another through the typed-path field: each shows its sentence
  in the error banner, and the mesh and the settings stay as they were.
- A soak: meshes loaded, lights dragged, the ramp painted, keys pressed and screenshots taken
  in a loop for ``CELVIEWER_SOAK_SECONDS`` (60 by default); no frame may end with an OpenGL
  error, and the viewer's memory must stop growing after a warm-up.
"""

from __future__ import annotations

import json
import os
import random
import shutil
import time
from pathlib import Path
from typing import Any

import numpy as np
from test_window import (
    SPOT,
    Viewer,
    display,  # noqa: F401 - a fixture
    near,
    start_viewer,  # noqa: F401 - a fixture
)

from celviewer.session import load_session

from paths import DATA

SOAK_SECONDS = float(os.environ.get("CELVIEWER_SOAK_SECONDS", "60"))
#: Growth of the viewer's resident memory allowed between the end of the warm-up and any
#: later point of the same kind (just after the same mesh was loaded again).
RSS_GROWTH_LIMIT_MB = 60.0


def rss_mb(pid: int, field: str = "VmRSS") -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) / 1024.0
    raise AssertionError(f"no {field} for process {pid}")


def open_typed(viewer: Viewer, path: Path | str) -> None:
    """Ctrl+O focuses the typed path field (no native dialogs here); empty it, type ``path``
    and press Enter. Every key waits until the viewer's state shows it arrived (one
    BackSpace, one character at a time), so a lost key fails instead of being retried."""
    if Path(path).is_absolute() and Path(path).is_relative_to(viewer.folder):
        path = Path(path).relative_to(viewer.folder)  # the viewer runs there: less to type
    viewer.move(60, 300)
    viewer.key("ctrl+o")
    state = viewer.wait(lambda s: s["typing"])
    if state["open_field"]:  # the last path is still there: delete it key by key
        viewer.xdotool("key", "End")
        viewer.settle(1)
        left = state["open_field"]
        while left:
            viewer.xdotool("key", "BackSpace")
            left = left[:-1]
            viewer.wait(lambda s, expected=left: s["open_field"] == expected)
    viewer.type_into_open_field(str(path))
    viewer.xdotool("key", "Return")


def _hostile_files(folder: Path) -> list[tuple[Path, str]]:
    """(file, what its sentence must say): a mesh of each kind of trouble, a session and a
    ramp with unusable values."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "secret.bin").write_bytes(b"\0" * 64)
    inside = folder / "inbox"
    inside.mkdir()
    files = {
        "picture.obj": (b"\x89PNG\r\n\x1a\n" + b"\0" * 64, "is a PNG image"),
        "escape.gltf": (json.dumps({"asset": {"version": "2.0"},
                                    "buffers": [{"uri": "../secret.bin", "byteLength": 64}]}),
                        "outside its folder"),
        "cut.ply": ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                    "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                    "end_header\n0 0 0\n1 0 0\n", "is truncated"),
        "huge.stl": (b"\0" * 80 + (2**32 - 1).to_bytes(4, "little") + b"\0" * 50,
                     "4294967295 triangles"),
        "blind.json": (json.dumps({"format": "celviewer-session", "version": 1,
                                   "camera": {"fov": 0}}), "camera.fov must be between"),
        "glare.txt": ("0.2\n0.5\n7\n", "value 7 is outside 0..1"),
    }
    out = []
    for name, (content, fragment) in files.items():
        path = inside / name
        if isinstance(content, str):
            path.write_text(content)
        else:
            path.write_bytes(content)
        out.append((path, fragment))
    return out


def test_hostile_files_one_after_another_keep_the_mesh(start_viewer):  # noqa: F811
    viewer = start_viewer(lights=[{"kind": "directional", "vector": [0.3, 0.4, -0.8]}])
    viewer.move(60, 300)
    viewer.show_gizmos(False)
    before_pixels = viewer.viewport(viewer.grab())
    before = viewer.state()
    for path, fragment in _hostile_files(viewer.folder):
        previous_error = viewer.state()["last_error"]
        open_typed(viewer, path)
        state = viewer.wait(lambda s, previous=previous_error: s["last_error"] != previous
                            and not s["loading"])
        error = state["last_error"]
        assert error.startswith(f"{path.name}: ") and fragment in error, error
        assert state["messages"][0] == error  # the banner shows it, first
        assert state["mesh"] == "spot.obj" and state["mesh_path"] == str(SPOT)
        assert state["settings"] == before["settings"], f"{path.name} changed the settings"
        assert state["gl_errors"] == 0

    viewer.move(60, 300)
    viewer.settle(3)
    after_pixels = viewer.viewport(viewer.grab())
    assert near(after_pixels, (0.62, 0.1, 0.1), 14).sum() > 3000, "no error banner on screen"
    rows = slice(after_pixels.shape[0] // 3, after_pixels.shape[0])
    assert np.abs(after_pixels[rows].astype(int) - before_pixels[rows].astype(int)).mean() < 2.0
    assert viewer.close() == 0


# --- the soak ----------------------------------------------------------------------------------


def _drag_light(viewer: Viewer, rng: random.Random) -> bool:
    state = viewer.state()
    x0, y0, width, height = state["viewport"]
    moves = [(x, y) for light, part, x, y in state["light_handles"]
             if light == 0 and part == "move"
             and x0 + 90 < x < x0 + width - 90 and y0 + 50 < y < y0 + height - 50]
    if not moves:
        return False
    x, y = moves[0]
    # mostly toward the middle, so the light stays where it can be grabbed
    toward_x = 1 if x < x0 + width / 2 else -1
    toward_y = 1 if y < y0 + height / 2 else -1
    dx = toward_x * rng.randint(20, 80) * (1 if rng.random() < 0.8 else -1)
    dy = toward_y * rng.randint(0, 40)
    viewer.drag((x, y), (x + dx, y + dy), steps=6)
    return True


def _paint_ramp(viewer: Viewer, rng: random.Random) -> None:
    x0, y0, x1, y1 = viewer.state()["ramp_bars"]
    column = (x1 - x0) / 16
    start, end = sorted(rng.sample(range(16), 2))
    y = y0 + (1.0 - rng.uniform(0.2, 1.0)) * (y1 - y0)
    viewer.drag((x0 + (start + 0.5) * column, y), (x0 + (end + 0.5) * column, y), steps=4)


def _screenshot(viewer: Viewer) -> str:
    previous = viewer.state()["last_screenshot"]
    viewer.move(60, 300)
    viewer.key("F12")
    return viewer.wait(lambda s: s["last_screenshot"] != previous)["last_screenshot"]


def _load(viewer: Viewer, path: Path) -> dict[str, Any]:
    open_typed(viewer, path)
    return viewer.wait(lambda s: s["mesh"] == path.name and not s["loading"], timeout=60)


def _multi_material_assets(folder: Path) -> list[Path]:
    """A GLB with textured, cut-out, blended and single-sided materials, and an OBJ with two
    ``usemtl`` groups each with its own ``map_Kd``."""
    from materialfixtures import Quad, checker, solid, write_glb, write_two_material_obj

    glb = write_glb(folder / "materials.glb", [
        Quad((-0.6, 0, 0), texture=solid((255, 0, 0, 255), 64), name="red"),
        Quad((0.6, 0, 0), texture=checker(64, 4, off=(0, 0, 0, 0)), name="lace",
             alpha_mode="MASK", double_sided=True),
        Quad((0, 0, 0.3), size=0.6, texture=solid((0, 0, 255, 120)), name="glass",
             alpha_mode="BLEND")])
    obj = write_two_material_obj(folder, solid((255, 0, 0, 255), 32),
                                 solid((0, 255, 0, 255), 32))
    return [glb, obj]


def test_soak(start_viewer, tmp_path: Path) -> None:  # noqa: F811
    viewer = start_viewer(
        lights=[{"kind": "point", "vector": [0.2, 0.3, -1.1], "radius": 1.6},
                {"kind": "directional", "vector": [-0.4, 0.5, -0.7]}],
        outline={"enabled": True, "width": 3.0, "method": "silhouette"})
    pid = viewer.process.pid
    rng = random.Random(5)
    meshes = []
    for source in (DATA / "meshes" / "suzanne.obj", DATA / "meshes" / "fandisk.obj",
                   DATA / "golden" / "bunny.ply", SPOT):
        meshes.append(viewer.folder / source.name)
        shutil.copyfile(source, meshes[-1])
    meshes[2:2] = _multi_material_assets(viewer.folder)
    hostile = [path for path, _ in _hostile_files(viewer.folder / "hostile")
               if path.suffix != ".json"]
    start_rss = rss_mb(pid)
    start_frame = viewer.state()["frame"]
    started = time.monotonic()
    samples: list[tuple[float, float]] = []
    after_spot: list[float] = []
    counts = {"loads": 0, "refused": 0, "light drags": 0, "ramp strokes": 0, "screenshots": 0,
              "keys": 0}
    cycle = 0
    while time.monotonic() - started < SOAK_SECONDS or cycle < 2:
        cycle += 1
        for mesh in meshes:
            if cycle > 2 and time.monotonic() - started > SOAK_SECONDS:
                break  # warmed up and out of time: stop mid-cycle
            _load(viewer, mesh)
            counts["loads"] += 1
            if mesh.name == SPOT.name:
                viewer.settle(3)
                after_spot.append(rss_mb(pid))
            if _drag_light(viewer, rng):
                counts["light drags"] += 1
            _paint_ramp(viewer, rng)
            counts["ramp strokes"] += 1
            viewer.move(60, 300)
            for key in rng.sample(["t", "bracketright", "bracketleft", "o", "ctrl+z"], 2):
                viewer.key(key)
                counts["keys"] += 1
            shot = _screenshot(viewer)
            assert Path(shot).stat().st_size > 1000
            counts["screenshots"] += 1
            samples.append((time.monotonic() - started, rss_mb(pid)))
            state = viewer.state()
            assert state["gl_errors"] == 0, state["last_gl_error"]
        bad = hostile[cycle % len(hostile)]
        shown = viewer.state()
        open_typed(viewer, bad)
        state = viewer.wait(lambda s, previous=shown["last_error"]: s["last_error"] != previous
                            and not s["loading"])
        assert state["last_error"].startswith(bad.name) and state["mesh"] == shown["mesh"]
        counts["refused"] += 1

    elapsed = time.monotonic() - started
    state = viewer.state()
    frames = state["frame"] - start_frame
    end_rss, peak_rss = rss_mb(pid), rss_mb(pid, "VmHWM")
    growth = max(after_spot[1:]) - after_spot[0]
    report = {"seconds": round(elapsed, 1), "cycles": cycle, "frames": frames,
              "rss_start_mb": round(start_rss, 1), "rss_end_mb": round(end_rss, 1),
              "rss_peak_mb": round(peak_rss, 1),
              "rss_after_spot_mb": [round(v, 1) for v in after_spot],
              "gl_errors": state["gl_errors"], **counts}
    print("\nsoak:", json.dumps(report))
    (tmp_path / "soak.json").write_text(json.dumps({**report, "samples": samples}))

    assert state["gl_errors"] == 0, state["last_gl_error"]
    assert frames > 100
    assert growth < RSS_GROWTH_LIMIT_MB, (
        f"memory grew by {growth:.0f} MB between the first and a later load of spot.obj: "
        f"{report['rss_after_spot_mb']}")
    assert len(list(viewer.screenshots.glob("*.png"))) == counts["screenshots"]
    assert viewer.close() == 0
    last = load_session(viewer.config / "celviewer" / "last-session.json")
    assert Path(last.mesh.path or "").name == state["mesh"]
