#!/usr/bin/env bash
# Builds the release artefacts for this machine's platform into dist/:
#
#   dance2gltf-VERSION-TARGET.tar.gz   the command line, README.md and LICENSE
#   dance2gltf-VERSION-cp311-abi3-manylinux_2_28_x86_64.whl
#                                      the Python module, for CPython 3.11 on
#   dance_from_music-VERSION-linux_x64.zip
#                                      the Blender extension, with that wheel
#
#   bash scripts/release.sh [--out DIR] [--only cli|python]
#
# --only cli builds the tarball alone, --only python the wheel and the
# extension (tests/run.sh builds the command line first, before the tests'
# build, which reuses its crates, and the wheel beside them).
#
# On Linux the wheel is linked by zig against glibc 2.28 (maturin --zig), so
# that it installs on distributions from 2018 on, and auditwheel checks its
# platform tag. maturin, ziglang and auditwheel come from
# $DANCE2GLTF_RELEASE_PYTHON, or from the venv scripts/release_tools.sh makes
# on first use.
set -euo pipefail
cd "$(dirname "$0")/.."

out=dist
only=
while [ $# -gt 0 ]; do
    case "$1" in
        --out) out="${2:?--out needs a folder}"; shift 2 ;;
        --only)
            only="${2:?--only needs cli or python}"
            case "$only" in cli|python) ;; *) echo "release.sh: --only cli or python, not $only" >&2; exit 2 ;; esac
            shift 2 ;;
        -h|--help) sed -n '2,21p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) echo "release.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
    esac
done

glibc="2_28"
# The wheel's tools; the command line needs none.
if [ "$only" != cli ]; then
    if [ -z "${DANCE2GLTF_RELEASE_PYTHON:-}" ]; then
        eval "$(bash scripts/release_tools.sh)"
    fi
    python="$DANCE2GLTF_RELEASE_PYTHON"
    # maturin finds zig as `python3 -m ziglang`, with the first python3 on PATH.
    export PATH="$(dirname "$python"):$PATH"
fi

version="$(sed -n 's/^version = "\(.*\)"$/\1/p' Cargo.toml | head -n 1)"
host="$(rustc -vV | sed -n 's/^host: //p')"
target="${CARGO_TARGET_DIR:-target}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"
stage="$(mktemp -d "$out/.release-XXXXXX")"
trap 'rm -rf "$stage"' EXIT

if [ "$only" != python ]; then
    echo "release.sh: the command line ($host)" >&2
    cargo build --release --locked --bin dance2gltf
    name="dance2gltf-$version-$host"
    mkdir "$stage/$name"
    cp "$target/release/dance2gltf" README.md LICENSE "$stage/$name/"
    tar -C "$stage" -czf "$stage/$name.tar.gz" "$name"
fi

if [ "$only" != cli ]; then
    echo "release.sh: the Python wheel" >&2
    case "$host" in
        *-linux-gnu) wheel_flags=(--zig --compatibility "manylinux_$glibc") ;;
        *) wheel_flags=() ;;
    esac
    "$python" -m maturin build --release --locked "${wheel_flags[@]}" --out "$stage/wheel"
    wheel="$(ls "$stage"/wheel/*.whl)"
    if [ "${#wheel_flags[@]}" -gt 0 ]; then
        report="$("$python" -m auditwheel show "$wheel")"
        echo "$report" >&2
        # "... is consistent with the following platform tag: "manylinux_2_28_x86_64"."
        found="$(echo "$report" | grep -o 'platform tag: "manylinux_2_[0-9]*' | grep -o '[0-9]*$' | head -n 1)"
        if [ -z "$found" ] || [ "$found" -gt "${glibc#2_}" ]; then
            echo "release.sh: auditwheel does not accept $wheel as manylinux_$glibc or older" >&2
            exit 1
        fi
    fi

    echo "release.sh: the Blender extension" >&2
    "$python" blender_addon/build.py --wheel "$wheel" --out "$stage/extension" >/dev/null
fi

if [ "$only" != python ]; then
    rm -f "$out"/dance2gltf-*.tar.gz
    mv "$stage/$name.tar.gz" "$out/"
fi
if [ "$only" != cli ]; then
    rm -f "$out"/dance2gltf-*.whl "$out"/dance_from_music-*.zip
    mv "$wheel" "$stage"/extension/dance_from_music-*.zip "$out/"
fi
ls -l "$out"
