"""The export machinery without OpenGL: turntable angles, output names, sheet layout."""

from __future__ import annotations

import numpy as np
import pytest

from celviewer.core.errors import CelviewerError
from celviewer.export.plan import check_outputs, expand, frame_digits, job_outputs, output_kind
from celviewer.export.sheet import compose_sheet, label_height, sheet_size
from celviewer.export.turntable import turned_settings, turntable_angles
from celviewer.options import Light, Settings


def test_angles_end_one_step_before_the_first():
    angles = turntable_angles(12)
    assert angles[0] == 0.0 and angles[1] == 30.0 and angles[-1] == 330.0


def test_a_full_turn_is_the_starting_view_again():
    settings = Settings()
    settings.camera.azimuth, settings.camera.target = 25.0, (0.1, 0.2, 0.3)
    settings.lights = [Light(), Light(kind="point", vector=(1.0, 0.5, -0.2), radius=3.0)]
    turned = turned_settings(settings, 360.0)
    assert turned.camera.azimuth == pytest.approx(25.0)
    for before, after in zip(settings.lights, turned.lights, strict=True):
        assert after.vector == pytest.approx(before.vector, abs=1e-12)
        assert (after.kind, after.radius) == (before.kind, before.radius)


def test_lights_turn_with_the_camera():
    """A quarter turn carries the eye from +Z to +X: a light at +Z goes to +X too."""
    settings = Settings()
    settings.lights = [Light(vector=(0.0, 0.3, 1.0))]
    turned = turned_settings(settings, 90.0)
    assert turned.camera.azimuth == pytest.approx(90.0)
    assert turned.lights[0].vector == pytest.approx((1.0, 0.3, 0.0), abs=1e-12)
    assert settings.lights[0].vector == (0.0, 0.3, 1.0)  # the original is left alone


def test_frame_names_are_zero_padded():
    kind = output_kind("out/{stem}-{frame}.png", 12)
    names = [p.name for p in job_outputs("out/{stem}-{frame}.png", "cow", kind, 12)]
    assert names[0] == "cow-0000.png" and names[-1] == "cow-0011.png"
    assert frame_digits(100000) == 5
    assert expand("a{b}/{stem}.png", "x") .as_posix() == "a{b}/x.png"


@pytest.mark.parametrize(("template", "turntable", "kind"), [
    ("a.png", None, "png"), ("a.PNG", 4, "animated"), ("a.gif", 4, "animated"),
    ("a.webp", 4, "animated"), ("a.mp4", 4, "video"), ("a.webm", 4, "video"),
    ("a{frame}.png", 4, "frames"),
])
def test_output_kinds(template, turntable, kind):
    assert output_kind(template, turntable).kind == kind


def test_existing_outputs_are_refused_unless_forced(tmp_path):
    (tmp_path / "b.png").write_bytes(b"x")
    outputs = [("m.obj", tmp_path / "a.png"), ("m.obj", tmp_path / "b.png")]
    with pytest.raises(CelviewerError, match=r"b\.png: already exists"):
        check_outputs(outputs, force=False)
    check_outputs(outputs, force=True)


def test_sheet_layout():
    cells = [np.full((20, 30, 4), value, np.uint8) for value in (0, 128, 255)]
    sheet = compose_sheet(cells, ["a", "b", "a very long label that does not fit"])
    assert sheet.shape == (20 + label_height(20), 90, 4)
    assert sheet_size((30, 20), 3) == (90, 20 + label_height(20))
    for k, cell in enumerate(cells):
        assert np.array_equal(sheet[:20, 30 * k:30 * (k + 1)], cell)
    five = compose_sheet([cells[0]] * 5, list("abcde"))
    assert five.shape[:2] == (2 * (20 + label_height(20)), 3 * 30)
