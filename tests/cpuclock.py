"""A child process's own CPU time as the clock of tests that interrupt it at a moment of its
work. On a busy machine wall-clock time says little of how far a process got (the same
second of imports can take ten seconds while other work runs), while the CPU time it has
used is its progress: "Ctrl-C once it has used 0.8 s" is the same moment of the same work on
any machine, busy or quiet. The CPU a process uses after a signal says likewise, without a
wall-clock race, whether it stopped at once."""

from __future__ import annotations

import os
import resource
import subprocess
import time

_TICKS = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid: int) -> float | None:
    """User and system time of process ``pid`` and all its threads so far (None once it is
    gone)."""
    try:
        with open(f"/proc/{pid}/stat") as handle:
            fields = handle.read().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / _TICKS


def wait_for_cpu(process: subprocess.Popen, seconds: float, timeout: float = 300.0) -> bool:
    """Wait until ``process`` has used ``seconds`` of CPU; False if it ended first. The
    timeout is only there so that a process stuck without using CPU fails the test."""
    deadline = time.monotonic() + timeout
    while process.poll() is None:
        used = cpu_seconds(process.pid)
        if used is not None and used >= seconds:
            return True
        if time.monotonic() > deadline:
            raise AssertionError(f"the process used {used} s of CPU in {timeout} s; stuck?")
        time.sleep(0.002)
    return False


def children_cpu() -> float:
    """CPU time of every child of this process that has ended and been waited for."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def slowdown(cpu_seconds: float = 0.2) -> float:
    """How many times longer than on an idle machine the wall clock runs for a process now:
    the wall time of ``cpu_seconds`` of this process's own CPU, over that CPU time (1 on an
    idle machine, about 3 with two busy processes per core). A limit on a wall-clock time
    another process takes (a window's frame gaps) is scaled by it, measured beside it."""
    start_wall, start_cpu = time.monotonic(), time.process_time()
    while time.process_time() - start_cpu < cpu_seconds:
        sum(range(1000))
    return max((time.monotonic() - start_wall) / (time.process_time() - start_cpu), 1.0)
