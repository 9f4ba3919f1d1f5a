"""The release artefacts scripts/release.sh builds into dist/: the command
line's tarball, the manylinux wheel and the Blender extension zip (which
conftest.py installs for the other Blender tests).

The wheel is installed into a clean CPython 3.11 venv (numpy from PyPI) and
dances the demo song there, outside this test's own environment.
"""

import os
import pathlib
import re
import subprocess
import sys
import tarfile
import zipfile

from conftest import REPO, release_artefact

MAX_BINARY_MB = 15.0
# The wheel carries the library, the model and the page's bundle inside the
# extension module; it must stay under the 5.59 MB it had before the
# evaluation (plots, font) moved out of the Python build.
MAX_WHEEL_MB = 5.59
# The newest glibc the wheel may need: manylinux_2_28.
MAX_GLIBC_MINOR = 28


def test_tarball_holds_the_binary_readme_and_licence(dist, tmp_path):
    tarball = release_artefact(dist, "dance2gltf-*.tar.gz")
    folder = tarball.name.removesuffix(".tar.gz")
    with tarfile.open(tarball) as archive:
        names = set(archive.getnames())
        for name in ("dance2gltf", "README.md", "LICENSE"):
            assert f"{folder}/{name}" in names, f"{name} missing from {tarball.name}: {names}"
        archive.extractall(tmp_path, filter="data")
    binary = tmp_path / folder / "dance2gltf"
    size_mb = binary.stat().st_size / 1e6
    assert size_mb <= MAX_BINARY_MB, f"the binary is {size_mb:.1f} MB"
    version = subprocess.run([str(binary), "--version"], capture_output=True, text=True, check=True)
    assert version.stdout.startswith("dance2gltf "), version.stdout


def _glibc_minor(tag: str) -> int:
    match = re.search(r"manylinux_2_(\d+)_", tag)
    assert match, f"{tag} is not a manylinux tag"
    return int(match[1])


def test_wheel_is_manylinux_2_28_or_older(dist):
    wheel = release_artefact(dist, "dance2gltf-*.whl")
    tag = wheel.stem.split("-")[-1]
    assert "abi3" in wheel.stem, wheel.name
    assert _glibc_minor(tag) <= MAX_GLIBC_MINOR, wheel.name
    release_python = os.environ.get("DANCE2GLTF_RELEASE_PYTHON")
    assert release_python, "set DANCE2GLTF_RELEASE_PYTHON to the Python with auditwheel (tests/run.sh does)"
    report = subprocess.run(
        [release_python, "-m", "auditwheel", "show", str(wheel)],
        capture_output=True, text=True, check=True,
    ).stdout
    found = re.search(r'platform tag: "(manylinux_2_\d+_\w+)"', report)
    assert found, report
    assert _glibc_minor(found[1]) <= MAX_GLIBC_MINOR, report


def test_wheel_stays_small(dist):
    wheel = release_artefact(dist, "dance2gltf-*.whl")
    size_mb = wheel.stat().st_size / 1e6
    assert size_mb < MAX_WHEEL_MB, f"the wheel is {size_mb:.2f} MB"


def test_extension_zip_bundles_the_release_wheel(dist, addon_zip):
    wheel = release_artefact(dist, "dance2gltf-*.whl")
    with zipfile.ZipFile(addon_zip) as z:
        assert z.read(f"wheels/{wheel.name}") == wheel.read_bytes()
        assert f'wheels = ["./wheels/{wheel.name}"]' in z.read("blender_manifest.toml").decode()


DANCE_SCRIPT = """
import sys, dance2gltf
dance = dance2gltf.synthesize(sys.argv[1])
dance.save_gltf(sys.argv[2])
print(dance.style, dance.engine, round(dance.duration, 2), dance.joints.shape[0])
"""


def test_wheel_installs_in_a_clean_venv_and_dances_the_demo(dist, tmp_path):
    wheel = release_artefact(dist, "dance2gltf-*.whl")
    venv = tmp_path / "venv"
    # The interpreter this venv was made from: a CPython 3.11 without bpy.
    base = getattr(sys, "_base_executable", sys.executable)
    subprocess.run([base, "-m", "venv", str(venv)], check=True)
    python = venv / "bin" / "python"
    subprocess.run(
        [str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", str(wheel)],
        check=True,
    )
    out = tmp_path / "demo.glb"
    # Run from an empty folder so that nothing of the repository is imported.
    result = subprocess.run(
        [str(python), "-c", DANCE_SCRIPT, str(REPO / "assets" / "demo.ogg"), str(out)],
        cwd=tmp_path, capture_output=True, text=True, check=True,
    )
    style, engine, duration, frames = result.stdout.split()
    assert engine == "choreo"
    assert abs(float(duration) - 30.0) < 0.1, result.stdout
    assert int(frames) == 751, result.stdout
    data = out.read_bytes()
    assert data[:4] == b"glTF" and len(data) > 100_000, len(data)
