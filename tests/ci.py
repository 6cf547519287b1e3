"""What a test does when a tool it needs is missing: skip on a developer's machine, fail in CI.

``.ci/run`` sets ``CI=1``; any value but empty, ``0`` or ``false`` counts.
"""

from __future__ import annotations

import os
import shutil

import pytest


def in_ci() -> bool:
    return os.environ.get("CI", "").strip().lower() not in ("", "0", "false")


def require_tool(tool: str, package: str) -> None:
    """Fail (in CI) or skip (elsewhere) unless ``tool`` is on the PATH."""
    if shutil.which(tool) is None:
        if in_ci():
            pytest.fail(f"{tool} is not installed; .ci/run should have installed {package}")
        pytest.skip(f"{tool} is not installed (Debian package {package})")
