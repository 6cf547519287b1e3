"""Before and after in one run: this checkout's renderer against a git revision's.

``python -m celviewer.bench.compare REV`` exports ``celviewer/`` at REV (``git
archive``) into a temporary folder as the package ``celviewer_before``, builds the
same generated meshes with each version's own loader, and draws both renderers and
the plain one-pass draw in the same interleaved rounds on one context. On a noisy
machine only ratios measured together mean anything; this puts "before" and
"after" in the same rounds.
"""

from __future__ import annotations

import argparse
import importlib
import re
import subprocess
import sys
import tarfile
import tempfile
from collections.abc import Callable
from functools import partial
from io import BytesIO
from pathlib import Path
from types import ModuleType
from typing import Any

from celviewer.bench import meshes
from celviewer.bench.baseline import PlainDraw
from celviewer.bench.report import ms, ratio, size_text, table
from celviewer.bench.timing import Rounds
from celviewer.core.render.offscreen import OffscreenTarget, create_context
from celviewer.core.render.renderer import Renderer
from celviewer.options import parse_size

BEFORE = "celviewer_before"
_PACKAGE = re.compile(r"\bcelviewer(?=[.\s])")


def export_revision(revision: str, folder: Path) -> str:
    """``celviewer/`` at ``revision`` as the package :data:`BEFORE` under ``folder``;
    returns the revision's short hash."""
    root = Path(__file__).resolve().parents[2]

    def git(*args: str) -> bytes:
        done = subprocess.run(["git", "-C", str(root), *args], capture_output=True, check=False)
        if done.returncode != 0:
            raise SystemExit(f"compare: git {' '.join(args)} failed: "
                             f"{done.stderr.decode(errors='replace').strip()}")
        return done.stdout

    short = git("rev-parse", "--short", revision).decode().strip()
    with tarfile.open(fileobj=BytesIO(git("archive", revision, "celviewer")), mode="r") as tar:
        tar.extractall(folder, filter="data")
    package = folder / BEFORE
    (folder / "celviewer").rename(package)
    for path in package.rglob("*.py"):
        path.write_text(_PACKAGE.sub(BEFORE, path.read_text(encoding="utf-8")), encoding="utf-8")
    return short


#: How a configuration changes default settings: ``configure(settings, Light)``, with the
#: ``Settings`` and ``Light`` of either version (so of no one type).
Configure = Callable[[Any, Any], None]


def _edits(edits: dict[str, object]) -> Configure:
    """A configuration that sets each ``"section.name"`` to its value."""
    def configure(settings: Any, light: Any) -> None:
        for path, value in edits.items():
            section, name = path.split(".")
            setattr(getattr(settings, section), name, value)

    return configure


def _eight_lights(settings: Any, light: Any) -> None:
    settings.lights = [light(vector=(0.45 + 0.1 * k, 0.55, 0.7 - 0.1 * k)) for k in range(8)]


#: Configuration name -> how it changes default settings.
CONFIGURATIONS: dict[str, Configure] = {
    "flat": _edits({"shading.mode": "flat"}),
    "cel fill": _edits({}),
    "cel + backface": _edits({"outline.enabled": True, "outline.method": "backface"}),
    "cel + silhouette": _edits({"outline.enabled": True, "outline.method": "silhouette"}),
    "8 lights": _eight_lights,
    # the camera turns half a degree every frame, as while orbiting: view-dependent work
    # (the outline's candidate faces) is redone each frame
    "cel + silhouette, orbiting": _edits({"outline.enabled": True,
                                          "outline.method": "silhouette"}),
    # the look terms (issue 10's frame row): highlight, rim and shade colour, as bench/frames.py
    "cel + look": _edits({"highlight.size": 0.03, "rim.width": 0.25,
                          "shading.shade_color": (0.55, 0.45, 0.7, 1.0)}),
}
#: (configuration, what it is measured against) pairs reported as ratios of their own.
RATIOS = (("cel + look", "cel fill"),)
ORBITING = "orbiting"


def settings_for(module: Any, name: str, msaa: int) -> Any:
    settings = module.Settings()
    settings.view.msaa = msaa
    settings.outline.enabled = False
    settings.outline.width = 3.0
    settings.lights = [module.Light(vector=(0.45, 0.55, 0.7))]
    CONFIGURATIONS[name](settings, module.Light)
    return settings


def _import_first(*names: str) -> ModuleType:
    """The first of these modules that the exported revision has (the renderer moved)."""
    for name in names[:-1]:
        try:
            return importlib.import_module(name)
        except ModuleNotFoundError:
            continue
    return importlib.import_module(names[-1])


def _settings_module(package: str) -> Any:
    """The settings tree of an exported revision: ``options`` now, ``settings`` before."""
    try:
        return importlib.import_module(f"{package}.options")
    except ModuleNotFoundError:
        return importlib.import_module(f"{package}.settings")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m celviewer.bench.compare",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("revision", help="the git revision to compare with (e.g. HEAD~3)")
    parser.add_argument("--sizes", default="10k,1.3m", help="sphere sizes in triangles")
    parser.add_argument("--msaa", default="4,0", help="sample counts")
    parser.add_argument("--size", default="1280x720", help="frame size")
    parser.add_argument("--frames", type=int, default=10, help="frames per median")
    parser.add_argument("--configs", default=",".join(CONFIGURATIONS),
                        help="configurations to draw, comma-separated (default: all)")
    args = parser.parse_args(argv)
    configs = [name.strip() for name in args.configs.split(",")]
    unknown = [name for name in configs if name not in CONFIGURATIONS]
    if unknown:
        parser.error(f"unknown configuration {unknown[0]!r}; known: {', '.join(CONFIGURATIONS)}")
    frame_size = parse_size(args.size)
    with tempfile.TemporaryDirectory(prefix="celviewer-compare-") as folder:
        short = export_revision(args.revision, Path(folder))
        sys.path.insert(0, folder)
        old_settings = _settings_module(BEFORE)
        old_renderer = _import_first(f"{BEFORE}.core.render.renderer", f"{BEFORE}.core.renderer")
        old_meshes = importlib.import_module(f"{BEFORE}.bench.meshes")
        new_settings = importlib.import_module("celviewer.options")
        ctx = create_context()
        target = OffscreenTarget(ctx, frame_size)
        rows, notes = [], []
        for count in (meshes.parse_count(text) for text in args.sizes.split(",")):
            generated = meshes.uv_sphere(count)
            new_mesh = meshes.render_mesh(generated)
            old_mesh = old_meshes.render_mesh(old_meshes.uv_sphere(count))
            after, before = Renderer(ctx), old_renderer.Renderer(ctx)
            after.set_mesh(new_mesh)
            before.set_mesh(old_mesh)
            plain = PlainDraw(ctx, new_mesh)
            for msaa in (int(text) for text in args.msaa.split(",")):
                print(f"sphere-{meshes.format_count(count)}, MSAA {msaa} ...", file=sys.stderr)
                rounds = Rounds(ctx)
                plain_settings = settings_for(new_settings, "cel fill", msaa)
                rounds.add("plain", partial(plain.render, target.framebuffer, plain_settings,
                                            frame_size), args.frames)
                for name in configs:
                    for label, renderer, module in (("before", before, old_settings),
                                                    ("after", after, new_settings)):
                        settings = settings_for(module, name, msaa)

                        def draw(r: Any = renderer, s: Any = settings,
                                 turn: bool = ORBITING in name) -> None:
                            if turn:
                                s.camera.azimuth = (s.camera.azimuth + 0.5) % 360.0
                            r.render(target.framebuffer, s, frame_size)

                        rounds.add(f"{label}: {name}", draw, args.frames)
                series = rounds.run()
                base = series["plain"].median
                for name in configs:
                    old, new = series[f"before: {name}"].median, series[f"after: {name}"].median
                    rows.append([f"sphere-{meshes.format_count(count)}", msaa, name, ms(base),
                                 ratio(old / base), ratio(new / base), ratio(new / old)])
                for name, against in RATIOS:
                    if name in configs and against in configs:
                        pair = [series[f"{label}: {n}"].median for label in ("before", "after")
                                for n in (name, against)]
                        notes.append(f"sphere-{meshes.format_count(count)}, MSAA {msaa}: "
                                     f"{name} / {against}: before {ratio(pair[0] / pair[1])}, "
                                     f"after {ratio(pair[2] / pair[3])}")
            plain.release()
            before.release()
            after.release()
        target.release()
    head = subprocess.run(["git", "-C", str(Path(__file__).resolve().parents[2]), "rev-parse",
                           "--short", "HEAD"], capture_output=True, text=True, check=False)
    print(f"Before: {short}; after: this checkout (HEAD {head.stdout.strip()}); "
          f"{size_text(frame_size)}, medians of {args.frames} interleaved frames.\n")
    print(table(["mesh", "MSAA", "frame", "plain ms", "before / plain", "after / plain",
                 "after / before"], rows))
    if notes:
        print("\n" + "\n".join(notes))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
