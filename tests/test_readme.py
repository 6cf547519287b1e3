"""The README documents what the program really does."""

from __future__ import annotations

import re
from pathlib import Path

from celviewer.app.actions import shortcut_help
from celviewer.app.viewport.input import MOUSE_HELP
from celviewer.core.shading.ramp import preset_names
from celviewer.options import cli_options

README = (Path(__file__).parent.parent / "README.md").read_text(encoding="utf-8")


def _plain(text: str) -> str:
    return text.replace("`", "").replace("\\|", "|")


def test_every_shortcut_is_in_the_readme_table():
    rows = {_plain(row) for row in re.findall(r"^\| .* \|$", README, flags=re.MULTILINE)}
    for keys, action in [*shortcut_help(), *MOUSE_HELP]:
        assert f"| {keys} | {action} |" in rows, (keys, action)


def test_every_ramp_preset_is_named_in_the_readme():
    for name in preset_names():
        assert f"`{name}`" in README, name


def test_readme_pictures_exist():
    for picture in re.findall(r"\((screenshots/[^)]+\.png)\)", README):
        assert (Path(__file__).parent.parent / picture).is_file(), picture


def test_main_export_flags_are_documented():
    documented = {option.flag for option in cli_options() if f"`{option.flag}" in README}
    for flag in ("--size", "--mode", "--texture", "--ramp", "--outline", "--combine",
                 "--lighting", "--msaa", "--background"):
        assert flag in documented, flag
    for flag in ("--light", "--view", "--session", "--force", "--band-softness", "--jobs",
                 "--dask", "--dask-return-bytes", "--task-timeout", "--dask-meshes-per-task",
                 "--manifest",
                 "--skip-existing", "--shard"):
        assert f"`{flag}" in README, flag
