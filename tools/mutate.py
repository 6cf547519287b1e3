"""Plant picture-level bugs one at a time in a copy of the project; report which tests catch each.

    python tools/mutate.py                 # every mutation, its listed tests
    python tools/mutate.py --list          # the mutations, without running anything
    python tools/mutate.py tone-darker     # some of them by name
    python tools/mutate.py --full          # every mutation against the whole suite (slow)
    python tools/mutate.py --markdown docs/mutations.md   # also write the report there

Each mutation is a (snippet, replacement) pair. The snippet is looked up in every file under
``celviewer/``: exactly one file must hold it, the expected number of times, or the script
stops (a snippet that matches nothing would be a mutation that tests nothing). No path is
written down, so the script survives modules moving between folders; snippets are shader
and formula lines, which a pure move leaves alone.

The working tree is never touched: the project (``celviewer/``, ``tests/``, ``assets/``,
``pyproject.toml``, ``README.md``, ``docs/``) is copied into a temporary folder, the copy is
mutated, and pytest runs there with ``PYTHONPATH`` pointing at it (subprocesses the tests
start inherit it). A control run of the unmutated copy comes first: a test that already
fails there cannot be said to catch anything. Not part of CI (minutes per mutation).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
COPIED = ("celviewer", "tests", "assets", "docs", "pyproject.toml", "README.md")
SOURCE_SUFFIXES = {".py", ".glsl", ".vert", ".frag", ".geom"}

#: Tests that look at pictures, at shades or at the light formulas: what each mutation runs.
PICTURE_TESTS = ("tests/core/render/test_golden.py", "tests/core/render/test_render_spec.py",
                 "tests/core/render/test_expectations.py", "tests/core/shading/test_lights.py",
                 "tests/core/shading/test_ramp.py", "tests/core/render/test_renderer_variants.py")


@dataclass(frozen=True)
class Mutation:
    name: str
    bug: str
    snippet: str
    replacement: str
    occurrences: int = 1
    tests: tuple[str, ...] = PICTURE_TESTS


MUTATIONS = [
    Mutation("light-sign", "directional light direction negated (per pixel)",
             "shade = combine_shades(shade, max(dot(normal, u_directional[i]), 0.0));",
             "shade = combine_shades(shade, max(dot(normal, -u_directional[i]), 0.0));"),
    Mutation("light-sign-vertex", "directional light direction negated (per vertex, CPU)",
             "np.matmul(normals, vector[:3].astype(normals.dtype), out=scratch)",
             "np.matmul(normals, -vector[:3].astype(normals.dtype), out=scratch)"),
    Mutation("tone-darker", "every lit tone 3% darker",
             "    albedo *= tone;\n", "    albedo *= tone * 0.97;\n"),
    Mutation("radius", "positional light radius 1.5 times too large (per pixel)",
             "if (dist > light.w) {", "if (dist > 1.5 * light.w) {"),
    Mutation("radius-vertex", "positional light radius 1.5 times too large (per vertex, CPU)",
             "shade[distance > radius] = 0.0\n    if len(near):",
             "shade[distance > 1.5 * radius] = 0.0\n    if len(near):"),
    Mutation("band-index", "ramp index floor(d*(N-1)) instead of min(floor(d*N), N-1)",
             "int(floor(clamp(shade, 0.0, 1.0) * float(count)))",
             "int(floor(clamp(shade, 0.0, 1.0) * float(count - 1)))"),
    Mutation("outline-width", "screen-space outline one pixel thinner than asked",
             "vec2 outer = outward * u_width;", "vec2 outer = outward * (u_width - 1.0);"),
    Mutation("boundary-silhouette", "silhouette outline not drawn along open boundaries",
             "    if (clip_n == clip_own_opposite) {\n        return !u_skip_open_edges;\n    }\n"
             "    return clip_n.w <= 0.0 || signed_area(a, n, b) <= 0.0;",
             "    if (clip_n == clip_own_opposite) {\n        return false;\n    }\n"
             "    return clip_n.w <= 0.0 || signed_area(a, n, b) <= 0.0;"),
    Mutation("boundary-backface", "back-face outline not drawn along open boundaries",
             "    if (clip_n == clip_own_opposite) {\n        return true;\n    }\n"
             "    return clip_n.w <= 0.0 || signed_area(a, n, b) > 0.0;",
             "    if (clip_n == clip_own_opposite) {\n        return false;\n    }\n"
             "    return clip_n.w <= 0.0 || signed_area(a, n, b) > 0.0;"),
    Mutation("texture-ignored", "textured mode samples one texel instead of the UVs",
             "albedo = texture(u_texture, material_uv()).rgb",
             "albedo = texture(u_texture, vec2(0.5, 0.5)).rgb", occurrences=2),
    Mutation("max-vs-sum", "lights summed where the brightest should win (per pixel)",
             "float combine_shades(float total, float shade) {\n#ifdef COMBINE_SUM\n"
             "    return total + shade;\n#else\n    return max(total, shade);",
             "float combine_shades(float total, float shade) {\n#ifdef COMBINE_SUM\n"
             "    return total + shade;\n#else\n    return total + shade;"),
    Mutation("outline-on-screen", "the outline dropped in the window's own frames only",
             "                self.renderer.render(target, settings, size, "
             "reduced=quality.reduced_mesh,\n",
             "                self.renderer.render(target, (lambda s: (setattr(s.outline, "
             "'enabled', False), s)[1])(settings.copy()), size, reduced=quality.reduced_mesh,\n",
             tests=("tests/app/test_window.py",)),
    Mutation("max-vs-sum-vertex", "lights summed where the brightest should win (per vertex, CPU)",
             "np.maximum(total, shade, out=total)", "np.add(total, shade, out=total)"),
]


class MutationError(RuntimeError):
    """A snippet that is missing, ambiguous or repeated an unexpected number of times."""


def source_files(root: Path) -> list[Path]:
    return sorted(path for path in (root / "celviewer").rglob("*")
                  if path.is_file() and path.suffix in SOURCE_SUFFIXES
                  and "__pycache__" not in path.parts)


def locate(root: Path, mutation: Mutation) -> Path:
    """The one file under ``root/celviewer`` that holds the snippet; loud when not exactly one."""
    holders = [path for path in source_files(root)
               if mutation.snippet in path.read_text(encoding="utf-8")]
    if len(holders) != 1:
        names = ", ".join(str(path.relative_to(root)) for path in holders) or "no file"
        raise MutationError(f"{mutation.name}: the snippet must be in exactly one file under "
                            f"celviewer/, found in {names}:\n{mutation.snippet}")
    count = holders[0].read_text(encoding="utf-8").count(mutation.snippet)
    if count != mutation.occurrences:
        raise MutationError(f"{mutation.name}: {holders[0].relative_to(root)} holds the snippet "
                            f"{count} times, expected {mutation.occurrences}")
    return holders[0]


def apply(root: Path, mutation: Mutation) -> Path:
    path = locate(root, mutation)
    text = path.read_text(encoding="utf-8")
    path.write_text(text.replace(mutation.snippet, mutation.replacement), encoding="utf-8")
    return path


def copy_project(destination: Path) -> Path:
    ignore = shutil.ignore_patterns("__pycache__", "output", "*.actual.png", "*.diff.png",
                                    ".pytest_cache", "*.egg-info")
    for name in COPIED:
        source = REPO / name
        if source.is_dir():
            shutil.copytree(source, destination / name, ignore=ignore)
        elif source.exists():
            shutil.copy2(source, destination / name)
    return destination


def run_tests(root: Path, tests: tuple[str, ...]) -> tuple[set[str], set[str], float]:
    """Run ``tests`` in the copy at ``root``; returns (failed test ids, all test ids, seconds)."""
    report = root / "report.xml"
    env = {**os.environ, "PYTHONPATH": str(root), "CI": os.environ.get("CI", "1")}
    env.pop("CELVIEWER_UPDATE_BASELINES", None)
    start = time.monotonic()
    subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                    f"--junitxml={report}", *tests],
                   cwd=root, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   check=False)
    seconds = time.monotonic() - start
    if not report.exists():
        raise RuntimeError(f"pytest wrote no report in {root}")
    failed, every = set(), set()
    for case in ElementTree.parse(report).getroot().iter("testcase"):
        test_id = f"{case.get('classname', '').rsplit('.', 1)[-1]}::{case.get('name')}"
        every.add(test_id)
        if case.find("failure") is not None or case.find("error") is not None:
            failed.add(test_id)
    report.unlink()
    return failed, every, seconds


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="mutations to run (default: all)")
    parser.add_argument("--list", action="store_true", help="list the mutations and stop")
    parser.add_argument("--full", action="store_true", help="run the whole suite for each")
    parser.add_argument("--markdown", type=Path, help="write the report to this file too")
    args = parser.parse_args(argv)
    chosen = [m for m in MUTATIONS if not args.names or m.name in args.names]
    unknown = set(args.names) - {m.name for m in MUTATIONS}
    if unknown:
        parser.error(f"unknown mutations: {', '.join(sorted(unknown))}")
    for mutation in chosen:  # every snippet is checked before anything runs
        locate(REPO, mutation)
    if args.list:
        for mutation in chosen:
            print(f"{mutation.name:22s} {locate(REPO, mutation).relative_to(REPO)}: {mutation.bug}")
        return 0

    lines: list[str] = []
    uncaught: list[str] = []
    with tempfile.TemporaryDirectory(prefix="celviewer-mutate-") as temp:
        control = copy_project(Path(temp) / "control")
        selections = sorted({t for m in chosen for t in (("tests",) if args.full else m.tests)})
        already, _, seconds = run_tests(control, tuple(selections))
        print(f"control run ({seconds:.0f} s): {len(already)} tests fail without a mutation",
              flush=True)
        for test_id in sorted(already):
            print(f"    {test_id}")
        for mutation in chosen:
            root = copy_project(Path(temp) / mutation.name)
            path = apply(root, mutation)
            failed, every, seconds = run_tests(root, ("tests",) if args.full else mutation.tests)
            caught = sorted(failed - already)
            shutil.rmtree(root)
            verdict = f"CAUGHT by {len(caught)} of {len(every)}" if caught else "NOT CAUGHT"
            print(f"{mutation.name} ({path.relative_to(root)}, {seconds:.0f} s): {verdict}",
                  flush=True)
            for test_id in caught:
                print(f"    {test_id}")
            if not caught:
                uncaught.append(mutation.name)
            ran = "the whole suite" if args.full else ", ".join(
                f"`{Path(t).stem}`" for t in mutation.tests)
            lines.append(f"| `{mutation.name}` | {mutation.bug} | `{path.relative_to(root)}` | "
                         f"{ran} | {len(caught)} of {len(every)} | "
                         + "<br>".join(f"`{t}`" for t in caught) + " |")
    if args.markdown:
        write_markdown(args.markdown, lines, already, uncaught)
    print("every mutation was caught" if not uncaught else f"not caught: {', '.join(uncaught)}")
    return 1 if uncaught else 0


def write_markdown(path: Path, rows: list[str], already: set[str], uncaught: list[str]) -> None:
    commit = subprocess.run(["git", "-C", str(REPO), "describe", "--always", "--dirty"],
                            capture_output=True, text=True, check=False).stdout.strip()
    verdict = ("Every mutation was caught." if not uncaught
               else "Not caught: " + ", ".join(f"`{name}`" for name in uncaught) + ".")
    text = [
        "# Mutation run",
        "",
        "`python tools/mutate.py --markdown docs/mutations.md` plants each bug below in a",
        "temporary copy of the project, one at a time, and runs the test files listed beside it",
        "against that copy. A mutation is caught when at least one test fails that passes in the",
        "unmutated control run.",
        "",
        f"Last run: {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} at `{commit}`; "
        f"{len(already)} tests failed in the control run. {verdict}",
        "",
        "| mutation | bug | file it landed in | tests run | tests failing | which |",
        "|---|---|---|---|---|---|",
        *rows,
        "",
    ]
    path.write_text("\n".join(text), encoding="utf-8")


if __name__ == "__main__":
    sys.exit(main())
