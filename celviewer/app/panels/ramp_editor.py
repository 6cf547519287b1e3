"""The ramp editor: the artist's main tool.

The sharp lighting map (article 2.2.1) is shown four ways: the band strip with
the ramp's stops beneath it (``ramp_stops``: drag, click, add, remove), a strip of
its texel colours (click one to edit its colour), bars whose heights are the texel
values (drag across them to paint several texels in one stroke, live), and a plot
of the value the renderer picks for each N.L with the band edges marked. Band count,
presets, interpolation, greyscale/RGB and ramp files live here too. A texel edit
turns the ramp into an explicit texel list (no stops); any edit labels the ramp
"<source> (modified)", which is what the combo shows and a session saves.

The painting maths at the top is pure, so strokes are unit-tested.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from imgui_bundle import imgui, implot

from celviewer.app.gui.widgets import PathField, tooltip, ui_scale
from celviewer.app.panels.ramp_stops import StopStrip, ensure_stops, recolour_stop
from celviewer.core.shading import stops as ramp_stops
from celviewer.core.shading.ggr import load_ramp_spec
from celviewer.core.shading.ramp import PRESETS, Ramp, ramp_index
from celviewer.options import MAX_TEXELS, MIN_TEXELS, Color3, RampSettings, Settings

# --- painting maths ------------------------------------------------------------------------------


@dataclass(frozen=True)
class BarLayout:
    """Where the bars are drawn: ``count`` equal columns over ``width`` pixels; a value
    of 1 reaches the top, 0 the bottom."""

    left: float
    top: float
    width: float
    height: float
    count: int

    def texel_at(self, x: float) -> int:
        column = math.floor((x - self.left) / self.width * self.count)
        return min(max(column, 0), self.count - 1)

    def texel_centre(self, index: int) -> float:
        return self.left + (index + 0.5) * self.width / self.count

    def value_at(self, y: float) -> float:
        return min(max(1.0 - (y - self.top) / self.height, 0.0), 1.0)

    def bar_top(self, value: float) -> float:
        return self.top + (1.0 - value) * self.height


def with_value(texel: Color3, value: float, colour: bool, hue_from: Color3 | None = None) \
        -> Color3:
    """``texel`` brought to ``value``: a grey, or in RGB mode the same hue and
    saturation with its brightest channel at ``value`` (HSV value). ``hue_from`` is the
    texel as the stroke found it: taking the hue from there keeps it when a drag passes
    through black or values small enough for rounding to change the hue."""
    value = round(value, 3)
    source = hue_from if hue_from is not None else texel
    brightest = max(source)
    if not colour or brightest <= 0.0:
        return (value, value, value)
    scale = value / brightest
    r, g, b = (round(min(c * scale, 1.0), 3) for c in source)
    return (r, g, b)


def bar_height(texel: Color3, colour: bool) -> float:
    return max(texel) if colour else texel[0]


def paint_stroke(texels: list[Color3], layout: BarLayout, start: tuple[float, float],
                 end: tuple[float, float], *, colour: bool = False,
                 base: list[Color3] | None = None) -> list[Color3]:
    """The texels after the pointer moved from ``start`` to ``end`` while painting.

    Every texel whose column the segment crosses takes the height of the segment
    above the column's centre, so a fast sweep sets all the texels in between, not
    only the ones the pointer happened to be over in two frames.
    """
    result = list(texels)
    (x0, y0), (x1, y1) = start, end
    first, last = sorted((layout.texel_at(x0), layout.texel_at(x1)))
    for index in range(first, last + 1):
        if x1 == x0:
            y = y1
        else:
            t = min(max((layout.texel_centre(index) - x0) / (x1 - x0), 0.0), 1.0)
            y = y0 + t * (y1 - y0)
        result[index] = with_value(result[index], layout.value_at(y), colour,
                                   base[index] if base is not None else None)
    return result


MODIFIED = " (modified)"


def modified_label(source: str) -> str:
    """What the combo shows and a session saves after an edit: "article (modified)"."""
    return source if source.endswith(MODIFIED) else source + MODIFIED


def shown_name(source: str) -> str:
    """A source as the combo shows it: a preset's name, a file's name."""
    base = source.removesuffix(MODIFIED)
    name = base if base in PRESETS or ("/" not in base and "\\" not in base) else Path(base).name
    return name + (MODIFIED if source.endswith(MODIFIED) else "")


def to_greyscale(texels: list[Color3]) -> list[Color3]:
    """Each texel replaced by its luminance (Rec. 709 weights)."""
    greys = []
    for r, g, b in texels:
        grey = round(0.2126 * r + 0.7152 * g + 0.0722 * b, 3)
        greys.append((grey, grey, grey))
    return greys


# --- the widget ----------------------------------------------------------------------------------

# Heights in pixels at 100 % display scale.
_BAR_HEIGHT = 120.0
_STRIP_HEIGHT = 18.0
_PLOT_HEIGHT = 150.0
_CHANNEL_COLOURS = ((0.95, 0.3, 0.3, 1.0), (0.3, 0.85, 0.35, 1.0), (0.35, 0.55, 1.0, 1.0))


def _u32(r: float, g: float, b: float, a: float = 1.0) -> int:
    return imgui.color_convert_float4_to_u32(imgui.ImVec4(r, g, b, a))


class RampEditor:
    """Draws the editor and edits ``settings.ramp`` in place.

    ``load`` and ``save`` take a file path; ``browse`` opens a native dialog for
    ``"load"`` or ``"save"`` (None where no dialog exists).
    """

    def __init__(self, load: Callable[[str], None], save: Callable[[str], None],
                 browse: Callable[[str], None] | None) -> None:
        self._load, self._save, self._browse = load, save, browse
        self.file_field = PathField("ramp_file", "ramp.png, .txt, .json or .ggr")
        self.selected_texel = 0
        self.colour_mode: bool | None = None  # None: follow the ramp (RGB if it is not grey)
        #: Bars rectangle in window pixels (x0, y0, x1, y1), as last drawn.
        self.bars_rect: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
        self._stroke_last: tuple[float, float] | None = None
        self._stroke_base: list[Color3] | None = None
        self.stop_strip = StopStrip()
        # Resizing resamples from the ramp as it was before the first resize, so going
        # 16 -> 17 -> 16 gives the original back instead of accumulating rounding.
        self._resize_base: tuple[list[Color3], list[Color3]] | None = None

    def draw(self, settings: Settings) -> None:
        ramp = settings.ramp
        before = (list(ramp.texels), list(ramp.stops), ramp.interpolation)
        picked = self._draw_header(settings)
        # Everything above the bars keeps its height whatever the edit, so a bar stroke
        # never finds the bars moved under the pointer; rows that come and go sit below.
        self.stop_strip.draw(ramp)
        texels = [(r, g, b) for r, g, b in ramp.texels]
        colour = self.is_colour(texels)
        self.selected_texel = min(self.selected_texel, len(texels) - 1)
        edited = self._draw_strip(texels)
        edited = self._draw_bars(edited, colour)
        if edited == texels:
            self._draw_stop_colour(ramp)
        if colour:
            edited = self._draw_texel_colour(edited)
        if edited != texels:  # a direct texel edit: the ramp becomes an explicit texel list
            ramp.texels, ramp.stops = edited, []
        if not picked and before != (list(ramp.texels), list(ramp.stops), ramp.interpolation):
            ramp.source = modified_label(ramp.source)
        self._draw_plot(ramp.texels, colour)
        self._draw_files()

    def is_colour(self, texels: list[Color3]) -> bool:
        """RGB editing: as the user chose, else whenever the ramp is not grey."""
        if self.colour_mode is not None:
            return self.colour_mode
        return not all(r == g == b for r, g, b in texels)

    # --- parts --------------------------------------------------------------------------------

    def _draw_header(self, settings: Settings) -> bool:
        """Preset, texel count, RGB and interpolation; True when a preset was picked."""
        ramp = settings.ramp
        picked = False
        imgui.set_next_item_width(imgui.get_content_region_avail().x * 0.45)
        if imgui.begin_combo("##preset", shown_name(ramp.source) or "Preset..."):
            for name in PRESETS:
                if imgui.selectable(name, name == ramp.source)[0]:
                    ramp_stops.apply_loaded(ramp, load_ramp_spec(name), name)
                    self.colour_mode = None
                    picked = True
            imgui.end_combo()
        tooltip("Start from a built-in ramp; after an edit this says \"(modified)\"")
        imgui.same_line()
        imgui.set_next_item_width(imgui.get_content_region_avail().x * 0.5)
        changed, count = imgui.input_int("texels", len(ramp.texels))
        tooltip("Band count: the ramp's width in texels (the article uses 16); with stops\n"
                "a re-bake, so 16 -> 4 -> 16 gives the same ramp back")
        if changed:
            self._resize(ramp, int(np.clip(count, MIN_TEXELS, MAX_TEXELS)))
        imgui.same_line()
        toggled, colour_on = imgui.checkbox("RGB", self.is_colour(ramp.texels))
        tooltip("Off: a greyscale ramp (the article's). On: colour per texel")
        if toggled:
            self.colour_mode = colour_on
            if not colour_on:
                if ramp.stops:
                    greys = to_greyscale([c for _p, c in ramp.stops])
                    ramp_stops.set_stops(ramp, [(p, g) for (p, _c), g in
                                                zip(ramp.stops, greys, strict=True)])
                else:
                    ramp.texels = to_greyscale(ramp.texels)
        items: list[str] = list(ramp_stops.INTERPOLATIONS)
        imgui.set_next_item_width(imgui.get_content_region_avail().x * 0.45)
        changed, chosen = imgui.combo("interpolation", items.index(ramp.interpolation), items)
        tooltip("How the stops blend (Blender's ColorRamp): constant bands, or linear\n"
                "or eased gradients between stops (a texel list gets a stop per band)")
        if changed:
            ensure_stops(ramp)
            ramp_stops.set_stops(ramp, ramp.stops, items[chosen])
        return picked

    def _draw_stop_colour(self, ramp: RampSettings) -> None:
        index = self.stop_strip.selected
        if not ramp.stops or index is None or index >= len(ramp.stops):
            return
        position, colour = ramp.stops[index]
        changed, picked = imgui.color_edit3(f"band {index} (from {position:.3g})", list(colour))
        tooltip("Colour of the band selected in the strip above (one pick colours it all)")
        if changed:
            rgb = (round(picked[0], 4), round(picked[1], 4), round(picked[2], 4))
            ramp_stops.set_stops(ramp, recolour_stop(ramp.stops, index, rgb))
            if rgb[0] != rgb[1] or rgb[1] != rgb[2]:
                self.colour_mode = None

    def delete_selected_stop(self, settings: Settings) -> bool:
        """Delete pressed: remove the selected stop if the strip has focus."""
        if self.stop_strip.delete_selected(settings.ramp):
            settings.ramp.source = modified_label(settings.ramp.source)
            return True
        return False

    def _resize(self, ramp: RampSettings, count: int) -> None:
        """With stops: a re-bake. Without: resample the explicit texels."""
        if count == len(ramp.texels):
            return
        if ramp.stops:
            ramp_stops.resize(ramp, count)
            return
        ramp.texels = self._resampled([(r, g, b) for r, g, b in ramp.texels], count)

    def _resampled(self, texels: list[Color3], count: int) -> list[Color3]:
        if self._resize_base is None or self._resize_base[1] != texels:
            self._resize_base = (texels, texels)
        base = self._resize_base[0]
        resized = Ramp.from_settings(base).resized(count).to_settings()
        self._resize_base = (base, resized)
        return resized

    def _draw_strip(self, texels: list[Color3]) -> list[Color3]:
        strip_height = _STRIP_HEIGHT * ui_scale()
        draw = imgui.get_window_draw_list()
        origin = imgui.get_cursor_screen_pos()
        width = imgui.get_content_region_avail().x
        imgui.invisible_button("##ramp_strip", (width, strip_height))
        layout = BarLayout(origin.x, origin.y, width, strip_height, len(texels))
        for index, texel in enumerate(texels):
            x0 = layout.left + index * width / len(texels)
            x1 = layout.left + (index + 1) * width / len(texels)
            draw.add_rect_filled((x0, origin.y), (x1, origin.y + strip_height), _u32(*texel))
        x0 = layout.left + self.selected_texel * width / len(texels)
        x1 = layout.left + (self.selected_texel + 1) * width / len(texels)
        draw.add_rect((x0, origin.y), (x1, origin.y + strip_height), _u32(1.0, 0.75, 0.1), 0.0,
                      2.0)
        if imgui.is_item_hovered():
            mouse = imgui.get_mouse_pos()
            index = layout.texel_at(mouse.x)
            r, g, b = texels[index]
            n = len(texels)
            imgui.set_tooltip(f"texel {index}: {r:.3g} {g:.3g} {b:.3g}\n"
                              f"used for N.L in [{index / n:.3f}, {(index + 1) / n:.3f})"
                              "\nclick to pick it for colour editing")
            if imgui.is_item_clicked():
                self.selected_texel = index
        return texels

    def _draw_bars(self, texels: list[Color3], colour: bool) -> list[Color3]:
        bars_height = _BAR_HEIGHT * ui_scale()
        draw = imgui.get_window_draw_list()
        origin = imgui.get_cursor_screen_pos()
        width = imgui.get_content_region_avail().x
        imgui.invisible_button("##ramp_bars", (width, bars_height))
        layout = BarLayout(origin.x, origin.y, width, bars_height, len(texels))
        self.bars_rect = (origin.x, origin.y, origin.x + width, origin.y + bars_height)

        mouse = imgui.get_mouse_pos()
        point = (mouse.x, mouse.y)
        if imgui.is_item_active():
            start = self._stroke_last or point
            if self._stroke_base is None or len(self._stroke_base) != len(texels):
                self._stroke_base = list(texels)
            texels = paint_stroke(texels, layout, start, point, colour=colour,
                                  base=self._stroke_base)
            self._stroke_last = point
        else:
            self._stroke_last = self._stroke_base = None
        if imgui.is_item_hovered() and not imgui.is_item_active():
            index = layout.texel_at(mouse.x)
            imgui.set_tooltip(f"texel {index}: {bar_height(texels[index], colour):.3f}\n"
                              "drag up or down to paint; sweep across to set several")

        bottom = origin.y + bars_height
        draw.add_rect_filled((origin.x, origin.y), (origin.x + width, bottom),
                             _u32(0.1, 0.1, 0.12))
        for quarter in (0.25, 0.5, 0.75):
            y = layout.bar_top(quarter)
            draw.add_line((origin.x, y), (origin.x + width, y), _u32(1, 1, 1, 0.12))
        column = width / len(texels)
        gap = 1.0 if column > 4 else 0.0
        for index, texel in enumerate(texels):
            x0 = origin.x + index * column
            top = layout.bar_top(bar_height(texel, colour))
            draw.add_rect_filled((x0 + gap, top), (x0 + column - gap, bottom), _u32(*texel))
            # A bright cap, so that dark bars stay visible against the dark background.
            draw.add_line((x0 + gap, top), (x0 + column - gap, top), _u32(1, 1, 1, 0.75), 2.0)
        for d0, _d1, _rgb in Ramp.from_settings(texels).distinct_bands()[1:]:
            x = origin.x + d0 * width
            draw.add_line((x, origin.y), (x, bottom), _u32(1.0, 0.75, 0.1, 0.9), 1.5)
        draw.add_rect((origin.x, origin.y), (origin.x + width, bottom), _u32(1, 1, 1, 0.3))
        imgui.text_disabled("N.L 0")
        imgui.same_line(max(width - imgui.calc_text_size("1").x, 0.0))
        imgui.text_disabled("1")
        return texels

    def _draw_texel_colour(self, texels: list[Color3]) -> list[Color3]:
        index = self.selected_texel
        changed, picked = imgui.color_edit3(f"texel {index}", list(texels[index]))
        tooltip("Colour of the texel picked in the strip above")
        if changed:
            texels = list(texels)
            texels[index] = (round(picked[0], 3), round(picked[1], 3), round(picked[2], 3))
        return texels

    def _draw_plot(self, texels: list[Color3], colour: bool) -> None:
        count = len(texels)
        values = np.asarray(texels, dtype=np.float64)
        xs = np.append(np.arange(count, dtype=np.float64) / count, 1.0)
        flags = implot.Flags_.no_menus | implot.Flags_.no_box_select | implot.Flags_.no_mouse_text
        if not colour:
            flags |= implot.Flags_.no_legend
        if not implot.begin_plot("##ramp_plot", (-1, _PLOT_HEIGHT * ui_scale()), flags):
            return
        # Lower right: a ramp rises with N.L, so that corner is usually empty.
        implot.setup_legend(implot.Location_.south_east)
        axis_flags = implot.AxisFlags_.lock
        implot.setup_axes("N.L", "value", axis_flags, axis_flags)
        implot.setup_axes_limits(0.0, 1.0, 0.0, 1.05, implot.Cond_.always)
        channels = range(3) if colour else range(1)
        for channel in channels:
            ys = np.append(values[:, channel], values[-1, channel])
            spec = implot.Spec()
            spec.line_color = imgui.ImVec4(*(_CHANNEL_COLOURS[channel] if colour
                                             else (0.9, 0.9, 0.9, 1.0)))
            spec.line_weight = 2.0
            implot.plot_stairs("rgb"[channel] if colour else "value", xs, ys, spec)
        edges = np.array([d0 for d0, _d1, _rgb in Ramp.from_settings(texels).distinct_bands()[1:]],
                         dtype=np.float64)
        if len(edges):
            spec = implot.Spec()
            spec.line_color = imgui.ImVec4(1.0, 0.75, 0.1, 0.8)
            implot.plot_inf_lines("band edges", edges, spec)
        if implot.is_plot_hovered():
            d = float(np.clip(implot.get_plot_mouse_pos().x, 0.0, 1.0))
            index = ramp_index(d, count)
            r, g, b = texels[index]
            angle = math.degrees(math.acos(d))
            imgui.set_tooltip(f"N.L {d:.3f} (light {angle:.1f} deg from the normal)\n"
                              f"texel {index}: {r:.3g} {g:.3g} {b:.3g}")
        implot.end_plot()

    def _draw_files(self) -> None:
        action = self.file_field.draw(("Load", "Save"), browse=self._browse is not None)
        if action == "browse" and self._browse is not None:
            imgui.open_popup("ramp_browse")
        if imgui.begin_popup("ramp_browse"):
            if imgui.selectable("Load a ramp file...", False)[0] and self._browse:
                self._browse("load")
            if imgui.selectable("Save the ramp as...", False)[0] and self._browse:
                self._browse("save")
            imgui.end_popup()
        if action == "Load":
            self._load(self.file_field.path)
        elif action == "Save":
            self._save(self.file_field.path)

