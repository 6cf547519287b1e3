"""Error types that carry one sentence for the user.

Every failure a user can cause (a bad file, a bad flag) is raised as a ``CelviewerError``
built from the file it concerns and the problem, ``SomeError(name, "problem")``; the CLI and
the window print ``str(error)``, which ``format_error`` makes into one sentence
(``"name: problem."``). A message that concerns no file is given whole, as the only argument.
"""

from __future__ import annotations

import re

#: A file name longer than this is shown cut in the middle ("abc...xyz.obj").
MAX_NAME_CHARS = 80
#: A problem longer than this is cut (a 10,000-element list quoted in it is not shown whole).
MAX_PROBLEM_CHARS = 400

_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f\u2028\u2029\u200e\u200f\u202a-\u202e"
                      r"\u2066-\u2069]")


def _escape_one(match: re.Match[str]) -> str:
    char = match.group()
    named = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}
    if char in named:
        return named[char]
    code = ord(char)
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def escape_text(text: str) -> str:
    """``text`` with control characters written as escapes (a newline as ``\\n``, ESC as
    ``\\x1b``, bidirectional overrides as ``\\u202e``), so a crafted file name can neither
    break a message onto two lines nor send the terminal an escape sequence."""
    return _CONTROL.sub(_escape_one, text)


def cut_text(text: str, limit: int) -> str:
    """``text`` cut to about ``limit`` characters, keeping both ends ("start ... end")."""
    if len(text) <= limit:
        return text
    head = max(limit * 2 // 3, 1)
    tail = max(limit - head - 5, 1)
    return f"{text[:head]} ... {text[-tail:]}"


def shown_name(name: str) -> str:
    """A file name as messages show it: escaped and at most ``MAX_NAME_CHARS`` long."""
    return cut_text(escape_text(name), MAX_NAME_CHARS)


def shown_value(value: object, limit: int = 60) -> str:
    """A value quoted in a message: its ``repr`` (a string's ``str`` in quotes), escaped and cut
    to ``limit`` characters."""
    text = repr(value)
    return cut_text(escape_text(text), limit)


def clean_message(text: str) -> str:
    """Any text about to reach a terminal or the window: escaped and cut to a sensible length
    (for warnings and messages built from names outside ``format_error``)."""
    return cut_text(escape_text(text), MAX_PROBLEM_CHARS + MAX_NAME_CHARS)


def format_error(file: str | None, problem: str) -> str:
    """The sentence shown to the user: ``"file: problem."``, or the problem as it is when it
    concerns no file. Both parts are escaped (see ``escape_text``) and cut: the file to
    ``MAX_NAME_CHARS``, the problem to ``MAX_PROBLEM_CHARS``."""
    shown = cut_text(escape_text(problem), MAX_PROBLEM_CHARS)
    return f"{shown_name(file)}: {shown}." if file is not None else shown


def first_line(error: BaseException, empty: str | None = None) -> str:
    """The first line of ``str(error)``, stripped; ``empty`` (the exception's type name by
    default) when the message is blank. Drivers and libraries put their detail on later lines;
    a one-sentence message needs only the first."""
    text = str(error).strip()
    if text:
        return text.splitlines()[0]
    return type(error).__name__ if empty is None else empty


def describe_error(error: BaseException) -> str:
    """``"TypeName: first line"`` of an unexpected exception (the line cut at 120 characters),
    for the parenthesis of a message about a library failing on a file."""
    text = first_line(error, "")
    text = text if len(text) <= 120 else text[:117] + "..."
    return f"{type(error).__name__}: {text}" if text else type(error).__name__


class CelviewerError(Exception):
    """Base class: ``error.file`` names the file (or None), ``error.problem`` says what is wrong
    with it, and ``str(error)`` is the sentence shown to the user."""

    def __init__(self, file_or_message: str, problem: str | None = None) -> None:
        if problem is None:
            file, problem = None, file_or_message
        else:
            file = file_or_message
        self.file: str | None = file
        self.problem: str = problem
        super().__init__(format_error(file, problem))

    def __reduce__(self) -> tuple[type, tuple[str | None, ...]]:
        # pickled across processes with both fields, not the joined sentence
        if self.file is None:
            return type(self), (self.problem,)
        return type(self), (self.file, self.problem)


class MeshLoadError(CelviewerError):
    """A mesh or its texture could not be loaded."""


class RampError(CelviewerError):
    """A ramp file or preset is unusable."""


class SessionError(CelviewerError):
    """A session file is unusable."""


class RenderError(CelviewerError):
    """OpenGL could not be set up or a shader failed."""
