#!/usr/bin/env bash
# The environment the Blender export tests render in: Blender's bpy module from PyPI, which
# is built for Python 3.13 only, in a venv of its own (.bpy-venv, beside .venv). Prints the
# venv's python. Fails loudly when no Python 3.13 is found or bpy does not install.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=.bpy-venv
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import bpy" >/dev/null 2>&1; then
    python313=""
    # pyenv's shim is on the PATH even where 3.13 is not the active version: try each
    for candidate in "${PYENV_ROOT:-$HOME/.pyenv}"/versions/3.13*/bin/python3.13 python3.13; do
        if "$candidate" -c "import sys; assert sys.version_info[:2] == (3, 13)" >/dev/null 2>&1
        then python313=$candidate; break; fi
    done
    if [ -z "$python313" ]; then
        echo "bpy_env: no Python 3.13 found (the bpy wheel needs exactly 3.13); install it" \
             "(pyenv install 3.13) or put python3.13 on the PATH" >&2
        exit 1
    fi
    rm -rf "$venv"
    "$python313" -m venv "$venv"
    "$venv/bin/pip" install -q "bpy>=5.0,<6" >&2
fi
"$venv/bin/python" -c "import bpy" >/dev/null 2>&1 || { echo "bpy_env: bpy does not import" >&2; exit 1; }
echo "$PWD/$venv/bin/python"
