"""``celviewer render``: meshes (or the default scene) to pictures, turntables and
comparison sheets, without a display. Every output is planned and checked (formats, names,
existing files) before the first is written."""

from __future__ import annotations

import argparse
import dataclasses
import glob
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from celviewer.cli_batch import add_batch_flags, run_jobs, start_engine
from celviewer.cli_flags import (
    SHEET_FLAGS,
    Parser,
    checked,
    ramp_presets_text,
)
from celviewer.cli_settings import add_settings_flags, apply_option, opening_of, resolve_settings
from celviewer.core.errors import CelviewerError, clean_message
from celviewer.options import CliOption, Settings, cli_options

if TYPE_CHECKING:
    from celviewer.export.jobs import Job, JobResult
    from celviewer.export.sheet import Variant


def build_render_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="celviewer render",
                     description="Render meshes (or the default scene) to pictures, "
                                 "turntables and comparison sheets, without a display.",
                     epilog=ramp_presets_text())
    parser.add_argument("mesh", nargs="*",
                        help="mesh files (OBJ, PLY, STL, OFF, GLB, glTF, VRM); quoted patterns "
                             "such as 'models/*.obj' are expanded")
    parser.add_argument("-o", "--output", required=True, metavar="OUT",
                        help="file to write: .png, or for a turntable .gif, .png, .webp, "
                             ".mp4, .webm or NAME{frame}.png (numbered frames); {stem} is "
                             "each mesh's name, needed for several meshes")
    parser.add_argument("--force", action="store_true",
                        help="overwrite files that exist (without it, nothing is written "
                             "when any output exists)")
    parser.add_argument("--turntable", type=checked(_frame_count), metavar="N",
                        help="N frames of one full turn around the up axis, from the view "
                             "given; the last frame is one step before the first (default: "
                             "none, one picture)")
    parser.add_argument("--jobs", type=checked(_job_count), metavar="N",
                        help="worker processes for several meshes (default: the number of "
                             "cores)")
    add_batch_flags(parser)
    add_settings_flags(parser, repeatable=(*SHEET_FLAGS, "--look"))
    return parser


def _frame_count(text: str) -> int:
    from celviewer.export.turntable import MAX_FRAMES

    value = _whole_number(text, "--turntable")
    if not 2 <= value <= MAX_FRAMES:
        raise ValueError(f"--turntable must be between 2 and {MAX_FRAMES} frames, got {value}")
    return value


def _job_count(text: str) -> int:
    value = _whole_number(text, "--jobs")
    if value < 1:
        raise ValueError(f"--jobs must be at least 1, got {value}")
    return value


def _whole_number(text: str, flag: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise ValueError(f"{flag} must be a whole number, got {text!r}") from None


#: A repeated flag's values and how one value changes a cell's settings.
SheetAxis = tuple[list[str], Callable[[Settings, str], None]]


def _sheet_axes(args: argparse.Namespace) -> list[SheetAxis]:
    """The sheet flags given more than once. Each value goes through the same check and
    application as the flag given once."""
    axes: list[SheetAxis] = []
    for option in cli_options():
        values = getattr(args, "opt_" + "_".join(option.path))
        if option.flag in SHEET_FLAGS and isinstance(values, list) and len(values) > 1:
            def apply(settings: Settings, value: str, option: CliOption = option) -> None:
                apply_option(settings, option, value)

            axes.append((values, apply))
    if isinstance(args.look, list) and len(args.look) > 1:
        # First, so that the other axes' values apply over each look, as flags given with a
        # single --look win over it
        axes.insert(0, (args.look, lambda s, v: _apply_look_cell(args, s, v)))
    return axes


def _apply_look_cell(args: argparse.Namespace, settings: Settings, spec: str) -> None:
    """Make ``settings`` (a sheet cell) what ``--look spec`` alone resolves to: the look over
    the session, then every other flag; the cell keeps its mesh."""
    looked = resolve_settings(argparse.Namespace(**{**vars(args), "look": spec}))
    looked.mesh = settings.mesh
    for item in dataclasses.fields(Settings):
        setattr(settings, item.name, getattr(looked, item.name))


def _sheet_variants(args: argparse.Namespace, settings: Settings) -> list[Variant]:
    """The cells of a comparison sheet: one per value of each repeated sheet flag (their
    product where several are repeated), or the one picture."""
    from celviewer.export.sheet import Variant

    cells = [Variant("", settings)]
    for values, apply in _sheet_axes(args):
        grown = []
        for cell in cells:
            for value in values:
                variant = cell.settings.copy()
                apply(variant, value)
                label = " / ".join(filter(None, (cell.label, _variant_label(value))))
                grown.append(Variant(label, variant))
        cells = grown
    return cells


def _variant_label(value: str) -> str:
    """A preset's name as given; a ramp or look file by its name without the folder."""
    path = Path(value)
    return path.stem if path.suffix else value


def _expand_meshes(names: Sequence[str]) -> list[str]:
    """The meshes named, with patterns the shell did not expand (quoted, or on Windows)
    expanded in sorted order; a file whose name merely looks like a pattern is kept."""
    meshes: list[str] = []
    for name in names:
        if glob.has_magic(name) and not Path(name).exists():
            found = sorted(glob.glob(os.path.expanduser(name), recursive=True))
            if not found:
                raise CelviewerError(name, "no file matches this pattern")
            meshes.extend(found)
        else:
            meshes.append(name)
    return meshes


def _jobs(args: argparse.Namespace) -> list[Job]:
    from celviewer.export.jobs import Job
    from celviewer.export.plan import into_folder, needs_stem, output_kind

    args.output = into_folder(args.output, args.turntable)
    kind = output_kind(args.output, args.turntable)
    meshes: list[str | None] = list(_expand_meshes(args.mesh)) or [None]
    needs_stem(args.output, meshes)
    jobs = []
    for index, mesh in enumerate(meshes):
        size = args.opt_export_size
        warnings: list[str] = []
        settings = resolve_settings(argparse.Namespace(**{**vars(args), "mesh": mesh}),
                                    aspect=(size[0] / size[1]) if size else 4 / 3,
                                    warnings=warnings)
        if index == 0:  # the same flags for every mesh: said once
            for warning in warnings:
                print(clean_message(f"celviewer: {warning}"), file=sys.stderr)
        if settings.mesh.path is None:
            raise CelviewerError("no mesh given: name a mesh file or a --session that has one.")
        jobs.append(Job(settings.mesh.path, _sheet_variants(args, settings), args.output,
                        kind, args.turntable, settings.export.fps, args.force,
                        opening_of(args)))
    return jobs


def _report(result: JobResult, job: Job) -> None:
    for warning in result.warnings:
        print(clean_message(f"celviewer: {warning}"), file=sys.stderr)
    if result.error is not None:
        print(clean_message(f"celviewer: {result.error}"), file=sys.stderr)
        return
    width, height = job.size
    noun = "triangle" if result.triangles == 1 else "triangles"
    what = f"{width}x{height}, {result.triangles} {noun}"
    if job.is_sheet:
        what = f"a sheet of {len(job.variants)} cells of {what}"
    if job.turntable is not None:
        what = f"{job.turntable} frames, {what}"
    first = result.written[0]
    if len(result.written) > 1:
        print(clean_message(f"wrote {first} .. {result.written[-1].name} ({what})"))
    else:
        print(clean_message(f"wrote {first} ({what})"))


def run_render(argv: Sequence[str]) -> int:
    """Every output is planned and checked (formats, names, existing files) before the
    first is written; then one mesh renders here, several in worker processes or on a Dask
    cluster (``cli_batch``)."""
    args = build_render_parser().parse_args(argv)
    start_engine(args)
    return run_jobs(args, _jobs(args), _report)
