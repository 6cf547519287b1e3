"""The way out: every OS error on an output (or on stdout) is one sentence naming the path and
what the OS said, exit code 2, no traceback, and no partial or temporary file left; Ctrl-C
during a render stops at once with 130 and leaves nothing behind. Names and values that reach
the terminal are escaped and cut.

Every case is made here: a tiny mesh, folders and files in the way, a file-size limit, a faked
full disk (and a real small tmpfs where this machine lets the test mount one).
"""

from __future__ import annotations

import errno
import json
import os
import resource
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from bounded import run_bounded
from cpuclock import children_cpu, cpu_seconds, wait_for_cpu

from celviewer.cli import main
from celviewer.core import files
from celviewer.core.files import TEMP_SUFFIX

from paths import REPO

TRIANGLES = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n"
WITH_UVS = TRIANGLES.replace("f 1 2 3\nf 2 4 3\n", "vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n"
                             "f 1/1 2/2 3/3\nf 2/2 4/4 3/3\n")


@pytest.fixture
def mesh(tmp_path: Path) -> Path:
    path = tmp_path / "quad.obj"
    path.write_text(WITH_UVS)
    return path


def _render(mesh: Path, output: str | Path, *extra: str) -> list[str]:
    return ["render", str(mesh), "-o", str(output), "--size", "32x24", "--msaa", "0", *extra]


def _one_sentence(err: str, *fragments: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith("celviewer: ") and lines[0].endswith("."), err
    for fragment in fragments:
        assert fragment in lines[0], err
    assert not any(ord(c) < 32 or c == "\x7f" for c in lines[0]), repr(lines[0])
    return lines[0]


def _no_temporaries(folder: Path) -> None:
    left = [p.name for p in folder.iterdir() if p.name.endswith(TEMP_SUFFIX)]
    assert not left, left


def test_output_paths_the_os_refuses(tmp_path: Path, mesh: Path) -> None:
    """(An existing folder as the output is written into: tests/cli/test_output_paths.py.)"""
    (tmp_path / "plain").write_text("a file, not a folder")
    long_name = "n" * 300 + ".png"
    cases = [
        (["plain/out.png"], ["out.png: cannot be written, because plain is a file"]),
        (["plain/deeper/out.png"], ["out.png: cannot be written, because plain is a file"]),
        ([str(tmp_path / long_name)], ["File name too long"]),
        (["/proc/celviewer-out.png"], ["celviewer-out.png: cannot be written ("]),
        (["/sys/celviewer-out.png"], ["celviewer-out.png: cannot be written ("]),
    ]
    commands = [_render(mesh, target, *rest) for (target, *rest), _ in cases]
    for (argv, fragments), outcome in zip(cases, run_bounded(commands, cwd=tmp_path),
                                          strict=True):
        assert outcome.code == 2, (argv, outcome)
        _one_sentence(outcome.stderr, *fragments)
    _no_temporaries(tmp_path)


def test_a_file_size_limit_is_a_sentence_not_a_signal(tmp_path: Path, mesh: Path) -> None:
    """``ulimit -f``: the write fails with EFBIG (SIGXFSZ is ignored), nothing is left."""
    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (100, 100))  # less than any PNG

    done = subprocess.run([sys.executable, "-m", "celviewer", *_render(
        mesh, tmp_path / "big.png", "--size", "640x480")], capture_output=True, text=True,
        preexec_fn=limit, cwd=REPO, timeout=60, check=False)
    assert done.returncode == 2, done
    _one_sentence(done.stderr, "big.png: cannot be written (File too large)")
    assert not (tmp_path / "big.png").exists()
    _no_temporaries(tmp_path)


@pytest.mark.parametrize("failing", ["write", "fsync"])
def test_a_full_disk_is_a_sentence(tmp_path: Path, mesh: Path, capsys: pytest.CaptureFixture[str],
                                   monkeypatch: pytest.MonkeyPatch, failing: str) -> None:
    """ENOSPC while writing (faked: the temporary file's write, or its fsync, fails)."""
    def no_space(*_: object) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    if failing == "fsync":
        monkeypatch.setattr(files.os, "fsync", no_space)
    else:
        real = files.os.fdopen

        def fdopen(fd: int, mode: str = "r", *args: object) -> object:
            return Full(fd, mode) if "w" in mode else real(fd, mode, *args)

        class Full:
            def __init__(self, fd: int, mode: str) -> None:
                self.handle = real(fd, mode)

            def __enter__(self) -> Full:
                return self

            def __exit__(self, *_: object) -> None:
                self.handle.close()

            def write(self, data: bytes) -> None:
                no_space()

        monkeypatch.setattr(files.os, "fdopen", fdopen)
    assert main(_render(mesh, tmp_path / "out.png")) == 2
    _one_sentence(capsys.readouterr().err, "out.png: cannot be written (No space left on device)")
    assert not (tmp_path / "out.png").exists()
    _no_temporaries(tmp_path)


def test_a_real_full_filesystem(tmp_path: Path, mesh: Path) -> None:
    """The same on a 64 kB tmpfs, where this machine allows mounting one (root in a container
    that permits it); skipped elsewhere."""
    small = tmp_path / "small"
    small.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(small)],
                             capture_output=True, check=False)
    if mounted.returncode != 0:
        pytest.skip("cannot mount a tmpfs here")
    try:
        with (small / "filler").open("wb", buffering=0) as filler:  # fill it to the last byte
            try:
                while True:
                    filler.write(b"\0" * 1024)
            except OSError:
                pass
        outcome, = run_bounded([_render(mesh, small / "out.png", "--size", "400x300")])
        assert outcome.code == 2, outcome
        _one_sentence(outcome.stderr, "out.png: cannot be written (No space left on device)")
        assert not (small / "out.png").exists()
        _no_temporaries(small)
    finally:
        subprocess.run(["umount", str(small)], check=False)


@pytest.mark.parametrize("stdout", ["closed pipe", "/dev/full", "closed"])
def test_stdout_that_cannot_be_written(tmp_path: Path, mesh: Path, stdout: str) -> None:
    command = [sys.executable, "-m", "celviewer", *_render(mesh, tmp_path / "out.png")]
    if stdout == "closed pipe":
        process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                   cwd=REPO)
        process.stdout.close()  # type: ignore[union-attr]
        err = process.stderr.read().decode()  # type: ignore[union-attr]
        code = process.wait(timeout=60)
        problem = "Broken pipe"
    else:
        with open(os.devnull if stdout == "closed" else "/dev/full", "w") as target:
            done = subprocess.run(
                command, stdout=target if stdout != "closed" else None, stderr=subprocess.PIPE,
                text=True, cwd=REPO, timeout=60, check=False,
                preexec_fn=(lambda: os.close(1)) if stdout == "closed" else None)
        err, code = done.stderr, done.returncode
        problem = "No space left on device" if stdout == "/dev/full" else "it is closed"
    assert code == 2, err
    _one_sentence(err, f"cannot write to the standard output ({problem})")


@pytest.mark.parametrize("length", [300, 5000])
@pytest.mark.parametrize("which", ["mesh", "texture"])
def test_very_long_input_names(tmp_path: Path, mesh: Path, capsys: pytest.CaptureFixture[str],
                               length: int, which: str) -> None:
    name = "m" * length + (".obj" if which == "mesh" else ".png")
    argv = (_render(tmp_path / name, tmp_path / "out.png") if which == "mesh" else
            _render(mesh, tmp_path / "out.png", "--texture", str(tmp_path / name)))
    assert main(argv) == 2
    line = _one_sentence(capsys.readouterr().err, "File name too long")
    assert len(line) < 300, line


@pytest.mark.parametrize("name", ["two\nlines.obj", "title\x1b]0;owned\x07.obj",
                                  "clear\x1b[2J.obj", "back\rspace\x08.obj", "bidi\u202e.obj"])
def test_control_characters_in_names_are_escaped(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str],
                                                 name: str) -> None:
    (tmp_path / name).write_text("v 1 2\nthis is not an obj\n")
    assert main(_render(tmp_path / name, tmp_path / "out.png")) == 2
    line = _one_sentence(capsys.readouterr().err)
    assert "\x1b" not in line and "\u202e" not in line
    assert ("\\n" in line) or ("\\x1b" in line) or ("\\r" in line) or ("\\u202e" in line), line
    # a warning built from a name is escaped too
    (tmp_path / name).write_text("mtllib gone\x1b[2J.mtl\nusemtl m\n" + TRIANGLES)
    assert main(_render(tmp_path / name, tmp_path / "out.png")) == 0
    err = capsys.readouterr().err
    assert "\x1b" not in err and len(err.strip().splitlines()) == 1, repr(err)


def test_quoted_values_are_cut(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "s.json"
    path.write_text(json.dumps({"format": "celviewer-session", "version": 1,
                                "camera": {"fov": list(range(10_000))},
                                "view": {"background": "x" * 10_000}}))
    assert main(["render", "--session", str(path), "-o", str(tmp_path / "o.png")]) == 2
    line = _one_sentence(capsys.readouterr().err, "s.json: ")
    assert len(line) < 200, line
    assert main(["render", "--size", "9" * 10_000 + "x2", "-o", str(tmp_path / "o.png")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--size" in err and len(err) < 300, err


# --- Ctrl-C ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def dense_mesh(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 500 x 500 grid (half a million triangles): long enough to read and draw that a
    signal lands in the middle of the work."""
    n = 500
    grid = np.stack(np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n)), -1).reshape(-1, 2)
    heights = np.sin(grid[:, 0] * 7) * np.cos(grid[:, 1] * 5) * 0.2
    lines = [f"v {x:.5f} {y:.5f} {z:.5f}" for (x, y), z in zip(grid, heights, strict=True)]
    index = np.arange(n * n).reshape(n, n) + 1
    a, b, c, d = index[:-1, :-1], index[:-1, 1:], index[1:, :-1], index[1:, 1:]
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                            np.stack([b, d, c], -1).reshape(-1, 3)])
    lines += [f"f {i} {j} {k}" for i, j, k in faces]
    path = tmp_path_factory.mktemp("dense") / "grid.obj"
    path.write_text("\n".join(lines) + "\n")
    return path


def _exits_interrupted(code: str) -> None:
    """``python -c code`` exits 130 with the one sentence of an interrupt."""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60, cwd=REPO)
    assert done.returncode == 130, done.stderr
    assert done.stderr.strip() == "celviewer: interrupted."


def test_ctrl_c_during_the_batch_module_s_import_still_exits_130() -> None:
    """A Ctrl-C can land while the render thread imports export.batch: the module is in
    sys.modules but has no stop_workers yet (and has started no worker). It failed one run in
    a loaded suite with an AttributeError and exit 1."""
    code = ("import sys, types\n"
            "sys.modules['celviewer.export.batch'] = types.ModuleType('celviewer.export.batch')\n"
            "from celviewer.cli_exit import exit_interrupted\n"
            "exit_interrupted()\n")
    _exits_interrupted(code)


def test_ctrl_c_while_the_modules_load_exits_130() -> None:
    """The ``celviewer`` command (``celviewer.console:main``, which ``python -m celviewer``
    runs as ``celviewer.__main__:run``) imports the CLI first, most of
    a second on a busy machine; a Ctrl-C then is the same sentence, not a traceback. The
    import is made to raise KeyboardInterrupt, as Ctrl-C would."""
    code = ("import sys\n"
            "class Interrupt:\n"
            "    def find_spec(self, name, path=None, target=None):\n"
            "        if name == 'celviewer.cli':\n"
            "            raise KeyboardInterrupt\n"
            "sys.meta_path.insert(0, Interrupt())\n"
            "from celviewer.__main__ import run\n"
            "sys.exit(run())\n")
    _exits_interrupted(code)


#: How much CPU an interrupted render may still use: the signal reaching the process and the
#: threads of the drawing driver stopping. A render left to finish uses many seconds more.
AFTER_SIGNAL_CPU = 1.5


@pytest.mark.parametrize("progress", [0.8, 1.8])
def test_ctrl_c_stops_at_once_and_leaves_nothing(tmp_path: Path, dense_mesh: Path,
                                                 progress: float) -> None:
    """Ctrl-C once the render has used ``progress`` seconds of CPU (reading, then drawing:
    the same moments on a busy machine as on a quiet one, see tests/cpuclock.py)."""
    out = tmp_path / "out.png"
    before = children_cpu()
    process = subprocess.Popen(
        [sys.executable, "-m", "celviewer", "render", str(dense_mesh), "-o", str(out),
         "--size", "3000x3000", "--msaa", "4"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=REPO)
    if not wait_for_cpu(process, progress):
        pytest.fail(f"the render finished in under {progress} s of CPU; the test needs a "
                    "longer one")
    at_signal = cpu_seconds(process.pid) or 0.0
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    after = children_cpu() - before - at_signal
    assert after < AFTER_SIGNAL_CPU, f"Ctrl-C was not acted on promptly ({after:.2f} s of CPU)"
    assert process.returncode == 130, err
    assert "Traceback" not in err and err.strip() == "celviewer: interrupted.", err
    assert not out.exists()
    _no_temporaries(tmp_path)
