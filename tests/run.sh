#!/usr/bin/env bash
# Runs the whole test suite. Installs what the tests compare against first
# (idempotent: a second run reuses it):
#   - a Python venv with librosa 0.11, the reference for the music features.
# Tools go to $DANCE2GLTF_TOOLS (default ~/.cache/dance2gltf). The dataset is
# read from $DANCE2GLTF_DATA (default ../shared/dataset beside the repository).
set -euo pipefail
cd "$(dirname "$0")/.."
tools="${DANCE2GLTF_TOOLS:-$HOME/.cache/dance2gltf}"
mkdir -p "$tools"

venv="$tools/venv"
if ! "$venv/bin/python" -c "import librosa" 2>/dev/null; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet --upgrade pip
    "$venv/bin/pip" install --quiet -r tests/requirements.txt
fi
export DANCE2GLTF_PYTHON="$venv/bin/python"

# `train` builds the training code, whose tests (tests/model_train.rs) need it.
cargo test --release --features train
