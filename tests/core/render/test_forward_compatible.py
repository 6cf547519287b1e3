"""Outline widths in the context a real window gets (forward-compatible core).

There ``glLineWidth(3)`` fails (NOTES), which is why outlines are quads from a
geometry shader. This test proves both halves: the window context really
refuses wide lines, and the outlines still have the requested width.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import trimesh

from xvfb import virtual_display


def test_outline_widths_are_exact_where_gl_line_width_fails(tmp_path):
    sphere = trimesh.creation.icosphere(subdivisions=5)
    mesh_path = tmp_path / "sphere.obj"
    sphere.export(mesh_path, include_normals=False)
    probe = Path(__file__).parent / "forward_compatible_probe.py"
    with virtual_display() as display:
        result = subprocess.run([sys.executable, str(probe), str(mesh_path)],
                                env={**os.environ, "DISPLAY": display},
                                capture_output=True, text=True, timeout=180)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert report["line_width_error"] == "GL_INVALID_VALUE"
    assert report["gl_error"] == "GL_NO_ERROR"
    for method, widths in report["runs"].items():
        for width, runs in widths.items():
            assert all(int(width) <= run <= int(width) + 1 for run in runs), (method, width, runs)
