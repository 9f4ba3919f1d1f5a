"""Builds the installable extension zip: the dance2gltf wheel (maturin,
release) bundled with the add-on's files.

    python blender_addon/build.py [--out DIR] [--wheel WHEEL]

Builds the wheel with maturin (``pip install maturin``, and the Rust
toolchain) unless ``--wheel`` names one already built (scripts/release.sh
passes its manylinux wheel). The zip goes to DIR (default: ``blender`` in
$CARGO_TARGET_DIR, or in ``target/``) as
``dance_from_music-<version>-<platform>.zip``; its path is printed last.
"""

import argparse
import os
import pathlib
import re
import subprocess
import sys
import zipfile

ADDON = pathlib.Path(__file__).resolve().parent
REPO = ADDON.parent

# Wheel platform tags to Blender's platform names.
PLATFORMS = (
    (r"manylinux.*_x86_64|linux_x86_64", "linux-x64"),
    (r"manylinux.*_aarch64|linux_aarch64", "linux-arm64"),
    (r"win_amd64", "windows-x64"),
    (r"win_arm64", "windows-arm64"),
    (r"macosx_.*_arm64", "macos-arm64"),
    (r"macosx_.*_x86_64", "macos-x64"),
)


def build_wheel(folder):
    """Runs maturin; returns the wheel it built."""
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.glob("*.whl"):
        old.unlink()
    subprocess.run(
        [sys.executable, "-m", "maturin", "build", "--release", "--out", str(folder)],
        cwd=REPO,
        check=True,
    )
    (wheel,) = folder.glob("*.whl")
    return wheel


def platform_of(wheel):
    """Blender's name for the platform a wheel is built for."""
    tag = wheel.stem.split("-")[-1]
    for pattern, name in PLATFORMS:
        if re.fullmatch(pattern, tag):
            return name
    raise SystemExit(f"{wheel.name}: unknown platform tag {tag}")


def manifest(platform, wheel):
    """The add-on's manifest with the platform and the bundled wheel."""
    text = (ADDON / "blender_manifest.toml").read_text()
    extra = f'platforms = ["{platform}"]\nwheels = ["./wheels/{wheel.name}"]\n'
    return text.replace("\n[permissions]", f"\n{extra}\n[permissions]", 1)


def main():
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR") or REPO / "target")
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, default=target / "blender")
    parser.add_argument("--wheel", type=pathlib.Path, help="bundle this wheel instead of building one")
    args = parser.parse_args()
    out = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    wheel = args.wheel.resolve() if args.wheel else build_wheel(out / "wheels")
    if not wheel.is_file():
        raise SystemExit(f"{wheel}: no such wheel")
    platform = platform_of(wheel)
    version = re.search(r'^version = "(.+)"', (ADDON / "blender_manifest.toml").read_text(), re.M)[1]
    archive = out / f"dance_from_music-{version}-{platform.replace('-', '_')}.zip"
    with zipfile.ZipFile(archive, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("blender_manifest.toml", manifest(platform, wheel))
        for source in sorted(ADDON.glob("*.py")):
            if source.name != "build.py":
                z.write(source, source.name)
        z.write(wheel, f"wheels/{wheel.name}")
    print(archive)


if __name__ == "__main__":
    main()
