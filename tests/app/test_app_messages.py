"""Messages, screenshots' file names, and the gizmo shape batch."""

from __future__ import annotations

import numpy as np
from PIL import Image

from celviewer.app.messages import INFO_SECONDS, Messages
from celviewer.app.output.screenshots import save_screenshot
from celviewer.app.viewport.gizmos import ShapeBatch, build_gizmos
from celviewer.app.viewport.input import ViewportView
from celviewer.options import CameraSettings, Light


def test_errors_stay_until_dismissed_and_confirmations_fade():
    messages = Messages()
    messages.info("Saved")
    messages.error("cow.obj: is broken.")
    shown = messages.visible()
    assert [m.level for m in shown] == ["error", "info"]
    later = shown[0].created + INFO_SECONDS + 1
    assert [m.text for m in messages.visible(later)] == ["cow.obj: is broken."]
    messages.dismiss(messages.visible(later)[0])
    assert messages.visible(later) == []
    assert messages.last_error == "cow.obj: is broken."


def test_a_new_error_replaces_the_old_one():
    messages = Messages()
    messages.error("first")
    messages.error("second")
    assert [m.text for m in messages.visible()] == ["second"]


def test_screenshots_are_numbered_and_never_overwritten(tmp_path):
    rgba = np.zeros((4, 6, 4), dtype=np.uint8)
    rgba[..., 3] = 255
    first = save_screenshot(rgba, str(tmp_path / "shots"), "spot", keep_alpha=False)
    second = save_screenshot(rgba, str(tmp_path / "shots"), "spot", keep_alpha=True)
    assert (first.name, second.name) == ("spot-0001.png", "spot-0002.png")
    assert Image.open(first).mode == "RGB" and Image.open(second).mode == "RGBA"
    assert Image.open(first).size == (6, 4)


def test_shape_batch_builds_two_triangles_per_shape():
    batch = ShapeBatch()
    batch.line(np.array([0.0, 0.0]), np.array([10.0, 0.0]), 2.0, (1, 1, 1, 1))
    batch.line(np.array([5.0, 5.0]), np.array([5.0, 5.0]), 2.0, (1, 1, 1, 1))  # empty
    batch.disc(np.array([5.0, 5.0]), 4.0, (1, 0, 0, 1))
    vertices = batch.vertices()
    assert vertices.shape == (12, 10)
    # The line quad reaches one pixel beyond its half width, for anti-aliasing.
    assert vertices[:6, 1].max() == 2.0 and vertices[:6, 1].min() == -2.0


def test_a_polyline_is_the_segments_between_consecutive_visible_points_drawn_one_by_one():
    """The batched polyline (one array operation for a whole circle) makes the same vertices,
    to the bit, in the same order, as drawing each kept segment with ``line``; a segment
    with a hidden end and an empty one are left out, the closing one kept when closed."""
    angles = np.linspace(0.0, 2.0 * np.pi, 12, endpoint=False)
    points = np.c_[100 + 40.3 * np.cos(angles), 80 - 25.7 * np.sin(angles)]
    points[5] = points[4]  # an empty segment
    visible = np.ones(12, bool)
    visible[[2, 8]] = False
    for closed in (True, False):
        batched = ShapeBatch(1.25)
        batched.polyline(points, visible, 1.5, (1.0, 0.5, 0.25, 0.6), closed=closed)
        one_by_one = ShapeBatch(1.25)
        for index in range(12 if closed else 11):
            following = (index + 1) % 12
            if visible[index] and visible[following]:
                one_by_one.line(points[index], points[following], 1.5, (1.0, 0.5, 0.25, 0.6))
        expected = one_by_one.vertices()
        assert len(expected) == 6 * (7 if closed else 6)
        assert np.array_equal(batched.vertices(), expected)


def test_the_selected_point_light_shows_its_radius_handle():
    view = ViewportView.of(CameraSettings(), (400, 300))
    lights = [Light(kind="point", vector=(0.0, 0.0, 0.0), radius=0.5), Light()]
    plain = len(build_gizmos(lights, view, None).vertices())
    selected = len(build_gizmos(lights, view, 0).vertices())
    assert selected > plain > 0


def test_confirmations_on_one_topic_replace_each_other_and_success_clears_errors():
    messages = Messages()
    messages.info("Outline 4 px", topic="outline")
    messages.info("Outline 5 px", topic="outline")
    messages.info("Saved")
    assert [m.text for m in messages.visible()] == ["Saved", "Outline 5 px"]
    messages.error("cow.obj: is broken.")
    messages.clear_errors()
    assert all(m.level == "info" for m in messages.visible())
    assert messages.last_error == "cow.obj: is broken."
