"""Every ramp source (a preset, a .png, .txt or .json texel file, a GIMP .ggr gradient) works
wherever a ramp is accepted: the global ``--ramp``, a material's own ramp
(``--material NAME:ramp=...``, the session's overrides) and the window's Load ramp
(tests/app/test_app_ramp_stops.py). A limit
is named in the terms of what the user gave (a gradient's segments), never as a flag the
user did not use."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from materialfixtures import solid, write_two_material_obj

from celviewer.cli import main
from celviewer.cli_render import build_render_parser
from celviewer.cli_settings import resolve_settings
from celviewer.core.errors import CelviewerError
from celviewer.core.shading.ggr import MAX_SEGMENTS, load_ramp_spec
from celviewer.core.shading.ramp import ramp_from_spec, save_ramp
from celviewer.options import MAX_TEXELS, material_settings, settings_problem


def _flat_segments(count: int) -> bytes:
    """A GIMP gradient of ``count`` flat segments of alternating greys: as stops, one per
    segment."""
    rows = []
    for k in range(count):
        grey = 0.2 if k % 2 else 0.8
        left, right = k / count, (k + 1) / count
        rows.append(f"{left:.9f} {(left + right) / 2:.9f} {right:.9f} {grey} {grey} {grey} 1 "
                    f"{grey} {grey} {grey} 1 0 0")
    return ("GIMP Gradient\nName: many\n" + f"{count}\n" + "\n".join(rows) + "\n").encode()


@pytest.fixture
def sources(tmp_path: Path) -> dict[str, str]:
    """One ramp of each kind, as the user names it."""
    warm = ramp_from_spec("warm-cool")
    for suffix in (".png", ".txt", ".json"):
        save_ramp(warm, tmp_path / f"warm{suffix}")
    (tmp_path / "two.ggr").write_bytes(b"GIMP Gradient\n2\n"
                                       b"0 0.25 0.5 0.3 0.3 0.3 1 0.3 0.3 0.3 1 0 0\n"
                                       b"0.5 0.75 1 0.9 0.9 0.9 1 0.9 0.9 0.9 1 0 0\n")
    (tmp_path / "many.ggr").write_bytes(_flat_segments(MAX_TEXELS + 44))
    return {"preset": "anime", **{kind: str(tmp_path / f"warm.{kind}")
                                  for kind in ("png", "txt", "json")},
            "ggr": str(tmp_path / "two.ggr"), "ggr of 300 segments": str(tmp_path / "many.ggr")}


KINDS = ["preset", "png", "txt", "json", "ggr", "ggr of 300 segments"]


@pytest.mark.parametrize("kind", KINDS)
def test_every_source_is_a_global_and_a_material_ramp(tmp_path: Path, sources: dict[str, str],
                                                      capsys: pytest.CaptureFixture[str],
                                                      kind: str) -> None:
    spec = sources[kind]
    expected = load_ramp_spec(spec, 16).ramp.to_settings()
    args = build_render_parser().parse_args(["m.obj", "-o", "x.png", "--ramp", spec,
                                             "--material", f"left:ramp={spec}"])
    settings = resolve_settings(args)
    assert settings_problem(settings) is None
    assert np.allclose(settings.ramp.texels, expected)
    assert np.allclose(material_settings(settings, "left").ramp.texels, expected)
    mesh = write_two_material_obj(tmp_path, solid((255, 0, 0, 255)), solid((0, 255, 0, 255)))
    out = tmp_path / "out.png"
    code = main(["render", str(mesh), "-o", str(out), "--size", "48x36", "--msaa", "0",
                 "--ramp", spec, "--material", f"right:ramp={spec}"])
    err = capsys.readouterr().err
    assert code == 0 and out.is_file() and err == "", err


def test_a_gradient_of_more_stops_than_a_ramp_holds_is_kept_as_its_texels(
        sources: dict[str, str]) -> None:
    loaded = load_ramp_spec(sources["ggr of 300 segments"], 32)
    assert loaded.stops == [] and loaded.ramp.count == 32
    # sampled at the texel centres: alternating greys, as the segments are
    assert {round(float(v), 3) for v in loaded.ramp.texels[:, 0]} == {0.2, 0.8}


def test_a_gradient_past_the_limit_is_refused_in_its_own_terms(tmp_path: Path,
                                                               capsys: pytest.CaptureFixture[str]
                                                               ) -> None:
    path = tmp_path / "vast.ggr"
    path.write_bytes(_flat_segments(MAX_SEGMENTS + 1))
    mesh = write_two_material_obj(tmp_path, solid((255, 0, 0, 255)), solid((0, 255, 0, 255)))
    sentence = f"vast.ggr: has {MAX_SEGMENTS + 1} segments; a gradient needs 1 to " \
        f"{MAX_SEGMENTS}."
    for flags, where in ((["--ramp", str(path)], ""),
                         (["--material", f"left:ramp={path}"], "--material left: ")):
        code = main(["render", str(mesh), "-o", str(tmp_path / "o.png"), *flags])
        err = capsys.readouterr().err.strip()
        assert code == 2, err
        assert err == f"celviewer: {where}{sentence}", err
    with pytest.raises(CelviewerError, match="segments; a gradient needs"):
        load_ramp_spec(str(path))
