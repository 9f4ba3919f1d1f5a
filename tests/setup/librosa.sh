#!/usr/bin/env bash
# Creates a Python virtual environment with librosa 0.11 (tests/requirements.txt)
# in the tools folder, once. Idempotent: a second run with librosa present does
# nothing. Prints the line to export for the tests.
#
#   DANCE2GLTF_TOOLS  tools folder (default: $HOME/.cache/dance2gltf)
set -euo pipefail
cd "$(dirname "$0")/../.."
tools="${DANCE2GLTF_TOOLS:-$HOME/.cache/dance2gltf}"
venv="$tools/venv"
if "$venv/bin/python" -c 'import importlib.metadata as m, sys; sys.exit(m.version("librosa") != "0.11.0")' 2>/dev/null; then
    echo "librosa 0.11.0 already in $venv" >&2
else
    mkdir -p "$tools"
    python3 -m venv "$venv"
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r tests/requirements.txt >&2
fi
echo "export DANCE2GLTF_PYTHON=$venv/bin/python"
