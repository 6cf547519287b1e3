"""The declaration table built from the tree (``spec``, ``cli_options``), reading and writing
the tree as plain data, and the validator every entry point shares."""

from __future__ import annotations

import dataclasses
import functools
import json
import types
import typing
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal, TypeVar

from celviewer.options.declare import (
    MAX_LIGHTS,
    OptionError,
    Section,
    Spec,
)
from celviewer.options.material_look import MaterialLook
from celviewer.options.tree import (
    Light,
    Settings,
)

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

_Section = TypeVar("_Section", bound="DataclassInstance")


def light_problem(light: Light) -> tuple[str, str] | None:
    """What makes a light unusable as a whole, as ``(field, problem)``: each field's own
    check, then a directional light without a direction or a point light without reach."""
    for name in ("kind", "vector", "radius", "color", "intensity"):
        problem = LIGHT_SPECS[name].problem(getattr(light, name))
        if problem:
            return name, problem
    if light.kind == "directional" and not any(light.vector):
        return "vector", "must not be zero for a directional light"
    if light.kind == "point" and light.radius <= 0:
        return "radius", f"must be above 0 for a point light, got {light.radius!r}"
    return None


@functools.cache
def _hints(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def section_of(cls: type) -> Section:
    """The ``Section`` a settings dataclass declares (``options.declare.section``)."""
    declared = getattr(cls, "SECTION", None)
    if not isinstance(declared, Section):
        raise TypeError(f"{cls.__name__} declares no section: decorate it with section()")
    return declared


def _collect(cls: type, prefix: str) -> dict[str, Spec]:
    """The declarations of ``cls``'s fields, with their section's roles where they declare
    none; a ``Literal`` type declares the choices."""
    hints = _hints(cls)
    roles = section_of(cls).roles
    specs = {}
    for f in dataclasses.fields(cls):
        if "spec" not in f.metadata:
            raise TypeError(f"{cls.__name__}.{f.name} has no declaration: define it with opt()")
        own = f.metadata["spec"]
        declared = dataclasses.replace(own, name=prefix + f.name, hint=hints[f.name],
                                       roles=roles if own.roles is None else own.roles)
        if declared.choices is None and typing.get_origin(declared.hint) is Literal:
            declared = dataclasses.replace(declared, choices=typing.get_args(declared.hint))
        specs[declared.name] = declared
    return specs


def _all_specs() -> dict[str, Spec]:
    specs: dict[str, Spec] = {}
    for section in dataclasses.fields(Settings):
        section_type = _hints(Settings)[section.name]
        if isinstance(section_type, type) and dataclasses.is_dataclass(section_type):
            specs.update(_collect(section_type, section.name + "."))
        elif section.name == "lights":  # one declaration per Light field, for every light
            specs.update(_collect(Light, section.name + "."))
    return specs


#: Every declared field by dotted name, in declaration order.
SPECS: dict[str, Spec] = _all_specs()


LIGHT_SPECS: dict[str, Spec] = {name.split(".")[1]: s for name, s in SPECS.items()
                                if name.startswith("lights.")}


def spec(name: str) -> Spec:
    """The declaration of ``name``: ``spec("outline.width").gui_range``."""
    try:
        return SPECS[name]
    except KeyError:
        raise KeyError(f"no declared option {name!r}") from None


def split_name(name: str) -> tuple[str, ...]:
    return tuple(name.split("."))


@dataclass(frozen=True)
class CliOption:
    """One command-line flag and the settings field it writes."""

    flag: str
    path: tuple[str, ...]
    type: Any
    help: str
    parse: Callable[[str], Any] | None
    metavar: str | None
    default: Any
    spec: Spec


def cli_options() -> list[CliOption]:
    """Every declared field with a flag, in declaration order."""
    return [CliOption(s.cli, split_name(s.name), s.hint, s.help, s.parse, s.metavar, s.default, s)
            for s in SPECS.values() if s.cli]


def set_path(settings: Settings, path: tuple[str, ...], value: Any) -> None:
    target: Any = settings
    for name in path[:-1]:
        target = getattr(target, name)
    setattr(target, path[-1], value)


def get_path(settings: Settings, path: tuple[str, ...]) -> Any:
    target: Any = settings
    for name in path:
        target = getattr(target, name)
    return target


def to_dict(obj: Any) -> Any:
    """A JSON-ready copy of a settings object (tuples become lists; a material look nested
    like the tree, ``{"rim": {"width": 0.2}}``)."""
    if isinstance(obj, MaterialLook):
        return to_dict(obj.sections())
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {key: to_dict(value) for key, value in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_dict(v) for v in obj]
    return obj


def convert(value: Any, hint: Any, where: str) -> Any:
    """Check that ``value`` (from JSON or a widget) has the type ``hint`` and convert it
    (lists to tuples, integers to floats). Ranges are not checked here but by the
    declarations, so a NaN is refused by the same sentence as any value out of range."""
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        non_none = [a for a in args if a is not type(None)]
        return convert(value, non_none[0], where)
    if origin is Literal:
        if not isinstance(value, str):
            raise OptionError(f"{where} must be a string, got {value!r:.60}")
        return value
    if hint is MaterialLook:
        return material_look_from_data(value, where)
    if isinstance(hint, type) and dataclasses.is_dataclass(hint):
        if not isinstance(value, dict):
            raise OptionError(f"{where} must be an object, got {type(value).__name__}")
        return _from_mapping(hint, value, where)
    if origin is dict:
        if not isinstance(value, dict):
            raise OptionError(f"{where} must be an object, got {type(value).__name__}")
        return {key: convert(item, args[1], f"{where}{keyed(key)}")
                for key, item in value.items()}
    if origin is tuple:
        if not isinstance(value, (list, tuple)) or len(value) != len(args):
            raise OptionError(f"{where} must be a list of {len(args)} values, got "
                              f"{list(value) if isinstance(value, tuple) else value!r:.60}")
        pairs = enumerate(zip(value, args, strict=True))
        return tuple(convert(v, a, f"{where}[{i}]") for i, (v, a) in pairs)
    if origin is list:
        if not isinstance(value, list):
            raise OptionError(f"{where} must be a list, got {type(value).__name__}")
        return [convert(v, args[0], f"{where}[{i}]") for i, v in enumerate(value)]
    if hint is bool:
        if not isinstance(value, bool):
            raise OptionError(f"{where} must be true or false, got {value!r:.60}")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise OptionError(f"{where} must be an integer, got {value!r:.60}")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise OptionError(f"{where} must be a finite number, got {value!r:.60}")
        try:
            return float(value)
        except OverflowError:  # an integer beyond any float
            raise OptionError(f"{where} must be a finite number, got a huge integer") from None
    if hint is str:
        if not isinstance(value, str):
            raise OptionError(f"{where} must be a string, got {value!r:.60}")
        return value
    return value


def _from_mapping(cls: type[_Section], data: dict[str, Any], where: str) -> _Section:
    hints = _hints(cls)
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise OptionError(f"{where} has unknown key {unknown[0]!r:.60}")
    kwargs = {name: convert(value, hints[name], f"{where}.{name}" if where else name)
              for name, value in data.items()}
    return cls(**kwargs)


def from_dict(data: dict[str, Any]) -> Settings:
    """Settings from a dict; missing keys take their defaults. Types are checked
    (``OptionError``), ranges are not: see ``settings_problem``."""
    return _from_mapping(Settings, data, "")


def dotted(path: tuple[str, ...]) -> str:
    """``("lights", "[0]", "radius")`` -> ``"lights[0].radius"``."""
    return ".".join(path).replace(".[", "[")


def keyed(key: str) -> str:
    """A dictionary key as a path part: ``materials["skin"]``."""
    return "[" + json.dumps(key, ensure_ascii=False) + "]"


def assignments(name: str, value: Any) -> list[tuple[str, Any]]:
    """What giving ``name`` the value ``value`` from a flag or a per-material key sets. The
    one place where "width 0 means off" is written: for an option with a ``switch``
    (``outline.width``), 0 turns the switch off and keeps the width, and another value sets
    the width and turns the switch on."""
    switch = spec(name).switch
    if switch is None:
        return [(name, value)]
    if value == 0:
        return [(switch, False)]
    return [(name, value), (switch, True)]


def inapplicable(settings: Settings, name: str) -> str | None:
    """Why option ``name`` has no effect with ``settings``: the first of its declaration's
    ``applies`` conditions that does not hold, in its words ("the hull outline has no
    strokes ..."), or None where the option has an effect."""
    for condition in spec(name).applies:
        value = get_path(settings, split_name(condition.option))
        if value not in condition.values:
            return condition.why.format(value=value)
    return None


def settings_problem(settings: Settings) -> tuple[tuple[str, ...], str] | None:
    """The first value that is of the right type but unusable (a 0 degree field of view, a
    ramp of one texel, a colour component of 5), as ``(field path, problem)``; None if all is
    well. Sessions, command-line flags and typed GUI values are all checked with this."""
    for name, declared in SPECS.items():
        if name.startswith("lights."):
            continue
        path = split_name(name)
        problem = declared.problem(get_path(settings, path))
        if problem:
            return path, problem
    if len(settings.lights) > MAX_LIGHTS:
        return ("lights",), f"has {len(settings.lights)} entries; at most {MAX_LIGHTS} are drawn"
    for index, light in enumerate(settings.lights):
        found = light_problem(light)
        if found:
            return ("lights", f"[{index}]", found[0]), found[1]
    for material, look in settings.materials.items():
        for name, value in look.values.items():
            problem = SPECS[name].problem(value)
            if problem:
                return ("materials", keyed(material), *split_name(name)), problem
    return None


def set_checked(settings: Settings, name: str, value: Any, index: int | None = None) -> str | None:
    """Set the declared field ``name`` (of light ``index`` for "lights.*") to ``value`` if it
    has the right type and passes the declaration; otherwise leave ``settings`` as they are
    and return the sentence, e.g. "outline.width must be between 0 and 64 pixels, got 65.0"."""
    declared = spec(name)
    section, key = split_name(name)
    path: tuple[str, ...] = (section, f"[{index}]", key) if section == "lights" else (section, key)
    where = dotted(path)
    try:
        converted = convert(value, declared.hint, where)
    except OptionError as error:
        return str(error)
    if section == "lights":
        if index is None or not 0 <= index < len(settings.lights):
            return f"{where} names no light"
        target: Any = dataclasses.replace(settings.lights[index], **{key: converted})
        found = light_problem(target)
        if found:
            return f"{dotted((*path[:2], found[0]))} {found[1]}"
        settings.lights[index] = target
        return None
    problem = declared.problem(converted)
    if problem:
        return f"{where} {problem}"
    set_path(settings, path, converted)
    return None


# --- per-material values ---------------------------------------------------------------


def not_per_material(shown: str, plural: bool = False) -> str:
    """The sentence refusing a scene option per material ("lights cannot be set per
    material: they belong to the scene"); ``shown`` is how the user named it."""
    return (f"{shown} cannot be set per material: "
            f"{'they belong' if plural else 'it belongs'} to the scene")


def per_material_problem(name: str) -> str | None:
    """Why option ``name`` cannot be set per material, or None."""
    declared = SPECS.get(name)
    if declared is None:
        return f"there is no option {name!r}"
    if declared.roles is not None and "material" in declared.roles:
        return None
    section = split_name(name)[0]
    if section == "lights":
        return not_per_material("lights", plural=True)
    return not_per_material(name)


def material_value(name: str, value: Any, where: str | None = None) -> Any:
    """``value`` converted to option ``name``'s type and checked by its declaration, for a
    material look; ``OptionError`` naming ``where`` (default: the option) if it is refused."""
    problem = per_material_problem(name)
    if problem:
        raise OptionError(problem)
    declared = SPECS[name]
    shown = where or name
    converted = convert(value, declared.hint, shown)
    problem = declared.problem(converted)
    if problem:
        raise OptionError(f"{shown} {problem}")
    return converted


def material_look_from_data(data: Any, where: str) -> MaterialLook:
    """A material look from its plain data (``{"rim": {"width": 0.2}}``), each value
    converted and checked; ``OptionError`` naming the path from ``where``."""
    if not isinstance(data, dict):
        raise OptionError(f"{where} must be an object, got {type(data).__name__}")
    look = MaterialLook()
    for section, values in data.items():
        if not isinstance(values, dict):
            raise OptionError(f"{where}.{section} must be an object, got "
                              f"{type(values).__name__}")
        for key, value in values.items():
            name = f"{section}.{key}"
            if name not in SPECS:
                raise OptionError(f"{where} has unknown key {name!r:.60}")
            problem = per_material_problem(name)
            if problem:
                raise OptionError(f"{where}: {problem}")
            look.values[name] = material_value(name, value, f"{where}.{name}")
    return look


#: ``MaterialLook.set`` checks with this (the tree cannot import the table built from it).
MaterialLook.check = material_value
