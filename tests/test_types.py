"""mypy passes on the package, configured in pyproject.toml: every check of ``--strict`` on
``celviewer.options`` and ``celviewer.core``, mypy's defaults elsewhere.

mypy keeps its cache in ``.mypy_cache/`` (git ignores it), so a run after a small change
takes a second or two; a first run about half a minute.
"""

from __future__ import annotations

import subprocess
import sys

import tomllib
from mypy.main import define_options
from mypy.options import PER_MODULE_OPTIONS

from paths import REPO

STRICT_MODULES = {"celviewer.options", "celviewer.options.*", "celviewer.core",
                  "celviewer.core.*"}


def _config() -> dict:
    return tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["mypy"]


def test_mypy_passes() -> None:
    done = subprocess.run([sys.executable, "-m", "mypy", "--config-file", "pyproject.toml"],
                          cwd=REPO, capture_output=True, text=True, timeout=900, check=False)
    assert done.returncode == 0, f"mypy found problems:\n{done.stdout}{done.stderr}"


def test_the_strict_layers_get_every_check_of_strict() -> None:
    """mypy's per-module ``strict = true`` would turn every module strict (python/mypy#11401),
    so the override lists the flags; a mypy that adds a check to ``--strict`` fails here."""
    config = _config()
    overrides = [o for o in config.get("overrides", []) if set(o["module"]) & STRICT_MODULES]
    assert len(overrides) == 1 and set(overrides[0]["module"]) == STRICT_MODULES, overrides
    strict = overrides[0]
    _, _, assignments = define_options()
    missing = [(name, value) for name, value in assignments
               if strict.get(name, config.get(name)) != value]
    assert not missing, f"the strict layers lack these checks of --strict: {missing}"
    # the flags that hold for one module only where mypy allows that; else they are global
    assert set(strict) - {"module"} <= PER_MODULE_OPTIONS
