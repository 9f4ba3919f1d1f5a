#!/usr/bin/env bash
# Creates a Python 3.11 virtual environment with Ray (pinned), numpy and
# pytest in the tools folder, once: the Ray example's test
# (tests/ray, examples/ray_batch.py) runs in it. Idempotent: a second run
# with all of them present does nothing. Prints the line to export for the
# tests.
#
#   DANCE2GLTF_TOOLS  tools folder (default: $HOME/.cache/dance2gltf)
#   PYTHON311         the CPython 3.11 interpreter (default: python3.11)
#
# tests/run.sh then installs the dance2gltf wheel into it and runs the test
# with "$DANCE2GLTF_RAY_PYTHON -m pytest tests/ray".
set -euo pipefail
ray_version="2.61.0"
tools="${DANCE2GLTF_TOOLS:-$HOME/.cache/dance2gltf}"
venv="$tools/ray-venv"
py="${PYTHON311:-python3.11}"
command -v "$py" >/dev/null || { echo "ray.sh: $py not found" >&2; exit 1; }
if [ -x "$venv/bin/python" ] &&
   "$venv/bin/python" -c "import importlib.metadata as m, sys; sys.exit(m.version('ray') != '$ray_version')" 2>/dev/null &&
   "$venv/bin/python" -c 'import numpy, pytest' 2>/dev/null; then
    echo "ray $ray_version, numpy and pytest already in $venv" >&2
else
    mkdir -p "$tools"
    "$py" -m venv "$venv"
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "ray==$ray_version" numpy pytest >&2
fi
echo "export DANCE2GLTF_RAY_PYTHON=$venv/bin/python"
