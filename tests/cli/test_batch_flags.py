"""The batch flags with ``--jobs``: ``--manifest`` (a JSON line per mesh), ``--skip-existing``
(an interrupted batch resumed: only the missing outputs are drawn), ``--shard K/N`` (a job
array's share, without overlap), and the combinations refused in one sentence."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import pytest

from celviewer.cli import main

SMALL = ["--size", "64x48", "--msaa", "0"]


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(["render", *argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def lines(path: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def stamps(folder: Path) -> dict[str, tuple[int, int]]:
    """Each file's inode and modification time: a file written again gets new ones."""
    return {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in folder.iterdir()}


@pytest.fixture
def copies(tmp_path: Path, meshes_dir: Path) -> list[Path]:
    """Seven small meshes of their own names, in the order a user names them."""
    folder = tmp_path / "models"
    folder.mkdir()
    found = []
    for k, name in enumerate(["a", "b", "c", "d", "e", "f", "g"]):
        source = meshes_dir / ("suzanne.obj" if k % 2 else "spot.obj")
        shutil.copy(source, folder / f"{name}.obj")
        found.append(folder / f"{name}.obj")
    return found


def test_the_manifest_lists_every_mesh_once_with_its_status(capsys, tmp_path, meshes_dir):
    broken = tmp_path / "broken.obj"
    broken.write_text("this is not a mesh\n")
    meshes = [meshes_dir / "suzanne.obj", broken, meshes_dir / "fandisk.obj",
              meshes_dir / "spot.obj"]
    record = tmp_path / "runs" / "run.jsonl"
    code, out, err = run(capsys, *map(str, meshes), "-o", str(tmp_path / "out/{stem}.png"),
                         "--jobs", "2", "--manifest", str(record), *SMALL)
    assert code == 2
    found = {Path(line["input"]).name: line for line in lines(record)}
    assert sorted(found) == sorted(p.name for p in meshes)
    assert len(lines(record)) == len(meshes)
    for name, line in found.items():
        assert set(line) == {"input", "outputs", "status", "seconds", "error", "worker",
                             "warnings"}
        if name == "broken.obj":
            assert line["status"] == "failed" and line["outputs"] == []
            assert f"celviewer: {line['error']}" == err.strip()  # the sentence the user saw
        else:
            stem = Path(name).stem
            assert line["status"] == "ok" and line["error"] is None
            assert line["outputs"] == [str(tmp_path / f"out/{stem}.png")]
            assert line["seconds"] > 0 and line["worker"]
    assert out.count("wrote") == 3


def test_an_existing_manifest_is_refused_unless_resumed_or_forced(capsys, tmp_path, meshes_dir):
    record = tmp_path / "run.jsonl"
    record.write_text('{"input": "earlier"}\n')
    mesh = str(meshes_dir / "suzanne.obj")
    code, _, err = run(capsys, mesh, "-o", str(tmp_path / "x.png"), "--manifest", str(record),
                       *SMALL)
    assert code == 2 and "run.jsonl: already exists" in err and "--skip-existing" in err
    assert not (tmp_path / "x.png").exists()
    assert run(capsys, mesh, "-o", str(tmp_path / "x.png"), "--manifest", str(record),
               "--skip-existing", *SMALL)[0] == 0
    assert [line["input"] for line in lines(record)] == ["earlier", mesh]  # added to
    assert run(capsys, mesh, "-o", str(tmp_path / "x.png"), "--manifest", str(record),
               "--force", *SMALL)[0] == 0
    assert [line["input"] for line in lines(record)] == [mesh]  # started afresh


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_skip_existing_renders_only_the_missing_outputs(capsys, tmp_path, copies, jobs):
    out = tmp_path / "out"
    meshes = list(map(str, copies[:4]))
    assert run(capsys, *meshes, "-o", str(out / "{stem}.png"), "--jobs", jobs, *SMALL)[0] == 0
    first = {p.name: p.read_bytes() for p in out.iterdir()}
    (out / "c.png").unlink()
    kept = stamps(out)
    record = tmp_path / "run.jsonl"
    code, stdout, err = run(capsys, *meshes, "-o", str(out / "{stem}.png"), "--jobs", jobs,
                            "--skip-existing", "--manifest", str(record), *SMALL)
    assert code == 0 and err == ""
    assert stdout.count("wrote") == 1 and "c.png" in stdout
    assert "kept the outputs of 3 meshes" in stdout
    now = stamps(out)
    assert {name: now[name] for name in kept} == kept  # untouched
    assert {p.name: p.read_bytes() for p in out.iterdir()} == first
    assert {Path(line["input"]).stem: line["status"] for line in lines(record)} == \
        {"a": "skipped", "b": "skipped", "c": "ok", "d": "skipped"}


def test_skip_existing_keeps_the_frames_a_sequence_has(capsys, tmp_path, copies):
    out = tmp_path / "frames"
    argv = [str(copies[1]), "--turntable", "6", "-o", str(out / "spin-{frame}.png"), *SMALL]
    assert run(capsys, *argv)[0] == 0
    first = {p.name: p.read_bytes() for p in out.iterdir()}
    for k in (2, 5):
        (out / f"spin-000{k}.png").unlink()
    kept = stamps(out)
    code, stdout, _ = run(capsys, *argv, "--skip-existing")
    assert code == 0 and "wrote" in stdout
    now = stamps(out)
    assert {name: now[name] for name in kept} == kept
    assert {p.name: p.read_bytes() for p in out.iterdir()} == first
    # nothing missing: nothing to draw
    code, stdout, _ = run(capsys, *argv, "--skip-existing")
    assert code == 0 and "wrote" not in stdout and stamps(out) == now


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_shards_split_a_batch_without_overlap(capsys, tmp_path, copies, jobs):
    out = tmp_path / "out"
    for k in range(3):
        code, _, err = run(capsys, *map(str, copies), "-o", str(out / "{stem}.png"),
                           "--jobs", jobs, "--shard", f"{k}/3",
                           "--manifest", str(tmp_path / "runs/part-{shard}.jsonl"), *SMALL)
        assert code == 0, err
    parts = sorted((tmp_path / "runs").iterdir())
    assert [p.name for p in parts] == ["part-0.jsonl", "part-1.jsonl", "part-2.jsonl"]
    inputs = [[Path(line["input"]).stem for line in lines(part)] for part in parts]
    # every third mesh from the k-th, in the order named
    assert [sorted(names) for names in inputs] == [["a", "d", "g"], ["b", "e"], ["c", "f"]]
    assert sorted(name for names in inputs for name in names) == [p.stem for p in copies]
    assert sorted(p.name for p in out.iterdir()) == [f"{p.stem}.png" for p in copies]


@pytest.mark.parametrize(("flags", "message"), [
    (["--jobs", "2", "--dask", "local:2"], "--jobs and --dask both say where"),
    (["--task-timeout", "5"], "--task-timeout needs --dask"),
    (["--dask-return-bytes"], "--dask-return-bytes needs --dask"),
    (["--force", "--skip-existing"], "--force and --skip-existing disagree"),
    (["--shard", "3/3"], "--shard K/N needs 0 <= K < N, got '3/3'"),
    (["--shard", "two"], "--shard takes K/N"),
    (["--dask", "local:0"], "--dask local:N needs at least 1 worker"),
    (["--dask", "local:many"], "needs a whole number of workers"),
    (["--dask", "local:1", "--task-timeout", "0"], "--task-timeout must be more than 0"),
    (["--dask-meshes-per-task", "4"], "--dask-meshes-per-task needs --dask"),
    (["--dask", "local:1", "--dask-meshes-per-task", "0"],
     "--dask-meshes-per-task takes a whole number from 1, or auto; got '0'"),
    (["--manifest", "{tmp}/run-{shard}.jsonl"], "{shard} in --manifest needs --shard"),
    (["--shard", "0/2", "--manifest", "{tmp}/run.jsonl"], "needs {shard} in its name"),
])
def test_refused_combinations_write_nothing(capsys, tmp_path, meshes_dir, flags, message):
    flags = [flag.replace("{tmp}", str(tmp_path)) for flag in flags]
    code, out, err = run(capsys, str(meshes_dir / "suzanne.obj"), str(meshes_dir / "spot.obj"),
                         "-o", str(tmp_path / "{stem}.png"), *flags, *SMALL)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and message in err, err
    assert list(tmp_path.iterdir()) == []


def test_a_note_above_the_progress_bar(monkeypatch):
    """The dashboard's address is printed above a batch's bar, which goes on below it."""
    import io
    import sys

    from celviewer.export.progress import ProgressBar

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    terminal = Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    with ProgressBar(4, "meshes", "mesh") as bar:
        bar.update(1)
        bar.note("celviewer: the Dask dashboard is at http://127.0.0.1:8787/status")
        bar.update(4)
    text = terminal.getvalue()
    assert text.count("dashboard is at") == 1
    at = text.index("celviewer: the Dask")
    assert text[at - 1] in "\r\n", "the line is written into the bar's"
    assert at < text.rindex("meshes")  # the bar drawn again below it
