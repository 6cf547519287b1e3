#!/usr/bin/env bash
# Regenerate the README's pictures with the program itself. Run from the
# repository root after `pip install -e .`; the window shots need Xvfb.
set -euo pipefail
cd "$(dirname "$0")/.."
cel=".venv/bin/celviewer"
meshes="tests/data"
out="screenshots"

"$cel" render -o "$out/default-scene.png" --size 800x600 --force
"$cel" render "$meshes/meshes/suzanne.obj" -o "$out/suzanne-flat.png" --size 400x300 \
    --mode flat --outline 0 --force
"$cel" render "$meshes/golden/suzanne-painted.ply" -o "$out/suzanne-painted-cel.png" --size 400x300 \
    --force
"$cel" render "$meshes/meshes/fandisk.obj" -o "$out/fandisk-point-light.png" --size 400x300 \
    --view=-50,30 --light point:0.6,0.5,0.9,1.3 --force
"$cel" render "$meshes/golden/bunny.ply" -o "$out/bunny-two-lights.png" --size 400x300 \
    --view 20,10 --light dir:-1,0.3,0.4 --light point:0.9,-0.2,0.9,1.6 \
    --force
"$cel" render "$meshes/meshes/spot.obj" --texture "$meshes/meshes/spot_texture.png" --mode textured \
    -o "$out/spot-warm-cool.png" --size 400x300 --view 140,15 --light dir:0.3,0.7,-0.6 \
    --ramp warm-cool --outline 5 --force

# Looks: five presets on Spot, side by side.
for look in article nehe37 threejs-five-tone mtoon anime; do
    "$cel" render "$meshes/meshes/spot.obj" --texture "$meshes/meshes/spot_texture.png" \
        --mode textured --look "$look" --view 140,15 --light dir:0.3,0.7,-0.6 \
        -o "/tmp/celviewer-look-$look.png" --size 240x240 --force
done
convert /tmp/celviewer-look-{article,nehe37,threejs-five-tone,mtoon,anime}.png +append \
    "$out/looks.png"
