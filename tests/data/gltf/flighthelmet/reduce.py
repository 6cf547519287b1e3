"""Remake this folder from Khronos's Flight Helmet (glTF-Sample-Assets, Models/FlightHelmet/
glTF): the model with its base-colour textures only, the ones its tests draw, so the copy
is 4.5 MB instead of 7.6.

    python tests/data/gltf/flighthelmet/reduce.py ../shared/gltf/flighthelmet
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
DROPPED = ("normalTexture", "occlusionTexture", "emissiveTexture")


def main(source: Path) -> None:
    document = json.loads((source / "FlightHelmet.gltf").read_text())
    for material in document["materials"]:
        for key in DROPPED:
            material.pop(key, None)
        material.get("pbrMetallicRoughness", {}).pop("metallicRoughnessTexture", None)
    used = sorted({m["pbrMetallicRoughness"]["baseColorTexture"]["index"]
                   for m in document["materials"]})
    renumber = {old: new for new, old in enumerate(used)}
    for material in document["materials"]:
        texture = material["pbrMetallicRoughness"]["baseColorTexture"]
        texture["index"] = renumber[texture["index"]]
    textures = [document["textures"][i] for i in used]
    images = sorted({t["source"] for t in textures})
    for texture in textures:
        texture["source"] = images.index(texture["source"])
    document["textures"] = textures
    document["images"] = [document["images"][i] for i in images]
    (HERE / "FlightHelmet.gltf").write_text(json.dumps(document, indent=1) + "\n")
    for name in ["FlightHelmet.bin", *(image["uri"] for image in document["images"])]:
        shutil.copyfile(source / name, HERE / name)


if __name__ == "__main__":
    main(Path(sys.argv[1]))
