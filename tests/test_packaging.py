"""The wheel: what `pip install .` (not editable) puts on a machine must run on its own.

A real wheel is built from this checkout, installed into a fresh virtual environment and
asked to render the bundled default scene from an empty folder, where nothing of the
repository can be found by accident.
"""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
import tomllib
from PIL import Image

REPO = Path(__file__).resolve().parent.parent


def _listed_packages() -> set[str]:
    config = tomllib.loads((REPO / "pyproject.toml").read_text())
    return set(config["tool"]["setuptools"]["packages"])


def test_every_package_folder_is_listed_in_pyproject():
    """pyproject lists its packages (the assets folder is mapped into one), so a new
    package folder must be added there or the wheel silently lacks it."""
    found = {".".join(path.parent.relative_to(REPO).parts)
             for path in (REPO / "celviewer").rglob("__init__.py")}
    asset_folders = {"celviewer.assets", *(
        "celviewer.assets." + ".".join(p.relative_to(REPO / "assets").parts)
        for p in (REPO / "assets").rglob("*") if p.is_dir())}
    assert _listed_packages() == found | asset_folders


@pytest.fixture(scope="module")
def installed_wheel(tmp_path_factory) -> tuple[Path, Path]:
    """(the wheel, the fresh environment's celviewer command)."""
    root = tmp_path_factory.mktemp("wheel")
    pip_env = {**os.environ, "PIP_DISABLE_PIP_VERSION_CHECK": "1"}
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w",
                    str(root / "dist"), str(REPO)], check=True, env=pip_env)
    (wheel,) = (root / "dist").glob("celviewer-*.whl")
    venv = root / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    subprocess.run([str(venv / "bin" / "pip"), "install", "-q", str(wheel)], check=True,
                   env=pip_env)
    return wheel, venv / "bin" / "celviewer"


def test_the_wheel_carries_every_shader_and_asset(installed_wheel):
    wheel, _ = installed_wheel
    names = set(zipfile.ZipFile(wheel).namelist())
    shaders = {str(p.relative_to(REPO)) for suffix in ("glsl", "vert", "frag", "geom")
               for p in (REPO / "celviewer").rglob(f"*.{suffix}")}
    assets = {"celviewer/" + str(p.relative_to(REPO))
              for p in (REPO / "assets").rglob("*") if p.is_file()}
    assert shaders and assets
    assert shaders - names == set()
    assert assets - names == set()


def test_the_installed_wheel_renders_the_default_scene_from_an_empty_folder(installed_wheel,
                                                                             tmp_path):
    _, celviewer = installed_wheel
    empty = tmp_path / "empty"
    empty.mkdir()
    env = {key: value for key, value in os.environ.items() if key != "PYTHONPATH"}
    result = subprocess.run([str(celviewer), "render", "-o", "x.png", "--size", "160x120",
                             "--msaa", "0"], cwd=empty, env=env, capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    image = np.asarray(Image.open(empty / "x.png").convert("RGB"))
    assert image.shape == (120, 160, 3)
    # the textured cow on the grey background: many colours, not an empty frame
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 50
