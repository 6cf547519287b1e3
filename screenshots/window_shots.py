"""Take the README's window screenshots with the viewer's own F12, under Xvfb.

Run from the repository root: ``.venv/bin/python screenshots/window_shots.py``.
Needs Xvfb and xdotool (Debian packages xvfb, xdotool).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SIZE = (1280, 800)

SHOTS = {
    # The default scene as a new user first sees it.
    "window-default-scene": {},
    # A positional light with its radius gizmo and an RGB ramp.
    "window-point-light": {
        # (the default scene's cow faces +Z: the lights sit on the side the camera sees)
        "lights": [{"kind": "point", "vector": [-0.6, 0.35, 0.65], "radius": 0.6},
                   {"kind": "directional", "vector": [0.6, 0.5, 0.3]}],
        "ramp": {"texels": [[0.25, 0.3, 0.5]] * 5 + [[0.7, 0.65, 0.75]] * 6
                 + [[1.0, 0.95, 0.85]] * 5, "source": "custom"},
    },
}


def main() -> None:
    default = json.loads((REPO / "assets" / "default-scene.json").read_text())
    for key in ("path", "texture"):
        default["mesh"][key] = str(REPO / "assets" / default["mesh"][key])
    with tempfile.TemporaryDirectory() as folder:
        work = Path(folder)
        xvfb = subprocess.Popen(["Xvfb", ":87", "-screen", "0", f"{SIZE[0]}x{SIZE[1]}x24"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(1.0)
        try:
            for name, changes in SHOTS.items():
                take(work, name, {**default, **changes,
                                  "export": {"include_gui": True, "folder": str(work / name),
                                             "size": list(SIZE)}})
        finally:
            xvfb.terminate()


def take(work: Path, name: str, session: dict) -> None:
    session_path = work / f"{name}.json"
    session_path.write_text(json.dumps(session))
    state_path = work / f"{name}-state.json"
    env = {**os.environ, "DISPLAY": ":87", "XDG_CONFIG_HOME": str(work / "config"),
           "CELVIEWER_TEST_STATE": str(state_path),
           "CELVIEWER_WINDOW_SIZE": f"{SIZE[0]}x{SIZE[1]}"}
    viewer = subprocess.Popen([sys.executable, "-m", "celviewer", "--session", str(session_path)],
                              env=env)
    try:
        state = wait(state_path, lambda s: s.get("mesh") is not None)
        time.sleep(2.0)
        subprocess.run(["xdotool", "mousemove", "300", "400", "key", "F12"], env=env, check=True)
        state = wait(state_path, lambda s: s.get("last_screenshot") is not None)
        target = REPO / "screenshots" / f"{name}.png"
        shutil.copyfile(state["last_screenshot"], target)
        print(f"wrote {target}")
    finally:
        subprocess.run(["xdotool", "key", "ctrl+q"], env=env, check=False)
        try:
            viewer.wait(timeout=20)
        except subprocess.TimeoutExpired:
            viewer.kill()


def wait(path: Path, condition, timeout: float = 90.0) -> dict:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            state = json.loads(path.read_text())
            if condition(state):
                return state
        except (FileNotFoundError, json.JSONDecodeError):
            pass
        time.sleep(0.1)
    raise SystemExit(f"timed out waiting for the viewer ({path})")


if __name__ == "__main__":
    main()
