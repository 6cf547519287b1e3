"""Per-material looks on the command line.

Three forms, repeatable, applied in the order given over the session's and the look's:

- ``--material NAME:KEY=VALUE,KEY=VALUE`` (the name ends at the first colon followed by a
  key and ``=``; a comma starts a new setting only where a key and ``=`` follow it, so
  ``skin:outline-color=1,0,0,rim=0.2`` and ``skin:ramp-stops=0:#303030,0.5:#fff`` read
  as meant);
- ``--material NAME --material-set KEY=VALUE``: each ``--material-set`` applies to the latest
  ``--material`` and takes its value whole (colons, commas, Windows paths);
- ``--material NAME=FILE.json``: a look file's per-material options applied to that
  material (the scene's options in it are named in one warning and left out).

The keys are the global flags' names without ``--`` (``rim-color`` or ``rim_color``),
``lines`` (the line types the material draws), ``look`` (a preset or look file, as above),
the dotted option names (``outline.enabled``) and the keys of the per-material overrides
before them (``outline_width``, ``casts_lines``...). Each value is parsed by the global
flag's parser and checked by its declaration, so it is refused with the flag's sentence;
``inherit`` takes the scene's value again.
"""

from __future__ import annotations

import argparse
import functools
import re
from dataclasses import dataclass
from typing import Any

from celviewer.cli_flags import CLEARED, checked, flag_parser, parse_lines, parse_switch
from celviewer.core.errors import CelviewerError
from celviewer.options import (
    CASTS_LINES,
    LINE_TYPES,
    MATERIAL_ALIASES,
    SPECS,
    OptionError,
    Settings,
    assignments,
    cli_options,
    material_options,
    not_per_material,
    per_material_problem,
)

#: The value that takes the scene's again.
INHERIT = "inherit"
#: Global flags that are not one option, and what refusing them per material says.
_SCENE_FLAGS = {"light": ("lights", True), "view": ("the view", False),
                "zoom": ("the zoom", False), "session": ("a session", False)}


@dataclass(frozen=True)
class MaterialKey:
    """A per-material key: the options it sets and how its text becomes their value."""

    names: tuple[str, ...]
    parse: Any  # text -> value (None: kept as text, for a choice's declaration to check)
    #: "look": a look file or preset; "lines": the line types; "casts": ``casts_lines``.
    special: str = ""


@functools.cache
def material_keys() -> dict[str, MaterialKey]:
    """Every per-material key (with ``-`` written ``_``) -> what it sets, from the
    declarations: the material options' flags, their dotted names, then the old keys."""
    flags = {option.spec.name: option for option in cli_options()}
    keys: dict[str, MaterialKey] = {}
    for name in material_options():
        option = flags.get(name)
        if option is not None:
            keys[option.flag[2:].replace("-", "_")] = keys[name] = MaterialKey(
                (name,), flag_parser(option))
        elif SPECS[name].hint is bool:  # a switch without a flag of its own
            keys[name] = MaterialKey((name,), parse_switch)
        # the rest (ramp.texels) has no text form: ramp= and ramp-stops= set it
    keys["lines"] = MaterialKey(tuple(f"lines.{kind}" for kind in LINE_TYPES), parse_lines,
                                "lines")
    keys["look"] = MaterialKey((), str, "look")
    for alias, name in MATERIAL_ALIASES.items():
        if alias == "casts_lines":
            keys[alias] = MaterialKey(CASTS_LINES, parse_switch, "casts")
        elif alias not in keys and name in keys:
            keys[alias] = keys[name]
    return keys


def key_problem(key: str) -> str | None:
    """Why ``key`` is not a per-material key, or None."""
    normal = key.strip().replace("-", "_")
    if normal in material_keys():
        return None
    if normal in {option.flag[2:].replace("-", "_") for option in cli_options()}:
        return not_per_material(key.strip())
    if normal in _SCENE_FLAGS:
        shown, plural = _SCENE_FLAGS[normal]
        return not_per_material(shown, plural)
    if key.strip() in SPECS:
        return per_material_problem(key.strip()) or \
            f"{key.strip()} has no text form; set it with ramp= or ramp-stops="
    return (f"unknown material setting {key.strip()!r}; the keys are listed under --material "
            f"in --help")


def key_names() -> list[str]:
    """The per-material keys as the help lists them (flag names, then the old keys)."""
    return sorted({k.replace("_", "-") for k in material_keys() if "." not in k})


@dataclass(frozen=True)
class MaterialStep:
    """One per-material setting from the command line, parsed and checked."""

    material: str
    key: str  # as given, for sentences
    value: Any  # parsed; INHERIT; or for "look", the preset or file named


def material_step(material: str, key: str, text: str) -> MaterialStep:
    """``KEY=text`` for ``material``, parsed by the global flag's parser and checked by its
    declaration; ``ValueError`` with the sentence."""
    problem = key_problem(key)
    if problem:
        raise ValueError(problem)
    found = material_keys()[key.strip().replace("-", "_")]
    if text.strip().lower() == INHERIT:
        return MaterialStep(material, key.strip(), INHERIT)
    try:
        value = found.parse(text) if found.parse is not None else text.strip()
    except ValueError as error:
        kind = getattr(found.parse, "__name__", "")
        if kind in ("float", "int"):  # a plain type: worded as argparse words the flag's
            raise ValueError(f"{key.strip()}: invalid {kind} value: {text!r}") from None
        raise ValueError(f"{key.strip()}: {error}") from None
    if found.special == "" and value is not CLEARED:
        declared = SPECS[found.names[0]]
        problem = declared.problem(value)
        if problem:
            raise ValueError(f"{key.strip()} {problem}")
    return MaterialStep(material, key.strip(), value)


#: ``:KEY=`` where a colon form's settings start, and ``,KEY=`` where a next one does.
_SETTINGS_START = re.compile(r":\s*([A-Za-z][\w.-]*)\s*=")
_NEXT_SETTING = re.compile(r",(?=\s*[A-Za-z][\w.-]*\s*=)")


def parse_material(text: str) -> list[MaterialStep] | str:
    """One ``--material``: the steps of ``NAME:KEY=VALUE,...`` or ``NAME=FILE.json``, or for
    a bare ``NAME`` the name (the ``--material-set`` after it apply to it)."""
    start = _SETTINGS_START.search(text)
    if start is not None:
        name = text[:start.start()].strip()
        if not name:
            raise ValueError(f"expected NAME:key=value,... (a material name, a colon, then "
                             f"settings), got {text!r}")
        steps = []
        for pair in _NEXT_SETTING.split(text[start.start() + 1:]):
            key, _, value = pair.partition("=")
            try:
                steps.append(material_step(name, key, value.strip()))
            except ValueError as error:
                raise ValueError(f"{name}: {error}") from None
        return steps
    name, equals, file = text.rpartition("=")
    if equals and name.strip() and file.strip().lower().endswith(".json"):
        return [MaterialStep(name.strip(), "look", file.strip())]
    after = text.rpartition(":")[2]
    if not text.strip() or text.rstrip().endswith(":") or (":" in text and "=" in after):
        raise ValueError(f"expected NAME:key=value,... (a material name, a colon, then "
                         f"settings), NAME=FILE.json or a NAME, got {text!r}")
    return text.strip()


class _MaterialAction(argparse.Action):
    """``--material``: its steps join the ordered list; its name becomes the latest one."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        steps = list(getattr(namespace, self.dest) or [])
        if isinstance(values, str):
            namespace.material_current = values
        else:
            steps.extend(values)
            namespace.material_current = values[0].material
        setattr(namespace, self.dest, steps)


class _MaterialSetAction(argparse.Action):
    """``--material-set KEY=VALUE``: one step for the latest ``--material``."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        material = getattr(namespace, "material_current", None)
        if material is None:
            parser.error(f"argument --material-set: {values!r} needs a --material NAME "
                         "before it")
        key, equals, text = str(values).partition("=")
        if not equals or not key.strip():
            parser.error(f"argument --material-set: expected KEY=VALUE, got {values!r}")
        try:
            step = material_step(material, key, text.strip())
        except ValueError as error:
            parser.error(f"argument --material-set: {material}: {error}")
        setattr(namespace, self.dest, [*(getattr(namespace, self.dest) or []), step])


def add_material_flags(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--material", action=_MaterialAction, dest="material_steps",
                        type=checked(parse_material),
                        metavar="NAME[:KEY=VALUE,...]|NAME=FILE.json",
                        help="one material's look; NAME=FILE.json applies a look file's "
                             "per-material settings to it; KEY is one of "
                             f"{', '.join(key_names())} (the flags of the same names, look: "
                             "a look preset or file, casts-lines: its outline and lines) or "
                             "an option's dotted name; inherit takes the scene's value; "
                             "repeat for several (default: none)")
    parser.add_argument("--material-set", action=_MaterialSetAction, dest="material_steps",
                        metavar="KEY=VALUE",
                        help="one setting of the latest --material NAME, the value taken "
                             "whole (colons, commas, paths): --material skin --material-set "
                             "ramp-stops=0:#303030,0.5:#ffffff (default: none)")


def apply_material_steps(settings: Settings, steps: list[MaterialStep],
                         warnings: list[str]) -> None:
    """Apply the steps in order; a look file's scene options are said in ``warnings``.
    ``CelviewerError`` names the material and the key of a value that cannot be used."""
    from celviewer.look import inherit_material_option, set_material_option

    for step in steps:
        found = material_keys()[step.key.replace("-", "_")]
        where = f"--material {step.material}: {step.key}"
        try:
            if step.value == INHERIT:
                for name in found.names:
                    inherit_material_option(settings, step.material, name)
            elif found.special == "look":
                _apply_look_file(settings, step.material, step.value, warnings)
            else:
                for name, value in _assigned(found, step.value):
                    if value is INHERIT:
                        inherit_material_option(settings, step.material, name)
                    else:
                        set_material_option(settings, step.material, name, value)
        except OptionError as error:
            raise CelviewerError(f"{where}: {error}.") from None
        except CelviewerError as error:  # a ramp or look file: the sentence names it
            raise CelviewerError(f"--material {step.material}: {error}") from None


def _assigned(found: MaterialKey, value: Any) -> list[tuple[str, Any]]:
    """What a key's value sets, option by option."""
    if found.special == "lines":
        return [(name, name.split(".")[1] in value) for name in found.names]
    if found.special == "casts":  # yes: as the scene; no: no outline and no lines
        return [(name, INHERIT if value else False) for name in found.names]
    name = found.names[0]
    if value is CLEARED:
        return [(name, None)]
    if name == "ramp.source" and value.strip().lower() in ("", "global"):
        return [(name, INHERIT)]  # the override key's way of saying "the scene's ramp"
    return assignments(name, value)


def _apply_look_file(settings: Settings, material: str, spec_text: str,
                     warnings: list[str]) -> None:
    """A look preset or file's per-material options applied to ``material``."""
    from celviewer.look import look_from_spec, set_material_option

    name, look = look_from_spec(spec_text)
    per_material = set(material_options())
    left_out = []
    ramp = look.get("ramp")
    if isinstance(ramp, dict) and "texels" in ramp and "stops" not in ramp:
        look = {**look, "ramp": {**ramp, "stops": []}}  # as apply_look reads it
    for section, values in look.items():
        if not isinstance(values, dict):  # the lights, the material looks: the scene's
            left_out.append(section)
            continue
        for key, value in values.items():
            option = f"{section}.{key}"
            if option not in per_material:
                left_out.append(option)
            elif option.startswith("ramp."):
                continue  # below, as one ramp
            else:
                set_material_option(settings, material, option, value)
    if isinstance(look.get("ramp"), dict):
        from celviewer.look import set_material_ramp
        from celviewer.options import convert, material_settings, to_dict

        merged = {**to_dict(material_settings(settings, material).ramp), **look["ramp"]}
        set_material_ramp(settings, material, convert(merged, type(settings.ramp), "ramp"))
    if left_out:
        warnings.append(f"{name}: {', '.join(left_out)} cannot be set per material; "
                        f"left out for {material!r}.")
