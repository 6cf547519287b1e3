"""``celviewer render --dask``: batches on a real Dask ``LocalCluster`` of two worker processes,
started once for the module (a start costs seconds), reached by its address as a cluster user
reaches theirs. Faults are planted in the workers through ``export.testhooks`` (a mesh that
hangs, or that kills its worker), and a worker is killed from the test.

Every wait is for a condition, with a deadline; nothing sleeps a fixed time.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from distributed import Client
from distributed.diagnostics.plugin import SchedulerPlugin

from celviewer.bench.batches import grid_obj
from celviewer.cli import main
from celviewer.core.files import TEMP_SUFFIX
from celviewer.core.image import ExistsError
from celviewer.export import dask_batch, testhooks
from celviewer.export.dask_batch import version_problem
from celviewer.export.dask_local import start_local_cluster
from celviewer.export.dask_tasks import TaskOptions, _shared_sink, render_task
from celviewer.export.jobs import Job
from celviewer.export.plan import output_kind
from celviewer.export.sheet import Variant
from celviewer.options import Settings

from paths import REPO

SMALL = ["--size", "64x48", "--msaa", "0"]
MESHES = 6
#: Long enough for anything this module waits for on a busy machine (a worker restarting, a
#: batch of small meshes); only a failure takes this long.
DEADLINE = 120.0


def wait_for(condition: Any, what: str, deadline: float = DEADLINE) -> Any:
    end = time.monotonic() + deadline
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > end:
            pytest.fail(f"timed out waiting for {what}")
        time.sleep(0.02)


@pytest.fixture(scope="module")
def meshes(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    folder = tmp_path_factory.mktemp("dask-meshes")
    paths = []
    for k in range(MESHES):
        path = folder / f"m{k}.obj"
        path.write_text(grid_obj(24, 2.0 + k))
        paths.append(path)
    return paths


class KeysSeen(SchedulerPlugin):
    """The keys of the tasks the scheduler ran (its scheduler runs in this process)."""

    def __init__(self) -> None:
        self.keys: list[str] = []

    def transition(self, key: Any, start: str, finish: str, *args: Any, **kwargs: Any) -> None:
        if finish == "processing":
            self.keys.append(str(key))


class Cluster:
    """The module's cluster, the test's client to it, and the fault file its workers read."""

    def __init__(self, local: Any, faults: Path) -> None:
        self.local = local
        self.client = Client(local, set_as_default=False)
        self.faults = faults
        self.warm: set[str] = set()
        self.seen = KeysSeen()
        local.scheduler.add_plugin(self.seen)

    @property
    def address(self) -> str:
        return str(self.local.scheduler_address)

    def pids(self) -> dict[str, int]:
        """The workers' process ids (a worker going away meanwhile is left out)."""
        answers = self.client.run(os.getpid, on_error="return")
        return {address: pid for address, pid in answers.items() if isinstance(pid, int)}

    def plant(self, faults: dict[str, str]) -> None:
        for stale in self.faults.parent.glob("*.*"):
            if stale != self.faults:
                stale.unlink()
        self.faults.write_text(json.dumps(faults))

    def starts(self, stem: str) -> list[int]:
        """The process ids that started the faulted mesh ``stem``, one per attempt."""
        path = self.faults.with_name(f"{stem}.started")
        return [int(line) for line in path.read_text().split()] if path.exists() else []

    def ready(self, meshes: list[Path]) -> dict[str, int]:
        """Two workers, each warm (celviewer imported, its GL context made and its shaders
        compiled), so that a timeout measures a hang and not a cold start; their pids."""
        self.plant({})
        wait_for(lambda: len(self.client.scheduler_info()["workers"]) == 2, "two workers")
        job = Job(str(meshes[0]), [Variant("", _settings(meshes[0]))],
                  str(self.faults.with_name("warm-up.png")), output_kind("x.png", None))
        options = TaskOptions(True, None, dask_batch.__version__, job_key="warm-up")
        for address in set(self.client.scheduler_info()["workers"]) - self.warm:
            future = self.client.submit(render_task, job, None, options, workers=[address],
                                        allow_other_workers=False, pure=False)
            assert future.result(timeout=DEADLINE).result.error is None
            self.warm.add(address)
        return self.pids()


def _settings(mesh: Path) -> Settings:
    settings = Settings()
    settings.mesh.path = str(mesh)
    settings.export.size = (64, 48)
    return settings


@pytest.fixture(scope="module")
def cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Cluster]:
    faults = tmp_path_factory.mktemp("faults") / "faults.json"
    faults.write_text("{}")
    local = start_local_cluster(2, env={testhooks.ENVIRONMENT: str(faults)})
    running = Cluster(local, faults)
    try:
        yield running
    finally:
        running.client.close()
        local.close()


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(["render", *argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def manifest(path: Path) -> dict[str, dict[str, Any]]:
    """The manifest's lines by mesh stem; each mesh must appear once."""
    lines = [json.loads(line) for line in path.read_text().splitlines()]
    stems = [Path(line["input"]).stem for line in lines]
    assert len(stems) == len(set(stems)), f"a mesh has several lines: {stems}"
    return dict(zip(stems, lines, strict=True))


@pytest.fixture(scope="module")
def reference(meshes: list[Path], tmp_path_factory: pytest.TempPathFactory) -> Path:
    """What ``--jobs 1`` writes: every mesh's picture, and m0's turntable as a GIF and as
    numbered frames."""
    folder = tmp_path_factory.mktemp("reference")
    assert main(["render", *map(str, meshes), "-o", str(folder / "{stem}.png"), "--jobs", "1",
                 *SMALL]) == 0
    for template in ("spin.gif", "spin-{frame}.png"):
        assert main(["render", str(meshes[0]), "--turntable", "6", "-o",
                     str(folder / template), *SMALL]) == 0
    return folder


def same_bytes(folder: Path, reference: Path, names: list[str]) -> None:
    for name in names:
        assert (folder / name).read_bytes() == (reference / name).read_bytes(), name


@pytest.mark.parametrize("mode", ["shared filesystem", "returned bytes"])
def test_outputs_are_the_bytes_of_jobs_1(capsys, tmp_path, meshes, cluster, reference, mode):
    pids = cluster.ready(meshes)
    flags = ["--dask-return-bytes"] if mode == "returned bytes" else []
    code, out, err = run(capsys, *map(str, meshes), "-o", str(tmp_path / "out/{stem}.png"),
                         "--dask", cluster.address, *flags, *SMALL,
                         "--manifest", str(tmp_path / "run.jsonl"))
    assert code == 0, err
    names = [f"m{k}.png" for k in range(MESHES)]
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == names
    same_bytes(tmp_path / "out", reference, names)
    assert out.count("wrote") == MESHES
    # the dashboard's address, once, and nothing else
    assert err.count("dashboard") == 1 and len(err.strip().splitlines()) == 1, err
    lines = manifest(tmp_path / "run.jsonl")
    assert sorted(lines) == [f"m{k}" for k in range(MESHES)]
    assert {line["status"] for line in lines.values()} == {"ok"}
    assert {line["worker"] for line in lines.values()} <= set(pids)
    assert all(line["seconds"] > 0 and line["error"] is None for line in lines.values())


@pytest.mark.parametrize("template", ["spin.gif", "spin-{frame}.png"])
def test_one_meshs_turntable_is_a_task_per_frame(capsys, tmp_path, meshes, cluster,
                                                  reference, template):
    cluster.ready(meshes)
    cluster.seen.keys.clear()
    code, out, err = run(capsys, str(meshes[0]), "--turntable", "6", "-o",
                         str(tmp_path / template), "--dask", cluster.address, *SMALL)
    assert code == 0, err
    what = "(6 frames, 64x48, 1058 triangles)"
    assert out.strip() == (f"wrote {tmp_path / 'spin.gif'} {what}" if template == "spin.gif"
                           else f"wrote {tmp_path / 'spin-0000.png'} .. spin-0005.png {what}")
    names = sorted(p.name for p in reference.iterdir() if p.name.startswith("spin")
                   and p.suffix == Path(template).suffix)
    assert sorted(p.name for p in tmp_path.iterdir()) == names
    same_bytes(tmp_path, reference, names)
    keys = cluster.seen.keys
    assert len(keys) == 6 and all("-frame" in key for key in keys), keys


def test_a_vrms_turntable_keeps_its_mtoon_look_on_every_frame(capsys, tmp_path, meshes,
                                                             cluster):
    """Each frame task opens its own copy of the job in the file's MToon look, also where the
    worker keeps the renderer of an earlier frame: the frames are those of --jobs 1."""
    cluster.ready(meshes)
    vrm = REPO / "tests" / "data" / "vrm" / "vrmmetalkit_mtoon_conformance" \
        / "mtoon_shadingShift_1.vrm"
    local, remote = tmp_path / "local", tmp_path / "remote"
    local.mkdir()
    remote.mkdir()
    assert main(["render", str(vrm), "--turntable", "6", "-o", str(local / "spin-{frame}.png"),
                 *SMALL]) == 0
    code, _, err = run(capsys, str(vrm), "--turntable", "6", "-o",
                       str(remote / "spin-{frame}.png"), "--dask", cluster.address, *SMALL)
    assert code == 0, err
    same_bytes(remote, local, [f"spin-{k:04d}.png" for k in range(6)])


def test_a_broken_mesh_in_the_middle_is_named_and_the_others_written(capsys, tmp_path, meshes,
                                                                   cluster, reference):
    cluster.ready(meshes)
    broken = tmp_path / "broken.obj"
    broken.write_text("v 0 0 0\nthis is not a mesh\n")
    named = [meshes[0], meshes[1], broken, meshes[2], meshes[3]]
    code, _, err = run(capsys, *map(str, named), "-o", str(tmp_path / "out/{stem}.png"),
                         "--dask", cluster.address, *SMALL,
                         "--manifest", str(tmp_path / "run.jsonl"))
    assert code == 2
    written = [f"m{k}.png" for k in range(4)]
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == written
    same_bytes(tmp_path / "out", reference, written)
    problems = [line for line in err.strip().splitlines() if "dashboard" not in line]
    assert len(problems) == 1 and "broken.obj" in problems[0], err
    lines = manifest(tmp_path / "run.jsonl")
    assert lines["broken"]["status"] == "failed" and "broken.obj" in lines["broken"]["error"]
    assert lines["broken"]["outputs"] == []
    assert [lines[f"m{k}"]["status"] for k in range(4)] == ["ok"] * 4


def _kill_when_hung(marker: Path, killed: list[int]) -> None:
    """The test's hand: once the planted mesh hangs, end the worker process drawing it."""
    end = time.monotonic() + DEADLINE
    while time.monotonic() < end:
        if marker.exists() and marker.read_text().strip():
            pid = int(marker.read_text())
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)
            return
        time.sleep(0.02)


def test_a_worker_killed_mid_batch_has_its_task_retried(capsys, tmp_path, meshes, cluster,
                                                        reference):
    pids = cluster.ready(meshes)
    cluster.plant({"m2": "hang-once"})
    killed: list[int] = []
    killer = threading.Thread(target=_kill_when_hung,
                              args=(cluster.faults.with_name("m2.hung"), killed))
    killer.start()
    # the timeout only keeps a broken test from hanging
    code, _, err = run(capsys, *map(str, meshes), "-o", str(tmp_path / "out/{stem}.png"),
                       "--dask", cluster.address, "--task-timeout", str(DEADLINE), *SMALL,
                         "--manifest", str(tmp_path / "run.jsonl"))
    killer.join()
    assert killed and killed[0] in pids.values(), "no worker was killed"
    assert code == 0, err
    names = [f"m{k}.png" for k in range(MESHES)]
    same_bytes(tmp_path / "out", reference, names)
    assert len(cluster.starts("m2")) == 2  # the killed attempt, then the retry
    assert manifest(tmp_path / "run.jsonl")["m2"]["status"] == "ok"


def test_a_mesh_that_kills_its_worker_each_time_is_reported_after_one_retry(
        capsys, tmp_path, meshes, cluster, reference):
    cluster.ready(meshes)
    cluster.plant({"m1": "crash"})
    code, _, err = run(capsys, *map(str, meshes[:4]), "-o", str(tmp_path / "out/{stem}.png"),
                         "--dask", cluster.address, *SMALL,
                         "--manifest", str(tmp_path / "run.jsonl"))
    assert code == 2
    assert len(cluster.starts("m1")) == 2  # tried, and tried once more
    problems = [line for line in err.strip().splitlines() if "dashboard" not in line]
    assert len(problems) == 1 and "m1.obj" in problems[0] and "each time" in problems[0], err
    same_bytes(tmp_path / "out", reference, ["m0.png", "m2.png", "m3.png"])
    assert not (tmp_path / "out/m1.png").exists()
    assert manifest(tmp_path / "run.jsonl")["m1"]["status"] == "failed"


def test_a_hanging_mesh_is_cut_at_the_timeout(capsys, tmp_path, meshes, cluster, reference):
    pids = cluster.ready(meshes)
    cluster.plant({"m1": "hang"})
    started = time.monotonic()
    code, _, err = run(capsys, *map(str, meshes[:4]), "-o", str(tmp_path / "out/{stem}.png"),
                         "--dask", cluster.address, "--task-timeout", "3", *SMALL,
                         "--manifest", str(tmp_path / "run.jsonl"))
    took = time.monotonic() - started
    assert code == 2
    assert took >= 3.0
    problems = [line for line in err.strip().splitlines() if "dashboard" not in line]
    assert len(problems) == 1 and "m1.obj" in problems[0], err
    assert "--task-timeout 3 s" in problems[0]
    same_bytes(tmp_path / "out", reference, ["m0.png", "m2.png", "m3.png"])
    line = manifest(tmp_path / "run.jsonl")["m1"]
    assert line["status"] == "timeout" and line["worker"] in pids
    (hung,) = cluster.starts("m1")  # abandoned, not tried again
    assert hung in pids.values()
    # the stuck process went, and its nanny started another in its place
    wait_for(lambda: hung not in cluster.pids().values() and len(cluster.pids()) == 2,
             "the stuck worker to be replaced")


def test_skip_existing_resumes_an_interrupted_run(capsys, tmp_path, meshes, cluster, reference):
    pids = cluster.ready(meshes)
    cluster.plant({"m3": "hang-once"})
    out = tmp_path / "out"
    record = tmp_path / "run.jsonl"
    argv = [*map(str, meshes), "-o", str(out / "{stem}.png"), "--dask", cluster.address,
            *SMALL, "--manifest", str(record)]
    err_path = tmp_path / "stderr.txt"
    with err_path.open("w") as err_file:
        first = subprocess.Popen([sys.executable, "-m", "celviewer", "render", *argv],
                                 stdout=subprocess.DEVNULL, stderr=err_file, cwd=REPO)
    try:
        others = [out / f"m{k}.png" for k in range(MESHES) if k != 3]

        def others_done() -> bool:  # written, and their lines in the manifest
            lines = record.read_text().splitlines() if record.exists() else []
            return first.poll() is not None or len(lines) == MESHES - 1

        wait_for(others_done, "the other meshes of the first run")
        assert first.poll() is None, err_path.read_text()
        first.send_signal(signal.SIGINT)
        assert first.wait(timeout=DEADLINE) == 130
    finally:
        if first.poll() is None:
            first.kill()
            first.wait()
    assert err_path.read_text().strip().splitlines()[-1] == "celviewer: interrupted."
    # the hung worker is ended, as an operator would (its task was cancelled)
    (hung,) = cluster.starts("m3")
    assert hung in pids.values()
    os.kill(hung, signal.SIGKILL)
    before = {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in out.iterdir()}
    assert sorted(before) == sorted(p.name for p in others)
    assert not list(out.glob(f"*{TEMP_SUFFIX}")) and not list(out.glob(".*"))

    code, stdout, err = run(capsys, *argv, "--skip-existing")
    assert code == 0, err
    assert stdout.count("wrote") == 1 and "m3.png" in stdout
    assert "kept the outputs of 5 meshes" in stdout
    for name, stat in before.items():  # kept as they were, not written again
        assert ((out / name).stat().st_ino, (out / name).stat().st_mtime_ns) == stat
    same_bytes(out, reference, [f"m{k}.png" for k in range(MESHES)])
    lines = [json.loads(line) for line in record.read_text().splitlines()]
    first_run, resumed = lines[:5], lines[5:]  # the interrupted run had no line for m3
    assert {Path(line["input"]).stem for line in first_run} == {"m0", "m1", "m2", "m4", "m5"}
    assert {Path(line["input"]).stem: line["status"] for line in resumed} == \
        {"m0": "skipped", "m1": "skipped", "m2": "skipped", "m4": "skipped", "m5": "skipped",
         "m3": "ok"}


# --- several meshes per task ------------------------------------------------------------------


def test_the_default_task_size_keeps_every_worker_thread_busy():
    assert dask_batch.meshes_per_task(6, 2) == 1  # a small batch: a task per mesh
    assert dask_batch.meshes_per_task(200, 2) == 13  # 16 tasks, 8 per thread
    assert dask_batch.meshes_per_task(100_000, 64) == dask_batch.MOST_MESHES_PER_TASK
    assert dask_batch.meshes_per_task(50, 0) == 7  # no workers yet: sized as for one thread


def test_tasks_of_several_meshes_give_the_bytes_of_jobs_1_and_a_result_per_mesh(
        capsys, tmp_path, meshes, cluster, reference):
    """Six meshes and a broken one in tasks of three: every picture is --jobs 1's, the broken
    mesh is named alone, and the manifest has a line per mesh from the worker that drew it."""
    pids = cluster.ready(meshes)
    cluster.seen.keys.clear()
    broken = tmp_path / "broken.obj"
    broken.write_text("v 0 0 0\nthis is not a mesh\n")
    named = [*meshes[:2], broken, *meshes[2:]]
    code, out, err = run(capsys, *map(str, named), "-o", str(tmp_path / "out/{stem}.png"),
                         "--dask", cluster.address, "--dask-meshes-per-task", "3", *SMALL,
                         "--manifest", str(tmp_path / "run.jsonl"))
    assert code == 2
    names = [f"m{k}.png" for k in range(MESHES)]
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == names
    same_bytes(tmp_path / "out", reference, names)
    assert out.count("wrote") == MESHES
    problems = [line for line in err.strip().splitlines() if "dashboard" not in line]
    assert len(problems) == 1 and "broken.obj" in problems[0], err
    assert len(cluster.seen.keys) == 3, cluster.seen.keys  # 7 meshes in tasks of 3
    lines = manifest(tmp_path / "run.jsonl")
    assert lines["broken"]["status"] == "failed" and lines["broken"]["outputs"] == []
    assert [lines[f"m{k}"]["status"] for k in range(MESHES)] == ["ok"] * MESHES
    assert {line["worker"] for line in lines.values()} <= set(pids)
    assert all(line["seconds"] > 0 for line in lines.values())


def test_a_hanging_mesh_in_a_task_of_several_is_cut_and_the_rest_drawn(
        capsys, tmp_path, meshes, cluster, reference):
    """--task-timeout is a mesh's: the meshes its task drew before it are kept, those after
    it drawn by a new task, and the hanging mesh is not tried again."""
    pids = cluster.ready(meshes)
    cluster.plant({"m1": "hang"})
    cluster.seen.keys.clear()
    code, _, err = run(capsys, *map(str, meshes[:4]), "-o", str(tmp_path / "out/{stem}.png"),
                       "--dask", cluster.address, "--dask-meshes-per-task", "4",
                       "--task-timeout", "3", *SMALL, "--manifest", str(tmp_path / "run.jsonl"))
    assert code == 2
    problems = [line for line in err.strip().splitlines() if "dashboard" not in line]
    assert len(problems) == 1 and "m1.obj" in problems[0], err
    assert "--task-timeout 3 s" in problems[0]
    same_bytes(tmp_path / "out", reference, ["m0.png", "m2.png", "m3.png"])
    lines = manifest(tmp_path / "run.jsonl")
    assert lines["m1"]["status"] == "timeout" and lines["m1"]["worker"] in pids
    assert [lines[stem]["status"] for stem in ("m0", "m2", "m3")] == ["ok"] * 3
    assert len(cluster.seen.keys) == 2, cluster.seen.keys  # the task, then m2 and m3's
    (hung,) = cluster.starts("m1")
    wait_for(lambda: hung not in cluster.pids().values() and len(cluster.pids()) == 2,
             "the stuck worker to be replaced")


def test_a_mesh_that_kills_its_worker_in_a_task_of_several_is_the_only_one_left_out(
        capsys, tmp_path, meshes, cluster, reference):
    """The task is tried twice (Dask's allowed-failures), then each of its meshes alone: the
    one that ends its worker is named after its own retry, the others are written."""
    cluster.ready(meshes)
    cluster.plant({"m1": "crash"})
    code, _, err = run(capsys, *map(str, meshes[:3]), "-o", str(tmp_path / "out/{stem}.png"),
                       "--dask", cluster.address, "--dask-meshes-per-task", "3", *SMALL,
                       "--manifest", str(tmp_path / "run.jsonl"))
    assert code == 2
    assert len(cluster.starts("m1")) == 4  # twice in its task, then twice alone
    problems = [line for line in err.strip().splitlines() if "dashboard" not in line]
    assert len(problems) == 1 and "m1.obj" in problems[0] and "each time" in problems[0], err
    same_bytes(tmp_path / "out", reference, ["m0.png", "m2.png"])
    assert not (tmp_path / "out/m1.png").exists()
    lines = manifest(tmp_path / "run.jsonl")
    assert lines["m1"]["status"] == "failed"
    assert lines["m0"]["status"] == lines["m2"]["status"] == "ok"


def test_a_result_lost_with_its_worker_before_it_is_read_is_drawn_again(
        capsys, tmp_path, meshes, cluster, reference, monkeypatch):
    """A task that ended on a worker which then went away (another mesh crashed that
    process) before its result was read: the scheduler draws it again and the batch waits
    for it, instead of calling it dropped. The worker is ended here between the task's
    end and the batch reading it."""
    import distributed

    cluster.ready(meshes)
    ended_once: list[Any] = []

    class WorkerEndsAfterTheFirst(distributed.as_completed):  # type: ignore[misc]
        def __next__(self) -> Any:
            future = super().__next__()
            if not ended_once and future.status == "finished":
                ended_once.append(future)
                holders = cluster.client.who_has([future])[future.key]
                pids = cluster.pids()
                for address in holders:
                    os.kill(pids[address], signal.SIGKILL)
                wait_for(lambda: future.status == "lost", "the result to be lost")
            return future

    monkeypatch.setattr(distributed, "as_completed", WorkerEndsAfterTheFirst)
    code, out, err = run(capsys, str(meshes[0]), "-o", str(tmp_path / "out/{stem}.png"),
                         "--dask", cluster.address, *SMALL)
    assert ended_once, "no task result was lost"
    assert code == 0, err
    assert out.count("wrote") == 1, (out, err)
    same_bytes(tmp_path / "out", reference, ["m0.png"])


def test_the_version_of_the_workers_is_checked(capsys, tmp_path, meshes, cluster, monkeypatch):
    cluster.ready(meshes)
    monkeypatch.setattr(dask_batch, "__version__", "0.0.1")
    code, _, err = run(capsys, str(meshes[0]), "-o", str(tmp_path / "x.png"),
                       "--dask", cluster.address, *SMALL)
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert f"celviewer {dask_batch.__version__}" not in err  # the patched one is in the text
    assert "0.0.1" in err and "run celviewer 0.1.0" in err and "same version" in err
    assert list(tmp_path.iterdir()) == []


def test_a_local_clusters_dashboard_is_made_on_its_first_visit(cluster):
    """The scheduler of a local cluster starts without the Bokeh dashboard (its import is
    most of the start): the first visit of its address makes it, the pages asked for at
    once too, and the visits after find it."""
    def visit(path: str) -> bytes:
        with urllib.request.urlopen(cluster.client.dashboard_link.replace("/status", path),
                                    timeout=DEADLINE) as page:
            assert page.status == 200
            return bytes(page.read())

    pages: dict[str, bytes] = {}
    at_once = [threading.Thread(target=lambda path=path: pages.update({path: visit(path)}))
               for path in ("/status", "/workers", "/")]
    for thread in at_once:
        thread.start()
    for thread in at_once:
        thread.join(DEADLINE)
    assert sorted(pages) == ["/", "/status", "/workers"]
    for path in ("/status", "/workers"):
        assert b"bokeh" in pages[path].lower() and b"bokeh" in visit(path).lower()


def test_a_local_batch_says_its_dashboard_once(capsys, tmp_path, meshes):
    code, out, err = run(capsys, str(meshes[0]), str(meshes[1]), "-o",
                         str(tmp_path / "{stem}.png"), "--dask", "local:1", *SMALL)
    assert code == 0, err
    assert out.count("wrote") == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(
        "celviewer: the Dask dashboard is at http://127.0.0.1:"), err


def test_version_problems_in_words():
    assert version_problem({"tcp://a:1": "1.0", "tcp://b:2": "1.0"}, "1.0") is None
    missing = version_problem({"tcp://a:1": ModuleNotFoundError("celviewer")}, "1.0")
    assert missing == ("the Dask worker tcp://a:1 cannot import celviewer; install celviewer "
                       "1.0 on the cluster.")
    other = version_problem({"tcp://a:1": "0.9", "tcp://b:2": "1.0"}, "1.0")
    assert other is not None and other.startswith("the Dask worker tcp://a:1 runs celviewer 0.9")


def test_a_task_checks_its_workers_version(meshes):
    job = Job(str(meshes[0]), [Variant("", _settings(meshes[0]))], "x.png",
              output_kind("x.png", None))
    output = render_task(job, None, TaskOptions(True, None, "0.0.1", job_key="k"))
    assert output.result.error is not None and "0.0.1" in output.result.error
    assert output.files == {}


def test_dask_without_the_extra_says_how_to_get_it(capsys, tmp_path, meshes, monkeypatch):
    monkeypatch.setattr(dask_batch, "find_spec",
                        lambda name: None if name == "distributed" else object())
    code, out, err = run(capsys, str(meshes[0]), str(meshes[1]), "-o",
                         str(tmp_path / "{stem}.png"), "--dask", "local:2", *SMALL)
    assert code == 2 and out == ""
    assert err.strip() == ("celviewer: --dask needs the dask and distributed packages; install "
                           "the dask extra: pip install 'celviewer[dask]'.")
    assert list(tmp_path.iterdir()) == []


def test_an_unreachable_scheduler_is_one_sentence(capsys, tmp_path, meshes, monkeypatch):
    monkeypatch.setattr(dask_batch, "CONNECT_SECONDS", 1)
    code, _, err = run(capsys, str(meshes[0]), "-o", str(tmp_path / "x.png"),
                       "--dask", "tcp://127.0.0.1:9", *SMALL)
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert err.startswith("celviewer: cannot reach the Dask scheduler at tcp://127.0.0.1:9 (")
    assert list(tmp_path.iterdir()) == []


def test_a_task_run_again_finds_its_own_file(tmp_path, meshes):
    """The scheduler runs a finished task again when its worker died before the client
    collected the result: the same bytes already there are a success; other bytes are an
    existing file, refused."""
    job = Job(str(meshes[0]), [Variant("", _settings(meshes[0]))], str(tmp_path / "x.png"),
              output_kind("x.png", None))
    sink = _shared_sink(job)
    sink(tmp_path / "x.png", b"picture")
    sink(tmp_path / "x.png", b"picture")
    with pytest.raises(ExistsError):
        sink(tmp_path / "x.png", b"another picture")
    assert (tmp_path / "x.png").read_bytes() == b"picture"


def _signal_handlers() -> tuple[Any, Any]:
    return signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)


def test_local_workers_leave_signals_to_the_command(meshes, cluster):
    """A local cluster's workers are in the command's process group: a terminal's Ctrl-C
    reaches them too, and would print a traceback from each before the command stops them."""
    cluster.ready(meshes)
    answers = cluster.client.run(_signal_handlers)
    assert len(answers) == 2
    assert set(answers.values()) == {(signal.SIG_IGN, signal.SIG_IGN)}
