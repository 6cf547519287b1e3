"""Shared fixtures: test data, one standalone OpenGL context for the session.

As in moderngl's own tests, one context serves every test and ``ctx.error`` is
checked after each test that used it, so a GL error fails the test that caused it.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest
from ci import in_ci
from hypothesis import HealthCheck, settings

DATA_DIR = Path(__file__).parent / "data"

# The cache of prepared meshes (core/cache.py) is off for the suite and every process it
# starts: a test that reads a file must read it, not an entry another test left (or another
# checkout's run, in the user's cache folder). tests/core/test_cache.py turns it on where
# it is what is tested.
os.environ["CELVIEWER_CACHE"] = "off"

# Property tests draw the same examples on every CI run (a failure there shows up on the next
# run too, and a green run stays green), and fresh ones on a developer's machine. Either can
# be chosen by hand: ``--hypothesis-profile=fresh`` or ``--hypothesis-profile=ci``. Registered
# here, before any test module is imported, so every ``@settings(...)`` inherits it; the fuzz
# tests (core/io/test_fuzz.py) keep their fixed ``@seed`` and example database.
settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("fresh", derandomize=False)
settings.load_profile("ci" if in_ci() else "fresh")


@pytest.fixture(scope="session")
def data_dir() -> Path:
    return DATA_DIR


@pytest.fixture(scope="session")
def meshes_dir(data_dir: Path) -> Path:
    return data_dir / "meshes"


@pytest.fixture(scope="session")
def gl_context():
    from celviewer.core.render.offscreen import create_context

    ctx = create_context()
    yield ctx
    ctx.release()


@pytest.fixture
def ctx(gl_context) -> Iterator:
    """The shared context; fails the test if it leaves a GL error behind."""
    # made current again: a test may have created and released contexts of its own
    # (``celviewer render`` does), which leaves none current
    gl_context.__enter__()
    assert gl_context.error == "GL_NO_ERROR", "a previous test left a GL error"
    yield gl_context
    error = gl_context.error
    assert error == "GL_NO_ERROR", f"OpenGL reported {error}"


@pytest.fixture(scope="session")
def shared_renderer(gl_context):
    from celviewer.core.render.renderer import Renderer

    renderer = Renderer(gl_context)
    yield renderer
    renderer.release()


@pytest.fixture
def renderer(ctx, shared_renderer):
    """The session's renderer, compiled once; each test sets its own mesh."""
    yield shared_renderer
    shared_renderer.set_mesh(None)


#: Test files that open real windows under Xvfb; everything they do also needs OpenGL.
_WINDOW_FILES = {"test_window.py", "test_window_robustness.py", "test_forward_compatible.py"}
#: Folders and files whose tests render (through the fixtures, `celviewer render` or a wheel).
_GL_PARTS = ("core/render/", "cli/", "test_packaging.py")


def pytest_collection_modifyitems(config, items) -> None:
    """Marks by what a test needs, so ``pytest -m "not window"`` or ``-m "not gl"`` select."""
    for item in items:
        path = item.path.as_posix()
        if item.path.name in _WINDOW_FILES or "display" in item.fixturenames:
            item.add_marker(pytest.mark.window)
            item.add_marker(pytest.mark.gl)
        elif "gl_context" in item.fixturenames or any(part in path for part in _GL_PARTS):
            item.add_marker(pytest.mark.gl)
