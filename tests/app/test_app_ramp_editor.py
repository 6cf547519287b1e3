"""Ramp editor painting maths: a stroke across the bars sets several texels."""

from __future__ import annotations

import pytest

from celviewer.app.panels.ramp_editor import (
    BarLayout,
    bar_height,
    paint_stroke,
    to_greyscale,
    with_value,
)

# 16 bars of 10 px over x in [100, 260), values from y = 50 (1.0) to y = 150 (0.0).
LAYOUT = BarLayout(left=100.0, top=50.0, width=160.0, height=100.0, count=16)
GREY = [(0.5, 0.5, 0.5)] * 16


def test_layout_maps_pixels_to_texels_and_values():
    assert LAYOUT.texel_at(100.0) == 0
    assert LAYOUT.texel_at(109.9) == 0
    assert LAYOUT.texel_at(110.0) == 1
    assert LAYOUT.texel_at(50.0) == 0 and LAYOUT.texel_at(500.0) == 15
    assert LAYOUT.texel_centre(3) == 135.0
    assert LAYOUT.value_at(50.0) == 1.0
    assert LAYOUT.value_at(150.0) == 0.0
    assert LAYOUT.value_at(80.0) == pytest.approx(0.7)
    assert LAYOUT.value_at(0.0) == 1.0 and LAYOUT.value_at(400.0) == 0.0
    assert LAYOUT.bar_top(0.7) == pytest.approx(80.0)


def test_a_press_sets_the_texel_under_the_pointer():
    painted = paint_stroke(GREY, LAYOUT, (135.0, 120.0), (135.0, 120.0))
    assert painted[3] == (0.3, 0.3, 0.3)
    assert painted[:3] == GREY[:3] and painted[4:] == GREY[4:]


def test_a_fast_horizontal_sweep_sets_every_texel_it_crosses():
    """Two frames apart the pointer jumped from texel 2 to texel 9: all of 2..9 are set."""
    painted = paint_stroke(GREY, LAYOUT, (125.0, 70.0), (195.0, 70.0))
    assert all(t == (0.8, 0.8, 0.8) for t in painted[2:10])
    assert painted[:2] == GREY[:2] and painted[10:] == GREY[10:]


def test_a_diagonal_sweep_interpolates_the_height_at_each_texel_centre():
    painted = paint_stroke(GREY, LAYOUT, (105.0, 150.0), (255.0, 50.0))  # texel 0 to 15
    values = [t[0] for t in painted]
    assert values[0] == 0.0 and values[15] == 1.0
    assert values == sorted(values)
    assert values[8] == pytest.approx((185.0 - 105.0) / 150.0, abs=1e-3)


def test_a_sweep_backwards_works_the_same():
    forward = paint_stroke(GREY, LAYOUT, (125.0, 70.0), (195.0, 140.0))
    backward = paint_stroke(GREY, LAYOUT, (195.0, 140.0), (125.0, 70.0))
    assert forward == backward


def test_painting_does_not_touch_the_input_list():
    texels = list(GREY)
    paint_stroke(texels, LAYOUT, (105.0, 50.0), (255.0, 50.0))
    assert texels == GREY


def test_rgb_painting_keeps_the_hue():
    warm = [(1.0, 0.5, 0.25)] * 16
    painted = paint_stroke(warm, LAYOUT, (135.0, 110.0), (135.0, 110.0), colour=True)
    assert painted[3] == (0.4, 0.2, 0.1)
    assert bar_height(painted[3], colour=True) == 0.4


def test_with_value():
    assert with_value((0.2, 0.4, 0.8), 0.5, colour=False) == (0.5, 0.5, 0.5)
    assert with_value((0.0, 0.0, 0.0), 0.5, colour=True) == (0.5, 0.5, 0.5)
    assert with_value((0.2, 0.4, 0.8), 1.0, colour=True) == (0.25, 0.5, 1.0)


def test_to_greyscale_uses_luminance():
    assert to_greyscale([(1.0, 1.0, 1.0), (1.0, 0.0, 0.0)]) == [(1.0, 1.0, 1.0),
                                                                (0.213, 0.213, 0.213)]
