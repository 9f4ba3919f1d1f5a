#!/usr/bin/env bash
# Installs the Khronos glTF-Validator (npm package `gltf-validator`) into the
# tools folder, once. Idempotent: a second run with the package present does
# nothing. Prints the line to export for the tests.
#
#   DANCE2GLTF_TOOLS  tools folder (default: $HOME/.cache/dance2gltf)
#
# The Rust tests read GLTF_VALIDATOR_DIR, the folder holding
# node_modules/gltf-validator; this script installs to "$DANCE2GLTF_TOOLS/npm".
set -euo pipefail
tools="${DANCE2GLTF_TOOLS:-$HOME/.cache/dance2gltf}"
dir="$tools/npm"
version="2.0.0-dev.3.10"
command -v node >/dev/null || { echo "gltf_validator.sh: node is not installed (apt-get install nodejs npm)" >&2; exit 1; }
command -v npm >/dev/null || { echo "gltf_validator.sh: npm is not installed (apt-get install npm)" >&2; exit 1; }
if [ -f "$dir/node_modules/gltf-validator/package.json" ] &&
   grep -q "\"version\": \"$version\"" "$dir/node_modules/gltf-validator/package.json"; then
    echo "gltf-validator $version already in $dir" >&2
else
    mkdir -p "$dir"
    npm install --silent --no-audit --no-fund --prefix "$dir" "gltf-validator@$version" >&2
fi
echo "export GLTF_VALIDATOR_DIR=$dir"
