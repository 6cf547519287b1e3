"""What the benchmark ran on: CPU, memory, OpenGL, library versions, commit, load."""

from __future__ import annotations

import os
import platform
import subprocess
from importlib import metadata
from pathlib import Path

import moderngl

from celviewer.bench.f3d_compare import f3d_version


def machine_info(ctx: moderngl.Context) -> dict[str, str]:
    cpu = platform.processor() or "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    memory = "?"
    try:
        kib = int(Path("/proc/meminfo").read_text().split()[1])
        memory = f"{kib / 2**20:.0f} GiB"
    except (OSError, IndexError, ValueError):
        pass
    import numpy

    commit = "?"
    try:
        root = Path(__file__).resolve().parents[2]
        commit = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True, check=False).stdout.strip() or "?"
    except OSError:
        pass
    return {
        "CPU": f"{cpu}, {os.cpu_count()} logical cores, {memory} RAM",
        "OS": f"{platform.platform()}",
        "OpenGL": f"{ctx.info.get('GL_RENDERER')}; {ctx.info.get('GL_VERSION')}",
        "Python": f"{platform.python_version()}, numpy {numpy.__version__}, "
                  f"trimesh {metadata.version('trimesh')}, "
                  f"moderngl {metadata.version('moderngl')}, "
                  f"f3d {f3d_version() or 'not installed'}",
        "LP_NUM_THREADS": os.environ.get("LP_NUM_THREADS", "unset (llvmpipe uses every core)"),
        "commit": commit,
        "load average at start": " ".join(f"{v:.2f}" for v in os.getloadavg()),
    }
