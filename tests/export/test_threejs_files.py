"""``celviewer export --to threejs`` writes its page, module, description and three.js, says
what it cannot carry over, never overwrites silently, and says in one sentence when three.js
is missing; the window's Export section writes the same (no browser here: test_threejs.py
draws the page in Chromium)."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from test_threejs import three_package

from celviewer.cli import main
from celviewer.core.shading.stops import drawn_ramp
from celviewer.export import threejs
from celviewer.options import RampSettings


@pytest.fixture
def suzanne(data_dir) -> Path:
    return data_dir / "meshes" / "suzanne.obj"


def test_the_export_writes_a_page_its_module_description_and_three(tmp_path, suzanne,
                                                                    monkeypatch, capsys):
    monkeypatch.setenv("CELVIEWER_THREE", str(three_package()))
    page = tmp_path / "monkey.html"
    assert main(["export", "--to", "threejs", str(suzanne), "-o", str(page),
                 "--shadows", "--size", "320x200"]) == 0
    err = capsys.readouterr().err
    assert "does not carry over cast shadows" in err
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["monkey.html", "monkey.js", "monkey.json", "three"]
    assert sorted(p.name for p in (tmp_path / "three").iterdir()) == [
        "LICENSE", "package.json", "three.core.js", "three.module.js"]
    text = page.read_text()
    assert '"three": "./three/three.module.js"' in text and "./monkey.js" in text
    assert "cast shadows" in text  # the header lists what is not carried over
    description = json.loads((tmp_path / "monkey.json").read_text())
    assert description["format"] == "celviewer-threejs" and description["size"] == [320, 200]
    assert description["notCarried"] == ["cast shadows"]
    (look,) = description["materials"]
    # the ramp as the renderer draws it: the default stops baked at full precision
    drawn = drawn_ramp(RampSettings()).texels
    assert len(drawn) > 16
    assert np.allclose(np.asarray(look["ramp"]), np.asarray(drawn), atol=1e-6)
    assert look["outline"]["width"] == 3.0
    # again: refused, nothing changed; with --force, written
    before = page.read_bytes()
    assert main(["export", "--to", "threejs", str(suzanne), "-o", str(page)]) == 2
    assert "already exists" in capsys.readouterr().err and page.read_bytes() == before
    assert main(["export", "--to", "threejs", str(suzanne), "-o", str(page), "--force"]) == 0


def test_without_three_the_export_says_so_and_writes_nothing(tmp_path, suzanne, monkeypatch,
                                                             capsys):
    import celviewer.export.threejs as threejs

    monkeypatch.setattr(threejs, "three_search", lambda output: [tmp_path / "none"])
    out = tmp_path / "out"
    out.mkdir()
    assert main(["export", "--to", "threejs", str(suzanne), "-o", str(out / "a.html")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("celviewer: three.js is not installed: run `npm install three`")
    assert len(err.strip().splitlines()) == 1 and list(out.iterdir()) == []


def test_the_window_export_writes_the_page(tmp_path, suzanne, monkeypatch):
    from celviewer.app.output.look_export import export_look
    from celviewer.core.io import load_mesh
    from celviewer.options import Settings

    monkeypatch.setenv("CELVIEWER_THREE", str(three_package()))
    settings = Settings()
    settings.mesh.path = str(suzanne)
    settings.export.folder = str(tmp_path)
    shown: list[str] = []
    messages = SimpleNamespace(info=shown.append, error=shown.append)
    state = SimpleNamespace(settings=settings, mesh=load_mesh(suzanne), messages=messages,
                            last_export=None)
    path = export_look(state, "threejs")
    assert path is not None and path.suffix == ".html" and path.parent == tmp_path
    assert path.with_suffix(".json").is_file() and (tmp_path / "three").is_dir()
    assert shown[-1].startswith("Exported the look for threejs")


def test_a_write_that_fails_part_way_leaves_nothing(tmp_path, suzanne, monkeypatch, capsys):
    import celviewer.export.threejs as threejs

    monkeypatch.setenv("CELVIEWER_THREE", str(three_package()))
    written = threejs._write

    def full_disk(path, data, force):
        if path.suffix == ".html":
            raise threejs.CelviewerError(path.name, "could not be written (no space left)")
        written(path, data, force)

    monkeypatch.setattr(threejs, "_write", full_disk)
    out = tmp_path / "out"
    out.mkdir()
    assert main(["export", "--to", "threejs", str(suzanne), "-o", str(out / "a.html")]) == 2
    assert "a.html: could not be written" in capsys.readouterr().err
    assert list(out.iterdir()) == []
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")
    assert main(["export", "--to", "threejs", str(suzanne), "-o", str(blocked / "a.html")]) == 2
    assert "is not a folder that exists" in capsys.readouterr().err


def test_an_mtoon_look_is_three_vrms_mtoon_material_or_says_it_is_not(tmp_path, data_dir,
                                                                      monkeypatch, capsys):
    # with @pixiv/three-vrm-materials-mtoon beside three (.ci/run installs it), the page gets
    # it and its licence, and each MToon material its values; without it, the page draws MToon
    # looks with celviewer's shader and says so, once, in the warnings, its header and the
    # description
    monkeypatch.setenv("CELVIEWER_THREE", str(three_package()))
    vrm = data_dir / "vrm" / "vrmmetalkit_mtoon_conformance" / "mtoon_default.vrm"
    page = tmp_path / "avatar.html"
    if threejs.find_mtoon(page, three_package()) is not None:
        assert main(["export", "--to", "threejs", str(vrm), "-o", str(page)]) == 0
        assert "three-vrm" not in capsys.readouterr().err
        assert (tmp_path / "three-vrm-materials-mtoon" / "LICENSE").is_file()
        description = json.loads(page.with_suffix(".json").read_text())
        assert description["materials"][0]["mtoon"]["shadingToonyFactor"] > 0.0
        page.unlink()
    monkeypatch.setattr(threejs, "find_mtoon", lambda output, three: None)
    assert main(["export", "--to", "threejs", str(vrm), "-o", str(page), "--force"]) == 0
    said = [line for line in capsys.readouterr().err.splitlines() if "three-vrm" in line]
    assert len(said) == 1 and "MToon looks are drawn by celviewer's shader" in said[0]
    assert "three-vrm's MToon material" in page.read_text()
    description = json.loads(page.with_suffix(".json").read_text())
    assert sum("three-vrm" in item for item in description["notCarried"]) == 1
    assert description["materials"][0]["mtoon"] is None


def test_an_mtoon_look_mixed_in_display_values_is_named_as_not_carried(tmp_path, data_dir,
                                                                       monkeypatch):
    monkeypatch.setenv("CELVIEWER_THREE", str(three_package()))
    vrm = data_dir / "vrm" / "vrmmetalkit_mtoon_conformance" / "mtoon_default.vrm"
    page = tmp_path / "avatar.html"
    assert threejs.find_mtoon(page, three_package()) is not None, "three-vrm is installed"

    def not_carried(*extra: str) -> list[str]:
        assert main(["export", "--to", "threejs", str(vrm), "-o", str(page), "--force",
                     *extra]) == 0
        return json.loads(page.with_suffix(".json").read_text())["notCarried"]

    # the file's own mix is MToon's linear one, though the scene's default is sRGB
    assert not any("shade mix" in item for item in not_carried())
    said = [item for item in not_carried("--material", "mtoon_default:shade-mix=srgb")
            if "shade mix" in item]
    assert said == ["shade mix in display values (sRGB) on MToon materials (MToon mixes in "
                    "linear light)"]
