"""The command line, the window and session files accept and refuse the same values.

For every declared option this walks boundary values taken from its declaration (the
bounds, just outside them, NaN, a wrong choice, a NUL in a path) through the three
entry points: ``celviewer render`` flags, ``option_widgets.apply_gui_value`` (what a
typed or picked GUI value goes through) and ``load_session``. A value is accepted by
all three or refused by all three, and refused with the same sentence.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from celviewer.app.panels.option_widgets import apply_gui_value
from celviewer.cli_render import build_render_parser
from celviewer.cli_settings import resolve_settings
from celviewer.core.errors import CelviewerError, SessionError
from celviewer.options import (
    MAX_TEXELS,
    MIN_TEXELS,
    RENDER_PASSES,
    SPECS,
    Light,
    Settings,
    Spec,
    cli_options,
    spec,
    to_dict,
)
from celviewer.session import SESSION_FORMAT, SESSION_VERSION, load_session

#: Options with no flag of their own that the CLI still writes: through --light
#: (every light field but ``enabled``) and --view.
_THROUGH_LIGHT = ("lights.kind", "lights.vector", "lights.radius", "lights.color",
                  "lights.intensity")
_THROUGH_VIEW = ("camera.azimuth", "camera.elevation")
#: The CLI spells light kinds its own way (dir:, point:), so it refuses an unknown kind
#: with its own syntax sentence.
_OWN_SYNTAX = ("lights.kind",)


def _below(value: float) -> float:
    return math.nextafter(value, -math.inf)


def _above(value: float) -> float:
    return math.nextafter(value, math.inf)


def _numbers(declared: Spec) -> list[float]:
    if declared.valid is None:
        return [0.0, 1e308, -1e308, math.inf, math.nan]
    low, high = declared.valid
    return [low, high, (low + high) / 2, _below(low), _above(high), math.nan, math.inf]


def boundary_values(declared: Spec) -> list[Any]:
    """Values at and just beyond the edges of what ``declared`` accepts."""
    default = declared.default
    if declared.choices is not None:
        wrong: Any = "neon" if isinstance(declared.choices[0], str) else 3
        return [*declared.choices, wrong]
    if declared.hint is bool:
        return [True, False]
    if declared.hint is float:
        return _numbers(declared)
    if declared.hint is int:
        low, high = (int(v) for v in declared.valid_range)
        return [low, high, (low + high) // 2, low - 1, high + 1]
    if declared.hint == float | None:  # a line width; None follows the outline's
        return [None, *_numbers(declared)]
    if declared.name.startswith("lines.") and declared.name.endswith("_color"):
        default = (0.0, 0.0, 0.0, 1.0)  # None (the outline's colour), then a colour's edges
        values = [None]
        for component in _numbers(declared):
            for position in range(len(default)):
                values.append(tuple(component if k == position else v
                                    for k, v in enumerate(default)))
        return values
    if declared.name == "export.size":
        low, high = declared.valid_range
        return [(low, low), (high, high), (low - 1, high), (high, high + 1), (high + 1, low)]
    if declared.name == "ramp.texels":
        grey = [(0.5, 0.5, 0.5)]
        return [grey * MIN_TEXELS, grey * MAX_TEXELS, grey * (MIN_TEXELS - 1),
                grey * (MAX_TEXELS + 1), [(0.0, 0.0, 0.0), (1.0, 1.0, 1.0)],
                [(0.5, 0.5, 0.5), (_above(1.0), 0.5, 0.5)], [(0.5, 0.5, 0.5), (-0.0, 0.5, -1.0)],
                [(0.5, math.nan, 0.5), (0.5, 0.5, 0.5)]]
    if declared.default is None and declared.start is not None and \
            isinstance(declared.start, tuple):  # an optional colour: unset, or each edge
        as_set = dataclasses.replace(declared, name="", default=(0.5, 0.5, 0.5, 1.0))
        return [None, *boundary_values(as_set)]
    if declared.name == "ramp.stops":
        grey, white = (0.5, 0.5, 0.5), (1.0, 1.0, 1.0)
        return [[], [(0.0, grey)], [(0.0, grey), (0.5, (0.2, 0.4, 0.6)), (1.0, white)],
                [(0.75, white), (0.25, grey)], [(0.5, grey)] * MAX_TEXELS,
                [(0.5, grey)] * (MAX_TEXELS + 1), [(_below(0.0), grey)], [(_above(1.0), grey)],
                [(math.nan, grey)], [(0.5, (0.5, _above(1.0), 0.5))], [(0.5, (math.nan, 0, 0))]]
    if isinstance(default, tuple):  # colours and vectors: each component at each edge
        values = []
        for component in _numbers(declared):
            for position in range(len(default)):
                values.append(tuple(component if k == position else v
                                    for k, v in enumerate(default)))
        return [*values, tuple(0.0 for _ in default)]
    if declared.name.endswith("width_by"):  # width curves: each form, and broken ones
        values = [None] if declared.hint == str | None else []
        return [*values, "constant", "distance:4,1", "distance:0,64,0.5,2", "vertex-color:a",
                "texture:width.png", "distance:4", "distance:65,1", "distance:1,1,2,1",
                "vertex-color:Q", "texture:", "spline:1", "texture:a\0b"]
    if declared.name == "export.passes":
        return [[], ["color"], list(RENDER_PASSES), ["depth", "color"], ["colour"],
                ["color", "color"]]
    if declared.hint in (str, str | None):
        return ["model.obj", "a\0b"]
    raise AssertionError(f"no boundary values for {declared.name}: declare them here")


# --- the three entry points --------------------------------------------------------------------


@dataclass
class Outcome:
    accepted: bool
    sentence: str = ""


def _light(name: str, value: Any) -> Light:
    """The light the value is tried on: a point light for its radius, so that radius 0 is
    refused by the CLI's point:X,Y,Z,R and by the others alike."""
    light = Light(kind="point") if name == "lights.radius" else Light()
    setattr(light, name.split(".")[1], value)
    return light


def through_gui(name: str, value: Any) -> Outcome:
    settings = Settings()
    if name == "lights.radius":
        settings.lights = [Light(kind="point")]
    problem = apply_gui_value(settings, name, value, 0 if name.startswith("lights.") else None)
    return Outcome(problem is None, problem or "")


def through_session(name: str, value: Any, folder: Path) -> Outcome:
    data = to_dict(Settings())
    section, key = name.split(".")
    if section == "lights":
        data["lights"] = [to_dict(_light(name, value))]
    else:
        data[section][key] = to_dict(value)
    path = folder / "s.json"
    path.write_text(json.dumps({"format": SESSION_FORMAT, "version": SESSION_VERSION, **data}))
    try:
        load_session(path)
    except SessionError as error:
        text = str(error)
        assert text.startswith("s.json: ") and text.endswith(".")
        return Outcome(False, text.removeprefix("s.json: ").removesuffix("."))
    return Outcome(True)


def _number_text(value: float) -> str:
    return repr(float(value))


def cli_arguments(name: str, value: Any) -> list[str] | None:
    """The flags that set ``name`` to ``value``, or None where the CLI cannot say it."""
    if value is None:
        return None  # a flag always names a value; None is the default it leaves
    if isinstance(value, str) and "\0" in value:
        return None  # no command line can carry a NUL: the OS ends the argument there
    if name in _THROUGH_LIGHT:
        light = _light(name, value)
        if light.kind == "point":
            coordinates = (*light.vector, light.radius)
        elif light.kind == "directional":
            coordinates = light.vector
        else:
            return [f"--light={light.kind}:{','.join(map(_number_text, light.vector))}"]
        prefix = "point" if light.kind == "point" else "dir"
        keys = (f";color={','.join(map(_number_text, light.color))}"
                f";intensity={_number_text(light.intensity)}")
        return [f"--light={prefix}:{','.join(map(_number_text, coordinates))}{keys}"]
    if name in _THROUGH_VIEW:
        view = (value, 0.0) if name == "camera.azimuth" else (0.0, value)
        return [f"--view={','.join(map(_number_text, view))}"]
    flags = {".".join(option.path): option.flag for option in cli_options()}
    if name not in flags or name == "ramp.source":
        return None  # --ramp reads the named ramp; a session stores its texels instead
    flag = flags[name]
    if value is None:
        return [f"{flag}=none"]
    if name == "ramp.stops":
        if not value:
            return None  # no stops is a texel list, which --ramp FILE gives
        return [f"{flag}=" + ",".join(f"{_number_text(p)}:{' '.join(map(_number_text, c))}"
                                      for p, c in value)]
    if isinstance(value, bool):
        return [flag if value else "--no-" + flag.removeprefix("--")]
    if name == "export.passes":
        return [f"{flag}={','.join(value)}"] if value else None  # no passes: no flag
    if isinstance(value, tuple) and name == "export.size":
        return [f"{flag}={value[0]}x{value[1]}"]
    if isinstance(value, tuple):
        return [f"{flag}={','.join(map(_number_text, value))}"]
    if isinstance(value, float):
        return [f"{flag}={_number_text(value)}"]
    return [f"{flag}={value}"]


def through_cli(arguments: list[str]) -> Outcome:
    errors = io.StringIO()
    try:
        with contextlib.redirect_stderr(errors):
            args = build_render_parser().parse_args([*arguments, "-o", "out.png"])
        resolve_settings(args)
    except SystemExit:
        return Outcome(False, errors.getvalue().strip())
    except CelviewerError as error:
        return Outcome(False, str(error))
    return Outcome(True)


def _cases() -> list[tuple[str, Any]]:
    return [(name, value) for name, declared in SPECS.items()
            for value in boundary_values(declared)]


@pytest.mark.parametrize(("name", "value"), _cases(), ids=lambda v: repr(v)[:40])
def test_the_three_entry_points_agree(tmp_path: Path, name: str, value: Any) -> None:
    gui = through_gui(name, value)
    session = through_session(name, value, tmp_path)
    assert gui == session, (name, value)
    arguments = cli_arguments(name, value)
    if arguments is None:
        return
    cli = through_cli(arguments)
    assert cli.accepted == gui.accepted, (name, value, cli, gui)
    if not cli.accepted and name not in _OWN_SYNTAX:
        # The field is named its own way (a flag, a dotted path); the problem is the same.
        problem = gui.sentence.partition(" ")[2]
        assert problem in cli.sentence, (name, value, cli.sentence, gui.sentence)


def test_every_declared_field_has_boundary_values_of_both_kinds() -> None:
    for name, declared in SPECS.items():
        outcomes = [through_gui(name, value).accepted for value in boundary_values(declared)]
        assert any(outcomes), name
        if declared.hint is not bool:
            assert not all(outcomes), name


def test_gui_ranges_lie_within_what_is_valid() -> None:
    """A slider must not offer a value that a session would refuse."""
    for name, declared in SPECS.items():
        if declared.gui is not None:
            low, high = declared.valid_range
            assert low <= declared.gui[0] < declared.gui[1] <= high, name
        if declared.gui_choices is not None:
            assert set(declared.gui_choices) <= set(declared.choices or ()), name


def test_every_option_with_a_flag_is_in_the_render_help() -> None:
    text = build_render_parser().format_help()
    for option in cli_options():
        assert option.flag in text, option.flag


def test_lookups_for_the_window() -> None:
    assert spec("outline.width").gui_range == (0.0, 32.0)
    assert spec("outline.width").valid_range == (0.0, 64.0)
    assert spec("outline.method").gui_items == ("backface", "silhouette", "hull", "screen")
    assert spec("view.msaa").gui_items == (None, 0, 2, 4)
    with pytest.raises(KeyError):
        spec("outline.bogus")


def test_options_import_nothing_from_celviewer() -> None:
    """options sits below core: core, sessions, the CLI and the app build on it. It is a
    package, whose modules import nothing from celviewer outside it."""
    import ast

    import celviewer.options

    for path in Path(celviewer.options.__file__).parent.glob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                module = node.module or ""
                assert not module.startswith("celviewer") or \
                    module.startswith("celviewer.options"), (path.name, module)
            elif isinstance(node, ast.Import):
                assert not any(alias.name.startswith("celviewer") for alias in node.names)


def test_the_default_ramp_is_the_article_preset() -> None:
    from celviewer.core.shading.ramp import PRESETS

    assert Settings().ramp.texels == PRESETS["article"].to_settings()
