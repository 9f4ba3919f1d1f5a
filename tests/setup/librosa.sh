#!/usr/bin/env bash
# Creates a Python virtual environment with librosa 0.11 (tests/requirements.txt)
# in the tools folder, once. Idempotent: a second run with librosa present
# installs nothing and only fills librosa's numba cache anew (below). Prints
# the line to export for the tests.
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
# librosa's numba functions cache their machine code beside its sources. Two
# processes compiling them at once (the parity tests run in parallel) can
# leave a corrupt cache that crashes every later run with a segfault, so the
# cache is cleared and filled here, by one process on a short generated clip.
find "$venv" -path '*librosa*' \( -name '*.nbi' -o -name '*.nbc' \) -delete
warm=$(mktemp -d)
trap 'rm -rf "$warm"' EXIT
"$venv/bin/python" - "$warm/clicks.wav" >&2 <<'PY'
import sys
import numpy as np
import soundfile

sr = 22050
y = np.zeros(8 * sr, dtype=np.float32)
for beat in range(16):  # 120 BPM
    start = beat * sr // 2
    y[start:start + 400] = np.sin(np.arange(400) * 2 * np.pi * 880 / sr)
soundfile.write(sys.argv[1], y, sr)
PY
"$venv/bin/python" tests/reference/librosa_features.py "$warm/clicks.wav" "$warm/out" >&2
echo "export DANCE2GLTF_PYTHON=$venv/bin/python"
