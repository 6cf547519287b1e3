"""Ctrl-C in the middle of a several-mesh render: the real ``celviewer render`` is started,
interrupted once its first output is on disk (so every worker is busy), and must stop within
a couple of seconds with exit code 130, write no file after the interrupt (workers included:
the folder is looked at again a few seconds after the exit), leave no temporary file and no
worker process behind."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from celviewer.core.files import TEMP_SUFFIX

from paths import REPO

#: How long an interrupted render may take to exit; a render of every remaining mesh
#: takes several times that.
EXIT_SECONDS = 2.0
#: How long the folder is watched after the exit for files a stray worker still writes.
AFTERWARDS_SECONDS = 3.0
#: A file may only appear this long after the signal was sent: the time the signal takes to
#: reach the process and be handled on a busy machine. A worker left running goes on writing
#: for seconds, past the exit, which the look a few seconds later catches.
SIGNAL_SLACK = 0.3


def _grid_obj(n: int) -> str:
    grid = np.stack(np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n)), -1).reshape(-1, 2)
    heights = np.sin(grid[:, 0] * 5) * np.cos(grid[:, 1] * 4) * 0.3
    lines = [f"v {x:.4f} {y:.4f} {z:.4f}" for (x, y), z in zip(grid, heights, strict=True)]
    index = np.arange(n * n).reshape(n, n) + 1
    a, b, c, d = index[:-1, :-1], index[:-1, 1:], index[1:, :-1], index[1:, 1:]
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                            np.stack([b, d, c], -1).reshape(-1, 3)])
    lines += [f"f {i} {j} {k}" for i, j, k in faces]
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def meshes(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[Path]]:
    """"light": eight small meshes (a turntable of each takes about a second); "heavy": one
    small mesh, whose picture is written first, then five of half a million triangles, each
    seconds of reading and drawing in one go, so both workers are deep in one when the signal
    comes."""
    folder = tmp_path_factory.mktemp("batch-meshes")
    light, heavy = _grid_obj(60), _grid_obj(500)
    sets: dict[str, list[Path]] = {"light": [], "heavy": []}
    for k in range(8):
        path = folder / f"light{k}.obj"
        path.write_text(light)
        sets["light"].append(path)
    sets["heavy"].append(sets["light"][0])
    for k in range(5):
        path = folder / f"heavy{k}.obj"
        path.write_text(heavy)
        sets["heavy"].append(path)
    return sets


def _listing(folder: Path) -> dict[str, float]:
    """Every name in ``folder`` with the time it got there (the inode's change time: a file
    linked or renamed into place gets the time of that)."""
    found = {}
    for entry in os.scandir(folder):
        try:
            found[entry.name] = entry.stat().st_ctime
        except FileNotFoundError:  # a temporary file removed while listing
            continue
    return found


def _workers_in_group(group: int) -> list[int]:
    """The worker processes (multiprocessing's spawned children) still in process group
    ``group``; its resource tracker, which ends on its own once the render has gone, is not
    one."""
    found = []
    for entry in os.scandir("/proc"):
        if not entry.name.isdigit():
            continue
        try:
            stat = Path(entry.path, "stat").read_text()
            command = Path(entry.path, "cmdline").read_bytes()
        except OSError:  # ended meanwhile
            continue
        fields = stat[stat.rindex(")") + 2:].split()
        if int(fields[2]) == group and fields[0] != "Z" and b"spawn_main" in command:
            found.append(int(entry.name))
    return found


# (meshes, what is rendered, --jobs, signal the whole process group as a terminal's Ctrl-C does)
CASES = {
    "pictures, 2 workers": ("heavy", ["-o", "{stem}.png", "--size", "800x600"], 2, False),
    "turntable frames, 2 workers, terminal": (
        "light", ["-o", "{stem}-{frame}.png", "--turntable", "40", "--size", "600x600"], 2, True),
    "turntable animation, 1 worker": (
        "light", ["-o", "{stem}.gif", "--turntable", "40", "--size", "600x600"], 1, False),
}


@pytest.mark.parametrize("case", list(CASES))
def test_ctrl_c_mid_batch_stops_every_worker(tmp_path: Path, meshes: dict[str, list[Path]],
                                             case: str) -> None:
    which, flags, jobs, whole_group = CASES[case]
    paths = meshes[which]
    out = tmp_path / "out"
    out.mkdir()
    flags = [str(out / flag) if "{stem}" in flag else flag for flag in flags]
    # stderr to a file, not a pipe: a worker that outlives the render would hold a pipe open
    # and a read of it would wait for that worker
    err_path = tmp_path / "stderr.txt"
    with err_path.open("w") as err_file:
        process = subprocess.Popen(
            [sys.executable, "-m", "celviewer", "render", *map(str, paths), *flags,
             "--jobs", str(jobs)],
            stdout=subprocess.DEVNULL, stderr=err_file, text=True, cwd=REPO,
            start_new_session=True)
    try:
        _interrupt_and_check(process, out, err_path, whole_group, len(paths),
                             "turntable frames" in case)
    finally:  # a worker still running (the failure this test is for) goes with the test
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
        process.wait()


def _interrupt_and_check(process: subprocess.Popen[str], out: Path, err_path: Path,
                         whole_group: bool, mesh_count: int, frames: bool) -> None:
    deadline = time.monotonic() + 60
    while not any(not name.endswith(TEMP_SUFFIX) for name in os.listdir(out)):
        if process.poll() is not None or time.monotonic() > deadline:
            pytest.fail(f"no output appeared while the render ran: {err_path.read_text()}")
        time.sleep(0.01)
    before = _listing(out)
    sent_wall, sent = time.time(), time.monotonic()
    if whole_group:
        os.killpg(process.pid, signal.SIGINT)
    else:
        process.send_signal(signal.SIGINT)
    process.wait(timeout=30)
    took = time.monotonic() - sent
    at_exit = _listing(out)
    workers_left = _workers_in_group(process.pid)
    err = err_path.read_text()
    assert process.returncode == 130, err
    assert took < EXIT_SECONDS, f"Ctrl-C took {took:.2f} s to stop the render"
    assert "Traceback" not in err and err.strip() == "celviewer: interrupted.", err
    assert not workers_left, f"worker processes outlived the render: {workers_left}"
    late = sorted(name for name, when in at_exit.items()
                  if name not in before and when > sent_wall + SIGNAL_SLACK)
    assert not late, f"written after the interrupt: {late}"
    time.sleep(AFTERWARDS_SECONDS)
    afterwards = _listing(out)
    assert sorted(set(afterwards) - set(at_exit)) == [], "written after the render exited"
    temporaries = [name for name in afterwards if name.endswith(TEMP_SUFFIX)]
    assert not temporaries, temporaries
    with pytest.raises(ProcessLookupError):  # nothing of the render is left, busy or idle
        os.killpg(process.pid, 0)
    assert len(afterwards) < mesh_count * (40 if frames else 1), \
        "the whole batch finished: the signal came too late to test anything"
