"""The ``window-loads`` section: a real window (Xvfb) loading 4M and 10M triangles (issue 16).

For each size a bumpy sphere is written as a PLY into a temporary folder and opened by a
fresh viewer process while xdotool moves the pointer over the viewport every 30 ms (a user
waiting: every event asks for a frame, so the gaps between frames are the window's answer
time, not the spinner's 12 Hz). Measured: ``trimesh.load`` of the file (a process of its
own, imports paid before the clock), the first picture and the full mesh from the viewer's
process start, the longest gap between two UI frames while the load runs (the window's
probe: from the end of one frame to the end of the next, up to the moment the full mesh is
in, its upload included) beside the longest gap with the pointer moving once nothing loads
(what the shared machine allows a frame), the first full frame after the load (one still
frame of the whole mesh),
the orbit frame once the simplified copy is in (a drag's duration over the frames drawn),
and the least memory the system had available during the load.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from celviewer.bench.report import table
from celviewer.bench.viewer_window import ViewerWindow, virtual_display
from celviewer.core.geometry.simplify import TRIANGLE_BUDGET

if TYPE_CHECKING:
    from celviewer.bench.meshes import MeshCache

SIZES = ("4m", "10m")
_TRIMESH = ("import sys, time, trimesh; trimesh.load(sys.argv[2]); start = time.perf_counter(); "
            "trimesh.load(sys.argv[1]); print(time.perf_counter() - start)")


def trimesh_seconds(path: Path, warmup: Path) -> float:
    """``trimesh.load(path)`` in a process of its own, after a small file of the same format."""
    out = subprocess.run([sys.executable, "-c", _TRIMESH, str(path), str(warmup)],
                         capture_output=True, text=True, check=True, timeout=1800)
    return float(out.stdout.split()[-1])


def _available_gb() -> float:
    for line in Path("/proc/meminfo").read_text().splitlines():
        if line.startswith("MemAvailable:"):
            return int(line.split()[1]) / 2 ** 20
    return float("nan")


class _Pointer:
    """Moves the pointer over the viewport every 30 ms and watches the memory available."""

    def __init__(self, window: ViewerWindow) -> None:
        self.window, self.running, self.least_gb = window, True, _available_gb()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        step = 0
        while self.running:
            step += 1
            self.window.xdotool("mousemove", 400 + 4 * (step % 2), 400)
            self.least_gb = min(self.least_gb, _available_gb())
            time.sleep(0.03)

    def stop(self) -> None:
        self.running = False
        self.thread.join(10)


def pointer_gap(window: ViewerWindow, seconds: float = 3.0) -> float:
    """The longest gap between frames (the probe read every 10 ms) while the pointer moves
    and nothing loads: what this machine's load allows a GUI-only frame, for comparison."""
    pointer = _Pointer(window)
    try:
        frame, at, longest = window.state().get("frame"), time.perf_counter(), 0.0
        until = at + seconds
        while time.perf_counter() < until:
            now, current = time.perf_counter(), window.state().get("frame")
            if current != frame:
                longest, frame, at = max(longest, now - at), current, now
            time.sleep(0.01)
    finally:
        pointer.stop()
    return longest


def orbit(window: ViewerWindow, seconds: float, queued: bool = False) -> tuple[float, float]:
    """(seconds per frame, fewest triangles drawn) over a drag of ``seconds``.

    By default an xdotool process per move, with the window's state read between moves:
    the window draws on change, so it may wait for input, and this measures the pace of
    that loop as much as the frame. ``queued``: one xdotool chaining moves 10 ms apart
    keeps input queued, so the frames counted over the drag are the window's own rate."""
    window.xdotool("mousemove", 400, 400)
    time.sleep(0.5)
    start_frame = window.state()["frame"]
    window.xdotool("mousedown", 1)
    started = time.perf_counter()
    drawn: list[int | None] = []
    if queued:
        chain: list[object] = []
        for move in range(int(seconds * 100)):
            chain += ["mousemove", 400 + (move * 7) % 300, 400 + (move * 3) % 40, "sleep", 0.01]
        window.xdotool(*chain)
        drawn.append(window.state().get("drawn_triangles"))
    else:
        step = 0
        while time.perf_counter() - started < seconds:
            step += 1
            window.xdotool("mousemove", 400 + (step * 7) % 300, 400)
            drawn.append(window.state().get("drawn_triangles"))
    frames = window.state()["frame"] - start_frame
    elapsed = time.perf_counter() - started
    window.xdotool("mouseup", 1)
    counts = [count for count in drawn if count]
    return elapsed / max(frames, 1), float(min(counts)) if counts else float("nan")


def measure_load(display: str, folder: Path, path: Path, say: Callable[[str], None],
                 orbit_seconds: float = 4.0) -> dict[str, float]:
    """One viewer process opening ``path``: the rows of the module's docstring."""
    out: dict[str, float] = {"available before (GB)": _available_gb()}
    window = ViewerWindow(display, folder, path, TRIANGLE_BUDGET)
    try:
        window.wait(lambda s: s.get("frame", 0) > 0, 300)
        pointer = _Pointer(window)
        try:
            shown = window.wait(lambda s: bool(s.get("drawn_triangles")), 1800)
            out["first picture (s)"] = shown - window.started
            full = window.wait(lambda s: s.get("mesh") == path.name, 1800)
            out["full mesh (s)"] = full - window.started
        finally:
            pointer.stop()
        window.wait(lambda s: s.get("first_full_frame_ms") is not None, 600)
        state = window.state()
        out["longest gap (ms)"] = state["load_frame_gap_ms"]
        out["frames while loading"] = state["load_frames"]
        out["first full frame (s)"] = state["first_full_frame_ms"] / 1000
        out["least available (GB)"] = pointer.least_gb
        say(f"window-loads: {path.name} in; waiting for the simplified copy")
        window.wait(lambda s: s.get("reduced_triangles") is not None, 1800)
        out["copy in (s)"] = time.perf_counter() - window.started
        time.sleep(1.0)
        out["gap, nothing loading (ms)"] = 1000 * pointer_gap(window)
        out["orbit frame (s)"], out["orbit triangles"] = orbit(window, orbit_seconds)
    finally:
        window.close()
    return out


def run_section(cache: type[MeshCache], say: Callable[[str], None],
                sizes: tuple[str, ...] = SIZES) -> list[str]:
    """The section as ``bench.run`` calls it (``cache``: a ``MeshCache`` class); report lines."""
    from celviewer.bench import meshes

    rows = []
    with tempfile.TemporaryDirectory(prefix="celviewer-window-loads-") as temporary, \
            virtual_display() as display:
        folder = Path(temporary)
        files = cache(folder / "meshes")
        warmup = files.file("bumpy", 10_000, "ply")
        for size in sizes:
            triangles = meshes.parse_count(size)
            say(f"window-loads: writing the {size} bumpy sphere")
            path = files.file("bumpy", triangles, "ply")
            say(f"window-loads: trimesh.load of {path.name}")
            base = trimesh_seconds(path, warmup)
            say(f"window-loads: the window opens {path.name}")
            run = measure_load(display, folder, path, say)
            rows.append(row(size, path, base, run))
            path.unlink()  # the 10M file is 190 MB
    return report_lines(rows)


def row(size: str, path: Path, base: float, run: dict[str, float]) -> list[object]:
    first = run["first picture (s)"]
    return [size, f"{path.stat().st_size / 2 ** 20:.0f} MB", f"{base:.1f} s",
            f"{first:.1f} s = {first / base:.2f}x", f"{run['full mesh (s)']:.1f} s",
            f"{run['longest gap (ms)']:.0f} ms ({run['frames while loading']:.0f} frames)",
            f"{run['gap, nothing loading (ms)']:.0f} ms",
            f"{run['first full frame (s)']:.1f} s",
            f"{1000 * run['orbit frame (s)']:.0f} ms ({run['orbit triangles']:,.0f})",
            f"{run['least available (GB)']:.1f} of {run['available before (GB)']:.1f} GB"]


def report_lines(rows: list[list[object]]) -> list[str]:
    return ["", "## Window loads (real window under Xvfb, pointer moving)", "",
            table(["mesh", "PLY", "trimesh.load", "first picture (process start)",
                   "full mesh on screen", "longest UI frame gap while loading",
                   "same, nothing loading",
                   "first full frame", "orbit frame (triangles drawn)",
                   "least memory available"], rows)]
