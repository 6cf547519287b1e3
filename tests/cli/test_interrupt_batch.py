"""Ctrl-C or SIGTERM in the middle of a several-mesh render (``--jobs`` or a local Dask cluster)
or of one mesh's frame sequence: the real ``celviewer render`` is started, signalled once its
first output is on disk (so every worker is busy), and must stop within a couple of seconds
with exit code 130 (SIGINT) or 143 (SIGTERM) and one line, write no file after the signal,
leave no temporary file and no worker process behind (the folder is looked at again once
nothing of the render is left). A render killed outright takes its workers with it."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from celviewer.bench.batches import grid_obj
from celviewer.core.files import TEMP_SUFFIX

from paths import REPO

#: How long an interrupted render may take to exit; a render of every remaining mesh
#: takes several times that.
EXIT_SECONDS = 2.0
#: How long the processes of an ended render may take to go: the multiprocessing resource
#: tracker ends on its own once the render has gone. Only a failure waits this long.
GONE_SECONDS = 20.0
#: What a signal's exit code and line are.
OUTCOMES = {signal.SIGINT: (130, "celviewer: interrupted."),
            signal.SIGTERM: (143, "celviewer: terminated.")}
#: A file may only appear this long after the signal was sent: the time the signal takes to
#: reach the process and be handled on a busy machine. A worker left running goes on writing
#: for seconds, past the exit, which the look a few seconds later catches.
SIGNAL_SLACK = 0.3


@pytest.fixture(scope="module")
def meshes(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[Path]]:
    """"light": eight small meshes (a turntable of each takes about a second); "heavy": one
    small mesh, whose picture is written first, then five of half a million triangles, each
    seconds of reading and drawing in one go, so both workers are deep in one when the signal
    comes; "one": a small mesh alone."""
    folder = tmp_path_factory.mktemp("batch-meshes")
    light, heavy = grid_obj(60, 5.0), grid_obj(500, 5.0)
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
    sets["one"] = sets["light"][:1]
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


def _group_processes(group: int) -> list[tuple[int, int, bytes]]:
    """(pid, parent pid, command line) of the live processes in process group ``group``."""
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
        if int(fields[2]) == group and fields[0] != "Z":
            found.append((int(entry.name), int(fields[1]), command))
    return found


def _workers_in_group(group: int, ignore: tuple[int, ...] = ()) -> list[int]:
    """The worker processes still in process group ``group``: multiprocessing's spawned
    children, or the children a local Dask cluster's workers are forked by (multiprocessing's
    fork server) and that server, but for ``ignore``; its resource tracker, which ends on its
    own once the render has gone, is not one."""
    return [pid for pid, _, command in _group_processes(group) if pid not in ignore
            and (b"spawn_main" in command or b"forkserver" in command)]


def _fork_servers(render: int) -> tuple[int, ...]:
    """The fork server the render started, if any: not a worker, it draws and writes
    nothing, and it ends on its own once the render has gone (as the resource tracker)."""
    return tuple(pid for pid, parent, command in _group_processes(render)
                 if parent == render and b"forkserver" in command)


PICTURES = ["-o", "{stem}.png", "--size", "800x600"]
FRAMES = ["-o", "{stem}-{frame}.png", "--turntable", "40", "--size", "600x600"]

# (meshes, what is rendered, where it runs, signal the whole process group as a terminal's
# Ctrl-C or a job scheduler does, which signal)
CASES = {
    "pictures, 2 workers": ("heavy", PICTURES, ["--jobs", "2"], False, signal.SIGINT),
    "pictures, 2 workers, SIGTERM": ("heavy", PICTURES, ["--jobs", "2"], False, signal.SIGTERM),
    "turntable frames, 2 workers, terminal": ("light", FRAMES, ["--jobs", "2"], True,
                                              signal.SIGINT),
    "turntable frames, 2 workers, SIGTERM to the group": ("light", FRAMES, ["--jobs", "2"],
                                                          True, signal.SIGTERM),
    "turntable animation, 1 worker": (
        "light", ["-o", "{stem}.gif", "--turntable", "40", "--size", "600x600"], ["--jobs", "1"],
        False, signal.SIGINT),
    "one mesh's numbered frames, SIGTERM": (
        "one", ["-o", "{stem}-{frame}.png", "--turntable", "400", "--size", "600x600"], [],
        False, signal.SIGTERM),
    "local Dask cluster, terminal": ("heavy", PICTURES, ["--dask", "local:2"], True,
                                     signal.SIGINT),
    "local Dask cluster, SIGTERM": ("heavy", PICTURES, ["--dask", "local:2"], False,
                                    signal.SIGTERM),
}


def _start(paths: list[Path], flags: list[str], engine: list[str], out: Path,
           err_path: Path) -> subprocess.Popen[str]:
    flags = [str(out / flag) if "{stem}" in flag else flag for flag in flags]
    # stderr to a file, not a pipe: a worker that outlives the render would hold a pipe open
    # and a read of it would wait for that worker
    with err_path.open("w") as err_file:
        return subprocess.Popen(
            [sys.executable, "-m", "celviewer", "render", *map(str, paths), *flags, *engine],
            stdout=subprocess.DEVNULL, stderr=err_file, text=True, cwd=REPO,
            start_new_session=True)


def _wait_for_first_output(process: subprocess.Popen[str], out: Path, err_path: Path) -> None:
    deadline = time.monotonic() + 60
    while not any(not name.endswith(TEMP_SUFFIX) for name in os.listdir(out)):
        if process.poll() is not None or time.monotonic() > deadline:
            pytest.fail(f"no output appeared while the render ran: {err_path.read_text()}")
        time.sleep(0.01)


def _group_gone(group: int) -> bool:
    try:
        os.killpg(group, 0)
    except ProcessLookupError:
        return True
    return False


@pytest.mark.parametrize("case", list(CASES))
def test_a_signal_mid_batch_stops_every_worker(tmp_path: Path, meshes: dict[str, list[Path]],
                                               case: str) -> None:
    which, flags, engine, whole_group, number = CASES[case]
    paths = meshes[which]
    out = tmp_path / "out"
    out.mkdir()
    err_path = tmp_path / "stderr.txt"
    process = _start(paths, flags, engine, out, err_path)
    frames = int(flags[flags.index("--turntable") + 1]) if "{frame}" in flags[1] else 1
    try:
        _interrupt_and_check(process, out, err_path, whole_group, number, len(paths) * frames)
    finally:  # a worker still running (the failure this test is for) goes with the test
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
        process.wait()


def _interrupt_and_check(process: subprocess.Popen[str], out: Path, err_path: Path,
                         whole_group: bool, number: int, outputs: int) -> None:
    _wait_for_first_output(process, out, err_path)
    before = _listing(out)
    servers = _fork_servers(process.pid)
    sent_wall, sent = time.time(), time.monotonic()
    if whole_group:
        os.killpg(process.pid, number)
    else:
        process.send_signal(number)
    process.wait(timeout=30)
    took = time.monotonic() - sent
    at_exit = _listing(out)
    workers_left = _workers_in_group(process.pid, ignore=servers)
    err = err_path.read_text()
    code, line = OUTCOMES[number]
    assert process.returncode == code, err
    assert took < EXIT_SECONDS, f"the signal took {took:.2f} s to stop the render"
    said = [text for text in err.strip().splitlines() if "Dask dashboard" not in text]
    assert "Traceback" not in err and said == [line], err
    assert not workers_left, f"worker processes outlived the render: {workers_left}"
    late = sorted(name for name, when in at_exit.items()
                  if name not in before and when > sent_wall + SIGNAL_SLACK)
    assert not late, f"written after the signal: {late}"
    # once nothing of the render runs, nothing can write any more
    deadline = time.monotonic() + GONE_SECONDS
    while not _group_gone(process.pid):
        assert time.monotonic() < deadline, "processes of the render are still running"
        time.sleep(0.02)
    afterwards = _listing(out)
    assert sorted(set(afterwards) - set(at_exit)) == [], "written after the render exited"
    temporaries = [name for name in afterwards if name.endswith(TEMP_SUFFIX)]
    assert not temporaries, temporaries
    assert len(afterwards) < outputs, \
        "the whole batch finished: the signal came too late to test anything"


#: How soon the workers of a render killed outright must be gone; each is seconds into
#: drawing a heavy mesh, which it would otherwise finish (and write) first.
ORPHAN_SECONDS = 1.5


@pytest.mark.parametrize("engine", [["--jobs", "2"], ["--dask", "local:2"]],
                         ids=["2 workers", "local Dask cluster"])
def test_workers_end_with_a_render_killed_outright(tmp_path: Path,
                                                   meshes: dict[str, list[Path]],
                                                   engine: list[str]) -> None:
    out = tmp_path / "out"
    out.mkdir()
    err_path = tmp_path / "stderr.txt"
    process = _start(meshes["heavy"], PICTURES, engine, out, err_path)
    try:
        _wait_for_first_output(process, out, err_path)
        assert _workers_in_group(process.pid), "no worker processes to watch"
        process.kill()  # SIGKILL: the render cannot stop anything itself
        process.wait(timeout=30)
        killed = time.monotonic()
        while _workers_in_group(process.pid):
            assert time.monotonic() - killed < ORPHAN_SECONDS, \
                f"workers outlived the killed render: {_workers_in_group(process.pid)}"
            time.sleep(0.01)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
        process.wait()
