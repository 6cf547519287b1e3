"""The ``batches`` section: what running a batch on Dask costs against ``--jobs``.

Two measurements, each interleaved round by round:

- the whole command, as a user runs it, on ``MESHES`` small generated meshes to small PNGs:
  ``celviewer render ... --jobs 2`` against ``--dask local:2``, with a task per mesh and with
  its default of several meshes per task (process start, worker start, every mesh, the
  workers' end), in meshes per second;
- the engine alone, in this process: the start of a ``ProcessPoolExecutor`` of two spawned
  workers and of the ``LocalCluster`` ``--dask local:N`` starts, each until both workers have
  answered, then the time per task of a task that does nothing, with both workers kept busy
  (throughput) and one task at a time (the round trip).
"""

from __future__ import annotations

import multiprocessing
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any

import numpy as np

from celviewer.bench.report import table

MESHES = 200
GRID = 24  # 1058 triangles a mesh
SIZE = "160x120"
ROUNDS = 3
EMPTY_TASKS = 400
ROUND_TRIPS = 50
ENGINES = {"--jobs 2": ["--jobs", "2"],
           "--dask local:2 --dask-meshes-per-task 1": ["--dask", "local:2",
                                                      "--dask-meshes-per-task", "1"],
           "--dask local:2": ["--dask", "local:2"]}


def nothing(value: int) -> int:
    """The task that does nothing (importable by both engines' workers)."""
    return value


def grid_obj(n: int, bumps: float) -> str:
    """An OBJ of a bumpy n x n grid; ``bumps`` changes its shape (the tests' meshes too)."""
    grid = np.stack(np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n)), -1).reshape(-1, 2)
    heights = np.sin(grid[:, 0] * bumps) * np.cos(grid[:, 1] * 4) * 0.3
    lines = [f"v {x:.4f} {y:.4f} {z:.4f}" for (x, y), z in zip(grid, heights, strict=True)]
    index = np.arange(n * n).reshape(n, n) + 1
    a, b, c, d = index[:-1, :-1], index[:-1, 1:], index[1:, :-1], index[1:, 1:]
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                            np.stack([b, d, c], -1).reshape(-1, 3)])
    lines += [f"f {i} {j} {k}" for i, j, k in faces]
    return "\n".join(lines) + "\n"


def _command_seconds(meshes: Sequence[Path], engine: list[str],
                     folder: Path) -> tuple[float, float]:
    """The command's wall time, and the time from its first picture to its last (the
    engine's steady pace, without its start and end)."""
    out = folder / "out"
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "celviewer", "render", *map(str, meshes), "-o",
                    str(out / "{stem}.png"), "--size", SIZE, *engine], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    seconds = time.perf_counter() - started
    written = sorted(path.stat().st_mtime for path in out.iterdir())
    if len(written) != len(meshes):
        raise RuntimeError(f"{' '.join(engine)} wrote {len(written)} of {len(meshes)} "
                           "pictures")
    return seconds, written[-1] - written[0]


Timings = dict[str, list[tuple[float, float]]]


def measure_commands(folder: Path, say: Callable[[str], None]) -> Timings:
    meshes = []
    for k in range(MESHES):
        path = folder / f"mesh{k:03d}.obj"
        path.write_text(grid_obj(GRID, 2.0 + k * 0.05))
        meshes.append(path)
    seconds: Timings = {name: [] for name in ENGINES}
    for round_ in range(ROUNDS):
        order = list(ENGINES) if round_ % 2 == 0 else list(reversed(ENGINES))
        for name in order:
            say(f"batches: {MESHES} meshes, {name}, round {round_ + 1} of {ROUNDS}")
            with tempfile.TemporaryDirectory(dir=folder) as run:
                seconds[name].append(_command_seconds(meshes, ENGINES[name], Path(run)))
    return seconds


def _pool_costs() -> tuple[float, float, float]:
    started = time.perf_counter()
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        wait([pool.submit(nothing, k) for k in range(2)])  # both workers up
        start = time.perf_counter() - started
        began = time.perf_counter()
        wait([pool.submit(nothing, k) for k in range(EMPTY_TASKS)])
        busy = (time.perf_counter() - began) / EMPTY_TASKS
        began = time.perf_counter()
        for k in range(ROUND_TRIPS):
            pool.submit(nothing, k).result()
        trip = (time.perf_counter() - began) / ROUND_TRIPS
    return start, busy, trip


def _dask_costs() -> tuple[float, float, float]:
    from distributed import Client, as_completed

    from celviewer.export.dask_local import start_local_cluster

    started = time.perf_counter()
    cluster = start_local_cluster(2)
    client: Any = Client(cluster, set_as_default=False)
    try:
        client.run(nothing, 0)  # both workers up
        start = time.perf_counter() - started
        began = time.perf_counter()
        futures = [client.submit(nothing, k, pure=False) for k in range(EMPTY_TASKS)]
        for future in as_completed(futures, loop=client.loop):
            future.result()
        busy = (time.perf_counter() - began) / EMPTY_TASKS
        began = time.perf_counter()
        for k in range(ROUND_TRIPS):
            client.submit(nothing, k, pure=False).result()
        trip = (time.perf_counter() - began) / ROUND_TRIPS
    finally:
        client.close()
        cluster.close()
    return start, busy, trip


def measure_engines(say: Callable[[str], None]) -> dict[str, list[tuple[float, float, float]]]:
    costs: dict[str, list[tuple[float, float, float]]] = {"pool": [], "dask": []}
    for round_ in range(ROUNDS):
        say(f"batches: engines alone, round {round_ + 1} of {ROUNDS}")
        costs["pool"].append(_pool_costs())
        costs["dask"].append(_dask_costs())
    return costs


def report_lines(commands: Timings,
                 engines: dict[str, list[tuple[float, float, float]]]) -> list[str]:
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    lines = ["", f"## Batches: --jobs against --dask ({MESHES} meshes of "
             f"{2 * (GRID - 1) ** 2} triangles to {SIZE} PNGs; load average {load})", "",
             f"The whole command, {ROUNDS} rounds interleaved (median, and each round); "
             "`steady`: from the first picture written to the last, without the engine's "
             "start and end.", ""]
    base = statistics.median(total for total, _ in commands["--jobs 2"])
    steady_base = statistics.median(span for _, span in commands["--jobs 2"])
    rows = []
    for name, timings in commands.items():
        median = statistics.median(total for total, _ in timings)
        steady = statistics.median(span for _, span in timings)
        rows.append([f"`{name}`", f"{median:.2f}",
                     " ".join(f"{total:.1f}" for total, _ in timings),
                     f"{MESHES / median:.1f}", f"{median / base:.2f}x",
                     f"{(MESHES - 1) / steady:.1f}", f"{steady / steady_base:.2f}x"])
    lines.append(table(["engine", "seconds", "rounds", "meshes / s", "time / --jobs 2",
                        "steady meshes / s", "steady time / --jobs 2"], rows))
    lines += ["", "The engine alone, in one process, two workers (median of "
              f"{ROUNDS}): start until both workers answer, then a task that does nothing, "
              "both workers busy and one at a time.", ""]
    rows = []
    for label, key in (("ProcessPoolExecutor (`--jobs 2`)", "pool"),
                       ("LocalCluster (`--dask local:2`)", "dask")):
        start, busy, trip = (statistics.median(values) for values in zip(*engines[key],
                                                                             strict=True))
        rows.append([label, f"{start:.2f}", f"{1000 * busy:.2f}", f"{1000 * trip:.2f}"])
    lines.append(table(["engine", "start s", "ms per task (busy)", "ms round trip"], rows))
    return lines


def run_section(say: Callable[[str], None]) -> list[str]:
    """The section as ``bench.run`` calls it; report lines."""
    with tempfile.TemporaryDirectory(prefix="celviewer-bench-batches-") as folder:
        commands = measure_commands(Path(folder), say)
    return report_lines(commands, measure_engines(say))
