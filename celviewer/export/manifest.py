"""``--manifest FILE.jsonl``: one JSON line per mesh of a batch (its input, outputs, status,
seconds, error sentence and worker), written as each result arrives, so the file says where an
interrupted or still running batch stands.

Each line is one ``write`` on a file opened for appending: lines of one run never interleave,
and a line is on disk as soon as its mesh is done. An existing manifest is an output like the
pictures: it is refused unless ``--skip-existing`` (a resumed batch adds its lines) or
``--force`` (the file starts afresh). With ``--shard K/N`` the name holds ``{shard}``, so that
the shards of a job array each write their own file into a shared folder.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from celviewer.core.errors import CelviewerError
from celviewer.core.files import make_folder, write_problem, writes_stopped
from celviewer.core.image import WriteError
from celviewer.export.jobs import Job, JobResult

SHARD = "{shard}"


def manifest_path(template: str, shard: tuple[int, int] | None) -> Path:
    """``--manifest``'s name with ``{shard}`` filled in (K, padded so that names sort)."""
    if shard is None:
        if SHARD in template:
            raise CelviewerError(f"{SHARD} in --manifest needs --shard K/N.")
        return Path(template)
    if SHARD not in template:
        raise CelviewerError(f"--manifest needs {SHARD} in its name with --shard, so that each "
                             f"shard writes its own file (e.g. --manifest runs/{SHARD}.jsonl).")
    k, n = shard
    return Path(template.replace(SHARD, f"{k:0{len(str(n - 1))}d}"))


class Manifest:
    """The open manifest; ``record`` adds a mesh's line."""

    def __init__(self, path: Path, *, append: bool, overwrite: bool) -> None:
        self.path = path
        if path.exists() and not (append or overwrite):
            raise CelviewerError(path.name, "already exists; use --skip-existing to add this "
                                            "run's lines to it, or --force to start it afresh")
        flags = os.O_WRONLY | os.O_CREAT | os.O_APPEND | (0 if append else os.O_TRUNC)
        try:
            make_folder(path.parent)
            self._fd: int | None = os.open(path, flags, 0o666)
        except OSError as error:
            raise WriteError(path.name or str(path), write_problem(error)) from None

    def record(self, job: Job, result: JobResult) -> None:
        """The line of ``job``'s mesh. After Ctrl-C nothing more is written: the batch is
        being stopped, and the meshes it did not finish have no line."""
        if self._fd is None or writes_stopped():
            return
        line = {"input": job.mesh,
                "outputs": [str(path) for path in [*result.written, *result.kept]],
                "status": result.status, "seconds": round(result.seconds, 3),
                "error": result.error, "worker": result.worker, "warnings": result.warnings}
        data = (json.dumps(line, ensure_ascii=False) + "\n").encode("utf-8", "surrogateescape")
        try:
            os.write(self._fd, data)
        except OSError as error:
            raise WriteError(self.path.name, write_problem(error)) from None

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> Manifest:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
