"""Running ``celviewer`` command lines inside a memory limit and a time limit.

``run_bounded(commands)`` starts one child Python whose address space is capped at
``MEMORY_LIMIT`` (``resource.setrlimit(RLIMIT_AS)``) and runs each command line through
``celviewer.cli.main`` in it, one after the other, each under its own ``SECONDS_LIMIT`` alarm;
it returns per command the exit code, what reached stderr and the time taken. One child for
many cases keeps the cost of starting Python (and of importing trimesh) to once. A case that
allocates past the limit shows up as "ran out of memory" (or a MemoryError sentence), one that
hangs as ``timed out``: tests compare the sentence with the one they expect, so neither passes.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from paths import REPO

MEMORY_LIMIT = 3 << 30
SECONDS_LIMIT = 30

_CHILD = r"""
import contextlib, io, json, resource, signal, sys, time
limit, seconds, commands = json.loads(sys.stdin.read())
resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
from celviewer.cli import main

class TimedOut(BaseException):
    pass

def alarm(*_):
    raise TimedOut()

signal.signal(signal.SIGALRM, alarm)
results = []
for argv in commands:
    err, out = io.StringIO(), io.StringIO()
    start = time.monotonic()
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            signal.alarm(seconds)
            try:
                code = main(argv)
            finally:
                signal.alarm(0)
    except TimedOut:
        code = "timed out"
    except BaseException as error:
        code = f"raised {type(error).__name__}: {error}"
    results.append([code, err.getvalue(), out.getvalue(), time.monotonic() - start])
sys.__stdout__.write(json.dumps(results))
"""


@dataclass
class Outcome:
    code: int | str
    stderr: str
    stdout: str
    seconds: float


def run_bounded(commands: list[list[str]], *, memory: int = MEMORY_LIMIT,
                seconds: int = SECONDS_LIMIT, cwd: Path | None = None) -> list[Outcome]:
    """Each command line (``["render", "x.obj", "-o", "out.png"]``) run by ``main`` in one child
    process limited to ``memory`` bytes of address space, each within ``seconds``."""
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    done = subprocess.run([sys.executable, "-c", _CHILD], input=json.dumps(
        [memory, seconds, commands]), capture_output=True, text=True, env=env, cwd=cwd,
        timeout=seconds * len(commands) + 60, check=False)
    assert done.returncode == 0, done.stderr[-3000:]
    return [Outcome(*row) for row in json.loads(done.stdout)]
