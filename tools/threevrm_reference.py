"""Remake three-vrm's reference pictures of the shared VRM and MToon files.

    python tools/threevrm_reference.py                  # every case
    python tools/threevrm_reference.py godette cube     # some, by name
    python tools/threevrm_reference.py --node-modules DIR   # three and three-vrm from DIR

Each case (``CASES``) is drawn by three.js with three-vrm's ``VRMLoaderPlugin`` in headless
Chromium (Debian's ``chromium``: WebGL2 through SwiftShader), with the camera and light that
``tests/core/render/test_threevrm_match.py`` gives celviewer: the camera on the front axis of
the model's normalised space (celviewer's unit sphere) at ``DISTANCE``, a vertical field of
view of ``FOV`` degrees, one white directional light of intensity pi (three.js divides by pi:
a lit colour of 1 comes out as 1) from ``LIGHT``, no ambient light, no anti-aliasing. The
camera is put in the model's own space (metres) rather than the model scaled into the unit
sphere, so MToon's world-space outline widths stay metres of the model, as celviewer draws
them. A VRM 0.x avatar is turned with ``VRMUtils.rotateVRM0``, the UV animation advanced with
``vrm.update`` (a plain glTF's MToon materials with their own ``update``) by the case's time.

The pictures and ``cases.json`` (what each was drawn with, and celviewer's normalisation of
the model) are written to ``tests/data/vrm/reference/``; commit them. The tests never run
npm or Chromium: they compare celviewer's picture with these. Needs ``npm`` (three and
@pixiv/three-vrm are installed into a cache folder on first use), ``chromium`` and the
project installed (it reads each model with celviewer to know its normalisation).
"""

from __future__ import annotations

import argparse
import functools
import http.server
import json
import os
import shutil
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "vrm"
OUT = DATA / "reference"
SIZE = (256, 256)
DISTANCE = 3.2
FOV = 38.0
#: Toward the light, in the view's space (camera on +Z): from the upper right, in front.
LIGHT = (0.45, 0.55, 0.7)
BACKGROUND = (0.7, 0.7, 0.7)

#: name -> (file below tests/data/vrm, time in seconds)
CASES: dict[str, tuple[str, float]] = {
    "godette": ("godot_vrm_godette/Godette_vrm_v4.vrm", 0.0),
    "emission-migration": ("univrm_emission_migration/EmissionMigration_v0.107.0.vrm", 0.0),
    **{f"conformance-{name}": (f"vrmmetalkit_mtoon_conformance/mtoon_{name}.vrm", 0.0)
       for name in ("default", "shadingShift_1", "shadingShift_neg1", "shadingToony_0",
                    "shadingToony_1", "rimLightingMix_0", "rimLightingMix_0p5",
                    "rimLightingMix_1")},
    # the conformance sphere turned to face out (tools/mtoon_outward.py): the front's shading
    # and the rim's shape, which the inside-out sweep cannot show
    **{f"outward-{name}": (f"mtoon_outward/mtoon_outward_{name}.vrm", 0.0)
       for name in ("shading", "rim")},
    "uv-animation-0": ("vrmspec_mtoon_uv_animation_test/"
                       "VRMC_materials_mtoon_UV_Animation_Test.vrm", 0.0),
    "uv-animation-0.7": ("vrmspec_mtoon_uv_animation_test/"
                         "VRMC_materials_mtoon_UV_Animation_Test.vrm", 0.7),
    "cube": ("three_vrm_mtoon_cube_gltf/cube_mtoon_packed.glb", 0.0),
    "emissive-strength": ("three_vrm_mtoon_cube_gltf/khr_emissive_strength_mtoon_packed.glb",
                          0.0),
}

PAGE = """<!doctype html>
<html><head><style>html, body { margin: 0; background: #000; }</style>
<script type="importmap">
{"imports": {"three": "./node_modules/three/build/three.module.js",
             "three/addons/": "./node_modules/three/examples/jsm/",
             "@pixiv/three-vrm": "./node_modules/@pixiv/three-vrm/lib/three-vrm.module.js"}}
</script></head>
<body><script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { VRMLoaderPlugin, VRMUtils } from '@pixiv/three-vrm';

const spec = await (await fetch('./case.json')).json();
const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
renderer.setSize(spec.size[0], spec.size[1]);
renderer.outputColorSpace = THREE.SRGBColorSpace;
document.body.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color().setRGB(...spec.background, THREE.SRGBColorSpace);
const loader = new GLTFLoader();
loader.register((parser) => new VRMLoaderPlugin(parser));
const gltf = await loader.loadAsync('./model.' + spec.suffix);
const vrm = gltf.userData.vrm;
if (vrm && vrm.meta && vrm.meta.metaVersion === '0') VRMUtils.rotateVRM0(vrm);
scene.add(vrm ? vrm.scene : gltf.scene);
if (vrm) vrm.update(spec.time);
else gltf.scene.traverse((o) => [].concat(o.material || []).forEach(
    (m) => { if (m.isMToonMaterial) m.update(spec.time); }));
// the camera in the model's own space: celviewer's normalised camera, undone
const [cx, cy, cz] = spec.center;
const distance = spec.distance / spec.scale;
const camera = new THREE.PerspectiveCamera(spec.fov, spec.size[0] / spec.size[1],
                                           distance * 0.05, distance * 4);
camera.position.set(cx, cy, cz + distance);
camera.lookAt(cx, cy, cz);
const light = new THREE.DirectionalLight(0xffffff, Math.PI);
light.position.set(cx + spec.light[0], cy + spec.light[1], cz + spec.light[2]);
light.target.position.set(cx, cy, cz);
scene.add(light, light.target);
renderer.render(scene, camera);
document.title = 'done';
</script></body></html>
"""


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format: str, *args: object) -> None:
        pass


def normalisation(path: Path) -> tuple[list[float], float]:
    """celviewer's centre (in the model's space, a 0.x avatar turned) and scale of a model."""
    sys.path.insert(0, str(ROOT))
    from celviewer.core.io import read_mesh

    source = read_mesh(path)
    return [float(c) for c in source.center], float(source.scale)


def node_modules(cache: Path) -> Path:
    """A folder with three and @pixiv/three-vrm installed (by npm, once)."""
    if not (cache / "node_modules" / "@pixiv" / "three-vrm").is_dir():
        cache.mkdir(parents=True, exist_ok=True)
        subprocess.run(["npm", "install", "--no-save", "--prefix", str(cache), "three",
                        "@pixiv/three-vrm"], check=True)
    return cache / "node_modules"


def shoot(folder: Path, port: int, out: Path) -> None:
    command = ["chromium", "--headless=new", "--no-sandbox", "--use-angle=swiftshader",
               "--enable-unsafe-swiftshader", "--hide-scrollbars", "--virtual-time-budget=20000",
               f"--window-size={SIZE[0]},{SIZE[1]}", f"--screenshot={out}",
               f"http://127.0.0.1:{port}/index.html"]
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   timeout=180, cwd=folder)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("names", nargs="*", help="cases to remake (default: all)")
    parser.add_argument("--node-modules", type=Path,
                        help="a node_modules folder with three and @pixiv/three-vrm")
    args = parser.parse_args()
    names = args.names or list(CASES)
    for name in names:
        if name not in CASES:
            parser.error(f"no case {name!r}; the cases are {', '.join(CASES)}")
    modules = args.node_modules or node_modules(
        Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "celviewer-threevrm")
    OUT.mkdir(parents=True, exist_ok=True)
    record_path = OUT / "cases.json"
    record = json.loads(record_path.read_text()) if record_path.exists() else {}
    with tempfile.TemporaryDirectory() as temporary:
        folder = Path(temporary)
        (folder / "node_modules").symlink_to(modules.resolve())
        (folder / "index.html").write_text(PAGE)
        handler = functools.partial(_QuietHandler, directory=folder)
        server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
        thread = threading.Thread(target=server.serve_forever, daemon=True)
        thread.start()
        try:
            for name in names:
                file, time = CASES[name]
                model = DATA / file
                center, scale = normalisation(model)
                spec = {"file": file, "time": time, "size": list(SIZE), "distance": DISTANCE,
                        "fov": FOV, "light": list(LIGHT), "background": list(BACKGROUND),
                        "center": center, "scale": scale, "suffix": model.suffix[1:]}
                for old in folder.glob("model.*"):
                    old.unlink()
                shutil.copy(model, folder / f"model{model.suffix}")
                (folder / "case.json").write_text(json.dumps(spec))
                shoot(folder, server.server_address[1], OUT / f"{name}.png")
                record[name] = spec
                print(f"wrote {OUT / name}.png")
        finally:
            server.shutdown()
            server.server_close()
    record_path.write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
