"""Ramp stops in sessions: saved as shown, loaded back, older sessions unchanged."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from celviewer.cli_render import build_render_parser
from celviewer.cli_settings import resolve_settings
from celviewer.core.errors import CelviewerError
from celviewer.core.shading.ramp import PRESETS, Ramp
from celviewer.core.shading.stops import set_stops
from celviewer.look import apply_look, load_look, save_look, set_material_ramp
from celviewer.options import Settings, material_settings, role_data, to_dict
from celviewer.session import SESSION_FORMAT, load_session, save_session


def test_stops_round_trip_through_a_session(tmp_path: Path) -> None:
    settings = Settings()
    set_stops(settings.ramp, [(0.0, (0.1, 0.2, 0.3)), (0.4, (0.9, 0.5, 0.2))], "linear", 32)
    settings.ramp.source = "article (modified)"
    save_session(settings, tmp_path / "s.json")
    loaded = load_session(tmp_path / "s.json")
    assert loaded.ramp == settings.ramp
    saved = json.loads((tmp_path / "s.json").read_text())["ramp"]
    assert saved["source"] == "article (modified)" and saved["interpolation"] == "linear"


def _older_session(tmp_path: Path, ramp: dict) -> Path:
    data = to_dict(Settings())
    data["ramp"] = ramp
    path = tmp_path / "old.json"
    path.write_text(json.dumps({"format": SESSION_FORMAT, "version": 1, **data}))
    return path


def test_an_older_session_keeps_its_texels(tmp_path: Path) -> None:
    texels = [[0.1, 0.1, 0.1]] * 3 + [[0.8, 0.7, 0.6]] * 5
    loaded = load_session(_older_session(tmp_path, {"texels": texels, "source": "article"}))
    assert loaded.ramp.texels == [tuple(t) for t in texels] and loaded.ramp.stops == []


def test_an_older_session_of_a_preset_keeps_the_presets_stops(tmp_path: Path) -> None:
    texels = PRESETS["four-tone"].to_settings()
    loaded = load_session(_older_session(tmp_path, {"texels": texels, "source": "four-tone"}))
    assert len(loaded.ramp.stops) == 4
    assert Ramp.from_settings(loaded.ramp.texels) == PRESETS["four-tone"]


def _cli(*flags: str) -> Settings:
    return resolve_settings(build_render_parser().parse_args([*flags, "-o", "x.png"]))


def test_the_flags_bake_stops_and_interpolation() -> None:
    settings = _cli("--ramp-stops", "0:#303030,0.5:#909090,0.75:#ffffff")
    bands = Ramp.from_settings(settings.ramp.texels).distinct_bands()
    assert [b[0] for b in bands] == [0.0, 0.5, 0.75]
    smooth = _cli("--ramp-stops", "0:0,1:1", "--ramp-interp", "ease")
    assert len(Ramp.from_settings(smooth.ramp.texels).distinct_bands()) == 16


def test_a_ggr_flag_and_a_broken_ggr(tmp_path: Path) -> None:
    good = tmp_path / "two.ggr"
    good.write_text("GIMP Gradient\n2\n0 0.25 0.5 0.3 0.3 0.3 1 0.3 0.3 0.3 1 0 0\n"
                    "0.5 0.75 1 0.9 0.9 0.9 1 0.9 0.9 0.9 1 0 0\n")
    assert len(Ramp.from_settings(_cli("--ramp", str(good)).ramp.texels).distinct_bands()) == 2
    bad = tmp_path / "bad.ggr"
    bad.write_text("GIMP Gradient\n1\n0 0.5 1 0 0 0 1 1 1 1 1 0 2\n")
    with pytest.raises(CelviewerError, match=r"^bad\.ggr: segment 0 blends in HSV"):
        _cli("--ramp", str(bad))


def test_a_session_loads_the_texels_it_saved(tmp_path: Path) -> None:
    """The texels are what was drawn; a session hands them back as they were."""
    settings = Settings()
    settings.ramp.texels = [(0.1, 0.2, 0.3), (0.9, 0.8, 0.7)]
    save_session(settings, tmp_path / "s.json")
    assert load_session(tmp_path / "s.json").ramp == settings.ramp


STOPS_OFF_GRID = [[0.0, [0.2, 0.2, 0.2]], [0.53, [1.0, 1.0, 1.0]]]


@pytest.mark.parametrize("kind", ["session", "look"])
def test_files_written_before_full_precision_keep_their_texel_grid(tmp_path: Path,
                                                                   kind: str) -> None:
    """Ramps are drawn from their stops at full precision since session 4 and look 3; an
    older file's ramps, the scene's and each material's, were drawn snapped to the grid and
    stay so (``ramp.quantize``), so the file draws what it drew."""
    settings = Settings()
    set_stops(settings.ramp, [(p, tuple(c)) for p, c in STOPS_OFF_GRID], "constant", 16)
    set_material_ramp(settings, "skin", settings.ramp)
    data = role_data(settings, kind)
    for ramp in (data["ramp"], data["materials"]["skin"]["ramp"]):
        del ramp["quantize"]
    path = tmp_path / f"old-{kind}.json"
    if kind == "session":
        path.write_text(json.dumps({"format": SESSION_FORMAT, "version": 3, **data}))
        loaded = load_session(path)
    else:
        path.write_text(json.dumps({"format": "celviewer-look", "version": 2, **data}))
        loaded = apply_look(Settings(), load_look(path))
    assert loaded.ramp.quantize
    assert material_settings(loaded, "skin").ramp.quantize
    current = tmp_path / f"new-{kind}.json"
    (save_session if kind == "session" else save_look)(settings, current)
    again = load_session(current) if kind == "session" else apply_look(Settings(),
                                                                        load_look(current))
    assert not again.ramp.quantize and not material_settings(again, "skin").ramp.quantize
