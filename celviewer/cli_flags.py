"""How the command line's text becomes values: the parser of each declared option's flag
(``flag_parser``, shared by the flag and the per-material key of the same name), the flags'
one-line errors, and the syntax of the flags that are not one option (``--zoom``,
``--lines``). Every value is then checked by its declaration (``cli_settings``), so it is
refused with the sentence a session or the window gives."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from types import UnionType
from typing import Any, Literal, NoReturn, Union, get_args, get_origin

from celviewer.core.errors import clean_message
from celviewer.options import (
    LINE_TYPES,
    CliOption,
)

EXIT_BAD_INPUT = 2
#: Flags that, repeated, make a comparison sheet (``celviewer render``).
SHEET_FLAGS = ("--ramp",)


class Parser(argparse.ArgumentParser):
    """argparse that reports a bad flag in one line, without the usage block."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, clean_message(f"celviewer: {message} (see {self.prog} --help)")
                  + "\n")


def scalar_type(hint: Any) -> Any:
    """``str | None`` -> ``str``: the value a flag's text parses to (``none`` aside)."""
    if get_origin(hint) in (Union, UnionType):
        return next(arg for arg in get_args(hint) if arg is not type(None))
    return hint


def optional_hint(hint: Any) -> bool:
    return get_origin(hint) in (Union, UnionType) and type(None) in get_args(hint)


class _Cleared:
    """What ``--flag none`` parses to for an option whose default is None: the option goes
    back to that default even where a session or a look set it (``None`` itself means the
    flag was not given)."""

    def __repr__(self) -> str:
        return "none"


CLEARED = _Cleared()


def _or_none(parse: Any) -> Any:
    def parse_or_none(text: str) -> Any:
        return CLEARED if text.strip().lower() == "none" else parse(text)

    parse_or_none.__name__ = getattr(parse, "__name__", "value")
    return parse_or_none


_YES = ("yes", "true", "on", "1")
_NO = ("no", "false", "off", "0")


def parse_switch(text: str) -> bool:
    """``yes``/``no`` (``true``, ``on``, ``1``; ``false``, ``off``, ``0``)."""
    lowered = text.strip().lower()
    if lowered not in (*_YES, *_NO):
        raise ValueError(f"must be yes or no, got {text!r:.60}")
    return lowered in _YES


def flag_parser(option: CliOption) -> Callable[[str], Any] | None:
    """How a flag's text becomes its value (None: a choice, kept as text for the declaration
    to check); a switch (a boolean flag given as --x/--no-x) reads yes or no."""
    hint = scalar_type(option.type)
    if hint is bool:
        return parse_switch
    if option.parse is not None:
        parse: Any = option.parse
    elif option.spec.choices is not None and get_origin(hint) is Literal:
        return None  # checked by the declaration, not by argparse, for the shared sentence
    else:
        parse = hint
    return _or_none(parse) if optional_hint(option.type) else parse


def parse_zoom(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"--zoom: expected a number like 0.5 or 2, got {text!r}") from None
    if not (math.isfinite(value) and 1e-3 <= value <= 1e3):
        raise ValueError(f"--zoom: must be between 0.001 and 1000, got {text!r}")
    return value


def parse_lines(text: str) -> tuple[str, ...]:
    """``--lines crease,material`` to the line types to draw; ``none`` draws none of them."""
    names = [part.strip().lower() for part in text.split(",") if part.strip()]
    if names == ["none"]:
        return ()
    unknown = [name for name in names if name not in LINE_TYPES]
    if unknown or not names:
        raise ValueError(f"--lines takes a comma list of {', '.join(LINE_TYPES)} or none, "
                         f"got {text!r}")
    return tuple(name for name in LINE_TYPES if name in names)


def checked(parse: Any) -> Any:
    """Turn a parser's ValueError into argparse's one-line error."""

    def wrapper(text: str) -> Any:
        try:
            return parse(text)
        except ValueError as error:
            raise argparse.ArgumentTypeError(str(error)) from None

    wrapper.__name__ = getattr(parse, "__name__", "value")
    return wrapper


def ramp_presets_text() -> str:
    from celviewer.core.shading.ramp import preset_names

    return ("ramp presets for --ramp: " + ", ".join(preset_names()) +
            ". Output: an existing file is kept unless --force is given.")
