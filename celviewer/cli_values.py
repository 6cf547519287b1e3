"""Command-line values that are not a declared option of their own: ``--light`` (a whole
light, with its colour and intensity) and ``--view``. Each is parsed here for syntax, then
checked by the declarations in ``celviewer.options``, so a value is refused with the
sentence a session or the window gives."""

from __future__ import annotations

import dataclasses
from typing import Any

from celviewer.options import Light, floats_from_text, light_problem, parse_color


def parse_view(text: str) -> tuple[float, float]:
    azimuth, elevation = floats_from_text(text, 2, "view")
    return azimuth, elevation


#: How ``;shadow=`` is written: yes/no and their usual spellings.
_SWITCH = {"yes": True, "on": True, "true": True, "1": True,
           "no": False, "off": False, "false": False, "0": False}


def _light_keys(text: str) -> dict[str, Any]:
    """The ``;color=#rrggbb;intensity=K;shadow=yes|no`` keys after a light's coordinates
    (R,G,B also does: the light's check words its range as everywhere else)."""
    keys: dict[str, Any] = {}
    for part in filter(str.strip, text.split(";")):
        key, equals, value = (p.strip() for p in part.partition("="))
        try:
            if equals and key.lower() == "intensity":
                keys["intensity"] = float(value)
            elif equals and key.lower() in ("color", "colour"):
                keys["color"] = (parse_color(value)[:3] if value.startswith("#")
                                 else floats_from_text(value, 3, "a light's colour"))
            elif equals and key.lower() == "shadow":
                if value.lower() not in _SWITCH:
                    raise ValueError(f"a light's shadow is yes or no, got {value!r}")
                keys["shadow"] = _SWITCH[value.lower()]
            else:
                raise ValueError(f"a light's keys are color=#rrggbb, intensity=K and "
                                 f"shadow=yes|no, got {part!r}")
        except ValueError as error:
            raise ValueError(str(error) if key.lower() != "intensity" else
                             f"a light's intensity must be a number, got {value!r}") from None
    return keys


def parse_light(text: str) -> Light:
    """``dir:X,Y,Z`` or ``point:X,Y,Z,R`` (unit-sphere space), each optionally followed by
    ``;color=#rrggbb;intensity=K;shadow=yes|no``."""
    kind, _, rest = text.partition(":")
    rest, _, key_text = rest.partition(";")
    kind = kind.strip().lower()
    if kind in ("dir", "directional"):
        x, y, z = floats_from_text(rest, 3, "a directional light")
        light = Light(kind="directional", vector=(x, y, z))
    elif kind in ("point", "pos", "positional"):
        x, y, z, r = floats_from_text(rest, 4, "a point light")
        light = Light(kind="point", vector=(x, y, z), radius=r)
    else:
        raise ValueError(f"a light must look like dir:X,Y,Z or point:X,Y,Z,R, got {text!r:.60}")
    light = dataclasses.replace(light, **_light_keys(key_text))
    problem = light_problem(light)
    if problem:
        raise ValueError(f"light {problem[0]} {problem[1]}")
    return light
