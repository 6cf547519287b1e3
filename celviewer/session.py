"""Session files: the settings tree as versioned JSON.

A session stores paths relative to its own file, so a session saved next to its mesh
keeps working when the folder moves. Types come from ``celviewer.options``'s dataclasses
and every value is checked against its declaration, with the sentence the CLI and the
window use.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from celviewer.core.errors import CelviewerError, SessionError
from celviewer.core.files import atomic_write_text
from celviewer.core.shading.ramp import PRESETS, Ramp
from celviewer.core.shading.stops import preset_stops
from celviewer.core.userfiles import read_versioned_json, resolved
from celviewer.options import (
    OptionError,
    Settings,
    dotted,
    from_dict,
    settings_problem,
    to_dict,
)

#: 2 added the look terms: ``shading.shade_color``, the ``highlight`` and ``rim`` sections and
#: each light's ``color`` and ``intensity``. Their defaults draw what version 1 drew.
SESSION_VERSION = 2
#: A session is a few kilobytes; refuse to read anything absurdly large into memory.
MAX_SESSION_BYTES = 64 * 1024 * 1024
SESSION_FORMAT = "celviewer-session"

#: Paths in the settings that a session stores relative to its own file.
_PATH_KEYS = ("path", "texture")


def session_to_json(settings: Settings, base_dir: Path | None = None) -> str:
    """A versioned JSON session. Paths are stored relative to ``base_dir`` when possible."""
    data = to_dict(settings)
    if base_dir is not None:
        for key in _PATH_KEYS:
            value = data["mesh"][key]
            if value:
                data["mesh"][key] = _relative_to(Path(value), base_dir)
    return json.dumps({"format": SESSION_FORMAT, "version": SESSION_VERSION, **data}, indent=2)


def _relative_to(path: Path, base_dir: Path) -> str:
    try:
        return str(resolved(path).relative_to(resolved(base_dir)))
    except ValueError:
        return str(resolved(path))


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
    return migrate(data, version)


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
_MIGRATIONS = {1: _from_1}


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
    settings = settings_from_session_data(_read_session_json(source), source.name)
    if settings.mesh.path is not None and not settings.mesh.path.strip():
        # resolved against the session's folder, an empty path would name that folder
        raise SessionError(source.name, "mesh.path is empty; name a mesh file or remove the "
                           "key")
    if settings.mesh.texture is not None and not settings.mesh.texture.strip():
        settings.mesh.texture = None  # an empty texture means none
    for key in _PATH_KEYS:
        value = getattr(settings.mesh, key)
        if value and not Path(value).is_absolute():
            setattr(settings.mesh, key, str(resolved(source.parent / value)))
    return settings
