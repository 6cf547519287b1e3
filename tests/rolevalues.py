"""A valid value other than the default for any declared option, from its declaration alone,
and the text the command line takes for it: what the role tests give every option."""

from __future__ import annotations

import types
import typing
from typing import Any, Union

from celviewer.options import UNIT_RANGE, Spec

#: Values of types a range cannot generate.
_LISTS = {
    "ramp.texels": [(0.1, 0.2, 0.3), (0.9, 0.8, 0.7)],
    # components k/255, so the command line's #rrggbb writes them exactly
    "ramp.stops": [(0.0, (0.2, 0.2, 0.2)), (0.6, (0.4, 0.6, 1.0))],
    "export.passes": ["color", "depth"],
}


def _plain(hint: Any) -> Any:
    if typing.get_origin(hint) in (Union, types.UnionType):
        return next(a for a in typing.get_args(hint) if a is not type(None))
    return hint


def other_value(declared: Spec) -> Any:
    """A value ``declared`` accepts that differs from its default."""
    default = declared.default
    hint = _plain(declared.hint)
    if declared.name in _LISTS:
        value: Any = _LISTS[declared.name]
    elif declared.name == "ramp.source":
        value = "warm-cool"  # a preset: the command line loads it
    elif declared.name.endswith("width_by"):
        value = "distance:5,1.5"  # a width curve
    elif declared.file or hint is str:
        value = "changed.png" if declared.file else "changed"
    elif declared.choices is not None:
        value = next(c for c in declared.choices if c != default)
    elif hint is bool:
        value = not default
    elif hint in (int, float):
        low, high = declared.gui or declared.valid or (0.0, 10.0)
        value = hint(low + (high - low) * 0.375)
        if value == default:
            value = hint(low + (high - low) * 0.625)
    elif typing.get_origin(hint) is tuple:
        count = len(typing.get_args(hint))
        if declared.valid == UNIT_RANGE:  # a colour
            value = (0.25, 0.5, 0.75, 1.0)[:count] if count == 4 else (0.25, 0.5, 0.75)
        elif declared.name == "export.size":
            value = (640, 480)
        else:
            value = tuple(float(k + 1) for k in range(count))
    else:
        raise LookupError(f"no test value for {declared.name} ({declared.hint})")
    assert value != default, declared.name
    assert declared.problem(value) is None, (declared.name, declared.problem(value))
    return value


def as_text(declared: Spec, value: Any) -> str:
    """``value`` as the command line writes it for ``declared``'s flag."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if declared.name == "ramp.stops":
        return ",".join(f"{p:g}:" + "#" + "".join(f"{round(c * 255):02x}" for c in colour)
                        for p, colour in value)
    if isinstance(value, tuple):
        return ",".join(f"{v:g}" for v in value)
    return str(value)
