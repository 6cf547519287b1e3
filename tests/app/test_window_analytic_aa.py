"""The window's analytic anti-aliasing choice (``view.window_aa = "analytic"``): a full frame
draws without MSAA and with the lines' own coverage; a moving frame drops it with MSAA."""

from __future__ import annotations

from types import SimpleNamespace

from celviewer.app.viewport.motion import MotionQuality
from celviewer.options import Settings


def renderer() -> SimpleNamespace:
    mesh = SimpleNamespace(triangle_count=1000)
    return SimpleNamespace(mesh=mesh, copy_mesh=lambda level: None)


def test_a_full_frame_draws_the_lines_coverage_instead_of_msaa():
    settings = Settings()
    settings.view.window_aa = "analytic"
    quality = MotionQuality().frame(settings, renderer(), moving=False)
    assert quality.analytic and not quality.fxaa
    # the exports' default: no multisampling, the lines' coverage and one-pixel band edges
    assert quality.settings.view.msaa is None
    assert settings.view.msaa is None  # the settings themselves are untouched


def test_msaa_off_or_a_moving_frame_draws_no_anti_aliasing():
    settings = Settings()
    settings.view.window_aa = "analytic"
    moving = MotionQuality().frame(settings, renderer(), moving=True)
    assert not moving.analytic and moving.settings.view.msaa == 0
    settings.view.msaa = 0
    assert not MotionQuality().frame(settings, renderer(), moving=False).analytic


def test_the_other_choices_do_not_ask_for_it():
    settings = Settings()
    for choice in ("export", "msaa2", "fxaa"):
        settings.view.window_aa = choice
        assert not MotionQuality().frame(settings, renderer(), moving=False).analytic
