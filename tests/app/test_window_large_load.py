"""A real window (Xvfb) keeps drawing frames while a large mesh loads in its child process,
and Cancel stops the load: the child is killed and the mesh shown stays (issue 16)."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import pytest
from cpuclock import slowdown
from test_window import (
    Viewer,
    display,  # noqa: F401 - a fixture
    start_viewer,  # noqa: F401 - a fixture
)
from test_window_robustness import open_typed

from celviewer.bench.meshes import displaced_sphere

#: Generous for a shared CI machine: the same load in a thread of the window's process
#: stalled frames for seconds; here the longest gap is usually well under 0.2 s. On a busy
#: machine the limit grows with how much slower the wall clock runs for a process there
#: (``cpuclock.slowdown``, measured before and after the load).
LONGEST_GAP_MS = 1500


def _children(pid: int) -> set[int]:
    found: set[int] = set()
    for task in Path(f"/proc/{pid}/task").iterdir():
        text = (task / "children").read_text().split()
        found.update(int(child) for child in text)
    return found


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(") ")[1][0] != "Z"
    except OSError:
        return False


@pytest.fixture
def big_ply(tmp_path: Path) -> Path:
    import trimesh

    mesh = displaced_sphere(2_000_000)
    path = tmp_path / "bumpy.ply"  # about 38 MB: loaded in a child process
    trimesh.Trimesh(mesh.positions, mesh.faces, process=False).export(path)
    return path


class _Wiggle:
    """Moves the pointer over the viewport, as a user waiting would: every event asks for
    a frame, so the gaps between frames are the window's answer time."""

    def __init__(self, viewer: Viewer) -> None:
        self.viewer, self.running = viewer, True
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        step = 0
        while self.running:
            step += 1
            self.viewer.move(300 + 4 * (step % 2), 300)
            time.sleep(0.03)

    def stop(self) -> None:
        self.running = False
        self.thread.join(5)


def test_frames_keep_coming_while_a_large_mesh_loads_and_cancel_kills_the_child(
        start_viewer, big_ply: Path, monkeypatch: pytest.MonkeyPatch) -> None:  # noqa: F811
    monkeypatch.setenv("CELVIEWER_TRIANGLE_BUDGET", "100000")
    viewer = start_viewer()
    shown = viewer.state()["mesh"]
    busy = slowdown()
    open_typed(viewer, big_ply)
    wiggle = _Wiggle(viewer)
    try:
        seen_preview = viewer.wait(lambda s: s["previewing"] or s["mesh"] == "bumpy.ply", 300)
        state = viewer.wait(lambda s: s["mesh"] == "bumpy.ply", 300)
    finally:
        wiggle.stop()
    busy = max(busy, slowdown())
    assert seen_preview["previewing"], "the first picture did not come before the full mesh"
    assert state["load_frames"] >= 10, state["load_frames"]
    assert state["load_frame_gap_ms"] < LONGEST_GAP_MS * busy, (state["load_frame_gap_ms"],
                                                                  busy)
    assert state["gl_errors"] == 0 and state["last_error"] is None

    # again, and Cancel while it builds: the child goes, the mesh shown stays
    viewer.wait(lambda s: s["reduced_triangles"] is not None, 120)
    open_typed(viewer, big_ply)
    # the overlay is centred and its text says the stage: point at the button until it
    # stays where it was drawn, then press and release in frames of their own
    viewer.wait(lambda s: s["loading"] and s["loading_stage"].startswith("building")
                and s["cancel_load"], 60)
    before = _children(viewer.process.pid)
    for _ in range(10):
        x0, y0, x1, y1 = rect = viewer.state()["cancel_load"]
        viewer.move((x0 + x1) / 2, (y0 + y1) / 2)
        if viewer.settle(2)["cancel_load"] == rect:
            break
    viewer.xdotool("mousedown", 1)
    viewer.settle(2)
    viewer.xdotool("mouseup", 1)
    state = viewer.wait(lambda s: not s["loading"])
    assert any(text.startswith("Stopped loading bumpy.ply") for text in state["messages"])
    assert state["mesh"] == "bumpy.ply" and shown != "bumpy.ply"
    deadline = time.monotonic() + 60
    while any(_alive(pid) for pid in before) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_alive(pid) for pid in before), "the loading process was not stopped"
    assert viewer.settle()["gl_errors"] == 0
