"""GIMP gradients: every blend type read, flat and linear ones kept as stops, saved back."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
from materialfixtures import TWO_TONE_GGR
from PIL import GimpGradientFile, Image

from celviewer.core.errors import RampError
from celviewer.core.shading.ggr import (
    encode_ggr,
    load_ggr,
    load_ramp_spec,
    parse_ggr,
    sample_ggr,
    save_ramp_files,
)
from celviewer.core.shading.ramp import Ramp, load_ramp
from celviewer.core.shading.stops import bake, sample_stops, stops_ramp


def _one_segment(blend: int, middle: float = 0.3) -> bytes:
    return (f"GIMP Gradient\nName: b{blend}\n1\n0 {middle} 1 0.1 0.2 0.3 1 0.9 0.7 0.5 1 "
            f"{blend} 0\n").encode()


def test_two_flat_segments_are_two_constant_stops(tmp_path: Path) -> None:
    path = tmp_path / "two.ggr"
    path.write_bytes(TWO_TONE_GGR)
    loaded = load_ggr(path, 16)
    assert loaded.interpolation == "constant" and len(loaded.stops) == 2
    bands = loaded.ramp.distinct_bands()
    assert [(a, b) for a, b, _c in bands] == [(0.0, 0.5), (0.5, 1.0)]


@pytest.mark.parametrize("blend", [0, 1, 2, 3, 4])
def test_every_blend_type_matches_pillows_palette(blend: int) -> None:
    data = _one_segment(blend)
    palette, _mode = GimpGradientFile.GimpGradientFile(io.BytesIO(data)).getpalette(256)
    expected = np.frombuffer(palette, dtype=np.uint8).reshape(256, 4)[:, :3]
    ours = sample_ggr(parse_ggr("b.ggr", data), np.arange(256) / 255)
    assert np.abs(np.round(ours * 255) - expected).max() <= 1


def test_step_blend_switches_at_the_middle() -> None:
    segments = parse_ggr("s.ggr", _one_segment(5, middle=0.4))
    colours = sample_ggr(segments, [0.39, 0.41])
    assert np.allclose(colours, [(0.1, 0.2, 0.3), (0.9, 0.7, 0.5)])


def test_curved_gradients_are_sampled_at_texel_centres(tmp_path: Path) -> None:
    path = tmp_path / "c.ggr"
    path.write_bytes(_one_segment(1))
    loaded = load_ggr(path, 8)
    assert loaded.stops == [] and loaded.ramp.count == 8
    centres = (np.arange(8) + 0.5) / 8
    assert np.allclose(loaded.ramp.texels, sample_ggr(parse_ggr("c", _one_segment(1)), centres),
                       atol=1e-6)


@pytest.mark.parametrize("interpolation", ["constant", "linear"])
def test_stops_survive_a_ggr_round_trip(tmp_path: Path, interpolation: str) -> None:
    """Stops off the texel grid come back from the .ggr where they were, drawn at full
    precision as before, and the 256-pixel gradient map carries them to a pixel."""
    stops = [(0.1, (0.2, 0.3, 0.4)), (0.53, (0.9, 0.5, 0.1)), (0.8, (1.0, 1.0, 1.0))]
    ramp = bake(stops, interpolation, 16)
    written = save_ramp_files(tmp_path / "look.ggr", ramp, stops, interpolation)
    assert [p.name for p in written] == ["look.ggr", "look.png", "look-256.png"]
    loaded = load_ramp_spec(str(tmp_path / "look.ggr"), 16)
    assert loaded.interpolation == interpolation and loaded.ramp == ramp
    assert np.array_equal(stops_ramp(loaded.stops, interpolation, 16).texels,
                          stops_ramp(stops, interpolation, 16).texels)
    eight_bit = np.round(ramp.texels.astype(np.float64) * 255).astype(np.uint8)
    assert np.array_equal(np.round(load_ramp(tmp_path / "look.png").texels * 255), eight_bit)
    wide = np.asarray(Image.open(tmp_path / "look-256.png"))
    assert wide.shape == (1, 256, 3)
    drawn = sample_stops(stops, interpolation, (np.arange(256) + 0.5) / 256)
    assert np.abs(wide[0] / 255.0 - drawn).max() <= 0.5 / 255 + 1e-9
    if interpolation == "constant":
        starts = [a for a, _b, _c in Ramp(wide[0] / 255.0).distinct_bands()]
        assert starts == pytest.approx([0.0, 0.53, 0.8], abs=1 / 256)  # before 0.1: its colour


def test_a_ramp_drawn_from_its_texels_is_saved_as_its_bands(tmp_path: Path) -> None:
    """No stops (quantised, or texels edited by hand): the .ggr and the gradient map hold the
    N texels' bands."""
    ramp = bake([(0.0, (0.1, 0.1, 0.1)), (0.53, (0.9, 0.9, 0.9))], "constant", 16)
    save_ramp_files(tmp_path / "q.ggr", ramp, [], "constant")
    assert load_ramp_spec(str(tmp_path / "q.ggr"), 16).ramp == ramp
    starts = [a for a, _b, _c in Ramp(np.asarray(Image.open(tmp_path / "q-256.png"))[0]
                                      / 255.0).distinct_bands()]
    assert starts == [0.0, 0.5]


def test_ease_is_written_as_gimps_sine_blend() -> None:
    stops = [(0.0, (0.0, 0.0, 0.0)), (1.0, (1.0, 1.0, 1.0))]
    text = encode_ggr(bake(stops, "ease", 16), stops, "ease").decode()
    assert text.splitlines()[3].split()[11] == "2"


@pytest.mark.parametrize(("data", "fragment"), [
    (b"GIMP Palette\n", "is not a GIMP gradient"),
    (b"GIMP Gradient\nName: x\nmany\n", "line 3 must be the number of segments"),
    (b"GIMP Gradient\n3\n0 0.5 1 0 0 0 1 1 1 1 1 0 0\n", "says it has 3 segments but holds 1"),
    (b"GIMP Gradient\n1\n0 0.5 1 0 0 0 1 1 1 1 1 0 1\n", "blends in HSV"),
    (b"GIMP Gradient\n1\n0 0.5 1 0 0 0 1 1 1 1 1 0 0 1 0\n", "foreground or background"),
    (b"GIMP Gradient\n1\n0 0.5 1 0 0 0 1 1 1 1 1 9 0\n", "blend type 9"),
    (b"GIMP Gradient\n1\n0 0.5 1 0 0 0 1 1 1 1\n", "has 10 fields"),
    (b"GIMP Gradient\n1\n0 0.5 1 0 0 nan 1 1 1 1 1 0 0\n", "outside 0..1"),
    (b"GIMP Gradient\n1\n0 0.5 0.6 0 0 0 1 1 1 1 1 0 0\n", "must cover 0..1"),
    (b"\xff\xfe\x00", "not a text file"),
])
def test_broken_gradients_are_one_sentence_naming_the_file(data: bytes, fragment: str) -> None:
    with pytest.raises(RampError) as caught:
        parse_ggr("bad.ggr", data)
    message = str(caught.value)
    assert message.startswith("bad.ggr: ") and fragment in message and message.endswith(".")
