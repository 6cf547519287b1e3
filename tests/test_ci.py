"""A missing tool skips a test on a developer's machine and fails it in CI."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest
from ci import in_ci, require_tool

REPO = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize("value, expected", [("", False), ("0", False), ("false", False),
                                             ("1", True), ("true", True)])
def test_ci_variable(monkeypatch, value, expected):
    monkeypatch.setenv("CI", value)
    assert in_ci() is expected


def test_a_missing_tool_fails_in_ci(monkeypatch):
    monkeypatch.setenv("CI", "1")
    monkeypatch.setenv("PATH", "/nonexistent")
    with pytest.raises(pytest.fail.Exception, match="Xvfb is not installed"):
        require_tool("Xvfb", "xvfb")


def test_a_missing_tool_skips_elsewhere(monkeypatch):
    monkeypatch.delenv("CI", raising=False)
    monkeypatch.setenv("PATH", "/nonexistent")
    with pytest.raises(pytest.skip.Exception):
        require_tool("Xvfb", "xvfb")


def test_ci_run_sets_ci_before_the_tests():
    script = (REPO / ".ci" / "run").read_text(encoding="utf-8")
    assert "export CI=1" in script
    assert script.index("export CI=1") < script.index("python -m pytest")


def test_ci_run_stops_when_a_tool_is_still_missing(tmp_path):
    """The check after the install: with Xvfb absent from PATH the script exits non-zero
    before any test runs (dpkg says the packages are there, so nothing is installed)."""
    fake = tmp_path / "bin"
    fake.mkdir()
    for tool in ("dpkg", "xdotool", "import", "python3"):
        (fake / tool).write_text("#!/bin/sh\nexit 0\n")
        (fake / tool).chmod(0o755)
    (fake / "dirname").symlink_to(shutil.which("dirname"))  # the script finds its folder
    result = subprocess.run(["/bin/bash", str(REPO / ".ci" / "run")], capture_output=True,
                            text=True, env={**os.environ, "PATH": str(fake)}, timeout=30)
    assert result.returncode != 0
    assert "Xvfb is missing" in result.stderr
