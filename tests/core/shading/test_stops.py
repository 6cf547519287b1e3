"""Ramp stops baked to texels: Blender ColorRamp's rules, sampled at texel centres."""

from __future__ import annotations

import numpy as np
import pytest

from celviewer.core.shading.ramp import PRESETS, Ramp
from celviewer.core.shading.stops import (
    bake,
    preset_stops,
    resize,
    sample_stops,
    set_stops,
    stops_of_ramp,
    sync_texels,
)
from celviewer.options import RampSettings, Settings, parse_stops

DARK, MID, LIGHT = (0.19, 0.19, 0.19), (0.56, 0.56, 0.56), (1.0, 1.0, 1.0)
THREE = [(0.0, DARK), (0.5, MID), (0.75, LIGHT)]


def test_constant_takes_the_stop_at_or_below_and_the_first_before_it() -> None:
    stops = [(0.2, DARK), (0.5, MID)]
    colours = sample_stops(stops, "constant", [0.0, 0.19, 0.2, 0.49, 0.5, 1.0])
    assert [tuple(c) for c in colours] == [DARK, DARK, DARK, DARK, MID, MID]


def test_linear_and_ease_blend_between_neighbours() -> None:
    stops = [(0.0, (0.0, 0.0, 0.0)), (1.0, (1.0, 1.0, 1.0))]
    x = np.array([0.0, 0.25, 0.5, 1.0])
    assert np.allclose(sample_stops(stops, "linear", x)[:, 0], x)
    assert np.allclose(sample_stops(stops, "ease", x)[:, 0], 3 * x**2 - 2 * x**3)
    # beyond the end stops: their colours
    inner = [(0.25, (0.2,) * 3), (0.75, (0.8,) * 3)]
    assert np.allclose(sample_stops(inner, "linear", [0.0, 0.5, 1.0])[:, 0], [0.2, 0.5, 0.8])


def test_three_stops_bake_to_exactly_three_tones_at_the_index_edges() -> None:
    ramp = bake(THREE, "constant", 16)
    bands = ramp.distinct_bands()
    assert [(a, b) for a, b, _c in bands] == [(0.0, 0.5), (0.5, 0.75), (0.75, 1.0)]
    assert [c for _a, _b, c in bands] == [DARK, MID, LIGHT]


def test_a_stop_between_texel_edges_moves_to_the_nearest_edge() -> None:
    ramp = bake([(0.0, DARK), (0.6, LIGHT)], "constant", 16)  # 0.6 lies between 9/16 and 10/16
    assert ramp.distinct_bands()[1][0] == 10 / 16


def test_unsorted_stops_bake_as_sorted() -> None:
    assert bake(THREE[::-1], "constant", 16) == bake(THREE, "constant", 16)


def test_every_preset_bakes_back_from_its_stops() -> None:
    for name, ramp in PRESETS.items():
        stops, interpolation = preset_stops(name)
        assert stops, name
        assert bake(stops, interpolation, ramp.count) == ramp, name


def test_any_texel_list_has_constant_stops_that_bake_back() -> None:
    ramp = Ramp([0.3, 0.3, 0.9, 0.2, 0.2, 0.2, 1.0])
    assert bake(stops_of_ramp(ramp), "constant", ramp.count) == ramp


def test_16_to_4_to_16_is_lossless_with_stops() -> None:
    ramp = Settings().ramp
    original = list(ramp.texels)
    resize(ramp, 4)
    assert len(ramp.texels) == 4
    resize(ramp, 16)
    assert ramp.texels == original
    # without stops the band edge moves (0.625 -> 0.5): why stops exist
    explicit = RampSettings(texels=original, stops=[])
    resize(explicit, 4)
    resize(explicit, 16)
    assert explicit.texels != original


def test_sync_and_set_stops_keep_the_texel_count() -> None:
    ramp = RampSettings(texels=[(0.5, 0.5, 0.5)] * 8, stops=list(THREE))
    sync_texels(ramp)
    assert len(ramp.texels) == 8 and len(Ramp.from_settings(ramp.texels).distinct_bands()) == 3
    set_stops(ramp, [(0.0, DARK), (0.5, LIGHT)], "linear")
    assert ramp.interpolation == "linear" and len(ramp.texels) == 8


def test_parse_stops_reads_hex_greys_and_rgb() -> None:
    assert parse_stops("0:#303030,0.5:#909090,0.75:#ffffff")[1] == (0.5, (144 / 255,) * 3)
    assert parse_stops("0:0.2, 1:0.1 0.2 0.3") == [(0.0, (0.2, 0.2, 0.2)), (1.0, (0.1, 0.2, 0.3))]
    for bad in ("0.5", "x:#ffffff", "0:#ff", "0:1 2", "2:#ffffff"):
        with pytest.raises(ValueError):
            parse_stops(bad)
