"""Session files: the options with the ``session`` role as versioned JSON.

A session stores each file's path twice: relative to its own file (``"mesh": {"path":
"../cow.obj"}``) and absolute (``"absolute_paths": {"mesh": {"path": "/home/a/cow.obj"}}``),
and loads the one that exists, the relative one first: a session moved with its mesh, and
a session moved away from it, both keep working. Types come from ``celviewer.options``'s
dataclasses and every value is checked against its declaration, with the sentence the CLI
and the window use. Material looks are stored by material name, nested like the tree:
``"materials": {"skin": {"rim": {"width": 0.2}}}``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from celviewer.core.errors import CelviewerError, SessionError
from celviewer.core.files import atomic_write_text
from celviewer.core.shading.ramp import PRESETS, Ramp
from celviewer.core.shading.stops import preset_stops
from celviewer.core.userfiles import read_versioned_json, resolved
from celviewer.look import before_shade_modes, quantise_older_ramps
from celviewer.options import (
    CASTS_LINES,
    MATERIAL_ALIASES,
    SPECS,
    OptionError,
    Settings,
    dotted,
    from_dict,
    role_data,
    settings_problem,
)

#: 2 added the look terms: ``shading.shade_color``, the ``highlight`` and ``rim`` sections and
#: each light's ``color`` and ``intensity``. Their defaults draw what version 1 drew.
#: 3: material looks by name, nested like the tree, instead of version 2's list of
#: overrides; each file's path also stored absolute (``absolute_paths``).
#: 4: ramps drawn from their stops at full precision (``ramp.quantize``); an older session's
#: ramps keep the texel grid they were drawn on.
SESSION_VERSION = 4
#: A session is a few kilobytes; refuse to read anything absurdly large into memory.
MAX_SESSION_BYTES = 64 * 1024 * 1024
SESSION_FORMAT = "celviewer-session"

#: The key beside the settings that holds the files' absolute paths.
ABSOLUTE_PATHS = "absolute_paths"


def _file_options() -> list[tuple[str, str]]:
    """(section, key) of every declared file path stored in sessions."""
    return [(name.split(".")[0], name.split(".")[1]) for name, declared in SPECS.items()
            if declared.file and declared.roles and "session" in declared.roles]


def session_to_json(settings: Settings, base_dir: Path | None = None) -> str:
    """A versioned JSON session. With ``base_dir``, each file's path is stored relative to it
    (where the file is on another drive: absolute) and absolute."""
    data = role_data(settings, "session")
    absolute: dict[str, dict[str, str]] = {}
    if base_dir is not None:
        for section, key in _file_options():
            value = data[section][key]
            if value:
                full = resolved(value)
                data[section][key] = _relative_to(full, base_dir)
                absolute.setdefault(section, {})[key] = str(full)
    extra = {ABSOLUTE_PATHS: absolute} if absolute else {}
    return json.dumps({"format": SESSION_FORMAT, "version": SESSION_VERSION, **data, **extra},
                      indent=2)


def _relative_to(path: Path, base_dir: Path) -> str:
    try:
        return os.path.relpath(path, resolved(base_dir))
    except ValueError:  # another drive (Windows)
        return str(path)


def save_session(settings: Settings, path: str | Path) -> None:
    target = Path(path)
    atomic_write_text(target, session_to_json(settings, target.parent) + "\n")


def _read_session_json(source: Path) -> dict[str, Any]:
    """The file's settings data, its format and version checked and migrated, or a
    ``SessionError`` naming the file."""
    document, version = read_versioned_json(
        source, SessionError, format_key=SESSION_FORMAT, kind="session",
        current=SESSION_VERSION, max_bytes=MAX_SESSION_BYTES)
    data = {key: value for key, value in document.items() if key not in ("format", "version")}
    try:
        return before_shade_modes(migrate(data, version))
    except OptionError as error:
        raise SessionError(source.name, str(error)) from None


def _material_look_of_override(override: dict[str, Any], where: str) -> dict[str, Any]:
    """A version-2 override (``{"name": ..., "ramp_texels": [...], "outline_width": 4, ...}``)
    as the material look that draws the same: unset (None, []) keys inherit; texels without
    stops are an explicit texel ramp; ``outline_width`` 0 and ``casts_lines`` false turn the
    material's outline off; another width sets only the width, as it did (the scene's
    outline switch still decides). ``casts_lines`` false also turns every line type off.
    The values are checked when the version-3 data is read."""
    unknown = sorted(set(override) - {"name", *MATERIAL_ALIASES})
    if unknown:
        raise OptionError(f"{where} has unknown key {unknown[0]!r:.60}")
    look: dict[str, dict[str, Any]] = {}

    def put(name: str, value: Any) -> None:
        section, key = name.split(".")
        look.setdefault(section, {})[key] = value

    texels = override.get("ramp_texels")
    if texels:
        put("ramp.texels", texels)
        put("ramp.stops", [])
        put("ramp.interpolation", "constant")
        put("ramp.source", override.get("ramp") or "texels")
    for key in ("shade_color", "outline_color"):
        if override.get(key) is not None:
            put(MATERIAL_ALIASES[key], override[key])
    width = override.get("outline_width")
    if width is not None:
        put(*(("outline.enabled", False) if width == 0 else ("outline.width", width)))
    if override.get("casts_lines", True) is not True:  # false, or refused when read
        for name in CASTS_LINES:  # no outline and no line along the material
            put(name, override["casts_lines"])
    return look


def _from_2(data: dict[str, Any]) -> dict[str, Any]:
    """Version 2 to 3: the override list becomes material looks by name (a later override
    of the same name wins, as the renderer's lookup by name did)."""
    data = dict(data)
    overrides = data.get("materials")
    if isinstance(overrides, list):
        looks = {}
        for index, override in enumerate(overrides):
            where = f"materials[{index}]"
            if not isinstance(override, dict):
                raise OptionError(f"{where} must be an object, got {type(override).__name__}")
            name = override.get("name", "")
            if not isinstance(name, str):
                raise OptionError(f"{where}.name must be a string, got {name!r:.60}")
            looks[name] = _material_look_of_override(override, where)
        data["materials"] = looks
    return data


def _from_1(data: dict[str, Any]) -> dict[str, Any]:
    """Version 1 to 2: the new look terms, written out at the values that draw what version
    1 drew (no shade colour, no highlight, no rim, white lights of intensity 1); the
    sections left out take their defaults."""
    data = dict(data)
    shading = data.get("shading")
    if isinstance(shading, dict) and "shade_color" not in shading:
        data["shading"] = {**shading, "shade_color": None}
    lights = data.get("lights")
    if isinstance(lights, list):
        data["lights"] = [{"color": [1.0, 1.0, 1.0], "intensity": 1.0, **light}
                          if isinstance(light, dict) else light for light in lights]
    return data


#: version -> the step that makes its data the next version's.
_MIGRATIONS = {1: _from_1, 2: _from_2, 3: quantise_older_ramps}


def migrate(data: dict[str, Any], version: int) -> dict[str, Any]:
    """Session data of ``version`` as the current version reads it, one step at a time; a
    schema change bumps ``SESSION_VERSION`` and adds its step to ``_MIGRATIONS``."""
    while version < SESSION_VERSION:
        data = _MIGRATIONS[version](data)
        version += 1
    return data


def _stops_of_older_session(data: dict[str, Any]) -> None:
    """A session written before ramps had stops holds explicit texels: it loads as them,
    unchanged, except that a preset's own texels under its own name keep its stops."""
    ramp = data.get("ramp")
    if not isinstance(ramp, dict) or "stops" in ramp or "texels" not in ramp:
        return
    ramp["stops"] = []
    source = ramp.get("source")
    if isinstance(source, str) and source in PRESETS:
        try:
            same = Ramp.from_settings(ramp["texels"]) == PRESETS[source]
        except (CelviewerError, TypeError, ValueError):
            return  # the declared checks report the texels
        if same:
            ramp["stops"], ramp["interpolation"] = preset_stops(source)


def settings_from_session_data(data: dict[str, Any], name: str) -> Settings:
    """Settings from a session's (migrated) data: types, then every declared check."""
    data = dict(data)
    data.pop(ABSOLUTE_PATHS, None)
    _stops_of_older_session(data)
    try:
        settings = from_dict(data)
    except OptionError as error:
        raise SessionError(name, str(error)) from None
    problem = settings_problem(settings)
    if problem:
        raise SessionError(name, f"{dotted(problem[0])} {problem[1]}")
    return settings


def load_session(path: str | Path) -> Settings:
    """Read a session file; every problem is a ``SessionError`` naming the file."""
    source = Path(path)
    data = _read_session_json(source)
    absolute = data.get(ABSOLUTE_PATHS, {})
    settings = settings_from_session_data(data, source.name)
    if settings.mesh.path is not None and not settings.mesh.path.strip():
        # resolved against the session's folder, an empty path would name that folder
        raise SessionError(source.name, "mesh.path is empty; name a mesh file or remove the "
                           "key")
    if settings.mesh.texture is not None and not settings.mesh.texture.strip():
        settings.mesh.texture = None  # an empty texture means none
    for section, key in _file_options():
        values = getattr(settings, section)
        value = getattr(values, key)
        if value:
            paths = absolute.get(section) if isinstance(absolute, dict) else None
            stored = paths.get(key) if isinstance(paths, dict) else None  # any JSON: a hint
            setattr(values, key, _existing_path(source.parent, value, stored))
    return settings


def _existing_path(folder: Path, stored: str, absolute: Any) -> str:
    """The path a session names: ``stored`` (relative to the session's ``folder``) where
    that file exists, else the ``absolute`` copy where that one does, else ``stored``'s (so
    the loader names the file it looked for)."""
    candidate = Path(stored) if Path(stored).is_absolute() else resolved(folder / stored)
    if not _exists(candidate) and isinstance(absolute, str) and Path(absolute).is_absolute() \
            and _exists(Path(absolute)):
        return absolute
    return str(candidate)


def _exists(path: Path) -> bool:
    try:
        return path.exists()
    except (OSError, ValueError):  # an over-long name, a NUL: not a file that exists
        return False
