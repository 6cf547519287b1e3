"""``celviewer export --to TARGET MESH -o OUT``: a look written for another program, by the
target's row in ``export.targets.TARGETS`` (vrm and gltf: the look onto the file's own
materials). The look is the settings flags' (``--session``, ``--look``, ``--material``...)
over the look the file opens in."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from collections.abc import Sequence
from pathlib import Path

from celviewer.cli_flags import Parser
from celviewer.cli_settings import (
    add_settings_flags,
    given_options,
    opening_of,
    resolve_settings,
)
from celviewer.core.errors import CelviewerError, clean_message


def build_export_parser() -> argparse.ArgumentParser:
    from celviewer.export.targets import TARGETS

    parser = Parser(prog="celviewer export",
                    description="Write a look for another program: "
                                + "; ".join(f"{t.name}: {t.help}" for t in TARGETS.values()))
    parser.add_argument("--to", required=True, choices=list(TARGETS), metavar="TARGET",
                        help=f"what to write: {', '.join(TARGETS)}")
    parser.add_argument("mesh", help="the mesh file whose look is written (vrm, gltf: a .vrm "
                                     "or .glb; blender, threejs: any mesh celviewer "
                                     "opens)")
    parser.add_argument("-o", "--output", required=True, metavar="OUT", help="file to write")
    parser.add_argument("--force", action="store_true", help="overwrite OUT if it exists")
    add_settings_flags(parser)
    return parser


def run_export(argv: Sequence[str]) -> int:
    from celviewer.core.io import read_mesh
    from celviewer.core.io.opening import opening_look
    from celviewer.export.targets import TARGETS, ExportRequest
    from celviewer.options import Settings

    args = build_export_parser().parse_args(argv)
    target = TARGETS[args.to]
    output = Path(args.output)
    if output.suffix.lower() not in target.suffixes:
        raise CelviewerError(output.name or str(output), f"cannot be written by --to {args.to}"
                             f"; it writes {' or '.join(target.suffixes)} files")
    warnings: list[str] = []
    size = args.opt_export_size  # frame the camera as ``celviewer render`` does
    settings = resolve_settings(args, aspect=(size[0] / size[1]) if size else 4 / 3,
                                warnings=warnings)
    mesh = read_mesh(args.mesh, settings.mesh.texture)  # a --texture as render takes it
    given = given_options(args)
    opened = opening_look(Settings(), mesh)
    if given is not None:
        settings = opening_look(settings, mesh, given)
    # the look is opened above: the first view adds only the framing and the key light
    framing = dataclasses.replace(opening_of(args), given=None)
    request = ExportRequest(Path(args.mesh), output, settings, opened, mesh, args.force,
                            framing)
    problem = target.refuses(request)
    if problem:
        raise CelviewerError(Path(args.mesh).name, problem)
    warnings += target.write(request)
    for warning in dict.fromkeys(warnings):
        print(clean_message(f"celviewer: {warning}"), file=sys.stderr)
    print(clean_message(f"wrote {output}"))
    return 0
