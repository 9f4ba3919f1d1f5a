#!/usr/bin/env bash
# Creates a Python 3.11 virtual environment with pip's bpy 5.0.1 and pytest in
# the tools folder, once. Idempotent: a second run with all of them present
# does nothing. Prints the line to export for the tests.
#
#   DANCE2GLTF_TOOLS  tools folder (default: $HOME/.cache/dance2gltf)
#   PYTHON311         the CPython 3.11 interpreter (default: python3.11)
#
# Run the Blender tests with "$DANCE2GLTF_TOOLS/blender-venv/bin/python -m pytest tests/blender".
set -euo pipefail
tools="${DANCE2GLTF_TOOLS:-$HOME/.cache/dance2gltf}"
venv="$tools/blender-venv"
py="${PYTHON311:-python3.11}"
command -v "$py" >/dev/null || { echo "blender.sh: $py not found; bpy 5.0.1 needs CPython 3.11" >&2; exit 1; }
if [ -x "$venv/bin/python" ] &&
   "$venv/bin/python" -c 'import importlib.metadata as m, sys; sys.exit(m.version("bpy") != "5.0.1")' 2>/dev/null &&
   "$venv/bin/python" -c 'import pytest' 2>/dev/null; then
    echo "bpy 5.0.1 and pytest already in $venv" >&2
else
    mkdir -p "$tools"
    "$py" -m venv "$venv"
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "bpy==5.0.1" pytest >&2
fi
echo "export DANCE2GLTF_BLENDER_PYTHON=$venv/bin/python"
