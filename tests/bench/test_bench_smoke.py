"""The benchmark runs: every offscreen section of ``python -m celviewer.bench`` on tiny meshes
at a tiny size, so a change that breaks the bench fails here. The numbers are never checked
(speed is the bench's business, not the suite's); that each section measured something is.

The sections left out need what the suite does not install: f3d (the f3d, aa and interaction
sections, the bench extra) or minutes of windows (window-loads, 4M and 10M triangles) or of
whole batches (batches: nine renders of 200 meshes and a Dask cluster started three times).
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.gl

#: Each section run, and a heading its part of the report has.
SECTIONS = {
    "frames": "## Frame time, ratio to the plain one-pass draw",
    "targets": "## Target frame against the plain draw",
    "why": "## Why: the target frame in pieces",
    "edits": "## Edits",
    "files": "## File to first frame",
    "lines": "## Line types",
    "materials": "## Materials",
    "export": "## Turntable frames",
    "look": "## Look terms",
    "mtoon": "## MToon terms",
    "shadows": "## Cast shadows",
}


def test_every_offscreen_section_runs_and_reports(tmp_path: Path, meshes_dir: Path) -> None:
    models = tmp_path / "models"  # one small real model: the export section's turntable
    models.mkdir()
    for name in ("spot.obj", "spot_texture.png"):
        shutil.copy(meshes_dir / name, models)
    report_path = tmp_path / "report.md"
    done = subprocess.run(
        [sys.executable, "-m", "celviewer.bench", "--quick", "--only", ",".join(SECTIONS),
         "--sizes", "1k", "--target-size", "1k", "--resolutions", "64x48", "--frames", "2",
         "--formats", "ply", "--no-f3d", "--models", str(models),
         "--cache", str(tmp_path / "cache"), "--out", str(report_path)],
        capture_output=True, text=True, timeout=600, cwd=tmp_path, check=False)
    assert done.returncode == 0, done.stderr[-3000:]
    report = report_path.read_text(encoding="utf-8")
    assert "## Not measured" not in report, report[report.find("## Not measured"):]
    missing = [name for name, heading in SECTIONS.items() if heading not in report]
    assert not missing, f"no report from {missing}:\n{report}"
    assert "## Batch of 1 real models to PNG at 64x48" in report
    times = next(line for line in report.splitlines() if line.startswith("Section times: "))
    assert all(f"{name} " in times for name in SECTIONS), times
    assert done.stdout.strip() == report.strip()  # the report printed is the one written
