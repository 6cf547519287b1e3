"""The benchmark program: ``python -m celviewer.bench``. Reads the command line, runs the
sections it names (``bench.sections`` and the section modules) and writes the report
(``bench.summary``) after each one.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from celviewer.bench import (
    antialias,
    batches,
    helmet,
    interaction,
    look_cost,
    meshes,
    mtoon_cost,
    preparation,
    shadow_cost,
    window_loads,
)
from celviewer.bench.export import run_export
from celviewer.bench.f3d_compare import f3d_version
from celviewer.bench.lines import run_section as run_lines
from celviewer.bench.machine import machine_info
from celviewer.bench.materials import run_materials
from celviewer.bench.meshes import MeshCache
from celviewer.bench.plan import (
    DEFAULT_RESOLUTIONS,
    DEFAULT_SIZES,
    FORMATS,
    QUICK_SIZES,
    SECTIONS,
    TARGET_SIZE,
    BenchConfig,
)
from celviewer.bench.sections import (
    Progress,
    Results,
    run_edits,
    run_f3d,
    run_files,
    run_frames,
    run_huge,
    run_targets,
    run_why,
)
from celviewer.bench.summary import format_report
from celviewer.core.render.offscreen import create_context
from celviewer.options import parse_size


def _list_of(parse: Callable[[str], Any]) -> Callable[[str], list[Any]]:
    def parse_list(text: str) -> list[Any]:
        try:
            return [parse(part) for part in text.split(",") if part.strip()]
        except ValueError as error:
            raise argparse.ArgumentTypeError(str(error)) from None

    return parse_list


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m celviewer.bench",
        description="Benchmark celviewer's renderer and loader against a plain one-pass draw, "
                    "trimesh.load and f3d. Prints a table and writes it to --out.")
    parser.add_argument("--quick", action="store_true",
                        help=f"about a minute: sizes {QUICK_SIZES}, one resolution, no target "
                             "size, no real models")
    parser.add_argument("--sizes", type=_list_of(meshes.parse_count), default=None,
                        metavar="LIST", help=f"generated mesh sizes in triangles "
                                             f"(default {DEFAULT_SIZES})")
    parser.add_argument("--resolutions", type=_list_of(parse_size), default=None,
                        metavar="LIST", help=f"frame sizes (default {DEFAULT_RESOLUTIONS}); "
                                             "large meshes use the first only")
    parser.add_argument("--target-size", type=meshes.parse_count, default=None, metavar="N",
                        help=f"triangles of the mesh the targets are checked on "
                             f"(default {TARGET_SIZE}; not in --quick)")
    parser.add_argument("--frames", type=int, default=20, help="frames per median (default 20)")
    parser.add_argument("--formats", type=_list_of(str), default=None, metavar="LIST",
                        help=f"file formats of the files section (default {','.join(FORMATS)})")
    parser.add_argument("--out", default="bench-results.txt", metavar="FILE",
                        help="where to write the report (default bench-results.txt)")
    parser.add_argument("--only", type=_list_of(str), default=None, metavar="LIST",
                        help=f"run only these sections: {','.join(SECTIONS)},huge,interaction "
                        "(the window under Xvfb: orbit, idle CPU, AA, first picture, Flight "
                        "Helmet),"
                        "helmet (Flight Helmet alone: textured frames, the window's orbit and "
                        "light drag),aa "
                        "(window anti-aliasing: frame cost against f3d, pictures against "
                        "MSAA 4 and 16 samples),look (the look terms' frame cost, CPU time),"
                        "mtoon (each MToon term's frame cost, CPU time),"
                        "shadows (a cast shadow's frame cost and a light drag's, CPU time),"
                        "window-loads (the window loading 4M and 10M triangles),memory (10M "
                        "triangles' peak memory in celviewer render; also with --huge),batches "
                        "(--jobs 2 against --dask local:2 on 200 small meshes, and the "
                        "engines' cost per task)")
    parser.add_argument("--variants", type=_list_of(str), metavar="LIST", help="frame columns")
    parser.add_argument("--huge", action="store_true",
                        help="also load and render a 10M-triangle sphere once")
    parser.add_argument("--all", action="store_true",
                        help="every variant at every size and resolution (hours on llvmpipe)")
    parser.add_argument("--no-f3d", dest="f3d", action="store_false",
                        help="skip the f3d comparison even if f3d is installed")
    parser.add_argument("--models", type=Path, default=meshes.SHARED_MESHES, metavar="DIR",
                        help="folder of real models (skipped when absent)")
    parser.add_argument("--cache", type=Path,
                        default=Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
                        / "celviewer-bench", metavar="DIR",
                        help="where generated mesh files are kept between runs")
    return parser


def config_from(args: argparse.Namespace, sections: set[str]) -> BenchConfig:
    """The run's settings from the parsed command line (``sections``: those it runs)."""
    quick: bool = args.quick
    sizes = args.sizes or _list_of(meshes.parse_count)(QUICK_SIZES if quick else DEFAULT_SIZES)
    resolutions = args.resolutions or [parse_size(s) for s in (
        ["1280x720"] if quick else DEFAULT_RESOLUTIONS.split(","))]
    return BenchConfig(
        sizes=sizes, resolutions=resolutions,
        target_size=args.target_size or meshes.parse_count(TARGET_SIZE),
        cache=args.cache, models=args.models, frames=args.frames, quick=quick,
        tier="all" if args.all else ("quick" if quick else "default"),
        real=[] if quick else meshes.real_models(args.models),
        f3d=args.f3d and f3d_version() is not None, run_targets="targets" in sections,
        variants=args.variants, formats=tuple(args.formats or FORMATS))


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    sections = set(args.only or SECTIONS)
    huge = args.huge or "huge" in sections
    unknown = sections - {*SECTIONS, "huge", "interaction", "aa", "look", "mtoon", "shadows",
                          "window-loads", "memory", "helmet", "batches"}
    if unknown:
        print(f"celviewer.bench: unknown section {sorted(unknown)[0]!r}", file=sys.stderr)
        return 2
    if args.quick and args.target_size is None:
        sections.discard("targets")
    config = config_from(args, sections)
    if not config.f3d:  # these measure against f3d
        sections -= {"f3d", "prepare", "startup", "export-frame"}

    say = Progress()
    ctx = create_context()
    results = Results(machine=machine_info(ctx))
    cache = MeshCache(config.cache)

    def export() -> None:
        results.export = run_export(ctx, config, say)

    def interaction_section() -> None:
        results.interaction = interaction.run_section(ctx, cache, config, say)

    steps: list[tuple[str, Callable[[], object]]] = [
        ("frames", lambda: run_frames(ctx, cache, config, results, say)),
        ("targets", lambda: run_targets(ctx, cache, config, results, say)),
        ("why", lambda: run_why(ctx, cache, config, results, say)),
        ("edits", lambda: run_edits(ctx, cache, config, results, say)),
        ("files", lambda: run_files(cache, config, results, say)),
        ("f3d", lambda: run_f3d(ctx, cache, config, results, say)),
        ("lines", lambda: results.lines.extend(run_lines(ctx, cache, config, say))),
        ("materials", lambda: results.materials.extend(run_materials(ctx, config, say))),
        ("export", export),
        ("interaction", interaction_section),
        ("helmet", lambda: results.interaction.extend(
            [] if "interaction" in sections else helmet.run_rows(ctx, config.frames, say))),
        ("aa", lambda: results.interaction.extend(
            antialias.run_section(ctx, cache, config, say))),
        ("look", lambda: results.interaction.extend(
            look_cost.run_section(ctx, cache, config, say))),
        ("mtoon", lambda: results.interaction.extend(
            mtoon_cost.run_section(ctx, cache, config, say))),
        ("shadows", lambda: results.interaction.extend(
            shadow_cost.run_section(ctx, cache, config, say))),
        ("window-loads", lambda: results.interaction.extend(
            window_loads.run_section(MeshCache, say))),
        ("prepare", lambda: results.interaction.extend(
            preparation.run_prepare(ctx, cache, config, say))),
        ("startup", lambda: results.interaction.extend(
            preparation.run_startup(cache, config, say))),
        ("export-frame", lambda: results.interaction.extend(
            preparation.run_export_frame(ctx, cache, config, say))),
        ("batches", lambda: results.interaction.extend(batches.run_section(say))),
        ("huge", lambda: run_huge(ctx, cache, config, results, say)),
        ("memory", lambda: results.interaction.extend(preparation.run_memory(cache, say))),
    ]
    if huge:
        sections.update(("huge", "memory"))
    command = "python -m celviewer.bench" + ("" if argv is None and len(sys.argv) < 2 else
                                             " " + " ".join(sys.argv[1:] if argv is None
                                                            else argv))
    for name, step in steps:
        if name not in sections:
            continue
        started = time.perf_counter()
        try:
            step()
        except Exception as error:  # keep what the other sections measured
            results.errors.append(f"section {name} stopped: {type(error).__name__}: {error}")
            say(f"{name}: stopped ({error})")
        results.section_seconds[name] = time.perf_counter() - started
        # a partial report after every section: a crash late in a long run loses nothing
        Path(args.out).write_text(format_report(results, command.strip(), say.elapsed),
                                  encoding="utf-8")
    report = format_report(results, command.strip(), say.elapsed)
    print(report)
    Path(args.out).write_text(report, encoding="utf-8")
    say(f"wrote {args.out}")
    return 0
