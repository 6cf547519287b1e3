"""The README's turntable example runs as copied from the repository's root."""

from __future__ import annotations

import re
import shlex

from PIL import Image

from celviewer.cli import main

from paths import REPO


def test_the_readme_turntable_example_runs(tmp_path, monkeypatch, capsys):
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    line = next(match for match in re.findall(r"^\.venv/bin/celviewer render .*$", readme,
                                              flags=re.MULTILINE) if "assets/" in match
                and "--turntable" in match)
    argv = shlex.split(line)[1:]
    out = tmp_path / argv[argv.index("-o") + 1]
    argv[argv.index("-o") + 1] = str(out)
    monkeypatch.chdir(REPO)
    # smaller than in the README, to keep the test fast; the last --size wins
    assert main([*argv, "--size", "80x60", "--msaa", "0"]) == 0, capsys.readouterr().err
    image = Image.open(out)
    assert image.n_frames == int(argv[argv.index("--turntable") + 1])
    assert image.size == (80, 60)
