"""The ramp: one index formula, presets, and the three file formats with their errors."""

from __future__ import annotations

import io
import json
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image

from celviewer.core.errors import RampError
from celviewer.core.shading.ramp import (
    MAX_TEXELS,
    MIN_TEXELS,
    PRESETS,
    Ramp,
    band_edges,
    load_ramp,
    preset_names,
    ramp_from_spec,
    ramp_index,
    save_ramp,
)
from celviewer.options import RampSettings

from paths import REPO

ASSETS = REPO / "assets" / "ramps"

counts = st.integers(min_value=1, max_value=MAX_TEXELS)
shades = st.floats(min_value=0.0, max_value=1.0, allow_nan=False)

# --- ramp_index -----------------------------------------------------------------------------


@given(counts, shades, shades)
def test_index_is_monotonic(n: int, a: float, b: float) -> None:
    lo, hi = min(a, b), max(a, b)
    assert ramp_index(lo, n) <= ramp_index(hi, n)


@given(counts, shades)
def test_index_in_range_and_matches_its_band(n: int, d: float) -> None:
    i = ramp_index(d, n)
    assert isinstance(i, int)
    assert 0 <= i <= n - 1
    # Band k covers [k/N, (k+1)/N); the last band also holds d = 1.
    assert i / n <= d
    assert d < (i + 1) / n or i == n - 1


@given(counts)
def test_index_at_the_ends(n: int) -> None:
    assert ramp_index(0.0, n) == 0
    assert ramp_index(1.0, n) == n - 1


@given(st.integers(min_value=2, max_value=MAX_TEXELS), st.data())
def test_index_changes_exactly_at_band_edges(n: int, data: st.DataObject) -> None:
    k = data.draw(st.integers(min_value=1, max_value=n - 1))
    edge = band_edges(n)[k - 1]
    assert ramp_index(edge, n) == k
    assert ramp_index(edge + 1e-9, n) == k
    assert ramp_index(edge - 1e-9, n) == k - 1
    assert ramp_index(np.nextafter(edge, 0.0), n) == k - 1


@given(counts, st.floats(allow_nan=False, allow_infinity=True))
def test_index_clamps_outside_0_1(n: int, d: float) -> None:
    assert ramp_index(d, n) == ramp_index(min(max(d, 0.0), 1.0), n)


def test_index_of_nan_is_unlit() -> None:
    assert ramp_index(float("nan"), 16) == 0


@settings(max_examples=30)
@given(counts, st.lists(st.floats(allow_nan=False, width=32), min_size=1, max_size=50))
def test_index_vectorised_equals_scalar(n: int, values: list[float]) -> None:
    array = np.array(values, dtype=np.float32)
    result = ramp_index(array, n)
    assert isinstance(result, np.ndarray)
    assert result.shape == array.shape
    assert result.tolist() == [ramp_index(float(v), n) for v in array]


def test_index_disagrees_with_the_article_on_purpose() -> None:
    # Article 3.1.2 uses int(d * (N - 1)); texture sampling (and this project) floor(d * N).
    assert int(0.5 * (16 - 1)) == 7
    assert ramp_index(0.5, 16) == 8


def test_index_edge_where_floating_point_rounds_down() -> None:
    assert (1 / 49) * 49 < 1  # floor(d * N) alone would say band 0
    assert ramp_index(1 / 49, 49) == 1


def test_band_edges() -> None:
    assert band_edges(16).tolist() == [k / 16 for k in range(1, 16)]
    assert band_edges(1).size == 0


def test_index_rejects_a_zero_count() -> None:
    with pytest.raises(ValueError):
        ramp_index(0.5, 0)


# --- Ramp -----------------------------------------------------------------------------------


def test_article_preset_equals_the_settings_default() -> None:
    article = PRESETS["article"]
    assert article == Ramp.from_settings(RampSettings().texels)
    assert article.to_settings() == RampSettings().texels


def test_nehe_preset() -> None:
    assert PRESETS["nehe"].texels[:, 0].tolist() == pytest.approx([0.2] * 4 + [0.5] * 10
                                                                 + [1.0] * 18)


@pytest.mark.parametrize("name", preset_names())
def test_presets_are_valid(name: str) -> None:
    ramp = PRESETS[name]
    assert MIN_TEXELS <= ramp.count <= MAX_TEXELS
    assert ramp.texels.dtype == np.float32 and ramp.texels.shape == (ramp.count, 3)
    assert np.all((ramp.texels >= 0) & (ramp.texels <= 1))
    assert np.all(np.diff(ramp.texels.sum(axis=1)) >= 0), "brighter with more light"
    if ramp.is_greyscale:
        assert ramp.texels.min() > 0, "no pure black: it clashes with the outlines"
    assert ramp_from_spec(name) == ramp
    assert Ramp.from_settings(ramp.to_settings()) == ramp


def test_required_presets_exist() -> None:
    names = preset_names()
    for name in ("article", "nehe", "two-tone", "four-tone", "soft", "anime", "rim",
                 "warm-cool", "smooth"):
        assert name in names
    assert names[0] == "article"
    assert not PRESETS["warm-cool"].is_greyscale
    assert len(PRESETS["soft"].distinct_bands()) == 5
    assert len(PRESETS["smooth"].distinct_bands()) == 16


def test_ramps_are_immutable() -> None:
    with pytest.raises(ValueError):
        PRESETS["article"].texels[0, 0] = 0.0
    edited = PRESETS["article"].with_texel(0, 0.3)
    assert edited.texels[0].tolist() == pytest.approx([0.3] * 3)
    assert PRESETS["article"].texels[0, 0] == pytest.approx(0.2)


def test_sample() -> None:
    ramp = PRESETS["article"]
    assert ramp.sample(0.0).tolist() == pytest.approx([0.2] * 3)
    assert ramp.sample(0.5).tolist() == pytest.approx([0.5] * 3)
    assert ramp.sample(1.0).tolist() == pytest.approx([1.0] * 3)
    assert ramp.sample(np.zeros((4, 5))).shape == (4, 5, 3)


def test_distinct_bands_of_the_article() -> None:
    bands = PRESETS["article"].distinct_bands()
    assert [(s, e) for s, e, _ in bands] == [(0.0, 4 / 16), (4 / 16, 10 / 16), (10 / 16, 1.0)]
    assert [c for _, _, c in bands] == [(0.2, 0.2, 0.2), (0.5, 0.5, 0.5), (1.0, 1.0, 1.0)]


def _edges(ramp: Ramp) -> list[float]:
    return [start for start, _, _ in ramp.distinct_bands()[1:]]


@pytest.mark.parametrize("count", [2, 5, 8, 12, 16, 17, 32, 100, 256])
@pytest.mark.parametrize("name", ["article", "nehe", "four-tone", "anime"])
def test_resized_keeps_band_edges(name: str, count: int) -> None:
    ramp = PRESETS[name]
    resized = ramp.resized(count)
    assert resized.count == count
    # Every new edge is an old edge moved at most half a new band; nothing new appears.
    for edge in _edges(resized):
        assert min(abs(edge - old) for old in _edges(ramp)) <= 0.5 / count + 1e-12
    if 1 / count <= min(e - s for s, e, _ in ramp.distinct_bands()):
        assert len(_edges(resized)) == len(_edges(ramp))


def test_resized_to_a_multiple_is_exact() -> None:
    article = PRESETS["article"]
    assert article.resized(16) == article
    assert _edges(article.resized(64)) == _edges(article)
    assert article.resized(64).resized(16) == article


@pytest.mark.parametrize("texels, problem", [
    ([[0.5, 0.5, 0.5]], "1 texel"),
    ([[0.5, 0.5, 0.5]] * 257, "257 texels"),
    ([[0.5, 0.5]] * 4, "shape"),
    ([[0.5, 1.5, 0.5]] * 4, "outside 0..1"),
    ([[0.5, -0.1, 0.5]] * 4, "outside 0..1"),
    ([[0.5, float("nan"), 0.5]] * 4, "not a finite number"),
    ([[0.5, float("inf"), 0.5]] * 4, "not a finite number"),
    ([], "0 texels"),
    ([["a", 0, 0]] * 4, "numbers"),
])
def test_ramp_validation(texels: list, problem: str) -> None:
    with pytest.raises(RampError, match=problem):
        Ramp.from_settings(texels)


def test_resized_rejects_bad_counts() -> None:
    for count in (1, 257):
        with pytest.raises(RampError):
            PRESETS["article"].resized(count)


# --- files ----------------------------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".txt", ".json", ".png"])
@pytest.mark.parametrize("name", ["article", "nehe", "warm-cool", "smooth"])
def test_round_trip(tmp_path: Path, name: str, suffix: str) -> None:
    ramp = PRESETS[name]
    path = tmp_path / f"{name}{suffix}"
    save_ramp(ramp, path)
    loaded = load_ramp(path)
    if suffix == ".png":
        assert loaded.count == ramp.count
        np.testing.assert_allclose(loaded.texels, ramp.texels, atol=0.5 / 255 + 1e-6)
        with Image.open(path) as image:
            assert image.mode == "RGB" and image.size == (ramp.count, 1)
    else:
        assert loaded == ramp


@pytest.mark.parametrize("suffix", [".txt", ".json", ".png"])
def test_random_rgb_round_trip(tmp_path: Path, suffix: str) -> None:
    rng = np.random.default_rng(7)
    ramp = Ramp(rng.random((MAX_TEXELS, 3)))
    save_ramp(ramp, tmp_path / f"r{suffix}")
    loaded = load_ramp(tmp_path / f"r{suffix}")
    tolerance = 0.5 / 255 + 1e-6 if suffix == ".png" else 0.0
    np.testing.assert_allclose(loaded.texels, ramp.texels, atol=tolerance)


def test_txt_is_nehe_format_when_grey(tmp_path: Path) -> None:
    save_ramp(PRESETS["nehe"], tmp_path / "Shader.txt")
    lines = (tmp_path / "Shader.txt").read_text().splitlines()
    assert lines == ["0.2"] * 4 + ["0.5"] * 10 + ["1.0"] * 18


def test_save_is_atomic_and_can_refuse_to_overwrite(tmp_path: Path,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "ramp.json"
    save_ramp(PRESETS["article"], path)
    before = path.read_bytes()
    with pytest.raises(RampError, match=r"ramp\.json"):
        save_ramp(PRESETS["nehe"], path, overwrite=False)
    assert path.read_bytes() == before

    def crash(*args: object, **kwargs: object) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("celviewer.core.files.os.replace", crash)
    with pytest.raises(RampError, match=r"ramp\.json.*No space left"):
        save_ramp(PRESETS["nehe"], path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ramp.json"]


def test_save_rejects_unknown_extension(tmp_path: Path) -> None:
    with pytest.raises(RampError, match=r"ramp\.bmp.*unsupported"):
        save_ramp(PRESETS["article"], tmp_path / "ramp.bmp")
    assert not (tmp_path / "ramp.bmp").exists()


def test_txt_comments_blank_lines_and_rgb(tmp_path: Path) -> None:
    path = tmp_path / "mixed.txt"
    path.write_text("\ufeff# a comment\n\n0.2  # shadow\r\n0.2\n 0.5 0.6 0.7 \n1, 1, 1\n")
    ramp = load_ramp(path)
    assert ramp.to_settings() == [(0.2, 0.2, 0.2)] * 2 + [(0.5, 0.6, 0.7), (1.0, 1.0, 1.0)]


def test_json_flat_list_of_greys(tmp_path: Path) -> None:
    path = tmp_path / "greys.json"
    path.write_text("[0.2, 0.2, 0.5, 1]")
    assert load_ramp(path).to_settings() == [(0.2,) * 3] * 2 + [(0.5,) * 3, (1.0,) * 3]


def _png(pixels: np.ndarray, mode: str | None = None) -> bytes:
    buffer = io.BytesIO()
    Image.fromarray(pixels, mode=mode).save(buffer, format="PNG")
    return buffer.getvalue()


def test_png_shapes_and_modes(tmp_path: Path) -> None:
    row = np.array([51, 51, 128, 255], dtype=np.uint8)
    expected = (row / 255.0).tolist()
    cases = {
        "row-grey.png": _png(row[None, :]),
        "column-grey.png": _png(row[:, None]),
        "rgba.png": _png(np.stack([row, row, row, np.zeros(4, np.uint8)], axis=1)[None]),
        # 3 rows: the middle one is the ramp.
        "image.png": _png(np.stack([np.zeros(4, np.uint8), row, np.full(4, 9, np.uint8)])),
        "sixteen.png": _png((row.astype(np.uint16) * 257)[None, :]),
    }
    for name, data in cases.items():
        (tmp_path / name).write_bytes(data)
        ramp = load_ramp(tmp_path / name)
        assert ramp.is_greyscale, name
        assert ramp.texels[:, 0].tolist() == pytest.approx(expected, abs=1e-6), name
    palette = Image.fromarray(row[None, :]).convert("P")
    palette.save(tmp_path / "palette.png")
    assert load_ramp(tmp_path / "palette.png").texels[:, 0].tolist() == pytest.approx(expected)


@pytest.mark.parametrize("name", sorted(p.name for p in ASSETS.iterdir()))
def test_asset_files_load(name: str) -> None:
    ramp = load_ramp(ASSETS / name)
    preset = PRESETS[{"nehe-shader": "nehe"}.get(Path(name).stem, Path(name).stem)]
    np.testing.assert_allclose(ramp.texels, preset.texels,
                               atol=0.5 / 255 + 1e-6 if name.endswith(".png") else 0.0)


def test_ramp_from_spec(tmp_path: Path) -> None:
    assert ramp_from_spec(" Article ") == PRESETS["article"]
    assert ramp_from_spec(str(ASSETS / "nehe-shader.txt")) == PRESETS["nehe"]
    with pytest.raises(RampError) as error:
        ramp_from_spec("no-such-preset")
    assert "no-such-preset" in str(error.value)
    for name in preset_names():
        assert name in str(error.value)
    with pytest.raises(RampError, match=r"missing\.png: no such ramp file"):
        ramp_from_spec(str(tmp_path / "missing.png"))
    with pytest.raises(RampError, match="preset"):
        ramp_from_spec("")
    (tmp_path / "ramp.bmp").write_bytes(b"BM")
    with pytest.raises(RampError, match="unsupported"):
        ramp_from_spec(str(tmp_path / "ramp.bmp"))


def _truncated_png() -> bytes:
    data = _png(np.full((1, 16), 128, np.uint8))
    return data[: len(data) // 2]


def _bad_chunk_png() -> bytes:
    data = bytearray(_png(np.full((1, 16), 128, np.uint8)))
    data[40] ^= 0xFF  # the IDAT chunk's name
    return bytes(data)


def _chunk(kind: bytes, body: bytes) -> bytes:
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))


def _png_header_only(width: int, height: int) -> bytes:
    """A PNG claiming ``width x height`` with (almost) no pixel data: cheap to make, and
    the size must be refused before anything is decoded."""
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", ihdr) + _chunk(b"IDAT", zlib.compress(b""))
            + _chunk(b"IEND", b""))


ERROR_CASES = [
    # (file name, contents or None for no file, a fragment the message must hold)
    ("missing.txt", None, "no such ramp file"),
    ("empty.txt", b"", "empty"),
    ("blank.txt", b"\n  \n\t\n", "empty"),
    ("comments.txt", b"# only\n# comments\n", "no values"),
    ("word.txt", b"0.2\n0.5\nbright\n", "line 3: 'bright' is not a number"),
    ("one.txt", b"0.5\n", "1 value"),
    ("many.txt", b"0.5\n" * 300 + b"# end\n\n", "300 values"),
    ("big.txt", b"0.2\n1.5\n", "line 2: value 1.5 is outside 0..1"),
    ("negative.txt", b"0.2\n-0.1\n", "line 2: value -0.1 is outside 0..1"),
    ("nan.txt", b"0.2\nnan\n", "line 2: nan is not a finite number"),
    ("inf.txt", b"0.2\n0.3 inf 0.4\n", "line 2: inf is not a finite number"),
    ("pair.txt", b"0.2\n0.3 0.4\n", "line 2 has 2 numbers"),
    ("binary.txt", b"\xff\xfe\x00\x81", "not a text file"),
    ("empty.json", b"", "empty"),
    ("syntax.json", b'{"format": "celviewer-ramp",\n "version": 1, "texels": [0.2, }',
     "not valid JSON (line 2"),
    ("deep.json", b"[" * 100_000 + b"]" * 100_000, "not valid JSON (nested too deeply)"),
    ("hugeint.json", b"[" + b"9" * 5000 + b", 0.5]", "not valid JSON (a number is too long)"),
    ("string.json", b'"hello"', "not a str"),
    ("format.json", b'{"texels": [0.2, 0.5]}', "not a celviewer ramp"),
    ("noversion.json", b'{"format": "celviewer-ramp", "texels": [0.2, 0.5]}', "no ramp version"),
    ("future.json", b'{"format": "celviewer-ramp", "version": 2, "texels": [0.2, 0.5]}',
     "newer celviewer (ramp version 2"),
    ("notexels.json", b'{"format": "celviewer-ramp", "version": 1}', "no \"texels\""),
    ("texeldict.json", b'{"format": "celviewer-ramp", "version": 1, "texels": {}}',
     "must be a list"),
    ("pairs.json", b"[[0.2, 0.2], [0.5, 0.5]]", "texel 0 must be a grey or [r, g, b]"),
    ("bool.json", b"[0.2, true]", "texel 1 must be a number"),
    ("text.json", b'[0.2, "0.5"]', "texel 1 must be a number"),
    ("range.json", b"[0.2, [0.5, 1.25, 0.5]]", "texel 1: value 1.25 is outside 0..1"),
    ("nan.json", b"[0.2, NaN]", "texel 1: nan is not a finite number"),
    ("overflow.json", b"[0.2, 1e400]", "texel 1: inf is not a finite number"),
    ("one.json", b"[0.5]", "1 texel"),
    ("many.json", json.dumps([0.5] * 300).encode(), "300 texels; a ramp needs 2 to 256"),
    ("empty-list.json", b"[]", "0 texels"),
    ("empty.png", b"", "empty"),
    ("text.png", b"this is not an image", "not a PNG image"),
    ("truncated.png", _truncated_png(), "damaged PNG"),
    ("header.png", _png(np.full((1, 16), 128, np.uint8))[:20], "damaged PNG"),
    ("pixels.png", _png_header_only(16, 1), "damaged PNG"),
    ("chunk.png", _bad_chunk_png(), "damaged PNG"),
    ("wide.png", _png_header_only(300, 1), "300x1 pixels, so it has 300 texels"),
    ("dot.png", _png(np.zeros((1, 1), np.uint8)), "1x1 pixels, so it has 1 texel;"),
    ("huge.png", _png_header_only(100_000, 100_000), "far too large"),
    ("tall.png", _png_header_only(1, 1000), "1x1000 pixels"),
    ("ramp.bmp", b"BM", "unsupported ramp file type '.bmp'"),
    ("ramp", b"0.5\n0.5\n", "unsupported ramp file type without an extension"),
]


@pytest.mark.parametrize("name, content, fragment", ERROR_CASES,
                         ids=[case[0] for case in ERROR_CASES])
def test_load_errors(tmp_path: Path, name: str, content: bytes | None, fragment: str) -> None:
    path = tmp_path / name
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(RampError) as error:
        load_ramp(path)
    message = str(error.value)
    assert message.startswith(f"{name}: "), message
    assert fragment in message, message
    assert "\n" not in message and "Traceback" not in message and str(tmp_path) not in message


def test_load_a_folder(tmp_path: Path) -> None:
    (tmp_path / "folder.png").mkdir()
    with pytest.raises(RampError, match=r"folder\.png: is a folder"):
        load_ramp(tmp_path / "folder.png")
