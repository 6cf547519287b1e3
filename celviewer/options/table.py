"""The declaration table built from the tree (``spec``, ``cli_options``), reading and writing
the tree as plain data, and the validator every entry point shares."""

from __future__ import annotations

import dataclasses
import types
import typing
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal, TypeVar

from celviewer.options.declare import (
    MAX_LIGHTS,
    OptionError,
    Spec,
)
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


def _hints(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def _collect(cls: type, prefix: str) -> dict[str, Spec]:
    """The declarations of ``cls``'s fields; a ``Literal`` type declares the choices."""
    hints = _hints(cls)
    specs = {}
    for f in dataclasses.fields(cls):
        if "spec" not in f.metadata:
            raise TypeError(f"{cls.__name__}.{f.name} has no declaration: define it with opt()")
        declared = dataclasses.replace(f.metadata["spec"], name=prefix + f.name,
                                       hint=hints[f.name])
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
    """A JSON-ready copy of a settings object (tuples become lists)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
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
    if isinstance(hint, type) and dataclasses.is_dataclass(hint):
        if not isinstance(value, dict):
            raise OptionError(f"{where} must be an object, got {type(value).__name__}")
        return _from_mapping(hint, value, where)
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
    overrides = ((("materials", f"[{i}]", f.name), f.metadata["like"], getattr(o, f.name))
                 for i, o in enumerate(settings.materials) for f in dataclasses.fields(o))
    return next(((path, problem) for path, like, value in overrides if value not in (None, [])
                 and (problem := SPECS[like].problem(value))), None)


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
