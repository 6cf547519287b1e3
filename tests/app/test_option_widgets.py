"""The option widgets draw from their declarations, without a window."""

from __future__ import annotations

from celviewer.app.panels import option_widgets as widgets
from celviewer.options import Light, Settings, to_dict


def test_every_widget_draws_and_leaves_untouched_settings_alone(frame: None) -> None:
    settings = Settings()
    settings.lights.append(Light(kind="point"))
    before = to_dict(settings)
    results = [
        widgets.slider_option(settings, "outline.width", "width", "%.1f"),
        widgets.slider_option(settings, "lights.radius", "radius", index=1),
        widgets.drag_option(settings, "camera.distance", "distance", 0.01),
        widgets.vector_option(settings, "lights.vector", "vector", 0.01, index=0),
        widgets.colour_option(settings, "outline.color", "colour", alpha=True),
        widgets.size_option(settings, "export.size", "size"),
        widgets.combo_option(settings, "view.msaa", "MSAA", ["off", "2x", "4x"]),
        widgets.radio_option(settings, "outline.method", "method"),
        widgets.checkbox_option(settings, "lights.enabled", "on", index=0),
    ]
    assert results == [None] * len(results)
    assert to_dict(settings) == before


def test_apply_sets_a_valid_value_and_refuses_with_the_sentence() -> None:
    settings = Settings()
    assert widgets.apply_gui_value(settings, "outline.width", 48.0) is None  # past the slider
    assert settings.outline.width == 48.0
    assert widgets.apply_gui_value(settings, "outline.width", 65.0) == \
        "outline.width must be between 0 and 64 pixels, got 65.0"
    assert settings.outline.width == 48.0
    assert widgets.apply_gui_value(settings, "view.msaa", 3) == "view.msaa must be 0, 2 or 4, got 3"
    assert widgets.apply_gui_value(settings, "lights.radius", 0.5, 0) is None
    assert settings.lights[0].radius == 0.5
    assert widgets.apply_gui_value(settings, "lights.radius", 0.5, 4) == \
        "lights[4].radius names no light"
