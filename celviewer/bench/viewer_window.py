"""A viewer process under a private Xvfb display, watched through its test probe (the
benchmark's real-window rows: ``interaction``, ``window-loads``)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any


@contextmanager
def virtual_display() -> Iterator[str]:
    read_end, write_end = os.pipe()
    process = subprocess.Popen(["Xvfb", "-displayfd", str(write_end), "-screen", "0",
                                "1400x900x24", "-nolisten", "tcp", "-noreset"],
                               pass_fds=(write_end,), stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
    os.close(write_end)
    try:
        with os.fdopen(read_end) as pipe:
            yield f":{pipe.readline().strip()}"
    finally:
        process.terminate()
        process.wait(timeout=10)


class ViewerWindow:
    """A viewer process with the test probe, on ``display``."""

    def __init__(self, display: str, folder: Path, mesh: Path, budget: int,
                 settings: dict[str, Any] | None = None) -> None:
        """``settings``: more of the session than the mesh (a session's sections)."""
        self.display, self.state_path = display, folder / "state.json"
        session = folder / "session.json"
        session.write_text(json.dumps({"format": "celviewer-session", "version": 1,
                                       "mesh": {"path": str(mesh)}, **(settings or {})}))
        self.env = {**os.environ, "DISPLAY": display, "XDG_CONFIG_HOME": str(folder / "cfg"),
                    "CELVIEWER_TEST_STATE": str(self.state_path),
                    "CELVIEWER_WINDOW_SIZE": "1280x800",
                    "CELVIEWER_TRIANGLE_BUDGET": str(budget)}
        self.state_path.unlink(missing_ok=True)  # a state left by an earlier window
        self.started = time.perf_counter()
        self.process = subprocess.Popen([sys.executable, "-m", "celviewer", "--session",
                                         str(session)], cwd=folder, env=self.env,
                                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def state(self) -> dict[str, Any]:
        try:
            return json.loads(self.state_path.read_text())
        except (OSError, json.JSONDecodeError):
            return {}

    def wait(self, condition: Callable[[dict[str, Any]], bool], timeout: float) -> float:
        deadline = time.perf_counter() + timeout
        while time.perf_counter() < deadline:
            if self.process.poll() is not None:
                raise RuntimeError("the viewer exited")
            if condition(self.state()):
                return time.perf_counter()
            time.sleep(0.02)
        raise RuntimeError(f"the viewer did not get there in {timeout:.0f} s")

    def xdotool(self, *args: object) -> None:
        subprocess.run(["xdotool", *map(str, args)], check=True, env=self.env, timeout=30)

    def cpu_seconds(self) -> float:
        fields = Path(f"/proc/{self.process.pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    def close(self) -> None:
        self.process.terminate()
        try:
            self.process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.process.kill()
