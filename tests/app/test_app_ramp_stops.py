"""The ramp editor's stop edits, bar drags and labels, without a window."""

from __future__ import annotations

import colorsys

import numpy as np
import pytest
from PIL import Image

from celviewer.app.editing.undo import UndoHistory, restore_snapshot, take_snapshot
from celviewer.app.panels.ramp_editor import (
    BarLayout,
    RampEditor,
    modified_label,
    paint_stroke,
    shown_name,
)
from celviewer.app.panels.ramp_stops import (
    StopStrip,
    StripLayout,
    add_stop,
    band_at,
    ensure_stops,
    move_stop,
    recolour_stop,
    remove_stop,
)
from celviewer.core.shading.ramp import Ramp
from celviewer.core.shading.stops import set_stops
from celviewer.options import RampSettings, Settings

LAYOUT = BarLayout(left=100.0, top=20.0, width=160.0, height=100.0, count=16)
DARK, MID, LIGHT = (0.2, 0.2, 0.2), (0.5, 0.5, 0.5), (1.0, 1.0, 1.0)


def _stops() -> list:
    return [(0.0, DARK), (0.25, MID), (0.625, LIGHT)]


def test_moving_a_stop_moves_its_band_edge() -> None:
    ramp = Settings().ramp
    stops, index = move_stop(ramp.stops, 2, 0.75)
    set_stops(ramp, stops)
    assert index == 2
    assert Ramp.from_settings(ramp.texels).distinct_bands()[2][0] == 0.75


def test_moving_a_stop_past_another_keeps_it_selected() -> None:
    stops, index = move_stop(_stops(), 0, 0.5)
    assert index == 1 and stops[1] == (0.5, DARK)


def test_a_band_is_the_stop_at_or_below() -> None:
    assert [band_at(_stops(), p) for p in (0.0, 0.24, 0.25, 0.9)] == [0, 0, 1, 2]


def test_one_pick_colours_a_whole_band() -> None:
    ramp = Settings().ramp
    set_stops(ramp, recolour_stop(ramp.stops, 1, (0.9, 0.3, 0.1)))
    assert ramp.texels[4:10] == [(0.9, 0.3, 0.1)] * 6
    assert len(Ramp.from_settings(ramp.texels).distinct_bands()) == 3


def test_adding_a_stop_changes_nothing_until_it_is_edited() -> None:
    ramp = Settings().ramp
    before = list(ramp.texels)
    stops, index = add_stop(ramp.stops, ramp.interpolation, 0.8)
    set_stops(ramp, stops)
    assert index == 3 and len(ramp.stops) == 4 and ramp.texels == before


def test_removing_a_stop_merges_its_band_and_keeps_the_last_stop() -> None:
    stops = remove_stop(_stops(), 1)
    assert stops == [(0.0, DARK), (0.625, LIGHT)]
    assert remove_stop([(0.0, DARK)], 0) == [(0.0, DARK)]


def test_delete_removes_the_selected_stop_only_when_the_strip_has_focus() -> None:
    ramp = Settings().ramp
    strip = StopStrip()
    strip.selected = 1
    assert not strip.delete_selected(ramp)
    strip.has_focus = True
    assert strip.delete_selected(ramp) and len(ramp.stops) == 2


def test_a_texel_list_gets_stops_that_bake_back() -> None:
    ramp = RampSettings(texels=[DARK] * 3 + [LIGHT] * 5, stops=[])
    ensure_stops(ramp)
    assert ramp.stops == [(0.0, DARK), (3 / 8, LIGHT)]


def test_the_marker_under_the_pointer_is_found() -> None:
    layout = StripLayout(left=10.0, width=200.0)
    assert layout.stop_near(_stops(), 61.0, 7.0) == 1
    assert layout.stop_near(_stops(), 90.0, 7.0) is None


def test_an_rgb_bar_drag_keeps_the_hue_even_through_black() -> None:
    warm = [(0.9, 0.45, 0.18)] * 16
    x = LAYOUT.texel_centre(3)
    down = paint_stroke(warm, LAYOUT, (x, 60.0), (x, 120.0), colour=True, base=warm)
    assert down[3] == (0.0, 0.0, 0.0)
    up = paint_stroke(down, LAYOUT, (x, 120.0), (x, 70.0), colour=True, base=warm)
    hue, saturation, value = colorsys.rgb_to_hsv(*up[3])
    expected = colorsys.rgb_to_hsv(*warm[3])
    assert abs(hue - expected[0]) < 0.01 and abs(saturation - expected[1]) < 0.01
    assert abs(value - 0.5) < 0.01


def test_16_to_4_to_16_in_the_editor_is_lossless_with_stops() -> None:
    editor = RampEditor(lambda path: None, lambda path: None, None)
    ramp = Settings().ramp
    original = list(ramp.texels)
    editor._resize(ramp, 4)
    editor._resize(ramp, 16)
    assert ramp.texels == original


def test_the_label_says_modified_once() -> None:
    assert modified_label("article") == "article (modified)"
    assert modified_label("article (modified)") == "article (modified)"
    assert shown_name("/home/me/ramps/warm.ggr (modified)") == "warm.ggr (modified)"
    assert shown_name("article") == "article"


def test_deleting_a_stop_labels_the_ramp_modified() -> None:
    editor = RampEditor(lambda path: None, lambda path: None, None)
    settings = Settings()
    editor.stop_strip.selected, editor.stop_strip.has_focus = 0, True
    assert editor.delete_selected_stop(settings)
    assert settings.ramp.source == "article (modified)"


def test_stop_edits_are_undone_as_one_step() -> None:
    settings = Settings()
    history = UndoHistory(take_snapshot(settings))
    stops, _index = move_stop(settings.ramp.stops, 1, 0.4)
    set_stops(settings.ramp, stops)
    settings.ramp.source = modified_label(settings.ramp.source)
    assert history.observe(take_snapshot(settings))
    restore_snapshot(settings, history.undo(take_snapshot(settings)))
    assert settings.ramp == Settings().ramp


class _State:
    """What ``documents.files``' ramp functions use of the window's state."""

    def __init__(self) -> None:
        from celviewer.app.messages import Messages

        self.settings = Settings()
        self.messages = Messages()
        self.replaced = 0

    def ramp_replaced(self) -> None:
        self.replaced += 1


def test_a_dropped_ggr_is_a_ramp_and_loads_with_its_stops(tmp_path) -> None:
    from celviewer.app.documents.files import dropped_file_kind, load_ramp_file, save_ramp_file

    path = tmp_path / "two.ggr"
    path.write_text("GIMP Gradient\n2\n0 0.25 0.5 0.3 0.3 0.3 1 0.3 0.3 0.3 1 0 0\n"
                    "0.5 0.75 1 0.9 0.9 0.9 1 0.9 0.9 0.9 1 0 0\n")
    assert dropped_file_kind(str(path), (".obj",)) == "ramp"
    state = _State()
    state.settings.ramp.texels = state.settings.ramp.texels[:8]  # sampled at the count in use
    load_ramp_file(state, str(path))
    ramp = state.settings.ramp
    assert len(ramp.stops) == 2 and len(ramp.texels) == 8 and state.replaced == 1
    assert ramp.source == str(path.resolve())
    save_ramp_file(state, str(tmp_path / "out.ggr"))
    assert state.messages.last_error is None
    assert {p.name for p in tmp_path.iterdir()} >= {"out.ggr", "out.png", "out-256.png"}
    (tmp_path / "bad.ggr").write_text("GIMP Gradient\nnope\n")
    load_ramp_file(state, str(tmp_path / "bad.ggr"))
    assert state.messages.last_error.startswith("bad.ggr: ")
    assert len(state.settings.ramp.stops) == 2  # the ramp in use stays


def test_save_ramp_writes_what_the_ramp_draws(tmp_path) -> None:
    """A stop at 0.53 is saved at 0.53 (the .ggr and the 256-pixel map); quantised, the ramp
    draws its 16 texels and is saved as their bands."""
    from celviewer.app.documents.files import load_ramp_file, save_ramp_file
    from celviewer.core.shading.stops import bake

    state = _State()
    ramp = state.settings.ramp
    ramp.stops = [(0.0, (0.1, 0.1, 0.1)), (0.53, (0.9, 0.9, 0.9))]
    ramp.interpolation = "constant"
    ramp.texels = bake(ramp.stops, "constant", 16).to_settings()
    for quantize, edge in ((False, 0.53), (True, 0.5)):
        ramp.quantize = quantize
        save_ramp_file(state, str(tmp_path / f"{quantize}.ggr"))
        assert state.messages.last_error is None
        wide = np.asarray(Image.open(tmp_path / f"{quantize}-256.png"))[0] / 255.0
        assert np.argmax(wide[:, 0] > 0.5) / 256 == pytest.approx(edge, abs=1 / 256)
        load_ramp_file(state, str(tmp_path / f"{quantize}.ggr"))
        lit = [p for p, colour in state.settings.ramp.stops if colour[0] > 0.5]
        assert lit == [pytest.approx(edge)]
        ramp = state.settings.ramp


def test_a_gradient_of_more_stops_than_a_ramp_holds_loads_as_texels(tmp_path) -> None:
    """The window's Load ramp keeps what ``--ramp`` keeps of a gradient of 300 segments:
    its texels, not 300 stops that the ramp's stop limit would then refuse."""
    from celviewer.app.documents.files import load_ramp_file
    from celviewer.options import settings_problem

    rows = [f"{k / 300:.9f} {(k + 0.5) / 300:.9f} {(k + 1) / 300:.9f} {0.2 + 0.6 * (k % 2)} 0 0 "
            f"1 {0.2 + 0.6 * (k % 2)} 0 0 1 0 0" for k in range(300)]
    path = tmp_path / "many.ggr"
    path.write_text("GIMP Gradient\n300\n" + "\n".join(rows) + "\n")
    state = _State()
    load_ramp_file(state, str(path))
    assert state.messages.last_error is None and state.replaced == 1
    assert state.settings.ramp.stops == [] and settings_problem(state.settings) is None
