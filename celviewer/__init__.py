"""celviewer: a cel-shading viewer after Hamlaoui's "Cel-Shading" article."""

from importlib.resources import files
from pathlib import Path

__version__ = "0.1.0"


def _assets_dir() -> Path:
    """The bundled assets (default scene, ramps). An installed package carries them as
    ``celviewer/assets`` (pyproject maps the top-level ``assets/`` folder there); a source
    checkout or an editable install finds the top-level folder next to the package."""
    package = Path(str(files(__name__)))
    installed = package / "assets"
    if (installed / "default-scene.json").is_file():
        return installed
    return package.parent / "assets"


#: The folder of the bundled default scene and example ramps.
ASSETS_DIR = _assets_dir()
