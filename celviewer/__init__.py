"""celviewer: a cel-shading viewer after Hamlaoui's "Cel-Shading" article."""

from pathlib import Path

__version__ = "0.1.0"

#: The repository's asset folder (default scene, ramp presets); the package is
#: installed editable, so it sits next to the package folder.
ASSETS_DIR = Path(__file__).resolve().parent.parent / "assets"
