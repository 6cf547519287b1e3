"""Every ``celviewer export --to TARGET`` command the README shows runs as copied (from a folder
holding the repository's ``assets`` and ``tests``), one per target at least; what it writes is
the target's (a script Python reads, a page with its module, a GLB or VRM celviewer opens)."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest
from test_threejs import three_package

from celviewer.cli import main
from celviewer.core.io import read_mesh

from paths import REPO

README = (REPO / "README.md").read_text(encoding="utf-8")
COMMANDS = re.findall(r"^\.venv/bin/celviewer export --to \S+ .*$", README, flags=re.MULTILINE)


def test_the_readme_shows_one_export_command_per_target() -> None:
    from celviewer.export.targets import TARGETS

    shown = {shlex.split(line)[3] for line in COMMANDS}
    assert shown == set(TARGETS), (shown, set(TARGETS))


@pytest.mark.parametrize("line", COMMANDS, ids=lambda line: shlex.split(line)[3])
def test_the_readme_export_command_runs_as_copied(line: str, tmp_path: Path,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    argv = shlex.split(line)[1:]
    target = argv[2]
    if target == "threejs":
        monkeypatch.setenv("CELVIEWER_THREE", str(three_package()))
    for folder in ("assets", "tests"):
        (tmp_path / folder).symlink_to(REPO / folder)
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 0
    out = tmp_path / argv[argv.index("-o") + 1]
    if target == "blender":
        compile(out.read_text(), str(out), "exec")
    elif target == "threejs":
        assert out.with_suffix(".js").is_file() and (tmp_path / "three").is_dir()
    else:
        looks = [material.file_look for material in read_mesh(out).materials]
        assert any(look is not None for look in looks)  # an MToon look it opens in
