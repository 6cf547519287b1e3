"""Ctrl-C at any moment of a short ``celviewer render``: while Python imports the program,
while it reads and draws, while it writes and while it exits, the answer is one line,
``celviewer: interrupted.``, and exit code 130 (or, once the work is done, the normal
outcome: the picture and exit 0). Never a ``KeyboardInterrupt`` traceback, never death by
the signal with no word.

The moments are spread over the CPU time the whole command takes, measured first: a
process's own CPU time is its progress, busy machine or not (tests/cpuclock.py). They start
once numpy's library is mapped into the process, which happens inside celviewer's own
imports: before that, Python is still starting itself up (its ``site`` module), where no
program's code can answer a signal yet.

Then SIGTERM (``celviewer: terminated.``, exit 143) and Ctrl-C at fixed moments of the
start-up, each the import of one module, where a test hook holds the command
(``test_a_signal_at_each_moment_of_the_start_up_is_one_line``).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from cpuclock import children_cpu, wait_for_cpu

from celviewer.core.files import TEMP_SUFFIX

from paths import REPO

#: How many moments are tried, evenly spread over the run.
MOMENTS = 8
CUBE = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n" \
    "f 1 2 3 4\nf 5 8 7 6\nf 1 5 6 2\nf 2 6 7 3\nf 3 7 8 4\nf 4 8 5 1\n"


def _command(mesh: Path, out: Path) -> list[str]:
    """The installed ``celviewer`` command beside this Python (``python -m celviewer``, which
    runs the same entry point, where there is none)."""
    script = Path(sys.executable).with_name("celviewer")
    entry = [str(script)] if script.is_file() else [sys.executable, "-m", "celviewer"]
    return [*entry, "render", str(mesh), "-o", str(out), "--size", "64x48"]


def _numpy_mapped(pid: int) -> bool:
    try:
        return "numpy" in Path(f"/proc/{pid}/maps").read_text()
    except (OSError, ProcessLookupError):
        return False


def _start(mesh: Path, out: Path) -> subprocess.Popen[str]:
    """The command started and waited for until celviewer's own imports are under way (or it
    ended: then there is no moment left to interrupt)."""
    process = subprocess.Popen(_command(mesh, out), stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, cwd=REPO)
    deadline = time.monotonic() + 60
    while not _numpy_mapped(process.pid) and process.poll() is None:
        if time.monotonic() > deadline:
            process.kill()
            pytest.fail("the render never started importing celviewer")
        time.sleep(0.002)
    return process


@pytest.mark.skipif(not Path("/proc/self/maps").exists(), reason="needs /proc")
def test_ctrl_c_at_any_moment_is_one_line_and_130(tmp_path: Path) -> None:
    mesh = tmp_path / "cube.obj"
    mesh.write_text(CUBE)
    # how much CPU the run takes, uninterrupted
    before = children_cpu()
    process = _start(mesh, tmp_path / "whole.png")
    _, err = process.communicate(timeout=300)
    assert process.returncode == 0, err
    whole = children_cpu() - before
    outcomes = []
    for k in range(MOMENTS):
        out = tmp_path / f"moment{k}.png"
        process = _start(mesh, out)
        moment = whole * k / (MOMENTS - 1)
        if moment and not wait_for_cpu(process, moment):
            outcomes.append("done")  # it needed less CPU this time
            continue
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=300)
        lines = err.strip().splitlines()
        if process.returncode == 0:  # the work was done before the signal was acted on
            assert out.is_file() and not lines, (k, err)
            outcomes.append("done")
            continue
        assert process.returncode == 130 and lines == ["celviewer: interrupted."], \
            f"Ctrl-C at moment {k} of {MOMENTS} (after {moment:.2f} s of CPU): " \
            f"exit {process.returncode}, stderr:\n{err}"
        assert not any(name.endswith(TEMP_SUFFIX) for name in os.listdir(tmp_path)), \
            f"Ctrl-C at moment {k} left a temporary file behind"
        outcomes.append("interrupted")
    assert outcomes.count("interrupted") >= MOMENTS // 2, outcomes


#: A ``sitecustomize`` module (Python imports it as it starts, before any of celviewer's code)
#: that holds the import of the module ``HOLD_MODULE`` names: it writes that module's name to
#: the file ``HOLD_MARKER`` names, then waits there for good. The test knows the command is
#: exactly at that moment of its start-up, however busy the machine, and signals it.
_HOLD_IMPORT = '''
import os, signal, sys

class _Hold:
    def find_spec(self, name, path=None, target=None):
        if name == os.environ.get("HOLD_MODULE"):
            with open(os.environ["HOLD_MARKER"], "w") as marker:
                marker.write(name)
            while True:  # until the test's signal ends the process
                signal.pause()
        return None

sys.meta_path.insert(0, _Hold())
'''

#: Moments of the start-up, each the import of one module: the first celviewer imports after
#: the entry point's own handlers are in place, one deep in the program's imports, the last of
#: them, and one the render imports once ``cli.main`` has put in its handlers.
HELD_MODULES = ["celviewer.cli", "numpy", "celviewer.cli_render", "moderngl"]


@pytest.mark.parametrize("module", HELD_MODULES)
@pytest.mark.parametrize("signal_number", [signal.SIGTERM, signal.SIGINT], ids=["term", "int"])
def test_a_signal_at_each_moment_of_the_start_up_is_one_line(
        tmp_path: Path, module: str, signal_number: int) -> None:
    hook = tmp_path / "hook"
    hook.mkdir()
    (hook / "sitecustomize.py").write_text(_HOLD_IMPORT)
    marker = tmp_path / "held"
    mesh = tmp_path / "cube.obj"
    mesh.write_text(CUBE)
    out = tmp_path / "cube.png"
    env = {**os.environ, "HOLD_MODULE": module, "HOLD_MARKER": str(marker),
           "PYTHONPATH": os.pathsep.join(filter(None, [str(hook),
                                                       os.environ.get("PYTHONPATH")]))}
    process = subprocess.Popen(_command(mesh, out), stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, cwd=REPO, env=env)
    try:
        deadline = time.monotonic() + 120
        while not marker.exists():
            assert process.poll() is None, f"ended before importing {module}: " \
                f"{process.communicate()}"
            assert time.monotonic() < deadline, f"never reached the import of {module}"
            time.sleep(0.01)
        process.send_signal(signal_number)
        _, err = process.communicate(timeout=120)
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    expected = (143, "celviewer: terminated.") if signal_number == signal.SIGTERM \
        else (130, "celviewer: interrupted.")
    assert (process.returncode, err.strip().splitlines()) == (expected[0], [expected[1]]), \
        f"{signal.Signals(signal_number).name} while importing {module}: " \
        f"exit {process.returncode}, stderr:\n{err}"
    assert not out.exists()
    assert not any(name.endswith(TEMP_SUFFIX) for name in os.listdir(tmp_path))
