"""celviewer: a cel-shading viewer after Hamlaoui's "Cel-Shading" article."""

from __future__ import annotations

TYPE_CHECKING = False  # (not imported from typing, which takes a while to import)
if TYPE_CHECKING:
    from pathlib import Path

__version__ = "0.1.0"


def _assets_dir() -> Path:
    """The bundled assets (default scene, ramps). An installed package carries them as
    ``celviewer/assets`` (pyproject maps the top-level ``assets/`` folder there); a source
    checkout or an editable install finds the top-level folder next to the package."""
    from importlib.resources import files
    from pathlib import Path

    package = Path(str(files(__name__)))
    installed = package / "assets"
    if (installed / "default-scene.json").is_file():
        return installed
    return package.parent / "assets"


def __getattr__(name: str) -> Path:
    """``ASSETS_DIR``, the folder of the bundled default scene and example ramps, found when
    first asked for: importing the package itself imports nothing, so the ``celviewer``
    command (``console.py``) has its Ctrl-C handler in place before anything slow loads."""
    if name == "ASSETS_DIR":
        folder = _assets_dir()
        globals()["ASSETS_DIR"] = folder
        return folder
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
