"""Saves survive the process being killed mid-write.

A child process starts a save whose write is slowed down (it writes half, says so, then
waits); the test SIGKILLs it right then. The old file must be intact, the half-written
temporary file must not look like the file, and the next save must clean it up.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from celviewer.app.output.screenshots import save_screenshot
from celviewer.core.files import TEMP_SUFFIX, atomic_write_bytes, remove_stale_temporaries
from celviewer.core.image import save_png
from celviewer.core.shading.ramp import PRESETS, load_ramp, save_ramp
from celviewer.options import Settings
from celviewer.session import load_session, save_session

from paths import REPO

#: The child: os.fdopen hands out files whose write() stops half-way (the temporary file is
#: then on disk, half written) until the parent kills it.
CHILD = textwrap.dedent("""
    import os, signal, sys
    real_fdopen = os.fdopen

    class Slow:
        def __init__(self, handle):
            self.handle = handle
        def write(self, data):
            self.handle.write(data[: len(data) // 2])
            self.handle.flush()
            print("half written", flush=True)
            signal.pause()  # held half-written until the test kills the process
            return self.handle.write(data[len(data) // 2:])
        def __getattr__(self, name):
            return getattr(self.handle, name)
        def __enter__(self):
            return self
        def __exit__(self, *exc):
            return self.handle.__exit__(*exc)

    os.fdopen = lambda fd, mode="r", *a, **k: Slow(real_fdopen(fd, mode, *a, **k))
    import numpy as np
    from pathlib import Path
    target = Path(sys.argv[2])
    kind = sys.argv[1]
    if kind == "session":
        from celviewer.options import Settings
        from celviewer.session import save_session
        settings = Settings()
        settings.outline.width = 9.0
        settings.mesh.path = "x" * 5_000_000  # a large payload
        save_session(settings, target)
    elif kind == "ramp":
        from celviewer.core.shading.ramp import PRESETS, save_ramp
        save_ramp(PRESETS["nehe"], target)
    elif kind == "png":
        from celviewer.core.image import save_png
        rgba = np.random.default_rng(1).integers(0, 255, (1500, 1500, 4), dtype=np.uint8)
        save_png(target, rgba, overwrite=True)
    elif kind == "screenshot":
        from celviewer.app.output.screenshots import save_screenshot
        rgba = np.zeros((64, 64, 4), dtype=np.uint8)
        save_screenshot(rgba, str(target.parent), "shot", keep_alpha=False)
    print("finished", flush=True)
""")


def _save_killed_midway(kind: str, target: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    child = subprocess.Popen([sys.executable, "-c", CHILD, kind, str(target)],
                             stdout=subprocess.PIPE, text=True, env=env)
    try:
        assert child.stdout is not None
        line = child.stdout.readline()
        assert line.strip() == "half written", line
        partial = _temporaries(target.parent)
        assert len(partial) == 1 and partial[0].stat().st_size > 0
        child.send_signal(signal.SIGKILL)
        assert child.wait(timeout=30) == -signal.SIGKILL
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()


def _temporaries(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if p.name.endswith(TEMP_SUFFIX))


def _check_leftover(folder: Path, target: Path) -> Path:
    """One temporary file, hidden and never with the target's own suffix."""
    leftovers = _temporaries(folder)
    assert len(leftovers) == 1
    leftover = leftovers[0]
    assert leftover.name.startswith(f".{target.name}.")
    assert leftover.suffix != target.suffix and leftover.name != target.name
    return leftover


def test_session_save_killed_midway(tmp_path: Path) -> None:
    path = tmp_path / "look.json"
    original = Settings()
    original.outline.width = 2.0
    save_session(original, path)
    before = path.read_bytes()
    _save_killed_midway("session", path)
    assert path.read_bytes() == before
    assert load_session(path).outline.width == 2.0
    leftover = _check_leftover(tmp_path, path)
    assert sorted(p.name for p in tmp_path.glob("*.json")) == ["look.json"]

    changed = Settings()
    changed.outline.width = 5.0
    save_session(changed, path)  # the next save cleans up after the killed one
    assert not leftover.exists() and _temporaries(tmp_path) == []
    assert load_session(path).outline.width == 5.0


def test_ramp_save_killed_midway(tmp_path: Path) -> None:
    path = tmp_path / "ramp.json"
    save_ramp(PRESETS["article"], path)
    before = path.read_bytes()
    _save_killed_midway("ramp", path)
    assert path.read_bytes() == before and load_ramp(path) == PRESETS["article"]
    _check_leftover(tmp_path, path)
    save_ramp(PRESETS["anime"], path)
    assert _temporaries(tmp_path) == [] and load_ramp(path) == PRESETS["anime"]


def test_png_export_killed_midway(tmp_path: Path) -> None:
    path = tmp_path / "export.png"
    small = np.full((8, 8, 4), 200, dtype=np.uint8)
    save_png(path, small, overwrite=True)
    before = path.read_bytes()
    _save_killed_midway("png", path)
    assert path.read_bytes() == before
    with Image.open(path) as image:
        assert image.size == (8, 8)
    _check_leftover(tmp_path, path)
    save_png(path, small, overwrite=True)
    assert _temporaries(tmp_path) == []


def test_screenshot_killed_midway_leaves_no_numbered_file(tmp_path: Path) -> None:
    folder = tmp_path / "shots"
    folder.mkdir()
    _save_killed_midway("screenshot", folder / "shot-0001.png")
    assert list(folder.glob("*.png")) == []  # nothing that looks like a screenshot
    saved = save_screenshot(np.zeros((4, 4, 4), np.uint8), str(folder), "shot",
                            keep_alpha=False)
    assert saved.name == "shot-0001.png" and _temporaries(folder) == []


def test_a_running_save_is_never_cleaned_up(tmp_path: Path) -> None:
    """Only temporaries of processes that are gone are removed: ours and a live one stay."""
    live = subprocess.Popen([sys.executable, "-c", "import signal; signal.pause()"])
    try:
        ours = tmp_path / f".a.json.abc.{os.getpid()}{TEMP_SUFFIX}"
        theirs = tmp_path / f".b.json.def.{live.pid}{TEMP_SUFFIX}"
        unrelated = tmp_path / ".c.json.tmp"
        for path in (ours, theirs, unrelated):
            path.write_bytes(b"partial")
        atomic_write_bytes(tmp_path / "a.json", b"{}")
        assert ours.exists() and theirs.exists() and unrelated.exists()
    finally:
        live.kill()
        live.wait()
    assert remove_stale_temporaries(tmp_path) == [theirs]


def test_no_overwrite_save_refuses_a_file_that_appeared_meanwhile(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    target = tmp_path / "shot-0001.png"
    real_link = os.link

    def someone_else_first(source: str, destination: str) -> None:
        Path(destination).write_bytes(b"theirs")
        real_link(source, destination)

    monkeypatch.setattr(os, "link", someone_else_first)
    from celviewer.core.image import ExistsError

    with pytest.raises(ExistsError):
        save_png(target, np.zeros((2, 2, 4), np.uint8))
    assert target.read_bytes() == b"theirs" and _temporaries(tmp_path) == []
