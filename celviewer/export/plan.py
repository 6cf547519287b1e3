"""What a call writes: the output kinds chosen by ``-o``, the names it expands to, and the
no-overwrite check made before anything is written."""

from __future__ import annotations

import errno
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TypeVar

from celviewer.core.errors import CelviewerError
from celviewer.core.files import write_problem
from celviewer.core.userfiles import link_loop

STEM = "{stem}"
FRAME = "{frame}"
#: A render pass's name (``--passes``).
PASS = "{pass}"
#: Animated pictures through Pillow; videos through imageio (the ``video`` extra).
ANIMATED = (".gif", ".png", ".webp")
VIDEO = (".mp4", ".webm")
T = TypeVar("T")
FORMATS_TEXT = ".png (or, with --turntable, .gif, .webp, .mp4, .webm or NAME{frame}.png)"
#: Vector output: the visible strokes as SVG paths (export/svg.py).
VECTOR = ".svg"


@dataclass(frozen=True)
class OutputKind:
    """``kind`` is "png" (one picture), "svg" (its strokes as vectors), "frames" (numbered
    PNGs), "animated" or "video"."""

    kind: str
    suffix: str


def into_folder(template: str, turntable: int | None) -> str:
    """``-o`` naming an existing folder (or ending in a separator): each mesh written into it
    under its own name, ``FOLDER/{stem}.png`` (a turntable: ``.gif``), never a file named
    after the folder beside it. Any other ``-o`` is returned as it is."""
    if not (template.endswith(("/", os.sep)) or Path(template).is_dir()):
        return template
    return str(Path(template) / f"{STEM}{'.gif' if turntable is not None else '.png'}")


def output_kind(template: str, turntable: int | None) -> OutputKind:
    """The kind of file ``-o template`` asks for, or the sentence refusing it."""
    name = Path(template).name
    suffix = Path(template).suffix.lower()
    if FRAME in name:
        if turntable is None:
            raise CelviewerError(name, f"{FRAME} in the output needs --turntable N")
        if suffix != ".png":
            raise CelviewerError(name, "numbered frames are written as .png files")
        return OutputKind("frames", suffix)
    if turntable is None:
        if suffix == VECTOR:
            return OutputKind("svg", suffix)
        if suffix != ".png":
            raise CelviewerError(name, "the output must be a .png or .svg file; a --turntable "
                                       "also writes .gif, .webp, .mp4 or .webm")
        return OutputKind("png", suffix)
    if suffix in VIDEO:
        return OutputKind("video", suffix)
    if suffix in ANIMATED:
        return OutputKind("animated", suffix)
    raise CelviewerError(name, f"the output must be {FORMATS_TEXT}")


def frame_digits(count: int) -> int:
    """Zero padding of frame numbers: at least 4 digits, so names sort in any listing."""
    return max(4, len(str(count - 1)))


def expand(template: str, stem: str, frame: int | None = None, digits: int = 4,
           render_pass: str | None = None) -> Path:
    """``template`` with ``{stem}``, ``{frame}`` and ``{pass}`` filled in (nothing else is a
    field, so other braces in a path stay as they are)."""
    text = template.replace(STEM, stem)
    if frame is not None:
        text = text.replace(FRAME, f"{frame:0{digits}d}")
    if render_pass is not None:
        text = text.replace(PASS, render_pass)
    return Path(text)


def job_outputs(template: str, stem: str, kind: OutputKind, frames: int | None,
                passes: Sequence[str] = ()) -> list[Path]:
    """Every file one mesh's job writes: with ``passes``, each picture's passes in turn."""
    names: Sequence[str | None] = passes or (None,)
    if kind.kind == "frames":
        assert frames is not None
        digits = frame_digits(frames)
        return [expand(template, stem, k, digits, name) for k in range(frames)
                for name in names]
    return [expand(template, stem, render_pass=name) for name in names]


def check_passes(template: str, kind: OutputKind, passes: Sequence[str]) -> None:
    """Refuse ``--passes`` where they cannot be written: outside PNG pictures, or several
    passes into one name."""
    name = Path(template).name
    if not passes:
        return
    if kind.kind not in ("png", "frames"):
        raise CelviewerError(name, "render passes are written as .png pictures (or "
                                   "NAME{frame}.png frames), one file each")
    if len(passes) > 1 and PASS not in name:
        raise CelviewerError(name, f"several render passes need {PASS} in the output, e.g. "
                                   f"-o shot-{PASS}.png")


def check_outputs(outputs: Sequence[tuple[str, Path]], force: bool,
                  keep_existing: bool = False) -> None:
    """Refuse the whole call, before anything is written, when two meshes would write the
    same file or (without ``force``, or ``keep_existing``: --skip-existing) when a file
    exists. ``outputs``: (mesh, path)."""
    seen: dict[str, str] = {}
    for mesh, path in outputs:
        key = os.path.normcase(os.path.abspath(path))
        if key in seen:
            raise CelviewerError(f"{seen[key]} and {mesh} would both write {path}.")
        seen[key] = mesh
    for _, path in outputs:  # a folder that loops could only fail once the render is done
        loop = link_loop(path.parent)
        if loop is not None:
            raise CelviewerError(path.name, write_problem(
                OSError(errno.ELOOP, os.strerror(errno.ELOOP), str(loop))))
    if force or keep_existing:
        return
    for _, path in outputs:
        if path.exists():
            raise CelviewerError(path.name, "already exists; use --force to overwrite it")


def mesh_stem(mesh: str) -> str:
    return Path(mesh).stem


def needs_stem(template: str, meshes: Iterable[str | None]) -> None:
    if len(list(meshes)) > 1 and STEM not in template:
        raise CelviewerError(f"several meshes need {STEM} in the output, e.g. "
                             f"-o out/{STEM}.png.")


def select_shard(items: Sequence[T], shard: tuple[int, int] | None) -> list[T]:
    """``--shard K/N``: every N-th item from the K-th (from 0), so the N shards of a job array
    split the batch between them without overlap, in the order the meshes were named."""
    if shard is None:
        return list(items)
    k, n = shard
    return list(items[k::n])
