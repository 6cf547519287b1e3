"""Feeds moderngl-window's (pyglet) events into Dear ImGui's IO.

moderngl-window's ``ModernglWindowMixin`` maps only a dozen keys and sets
mouse buttons through the deprecated ``io.mouse_down``; text fields then miss
Ctrl+A/C/V/Z and modifiers. This maps every key ImGui knows, through the input
queue API (``add_key_event``, ``add_mouse_*_event``), by way of the window's own
timestamped queue (``input_queue``: nothing is lost when frames are slow).
"""

from __future__ import annotations

from imgui_bundle import imgui, implot
from moderngl_window.context.base import BaseWindow

# pyglet's key module by way of moderngl-window, which sets pyglet's options (GL error
# checking off) before anything imports pyglet.window.
from moderngl_window.context.pyglet.keys import key as pyglet_keys

from celviewer.app.gui.input_queue import InputQueue
from celviewer.app.gui.theme import apply_theme

Key = imgui.Key


def create_imgui(content_scale: float) -> None:
    """The ImGui and ImPlot contexts, the font and the style, scaled by ``content_scale``
    (the display's DPI scale where the window is in device pixels)."""
    imgui.create_context()
    implot.create_context()
    apply_theme(content_scale)


_NAMED_KEYS = {
    "TAB": Key.tab, "BACKSPACE": Key.backspace, "RETURN": Key.enter, "ENTER": Key.enter,
    "ESCAPE": Key.escape, "INSERT": Key.insert, "DELETE": Key.delete, "SPACE": Key.space,
    "LEFT": Key.left_arrow, "RIGHT": Key.right_arrow, "UP": Key.up_arrow, "DOWN": Key.down_arrow,
    "PAGEUP": Key.page_up, "PAGEDOWN": Key.page_down, "HOME": Key.home, "END": Key.end,
    "NUM_ENTER": Key.keypad_enter, "NUM_DECIMAL": Key.keypad_decimal,
    "NUM_DIVIDE": Key.keypad_divide, "NUM_MULTIPLY": Key.keypad_multiply,
    "NUM_SUBTRACT": Key.keypad_subtract, "NUM_ADD": Key.keypad_add,
    "LCTRL": Key.left_ctrl, "RCTRL": Key.right_ctrl, "LSHIFT": Key.left_shift,
    "RSHIFT": Key.right_shift, "LALT": Key.left_alt, "RALT": Key.right_alt,
    "LCOMMAND": Key.left_super, "RCOMMAND": Key.right_super,
    "GRAVE": Key.grave_accent, "MINUS": Key.minus, "EQUAL": Key.equal,
    "BRACKETLEFT": Key.left_bracket, "BRACKETRIGHT": Key.right_bracket,
    "BACKSLASH": Key.backslash, "SEMICOLON": Key.semicolon, "APOSTROPHE": Key.apostrophe,
    "COMMA": Key.comma, "PERIOD": Key.period, "SLASH": Key.slash,
    "CAPSLOCK": Key.caps_lock, "NUMLOCK": Key.num_lock, "SCROLLLOCK": Key.scroll_lock,
    "PRINT": Key.print_screen, "PAUSE": Key.pause,
}

_MODIFIER_KEYS = {
    Key.left_ctrl: Key.mod_ctrl, Key.right_ctrl: Key.mod_ctrl,
    Key.left_shift: Key.mod_shift, Key.right_shift: Key.mod_shift,
    Key.left_alt: Key.mod_alt, Key.right_alt: Key.mod_alt,
    Key.left_super: Key.mod_super, Key.right_super: Key.mod_super,
}


def _key_table() -> dict[int, imgui.Key]:
    table: dict[int, imgui.Key] = {}
    for name, key in _NAMED_KEYS.items():
        table[getattr(pyglet_keys, name)] = key
    for letter in "ABCDEFGHIJKLMNOPQRSTUVWXYZ":
        table[getattr(pyglet_keys, letter)] = getattr(Key, letter.lower())
    for digit in range(10):
        table[getattr(pyglet_keys, f"_{digit}")] = getattr(Key, f"_{digit}")
        table[getattr(pyglet_keys, f"NUM_{digit}")] = getattr(Key, f"keypad{digit}")
    for number in range(1, 13):
        table[getattr(pyglet_keys, f"F{number}")] = getattr(Key, f"f{number}")
    return table


#: ImGui's double-click time (its default), for the user's two presses.
DOUBLE_CLICK_SECONDS = 0.3

#: moderngl-window's mouse buttons (1 left, 2 right, 3 middle) to ImGui's (0, 1, 2).
_MOUSE_BUTTONS = {1: 0, 2: 1, 3: 2}


class ImGuiPlatform:
    """Window size, time and input for ImGui, from one moderngl-window window."""

    def __init__(self, window: BaseWindow) -> None:
        self.window = window
        self._keys = _key_table()
        self.queue = InputQueue()
        io = imgui.get_io()
        io.set_ini_filename("")  # the panels are laid out by code; write no imgui.ini
        io.config_input_trickle_event_queue = False  # the queue trickles, on real time

    @property
    def backlog(self) -> bool:
        """More input is queued than the next frame takes (``ViewerApp`` drains it)."""
        return self.queue.backlog

    def new_frame(self, frame_seconds: float = 0.0) -> None:
        """The window's size and the next batch of input, ImGui's clock at its arrival.
        Input is stamped when pyglet delivers it, up to a frame (``frame_seconds``, the
        last one's length) after the user acted: a double-click's presses may be stamped
        that much further apart, so ImGui's double-click time is that much longer."""
        io = imgui.get_io()
        io.mouse_double_click_time = DOUBLE_CLICK_SECONDS + min(frame_seconds, 1.0)
        # ImGui's "a single click, not the first of two" comes after that, as by default
        io.mouse_single_click_delay = io.mouse_double_click_time + 0.2
        width, height = self.window.size
        buffer_width, buffer_height = self.window.buffer_size
        io.display_size = imgui.ImVec2(float(width), float(height))
        if width > 0 and height > 0:
            io.display_framebuffer_scale = imgui.ImVec2(buffer_width / width,
                                                        buffer_height / height)
        io.delta_time = self.queue.feed(io)

    def key(self, symbol: int, pressed: bool) -> None:
        key = self._keys.get(symbol)
        if key is not None:
            self.queue.put("key", key, pressed, _MODIFIER_KEYS.get(key))

    def text(self, text: str) -> None:
        for char in text:
            if char.isprintable():
                self.queue.put("text", ord(char))

    def mouse_position(self, x: float, y: float) -> None:
        self.queue.put("position", float(x), float(y))

    def mouse_button(self, button: int, pressed: bool) -> None:
        imgui_button = _MOUSE_BUTTONS.get(button)
        if imgui_button is not None:
            self.queue.put("button", imgui_button, pressed)

    def mouse_wheel(self, x_offset: float, y_offset: float) -> None:
        self.queue.put("wheel", float(x_offset), float(y_offset))

    @property
    def wants_mouse(self) -> bool:
        return imgui.get_io().want_capture_mouse

    @property
    def wants_text(self) -> bool:
        return imgui.get_io().want_text_input


def key_name(symbol: int) -> str:
    """pyglet's name for a key symbol (``"F1"``, ``"NUM_5"``), as the shortcut table uses."""
    return pyglet_keys.symbol_string(symbol)
