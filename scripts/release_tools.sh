#!/usr/bin/env bash
# Creates a Python venv with the release build's tools, pinned: maturin (the
# wheel), ziglang (links the wheel against an old glibc) and auditwheel
# (checks its manylinux tag), in the tools folder, once. Idempotent: a second
# run with all of them present does nothing. Prints the line to export for
# scripts/release.sh and the release tests.
#
#   DANCE2GLTF_TOOLS  tools folder (default: $HOME/.cache/dance2gltf)
#   PYTHON311         the interpreter (default: python3.11)
set -euo pipefail
tools="${DANCE2GLTF_TOOLS:-$HOME/.cache/dance2gltf}"
venv="$tools/release-venv"
py="${PYTHON311:-python3.11}"
pins=("maturin==1.16.0" "ziglang==0.15.2" "auditwheel==6.8.2")
if "$venv/bin/python" - "${pins[@]}" 2>/dev/null <<'PY'
import importlib.metadata as m, sys
sys.exit(any(m.version(n) != v for n, v in (p.split("==") for p in sys.argv[1:])))
PY
then
    echo "${pins[*]} already in $venv" >&2
else
    command -v "$py" >/dev/null || { echo "release_tools.sh: $py not found (set PYTHON311)" >&2; exit 1; }
    mkdir -p "$tools"
    "$py" -m venv "$venv"
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "${pins[@]}" >&2
fi
echo "export DANCE2GLTF_RELEASE_PYTHON=$venv/bin/python"
