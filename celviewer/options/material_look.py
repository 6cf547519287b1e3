"""One material's look (``MaterialLook``): the options a material sets itself, by name."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from typing import Any, ClassVar


class MaterialLook:
    """One material's look: the values of the options it sets, by dotted name ("rim.width",
    "ramp.stops"); every other option inherits the scene's. Only options with the
    ``material`` role may be set: ``set`` refuses another with ``OptionError`` ("lights
    cannot be set per material: they belong to the scene") and a value its declaration
    refuses with the declaration's sentence. ``options.material_settings`` resolves a
    material's whole look.

    The checks are the declarations' (``options.table.material_value``), installed here by
    the table, which is built from the settings tree (``options.tree``) that holds looks."""

    __slots__ = ("values",)
    check: ClassVar[Callable[[str, Any], Any]]

    def __init__(self, values: Mapping[str, Any] | None = None) -> None:
        self.values: dict[str, Any] = {}
        for name, value in (values or {}).items():
            self.set(name, value)

    def set(self, name: str, value: Any) -> None:
        """Set option ``name`` for this material, converted and checked as a session's value
        is (``OptionError`` with the sentence; the look is then unchanged)."""
        self.values[name] = MaterialLook.check(name, value)

    def unset(self, name: str) -> None:
        """Inherit the scene's ``name`` again."""
        self.values.pop(name, None)

    def get(self, name: str, default: Any = None) -> Any:
        return self.values.get(name, default)

    def sections(self) -> dict[str, dict[str, Any]]:
        """The values by settings section: ``{"rim": {"width": 0.2}}``."""
        grouped: dict[str, dict[str, Any]] = {}
        for name, value in self.values.items():
            section_name, key = name.split(".")
            grouped.setdefault(section_name, {})[key] = value
        return grouped

    def __contains__(self, name: object) -> bool:
        return name in self.values

    def __iter__(self) -> Iterator[str]:
        return iter(self.values)

    def __len__(self) -> int:
        return len(self.values)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, MaterialLook) and other.values == self.values

    def __repr__(self) -> str:
        return f"MaterialLook({self.values!r})"

    def __getstate__(self) -> dict[str, Any]:
        return self.values

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.values = state
