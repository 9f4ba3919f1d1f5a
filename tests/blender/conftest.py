"""Fixtures for the Blender import tests: the dance2gltf binary, the dataset
folder, and one exported dance (.glb, .bvh and its bone positions).

Run with the Python that tests/setup/blender.sh prepares (bpy 5.0.1 and
pytest on CPython 3.11):

    "$DANCE2GLTF_BLENDER_PYTHON" -m pytest tests/blender

Environment:
  DANCE2GLTF_BIN   the dance2gltf binary (default: the release, then debug,
                   build under $CARGO_TARGET_DIR or target/)
  DANCE2GLTF_DATA  the dataset folder (default: ../shared/dataset beside the
                   repository)
"""

import json
import os
import pathlib
import subprocess
import tempfile

import pytest

# Keep Blender's user configuration out of the developer's home folder; this
# must happen before bpy is imported anywhere.
os.environ.setdefault("BLENDER_USER_RESOURCES", tempfile.mkdtemp(prefix="d2g-blender-"))

REPO = pathlib.Path(__file__).resolve().parents[2]
SEQUENCE = "DANCE_W_24"


def _binary() -> pathlib.Path:
    if os.environ.get("DANCE2GLTF_BIN"):
        return pathlib.Path(os.environ["DANCE2GLTF_BIN"])
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    for profile in ("release", "debug"):
        candidate = target / profile / "dance2gltf"
        if candidate.is_file():
            return candidate
    return target / "release" / "dance2gltf"


@pytest.fixture(scope="session")
def binary() -> pathlib.Path:
    path = _binary()
    assert path.is_file(), (
        f"dance2gltf binary not found at {path}: build it (cargo build --release) "
        "or set DANCE2GLTF_BIN"
    )
    return path


@pytest.fixture(scope="session")
def dataset() -> pathlib.Path:
    path = pathlib.Path(os.environ.get("DANCE2GLTF_DATA") or REPO.parent / "shared" / "dataset")
    assert (path / SEQUENCE).is_dir(), (
        f"dataset sequence {SEQUENCE} not found in {path}: set DANCE2GLTF_DATA"
    )
    return path


@pytest.fixture(scope="session")
def export(binary, dataset, tmp_path_factory):
    """Exports the sequence; export(ext, fps) returns the file's path and the
    bone head positions the binary computed for it (glTF axes, metres)."""
    out = tmp_path_factory.mktemp("export")
    done = {}

    def run(ext, fps):
        if (ext, fps) not in done:
            path = out / f"dance-{fps}.{ext}"
            joints = out / f"dance-{fps}-{ext}.json"
            subprocess.run(
                [str(binary), "export-dataset", SEQUENCE, "--data", str(dataset),
                 "-o", str(path), "--fps", str(fps), "--joints-json", str(joints)],
                check=True,
            )
            done[(ext, fps)] = (path, json.loads(joints.read_text()))
        return done[(ext, fps)]

    return run
