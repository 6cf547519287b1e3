"""Error types that carry one sentence for the user.

Every failure a user can cause (a bad file, a bad flag) is raised as a
``CelviewerError`` whose message names the file and the problem; the CLI and
the window print that message and nothing else.
"""

from __future__ import annotations


class CelviewerError(Exception):
    """Base class: ``str(error)`` is the sentence shown to the user."""


class MeshLoadError(CelviewerError):
    """A mesh or its texture could not be loaded."""


class RampError(CelviewerError):
    """A ramp file or preset is unusable."""


class SessionError(CelviewerError):
    """A session file is unusable."""


class RenderError(CelviewerError):
    """OpenGL could not be set up or a shader failed."""
