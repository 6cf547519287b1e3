"""Every ``celviewer render`` line of the README runs as copied from the repository's root.

Each runs in a temporary folder that holds only links to ``assets/`` and ``tests/`` (what a
fresh clone has at its root besides the code: the VRM examples name the tests' VRM files), so
the outputs land there and a line naming a file the clone does not have fails.
"""

from __future__ import annotations

import re
import shlex

import pytest

from celviewer.cli import main

from paths import REPO

README = (REPO / "README.md").read_text(encoding="utf-8")


def render_lines() -> list[str]:
    """The README's ``celviewer render`` commands, continuation lines joined."""
    lines = []
    for block in re.findall(r"```sh\n(.*?)```", README, flags=re.DOTALL):
        for command in block.replace("\\\n", " ").splitlines():
            if re.match(r"\s*(\.venv/bin/)?celviewer render\b", command):
                lines.append(command.strip())
    return lines


def test_the_readme_has_render_examples():
    assert len(render_lines()) >= 3
    assert any("--session" in line for line in render_lines())


@pytest.mark.gl
@pytest.mark.parametrize("line", render_lines())
def test_readme_render_line_runs_from_the_repository_root(line, tmp_path, monkeypatch, capsys):
    for folder in ("assets", "tests"):
        (tmp_path / folder).symlink_to(REPO / folder)
    monkeypatch.chdir(tmp_path)
    words = shlex.split(line)
    assert words[0].endswith("celviewer") and words[1] == "render"
    code = main(words[1:])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    output = words[words.index("-o") + 1]
    # a {frame}, {stem} or {pass} pattern writes several files
    written = list(tmp_path.glob(output.replace("{frame}", "*").replace("{stem}", "*")
                                 .replace("{pass}", "*")))
    assert written and all(path.is_file() for path in written)
    # the examples need no warning (a Dask batch names its dashboard's address)
    said = [line for line in captured.err.splitlines()
            if not line.startswith("celviewer: the Dask dashboard is at ")]
    assert said == [], captured.err
