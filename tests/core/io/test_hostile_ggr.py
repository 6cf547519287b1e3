"""Broken GIMP gradients given to --ramp: one sentence naming the file, exit code 2."""

from __future__ import annotations

from pathlib import Path

import pytest

from celviewer.cli import main

BROKEN = {
    "palette.ggr": b"GIMP Palette\nName: x\n",
    "empty.ggr": b"",
    "binary.ggr": bytes(range(256)),
    "short.ggr": b"GIMP Gradient\n2\n0 0.5 1 0 0 0 1 1 1 1 1 0 0\n",
    "huge-count.ggr": b"GIMP Gradient\n99999999\n",
    "hsv.ggr": b"GIMP Gradient\n1\n0 0.5 1 0 0 0 1 1 1 1 1 0 1\n",
    "gap.ggr": b"GIMP Gradient\n2\n0 0.2 0.4 0 0 0 1 0 0 0 1 0 0\n0.5 0.7 1 1 1 1 1 1 1 1 1 0 0\n",
    "backwards.ggr": b"GIMP Gradient\n1\n0 0.9 0.5 0 0 0 1 1 1 1 1 0 0\n",
    "words.ggr": b"GIMP Gradient\n1\n0 half 1 0 0 0 1 1 1 1 1 0 0\n",
    "inf.ggr": b"GIMP Gradient\n1\n0 0.5 1 0 0 inf 1 1 1 1 1 0 0\n",
}


@pytest.mark.parametrize("name", sorted(BROKEN))
def test_a_broken_gradient_is_one_sentence(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                           name: str, data_dir: Path) -> None:
    path = tmp_path / name
    path.write_bytes(BROKEN[name])
    out = tmp_path / "out.png"
    code = main(["render", str(data_dir / "meshes/suzanne.obj"), "--ramp", str(path),
                 "-o", str(out), "--size", "32x24", "--msaa", "0"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and not out.exists()
    assert len(err.splitlines()) == 1 and err.startswith(f"celviewer: {name}: "), err
    assert err.endswith(".") and "Traceback" not in err


def test_a_missing_gradient_names_the_file(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                           data_dir: Path) -> None:
    code = main(["render", str(data_dir / "meshes/suzanne.obj"), "--ramp",
                 str(tmp_path / "gone.ggr"), "-o", str(tmp_path / "o.png")])
    assert code == 2 and capsys.readouterr().err.startswith("celviewer: gone.ggr: ")
