#!/usr/bin/env bash
# Runs the whole test suite: the Rust tests, then the Blender tests, then
# the Ray example's test.
#
# Installs what the tests compare against first (idempotent: a second run
# reuses it), into $DANCE2GLTF_TOOLS (default ~/.cache/dance2gltf):
#   - librosa 0.11 in a venv: the reference for the music features;
#   - the Khronos glTF-Validator from npm: checks every glTF file we write;
#   - pip's bpy 5.0.1 with pytest and maturin in a CPython 3.11 venv:
#     Blender's importers, and the build of the Blender extension;
#   - ray 2.61.0 with numpy and pytest in another CPython 3.11 venv, into
#     which the dance2gltf wheel the extension bundles is installed: the
#     Ray example (examples/ray_batch.py) on a local Ray instance.
# The dataset is read from $DANCE2GLTF_DATA (default ../shared/dataset beside
# the repository).
set -euo pipefail
cd "$(dirname "$0")/.."
eval "$(bash tests/setup/librosa.sh)"
eval "$(bash tests/setup/gltf_validator.sh)"
eval "$(bash tests/setup/blender.sh)"
eval "$(bash tests/setup/ray.sh)"

# `train` builds the training code, whose tests (tests/model_train.rs) need it.
cargo test --release --features train
# The Blender extension zip with the dance2gltf wheel (the `python` feature)
# inside, which the Blender tests install.
"$DANCE2GLTF_BLENDER_PYTHON" blender_addon/build.py
"$DANCE2GLTF_BLENDER_PYTHON" -m pytest -p no:cacheprovider tests/blender
# The Ray example's test, with the wheel build.py built (and bundled).
wheels="${CARGO_TARGET_DIR:-target}/blender/wheels"
"$DANCE2GLTF_RAY_PYTHON" -m pip install --quiet --disable-pip-version-check \
    --force-reinstall --no-deps "$wheels"/dance2gltf-*.whl
"$DANCE2GLTF_RAY_PYTHON" -m pytest -p no:cacheprovider tests/ray
