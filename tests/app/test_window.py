"""The real viewer window under Xvfb, driven by real input (xdotool), checked on
real pixels (ImageMagick's ``import``).

Each test starts ``python -m celviewer --session FILE`` with its own config folder
and working directory. The window's test hook (``CELVIEWER_TEST_STATE``) tells
where things are on screen and what the viewer believes (selected light, mesh,
last error, last screenshot); every claim about the picture is checked on the
pixels themselves. A small window and no MSAA keep llvmpipe fast.
"""

from __future__ import annotations

import io
import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from ci import require_tool
from PIL import Image

from paths import REPO
from xvfb import virtual_display

# The cow as first made, facing -Z (the bundled one is turned to face +Z): the sessions
# below look at it from azimuth 180.
SPOT = REPO / "tests" / "data" / "meshes" / "spot.obj"
SPOT_TEXTURE = REPO / "tests" / "data" / "meshes" / "spot_texture.png"
WINDOW_SIZE = (800, 600)
BACKGROUND = (0.2, 0.3, 0.55)
#: How long a wait for the window may take before it is called a hang.
HANG_SECONDS = 120.0


@pytest.fixture(scope="module")
def display() -> Iterator[str]:
    require_tool("xdotool", "xdotool")
    require_tool("import", "imagemagick")
    with virtual_display((1024, 768)) as name:
        yield name


class Viewer:
    """One running viewer process and the tools to drive and watch it."""

    def __init__(self, display: str, folder: Path, session: dict[str, Any] | None,
                 args: tuple[str, ...] = (), env: dict[str, str] | None = None) -> None:
        """``session`` None: no session, ``args`` name the mesh as a user types it."""
        self.display = display
        self.folder = folder
        self.state_path = folder / "state.json"
        self.config = folder / "config"
        #: A home of its own: F12 saves into ~/Pictures/celviewer by default.
        self.home = folder / "home"
        self.home.mkdir(exist_ok=True)
        self.screenshots = self.home / "Pictures" / "celviewer"
        session_args: tuple[str, ...] = ()
        if session is not None:
            session_path = folder / "session.json"
            session_path.write_text(json.dumps({"format": "celviewer-session", "version": 1,
                                                **session}))
            session_args = ("--session", str(session_path))
        no_tools = folder / "empty-path"  # no zenity & co: dialogs fall back to typed paths
        no_tools.mkdir()
        env = {**os.environ, "DISPLAY": display, "XDG_CONFIG_HOME": str(self.config),
               "HOME": str(self.home),
               "CELVIEWER_TEST_STATE": str(self.state_path), "PATH": str(no_tools),
               "CELVIEWER_WINDOW_SIZE": f"{WINDOW_SIZE[0]}x{WINDOW_SIZE[1]}",
               "PYTHONPATH": str(REPO), **(env or {})}
        self.log = open(folder / "viewer.log", "w")  # noqa: SIM115 - closed in close()
        self.process = subprocess.Popen(
            [sys.executable, "-m", "celviewer", *session_args, *args],
            cwd=folder, env=env, stdout=self.log, stderr=subprocess.STDOUT)
        self.origin = (0, 0)
        state = self.wait(lambda s: s["mesh"] is not None or s["last_error"] is not None,
                          timeout=90)
        assert state["mesh"] is not None, state["last_error"]
        self.origin = self._window_origin()
        self.settle()

    # --- watching ------------------------------------------------------------------------

    def state(self) -> dict[str, Any]:
        for _ in range(50):
            try:
                return json.loads(self.state_path.read_text())
            except (FileNotFoundError, json.JSONDecodeError):
                time.sleep(0.05)
        raise AssertionError("the viewer never wrote its test state")

    def wait(self, condition: Callable[[dict[str, Any]], bool],
             timeout: float = HANG_SECONDS) -> dict:
        """The first state that meets ``condition``. The timeout only catches a hang: on a
        busy machine a window's frame can take seconds."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                raise AssertionError(f"the viewer exited: {self.log_text()}")
            if self.state_path.exists():
                state = self.state()
                if condition(state):
                    return state
            time.sleep(0.05)
        raise AssertionError(f"timed out; last state: {self.state()}\n{self.stacks()}")

    def stacks(self) -> str:
        """The window's threads' stacks (its probe prints them on SIGUSR1) and the rest of
        its log: where a window that stopped drawing stands."""
        if self.process.poll() is None and self.state_path.exists():
            self.process.send_signal(signal.SIGUSR1)
            deadline = time.monotonic() + 10
            while "most recent call first" not in self.log_text() and \
                    time.monotonic() < deadline:
                time.sleep(0.05)
        return f"the viewer's log:\n{self.log_text()[-6000:]}"

    def settle(self, frames: int = 3, quiet: float = 0.4) -> dict[str, Any]:
        """Wait until a few frames have been drawn since now, or until the window has drawn
        nothing for ``quiet`` seconds: it draws only when something changed, so a window
        that already showed the last change is settled."""
        start = self.state()["frame"]
        last = [start, time.monotonic()]

        def settled(state: dict[str, Any]) -> bool:
            if state["frame"] != last[0]:
                last[:] = [state["frame"], time.monotonic()]
            return state["frame"] >= start + frames or time.monotonic() - last[1] > quiet

        return self.wait(settled)

    def grab(self) -> np.ndarray:
        """The window's pixels as an (H, W, 3) uint8 array."""
        x, y = self.origin
        width, height = WINDOW_SIZE
        png = subprocess.run(["import", "-display", self.display, "-window", "root", "-crop",
                              f"{width}x{height}+{x}+{y}", "png:-"],
                             check=True, capture_output=True, timeout=30).stdout
        return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))

    def viewport(self, image: np.ndarray) -> np.ndarray:
        x, y, width, height = (int(v) for v in self.state()["viewport"])
        return image[y:y + height, x:x + width]

    def log_text(self) -> str:
        self.log.flush()
        return (self.folder / "viewer.log").read_text()

    # --- driving -------------------------------------------------------------------------

    def xdotool(self, *args: object) -> None:
        subprocess.run(["xdotool", *map(str, args)], check=True, timeout=30,
                       env={**os.environ, "DISPLAY": self.display})

    def _window_origin(self) -> tuple[int, int]:
        result = subprocess.run(["xdotool", "search", "--sync", "--name", "^celviewer",
                                 "getwindowgeometry", "--shell"], capture_output=True,
                                text=True, check=True, timeout=30,
                                env={**os.environ, "DISPLAY": self.display})
        values = dict(line.split("=", 1) for line in result.stdout.split() if "=" in line)
        return int(values["X"]), int(values["Y"])

    def move(self, x: float, y: float) -> None:
        self.xdotool("mousemove", round(self.origin[0] + x), round(self.origin[1] + y))

    def move_drawn(self, x: float, y: float) -> dict[str, Any]:
        """Move the pointer and wait for a frame drawn since, however long a busy machine
        takes to draw it: the pacing of a drag's steps, without a fixed sleep."""
        before = self.state()["frame"]
        self.move(x, y)
        return self.wait(lambda s: s["frame"] > before, timeout=60)

    def show_gizmos(self, shown: bool) -> dict[str, Any]:
        """Show or hide the light gizmos (key G) and wait until a frame drew them so: a
        settle after the key alone can end before a busy window has read it, and a grab
        then still shows the gizmos."""
        if self.state()["show_gizmos"] != shown:
            self.xdotool("key", "g")
            self.wait(lambda s: s["show_gizmos"] == shown)
        return self.settle(2)

    def key(self, *keys: str) -> None:
        """Keys go to the window under the pointer: keep it over the viewport."""
        for key in keys:
            self.xdotool("key", key)
            self.settle(2)

    def drag(self, start: tuple[float, float], end: tuple[float, float], steps: int = 8,
             button: int = 1) -> None:
        self.move(*start)
        self.settle(2)
        self.xdotool("mousedown", button)
        self.settle(2)
        for step in range(1, steps + 1):
            t = step / steps
            self.move(start[0] + (end[0] - start[0]) * t, start[1] + (end[1] - start[1]) * t)
            time.sleep(0.03)
        self.settle(2)
        self.xdotool("mouseup", button)
        self.settle(3)

    def type_into_open_field(self, text: str) -> None:
        """Type ``text`` at the end of the focused open field, one character at a time, each
        sent only once the field shows the one before: keys sent faster than the viewer
        draws frames could be lost, and a lost key must fail here, not be typed again."""
        typed = self.state()["open_field"]
        for char in text:
            self.xdotool("type", char)
            typed += char
            self.wait(lambda s, expected=typed: s["open_field"] == expected)

    def close(self) -> int:
        """Quit with Ctrl+Q, as a user would; returns the exit code."""
        if self.process.poll() is None:
            self.move(20, 300)
            self.xdotool("key", "ctrl+q")
            try:
                self.process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self.log.close()
        return self.process.returncode


@pytest.fixture
def start_viewer(display: str, tmp_path: Path) -> Iterator[Callable[..., Viewer]]:
    viewers: list[Viewer] = []

    def start(**session: Any) -> Viewer:
        base = {"mesh": {"path": str(SPOT), "texture": str(SPOT_TEXTURE)},
                "view": {"msaa": 0, "background": [*BACKGROUND, 1.0]},
                "camera": {"azimuth": 180.0},
                "shading": {"mode": "cel", "base_color": [1.0, 1.0, 1.0, 1.0]}}
        viewer = Viewer(display, tmp_path, {**base, **session})
        viewers.append(viewer)
        return viewer

    yield start
    for viewer in viewers:
        viewer.close()


# --- pixel helpers ----------------------------------------------------------------------------


def grey_mask(image: np.ndarray, low: int, high: int) -> np.ndarray:
    """Pixels that are a neutral grey between ``low`` and ``high``: the mesh in cel mode
    with a white base colour (gizmos are yellow, the background blue)."""
    pixels = image.astype(int)
    spread = pixels.max(axis=2) - pixels.min(axis=2)
    return (spread <= 6) & (pixels[..., 0] >= low) & (pixels[..., 0] <= high)


def near(image: np.ndarray, colour: tuple[float, float, float], tolerance: int = 12) -> np.ndarray:
    target = np.array([round(c * 255) for c in colour])
    return np.abs(image.astype(int) - target).max(axis=2) <= tolerance


def mesh_mask(image: np.ndarray) -> np.ndarray:
    return ~near(image, BACKGROUND, 6)


# --- the tests --------------------------------------------------------------------------------

TWO_BANDS = [[0.1, 0.1, 0.1]] * 2 + [[1.0, 1.0, 1.0]] * 14


def test_dragging_a_point_light_moves_the_lit_region(start_viewer):
    viewer = start_viewer(lights=[{"kind": "point", "vector": [0.3, 0.15, -0.9], "radius": 0.7}],
                          ramp={"texels": TWO_BANDS})
    state = viewer.state()
    (_, part, x, y), = state["light_handles"]
    assert part == "move"
    viewer.move(60, 300)
    viewer.key("g")  # hide the gizmos so that only the lit mesh is white
    before = grey_mask(viewer.viewport(viewer.grab()), 230, 255)
    viewer.key("g")

    centre_x = state["viewport"][0] + state["viewport"][2] / 2
    distance = 180 if x < centre_x else -180  # across the middle of the cow
    viewer.drag((x, y), (x + distance, y), steps=10)
    state = viewer.wait(lambda s: s["selected_light"] == 0 and s["dragging"] is None)
    moved = state["settings"]["lights"][0]["vector"]
    assert moved[0] != pytest.approx(0.3, abs=0.05)
    (_, _, new_x, new_y), *_ = state["light_handles"]
    assert new_x == pytest.approx(x + distance, abs=2) and new_y == pytest.approx(y, abs=2)

    viewer.move(60, 300)
    viewer.key("g")
    after = grey_mask(viewer.viewport(viewer.grab()), 230, 255)
    assert before.sum() > 500 and after.sum() > 500
    shift = np.argwhere(after)[:, 1].mean() - np.argwhere(before)[:, 1].mean()
    assert shift * np.sign(distance) > 30, \
        f"the lit region moved {shift:.0f} px; the light moved {distance} px"


def test_dragging_ramp_bars_repaints_the_band(start_viewer):
    # The light comes from the camera, so the side facing us is lit head-on (N.L near 1).
    viewer = start_viewer(lights=[{"kind": "directional", "vector": [0.0, 0.0, -1.0]}])
    state = viewer.state()
    assert state["settings"]["ramp"]["texels"][15] == [1.0, 1.0, 1.0]
    viewer.move(60, 300)
    viewer.key("g")
    before = viewer.viewport(viewer.grab())
    brightest = grey_mask(before, 250, 255)
    assert brightest.sum() > 2000

    x0, y0, x1, y1 = state["ramp_bars"]
    column = (x1 - x0) / 16
    y = y0 + (1.0 - 0.35) * (y1 - y0)  # a height of 0.35
    # One stroke from texel 10 to texel 15 paints all six.
    viewer.drag((x0 + 10.5 * column, y), (x0 + 15.5 * column, y), steps=6)
    state = viewer.wait(lambda s: s["settings"]["ramp"]["texels"][15][0] < 0.9)
    texels = state["settings"]["ramp"]["texels"]
    painted = [texels[i][0] for i in range(10, 16)]
    assert painted == [pytest.approx(0.35, abs=0.02)] * 6
    assert texels[9] == [0.5, 0.5, 0.5]

    viewer.move(60, 300)
    viewer.settle(3)
    after = viewer.viewport(viewer.grab())
    value = np.median(after[brightest][:, 0])
    assert value == pytest.approx(painted[5] * 255, abs=3)

    viewer.key("ctrl+z")  # the stroke is one undo step
    state = viewer.wait(lambda s: s["settings"]["ramp"]["texels"][15] == [1.0, 1.0, 1.0])
    assert state["settings"]["ramp"]["texels"][10] == [1.0, 1.0, 1.0]


def test_textured_mode_and_outline_keys_change_the_picture(start_viewer):
    viewer = start_viewer(lights=[{"kind": "directional", "vector": [0.3, 0.4, -0.8]}],
                          outline={"enabled": True, "width": 3.0, "method": "silhouette",
                                   "color": [0.0, 0.0, 0.0, 1.0]})
    viewer.move(60, 300)
    viewer.key("g")
    cel = viewer.viewport(viewer.grab())
    mesh = mesh_mask(cel)
    assert grey_mask(cel, 0, 255)[mesh].mean() > 0.95  # cel with a white base: all grey

    viewer.key("t")
    viewer.wait(lambda s: s["settings"]["shading"]["mode"] == "textured")
    textured = viewer.viewport(viewer.grab())
    colourful = ~grey_mask(textured, 0, 255) & mesh
    assert colourful.sum() > 0.2 * mesh.sum(), "the texture's colours should show"

    outline_before = near(textured, (0, 0, 0), 8).sum()
    viewer.key("bracketright", "bracketright", "bracketright", "bracketright")
    state = viewer.wait(lambda s: s["settings"]["outline"]["width"] == 7.0)
    thick = viewer.viewport(viewer.grab())
    outline_after = near(thick, (0, 0, 0), 8).sum()
    assert outline_after > 1.7 * outline_before, (outline_before, outline_after)

    viewer.key("o")
    state = viewer.wait(lambda s: s["settings"]["outline"]["enabled"] is False)
    assert near(viewer.viewport(viewer.grab()), (0, 0, 0), 8).sum() < 0.2 * outline_before

    # Closing keeps the state: the last session holds what was on screen.
    assert viewer.close() == 0
    last = json.loads((viewer.config / "celviewer" / "last-session.json").read_text())
    assert last["shading"]["mode"] == "textured"
    assert last["outline"] == {**last["outline"], "enabled": False, "width": 7.0}
    assert state["settings"]["camera"] == last["camera"]


def test_f12_saves_numbered_pngs_into_the_screenshot_folder(start_viewer):
    viewer = start_viewer(lights=[{"kind": "directional", "vector": [0.3, 0.4, -0.8]}])
    viewer.move(60, 300)
    viewer.key("F12")
    state = viewer.wait(lambda s: s["last_screenshot"] is not None)
    first = Path(state["last_screenshot"])
    assert first.parent == viewer.screenshots and first.name == "spot-0001.png"
    assert any("Saved screenshot" in m and str(first) in m for m in state["messages"])
    image = np.asarray(Image.open(first).convert("RGB"))
    width, height = (int(v) for v in state["viewport"][2:])
    assert image.shape[:2] == (height, width)
    assert mesh_mask(image).mean() > 0.1  # the cow, not an empty frame

    viewer.key("F12")
    state = viewer.wait(lambda s: s["last_screenshot"] != str(first))
    assert Path(state["last_screenshot"]).name == "spot-0002.png"
    assert np.array_equal(np.asarray(Image.open(first).convert("RGB")), image)


def test_f12_with_render_passes_saves_one_numbered_png_per_pass(start_viewer):
    viewer = start_viewer(lights=[{"kind": "directional", "vector": [0.3, 0.4, -0.8]}],
                          export={"passes": ["color", "lines", "depth"]})
    viewer.move(60, 300)
    viewer.key("F12")
    state = viewer.wait(lambda s: s["last_screenshot"] is not None)
    names = sorted(path.name for path in viewer.screenshots.iterdir())
    assert names == ["spot-0001-color.png", "spot-0001-depth.png", "spot-0001-lines.png"]
    assert any("Saved 3 render passes" in m for m in state["messages"])
    width, height = (int(v) for v in state["viewport"][2:])
    depth = Image.open(viewer.screenshots / "spot-0001-depth.png")
    assert depth.size == (width, height) and "celviewer:depth" in depth.info
    assert np.asarray(depth).dtype.itemsize == 2 or depth.mode.startswith("I")
    lines = np.asarray(Image.open(viewer.screenshots / "spot-0001-lines.png"))
    assert lines.shape[2] == 4 and 0 < (lines[..., 3] > 0).mean() < 0.2  # outline alone
    viewer.key("F12")
    viewer.wait(lambda s: s["last_screenshot"].endswith("spot-0002-color.png"))


def test_a_broken_file_shows_its_error_and_keeps_the_mesh(start_viewer):
    viewer = start_viewer(lights=[{"kind": "directional", "vector": [0.3, 0.4, -0.8]}])
    broken = viewer.folder / "broken.obj"
    broken.write_text("v 1 2\nf 1 2 3 4 5\nthis is not an obj\n")
    viewer.move(60, 300)
    viewer.key("g")
    before = viewer.viewport(viewer.grab())
    assert not viewer.state()["native_dialogs"]

    viewer.key("ctrl+o")  # without a native dialog: focus the typed path field
    viewer.wait(lambda s: s["typing"])
    viewer.type_into_open_field(broken.name)  # the viewer runs in its folder
    viewer.key("Return")
    state = viewer.wait(lambda s: s["last_error"] is not None and not s["loading"])
    assert state["last_error"].startswith("broken.obj")
    assert state["mesh"] == "spot.obj"
    assert state["settings"]["mesh"]["path"] == str(SPOT)

    viewer.move(60, 300)
    viewer.settle(3)
    after = viewer.viewport(viewer.grab())
    banner = near(after, (0.62, 0.1, 0.1), 14)
    assert banner.sum() > 3000, "the error banner should be on screen"
    # Below the banner the old mesh is still drawn, unchanged.
    rows = slice(after.shape[0] // 3, after.shape[0])
    assert np.abs(after[rows].astype(int) - before[rows].astype(int)).mean() < 2.0


def test_the_window_and_celviewer_render_draw_the_same_picture(start_viewer):
    """What `celviewer --session FILE` puts on the X screen (grabbed with ImageMagick) is
    what `celviewer render --session FILE` writes, at the viewport's size; and so is the
    window's F12 screenshot."""
    viewer = start_viewer(lights=[{"kind": "point", "vector": [0.4, 0.6, -0.9], "radius": 1.6}],
                          outline={"width": 4.0})
    viewer.move(60, 300)
    viewer.key("g")  # gizmos are not part of the picture
    viewer.wait(lambda s: not s["messages"])  # nor the "Opened ..." toast
    state = viewer.settle(3)
    on_screen = viewer.viewport(viewer.grab())
    height, width = on_screen.shape[:2]
    assert [width, height] == state["viewport"][2:]
    exported = viewer.folder / "exported.png"
    result = subprocess.run([sys.executable, "-m", "celviewer", "render", "--session",
                             str(viewer.folder / "session.json"), "--size", f"{width}x{height}",
                             "-o", str(exported)], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    render_picture = np.asarray(Image.open(exported).convert("RGB"))
    assert mesh_mask(render_picture).mean() > 0.1
    outline = near(render_picture, (0, 0, 0), 8)
    assert outline.sum() > 1000  # the outline is part of what is compared
    for name, picture in (("the screen", on_screen), ("the F12 screenshot", None)):
        if picture is None:
            viewer.key("F12")
            shot = viewer.wait(lambda s: s["last_screenshot"] is not None)["last_screenshot"]
            picture = np.asarray(Image.open(shot).convert("RGB"))
        difference = np.abs(picture.astype(int) - render_picture.astype(int)).max(axis=2)
        different = difference > 8
        assert different.mean() < 0.002, f"{name}: {different.mean():.2%} of pixels differ"
        assert near(picture, (0, 0, 0), 8)[outline].mean() > 0.99, f"{name}: outline missing"
