"""What moderngl's types leave open, typed: a program's uniforms (``program[name]`` is any of
four kinds of member, each with its own methods) and the GL objects a pass releases."""

from __future__ import annotations

from typing import Protocol

import moderngl


class Releasable(Protocol):
    """A GL object (buffer, texture, vertex array, program...) freed by ``release``."""

    def release(self) -> None: ...


def uniform(program: moderngl.Program, name: str) -> moderngl.Uniform:
    """The uniform ``name`` of ``program``; a TypeError names it if it is another member."""
    member = program[name]
    if not isinstance(member, moderngl.Uniform):
        raise TypeError(f"{name} is a {type(member).__name__} of the program, not a uniform")
    return member
