"""Error types that carry one sentence for the user.

Every failure a user can cause (a bad file, a bad flag) is raised as a ``CelviewerError``
built from the file it concerns and the problem, ``SomeError(name, "problem")``; the CLI and
the window print ``str(error)``, which ``format_error`` makes into one sentence
(``"name: problem."``). A message that concerns no file is given whole, as the only argument.
"""

from __future__ import annotations


def format_error(file: str | None, problem: str) -> str:
    """The sentence shown to the user: ``"file: problem."``, or the problem as it is when it
    concerns no file."""
    return f"{file}: {problem}." if file is not None else problem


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
