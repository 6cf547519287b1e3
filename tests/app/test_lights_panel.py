"""The Lights section's shadow controls (issue 24), headless ImGui driven by real mouse
events: the Shadows box turns cast shadows on and shows their softness, bias and map size;
a light's "casts a shadow" box takes that light's shadow away and its row says so."""

from __future__ import annotations

from types import SimpleNamespace

from imgui_bundle import imgui
from imgui_events import click_square

from celviewer.app.panels import lights as lights_panel
from celviewer.options import Light, Settings


class Messages:
    def __init__(self) -> None:
        self.errors: list[str] = []

    def error(self, text: str) -> None:
        self.errors.append(text)


def _texts(draw_calls: list[str]):
    """ImGui's text draw list is not readable here: the rows' labels are found by what the
    section asks ``imgui.selectable`` to draw."""
    real = imgui.selectable

    def selectable(label, *args, **kwargs):
        draw_calls.append(label)
        return real(label, *args, **kwargs)

    return selectable


def test_the_shadows_box_and_a_lights_casts_box_edit_the_settings(window_frames,
                                                                  monkeypatch) -> None:
    settings = Settings()
    settings.lights = [Light(kind="directional", vector=(0.0, 1.0, 0.0)),
                       Light(kind="point", vector=(0.5, 0.5, 0.5), radius=2.0)]
    state = SimpleNamespace(settings=settings, messages=Messages(), selected=None,
                            light_rects={})
    actions = SimpleNamespace(commands=SimpleNamespace(add_light=lambda kind: None,
                                                       remove_light=lambda index: None))
    labels: list[str] = []
    monkeypatch.setattr(imgui, "selectable", _texts(labels))

    def draw() -> None:
        imgui.set_next_window_pos(imgui.ImVec2(0, 0))
        imgui.set_next_window_size(imgui.ImVec2(400, 700))
        imgui.begin("lights")
        lights_panel.draw_lights_section(state, actions)
        imgui.end()

    for _ in range(3):
        window_frames(draw)
    assert "casts/0" not in state.light_rects  # a light's details show once it is selected
    click_square(window_frames, draw, state.light_rects["shadows"])
    assert settings.shadows.enabled is True
    state.selected = 1
    window_frames(draw)
    click_square(window_frames, draw, state.light_rects["casts/1"])
    assert [light.shadow for light in settings.lights] == [True, False]
    labels.clear()
    window_frames(draw)
    assert labels[:2] == ["1  directional", "2  point  (no shadow)"]
    click_square(window_frames, draw, state.light_rects["casts/1"])
    click_square(window_frames, draw, state.light_rects["shadows"])
    assert settings.shadows.enabled is False and settings.lights[1].shadow is True
    assert state.messages.errors == []
