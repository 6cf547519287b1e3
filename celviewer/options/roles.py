"""The options' roles (``look``, ``material``, ``undo``, ``session``: see ``declare.Role``) and
what derives from them: the values of a role as plain data (a look file's content, an undo
snapshot, a session) and those values put back into settings.

The material looks (``Settings.materials``) travel whole with the roles their field
declares (the look, undo and sessions): a material look holds only per-material options, so
each of them goes wherever the material looks go."""

from __future__ import annotations

import dataclasses
import functools
import typing
from typing import Any

from celviewer.options.declare import OptionError, Role, Section
from celviewer.options.table import (
    LIGHT_SPECS,
    SPECS,
    convert,
    dotted,
    section_of,
    settings_problem,
    split_name,
    to_dict,
)
from celviewer.options.tree import Light, Settings


def roles_of(name: str) -> frozenset[Role]:
    """The roles of option ``name`` ("rim.width", "lights.color"), or of a settings section
    as a whole ("materials")."""
    if name in SPECS:
        roles = SPECS[name].roles
        assert roles is not None  # the table fills in the section's
        return roles
    return section_declaration(name).roles


@functools.cache
def _sections() -> dict[str, Section]:
    hints = typing.get_type_hints(Settings)
    declared = {}
    for item in dataclasses.fields(Settings):
        if "section" in item.metadata:
            declared[item.name] = item.metadata["section"]
        else:
            kind = Light if item.name == "lights" else hints[item.name]
            declared[item.name] = section_of(kind)
    return declared


def section_declaration(section: str) -> Section:
    """The ``Section`` of a field of ``Settings`` ("ramp", "lights", "materials")."""
    try:
        return _sections()[section]
    except KeyError:
        raise KeyError(f"no settings section {section!r}") from None


def section_label(section: str) -> str:
    """The words naming an edit of ``section`` ("ramp edit", "light edit")."""
    return section_declaration(section).label


def options_with(role: Role) -> tuple[str, ...]:
    """Every declared option with ``role``, by dotted name in declaration order."""
    return tuple(name for name in SPECS if role in roles_of(name))


@functools.cache
def _role_keys(role: Role) -> dict[str, tuple[str, ...]]:
    """Section -> its keys with ``role`` (the material looks: no keys, they go whole)."""
    keys: dict[str, list[str]] = {}
    for name in options_with(role):
        section, key = split_name(name)
        keys.setdefault(section, []).append(key)
    ordered = {section: tuple(keys[section]) for section in _sections() if section in keys}
    if role in section_declaration("materials").roles:
        ordered["materials"] = ()
    return ordered


def sections_with(role: Role) -> tuple[str, ...]:
    """The settings sections holding something with ``role``, in the tree's order."""
    return tuple(_role_keys(role))


def role_data(settings: Settings, role: Role) -> dict[str, Any]:
    """The values of ``settings`` with ``role`` as JSON-ready data nested like the tree:
    ``{"rim": {"width": ...}, "lights": [{"color": ...}], "materials": {...}}``."""
    data: dict[str, Any] = {}
    for section, keys in _role_keys(role).items():
        if section == "materials":
            data[section] = to_dict(settings.materials)
        elif section == "lights":
            data[section] = [{key: to_dict(getattr(light, key)) for key in keys}
                             for light in settings.lights]
        else:
            values = getattr(settings, section)
            data[section] = {key: to_dict(getattr(values, key)) for key in keys}
    return data


def apply_role_data(settings: Settings, data: dict[str, Any], role: Role, *,
                    check: bool = True) -> Settings:
    """A copy of ``settings`` with ``data`` (some of what ``role_data`` gives: a section may
    leave keys out, and the data sections out) applied. Lights: where every light option
    has ``role`` the list is the data's; otherwise the data's values go to the lights in
    order, and a light past the data's end keeps its own. The material looks are replaced
    whole. Types and, with ``check``, every declared range are checked: ``OptionError``
    with the sentence, and nothing is applied."""
    allowed = _role_keys(role)
    merged = to_dict(settings)
    for section, value in data.items():
        if section not in allowed:
            raise OptionError(f"has unknown key {section!r:.60}")
        keys = allowed[section]
        if section == "materials":
            merged[section] = value  # converted and checked with the rest, below
        elif section == "lights":
            merged[section] = _merged_lights(merged[section], value, keys)
        else:
            if not isinstance(value, dict):
                raise OptionError(f"{section} must be an object")
            for key, item in value.items():
                if key not in keys:
                    raise OptionError(f"{section} has unknown key {key!r:.60}")
                merged[section][key] = item
    result: Settings = convert(merged, Settings, "")
    if check:
        problem = settings_problem(result)
        if problem:
            raise OptionError(f"{dotted(problem[0])} {problem[1]}")
    return result


def _merged_lights(current: list[dict[str, Any]], given: Any,
                   keys: tuple[str, ...]) -> list[dict[str, Any]]:
    if not isinstance(given, list):
        raise OptionError("lights must be a list")
    whole = set(keys) == set(LIGHT_SPECS)
    lights = given if whole else given[:len(current)]
    merged = []
    for index, light in enumerate(lights):
        if not isinstance(light, dict):
            raise OptionError(f"lights[{index}] must be an object")
        unknown = [key for key in light if key not in keys]
        if unknown:
            raise OptionError(f"lights[{index}] has unknown key {unknown[0]!r:.60}")
        base = current[index] if index < len(current) else to_dict(Light())
        merged.append({**base, **light})
    return merged if whole else merged + current[len(merged):]
